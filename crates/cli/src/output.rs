//! Where the CLI writes: atomic file writes, and the exit code of an error.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use thiserror::Error;

/// An error in what the user gave (flags, parameters, files): exit code 2.
#[derive(Debug, Error)]
#[error("{0}")]
pub struct InputError(pub String);

/// Exit code for an error: 2 for bad input (flags, parameters, spec files), 1 for anything else.
pub fn exit_code(err: &anyhow::Error) -> u8 {
    let input = err.chain().any(|e| {
        e.is::<InputError>()
            || e.is::<csea_dynamics::ParamError>()
            || e.is::<csea_sweep::SpecError>()
            || e.is::<csea_fit::FitError>()
            || e.downcast_ref::<csea_optimize::OptimizeError>()
                .is_some_and(|e| !matches!(e, csea_optimize::OptimizeError::Solver(_)))
            || e.downcast_ref::<csea_sweep::SweepError>().is_some_and(|e| e.is_input())
    });
    if input { 2 } else { 1 }
}

/// Refuses to replace an existing file unless `force` is set.
pub fn check_overwrite(path: &Path, force: bool) -> Result<()> {
    if path.exists() && !force {
        return Err(
            InputError(format!("{} exists; pass --force to overwrite it", path.display())).into()
        );
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it, then renamed over it, so
/// a reader never sees a half-written file. The parent directory is created if needed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&dir).with_context(|| format!("creating directory {}", dir.display()))?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut file = fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result.with_context(|| format!("writing {}", path.display()))
}
