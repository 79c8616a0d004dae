//! Every page against its CRC-32: the Parquet format's page checksum (the page header's `crc`, a
//! CRC-32 as zlib computes it, over the page's bytes as stored, after compression), checked for
//! the column chunks a reader reads. A page whose header has no `crc` (a file another tool wrote)
//! is counted as unchecked, not refused.

use std::fmt;
use std::fs::File;
use std::io::Write;
use std::os::unix::fs::FileExt;

use rayon::prelude::*;

use crate::footer::{Checked, Footer, FooterFault, check_footer};

use polars_parquet::parquet::error::{ParquetError, ParquetResult};
use polars_parquet::parquet::metadata::FileMetadata;
use polars_parquet_format::PageHeader;
use polars_parquet_format::thrift::protocol::{TCompactInputProtocol, TCompactOutputProtocol};

/// The CRC-32 of `bytes` (the polynomial of zlib, gzip and PNG; the one Parquet's page checksum
/// names).
pub fn crc32(bytes: &[u8]) -> u32 {
    crc32fast::hash(bytes)
}

/// The page header at the start of `bytes` and the bytes it takes.
pub fn read_header(bytes: &[u8]) -> ParquetResult<(PageHeader, usize)> {
    let mut rest = bytes;
    let len = rest.len();
    let header = PageHeader::read_from_in_protocol(&mut TCompactInputProtocol::new(&mut rest, len))
        .map_err(ParquetError::from)?;
    Ok((header, len - rest.len()))
}

/// Writes `header` to `out` (thrift's compact protocol, as a parquet file stores it).
pub(crate) fn write_header(out: &mut impl Write, header: &PageHeader) -> ParquetResult<usize> {
    Ok(header.write_to_out_protocol(&mut TCompactOutputProtocol::new(out))?)
}

/// How many pages were checked against their CRC, and how many had none to check.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct Pages {
    pub checked: u64,
    pub unchecked: u64,
    /// Files whose footer stores no digest to check it by ([`crate::footer`]).
    pub footers_unchecked: u64,
}

impl std::ops::AddAssign for Pages {
    fn add_assign(&mut self, other: Pages) {
        self.checked += other.checked;
        self.unchecked += other.unchecked;
        self.footers_unchecked += other.footers_unchecked;
    }
}

/// A page of a column chunk that is not what its header says, or a header that is not what was
/// written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Fault {
    /// The CRC-32 of its page headers differs from the one its column metadata stores
    /// ([`crate::footer::HEADERS_CRC32`]).
    Headers { offset: u64, stored: u32, computed: u32 },
    /// Its bytes' CRC-32 differs from the one its header stores.
    Crc { page: usize, offset: u64, stored: u32, computed: u32 },
    /// Its header cannot be read, or its bytes run past the column chunk.
    Header { page: usize, offset: u64, reason: String },
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::Crc { page, offset, stored, computed } => write!(
                f,
                "page {page} (at byte {offset}) fails its CRC-32: stored {stored:08x}, its bytes \
                 give {computed:08x}"
            ),
            Fault::Headers { offset, stored, computed } => write!(
                f,
                "the page headers of the column chunk at byte {offset} fail their CRC-32: stored \
                 {stored:08x}, their bytes give {computed:08x}"
            ),
            Fault::Header { page, offset, reason } => {
                write!(f, "page {page} (at byte {offset}) has no readable header: {reason}")
            }
        }
    }
}

/// Checks the pages of the column chunk `bytes`, which starts at byte `offset` of its file, each
/// against its CRC-32, and its page headers against `headers`, the CRC-32 of their bytes its
/// column metadata stores (if it stores one).
pub fn check_chunk(bytes: &[u8], offset: u64, headers: Option<u32>) -> Result<Pages, Fault> {
    let mut pages = Pages::default();
    let mut at = 0;
    let mut page = 0;
    let mut header_crc = crc32fast::Hasher::new();
    while at < bytes.len() {
        let here = offset + at as u64;
        let bad = |reason: String| Fault::Header { page, offset: here, reason };
        let (header, size) = read_header(&bytes[at..]).map_err(|e| bad(e.to_string()))?;
        header_crc.update(&bytes[at..at + size]);
        let len = usize::try_from(header.compressed_page_size)
            .map_err(|_| bad(format!("a page of {} bytes", header.compressed_page_size)))?;
        let start = at + size;
        let data = bytes
            .get(start..start.saturating_add(len))
            .ok_or_else(|| bad(format!("its {len} bytes run past the column chunk")))?;
        match header.crc {
            Some(stored) => {
                let computed = crc32(data);
                if computed != stored as u32 {
                    return Err(Fault::Crc { page, offset: here, stored: stored as u32, computed });
                }
                pages.checked += 1;
            }
            None => pages.unchecked += 1,
        }
        at = start + len;
        page += 1;
    }
    let computed = header_crc.finalize();
    match headers {
        Some(stored) if stored != computed => Err(Fault::Headers { offset, stored, computed }),
        _ => Ok(pages),
    }
}

