//! Row groups as bytes: the column chunks of an encoded [`RowGroup`] exactly as a results file holds
//! them (each page header with the CRC-32 of its page), and column chunks read back page by page,
//! compressed pages and all, without decoding a value.
//!
//! This is how a checkpoint stores a chunk (its column chunks), how a resumed run appends it, and
//! how `csea merge` copies the row groups of shard files into one file: a page read back is
//! appended unchanged (the same page header, the same compressed bytes, so the same CRC), and the
//! file written from copied pages is byte for byte the file written from freshly encoded ones.

use std::io::Cursor;
use std::sync::Arc;

use polars_buffer::Buffer;
use polars_parquet::parquet::CowBuffer;
use polars_parquet::parquet::compression::Compression;
use polars_parquet::parquet::error::{ParquetError, ParquetResult};
use polars_parquet::parquet::fallible_streaming_iterator;
use polars_parquet::parquet::metadata::{Descriptor, SchemaDescriptor};
use polars_parquet::parquet::page::CompressedPage;
use polars_parquet::parquet::page::DataPageHeader;
use polars_parquet::parquet::read::{PageMetaData, PageReader};
use polars_parquet::parquet::write::{
    DynIter, DynStreamingIterator, FileWriter, Version, WriteOptions,
};
use polars_parquet_format::{ColumnMetaData, Encoding, PageHeader, PageType, Statistics, Type};

use crate::check::{crc32, read_header, write_header};

/// One row group, encoded and compressed: one list of pages per column.
pub struct RowGroup {
    pub rows: u64,
    pub columns: Vec<Vec<CompressedPage>>,
}

