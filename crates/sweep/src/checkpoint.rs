//! Checkpoint chunks: where a finished chunk's row group sits in the run's results stream
//! (`.OUT.partial/results.tmp`, the results file being written, row group after row group in chunk
//! order) and the hash of its bytes. The row group is written once, into the results stream; its
//! checkpoint is a few words. A resumed run moves the stream aside (`previous.tmp`), reads each
//! checkpointed row group's column chunks back from it, checks them against the hash, and appends
//! their pages unchanged (nothing is decoded or encoded again).
//!
//! Layout of `chunk-NNNNNNNNNN.bin` (little-endian 64-bit words):
//!
//! | size | content |
//! |---|---|
//! | 8 | magic `CSEACK03` (ASCII) |
//! | 8 | id of the chunk's first design |
//! | 8 | rows n |
//! | 8 | columns k |
//! | 8·k | the length in bytes of each column's chunk (its parquet pages: header, compressed data) |
//! | 8·k | the offset of each column's chunk in the results stream (each is followed there by its column metadata) |
//! | 8 | FNV-1a hash of the column chunks' bytes, back to back |
//! | 8 | FNV-1a hash (over 64-bit words) of everything before it |
//!
//! A checkpoint of the wrong size, magic, range or hash, or whose bytes in the stream are missing,
//! differ from its hash or do not fill their column chunks, does not count: the chunk is recomputed.

use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use polars_buffer::Buffer;

use crate::error::SweepError;
use crate::rowgroup::{ColumnChunks, Layout, RowGroup, back_to_back};

const MAGIC: u64 = u64::from_le_bytes(*b"CSEACK03");

fn hash(bytes: &[u8]) -> u64 {
    let mut words = bytes.chunks_exact(8);
    let step = |h: u64, w: u64| (h ^ w).wrapping_mul(0x0100_0000_01b3);
    let mut h = 0xcbf2_9ce4_8422_2325;
    for w in words.by_ref() {
        h = step(h, u64::from_le_bytes(w.try_into().expect("8 bytes")));
    }
    let rest = words.remainder();
    if !rest.is_empty() {
        let mut last = [0u8; 8];
        last[..rest.len()].copy_from_slice(rest);
        h = step(h, u64::from_le_bytes(last));
    }
    h
}

/// A finished chunk: its designs, its column chunks' lengths, where they start in the results
/// stream, and the hash of their bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Checkpoint {
    pub first: u64,
    pub rows: u64,
    pub lengths: Vec<u64>,
    /// Where each column chunk starts in the results stream.
    pub offsets: Vec<u64>,
    pub hash: u64,
}

impl Checkpoint {
    /// The checkpoint of `chunks` (the row group of designs `first..`), whose column chunks the
    /// results stream holds at `offsets`.
    pub fn of(first: u64, chunks: &ColumnChunks, offsets: Vec<u64>) -> Checkpoint {
        Checkpoint {
            first,
            rows: chunks.rows,
            lengths: chunks.lengths.clone(),
            offsets,
            hash: hash(&chunks.bytes),
        }
    }

    /// Where `chunks`' column chunks sit in `written` (the bytes of the results stream from byte
    /// `start`, as the file writer wrote one row group: each column chunk followed by its column
    /// metadata, of a size the writer does not report), each found and compared byte for byte;
    /// `None` if one is not found (that chunk then gets no checkpoint and a resume recomputes it).
    pub fn locate(chunks: &ColumnChunks, written: &[u8], start: u64) -> Option<Vec<u64>> {
        /// The column metadata between two column chunks is a few hundred bytes at most.
        const SLACK: usize = 1 << 16;
        let mut at = 0;
        let mut from = 0;
        let mut offsets = Vec::with_capacity(chunks.lengths.len());
        for &len in &chunks.lengths {
            let len = usize::try_from(len).ok()?;
            let column = chunks.bytes.get(from..from + len)?;
            let last = written.len().checked_sub(len)?.min(at + SLACK);
            let found = (at..=last).find(|&p| &written[p..p + len] == column)?;
            offsets.push(start + found as u64);
            (at, from) = (found + len, from + len);
        }
        Some(offsets)
    }

    /// The bytes of its file.
    pub fn encode(&self) -> Vec<u8> {
        let k = self.lengths.len() as u64;
        let head = [MAGIC, self.first, self.rows, k].into_iter();
        let words = head.chain(self.lengths.iter().copied()).chain(self.offsets.iter().copied());
        let mut out: Vec<u8> = words.chain([self.hash]).flat_map(u64::to_le_bytes).collect();
        let h = hash(&out);
        out.extend(h.to_le_bytes());
        out
    }

