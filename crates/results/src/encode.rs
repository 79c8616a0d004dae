//! Row groups encoded and compressed as parquet pages before they reach the file.
//!
//! polars' own writer picks each column's encoding anew for every row group: for each float or
//! string column it first estimates the number of distinct values (a HyperLogLog pass over the
//! column), then, where they are few, hashes every value again to build a dictionary. In a csea
//! table the answer is known from the column's role, so [`Encoder`] decides once, per column:
//!
//! - parameter columns (the axes and the constant parameters, named as [`ParamName`]) and string
//!   columns (`status`, `transmission`, ...): dictionary-encoded, the dictionary built in one pass
//!   that compares each value with the one before it (runs are the rule in a grid) and looks it up
//!   in a hash map only when it changes; if more than 3/4 of a row group's values are distinct the
//!   column is written plain instead, as polars does;
//! - `design` (the id, one more on every row): `DELTA_BINARY_PACKED`, a few bytes per 256 ids
//!   (plain and Snappy-compressed, they were a tenth of a results file and the costliest column
//!   to write);
//! - every other float column (the outcomes, one value per design): plain;
//! - everything else (integers, booleans): polars' own choice.
//!
//! A column that holds one value on every row (most parameters of a sweep) is encoded once per
//! value and row count; its column chunk's bytes are kept, and later chunks read their pages back
//! from them instead of encoding the same values again (the bytes are the same either way).
//!
//! Physical types, statistics (min, max, null count per column chunk), page sizes and the arrow
//! schema in the footer are those of polars' writer, which writes the file
//! ([`crate::table::TableWriter`]); a reader sees the same columns and values either way. Pages are
//! compressed with Snappy, except the outcomes declared uncompressed ([`crate::schema::uncompressed`]). An
//! [`Encoder`] is `Sync` and needs no file, so a sweep encodes each chunk on the worker thread that
//! computed it and the writer thread only appends bytes.

use std::collections::HashMap;

use csea_dynamics::{Integrated, ParamName, ParamValue};

use crate::schema::ChunkColumn;
use csea_grid::Grid;
use polars::prelude::*;
use polars_arrow::array::{Array, DictionaryArray, PrimitiveArray, Utf8ViewArray};
use polars_arrow::datatypes::{ArrowDataType, IntegerType};
use polars_parquet::parquet::CowBuffer;
use polars_parquet::parquet::metadata::Descriptor;
use polars_parquet::parquet::metadata::SchemaDescriptor;
use polars_parquet::parquet::page::{CompressedPage, DataPage, DataPageHeader};
use polars_parquet::parquet::schema::Repetition;
use polars_parquet::parquet::statistics::PrimitiveStatistics;
use polars_parquet::write::{
    CompressionOptions, Encoding, Page, ParquetType, StatisticsOptions, Version, WriteOptions,
    array_to_columns, compress, get_dtype_encoding, write_def_levels,
};
use polars_parquet_format::DataPageHeader as DataPageHeaderV1;

use std::sync::{Arc, Mutex};

use polars_buffer::Buffer;

use csea_parquet::{Chunk, Layout, Part, read_pages};
pub use csea_parquet::{RowGroup, Serialized};

/// How one column is encoded.
#[derive(Debug, Clone, PartialEq)]
enum Plan {
    /// A dictionary built here (plain if most values are distinct).
    Dictionary,
    /// Plain values.
    Plain,
    /// polars' choice for the type.
    Polars(Vec<Encoding>),
}

/// Encodes data frames of one schema into [`RowGroup`]s.
#[derive(Debug, Clone)]
pub struct Encoder {
    fields: Vec<ParquetType>,
    plans: Vec<Plan>,
    /// Each column's compression (Snappy, but none for [`crate::schema::uncompressed`] outcomes).
    codecs: Vec<CompressionOptions>,
    options: WriteOptions,
    layout: Layout,
    /// The encoded column chunk of a constant column (most of a sweep's parameters), by column,
    /// rows and value: encoded once, its column chunk (the same bytes the encoding would give)
    /// used as it is for every other chunk. Shared by the clones of an encoder.
    constants: Arc<Mutex<Constants>>,
}

/// Encoded constant column chunks by (column, rows, value).
type Constants = HashMap<(usize, u64, Constant), Arc<Chunk>>;

/// The one value of a constant column.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum Constant {
    Bits(u64),
    Text(String),
    Null,
}

