//! `csea`: the command line of the C-SEA/SEA research engine. This crate is the definition of the
//! CLI and glue: it parses flags, validates them into library inputs, runs, and writes outputs.

mod args;
mod commands;
mod output;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err}");
            for cause in err.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(output::exit_code(&err))
        }
    }
}
