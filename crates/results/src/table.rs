//! Writing and reading results files with polars: [`TableWriter`] streams row groups made by the
//! [`Encoder`] into one parquet stream, with the provenance and each column's unit in the footer;
//! the readers give frames, columns, row groups one at a time, the metadata and the units.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write;
use std::path::Path;

use polars::prelude::*;

use csea_parquet::{FileStream, Serialized};

use crate::checked;
use crate::encode::{Encoder, RowGroup};
use crate::error::ResultsError;
use crate::provenance::schema_version;
use crate::schema::{ARROW_SCHEMA_KEY, UNIT_KEY, with_units};

/// Streams data frames into one parquet stream (a file, or bytes in memory), one row group per
/// frame, each encoded by an [`Encoder`] (see [`crate::encode`]), every page with its CRC-32
/// ([`csea_parquet::write`]).
pub struct TableWriter<W: Write> {
    inner: FileStream<W>,
    encoder: Encoder,
    kv: Vec<(String, String)>,
    path: std::path::PathBuf,
}

/// The file-level key of every column's unit, as one JSON object (column → unit, in column
/// order), where SQL reads it (DuckDB's `parquet_kv_metadata`); the same units as the arrow
/// schema's field metadata.
pub const UNITS_KEY: &str = "csea.units";

/// The two key-value entries that carry the units of `schema`'s columns (the engine's, and
/// `declared` ones of a sweep's variables): the arrow schema, each field's unit in its metadata,
/// and [`UNITS_KEY`].
fn units_metadata(schema: &Schema, declared: &[(&str, &str)]) -> [(String, String); 2] {
    let arrow = with_units(schema, declared);
    let units: serde_json::Map<String, serde_json::Value> = arrow
        .iter()
        .filter_map(|(name, f)| {
            let u = f.metadata.as_ref()?.get(UNIT_KEY)?;
            Some((name.to_string(), serde_json::Value::String(u.to_string())))
        })
        .collect();
    let key = polars_parquet::write::schema_to_metadata_key(&arrow);
    [
        (key.key, key.value.unwrap_or_default()),
        (UNITS_KEY.into(), serde_json::Value::Object(units).to_string()),
    ]
}

/// What a results file's footer names as its writer.
fn created_by() -> String {
    format!("csea {}", env!("CARGO_PKG_VERSION"))
}

impl<W: Write> TableWriter<W> {
    /// Starts a parquet stream on `sink` for frames of `schema`, with file metadata `kv`; `path`
    /// names the destination in errors.
    pub fn new(
        sink: W,
        path: &Path,
        schema: &Schema,
        kv: Vec<(String, String)>,
    ) -> Result<Self, ResultsError> {
        // The arrow schema in the footer (as polars writes it), each known column's unit in its
        // field metadata.
        let mut kv: Vec<(String, String)> =
            kv.into_iter().filter(|(k, _)| k != ARROW_SCHEMA_KEY).collect();
        kv.retain(|(k, _)| k != UNITS_KEY);
        kv.splice(0..0, units_metadata(schema, &[]));
        let parquet =
            polars_parquet::write::to_parquet_schema(&schema.to_arrow(CompatLevel::newest()))
                .map_err(ResultsError::parquet("writing", path))?;
        let encoder = Encoder::new(schema, &parquet);
        let inner = FileStream::new(sink, encoder.layout().clone(), &created_by())
            .map_err(|e| ResultsError::parquet("writing", path)(e.into()))?;
        Ok(TableWriter { inner, encoder, kv, path: path.to_path_buf() })
    }

    /// The stream with the units of columns the engine does not declare (a sweep's variables,
    /// [`crate::schema::variable_units`]) in their field metadata too.
    pub fn with_units(mut self, schema: &Schema, declared: &[(&str, &str)]) -> Self {
        self.kv.splice(0..2, units_metadata(schema, declared));
        self
    }

    /// The encoder of this stream's row groups, to encode them elsewhere (e.g. on worker threads).
    pub fn encoder(&self) -> &Encoder {
        &self.encoder
    }

    /// Appends one frame as one row group.
    pub fn write(&mut self, df: &DataFrame) -> Result<(), ResultsError> {
        let group =
            self.encoder.encode(df).map_err(ResultsError::parquet("encoding", &self.path))?;
        self.append(&group).map(|_| ())
    }