/// The value of `array` if every row holds it (or every row is null).
fn constant(array: &dyn Array) -> Option<Constant> {
    if array.is_empty() {
        return None;
    }
    if array.null_count() == array.len() {
        return Some(Constant::Null);
    }
    if array.null_count() > 0 {
        return None;
    }
    let any = array.as_any();
    if let Some(a) = any.downcast_ref::<PrimitiveArray<f64>>() {
        let first = a.values()[0].to_bits();
        return a.values().iter().all(|x| x.to_bits() == first).then_some(Constant::Bits(first));
    }
    if let Some(a) = any.downcast_ref::<Utf8ViewArray>() {
        let first = a.value(0);
        return a.values_iter().all(|v| v == first).then(|| Constant::Text(first.to_string()));
    }
    None
}

/// The options polars' `ParquetWriter` materialises for this project's tables (Snappy, default
/// statistics, format version 1, default page size).
pub(crate) fn write_options() -> WriteOptions {
    WriteOptions {
        statistics: StatisticsOptions::default(),
        compression: CompressionOptions::Snappy,
        version: Version::V1,
        data_page_size: None,
    }
}

impl Encoder {
    /// An encoder for frames of `schema`, whose parquet columns are `parquet` (as the file writer
    /// derived them from the same schema).
    pub(crate) fn new(schema: &Schema, parquet: &SchemaDescriptor) -> Encoder {
        let plans = schema
            .iter()
            .map(|(name, dtype)| {
                let param = ParamName::parse(name.as_str()).is_ok();
                match dtype {
                    _ if name.as_str() == "design" => {
                        Plan::Polars(vec![Encoding::DeltaBinaryPacked])
                    }
                    DataType::String => Plan::Dictionary,
                    DataType::Float64 if param => Plan::Dictionary,
                    DataType::Float64 => Plan::Plain,
                    other => {
                        Plan::Polars(get_dtype_encoding(&other.to_arrow(CompatLevel::newest())))
                    }
                }
            })
            .collect();
        let codecs: Vec<CompressionOptions> = schema
            .iter_names()
            .map(|name| match crate::schema::uncompressed(name.as_str()) {
                true => CompressionOptions::Uncompressed,
                false => write_options().compression,
            })
            .collect();
        let layout_codecs = codecs.iter().map(|&c| c.into()).collect();
        Encoder {
            fields: parquet.fields().to_vec(),
            plans,
            codecs,
            options: write_options(),
            layout: Layout::new(parquet.clone(), layout_codecs),
            constants: Arc::default(),
        }
    }

