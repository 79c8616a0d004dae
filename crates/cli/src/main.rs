//! `csea`: the command line of the C-SEA/SEA research engine. This crate is the definition of the
//! CLI and glue: it parses flags into types, calls the libraries, and writes what they return.

mod args;
mod commands;
mod output;
mod values;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    // A closed pipe (`csea sweep … --dry-run | head -3`) ends the command quietly, as in every
    // Unix tool, instead of a panic in `println!`: the default action of SIGPIPE, which Rust's
    // runtime sets to "ignore" before `main`.
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to its default, before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = match args::Cli::try_parse() {
        Ok(cli) => cli,
        // A flag's value that does not parse is bad input like any other: one line, exit 2.
        Err(e) if e.kind() == clap::error::ErrorKind::ValueValidation => {
            eprintln!("{}", e.to_string().lines().next().unwrap_or("error: invalid value"));
            return ExitCode::from(2);
        }
        Err(e) => e.exit(),
    };
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            // The remedy in the command line's terms.
            let remedy = err.remedy().map(|r| format!("; {}", r.spelled("--force", "--resume")));
            eprintln!("error: {}{}", output::message(&err), remedy.unwrap_or_default());
            let mut cause = std::error::Error::source(&err);
            while let Some(c) = cause {
                eprintln!("  caused by: {c}");
                cause = c.source();
            }
            ExitCode::from(output::exit_code(&err))
        }
    }
}