    /// Appends a row group made by [`TableWriter::encoder`] (an empty one writes nothing); where
    /// each of its column chunks starts in the file.
    pub fn append(&mut self, group: &RowGroup) -> Result<Vec<u64>, ResultsError> {
        self.inner.append(group).map_err(|e| ResultsError::parquet("writing", &self.path)(e.into()))
    }

    /// Appends a row group serialised by [`TableWriter::encoder`]
    /// ([`Encoder::serialize_chunk`], or its layout's `serialize`); where each of its column
    /// chunks starts in the file.
    pub fn append_serialized(&mut self, group: &Serialized) -> Result<Vec<u64>, ResultsError> {
        let path = &self.path;
        self.inner
            .append_serialized(group)
            .map_err(|e| ResultsError::parquet("writing", path)(e.into()))
    }

    /// Writes the footer.
    pub fn finish(self) -> Result<(), ResultsError> {
        let path = self.path;
        self.inner
            .finish(self.kv)
            .map_err(|e| ResultsError::parquet("writing", &path)(e.into()))?;
        Ok(())
    }
}

/// The encoder of the row groups of tables of `schema` (those a [`TableWriter`] of it appends;
/// `path` names the table in errors).
pub fn encoder(schema: &Schema, path: &Path) -> Result<Encoder, ResultsError> {
    Ok(TableWriter::new(std::io::sink(), path, schema, Vec::new())?.encoder)
}

/// One data frame as the bytes of a parquet file with file metadata `kv` (`what` names it in
/// errors).
pub fn frame_bytes(
    df: &DataFrame,
    kv: Vec<(String, String)>,
    what: &str,
) -> Result<Vec<u8>, ResultsError> {
    let mut bytes = Vec::new();
    let mut w = TableWriter::new(&mut bytes, Path::new(what), df.schema(), kv)?;
    w.write(df)?;
    w.finish()?;
    Ok(bytes)
}

/// A reader of `path` whose pages of `columns` (all if `None`) have been checked against their
/// CRC-32 (the footer read once, for both).
fn checked_reader(
    path: &Path,
    columns: Option<&[&str]>,
) -> Result<ParquetReader<File>, ResultsError> {
    let file = File::open(path).map_err(ResultsError::io("opening", path))?;
    let mut reader = ParquetReader::new(file);
    let meta = reader
        .get_metadata()
        .map_err(crate::checked::unreadable("reading the metadata of", path))?
        .clone();
    let kv: BTreeMap<String, String> = (meta.key_value_metadata().iter().flatten())
        .filter_map(|kv| kv.value.clone().map(|v| (kv.key.clone(), v)))
        .collect();
    crate::provenance::Provenance::of_metadata(path, &kv).check_text()?;
    checked::pages_of(path, &meta, columns)?;
    Ok(reader)
}

/// Reads a whole parquet file, every page checked against its CRC-32 first.
pub fn read(path: &Path) -> Result<DataFrame, ResultsError> {
    checked_reader(path, None)?.finish().map_err(ResultsError::parquet("reading", path))
}

/// Reads only the named columns of a parquet file (the others are not decoded), their pages
/// checked against their CRC-32 first.
pub fn read_projection(path: &Path, columns: &[&str]) -> Result<DataFrame, ResultsError> {
    checked_reader(path, Some(columns))?
        .with_columns(Some(columns.iter().map(|c| c.to_string()).collect()))
        .finish()
        .map_err(ResultsError::parquet("reading", path))
}

/// The column names of a parquet file, from its schema alone.
pub fn read_schema_names(path: &Path) -> Result<Vec<String>, ResultsError> {
    let file = File::open(path).map_err(ResultsError::io("opening", path))?;
    let schema = ParquetReader::new(file)
        .schema()
        .map_err(crate::checked::unreadable("reading the schema of", path))?;
    Ok(schema.iter_names().map(|n| n.to_string()).collect())
}

/// The provenance of a parquet file and its row count, from its footer alone.
pub fn read_provenance(path: &Path) -> Result<(crate::provenance::Provenance, u64), ResultsError> {
    let (meta, rows) = read_metadata(path)?;
    let provenance = crate::provenance::Provenance::of_metadata(path, &meta);
    // The stored sweep file against its hash, before anything is read from it.
    provenance.check_text()?;
    Ok((provenance, rows))
}