    /// The parquet columns of the row groups this encoder makes: how they are written as bytes and
    /// read back (`csea_parquet::pages`).
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The rows of `df` (of this encoder's schema) as one row group.
    pub fn encode(&self, df: &DataFrame) -> PolarsResult<RowGroup> {
        let mut df = df.clone();
        df.rechunk_mut();
        let rows = df.height() as u64;
        let Some(batch) = df.iter_chunks(CompatLevel::newest(), false).next() else {
            return Ok(RowGroup { rows, columns: Vec::new() });
        };
        let names = df.get_column_names_owned();
        let arrays = batch.into_arrays().into_iter().map(ChunkColumn::Values);
        self.encode_columns(rows, names.iter().map(|n| n.as_str()).zip(arrays).collect())
    }

    /// The results rows of designs `start..start + results.len()` of `grid` as one row group: the
    /// bytes [`Encoder::encode`] makes of their [`crate::schema::frame`], without building the
    /// frame (a constant parameter's column is taken from the bytes kept for it).
    pub fn encode_chunk(
        &self,
        grid: &Grid,
        start: u64,
        results: &[Integrated],
    ) -> PolarsResult<RowGroup> {
        let rows = results.len() as u64;
        if rows == 0 {
            return Ok(RowGroup { rows, columns: Vec::new() });
        }
        self.encode_columns(rows, crate::schema::chunk_columns(grid, start, results))
    }

    /// The row group of [`Encoder::encode_chunk`] serialised, as a file stream appends it
    /// (`csea_parquet::FileStream::append_serialized`): a constant column's chunk is the one
    /// kept for it, the other columns are serialised together.
    pub fn serialize_chunk(
        &self,
        grid: &Grid,
        start: u64,
        results: &[Integrated],
    ) -> PolarsResult<Serialized> {
        let rows = results.len() as u64;
        if rows == 0 {
            return Ok(Serialized { rows, chunks: Vec::new() });
        }
        let parts = self.parts(rows, crate::schema::chunk_columns(grid, start, results))?;
        Ok(self.layout.serialize_parts(rows, parts)?)
    }

    fn encode_columns(
        &self,
        rows: u64,
        columns_in: Vec<(&str, ChunkColumn)>,
    ) -> PolarsResult<RowGroup> {
        let parts = self.parts(rows, columns_in)?;
        let mut columns = Vec::with_capacity(parts.len());
        for (i, part) in parts.into_iter().enumerate() {
            columns.push(match part {
                Part::Pages(pages) => pages,
                Part::Stored(chunk) => {
                    let (bytes, descriptor) =
                        (Buffer::from(chunk.to_vec()), self.layout.descriptor(i));
                    read_pages(
                        &bytes,
                        0,
                        bytes.len() as u64,
                        rows,
                        descriptor,
                        self.layout.codec(i),
                    )?
                }
            });
        }
        Ok(RowGroup { rows, columns })
    }

    /// Each column of `columns_in` (of `rows` rows) encoded.
    fn parts(&self, rows: u64, columns_in: Vec<(&str, ChunkColumn)>) -> PolarsResult<Vec<Part>> {
        polars_ensure!(
            columns_in.len() == self.plans.len(),
            SchemaMismatch: "{} columns for an encoder of {}", columns_in.len(), self.plans.len()
        );
        let mut columns: Vec<Part> = Vec::with_capacity(self.fields.len());
        let columns_of = columns_in.into_iter().zip(&self.fields).zip(&self.plans).enumerate();
        for (i, (((name, column), field), plan)) in columns_of {
            // Keys into one distinct value are that value's constant column; keys into values
            // that are not a dictionary's (only nulls, too many of them) are expanded to the rows
            // they hold.
            let column = match column {
                ChunkColumn::Keys { keys, values }
                    if values.null_count() == values.len()
                        || values.len() > 1 && !worth_it(values.len(), keys.len())
                        || !matches!(plan, Plan::Dictionary) =>
                {
                    ChunkColumn::Keys { keys, values }.expanded()
                }
                other => other,
            };
            let key = match (&column, plan) {
                (ChunkColumn::Constant(v), _) => Some((i, rows, Constant::of(*v))),
                (ChunkColumn::Keys { values, .. }, _) if values.len() == 1 => {
                    constant(values.as_ref()).map(|c| (i, rows, c))
                }
                (ChunkColumn::Values(array), Plan::Dictionary) => {
                    constant(array.as_ref()).map(|c| (i, rows, c))
                }
                _ => None,
            };
            let cached = key.as_ref().and_then(|k| {
                self.constants.lock().unwrap_or_else(|e| e.into_inner()).get(k).cloned()
            });
            if let Some(chunk) = cached {
                columns.push(Part::Stored(chunk));
                continue;
            }
            let array: Box<dyn Array> = match column {
                ChunkColumn::Values(array) => array,
                ChunkColumn::Keys { keys, values } => {
                    // Distinct values in order of first appearance, as `dictionary` makes them.
                    let d = finish(keys, values).ok_or_else(
                        || polars_err!(ComputeError: "keys out of range of their values in {name}"),
                    )?;
                    let pages = array_to_columns(
                        Box::new(d) as Box<dyn Array>,
                        field.clone(),
                        self.options,
                        &[Encoding::RleDictionary],
                    )?;
                    self.push_pages(&mut columns, pages, i, rows, key)?;
                    continue;
                }
                ChunkColumn::Constant(v) => crate::schema::constant_column(name, v, rows as usize)
                    .as_materialized_series()
                    .rechunk()
                    .to_arrow(0, CompatLevel::newest()),
            };
            let (array, encoding): (Box<dyn Array>, Vec<Encoding>) = match plan {
                Plan::Dictionary => match dictionary(array.as_ref()) {
                    Some(d) => (Box::new(d), vec![Encoding::RleDictionary]),
                    None => (array, vec![Encoding::Plain]),
                },
                Plan::Plain => (array, vec![Encoding::Plain]),
                Plan::Polars(e) => (array, e.clone()),
            };
            let direct = match plan {
                Plan::Plain => plain_page(array.as_ref(), field),
                _ => None,
            };
            if let Some(page) = direct {
                let page = compress(page, Vec::new(), self.codecs[i])?;
                columns.push(self.one_page(i, page)?);
                continue;
            }
            let pages = array_to_columns(array, field.clone(), self.options, &encoding)?;
            self.push_pages(&mut columns, pages, i, rows, key)?;
        }
        Ok(columns)
    }

    /// Compresses `pages` (column `i`'s, of `rows` rows) onto `columns`, keeping the bytes of a
    /// constant column's chunk under `key` for the chunks to come.
    fn push_pages<I>(
        &self,
        columns: &mut Vec<Part>,
        pages: Vec<I>,
        i: usize,
        rows: u64,
        key: Option<(usize, u64, Constant)>,
    ) -> PolarsResult<()>
    where
        I: Iterator<Item = PolarsResult<Page>>,
    {
        for pages in pages {
            let mut compressed = Vec::new();
            for page in pages {
                compressed.push(compress(page?, Vec::new(), self.codecs[i])?);
            }
            if let Some(k) = key.clone() {
                let one = RowGroup { rows, columns: vec![compressed] };
                let chunk = self.layout.column(i).serialize(&one)?.chunks.remove(0);
                let mut constants = self.constants.lock().unwrap_or_else(|e| e.into_inner());
                constants.insert(k, Arc::clone(&chunk));
                columns.push(Part::Stored(chunk));
                continue;
            }
            match <[CompressedPage; 1]>::try_from(compressed) {
                Ok([page]) => columns.push(self.one_page(i, page)?),
                Err(pages) => columns.push(Part::Pages(pages)),
            }
        }
        Ok(())
    }
}

impl Encoder {
    /// Column `i` of one page: its column chunk serialised here where the page is a data page
    /// (the bulk of a results table: the outcomes, the ids and counts), else the page.
    fn one_page(&self, i: usize, mut page: CompressedPage) -> PolarsResult<Part> {
        Ok(match self.layout.data_page_chunk(i, &mut page)? {
            Some(chunk) => Part::Stored(Arc::new(chunk)),
            None => Part::Pages(vec![page]),
        })
    }
}

impl Constant {
    /// The key of a parameter's value as the column of it holds it (an unset knot, NaN, is null).
    fn of(v: ParamValue) -> Constant {
        match v {
            ParamValue::Number(x) if x.is_nan() => Constant::Null,
            ParamValue::Number(x) => Constant::Bits(x.to_bits()),
            other => Constant::Text(other.text().unwrap_or("").to_string()),
        }
    }
}

/// Most rows for which [`plain_page`] writes the page: polars' writer puts up to 1 MiB of
/// values in one page, and this many 8-byte values are well below it.
const ONE_PAGE_ROWS: usize = 1 << 16;

/// The one data page of a flat f64 or u64 column written plain: the page polars' writer makes of
/// the array (definition levels, the valid values, min/max/null-count statistics as polars
/// computes them, NaN propagated and zeros normalised), written directly instead of by its general
/// kernels. `None` for another type or a column that needs more than one page.
fn plain_page(array: &dyn Array, field: &ParquetType) -> Option<Page> {
    let ParquetType::PrimitiveType(type_) = field else {
        return None;
    };
    if array.is_empty() || array.len() > ONE_PAGE_ROWS {
        return None;
    }
    let any = array.as_any();
    let optional = type_.field_info.repetition == Repetition::Optional;
    let mut buffer = Vec::with_capacity(8 * array.len() + 64);
    write_def_levels(&mut buffer, optional, array.validity(), array.len(), Version::V1).ok()?;
    let null_count = array.null_count();
    // The valid values (all of them, or those the validity keeps).
    fn valid<'a, T: Copy>(values: &'a [T], array: &dyn Array) -> std::borrow::Cow<'a, [T]> {
        match array.validity().filter(|_| array.null_count() > 0) {
            None => std::borrow::Cow::Borrowed(values),
            Some(v) => values.iter().zip(v.iter()).filter(|(_, v)| *v).map(|(x, _)| *x).collect(),
        }
    }
    let statistics = if let Some(a) = any.downcast_ref::<PrimitiveArray<f64>>() {
        let xs = valid(a.values().as_slice(), array);
        put_le(&mut buffer, &xs, f64::to_le_bytes);
        let (lo, hi) = match min_max_f64(&xs) {
            // Parquet's normalised zeros: a minimum of zero is -0.0, a maximum +0.0.
            Some((lo, hi)) => {
                (Some(if lo == 0.0 { -0.0 } else { lo }), Some(if hi == 0.0 { 0.0 } else { hi }))
            }
            None => (None, None),
        };
        PrimitiveStatistics::<f64> {
            primitive_type: type_.clone(),
            null_count: Some(null_count as i64),
            distinct_count: None,
            min_value: lo,
            max_value: hi,
        }
        .serialize()
    } else if let Some(a) = any.downcast_ref::<PrimitiveArray<u64>>() {
        // Stored as INT64 (the bits of the u64); min and max of the u64 values.
        let xs = valid(a.values().as_slice(), array);
        put_le(&mut buffer, &xs, |x: u64| (x as i64).to_le_bytes());
        let (lo, hi) = (xs.iter().min(), xs.iter().max());
        PrimitiveStatistics::<i64> {
            primitive_type: type_.clone(),
            null_count: Some(null_count as i64),
            distinct_count: None,
            min_value: lo.map(|&x| x as i64),
            max_value: hi.map(|&x| x as i64),
        }
        .serialize()
    } else {
        return None;
    };
    let header = DataPageHeaderV1 {
        num_values: array.len() as i32,
        encoding: Encoding::Plain.into(),
        definition_level_encoding: Encoding::Rle.into(),
        repetition_level_encoding: Encoding::Rle.into(),
        statistics: Some(statistics),
    };
    let descriptor =
        Descriptor { primitive_type: type_.clone(), max_def_level: 0, max_rep_level: 0 };
    Some(Page::Data(DataPage::new(
        DataPageHeader::V1(header),
        CowBuffer::Owned(buffer),
        descriptor,
        array.len(),
    )))
}