    /// The checkpoint in `bytes`, if it is a whole one of designs `first..first + rows`.
    pub fn decode(bytes: &[u8], first: u64, rows: u64) -> Option<Checkpoint> {
        let word = |i: usize| -> Option<u64> {
            Some(u64::from_le_bytes(bytes.get(8 * i..8 * i + 8)?.try_into().ok()?))
        };
        let body = bytes.len().checked_sub(8)?;
        if [word(0)?, word(1)?, word(2)?] != [MAGIC, first, rows]
            || hash(&bytes[..body]) != u64::from_le_bytes(bytes[body..].try_into().ok()?)
        {
            return None;
        }
        let k = usize::try_from(word(3)?).ok()?;
        if 8usize.checked_mul(k.checked_mul(2)?.checked_add(5)?)? != body {
            return None;
        }
        let lengths: Vec<u64> = (0..k).map(|i| word(4 + i)).collect::<Option<_>>()?;
        let offsets: Vec<u64> = (0..k).map(|i| word(4 + k + i)).collect::<Option<_>>()?;
        Some(Checkpoint { first, rows, lengths, offsets, hash: word(4 + 2 * k)? })
    }

    /// Its column chunks, read from the results stream `stream` and checked against the hash.
    pub fn chunks(&self, stream: &mut (impl Read + Seek)) -> Option<ColumnChunks> {
        let total = self.lengths.iter().try_fold(0u64, |a, &l| a.checked_add(l))?;
        let mut bytes = vec![0; usize::try_from(total).ok()?];
        let mut at = 0;
        for (&offset, &len) in self.offsets.iter().zip(&self.lengths) {
            let len = usize::try_from(len).ok()?;
            stream.seek(SeekFrom::Start(offset)).ok()?;
            stream.read_exact(bytes.get_mut(at..at + len)?).ok()?;
            at += len;
        }
        (hash(&bytes) == self.hash).then(|| ColumnChunks {
            rows: self.rows,
            lengths: self.lengths.clone(),
            bytes,
        })
    }

    /// Its row group of `layout`, read from `stream` (see [`Checkpoint::chunks`]).
    pub fn row_group(&self, stream: &mut (impl Read + Seek), layout: &Layout) -> Option<RowGroup> {
        let chunks = self.chunks(stream)?;
        layout.row_group(Buffer::from(chunks.bytes), &back_to_back(&chunks.lengths), self.rows).ok()
    }
}

/// Writes a checkpoint atomically against a killed process (temporary file, then rename), not
/// synced to disk: a resume checks every chunk's size, hash and pages and recomputes one that did
/// not survive an OS crash.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    crate::atomic::write_unsynced(path, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    fn chunks() -> ColumnChunks {
        ColumnChunks { rows: 3, lengths: vec![5, 0, 6], bytes: b"abcdefghijk".to_vec() }
    }

    /// A results stream holding the chunks after the parquet magic, each followed by some
    /// metadata: at 4, 10 (empty) and 13.
    fn stream() -> Cursor<Vec<u8>> {
        Cursor::new(b"PAR1abcdeMMMMfghijkMMrest".to_vec())
    }

    #[test]
    fn round_trips_and_finds_its_bytes_in_the_stream() {
        let offsets = Checkpoint::locate(&chunks(), &stream().into_inner()[4..], 4).unwrap();
        assert_eq!(offsets, [4, 9, 13]);
        let c = Checkpoint::of(8192, &chunks(), offsets);
        let bytes = c.encode();
        assert_eq!(bytes.len(), 8 * (4 + 2 * 3 + 2), "a few words, whatever the row group's size");
        let back = Checkpoint::decode(&bytes, 8192, 3).unwrap();
        assert_eq!(back, c);
        assert_eq!(back.chunks(&mut stream()), Some(chunks()));
    }

    #[test]
    fn anything_but_a_whole_matching_checkpoint_is_refused() {
        let bytes = Checkpoint::of(8192, &chunks(), vec![4, 9, 13]).encode();
        let decode = |b: &[u8], first, rows| Checkpoint::decode(b, first, rows);
        assert!(decode(&bytes, 0, 3).is_none(), "another chunk's range");
        assert!(decode(&bytes, 8192, 2).is_none(), "another row count");
        assert!(decode(&bytes[..bytes.len() - 8], 8192, 3).is_none(), "truncated");
        for at in [0, 30, 60, bytes.len() - 1] {
            let mut bad = bytes.clone();
            bad[at] ^= 0x10;
            assert!(decode(&bad, 8192, 3).is_none(), "byte {at} flipped");
        }
        assert!(decode(&[], 8192, 0).is_none());
        // The stream's bytes must be there and match the hash.
        let c = decode(&bytes, 8192, 3).unwrap();
        let mut torn = stream();
        torn.get_mut()[6] ^= 1;
        assert!(c.chunks(&mut torn).is_none(), "a changed byte in the stream");
        assert!(c.chunks(&mut Cursor::new(b"PAR1abc".to_vec())).is_none(), "a short stream");
        let moved = Checkpoint { offsets: vec![4, 9, 14], ..c.clone() };
        assert!(moved.chunks(&mut stream()).is_none(), "another offset");
        assert!(
            Checkpoint::locate(&chunks(), b"abcdeMMfghiXk", 0).is_none(),
            "a column not written"
        );
    }
}
