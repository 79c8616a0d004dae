//! Checkpoint chunks: where a finished chunk's row group sits in the run's results stream
//! (`.OUT.partial/results.tmp`, the results file being written, row group after row group in chunk
//! order) and the hash of its bytes. The row group is written once, into the results stream; its
//! checkpoint is a few words, appended to the run's checkpoint journal
//! (`.OUT.partial/checkpoints.log`, [`Journal`]) in one write. A resumed run moves the stream aside
//! (`previous.tmp`), reads the journal's records ([`records`]), reads each checkpointed row
//! group's column chunks back from the old stream, checks them against the hash, and appends their
//! pages unchanged (nothing is decoded or encoded again); it then starts a journal of its own.
//!
//! Layout of one record (little-endian 64-bit words; the journal is records back to back):
//!
//! | size | content |
//! |---|---|
//! | 8 | magic `CSEACK04` (ASCII) |
//! | 8 | id of the chunk's first design |
//! | 8 | rows n |
//! | 8 | columns k |
//! | 8·k | the length in bytes of each column's chunk (its parquet pages: header, compressed data) |
//! | 8·k | the offset of each column's chunk in the results stream (each is followed there by its column metadata) |
//! | 8 | XXH3-64 (seed 0) of the column chunks' bytes, back to back |
//! | 8 | XXH3-64 (seed 0) of everything before it in the record |
//!
//! A record of the wrong magic, size or hash ends the journal (a run killed or an OS crash in the
//! middle of its write leaves at most its last record torn). A checkpoint for other designs than
//! its chunk's, or whose bytes in the stream are missing, differ from its hash, hold a page
//! without its CRC-32 or failing it, or do not fill their column chunks, does not count: the chunk
//! is recomputed.

use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use polars_buffer::Buffer;
use xxhash_rust::xxh3::{Xxh3, xxh3_64};

use csea_parquet::{ColumnChunks, Layout, RowGroup, Serialized, back_to_back};
use csea_results::ResultsError;

const MAGIC: u64 = u64::from_le_bytes(*b"CSEACK04");

fn hash(bytes: &[u8]) -> u64 {
    xxh3_64(bytes)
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
    /// The checkpoint of `group` (the row group of designs `first..`, serialised), whose column
    /// chunks the results stream holds from `offsets` (as the file stream that appended it
    /// returned them).
    pub fn placed(first: u64, group: &Serialized, offsets: Vec<u64>) -> Checkpoint {
        let mut h = Xxh3::new();
        for piece in group.chunks.iter().flat_map(|c| c.pieces()) {
            h.update(piece);
        }
        let lengths = group.chunks.iter().map(|c| c.len()).collect();
        Checkpoint { first, rows: group.rows, lengths, offsets, hash: h.digest() }
    }

    /// Its record's bytes.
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
        let (record, len) = Checkpoint::read(bytes)?;
        (len == bytes.len() && record.first == first && record.rows == rows).then_some(record)
    }

    /// The whole record at the start of `bytes`, and its length in bytes.
    fn read(bytes: &[u8]) -> Option<(Checkpoint, usize)> {
        let word = |i: usize| -> Option<u64> {
            Some(u64::from_le_bytes(bytes.get(8 * i..8 * i + 8)?.try_into().ok()?))
        };
        if word(0)? != MAGIC {
            return None;
        }
        let k = usize::try_from(word(3)?).ok()?;
        let body = 8usize.checked_mul(k.checked_mul(2)?.checked_add(5)?)?;
        if hash(bytes.get(..body)?) != word(body / 8)? {
            return None;
        }
        let lengths: Vec<u64> = (0..k).map(|i| word(4 + i)).collect::<Option<_>>()?;
        let offsets: Vec<u64> = (0..k).map(|i| word(4 + k + i)).collect::<Option<_>>()?;
        let (first, rows, hash) = (word(1)?, word(2)?, word(4 + 2 * k)?);
        Some((Checkpoint { first, rows, lengths, offsets, hash }, body + 8))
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

    /// Its row group of `layout`, read from `stream` (see [`Checkpoint::chunks`]), every page
    /// with its CRC-32 and passing it.
    pub fn row_group(&self, stream: &mut (impl Read + Seek), layout: &Layout) -> Option<RowGroup> {
        let chunks = self.chunks(stream)?;
        let spans = back_to_back(&chunks.lengths);
        let pages_hold = spans.iter().all(|&(start, len)| {
            let chunk = &chunks.bytes[start as usize..(start + len) as usize];
            // The chunk's hash above covers its page headers too.
            csea_parquet::check_chunk(chunk, start, None).is_ok_and(|p| p.unchecked == 0)
        });
        pages_hold.then_some(())?;
        layout.row_group(Buffer::from(chunks.bytes), &spans, self.rows).ok()
    }
}