/// Appends each value's `N` little-endian bytes (`bytes`, its own bits) to `buffer`: on a
/// little-endian machine the values' memory as it is, in one copy.
fn put_le<T: bytemuck::Pod, const N: usize>(
    buffer: &mut Vec<u8>,
    values: &[T],
    bytes: impl Fn(T) -> [u8; N],
) {
    if cfg!(target_endian = "little") && N == std::mem::size_of::<T>() {
        buffer.extend_from_slice(bytemuck::cast_slice(values));
        return;
    }
    let start = buffer.len();
    buffer.resize(start + N * values.len(), 0);
    for (to, &x) in buffer[start..].chunks_exact_mut(N).zip(values) {
        to.copy_from_slice(&bytes(x));
    }
}

/// The least and greatest of `xs` with NaN propagated as polars' statistics have it (the first
/// NaN, if there is one, is both); `None` if `xs` is empty.
fn min_max_f64(xs: &[f64]) -> Option<(f64, f64)> {
    let first = *xs.first()?;
    let (mut lo, mut hi, mut nan) = (first, first, false);
    for &x in xs {
        nan |= x.is_nan();
        lo = if x < lo { x } else { lo };
        hi = if x > hi { x } else { hi };
    }
    match nan {
        true => xs.iter().copied().find(|x| x.is_nan()).map(|n| (n, n)),
        false => Some((lo, hi)),
    }
}

