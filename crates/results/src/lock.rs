//! One writer per output: a run holds an exclusive OS advisory lock on `.NAME.lock` beside its
//! output for as long as it runs (sweeps, shards, merges, the optimisers' maps). A second run on
//! the same output fails at once, naming the holder; a lock left by a killed process never blocks,
//! since the OS releases it with the process. On NFS v4 the lock is the server's (a lease, released
//! when the client dies or its lease expires); on Lustre it holds across nodes only where the file
//! system is mounted with `flock` (clients mounted `localflock` see only their own node's locks).

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::error::ResultsError;

/// A held lock; released when dropped (or when the process ends, however it ends).
#[derive(Debug)]
pub struct OutputLock {
    file: File,
    path: PathBuf,
}

impl OutputLock {
    /// Removes the lock file, then releases the lock: what a run that finished, or was refused
    /// before any work, and a merge do, so that they leave only their output behind. (A run
    /// stopped or failed part-way, beside its checkpoints, leaves the file; the OS has released
    /// its lock all the same.)
    pub fn release(self) {
        self.remove_file();
        drop(self.file);
    }

    /// Removes the lock file and keeps the lock until dropped (a run refused on a path that
    /// still returns through its holder).
    pub fn remove_file(&self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The lock file of `path`: `.NAME.lock` beside it.
pub fn lock_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.lock"))
}

fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|h| h.trim().to_string())
        .ok()
        .filter(|h| !h.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "an unknown host".into())
}

/// `YYYY-MM-DD HH:MM:SS UTC` of a time in seconds since 1970 (the civil calendar from days).
fn utc(secs: u64) -> String {
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02} UTC", rem / 3600, rem % 3600 / 60, rem % 60)
}

/// Takes the lock of `path` (creating its directory and lock file), or fails naming the holder.
pub fn lock(path: &Path) -> Result<OutputLock, ResultsError> {
    let lp = lock_path(path);
    if let Some(parent) = lp.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(ResultsError::io("creating directory", parent))?;
    }
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&lp)
        .map_err(ResultsError::io("opening the lock", &lp))?;
    match file.try_lock() {
        Ok(()) => {
            let since = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs());
            let who = format!("pid {} on {} since {}\n", std::process::id(), host(), utc(since));
            let _ = file.set_len(0);
            let _ = file.rewind();
            let _ = file.write_all(who.as_bytes());
            let _ = file.sync_all();
            Ok(OutputLock { file, path: lp })
        }
        Err(TryLockError::WouldBlock) => {
            let mut who = String::new();
            let _ = file.read_to_string(&mut who);
            let who = who.trim();
            Err(ResultsError::Locked {
                path: path.to_path_buf(),
                holder: if who.is_empty() { "another process".into() } else { who.to_string() },
            })
        }
        Err(TryLockError::Error(e)) => Err(ResultsError::io("locking", &lp)(e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_lock_names_its_holder_and_is_free_again_when_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("a.parquet");
        let held = lock(&out).unwrap();
        let e = lock(&out).unwrap_err().to_string();
        assert!(e.contains(&format!("pid {}", std::process::id())) && e.contains("UTC"), "{e}");
        drop(held);
        lock(&out).unwrap();
    }

    #[test]
    fn dates_are_the_civil_calendar() {
        assert_eq!(utc(0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc(951_782_400), "2000-02-29 00:00:00 UTC");
        assert_eq!(utc(1_765_771_199), "2025-12-15 03:59:59 UTC");
    }
}
