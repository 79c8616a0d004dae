//! A parquet file written row group by row group, every page with its CRC-32.
//!
//! It is the file polars' writer writes (the same pages, the column metadata after each column
//! chunk, the column and offset indexes, the footer), with each page header's `crc` set
//! ([`crate::pages`]). The footer's schema, version and column orders are those polars' writer
//! gives the same columns; the key-value metadata and `created_by` are the caller's.

use std::io::Write;

use polars_parquet::parquet::error::{ParquetError, ParquetResult};
use polars_parquet::parquet::write::{ColumnOffsetsMetadata, FileWriter, Version, WriteOptions};
use polars_parquet_format::thrift::protocol::TCompactOutputProtocol;
use polars_parquet_format::{
    BoundaryOrder, ColumnChunk, ColumnIndex, FileMetaData, KeyValue, OffsetIndex, PageLocation,
    RowGroup as GroupMeta,
};

use crate::footer::FOOTER_SHA256;
use crate::pages::{Chunk, Layout, PageSpot, RowGroup, Serialized};

/// The magic bytes a parquet file starts and ends with.
const MAGIC: &[u8; 4] = b"PAR1";

/// A parquet file being written to a sink: `PAR1`, row groups as they are appended, and the
/// footer when it is finished.
pub struct FileStream<W: Write> {
    sink: W,
    layout: Layout,
    /// Bytes written so far (0 before the first row group: the magic is written with it).
    offset: u64,
    /// The footer's fields, its row groups aside (in `groups`).
    footer: FileMetaData,
    /// Each row group's entry in the footer, serialised as it is appended.
    groups: Vec<GroupBytes>,
    /// The column index (if every data page has statistics) and offset index of each column
    /// chunk written, row group after row group, serialised as they come: written after the last
    /// row group.
    indexes: Vec<(Option<Vec<u8>>, Vec<u8>)>,
}

impl<W: Write> FileStream<W> {
    /// A file of the columns of `layout` on `sink`, its footer naming `created_by`.
    pub fn new(sink: W, layout: Layout, created_by: &str) -> ParquetResult<FileStream<W>> {
        // The footer of the same columns with no row group, as polars' writer writes it.
        let options = WriteOptions { write_statistics: false, version: Version::V1 };
        let mut empty =
            FileWriter::new(Vec::new(), layout.schema().clone(), options, Some(created_by.into()));
        empty.end(None)?;
        let (_, footer) = empty.into_inner_and_metadata();
        Ok(FileStream { sink, layout, offset: 0, footer, groups: Vec::new(), indexes: Vec::new() })
    }

