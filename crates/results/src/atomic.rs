//! The one place where the project puts files into place. Every file `csea` writes — results
//! tables streamed row group by row group, checkpoints, reports, figures, scripts — is written to
//! a temporary sibling `.NAME.tmp-PID`, synced, and renamed over `NAME`, so a reader (or a run
//! killed half-way) never sees a half-written file. A temporary file that is dropped without
//! [`AtomicFile::commit`] is removed. Two files are written in place instead, each read back by
//! what it is for, never as a whole: a run's journal ([`journal`], appended record by record, a
//! torn last record dropped by its reader) and an output's lock file (`lock.rs`).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::ResultsError;

/// The temporary sibling of `path` while it is written: `.NAME.tmp-PID` in the same directory
/// (so the rename stays on one file system).
pub fn tmp_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// A file being written: bytes go to its temporary sibling until [`AtomicFile::commit`].
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<BufWriter<File>>,
    /// Bytes written so far.
    written: u64,
    /// Keep the temporary file when dropped uncommitted (a sweep's results stream, which its
    /// checkpoints point into).
    keep: bool,
}

/// Bytes gathered before a write to the file: a parquet writer writes each page header and each
/// page as a write of its own, and a sweep's results stream appends each chunk's column chunks
/// (pages of 64 KiB: one write system call per MiB costs its writer thread less than one per
/// page). A write of this size or more goes to the file without another copy.
const BUFFER: usize = 1 << 20;

impl AtomicFile {
    /// Starts writing `path` (its parent directory is created if needed; `path` itself is not
    /// touched until the commit).
    pub fn create(path: &Path) -> Result<AtomicFile, ResultsError> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .map_err(ResultsError::io("creating directory", parent))?;
        }
        AtomicFile::open(path, tmp_path(path), false)
    }

    /// Starts writing `path` through the temporary file `tmp` (on the same file system), which a
    /// drop without [`AtomicFile::commit`] leaves in place: a sweep's results stream, in its
    /// checkpoint directory.
    /// [`AtomicFile::settle`] puts every byte so far in the file.
    pub fn create_kept(path: &Path, tmp: PathBuf) -> Result<AtomicFile, ResultsError> {
        AtomicFile::open(path, tmp, true)
    }

    fn open(path: &Path, tmp: PathBuf, keep: bool) -> Result<AtomicFile, ResultsError> {
        let file = File::create(&tmp).map_err(ResultsError::io("creating", &tmp))?;
        let file = Some(BufWriter::with_capacity(BUFFER, file));
        Ok(AtomicFile { path: path.to_path_buf(), tmp, file, written: 0, keep })
    }

    /// Bytes written so far (the position of the next byte).
    pub fn written(&self) -> u64 {
        self.written
    }

    /// Puts every byte written so far in the file (a kill of the process after this loses none
    /// of them).
    pub fn settle(&mut self) -> std::io::Result<()> {
        self.file.as_mut().expect("an uncommitted file").flush()
    }

    /// A second handle on the temporary file, e.g. to sync what is written so far from another
    /// thread while this one goes on writing.
    pub fn try_clone_file(&self) -> std::io::Result<File> {
        self.file.as_ref().expect("an uncommitted file").get_ref().try_clone()
    }

    /// The file this will become.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Syncs the bytes to disk and renames the temporary file over the target.
    pub fn commit(self) -> Result<(), ResultsError> {
        self.finish(true)
    }

    /// Renames without syncing: safe against a killed process, not against an OS crash (for
    /// checkpoints, which a resume verifies by their hash).
    pub fn commit_unsynced(self) -> Result<(), ResultsError> {
        self.finish(false)
    }

    fn finish(mut self, sync: bool) -> Result<(), ResultsError> {
        let file = self.file.take().expect("an uncommitted file");
        let file = match file.into_inner().map_err(|e| e.into_error()) {
            Ok(file) => file,
            Err(source) => {
                let _ = std::fs::remove_file(&self.tmp);
                return Err(ResultsError::Io { action: "writing", path: self.tmp.clone(), source });
            }
        };
        if sync {
            file.sync_all().map_err(ResultsError::io("syncing", &self.tmp))?;
        }
        drop(file);
        std::fs::rename(&self.tmp, &self.path)
            .map_err(ResultsError::io("renaming into place", &self.path))
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.file.as_mut().expect("an uncommitted file").write(buf)?;
        self.written += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.settle()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Some(file) = self.file.take() {
            match self.keep {
                true => drop(file), // flushed: what a resume reads back
                false => {
                    let _ = std::fs::remove_file(&self.tmp);
                }
            }
        }
    }
}

/// A new, empty file at `path`, written in place and appended to (an earlier one there is
/// replaced): a run's journal of checkpoints inside its `.NAME.partial/`, whose reader takes it
/// record by record and drops a torn last one.
pub fn journal(path: &Path) -> Result<File, ResultsError> {
    File::create(path).map_err(ResultsError::io("creating", path))
}

/// Renames `from` to `to` (e.g. a results stream moved aside by a resume, which reads it back).
pub fn move_aside(from: &Path, to: &Path) -> Result<(), ResultsError> {
    std::fs::rename(from, to).map_err(ResultsError::io("moving aside", from))
}

/// Writes `bytes` to `path` atomically (synced).
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), ResultsError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(ResultsError::io("writing", f.tmp.clone()))?;
    f.commit()
}

/// Writes `bytes` to `path` atomically without syncing (see [`AtomicFile::commit_unsynced`]).
pub fn write_unsynced(path: &Path, bytes: &[u8]) -> Result<(), ResultsError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(ResultsError::io("writing", f.tmp.clone()))?;
    f.commit_unsynced()
}
