//! What the page checksums do not cover, checked too: the footer and the indexes before it, and
//! the page headers.
//!
//! - **The footer's digest.** A reader that prunes row groups by their statistics (DuckDB does)
//!   trusts the footer, which no page CRC covers. Every file this crate writes stores, in its
//!   key-value metadata under [`FOOTER_SHA256`], the SHA-256 (hex) of the bytes from the first
//!   column or offset index to the footer (the page indexes, which hold each page's minimum and
//!   maximum) followed by the footer itself serialised without its key-value metadata (thrift's
//!   compact protocol, field by field as the format defines them). A reader re-serialises the
//!   footer it parsed without that field and compares ([`check_footer`]).
//! - **The page headers.** A page's CRC covers its data, not its header (whose sizes, value count
//!   and statistics a reader also trusts). Each column chunk's metadata stores, under
//!   [`HEADERS_CRC32`] in its own key-value metadata, the CRC-32 (hex) of its page headers' bytes
//!   in order; the footer's digest covers that metadata, and the page check compares it.
//!
//! A file of another tool has neither: it is read, its footer counted as unchecked.

use std::fs::File;
use std::os::unix::fs::FileExt;

use polars_parquet_format::thrift::protocol::{TCompactInputProtocol, TCompactOutputProtocol};
use polars_parquet_format::{ColumnMetaData, FileMetaData, KeyValue};
use sha2::{Digest, Sha256};

/// The file-level key of the footer's digest.
pub const FOOTER_SHA256: &str = "csea.footer_sha256";
/// The column-chunk-level key of the CRC-32 of the chunk's page headers.
pub const HEADERS_CRC32: &str = "csea.page_headers_crc32";

/// The digest of a footer: SHA-256 (hex) of `indexes` then `footer`, its thrift bytes without
/// key-value metadata.
pub(crate) fn digest(indexes: &[u8], footer: &[u8]) -> String {
    let mut hash = Sha256::new();
    hash.update(indexes);
    hash.update(footer);
    hash.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// What the footer check found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Footer {
    /// The digest matched.
    Checked,
    /// The file stores no digest (another tool wrote it).
    Unchecked,
}

/// A footer checked: whether against a digest, and the CRC-32 of the page headers each column
/// chunk's metadata stores (by row group, then column).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Checked {
    pub footer: Footer,
    headers: Vec<Vec<Option<u32>>>,
}

impl Checked {
    /// The stored CRC-32 of the page headers of column `c` of row group `g`, if any.
    pub fn headers(&self, g: usize, c: usize) -> Option<u32> {
        self.headers.get(g).and_then(|g| g.get(c)).copied().flatten()
    }
}

/// Checks the footer of `file` (and the indexes before it) against its stored digest: where it
/// fails, what is wrong.
pub fn check_footer(file: &File) -> Result<Checked, FooterFault> {
    let size = file.metadata().map_err(FooterFault::io)?.len();
    let short = || FooterFault::Damaged(format!("the file's {size} bytes hold no parquet footer"));
    let mut end = [0u8; 8];
    (size >= 12).then_some(()).ok_or_else(short)?;
    file.read_exact_at(&mut end, size - 8).map_err(FooterFault::io)?;
    if &end[4..] != b"PAR1" {
        return Err(FooterFault::Damaged(
            "it does not end with the parquet magic bytes PAR1 (cut short?)".into(),
        ));
    }
    let len = u32::from_le_bytes([end[0], end[1], end[2], end[3]]) as u64;
    let start = (size - 8).checked_sub(len).filter(|&s| s >= 4).ok_or_else(short)?;
    let mut bytes = vec![0; len as usize];
    file.read_exact_at(&mut bytes, start).map_err(FooterFault::io)?;
    let mut rest = &bytes[..];
    // The protocol's allocation budget: the structs of a footer of `len` bytes take more memory
    // than its bytes (a list entry of one byte is a struct), but a bounded multiple.
    let budget = (len as usize).saturating_mul(64).saturating_add(1 << 20);
    let mut meta =
        FileMetaData::read_from_in_protocol(&mut TCompactInputProtocol::new(&mut rest, budget))
            .map_err(|e| FooterFault::Damaged(format!("its footer cannot be read: {e}")))?;
    let headers = (meta.row_groups.iter())
        .map(|g| g.columns.iter().map(|c| c.meta_data.as_ref().and_then(stored_crc)).collect())
        .collect();
    let stored = meta.key_value_metadata.iter().flatten().find(|kv| kv.key == FOOTER_SHA256);
    let Some(stored) = stored.and_then(|kv| kv.value.clone()) else {
        return Ok(Checked { footer: Footer::Unchecked, headers });
    };
    let places = meta
        .row_groups
        .iter()
        .flat_map(|g| &g.columns)
        .flat_map(|c| [c.offset_index_offset, c.column_index_offset].into_iter().flatten());
    let from = places.filter(|&p| p >= 4).min().map_or(start, |p| (p as u64).min(start));
    let mut indexes = vec![0; (start - from) as usize];
    file.read_exact_at(&mut indexes, from).map_err(FooterFault::io)?;
    meta.key_value_metadata = None;
    let mut plain = Vec::with_capacity(bytes.len());
    meta.write_to_out_protocol(&mut TCompactOutputProtocol::new(&mut plain))
        .map_err(|e| FooterFault::Damaged(format!("its footer cannot be written again: {e}")))?;
    let computed = digest(&indexes, &plain);
    match computed == stored {
        true => Ok(Checked { footer: Footer::Checked, headers }),
        false => Err(FooterFault::Digest { stored, computed }),
    }
}

/// The CRC-32 of the page headers a column chunk's metadata stores ([`HEADERS_CRC32`]).
fn stored_crc(meta: &ColumnMetaData) -> Option<u32> {
    let kv = meta.key_value_metadata.iter().flatten();
    let value = kv.filter(|kv| kv.key == HEADERS_CRC32).find_map(|kv| kv.value.as_ref())?;
    // A value that is not hex cannot be a CRC: none matches it.
    Some(u32::from_str_radix(value, 16).unwrap_or(0))
}

/// The key-value entry of a column chunk's metadata that stores the CRC-32 of its page headers.
pub(crate) fn headers_entry(crc: u32) -> KeyValue {
    KeyValue { key: HEADERS_CRC32.into(), value: Some(format!("{crc:08x}")) }
}

/// A footer that is not what was written.
#[derive(Debug)]
pub enum FooterFault {
    Io(std::io::Error),
    /// It cannot be found or read.
    Damaged(String),
    /// Its bytes (or the indexes before it) give another digest than the stored one.
    Digest {
        stored: String,
        computed: String,
    },
}

impl FooterFault {
    fn io(e: std::io::Error) -> FooterFault {
        FooterFault::Io(e)
    }
}

impl std::fmt::Display for FooterFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FooterFault::Io(e) => write!(f, "{e}"),
            FooterFault::Damaged(reason) => write!(f, "{reason}"),
            FooterFault::Digest { stored, computed } => write!(
                f,
                "its footer (row-group statistics, offsets and schema) or page indexes fail their \
                 SHA-256 ({FOOTER_SHA256}): stored {}…, its bytes give {}…",
                &stored[..stored.len().min(16)],
                &computed[..computed.len().min(16)]
            ),
        }
    }
}
