//! Checkpoint chunks: the encoded row group of one chunk of designs, its column chunks byte for
//! byte as the results file holds them, written once and read back only by a resumed run, which
//! appends the row group's pages unchanged (nothing is decoded or encoded again). A chunk's
//! checkpoint is the size of its row group in the results file plus 8 bytes per column and 40.
//!
//! Layout of `chunk-NNNNNNNNNN.bin` (little-endian 64-bit words, then bytes):
//!
//! | size | content |
//! |---|---|
//! | 8 | magic `CSEACK02` (ASCII) |
//! | 8 | id of the chunk's first design |
//! | 8 | rows n |
//! | 8 | columns k |
//! | 8·k | the length in bytes of each column's chunk |
//! | Σ lengths | the column chunks: each column's parquet pages (page header, compressed data), back to back |
//! | 8 | FNV-1a hash (over 64-bit words, the last one zero-padded) of everything before it |
//!
//! A file of the wrong size, magic, range or hash, or whose pages do not fill their column
//! chunks, is not a checkpoint: the chunk is recomputed.

use std::path::Path;

use polars_buffer::Buffer;

use crate::error::SweepError;
use crate::rowgroup::{ColumnChunks, Layout, RowGroup, back_to_back};

const MAGIC: u64 = u64::from_le_bytes(*b"CSEACK02");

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

/// The bytes of the checkpoint of the chunk whose first design is `first`.
pub fn encode(first: u64, chunks: &ColumnChunks) -> Vec<u8> {
    let k = chunks.lengths.len();
    let mut out = Vec::with_capacity(40 + 8 * k + chunks.bytes.len());
    for w in [MAGIC, first, chunks.rows, k as u64].into_iter().chain(chunks.lengths.iter().copied())
    {
        out.extend(w.to_le_bytes());
    }
    out.extend(&chunks.bytes);
    let h = hash(&out);
    out.extend(h.to_le_bytes());
    out
}

/// The column chunks in checkpoint `bytes`, if it is a whole checkpoint of designs
/// `first..first + rows`.
pub fn decode(bytes: &[u8], first: u64, rows: u64) -> Option<ColumnChunks> {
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
    let lengths: Vec<u64> = (0..k).map(|i| word(4 + i)).collect::<Option<_>>()?;
    let data = 8usize.checked_mul(4 + k)?;
    let total = lengths.iter().try_fold(0u64, |a, &l| a.checked_add(l))?;
    if data.checked_add(usize::try_from(total).ok()?)? != body {
        return None;
    }
    Some(ColumnChunks { rows, lengths, bytes: bytes[data..body].to_vec() })
}

/// Writes a checkpoint atomically against a killed process (temporary file, then rename), not
/// synced to disk: a resume checks every chunk's size, hash and pages and recomputes one that did
/// not survive an OS crash.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    crate::atomic::write_unsynced(path, bytes)
}

/// Reads the checkpoint of designs `first..first + rows` as a row group of `layout`; `None` if the
/// file is missing or not a whole checkpoint of exactly those designs.
pub fn read(path: &Path, first: u64, rows: u64, layout: &Layout) -> Option<RowGroup> {
    let chunks = decode(&std::fs::read(path).ok()?, first, rows)?;
    layout.row_group(Buffer::from(chunks.bytes), &back_to_back(&chunks.lengths), rows).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chunks() -> ColumnChunks {
        ColumnChunks { rows: 3, lengths: vec![5, 0, 6], bytes: b"abcdefghijk".to_vec() }
    }

    #[test]
    fn round_trips_byte_for_byte() {
        let bytes = encode(8192, &chunks());
        assert_eq!(bytes.len(), 40 + 8 * 3 + 11);
        assert_eq!(decode(&bytes, 8192, 3), Some(chunks()));
    }

    #[test]
    fn anything_but_a_whole_matching_checkpoint_is_refused() {
        let bytes = encode(8192, &chunks());
        assert!(decode(&bytes, 0, 3).is_none(), "another chunk's range");
        assert!(decode(&bytes, 8192, 2).is_none(), "another row count");
        assert!(decode(&bytes[..bytes.len() - 8], 8192, 3).is_none(), "truncated");
        for at in [0, 30, 60, bytes.len() - 1] {
            let mut bad = bytes.clone();
            bad[at] ^= 0x10;
            assert!(decode(&bad, 8192, 3).is_none(), "byte {at} flipped");
        }
        assert!(decode(&[], 8192, 0).is_none());
    }
}