/// Most distinct values, as a fraction of the rows, for which a dictionary is written (polars'
/// own threshold): 3/4.
fn worth_it(distinct: usize, rows: usize) -> bool {
    rows <= 128 || 4 * distinct <= 3 * rows
}

/// `array` (f64 or string) as a dictionary array, or `None` if it is all nulls, is of another
/// type or has too many distinct values (a null counts as one). Dictionary entries are in order
/// of first appearance, nulls are null keys; f64 values are told apart by their bits, so -0.0,
/// 0.0 and NaNs come back exactly.
fn dictionary(array: &dyn Array) -> Option<DictionaryArray<u32>> {
    if array.null_count() == array.len() {
        return None;
    }
    let any = array.as_any();
    if let Some(a) = any.downcast_ref::<PrimitiveArray<f64>>() {
        let (keys, values) = keys_and_values(a.iter().map(|x| x.map(|x| x.to_bits())))?;
        let values: PrimitiveArray<f64> =
            values.into_iter().map(|x| x.map(f64::from_bits)).collect();
        return finish(keys, Box::new(values));
    }
    if let Some(a) = any.downcast_ref::<Utf8ViewArray>() {
        let (keys, values) = keys_and_values(a.iter())?;
        return finish(keys, Box::new(Utf8ViewArray::from_slice(values)));
    }
    None
}