    /// The columns of this file.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    fn put(&mut self, bytes: &[u8]) -> ParquetResult<()> {
        self.sink.write_all(bytes)?;
        self.offset += bytes.len() as u64;
        Ok(())
    }

    /// Appends `group` as one row group (an empty one writes nothing); where each of its column
    /// chunks starts in the file.
    pub fn append(&mut self, group: &RowGroup) -> ParquetResult<Vec<u64>> {
        if group.rows == 0 {
            return Ok(Vec::new());
        }
        let serialized = self.layout.serialize(group)?;
        self.append_serialized(&serialized)
    }

    /// Appends `group`, serialised by [`Layout::serialize`] of this file's layout (or column by
    /// column by layouts of its columns), as one row group; where each of its column chunks
    /// starts in the file.
    pub fn append_serialized(&mut self, group: &Serialized) -> ParquetResult<Vec<u64>> {
        if group.rows == 0 {
            return Ok(Vec::new());
        }
        if group.chunks.len() != self.layout.schema().columns().len() {
            return Err(ParquetError::OutOfSpec(format!(
                "{} column chunks for a file of {} columns",
                group.chunks.len(),
                self.layout.schema().columns().len()
            )));
        }
        if self.offset == 0 {
            self.put(MAGIC)?;
        }
        let mut columns = Vec::with_capacity(group.chunks.len());
        let mut entries = Vec::with_capacity(group.chunks.len());
        let mut starts = Vec::with_capacity(group.chunks.len());
        // The column metadata after each chunk, serialised here and written with the chunk.
        let mut meta_bytes = Vec::new();
        for chunk in &group.chunks {
            let Chunk { head, body, meta, pages } = chunk.as_ref();
            let base = self.offset;
            starts.push(base);
            self.put(head)?;
            self.put(body)?;
            let mut meta = meta.clone();
            meta.data_page_offset += base as i64;
            meta.dictionary_page_offset = meta.dictionary_page_offset.map(|o| o + base as i64);
            meta_bytes.clear();
            meta.write_to_out_protocol(&mut TCompactOutputProtocol::new(&mut meta_bytes))?;
            self.put(&meta_bytes)?;
            let column = column_index(pages)
                .map(|index| thrift(|p| index.write_to_out_protocol(p)))
                .transpose()?;
            let offsets = offset_index(pages, base)?;
            self.indexes.push((column, thrift(|p| offsets.write_to_out_protocol(p))?));
            let column = ColumnChunk {
                file_path: None,
                file_offset: meta.data_page_offset + meta.total_compressed_size,
                meta_data: Some(meta),
                offset_index_offset: None,
                offset_index_length: None,
                column_index_offset: None,
                column_index_length: None,
                crypto_metadata: None,
                encrypted_column_metadata: None,
            };
            let mut entry = thrift(|p| column.write_to_out_protocol(p))?;
            // The struct's stop byte goes: its index fields follow when the file is finished.
            (entry.pop() == Some(0)).then_some(()).ok_or_else(|| oos("a column chunk's entry"))?;
            entries.push(entry);
            columns.push(column);
        }
        let file_offset = columns
            .first()
            .and_then(|c| ColumnOffsetsMetadata::from_column_chunk(c).calc_row_group_file_offset());
        let metas = || columns.iter().filter_map(|c| c.meta_data.as_ref());
        let total_byte_size = metas().map(|m| m.total_uncompressed_size).sum();
        let total_compressed_size = Some(metas().map(|m| m.total_compressed_size).sum());
        let ordinal = self.groups.len().try_into().ok();
        let meta = GroupMeta {
            total_byte_size,
            total_compressed_size,
            num_rows: group.rows as i64,
            sorting_columns: None,
            file_offset,
            ordinal,
            columns: Vec::new(),
        };
        // Its fields after the list of column chunks (serialised here with an empty list).
        let rest = thrift(|p| meta.write_to_out_protocol(p))?;
        let rest = rest.strip_prefix(&[0x19, 0x0c]).ok_or_else(|| oos("a row group's entry"))?;
        let rows = group.rows as i64;
        self.groups.push(GroupBytes { rows, columns: entries, rest: rest.to_vec() });
        Ok(starts)
    }

    /// Writes the column indexes, the offset indexes and the footer with `key_value` metadata;
    /// the sink back.
    pub fn finish(mut self, key_value: Vec<(String, String)>) -> ParquetResult<W> {
        if self.offset == 0 {
            self.put(MAGIC)?;
        }
        let indexes = std::mem::take(&mut self.indexes);
        // The indexes and the footer are gathered here and written at once; each column chunk's
        // entry gets the place of its offset index and column index.
        let mut tail = Vec::new();
        let mut places = vec![[None; 2]; indexes.len()];
        for ((column, _), place) in indexes.iter().zip(&mut places) {
            if let Some(index) = column {
                place[1] = Some((self.offset + tail.len() as u64, index.len() as u64));
                tail.extend_from_slice(index);
            }
        }
        for ((_, offsets), place) in indexes.iter().zip(&mut places) {
            place[0] = Some((self.offset + tail.len() as u64, offsets.len() as u64));
            tail.extend_from_slice(offsets);
        }
        self.footer.num_rows = self.groups.iter().map(|g| g.rows).sum();
        // The footer's digest (`crate::footer`): the indexes, then the footer without its
        // key-value metadata.
        self.footer.key_value_metadata = None;
        let mut plain = Vec::new();
        self.footer_bytes(&places, &mut plain)?;
        let digest = crate::footer::digest(&tail, &plain);
        let mut kv: Vec<KeyValue> = key_value
            .into_iter()
            .filter(|(key, _)| key != FOOTER_SHA256)
            .map(|(key, value)| KeyValue { key, value: Some(value) })
            .collect();
        kv.push(KeyValue { key: FOOTER_SHA256.into(), value: Some(digest) });
        self.footer.key_value_metadata = Some(kv);
        let at = tail.len();
        self.footer_bytes(&places, &mut tail)?;
        let len = tail.len() - at;
        tail.extend_from_slice(&(len as i32).to_le_bytes());
        tail.extend_from_slice(MAGIC);
        self.put(&tail)?;
        self.sink.flush()?;
        Ok(self.sink)
    }
}

/// A row group's entry in the footer (thrift compact protocol), but for its column chunks'
/// offset and column index fields: each column chunk's fields up to its metadata, and the row
/// group's fields after its list of column chunks.
struct GroupBytes {
    rows: i64,
    columns: Vec<Vec<u8>>,
    rest: Vec<u8>,
}