/// The file-level key-value metadata and the row count of a parquet file.
pub fn read_metadata(path: &Path) -> Result<(BTreeMap<String, String>, u64), ResultsError> {
    let file = File::open(path).map_err(ResultsError::io("opening", path))?;
    let mut reader = ParquetReader::new(file);
    let meta = reader
        .get_metadata()
        .map_err(crate::checked::unreadable("reading the metadata of", path))?;
    let kv = meta
        .key_value_metadata()
        .iter()
        .flatten()
        .filter_map(|kv| kv.value.clone().map(|v| (kv.key.clone(), v)))
        .collect();
    schema_version(path, &kv)?;
    Ok((kv, meta.num_rows as u64))
}

/// A named f64 column of rows of `T`: how a table that is not a sweep result declares its schema
/// beside the type of its rows (e.g. `csea_dynamics::Sample::COLUMNS`).
pub type FieldColumn<T> = csea_dynamics::Column<T>;

/// Rows of `T` as a data frame of f64 columns, one per (name, field).
pub fn rows_frame<T>(
    rows: &[T],
    columns: &[FieldColumn<T>],
    what: &str,
) -> Result<DataFrame, ResultsError> {
    let cols = columns
        .iter()
        .map(|(name, f)| Column::new((*name).into(), rows.iter().map(f).collect::<Vec<f64>>()))
        .collect();
    DataFrame::new(rows.len(), cols).map_err(ResultsError::parquet("building", what))
}

/// Rows of `T` as the bytes of a parquet file of f64 columns, one per (name, field).
pub fn rows_bytes<T>(
    rows: &[T],
    columns: &[FieldColumn<T>],
    what: &str,
) -> Result<Vec<u8>, ResultsError> {
    frame_bytes(&rows_frame(rows, columns, what)?, Vec::new(), what)
}

/// One column of a table built outside a sweep (e.g. `csea optimize --sweep`).
#[derive(Debug, Clone, PartialEq)]
pub enum ColumnData {
    F64(Vec<f64>),
    /// Nullable f64 (null where there is no value).
    OptF64(Vec<Option<f64>>),
    U64(Vec<u64>),
    Bool(Vec<bool>),
    Str(Vec<String>),
}

/// Named columns (all of one length) as the bytes of a parquet file with file metadata `kv`.
pub fn columns_bytes(
    columns: Vec<(String, ColumnData)>,
    kv: Vec<(String, String)>,
    what: &str,
) -> Result<Vec<u8>, ResultsError> {
    let n = columns.first().map_or(0, |c| match &c.1 {
        ColumnData::F64(v) => v.len(),
        ColumnData::OptF64(v) => v.len(),
        ColumnData::U64(v) => v.len(),
        ColumnData::Bool(v) => v.len(),
        ColumnData::Str(v) => v.len(),
    });
    let cols = columns
        .into_iter()
        .map(|(name, data)| match data {
            ColumnData::F64(v) => Column::new(name.into(), v),
            ColumnData::OptF64(v) => Column::new(name.into(), v),
            ColumnData::U64(v) => Column::new(name.into(), v),
            ColumnData::Bool(v) => Column::new(name.into(), v),
            ColumnData::Str(v) => Column::new(name.into(), v),
        })
        .collect();
    let df = DataFrame::new(n, cols).map_err(ResultsError::parquet("building", what))?;
    frame_bytes(&df, kv, what)
}

/// The unit of each column of a parquet file that names one in its field metadata (the files of
/// layout version 4 on), by column.
pub fn read_units(path: &Path) -> Result<BTreeMap<String, String>, ResultsError> {
    let file = File::open(path).map_err(ResultsError::io("opening", path))?;
    let mut reader = ParquetReader::new(file);
    let meta = reader
        .get_metadata()
        .map_err(crate::checked::unreadable("reading the metadata of", path))?;
    let schema = polars_parquet::read::infer_schema(meta)
        .map_err(crate::checked::unreadable("reading the schema of", path))?;
    Ok(schema
        .iter_values()
        .filter_map(|f| {
            let u = f.metadata.as_ref()?.get(UNIT_KEY)?;
            Some((f.name.to_string(), u.to_string()))
        })
        .collect())
}
