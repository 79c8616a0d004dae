//! Row groups as bytes: the column chunks of an encoded [`RowGroup`] exactly as a results file holds
//! them, and the row groups of a results file read back page by page, compressed pages and all,
//! without decoding a value.
//!
//! This is how a checkpoint stores a chunk (its column chunks, [`crate::checkpoint`]), how a
//! resumed run appends it, and how `csea merge` copies the row groups of shard files into one file:
//! a page read back is appended unchanged (the same page header, the same compressed bytes), so the
//! file written from copied pages is byte for byte the file written from freshly encoded ones.

use std::fs::File;
use std::io::{Cursor, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use polars_buffer::Buffer;
use polars_parquet::parquet::compression::Compression;
use polars_parquet::parquet::error::{ParquetError, ParquetResult};
use polars_parquet::parquet::fallible_streaming_iterator;
use polars_parquet::parquet::metadata::{FileMetadata, SchemaDescriptor};
use polars_parquet::parquet::page::CompressedPage;
use polars_parquet::parquet::read::{PageMetaData, PageReader, read_metadata};
use polars_parquet::parquet::write::{
    DynIter, DynStreamingIterator, FileWriter, Version, WriteOptions,
};

use crate::error::ResultsError;

/// One row group, encoded and compressed: one list of pages per column.
pub struct RowGroup {
    pub(crate) rows: u64,
    pub(crate) columns: Vec<Vec<CompressedPage>>,
}

impl RowGroup {
    /// Its rows.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Its pages in the form a parquet file writer takes them.
    pub(crate) fn iter(&self) -> DynIter<'_, ParquetResult<ColumnPages<'_>>> {
        DynIter::new(self.columns.iter().map(|pages| {
            Ok(DynStreamingIterator::new(fallible_streaming_iterator::convert(
                pages.iter().map(ParquetResult::Ok),
            )))
        }))
    }
}

/// A column chunk out of the parquet format's rules.
fn oos(message: impl Into<String>) -> ParquetError {
    ParquetError::OutOfSpec(message.into())
}

type ColumnPages<'a> = DynStreamingIterator<'a, CompressedPage, ParquetError>;

/// The column chunks of one row group as bytes: each column's pages (header and compressed data)
/// back to back, as in a file, and the length of each column's chunk.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColumnChunks {
    pub rows: u64,
    pub lengths: Vec<u64>,
    pub bytes: Vec<u8>,
}

/// The parquet columns of a results table and the codec of each: what pages are written as and
/// read back into.
#[derive(Debug, Clone)]
pub struct Layout {
    schema: SchemaDescriptor,
    codecs: Vec<Compression>,
}

impl Layout {
    pub(crate) fn new(schema: SchemaDescriptor, codecs: Vec<Compression>) -> Layout {
        debug_assert_eq!(schema.columns().len(), codecs.len());
        Layout { schema, codecs }
    }

    /// The layout of a table of column `i` of this one alone.
    pub(crate) fn column(&self, i: usize) -> Layout {
        let field = self.schema.fields()[i].clone();
        Layout {
            schema: SchemaDescriptor::new(self.schema.name().into(), vec![field]),
            codecs: vec![self.codecs[i]],
        }
    }

    /// The codec of column `i`'s pages.
    pub(crate) fn codec(&self, i: usize) -> Compression {
        self.codecs[i]
    }

    /// The descriptor of column `i`.
    pub(crate) fn descriptor(&self, i: usize) -> polars_parquet::parquet::metadata::Descriptor {
        self.schema.columns()[i].descriptor.clone()
    }

    /// The column chunks of `group`, written as a file writer writes them.
    pub fn column_chunks(&self, group: &RowGroup) -> ParquetResult<ColumnChunks> {
        let options = WriteOptions { write_statistics: false, version: Version::V1 };
        let mut w = FileWriter::new(Vec::new(), self.schema.clone(), options, None);
        w.write(group.rows, group.iter())?;
        w.end(None)?;
        let (bytes, meta) = w.into_inner_and_metadata();
        // Each column chunk is followed by a copy of its metadata: only the chunks are kept.
        let mut lengths = Vec::with_capacity(group.columns.len());
        let mut chunks = Vec::new();
        for column in meta.row_groups.first().map(|g| g.columns.as_slice()).unwrap_or_default() {
            let m = column
                .meta_data
                .as_ref()
                .ok_or_else(|| oos("a column chunk without its metadata"))?;
            let start = m.dictionary_page_offset.unwrap_or(m.data_page_offset) as usize;
            let len = m.total_compressed_size as usize;
            let chunk = bytes.get(start..start + len).ok_or_else(|| oos("a chunk past the end"))?;
            chunks.extend_from_slice(chunk);
            lengths.push(len as u64);
        }
        Ok(ColumnChunks { rows: group.rows, lengths, bytes: chunks })
    }