impl<W: Write> FileStream<W> {
    /// Appends the footer (`FileMetaData`, thrift compact protocol) to `out`: the bytes its
    /// serialisation as one struct would give (`tests::footers_are_their_own_serialisation`),
    /// the row groups' entries spliced in from the bytes kept as they were appended, each column
    /// chunk's entry with the places of its offset index and column index (`places`, in the
    /// order of the column chunks: `[offset, column]`, each (offset, length)).
    fn footer_bytes(
        &self,
        places: &[[Option<(u64, u64)>; 2]],
        out: &mut Vec<u8>,
    ) -> ParquetResult<()> {
        // The footer with no row groups: its fields before them, its list's header, and its
        // fields after them (written without those, to tell where they start).
        let whole = thrift(|p| self.footer.write_to_out_protocol(p))?;
        let mut head = self.footer.clone();
        (head.key_value_metadata, head.created_by, head.column_orders) = (None, None, None);
        (head.encryption_algorithm, head.footer_signing_key_metadata) = (None, None);
        let head = thrift(|p| head.write_to_out_protocol(p))?;
        let before = head.strip_suffix(&[0x19, 0x0c, 0x00]).ok_or_else(|| oos("the footer"))?;
        let after = whole
            .strip_prefix(before)
            .and_then(|w| w.strip_prefix(&[0x19, 0x0c]))
            .ok_or_else(|| oos("the footer"))?;
        out.extend_from_slice(before);
        out.push(0x19);
        list_header(out, self.groups.len());
        let mut places = places.iter();
        for group in &self.groups {
            // Field 1 of RowGroup, its list of column chunks.
            out.push(0x19);
            list_header(out, group.columns.len());
            for entry in &group.columns {
                out.extend_from_slice(entry);
                let [offsets, column] = places.next().ok_or_else(|| oos("an index"))?;
                // Fields 4–7 of ColumnChunk, each one field id after the one before (compact
                // protocol: the id delta in the high nibble, i64 = 6, i32 = 5).
                for (header, value) in [(0x16, offsets.map(|o| o.0)), (0x15, offsets.map(|o| o.1))]
                    .into_iter()
                    .chain([(0x16, column.map(|c| c.0)), (0x15, column.map(|c| c.1))])
                {
                    if let Some(v) = value {
                        out.push(header);
                        varint(out, v << 1);
                    }
                }
                out.push(0);
            }
            out.extend_from_slice(&group.rest);
        }
        out.extend_from_slice(after);
        Ok(())
    }
}

/// A compact-protocol list header of `n` structs.
fn list_header(out: &mut Vec<u8>, n: usize) {
    match n {
        0..15 => out.push(((n as u8) << 4) | 0x0c),
        _ => {
            out.push(0xfc);
            varint(out, n as u64);
        }
    }
}

/// An unsigned LEB128 varint (a non-negative value's zigzag form is `v << 1`).
fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// A footer out of the format's rules.
fn oos(what: &str) -> ParquetError {
    ParquetError::OutOfSpec(format!("{what} did not serialise as expected"))
}

/// The thrift bytes that `write` writes.
fn thrift<E>(
    write: impl FnOnce(&mut TCompactOutputProtocol<&mut Vec<u8>>) -> Result<usize, E>,
) -> Result<Vec<u8>, E> {
    let mut bytes = Vec::new();
    write(&mut TCompactOutputProtocol::new(&mut bytes))?;
    Ok(bytes)
}

/// The column index of a chunk's data pages (their minima, maxima and null counts), as polars
/// writes it; none unless every data page has statistics with a null count.
fn column_index(pages: &[PageSpot]) -> Option<ColumnIndex> {
    let data: Vec<&PageSpot> = pages.iter().filter(|p| !p.dictionary).collect();
    let mut index = ColumnIndex {
        null_pages: Vec::with_capacity(data.len()),
        min_values: Vec::with_capacity(data.len()),
        max_values: Vec::with_capacity(data.len()),
        boundary_order: BoundaryOrder::UNORDERED,
        null_counts: Some(Vec::with_capacity(data.len())),
        repetition_level_histograms: None,
        definition_level_histograms: None,
    };
    for page in data {
        let stats = page.statistics.as_ref()?;
        index.null_counts.as_mut()?.push(stats.null_count?);
        match (&stats.min_value, &stats.max_value) {
            (Some(min), Some(max)) => {
                index.min_values.push(min.clone());
                index.max_values.push(max.clone());
                index.null_pages.push(false);
            }
            _ => {
                index.min_values.push(vec![0]);
                index.max_values.push(vec![0]);
                index.null_pages.push(true);
            }
        }
    }
    Some(index)
}

/// The offset index of a chunk's data pages, the chunk starting at byte `base`.
fn offset_index(pages: &[PageSpot], base: u64) -> ParquetResult<OffsetIndex> {
    let mut first_row_index = 0;
    let mut page_locations = Vec::with_capacity(pages.len());
    for page in pages.iter().filter(|p| !p.dictionary) {
        page_locations.push(PageLocation {
            offset: (base + page.offset).try_into()?,
            compressed_page_size: page.size.try_into()?,
            first_row_index,
        });
        first_row_index += page.rows as i64;
    }
    Ok(OffsetIndex { page_locations, unencoded_byte_array_data_bytes: None })
}