/// Keys (indices into the distinct values, in order of first appearance) and the distinct values,
/// or `None` if a dictionary is not worth it.
fn keys_and_values<T: Copy + Eq + std::hash::Hash>(
    items: impl ExactSizeIterator<Item = T>,
) -> Option<(Vec<u32>, Vec<T>)> {
    let rows = items.len();
    let mut keys = Vec::with_capacity(rows);
    let mut values: Vec<T> = Vec::new();
    let mut index: HashMap<T, u32> = HashMap::new();
    let mut last: Option<(T, u32)> = None;
    for item in items {
        let key = match last {
            Some((v, k)) if v == item => k,
            _ => {
                let k = *index.entry(item).or_insert_with(|| {
                    values.push(item);
                    (values.len() - 1) as u32
                });
                last = Some((item, k));
                k
            }
        };
        keys.push(key);
    }
    worth_it(values.len(), rows).then_some((keys, values))
}

/// Keys into `values` as a dictionary array. A key of a null value becomes a null key (parquet
/// writes a null as a definition level, never as a dictionary entry), the valid values keeping
/// their order.
fn finish(keys: Vec<u32>, values: Box<dyn Array>) -> Option<DictionaryArray<u32>> {
    if values.null_count() == 0 {
        return dictionary_of(PrimitiveArray::from_vec(keys), values);
    }
    let kept: Vec<usize> = (0..values.len()).filter(|&i| values.is_valid(i)).collect();
    let mut renumbered = vec![None; values.len()];
    for (to, &from) in kept.iter().enumerate() {
        renumbered[from] = Some(to as u32);
    }
    let keys: PrimitiveArray<u32> =
        keys.iter().map(|&k| renumbered.get(k as usize).copied().flatten()).collect();
    let any = values.as_any();
    let valid: Box<dyn Array> = if let Some(a) = any.downcast_ref::<PrimitiveArray<f64>>() {
        Box::new(PrimitiveArray::from_vec(kept.iter().map(|&i| a.value(i)).collect::<Vec<_>>()))
    } else if let Some(a) = any.downcast_ref::<Utf8ViewArray>() {
        Box::new(Utf8ViewArray::from_slice_values(
            kept.iter().map(|&i| a.value(i)).collect::<Vec<_>>(),
        ))
    } else {
        return None;
    };
    dictionary_of(keys, valid)
}