/// A column chunk of a file with a page that is not what its header says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Corrupt {
    pub row_group: usize,
    /// The column's name (its path in the schema).
    pub column: String,
    /// The row group's first row in the file, and its rows.
    pub first_row: u64,
    pub rows: u64,
    pub fault: Fault,
}

/// Why the pages of a file could not be checked.
#[derive(Debug)]
pub enum CheckError {
    Io(std::io::Error),
    Corrupt(Corrupt),
    /// The footer (or the page indexes before it) is not what was written.
    Footer(FooterFault),
}

impl CheckError {
    /// Whether the error is in the user's input: a file that is not what was written is (exit
    /// code 2, as every corrupted file); a failure to read it is not.
    pub fn is_input(&self) -> bool {
        !matches!(self, CheckError::Io(_))
    }
}

/// Checks every page of columns `columns` (indices of the schema's leaves; every column if
/// `None`) in every row group of `file`, whose footer is `meta`: the row groups in parallel
/// (rayon), each read into a buffer of its thread (so memory stays that of a few row groups
/// whatever the file's size). Of several corrupted chunks, the first in the file's order is named.
pub fn check_file(
    file: &File,
    meta: &FileMetadata,
    columns: Option<&[usize]>,
) -> Result<Pages, CheckError> {
    check_file_on(file, meta, columns, true)
}

/// [`check_file`] on the calling thread alone: a check beside other work that has the other
/// cores.
pub fn check_file_sequential(
    file: &File,
    meta: &FileMetadata,
    columns: Option<&[usize]>,
) -> Result<Pages, CheckError> {
    check_file_on(file, meta, columns, false)
}

fn check_file_on(
    file: &File,
    meta: &FileMetadata,
    columns: Option<&[usize]>,
    parallel: bool,
) -> Result<Pages, CheckError> {
    let size = file.metadata().map_err(CheckError::Io)?.len();
    let headers = &match check_footer(file) {
        Ok(checked) => checked,
        Err(FooterFault::Io(e)) => return Err(CheckError::Io(e)),
        Err(fault) => return Err(CheckError::Footer(fault)),
    };
    let mut first_rows = Vec::with_capacity(meta.row_groups.len());
    let mut first_row = 0;
    for group in &meta.row_groups {
        first_rows.push(first_row);
        first_row += group.num_rows() as u64;
    }
    let check = |buffer: &mut Vec<u8>, g: usize| {
        Group { file, size, meta, headers, g, first_row: first_rows[g] }.check(columns, buffer)
    };
    let groups = 0..meta.row_groups.len();
    let checked: Vec<Result<Pages, CheckError>> = match parallel {
        true => groups.into_par_iter().map_init(Vec::new, check).collect(),
        false => {
            let mut buffer = Vec::new();
            groups.map(|g| check(&mut buffer, g)).collect()
        }
    };
    let footers_unchecked = u64::from(headers.footer == Footer::Unchecked);
    let mut pages = Pages { footers_unchecked, ..Pages::default() };
    for c in checked {
        pages += c?;
    }
    Ok(pages)
}

/// Row group `g` of a file of `size` bytes whose footer is `meta`, its first row `first_row`.
struct Group<'a> {
    file: &'a File,
    size: u64,
    meta: &'a FileMetadata,
    headers: &'a Checked,
    g: usize,
    first_row: u64,
}

