//! A file written past the page cache (Linux's `O_DIRECT`): a sweep's results stream, tens of
//! megabytes written once and not read back by the run. Through the page cache every byte is
//! copied into a cache page that the file system reserves blocks for, and the syncer's writeback
//! walks those pages again, taking CPU from the workers. Direct writes are whole blocks at block
//! offsets from block-aligned memory: [`Direct`] gathers bytes in an aligned buffer, written whole
//! when full; [`Direct::settle`] writes what is gathered now, its last block padded with zeros
//! that the next bytes overwrite, so that the file holds every byte appended so far (a sweep's
//! checkpoint points at them); [`Direct::finish`] settles and cuts the file to its length. Where
//! the file system refuses `O_DIRECT` (`EINVAL` at the open or a write), the same writes go
//! through the page cache; the bytes on disk are the same.

use std::fs::File;
use std::io::{self, Seek, SeekFrom, Write};
use std::path::Path;

/// The alignment of the buffer, of every write's offset and of its length (the largest logical
/// block size of common disks).
pub const BLOCK: usize = 4096;

/// Bytes gathered before a write.
const CAPACITY: usize = 2 << 20;

/// A new file written with `O_DIRECT` where the file system takes it.
#[derive(Debug)]
pub struct Direct {
    file: File,
    /// `CAPACITY + BLOCK` bytes, of which `CAPACITY` from `start` on are block-aligned; `len` of
    /// them gathered, to be written at the file offset `base` (a multiple of [`BLOCK`]).
    buffer: Vec<u8>,
    start: usize,
    len: usize,
    base: u64,
    /// Whether writes still bypass the page cache.
    direct: bool,
}

impl Direct {
    /// Creates (or truncates) `path` for writing.
    pub fn create(path: &Path) -> io::Result<Direct> {
        let (file, direct) = match open(path, DIRECT) {
            Ok(file) => (file, DIRECT != 0),
            Err(e) if e.raw_os_error() == Some(libc::EINVAL) => (open(path, 0)?, false),
            Err(e) => return Err(e),
        };
        let buffer = vec![0u8; CAPACITY + BLOCK];
        let start = buffer.as_ptr().align_offset(BLOCK);
        Ok(Direct { file, buffer, start, len: 0, base: 0, direct })
    }

    /// The file, e.g. to sync it from another thread (its handles share the `O_DIRECT` flag).
    pub fn file(&self) -> &File {
        &self.file
    }

    /// Whether the writes bypass the page cache (false where the file system refused it).
    pub fn is_direct(&self) -> bool {
        self.direct
    }

    /// Appends `bytes`, writing the buffer whenever it fills.
    pub fn append(&mut self, mut bytes: &[u8]) -> io::Result<()> {
        while !bytes.is_empty() {
            let n = bytes.len().min(CAPACITY - self.len);
            let at = self.start + self.len;
            self.buffer[at..at + n].copy_from_slice(&bytes[..n]);
            (self.len, bytes) = (self.len + n, &bytes[n..]);
            if self.len == CAPACITY {
                self.write_buffer(CAPACITY)?;
                (self.base, self.len) = (self.base + CAPACITY as u64, 0);
            }
        }
        Ok(())
    }

    /// Writes every byte appended so far to the file (the last block padded with zeros, which the
    /// next bytes overwrite), keeping that block's bytes for the next write.
    pub fn settle(&mut self) -> io::Result<()> {
        if self.len == 0 {
            return Ok(());
        }
        let (s, padded, whole) = (self.start, self.len.next_multiple_of(BLOCK), self.len / BLOCK);
        self.buffer[s + self.len..s + padded].fill(0);
        self.write_buffer(padded)?;
        self.buffer.copy_within(s + whole * BLOCK..s + self.len, s);
        (self.base, self.len) = (self.base + (whole * BLOCK) as u64, self.len - whole * BLOCK);
        Ok(())
    }

    /// Settles and cuts the file to `len` bytes (the bytes appended); returns the file.
    pub fn finish(mut self, len: u64) -> io::Result<File> {
        self.settle()?;
        self.file.set_len(len)?;
        Ok(self.file)
    }

    /// From now on, writes go through the page cache.
    pub fn to_page_cache(&mut self) -> io::Result<()> {
        if self.direct {
            clear_direct(&self.file)?;
            self.direct = false;
        }
        Ok(())
    }

    /// Writes the buffer's first `n` bytes (a multiple of [`BLOCK`]) at `base`; a file system
    /// that refuses the direct write gets it, and every later one, through the page cache.
    fn write_buffer(&mut self, n: usize) -> io::Result<()> {
        match self.write_at_base(n) {
            Err(e) if self.direct && e.raw_os_error() == Some(libc::EINVAL) => {
                self.to_page_cache()?;
                self.write_at_base(n)
            }
            other => other,
        }
    }

    fn write_at_base(&mut self, n: usize) -> io::Result<()> {
        self.file.seek(SeekFrom::Start(self.base))?;
        self.file.write_all(&self.buffer[self.start..self.start + n])
    }
}

/// The open flag for direct writes (none where there is no `O_DIRECT`).
#[cfg(target_os = "linux")]
const DIRECT: i32 = libc::O_DIRECT;
#[cfg(not(target_os = "linux"))]
const DIRECT: i32 = 0;

fn open(path: &Path, flags: i32) -> io::Result<File> {
    let mut options = std::fs::OpenOptions::new();
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut options, flags);
    let _ = flags;
    options.write(true).create(true).truncate(true).open(path)
}

/// Turns `O_DIRECT` off on an open file (Linux lets `F_SETFL` change it).
fn clear_direct(file: &File) -> io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        let fd = file.as_raw_fd();
        // SAFETY: fcntl on a descriptor this `File` owns, with integer arguments only.
        let flags = unsafe { libc::fcntl(fd, libc::F_GETFL) };
        if flags < 0 || unsafe { libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_DIRECT) } < 0 {
            return Err(io::Error::last_os_error());
        }
    }
    let _ = file;
    Ok(())
}
