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
    footer: FileMetaData,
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
        Ok(FileStream { sink, layout, offset: 0, footer, indexes: Vec::new() })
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
        let mut starts = Vec::with_capacity(group.chunks.len());
        // The column metadata after each chunk, serialised here and written with the chunk.
        let mut meta_bytes = Vec::new();
        for chunk in &group.chunks {
            let Chunk { bytes, meta, pages } = chunk.as_ref();
            let base = self.offset;
            starts.push(base);
            self.put(bytes)?;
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
            columns.push(ColumnChunk {
                file_path: None,
                file_offset: meta.data_page_offset + meta.total_compressed_size,
                meta_data: Some(meta),
                offset_index_offset: None,
                offset_index_length: None,
                column_index_offset: None,
                column_index_length: None,
                crypto_metadata: None,
                encrypted_column_metadata: None,
            });
        }
        let file_offset = columns
            .first()
            .and_then(|c| ColumnOffsetsMetadata::from_column_chunk(c).calc_row_group_file_offset());
        let metas = || columns.iter().filter_map(|c| c.meta_data.as_ref());
        let total_byte_size = metas().map(|m| m.total_uncompressed_size).sum();
        let total_compressed_size = Some(metas().map(|m| m.total_compressed_size).sum());
        let ordinal = self.footer.row_groups.len().try_into().ok();
        self.footer.row_groups.push(GroupMeta {
            total_byte_size,
            total_compressed_size,
            num_rows: group.rows as i64,
            sorting_columns: None,
            file_offset,
            ordinal,
            columns,
        });
        Ok(starts)
    }

    /// Writes the column indexes, the offset indexes and the footer with `key_value` metadata;
    /// the sink back.
    pub fn finish(mut self, key_value: Vec<(String, String)>) -> ParquetResult<W> {
        if self.offset == 0 {
            self.put(MAGIC)?;
        }
        let indexes = std::mem::take(&mut self.indexes);
        let chunks: Vec<(usize, usize)> = (self.footer.row_groups.iter().enumerate())
            .flat_map(|(g, group)| (0..group.columns.len()).map(move |c| (g, c)))
            .collect();
        // The indexes and the footer are gathered here and written at once.
        let mut tail = Vec::new();
        for (&(g, c), (column, _)) in chunks.iter().zip(&indexes) {
            if let Some(index) = column {
                let chunk = &mut self.footer.row_groups[g].columns[c];
                chunk.column_index_offset = Some((self.offset + tail.len() as u64) as i64);
                chunk.column_index_length = Some(index.len() as i32);
                tail.extend_from_slice(index);
            }
        }
        for (&(g, c), (_, offsets)) in chunks.iter().zip(&indexes) {
            let chunk = &mut self.footer.row_groups[g].columns[c];
            chunk.offset_index_offset = Some((self.offset + tail.len() as u64) as i64);
            chunk.offset_index_length = Some(offsets.len() as i32);
            tail.extend_from_slice(offsets);
        }
        self.footer.num_rows = self.footer.row_groups.iter().map(|g| g.num_rows).sum();
        self.footer.key_value_metadata = Some(
            key_value
                .into_iter()
                .map(|(key, value)| KeyValue { key, value: Some(value) })
                .collect(),
        );
        let at = tail.len();
        self.footer.write_to_out_protocol(&mut TCompactOutputProtocol::new(&mut tail))?;
        let len = tail.len() - at;
        tail.extend_from_slice(&(len as i32).to_le_bytes());
        tail.extend_from_slice(MAGIC);
        self.put(&tail)?;
        self.sink.flush()?;
        Ok(self.sink)
    }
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