impl RowGroup {
    /// Its rows.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Its pages in the form polars' parquet file writer takes them.
    fn iter(&self) -> DynIter<'_, ParquetResult<ColumnPages<'_>>> {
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
    pub fn new(schema: SchemaDescriptor, codecs: Vec<Compression>) -> Layout {
        debug_assert_eq!(schema.columns().len(), codecs.len());
        Layout { schema, codecs }
    }

    /// The layout of a table of column `i` of this one alone.
    pub fn column(&self, i: usize) -> Layout {
        let field = self.schema.fields()[i].clone();
        Layout {
            schema: SchemaDescriptor::new(self.schema.name().into(), vec![field]),
            codecs: vec![self.codecs[i]],
        }
    }

    /// The codec of column `i`'s pages.
    pub fn codec(&self, i: usize) -> Compression {
        self.codecs[i]
    }

    /// The descriptor of column `i`.
    pub fn descriptor(&self, i: usize) -> Descriptor {
        self.schema.columns()[i].descriptor.clone()
    }

    /// The parquet columns.
    pub fn schema(&self) -> &SchemaDescriptor {
        &self.schema
    }

    /// The codec of each column's pages.
    pub fn codecs(&self) -> &[Compression] {
        &self.codecs
    }

    /// The layout of a table of these columns (indices into this one, in order) alone.
    pub fn select(&self, columns: &[usize]) -> Layout {
        let fields = columns.iter().map(|&i| self.schema.fields()[i].clone()).collect();
        Layout {
            schema: SchemaDescriptor::new(self.schema.name().into(), fields),
            codecs: columns.iter().map(|&i| self.codecs[i]).collect(),
        }
    }

    /// `group` serialised: each column chunk as a results file holds it.
    pub fn serialize(&self, group: &RowGroup) -> ParquetResult<Serialized> {
        let chunks = self.chunks(group)?.into_iter().map(Arc::new).collect();
        Ok(Serialized { rows: group.rows, chunks })
    }

    /// The column chunk of column `i` whose one page is `page`, a format-version-1 data page,
    /// serialised directly: the chunk polars' file writer writes of it (the same page header,
    /// with its CRC-32, and the same column metadata; `crates/sweep/tests/encode.rs` compares
    /// them), without writing the page twice. `None` for another kind of page. (It takes the
    /// page mutably only because that is how polars gives a compressed page's bytes.)
    pub fn data_page_chunk(
        &self,
        i: usize,
        page: &mut CompressedPage,
    ) -> ParquetResult<Option<Chunk>> {
        let CompressedPage::Data(page) = page else {
            return Ok(None);
        };
        let DataPageHeader::V1(v1) = page.header().clone() else {
            return Ok(None);
        };
        let size = |n: usize| i32::try_from(n).map_err(|_| oos("a page over 2 GiB"));
        let (uncompressed, compressed) =
            (size(page.uncompressed_size())?, size(page.compressed_size())?);
        let codec = page.compression();
        // The page's data becomes the chunk's body (copied only where the page borrowed it).
        let data = match std::mem::replace(page.slice_mut(), CowBuffer::Owned(Vec::new())) {
            CowBuffer::Owned(data) => data,
            CowBuffer::Borrowed(data) => data.to_vec(),
        };
        let header = PageHeader {
            type_: PageType::DATA_PAGE,
            uncompressed_page_size: uncompressed,
            compressed_page_size: compressed,
            crc: Some(crc32(&data) as i32),
            data_page_header: Some(v1.clone()),
            index_page_header: None,
            dictionary_page_header: None,
            data_page_header_v2: None,
        };
        let mut head = Vec::with_capacity(64);
        let header_size = write_header(&mut head, &header)? as i64;
        let headers = crc32(&head);
        let column = &self.schema.columns()[i];
        let (type_, _): (Type, Option<i32>) = column.descriptor.primitive_type.physical_type.into();
        let mut encodings = vec![v1.encoding, Encoding::RLE];
        encodings.sort();
        encodings.dedup();
        let meta = ColumnMetaData {
            type_,
            encodings,
            path_in_schema: column.path_in_schema.iter().map(|x| x.to_string()).collect(),
            codec: codec.into(),
            num_values: i64::from(v1.num_values),
            total_uncompressed_size: header_size + i64::from(uncompressed),
            total_compressed_size: header_size + i64::from(compressed),
            key_value_metadata: Some(vec![crate::footer::headers_entry(headers)]),
            data_page_offset: 0,
            index_page_offset: None,
            dictionary_page_offset: None,
            statistics: v1.statistics.clone(),
            encoding_stats: None,
            bloom_filter_offset: None,
            bloom_filter_length: None,
            size_statistics: None,
        };
        let spot = PageSpot {
            offset: 0,
            size: (head.len() + data.len()) as u64,
            rows: v1.num_values as u64,
            dictionary: false,
            statistics: v1.statistics,
        };
        Ok(Some(Chunk { head, body: data, meta, pages: vec![spot] }))
    }

    /// `group` serialised as [`Layout::serialize`] does, with the same bytes, each column of one
    /// data page directly ([`Layout::data_page_chunk`]: pages copied from a file, say, are not
    /// written twice), the others by polars' file writer.
    pub fn serialize_owned(&self, group: RowGroup) -> ParquetResult<Serialized> {
        let parts = group
            .columns
            .into_iter()
            .enumerate()
            .map(|(i, mut pages)| {
                let direct = match pages.as_mut_slice() {
                    [page] => self.data_page_chunk(i, page)?,
                    _ => None,
                };
                Ok(direct.map_or(Part::Pages(pages), |c| Part::Stored(Arc::new(c))))
            })
            .collect::<ParquetResult<Vec<Part>>>()?;
        self.serialize_parts(group.rows, parts)
    }

    /// The row group of `rows` rows whose columns, in order, are `parts`, serialised: a stored
    /// column chunk as it is, the columns given as pages together by polars' file writer
    /// ([`Layout::serialize`] of those columns).
    pub fn serialize_parts(&self, rows: u64, parts: Vec<Part>) -> ParquetResult<Serialized> {
        let mut chunks: Vec<Option<Arc<Chunk>>> = Vec::with_capacity(parts.len());
        let (mut rest, mut at) = (Vec::new(), Vec::new());
        for (i, part) in parts.into_iter().enumerate() {
            match part {
                Part::Stored(chunk) => chunks.push(Some(chunk)),
                Part::Pages(pages) => {
                    chunks.push(None);
                    rest.push(pages);
                    at.push(i);
                }
            }
        }
        if !at.is_empty() {
            let others = self.select(&at).serialize(&RowGroup { rows, columns: rest })?;
            for (i, chunk) in at.into_iter().zip(others.chunks) {
                chunks[i] = Some(chunk);
            }
        }
        let chunks = chunks.into_iter().collect::<Option<Vec<_>>>();
        Ok(Serialized { rows, chunks: chunks.ok_or_else(|| oos("a column left unserialised"))? })
    }

    /// The column chunks of `group` as a results file holds them.
    pub fn column_chunks(&self, group: &RowGroup) -> ParquetResult<ColumnChunks> {
        let chunks = self.chunks(group)?;
        let lengths = chunks.iter().map(Chunk::len).collect();
        let bytes = chunks.iter().flat_map(Chunk::pieces).flatten().copied().collect();
        Ok(ColumnChunks { rows: group.rows, lengths, bytes })
    }

    /// The column chunks of `group`, each with its metadata and the place of its pages.
    ///
    /// polars' file writer encodes the chunks (page headers, the column metadata and its
    /// statistics); each page header is then written again with its `crc`, the CRC-32 of the
    /// page's bytes as stored (polars leaves it out), and the metadata's offsets and sizes follow.
    fn chunks(&self, group: &RowGroup) -> ParquetResult<Vec<Chunk>> {
        let options = WriteOptions { write_statistics: false, version: Version::V1 };
        let mut w = FileWriter::new(Vec::new(), self.schema.clone(), options, None);
        w.write(group.rows, group.iter())?;
        w.end(None)?;
        let (bytes, meta) = w.into_inner_and_metadata();
        let columns = meta.row_groups.into_iter().next().map(|g| g.columns).unwrap_or_default();
        columns
            .into_iter()
            .map(|column| {
                let m =
                    column.meta_data.ok_or_else(|| oos("a column chunk without its metadata"))?;
                let start = m.dictionary_page_offset.unwrap_or(m.data_page_offset) as usize;
                let len = m.total_compressed_size as usize;
                let chunk =
                    bytes.get(start..start + len).ok_or_else(|| oos("a chunk past the end"))?;
                Chunk::checksummed(chunk, m)
            })
            .collect()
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
pub fn read_pages(
    data: &Buffer<u8>,
    start: u64,
    len: u64,
    rows: u64,
    descriptor: Descriptor,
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

/// One column chunk as stored: its pages back to back (each header with its CRC-32), its column
/// metadata with offsets from the chunk's first byte, and where each page is. Its bytes are
/// `head` then `body`: a chunk of one data page made here ([`Layout::data_page_chunk`]) has its
/// page header as the head and the page's data, moved in rather than copied, as the body; any
/// other chunk has all its bytes in the head.
#[derive(Debug)]
pub struct Chunk {
    pub head: Vec<u8>,
    pub body: Vec<u8>,
    pub meta: ColumnMetaData,
    pub pages: Vec<PageSpot>,
}

/// One column of a row group on its way to a file: its pages, or its column chunk serialised
/// (e.g. a constant column's, kept from an earlier row group).
pub enum Part {
    Pages(Vec<CompressedPage>),
    Stored(Arc<Chunk>),
}

/// A row group serialised, column chunk by column chunk: what a file stream appends as it is
/// ([`crate::FileStream::append_serialized`]). A chunk may be shared by many row groups (a
/// column that holds the same value on every row of each).
#[derive(Debug, Clone)]
pub struct Serialized {
    pub rows: u64,
    pub chunks: Vec<Arc<Chunk>>,
}

/// Where a page of a column chunk is and what its header says of it.
#[derive(Debug)]
pub struct PageSpot {
    /// Its first byte (of its header), from the chunk's first byte.
    pub offset: u64,
    /// Its header and data, in bytes.
    pub size: u64,
    /// Its rows (a data page of a flat column: its values; a dictionary page: none).
    pub rows: u64,
    pub dictionary: bool,
    pub statistics: Option<Statistics>,
}

impl Chunk {
    /// Its bytes, in order (the head, then the body).
    pub fn pieces(&self) -> [&[u8]; 2] {
        [&self.head, &self.body]
    }

    /// Its length in bytes.
    pub fn len(&self) -> u64 {
        (self.head.len() + self.body.len()) as u64
    }

    /// Whether it has no bytes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Its bytes in one piece.
    pub fn to_vec(&self) -> Vec<u8> {
        [&self.head[..], &self.body[..]].concat()
    }

    /// The chunk of the pages `written` (as polars wrote them, without CRCs) whose metadata is
    /// `meta` (offsets in polars' file), each page header written again with its CRC.
    fn checksummed(written: &[u8], mut meta: ColumnMetaData) -> ParquetResult<Chunk> {
        let mut bytes = Vec::with_capacity(written.len() + 8 * 4);
        let mut pages = Vec::new();
        let mut headers = crc32fast::Hasher::new();
        let mut at = 0;
        while at < written.len() {
            let (mut header, size) = read_header(&written[at..])?;
            let data_at = at + size;
            let len = usize::try_from(header.compressed_page_size)
                .map_err(|_| oos("a page of negative size"))?;
            let data =
                written.get(data_at..data_at + len).ok_or_else(|| oos("a page past its chunk"))?;
            header.crc = Some(crc32(data) as i32);
            let offset = bytes.len() as u64;
            write_header(&mut bytes, &header)?;
            headers.update(&bytes[offset as usize..]);
            bytes.extend_from_slice(data);
            let dictionary = header.type_ == PageType::DICTIONARY_PAGE;
            let (rows, statistics) = match header.data_page_header {
                Some(h) => (h.num_values as u64, h.statistics),
                None => (0, None),
            };
            pages.push(PageSpot {
                offset,
                size: bytes.len() as u64 - offset,
                rows,
                dictionary,
                statistics,
            });
            at = data_at + len;
        }
        let grown = (bytes.len() - written.len()) as i64;
        meta.total_compressed_size += grown;
        meta.total_uncompressed_size += grown;
        meta.dictionary_page_offset = pages.first().filter(|p| p.dictionary).map(|_| 0);
        let first_data = pages.iter().find(|p| !p.dictionary);
        meta.data_page_offset = first_data.map_or(0, |p| p.offset as i64);
        meta.key_value_metadata = Some(vec![crate::footer::headers_entry(headers.finalize())]);
        Ok(Chunk { head: bytes, body: Vec::new(), meta, pages })
    }
}