    /// The row group of `rows` rows whose column chunks are `data[start..start + len]` for each
    /// `(start, len)` of `spans`; an error unless every column's pages fill its chunk exactly.
    pub fn row_group(
        &self,
        data: Buffer<u8>,
        spans: &[(u64, u64)],
        rows: u64,
    ) -> ParquetResult<RowGroup> {
        let columns = self.schema.columns();
        if spans.len() != columns.len() {
            return Err(oos(format!(
                "{} column chunks for a table of {} columns",
                spans.len(),
                columns.len()
            )));
        }
        let mut pages = Vec::with_capacity(columns.len());
        for ((column, &(start, len)), &codec) in columns.iter().zip(spans).zip(&self.codecs) {
            pages.push(read_pages(&data, start, len, rows, column.descriptor.clone(), codec)?);
        }
        Ok(RowGroup { rows, columns: pages })
    }
}

/// The spans of column chunks of `lengths` bytes stored back to back.
pub fn back_to_back(lengths: &[u64]) -> Vec<(u64, u64)> {
    let mut start = 0;
    lengths
        .iter()
        .map(|&len| {
            start += len;
            (start - len, len)
        })
        .collect()
}

/// The pages of the column chunk at `data[start..start + len]`, which holds `rows` values of a
/// flat column (so a data page's rows are its values).
pub(crate) fn read_pages(
    data: &Buffer<u8>,
    start: u64,
    len: u64,
    rows: u64,
    descriptor: polars_parquet::parquet::metadata::Descriptor,
    compression: Compression,
) -> ParquetResult<Vec<CompressedPage>> {
    let end = start.checked_add(len).filter(|&e| e <= data.len() as u64);
    let end = end.ok_or_else(|| oos("a column chunk past the end of its bytes"))?;
    let mut cursor = Cursor::new(data.clone().sliced(..end as usize));
    cursor.set_position(start);
    let meta = PageMetaData::new(start, rows as i64, compression, descriptor);
    let mut reader = PageReader::new_with_page_meta(cursor, meta, Vec::new(), len as usize);
    let mut pages = Vec::new();
    for page in reader.by_ref() {
        let mut page = page?;
        if let CompressedPage::Data(d) = &mut page {
            d.num_rows = Some(d.num_values());
        }
        pages.push(page);
    }
    if reader.into_inner().0.position() != end {
        return Err(oos("a column chunk whose pages do not fill it"));
    }
    Ok(pages)
}

/// A parquet file opened for its row groups: the footer is read once, each row group on demand.
pub struct FileRowGroups {
    path: PathBuf,
    file: File,
    meta: FileMetadata,
}

impl FileRowGroups {
    pub fn open(path: &Path) -> Result<FileRowGroups, ResultsError> {
        let mut file = File::open(path).map_err(ResultsError::io("opening", path))?;
        let meta = read_metadata(&mut file).map_err(|e| ResultsError::NotResults {
            path: path.to_path_buf(),
            reason: format!("not a readable parquet file: {e}"),
        })?;
        Ok(FileRowGroups { path: path.to_path_buf(), file, meta })
    }

    /// The file's footer.
    pub fn metadata(&self) -> &FileMetadata {
        &self.meta
    }

    /// Row group `i`, its pages copied from the file, in the columns of `layout` (an error naming
    /// the file if its columns are not those).
    pub fn read(&mut self, i: usize, layout: &Layout) -> Result<RowGroup, ResultsError> {
        let bad = |reason: String| ResultsError::NotResults { path: self.path.clone(), reason };
        let ours: Vec<_> = layout.schema.columns().iter().map(|c| &c.descriptor).collect();
        let theirs: Vec<_> =
            self.meta.schema_descr.columns().iter().map(|c| &c.descriptor).collect();
        let group = &self.meta.row_groups[i];
        let codecs: Vec<Compression> =
            group.parquet_columns().iter().map(|c| c.compression()).collect();
        if ours != theirs || codecs != layout.codecs {
            return Err(bad("its columns are not those of its spec's results table in this csea \
                            version (written by another one? csea info shows its engine)"
                .into()));
        }
        let chunks = group.parquet_columns();
        let first = chunks.iter().map(|c| c.byte_range().start).min().unwrap_or(0);
        let end = chunks.iter().map(|c| c.byte_range().end).max().unwrap_or(0);
        let spans: Vec<(u64, u64)> = chunks
            .iter()
            .map(|c| (c.byte_range().start - first, c.byte_range().end - c.byte_range().start))
            .collect();
        let mut bytes = vec![0; (end - first) as usize];
        self.file
            .seek(SeekFrom::Start(first))
            .and_then(|_| self.file.read_exact(&mut bytes))
            .map_err(ResultsError::io("reading", &self.path))?;
        layout
            .row_group(Buffer::from(bytes), &spans, group.num_rows() as u64)
            .map_err(|e| bad(format!("row group {i}: {e}")))
    }
}