impl Group<'_> {
    fn corrupt(&self, c: usize, fault: Fault) -> CheckError {
        let group = &self.meta.row_groups[self.g];
        CheckError::Corrupt(Corrupt {
            row_group: self.g,
            column: group.parquet_columns()[c].descriptor().path_in_schema.join("."),
            first_row: self.first_row,
            rows: group.num_rows() as u64,
            fault,
        })
    }

    /// Its chunks of `columns` checked, read into `buffer`: in one read where they fill most of
    /// the row group's bytes, else one read each.
    fn check(&self, columns: Option<&[usize]>, buffer: &mut Vec<u8>) -> Result<Pages, CheckError> {
        let chunks = self.meta.row_groups[self.g].parquet_columns();
        let all: Vec<usize> = (0..chunks.len()).collect();
        let wanted: Vec<usize> =
            columns.unwrap_or(&all).iter().copied().filter(|&c| c < chunks.len()).collect();
        if let Some(&c) = wanted.iter().find(|&&c| chunks[c].byte_range().end > self.size) {
            let range = chunks[c].byte_range();
            let reason = format!(
                "its column chunk ends at byte {}, past the file's {}",
                range.end, self.size
            );
            return Err(self.corrupt(c, Fault::Header { page: 0, offset: range.start, reason }));
        }
        let (Some(start), Some(end)) = (
            wanted.iter().map(|&c| chunks[c].byte_range().start).min(),
            wanted.iter().map(|&c| chunks[c].byte_range().end).max(),
        ) else {
            return Ok(Pages::default());
        };
        let bytes: u64 =
            wanted.iter().map(|&c| chunks[c].byte_range()).map(|r| r.end - r.start).sum();
        let read = |buffer: &mut Vec<u8>, from: u64, to: u64| {
            buffer.resize((to - from) as usize, 0);
            self.file.read_exact_at(buffer, from).map_err(CheckError::Io)
        };
        let whole = 2 * bytes >= end - start;
        if whole {
            read(buffer, start, end)?;
        }
        let mut pages = Pages::default();
        for c in wanted {
            let range = chunks[c].byte_range();
            let at = match whole {
                true => (range.start - start) as usize,
                false => {
                    read(buffer, range.start, range.end)?;
                    0
                }
            };
            let chunk = &buffer[at..at + (range.end - range.start) as usize];
            let headers = self.headers.headers(self.g, c);
            pages +=
                check_chunk(chunk, range.start, headers).map_err(|fault| self.corrupt(c, fault))?;
        }
        Ok(pages)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use polars_parquet_format::{DataPageHeader, Encoding, PageType};

    /// A column chunk of two plain pages of `values` bytes each (`crc`: whether each header
    /// stores its CRC-32), as bytes.
    fn chunk(values: &[&[u8]], crc: bool) -> Vec<u8> {
        let mut out = Vec::new();
        for v in values {
            let header = PageHeader {
                type_: PageType::DATA_PAGE,
                uncompressed_page_size: v.len() as i32,
                compressed_page_size: v.len() as i32,
                crc: crc.then(|| crc32(v) as i32),
                data_page_header: Some(DataPageHeader {
                    num_values: 1,
                    encoding: Encoding::PLAIN,
                    definition_level_encoding: Encoding::RLE,
                    repetition_level_encoding: Encoding::RLE,
                    statistics: None,
                }),
                index_page_header: None,
                dictionary_page_header: None,
                data_page_header_v2: None,
            };
            write_header(&mut out, &header).unwrap();
            out.extend_from_slice(v);
        }
        out
    }

    #[test]
    fn the_crc_is_zlibs() {
        // The check value of CRC-32/ISO-HDLC (zlib's crc32), from the catalogue of parametrised
        // CRC algorithms: the CRC of the ASCII digits "123456789".
        assert_eq!(crc32(b"123456789"), 0xcbf4_3926);
    }

    #[test]
    fn a_flipped_bit_in_a_page_is_named_and_pages_without_a_crc_are_counted() {
        let (a, b): (&[u8], &[u8]) = (b"first page bytes", b"second page bytes");
        let good = chunk(&[a, b], true);
        assert_eq!(
            check_chunk(&good, 100, None),
            Ok(Pages { checked: 2, unchecked: 0, footers_unchecked: 0 })
        );
        // One bit of the second page's last byte flipped.
        let mut bad = good.clone();
        *bad.last_mut().unwrap() ^= 0x10;
        let second = (good.len() - b.len()) as u64;
        match check_chunk(&bad, 100, None) {
            Err(Fault::Crc { page: 1, offset, stored, computed }) => {
                assert!(offset < 100 + second && offset > 100, "{offset}");
                assert_eq!(stored, crc32(b));
                assert_ne!(stored, computed);
            }
            other => panic!("{other:?}"),
        }
        let unchecked = chunk(&[a, b], false);
        assert_eq!(
            check_chunk(&unchecked, 0, None),
            Ok(Pages { checked: 0, unchecked: 2, footers_unchecked: 0 })
        );
        // A chunk cut short: its last page runs past it.
        assert!(matches!(
            check_chunk(&good[..good.len() - 1], 0, None),
            Err(Fault::Header { page: 1, .. })
        ));
    }
}