/// The whole records at the start of a journal's `bytes`, in order: the first record that is
/// torn or damaged ends it.
pub fn records(mut bytes: &[u8]) -> Vec<Checkpoint> {
    let mut out = Vec::new();
    while let Some((record, len)) = Checkpoint::read(bytes) {
        out.push(record);
        bytes = &bytes[len..];
    }
    out
}

/// A run's checkpoint journal: its records appended one write each, not synced to disk (a resume
/// checks every chunk's hash and pages, and recomputes one that did not survive an OS crash).
pub struct Journal {
    file: std::fs::File,
    path: PathBuf,
}

impl Journal {
    /// A new, empty journal at `path` (an earlier one there is replaced).
    pub fn create(path: &Path) -> Result<Journal, ResultsError> {
        let file = csea_results::atomic::journal(path)?;
        Ok(Journal { file, path: path.to_path_buf() })
    }

    /// Appends `record` in one write.
    pub fn append(&mut self, record: &Checkpoint) -> Result<(), ResultsError> {
        let path = self.path.clone();
        let io = |source| ResultsError::Io { action: "writing", path, source };
        self.file.write_all(&record.encode()).map_err(io)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    impl Checkpoint {
        /// The checkpoint of `chunks` (the row group of designs `first..`), whose column chunks
        /// a results stream holds at `offsets`.
        fn of(first: u64, chunks: &ColumnChunks, offsets: Vec<u64>) -> Checkpoint {
            Checkpoint {
                first,
                rows: chunks.rows,
                lengths: chunks.lengths.clone(),
                offsets,
                hash: hash(&chunks.bytes),
            }
        }
    }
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
    fn the_hash_of_pieces_is_the_hash_of_their_bytes_back_to_back() {
        let bytes: Vec<u8> = (0..3000u32).map(|i| (i.wrapping_mul(37) % 251) as u8).collect();
        let whole = hash(&bytes);
        // XXH3-64 of the empty input, seed 0 (the algorithm's published test vector).
        assert_eq!(hash(&[]), 0x2d06_8005_38d3_94c2);
        for cuts in [vec![0, 61], vec![3, 5, 8, 9, 300], vec![1, 2, 3, 4, 5, 6, 7, 2999], vec![16]]
        {
            let mut h = Xxh3::new();
            let mut from = 0;
            for &c in cuts.iter().chain([&3000]) {
                h.update(&bytes[from..c.max(from)]);
                from = c.max(from);
            }
            assert_eq!(h.digest(), whole, "cut at {cuts:?}");
        }
    }

    #[test]
    fn a_journal_is_read_up_to_its_first_torn_or_damaged_record() {
        let a = Checkpoint::of(0, &chunks(), vec![4, 9, 13]);
        let b = Checkpoint::of(8192, &chunks(), vec![20, 25, 29]);
        let c = Checkpoint::of(16384, &chunks(), vec![40, 45, 49]);
        let log: Vec<u8> = [&a, &b, &c].iter().flat_map(|r| r.encode()).collect();
        assert_eq!(records(&log), [a.clone(), b.clone(), c.clone()]);
        let one = a.encode().len();
        assert_eq!(records(&log[..3 * one - 1]), [a.clone(), b.clone()], "the last record torn");
        assert_eq!(
            records(&log[..one + 8]),
            std::slice::from_ref(&a),
            "a record's first word alone"
        );
        let mut damaged = log.clone();
        damaged[one + 40] ^= 4;
        assert_eq!(
            records(&damaged),
            std::slice::from_ref(&a),
            "a flipped byte in the second record"
        );
        assert!(records(&[]).is_empty() && records(&[0; 64]).is_empty());
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("checkpoints.log");
        std::fs::write(&path, b"an earlier run's").unwrap();
        let mut journal = Journal::create(&path).unwrap();
        journal.append(&a).unwrap();
        journal.append(&b).unwrap();
        assert_eq!(records(&std::fs::read(&path).unwrap()), [a, b], "replaced, then appended");
    }

    #[test]
    fn round_trips() {
        let c = Checkpoint::of(8192, &chunks(), vec![4, 9, 13]);
        let bytes = c.encode();
        assert_eq!(bytes.len(), 8 * (4 + 2 * 3 + 2), "a few words, whatever the row group's size");
        let back = Checkpoint::decode(&bytes, 8192, 3).unwrap();
        assert_eq!(back, c);
        assert_eq!(back.chunks(&mut stream()), Some(chunks()));
    }

    /// Two row groups of a results-like table written by the file writer into memory, with the
    /// encoder, the bytes written for each and where its column chunks start.
    /// A row group, where its bytes start, its bytes and where its column chunks start.
    type Written = (RowGroup, u64, Vec<u8>, Vec<u64>);

    fn written() -> (csea_results::encode::Encoder, Vec<Written>) {
        use polars::prelude::*;
        let df = |from: u32| {
            let rows = 5000;
            let v: Vec<Option<f64>> =
                (from..from + rows).map(|i| (i % 7 != 0).then_some(f64::from(i) * 0.1)).collect();
            let columns = vec![
                Column::new("design".into(), (0..u64::from(rows)).collect::<Vec<u64>>()),
                Column::new("m2".into(), vec![0.01f64; rows as usize]),
                Column::new("v_max".into(), v),
            ];
            DataFrame::new(rows as usize, columns).unwrap()
        };
        let first = df(0);
        let sink = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        struct Tee(std::sync::Arc<std::sync::Mutex<Vec<u8>>>);
        impl std::io::Write for Tee {
            fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
                self.0.lock().unwrap().extend_from_slice(buf);
                Ok(buf.len())
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Ok(())
            }
        }
        let path = std::path::Path::new("t");
        let mut w =
            csea_results::table::TableWriter::new(Tee(sink.clone()), path, first.schema(), vec![])
                .unwrap();
        let encoder = w.encoder().clone();
        let mut groups = Vec::new();
        for from in [0, 5000] {
            let group = encoder.encode(&df(from)).unwrap();
            let at = sink.lock().unwrap().len();
            let offsets = w.append(&group).unwrap();
            let bytes = sink.lock().unwrap()[at..].to_vec();
            groups.push((group, at as u64, bytes, offsets));
        }
        (encoder, groups)
    }

