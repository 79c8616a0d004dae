//! Where the CLI writes: every file through the project's one atomic writer
//! (`csea_results::atomic`), never over an existing output without `--force`.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use csea_study::{Artefact, Error};

pub type Result<T> = std::result::Result<T, Error>;

/// The process exit code of an error: 2 for bad input, 128 + the signal for a run a signal
/// stopped (143 for SIGTERM, 130 for SIGINT), 1 for anything else.
pub fn exit_code(e: &Error) -> u8 {
    match e {
        Error::Interrupted { code, .. } => *code,
        e if e.is_input() => 2,
        _ => 1,
    }
}

/// An error as the command line words it: where the library names an input by its key (`no_lift_off
/// = "bogus"`, the search box's "g0 upper bound = 1"), the flag the user typed (`--no-lift-off
/// bogus`, `--g0-max 1`); any other error as the library says it.
pub fn message(e: &Error) -> String {
    use csea_optimize::OptimizeError;
    let flag = |key: &str| format!("--{}", key.replace('_', "-"));
    match e {
        Error::Input { what, allowed } => match what.split_once(" = ") {
            Some((key, value)) if is_key(key) => format!("{} {value}: {allowed}", flag(key)),
            _ => e.to_string(),
        },
        Error::Optimize(OptimizeError::Box { key, value, allowed }) => {
            let key = match *key {
                "g0 lower bound" => "g0_min",
                "g0 upper bound" => "g0_max",
                "r lower bound" => "r_min",
                "r upper bound" => "r_max",
                "gr lower bound" => "gr_min",
                "gr upper bound" => "gr_max",
                other if is_key(other) => other,
                _ => return e.to_string(),
            };
            format!("{} {value}: {allowed}", flag(key))
        }
        _ => e.to_string(),
    }
}

/// Whether `text` is a key a library names an input by (lower-case words joined by `_`).
fn is_key(text: &str) -> bool {
    !text.is_empty()
        && text.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
}

/// Refuses to replace an existing file unless `force` is set.
pub fn check_overwrite(path: &Path, force: bool) -> Result<()> {
    if path.exists() && !force {
        return Err(Error::input(
            format!("{} exists", path.display()),
            "pass --force to overwrite it",
        ));
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically.
pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(csea_results::atomic::write(path, bytes)?)
}

/// Writes every artefact into `dir`.
pub fn write_all(dir: &Path, artefacts: &[Artefact]) -> Result<()> {
    artefacts.iter().try_for_each(|a| write(&dir.join(&a.path), &a.bytes))
}

/// Whether `path` asks for parquet (by its extension); anything else is CSV.
pub fn is_parquet(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("parquet"))
}

/// Rows as CSV, a header of their field names first.
pub fn csv_bytes<T: serde::Serialize>(rows: &[T]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    w.into_inner().map_err(|e| Error::Encode { what: "CSV", reason: e.to_string() })
}

/// The engine that is running: this binary's version and the commit it was built from.
pub fn engine() -> csea_results::Engine {
    csea_results::Engine::of_build(option_env!("CSEA_GIT_COMMIT"))
}

/// Makes SIGTERM (what SLURM sends before a time limit) and SIGINT set `stop` to their number, so
/// a run writing `out` stops at its next clean point.
pub fn stop_on_signals(stop: &Arc<AtomicUsize>, out: &Path) -> Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    for sig in [SIGTERM, SIGINT] {
        signal_hook::flag::register_usize(sig, Arc::clone(stop), sig as usize)
            .map_err(Error::io("handling signals for", out))?;
    }
    Ok(())
}

/// The error of a run that a signal (its number in `stop`) stopped with `done` of its `total`
/// `things` kept as checkpoints: exit 128 + the signal, and the command line again (without
/// `--resume` and `--force`) with `--resume` continues it.
pub fn interrupted(things: &str, done: u64, total: u64, stop: &AtomicUsize) -> Error {
    let again: Vec<String> =
        std::env::args().skip(1).filter(|a| a != "--resume" && a != "--force").collect();
    Error::Interrupted {
        message: format!(
            "interrupted: {done} of {total} {things} done (kept as checkpoints); continue with: \
             csea {} --resume",
            again.join(" ")
        ),
        code: 128 + stop.load(Ordering::Relaxed).min(127) as u8,
    }
}