fn dictionary_of(
    keys: PrimitiveArray<u32>,
    values: Box<dyn Array>,
) -> Option<DictionaryArray<u32>> {
    let dtype =
        ArrowDataType::Dictionary(IntegerType::UInt32, Box::new(values.dtype().clone()), false);
    DictionaryArray::try_new(dtype, keys, values).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dictionaries_keep_first_appearance_order_and_exact_bits() {
        let xs = [0.5, 0.5, -0.0, 0.0, 0.5, f64::NAN, -0.0];
        let d = dictionary(&PrimitiveArray::from_vec(xs.to_vec())).unwrap();
        let keys: Vec<u32> = d.keys().values().iter().copied().collect();
        assert_eq!(keys, [0, 0, 1, 2, 0, 3, 1]);
        let values = d.values().as_any().downcast_ref::<PrimitiveArray<f64>>().unwrap();
        let bits: Vec<u64> = values.values().iter().map(|x| x.to_bits()).collect();
        assert_eq!(
            bits,
            [0.5f64.to_bits(), (-0.0f64).to_bits(), 0.0f64.to_bits(), f64::NAN.to_bits()]
        );
    }

    /// A frame of a constant f64, a constant string, an all-null and a varying column.
    fn frame(rows: usize, constant: f64) -> DataFrame {
        let columns = vec![
            Float64Chunked::full("g0".into(), constant, rows).into_column(),
            StringChunked::full("profile".into(), "linear", rows).into_column(),
            Float64Chunked::full_null("knots".into(), rows).into_column(),
            Column::new("v_max".into(), (0..rows).map(|i| i as f64).collect::<Vec<f64>>()),
        ];
        DataFrame::new(rows, columns).unwrap()
    }

    fn encoder(df: &DataFrame) -> Encoder {
        let w = crate::table::TableWriter::new(
            Vec::new(),
            std::path::Path::new("t"),
            df.schema(),
            vec![],
        )
        .unwrap();
        w.encoder().clone()
    }

    /// The footer a file stream splices together from the entries kept as row groups came is the
    /// serialisation of the footer it holds (read back, written again, the same bytes): with
    /// lists of under 15 and of more entries (a one-byte list header, and a longer one).
    #[test]
    fn footers_are_their_own_serialisation() {
        use polars_parquet_format::FileMetaData;
        use polars_parquet_format::thrift::protocol::TCompactInputProtocol;
        use polars_parquet_format::thrift::protocol::TCompactOutputProtocol;
        let wide = |rows: usize| {
            let columns: Vec<Column> = (0..17)
                .map(|c| Column::new(format!("c{c}").into(), vec![c as f64 + rows as f64; rows]))
                .collect();
            DataFrame::new(rows, columns).unwrap()
        };
        for (frames, what) in [
            ((1..=20).map(|r| frame(r * 10, r as f64)).collect::<Vec<_>>(), "20 row groups"),
            (vec![wide(5), wide(300)], "17 columns"),
            (vec![frame(3, 1.0)], "one row group"),
            (vec![], "no row group"),
        ] {
            let mut bytes = Vec::new();
            let schema = frames
                .first()
                .map_or_else(|| frame(1, 0.0).schema().clone(), |f| f.schema().clone());
            let kv = vec![("k".to_string(), "v".to_string())];
            let mut w =
                crate::table::TableWriter::new(&mut bytes, std::path::Path::new("t"), &schema, kv)
                    .unwrap();
            for f in &frames {
                w.write(f).unwrap();
            }
            w.finish().unwrap();
            let n = bytes.len();
            let len = u32::from_le_bytes(bytes[n - 8..n - 4].try_into().unwrap()) as usize;
            let mut footer = &bytes[n - 8 - len..n - 8];
            let meta = FileMetaData::read_from_in_protocol(&mut TCompactInputProtocol::new(
                &mut footer,
                1 << 30,
            ))
            .unwrap();
            assert_eq!(meta.row_groups.len(), frames.len(), "{what}");
            let mut again = Vec::new();
            meta.write_to_out_protocol(&mut TCompactOutputProtocol::new(&mut again)).unwrap();
            assert_eq!(again, &bytes[n - 8 - len..n - 8], "{what}");
            // The places it gives: the column indexes, then the offset indexes, back to back up
            // to the footer; each offset index names its chunk's first data page.
            let chunks: Vec<_> = meta.row_groups.iter().flat_map(|g| &g.columns).collect();
            let mut at = chunks.first().map(|c| c.column_index_offset.unwrap() as usize);
            for c in chunks
                .iter()
                .map(|c| (c.column_index_offset, c.column_index_length))
                .chain(chunks.iter().map(|c| (c.offset_index_offset, c.offset_index_length)))
            {
                let (offset, length) = (c.0.unwrap() as usize, c.1.unwrap() as usize);
                assert_eq!(Some(offset), at, "{what}");
                at = Some(offset + length);
            }
            assert!(at.is_none_or(|end| end == n - 8 - len), "{what}");
            for c in &chunks {
                let mut index = &bytes[c.offset_index_offset.unwrap() as usize..];
                let index = polars_parquet_format::OffsetIndex::read_from_in_protocol(
                    &mut TCompactInputProtocol::new(&mut index, 1 << 30),
                )
                .unwrap();
                let first = index.page_locations[0].offset;
                assert_eq!(first, c.meta_data.as_ref().unwrap().data_page_offset, "{what}");
            }
        }
    }

    #[test]
    fn a_constant_column_from_the_cache_is_the_bytes_of_its_encoding() {
        let warm = encoder(&frame(8192, 2.0));
        let bytes =
            |e: &Encoder, df: &DataFrame| e.layout().column_chunks(&e.encode(df).unwrap()).unwrap();
        let first = bytes(&warm, &frame(8192, 2.0));
        assert_eq!(warm.constants.lock().unwrap().len(), 3, "g0, profile and knots are cached");
        // From the cache: the same bytes as a fresh encoder's.
        assert_eq!(bytes(&warm, &frame(8192, 2.0)), first);
        assert_eq!(bytes(&encoder(&frame(1, 2.0)), &frame(8192, 2.0)), first);
        // Another value or another row count is another entry, never the cached one.
        for (rows, g0) in [(8192, 3.0), (100, 2.0)] {
            let fresh = bytes(&encoder(&frame(1, 0.0)), &frame(rows, g0));
            assert_eq!(bytes(&warm, &frame(rows, g0)), fresh, "{rows} rows of g0 = {g0}");
        }
        assert_eq!(warm.constants.lock().unwrap().len(), 3 + 1 + 3);
    }

    /// The bytes of `array`'s column chunk with its page from [`plain_page`] and from polars'
    /// writer (`array_to_columns`).
    fn both_pages(array: Box<dyn Array>) -> (Vec<u8>, Vec<u8>) {
        use polars_arrow::datatypes::Field;
        let field = polars_parquet::write::to_parquet_type(&Field::new(
            "x".into(),
            array.dtype().clone(),
            true,
        ))
        .unwrap();
        let layout = Layout::new(
            SchemaDescriptor::new("s".into(), vec![field.clone()]),
            vec![write_options().compression.into()],
        );
        let rows = array.len() as u64;
        let options = write_options();
        let bytes = |pages: Vec<Page>| {
            let pages = pages
                .into_iter()
                .map(|p| compress(p, Vec::new(), options.compression).unwrap())
                .collect();
            layout.column_chunks(&RowGroup { rows, columns: vec![pages] }).unwrap().bytes
        };
        let ours = bytes(vec![plain_page(array.as_ref(), &field).expect("a plain page")]);
        let polars = array_to_columns(array, field, options, &[Encoding::Plain]).unwrap();
        let theirs: Vec<Page> = polars.into_iter().flatten().map(|p| p.unwrap()).collect();
        (ours, bytes(theirs))
    }

    #[test]
    fn plain_pages_are_the_pages_polars_writes() {
        let f = |xs: Vec<f64>, valid: Option<Vec<bool>>| -> Box<dyn Array> {
            let validity = valid.map(polars_arrow::bitmap::Bitmap::from_iter);
            Box::new(PrimitiveArray::new(ArrowDataType::Float64, xs.into(), validity))
        };
        let odd_nan = f64::from_bits(f64::NAN.to_bits() ^ 1);
        let mixed: Vec<f64> = (0..5000).map(|i| (f64::from(i) * 0.37).sin() * 1e3).collect();
        let some: Vec<bool> = (0..5000).map(|i| i % 3 != 0).collect();
        let cases: Vec<(&str, Box<dyn Array>)> = vec![
            ("no nulls", f(mixed.clone(), None)),
            ("nulls", f(mixed.clone(), Some(some.clone()))),
            ("all valid, with a bitmap", f(mixed, Some(vec![true; 5000]))),
            ("zeros", f(vec![0.0, -0.0, 0.0], None)),
            ("negative zero and a positive", f(vec![-0.0, 2.0], None)),
            ("NaNs", f(vec![1.0, odd_nan, f64::NAN, -3.0], None)),
            ("a NaN under a null", f(vec![1.0, f64::NAN, 2.0], Some(vec![true, false, true]))),
            ("all null", f(vec![0.0; 7], Some(vec![false; 7]))),
            ("one", f(vec![f64::INFINITY], None)),
            ("u64", Box::new(PrimitiveArray::from_vec((40u64..9000).collect::<Vec<u64>>()))),
            (
                "u64 with nulls",
                Box::new(PrimitiveArray::<u64>::from_iter(
                    (0..300u64).map(|i| (i % 7 != 2).then_some(i * 3 % 101)),
                )),
            ),
        ];
        for (what, array) in cases {
            let (ours, theirs) = both_pages(array);
            assert_eq!(ours, theirs, "{what}");
        }
        let long = PrimitiveArray::from_vec(vec![1.0f64; ONE_PAGE_ROWS + 1]);
        let field = polars_parquet::write::to_parquet_type(&polars_arrow::datatypes::Field::new(
            "x".into(),
            ArrowDataType::Float64,
            true,
        ))
        .unwrap();
        assert!(
            plain_page(&long, &field).is_none(),
            "polars' writer decides the pages of a long column"
        );
    }

    #[test]
    fn mostly_distinct_columns_get_no_dictionary() {
        let distinct: Vec<f64> = (0..1000).map(f64::from).collect();
        assert!(dictionary(&PrimitiveArray::from_vec(distinct)).is_none());
        let few: Vec<f64> = (0..1000).map(|i| f64::from(i % 10)).collect();
        assert_eq!(dictionary(&PrimitiveArray::from_vec(few)).unwrap().values().len(), 10);
        let strings = Utf8ViewArray::from_slice_values(["lift_off", "lift_off", "no_lift_off"]);
        assert_eq!(dictionary(&strings).unwrap().values().len(), 2);
    }
}