    #[test]
    fn a_row_groups_column_chunks_are_where_the_writer_put_them() {
        let (encoder, groups) = written();
        for (i, (group, at, bytes, offsets)) in groups.iter().enumerate() {
            let serialized = encoder.layout().serialize(group).unwrap();
            let c = Checkpoint::placed(8192 * i as u64, &serialized, offsets.clone());
            assert_eq!(c.rows, 5000);
            // The column chunks it points at are those a file writer writes of the row group,
            // byte for byte, and the hash is that of their bytes read back.
            let mut stream = vec![0; *at as usize];
            stream.extend_from_slice(bytes);
            let chunks = c.chunks(&mut Cursor::new(stream.clone())).unwrap();
            assert_eq!(chunks, encoder.layout().column_chunks(group).unwrap(), "row group {i}");
            assert!(c.offsets.windows(2).all(|w| w[0] < w[1]) && c.offsets[0] >= *at);
            let mut stream = Cursor::new(stream);
            assert!(c.row_group(&mut stream, encoder.layout()).is_some(), "row group {i}");
            let shifted =
                Checkpoint { offsets: c.offsets.iter().map(|o| o + 1).collect(), ..c.clone() };
            assert!(shifted.chunks(&mut stream).is_none(), "row group {i}: another place");
            // A byte of the last column's last page flipped, and the hash made to match: the
            // page's CRC-32 still refuses it.
            let last = (c.offsets[2] + c.lengths[2] - 4) as usize;
            stream.get_mut()[last] ^= 1;
            let bytes: Vec<u8> = (c.offsets.iter().zip(&c.lengths))
                .flat_map(|(&o, &l)| stream.get_ref()[o as usize..(o + l) as usize].to_vec())
                .collect();
            let forged = Checkpoint { hash: hash(&bytes), ..c };
            assert!(forged.chunks(&mut stream).is_some(), "the forged hash matches");
            assert!(forged.row_group(&mut stream, encoder.layout()).is_none(), "row group {i}");
        }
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
    }
}
