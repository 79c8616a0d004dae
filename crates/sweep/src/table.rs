//! The results table: its columns, its provenance metadata, and parquet encoding with polars.
//!
//! One row per design, in design-id order: `design` (u64), one column per axis (in axis order),
//! the outcomes `v_max`, `t_liftoff`, `height`, `peak_output_force`, `peak_actuator_velocity`
//! (f64, null without lift-off), `steps` (u64), `status` (string), `rhs_evals` (u64), then every
//! parameter that is not an axis (its constant value). Numbers are SI (see `csea_dynamics::ParamName::unit`).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write;
use std::path::Path;

use csea_dynamics::{Integrated, ParamName, ParamValue};
use polars::prelude::*;

use crate::encode::{Encoder, RowGroup};
use crate::error::SweepError;
use crate::grid::Grid;

/// Version of the table layout; bumped when columns or metadata keys change meaning.
pub const SCHEMA_VERSION: &str = "1";

/// The outcome columns, in order, after the axis columns (then `rhs_evals`).
pub const OUTCOME_COLUMNS: [&str; 7] = [
    "v_max",
    "t_liftoff",
    "height",
    "peak_output_force",
    "peak_actuator_velocity",
    "steps",
    "status",
];

/// Metadata keys written into every results file (parquet key-value metadata).
pub mod keys {
    /// The sweep file's text.
    pub const SPEC: &str = "csea.spec";
    /// SHA-256 (hex) of the sweep file's text.
    pub const SPEC_SHA256: &str = "csea.spec_sha256";
    /// The engine version that computed the rows.
    pub const ENGINE_VERSION: &str = "csea.engine_version";
    /// The git commit of the engine's source, or `unknown`.
    pub const GIT_COMMIT: &str = "csea.git_commit";
    /// Table layout version.
    pub const SCHEMA_VERSION: &str = "csea.schema_version";
    /// Designs in the whole grid.
    pub const DESIGNS: &str = "csea.designs";
    /// Rows per row group (a checkpoint unit).
    pub const CHUNK_DESIGNS: &str = "csea.chunk_designs";
    /// JSON list of the axis names, in order.
    pub const AXES: &str = "csea.axes";
    /// Only in shard files: `I/N`.
    pub const SHARD: &str = "csea.shard";
    /// Only in shard files: the first design id and the number of rows, `FIRST+ROWS`.
    pub const SHARD_RANGE: &str = "csea.shard_range";
    /// An optimised grid (`csea optimize --sweep`): the search, objective and constraints.
    pub const OPTIMIZE: &str = "csea.optimize";
}

/// Who computed a table: the engine version and, where known, its git commit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Engine {
    pub version: String,
    pub git_commit: Option<String>,
}

/// The file-level metadata of a results file, as written.
pub fn provenance(
    spec_text: &str,
    spec_sha256: &str,
    grid: &Grid,
    engine: &Engine,
    chunk: u64,
) -> Vec<(String, String)> {
    let axes: Vec<String> = grid.axes().iter().map(|a| format!("\"{}\"", a.name)).collect();
    vec![
        (keys::SPEC.into(), spec_text.into()),
        (keys::SPEC_SHA256.into(), spec_sha256.into()),
        (keys::ENGINE_VERSION.into(), engine.version.clone()),
        (keys::GIT_COMMIT.into(), engine.git_commit.clone().unwrap_or_else(|| "unknown".into())),
        (keys::SCHEMA_VERSION.into(), SCHEMA_VERSION.into()),
        (keys::DESIGNS.into(), grid.len().to_string()),
        (keys::CHUNK_DESIGNS.into(), chunk.to_string()),
        (keys::AXES.into(), format!("[{}]", axes.join(","))),
    ]
}

/// The rows of designs `start..start + outcomes.len()` as a data frame.
pub fn frame(grid: &Grid, start: u64, results: &[Integrated]) -> PolarsResult<DataFrame> {
    let outcomes: Vec<_> = results.iter().map(|r| r.outcome).collect();
    let n = outcomes.len();
    let ids: Vec<u64> = (start..start + n as u64).collect();
    let mut columns: Vec<Column> = Vec::with_capacity(8 + ParamName::ALL.len());
    columns.push(Column::new("design".into(), ids.clone()));
    let rows: Vec<csea_dynamics::Params> = grid.params_range(start, start + n as u64).collect();
    for axis in grid.axes() {
        let values = rows.iter().map(|p| p.get(axis.name));
        columns.push(param_column(axis.name, values, n));
    }
    let out = |f: fn(&csea_dynamics::LiftOff) -> f64| -> Vec<Option<f64>> {
        outcomes.iter().map(|o| o.lift_off.as_ref().map(f)).collect()
    };
    columns.push(Column::new("v_max".into(), out(|l| l.v_max)));
    columns.push(Column::new("t_liftoff".into(), out(|l| l.t_liftoff)));
    columns.push(Column::new("height".into(), out(|l| l.height)));
    columns.push(Column::new("peak_output_force".into(), out(|l| l.peak_output_force)));
    columns.push(Column::new("peak_actuator_velocity".into(), out(|l| l.peak_actuator_velocity)));
    columns
        .push(Column::new("steps".into(), outcomes.iter().map(|o| o.steps).collect::<Vec<u64>>()));
    columns.push(Column::new(
        "status".into(),
        outcomes.iter().map(|o| o.status.as_str()).collect::<Vec<&str>>(),
    ));
    columns.push(Column::new(
        "rhs_evals".into(),
        results.iter().map(|r| r.rhs_evals).collect::<Vec<u64>>(),
    ));
    for name in ParamName::ALL {
        if grid.axes().iter().any(|a| a.name == name) {
            continue;
        }
        let v = grid.base().get(name);
        columns.push(param_column(name, std::iter::repeat_n(v, n), n));
    }
    DataFrame::new(n, columns)
}

fn param_column(name: ParamName, values: impl Iterator<Item = ParamValue>, n: usize) -> Column {
    if name.is_numeric() {
        let xs: Vec<f64> = values
            .map(|v| match v {
                ParamValue::Number(x) => x,
                _ => f64::NAN,
            })
            .collect();
        Column::new(name.as_str().into(), xs)
    } else {
        let mut xs: Vec<&'static str> = Vec::with_capacity(n);
        xs.extend(values.map(|v| v.text().unwrap_or("")));
        Column::new(name.as_str().into(), xs)
    }
}

/// Streams data frames into one parquet file, one row group per frame, each encoded by an
/// [`Encoder`] (see [`crate::encode`]).
pub struct TableWriter {
    inner: polars::io::parquet::write::BatchedWriter<File>,
    encoder: Encoder,
    path: std::path::PathBuf,
}

impl TableWriter {
    /// Creates `path` (truncating it) for frames of `schema`, with file metadata `kv`.
    pub fn create(
        path: &Path,
        schema: &Schema,
        kv: Vec<(String, String)>,
    ) -> Result<Self, SweepError> {
        let file = File::create(path).map_err(SweepError::io("creating", path))?;
        let mut inner = ParquetWriter::new(file)
            .with_compression(ParquetCompression::Snappy)
            .with_key_value_metadata(Some(KeyValueMetadata::from_static(kv)))
            .set_parallel(false)
            .batched(schema)
            .map_err(SweepError::parquet("writing", path))?;
        let encoder = Encoder::new(schema, inner.parquet_schema().fields());
        Ok(TableWriter { inner, encoder, path: path.to_path_buf() })
    }

    /// The encoder of this file's row groups, to encode them elsewhere (e.g. on worker threads).
    pub fn encoder(&self) -> &Encoder {
        &self.encoder
    }

    /// Appends one frame as one row group.
    pub fn write(&mut self, df: &DataFrame) -> Result<(), SweepError> {
        let group = self.encoder.encode(df).map_err(SweepError::parquet("encoding", &self.path))?;
        self.append(&group)
    }

    /// Appends a row group made by [`TableWriter::encoder`] (an empty one writes nothing).
    pub fn append(&mut self, group: &RowGroup) -> Result<(), SweepError> {
        if group.rows == 0 {
            return Ok(());
        }
        self.inner
            .write_row_group(group.rows, &group.columns)
            .map_err(SweepError::parquet("writing", &self.path))
    }

    /// Writes the footer. (The file is unbuffered; [`atomic`] syncs it to disk.)
    pub fn finish(self) -> Result<(), SweepError> {
        self.inner.finish().map_err(SweepError::parquet("writing", &self.path))?;
        Ok(())
    }
}

/// Writes one data frame to `path` atomically (a temporary file beside it, synced, then renamed).
pub fn write_frame_atomic(
    path: &Path,
    df: &DataFrame,
    kv: Vec<(String, String)>,
) -> Result<(), SweepError> {
    atomic(path, |tmp| {
        let mut w = TableWriter::create(tmp, df.schema(), kv)?;
        w.write(df)?;
        w.finish()
    })
}

/// Runs `write` on a temporary path beside `path`, syncs it, and renames it over `path`. On
/// failure the temporary file is removed and `path` is untouched.
pub fn atomic(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), SweepError>,
) -> Result<(), SweepError> {
    let tmp = tmp_path(path);
    let result = write(&tmp).and_then(|()| commit(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Syncs the finished file `tmp` to disk and renames it over `path`.
pub fn commit(tmp: &Path, path: &Path) -> Result<(), SweepError> {
    File::open(tmp).and_then(|f| f.sync_all()).map_err(SweepError::io("syncing", tmp))?;
    std::fs::rename(tmp, path).map_err(SweepError::io("renaming into place", path))
}

/// The temporary sibling of `path` used while writing it: `.NAME.tmp`.
pub fn tmp_path(path: &Path) -> std::path::PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// Reads a whole parquet file.
pub fn read(path: &Path) -> Result<DataFrame, SweepError> {
    let file = File::open(path).map_err(SweepError::io("opening", path))?;
    ParquetReader::new(file).finish().map_err(SweepError::parquet("reading", path))
}

/// Reads only the named columns of a parquet file (the others are not decoded).
pub fn read_projection(path: &Path, columns: &[&str]) -> Result<DataFrame, SweepError> {
    let file = File::open(path).map_err(SweepError::io("opening", path))?;
    ParquetReader::new(file)
        .with_columns(Some(columns.iter().map(|c| c.to_string()).collect()))
        .finish()
        .map_err(SweepError::parquet("reading", path))
}

/// The column names of a parquet file, from its schema alone.
pub fn read_schema_names(path: &Path) -> Result<Vec<String>, SweepError> {
    let file = File::open(path).map_err(SweepError::io("opening", path))?;
    let schema = ParquetReader::new(file)
        .schema()
        .map_err(SweepError::parquet("reading the schema of", path))?;
    Ok(schema.iter_names().map(|n| n.to_string()).collect())
}

/// Reads rows `offset..offset + len` of a parquet file.
pub fn read_slice(path: &Path, offset: usize, len: usize) -> Result<DataFrame, SweepError> {
    let file = File::open(path).map_err(SweepError::io("opening", path))?;
    ParquetReader::new(file)
        .with_slice(Some((offset, len)))
        .finish()
        .map_err(SweepError::parquet("reading", path))
}

/// The file-level key-value metadata and the row count of a parquet file.
pub fn read_metadata(path: &Path) -> Result<(BTreeMap<String, String>, u64), SweepError> {
    let file = File::open(path).map_err(SweepError::io("opening", path))?;
    let mut reader = ParquetReader::new(file);
    let meta =
        reader.get_metadata().map_err(SweepError::parquet("reading the metadata of", path))?;
    let kv = meta
        .key_value_metadata()
        .iter()
        .flatten()
        .filter_map(|kv| kv.value.clone().map(|v| (kv.key.clone(), v)))
        .collect();
    Ok((kv, meta.num_rows as u64))
}

/// Writes a small text file atomically.
pub fn write_text_atomic(path: &Path, text: &str) -> Result<(), SweepError> {
    atomic(path, |tmp| {
        let mut f = File::create(tmp).map_err(SweepError::io("creating", tmp))?;
        f.write_all(text.as_bytes()).map_err(SweepError::io("writing", tmp))
    })
}

/// A named f64 column of rows of `T`.
type FieldColumn<'a, T> = (&'a str, fn(&T) -> f64);

/// Rows of `T` as a data frame of f64 columns, one per (name, field).
fn f64_frame<T>(rows: &[T], columns: &[FieldColumn<'_, T>]) -> PolarsResult<DataFrame> {
    let cols = columns
        .iter()
        .map(|(name, f)| Column::new((*name).into(), rows.iter().map(f).collect::<Vec<f64>>()))
        .collect();
    DataFrame::new(rows.len(), cols)
}

/// A stroke's trace (see `csea_dynamics::Sample`) as a data frame, columns named as in the CSV.
pub fn trace_frame(samples: &[csea_dynamics::Sample]) -> PolarsResult<DataFrame> {
    f64_frame(
        samples,
        &[
            ("time", |s| s.time),
            ("x_u", |s| s.x_u),
            ("v_u", |s| s.v_u),
            ("x_in", |s| s.x_in),
            ("x_out", |s| s.x_out),
            ("v_body", |s| s.v_body),
            ("a_body", |s| s.a_body),
            ("F_in", |s| s.f_in),
            ("F_out", |s| s.f_out),
            ("Gr", |s| s.gr),
            ("F_act", |s| s.f_act),
        ],
    )
}

/// The kinematic profile of Fig. 2 as a data frame, columns named as in the CSV.
pub fn kinematic_frame(points: &[csea_dynamics::KinematicPoint]) -> PolarsResult<DataFrame> {
    f64_frame(
        points,
        &[
            ("x_in", |p| p.x_in),
            ("F_in", |p| p.f_in),
            ("Gr", |p| p.gr),
            ("MA", |p| p.ma),
            ("x_out", |p| p.x_out),
            ("F_out", |p| p.f_out),
        ],
    )
}

/// Numeric columns (null as None) and string columns, in the order asked for.
pub type Columns = (Vec<Vec<Option<f64>>>, Vec<Vec<String>>);

/// Named columns of a results file: numbers (null as None) and strings. A missing column, or one
/// of another type, is an error naming it.
pub fn read_columns(
    path: &Path,
    numbers: &[&str],
    strings: &[&str],
) -> Result<Columns, SweepError> {
    let df = read(path)?;
    let not = |name: &str, what: &str| SweepError::NotResults {
        path: path.to_path_buf(),
        reason: format!("no {what} column `{name}` (columns: {})", column_names(&df)),
    };
    let mut nums = Vec::new();
    for &n in numbers {
        let c = df.column(n).map_err(|_| not(n, "numeric"))?;
        let c = c.cast(&DataType::Float64).map_err(|_| not(n, "numeric"))?;
        nums.push(c.f64().map_err(|_| not(n, "numeric"))?.iter().collect());
    }
    let mut strs = Vec::new();
    for &n in strings {
        let c = df.column(n).and_then(|c| c.str().cloned()).map_err(|_| not(n, "string"))?;
        strs.push(c.iter().map(|s| s.unwrap_or("").to_string()).collect());
    }
    Ok((nums, strs))
}

fn column_names(df: &DataFrame) -> String {
    df.get_column_names().iter().map(|c| c.to_string()).collect::<Vec<_>>().join(", ")
}

/// Writes named f64 columns (equal lengths) as a parquet file, atomically.
pub fn write_f64_columns(path: &Path, columns: &[(&str, Vec<f64>)]) -> Result<(), SweepError> {
    let n = columns.first().map_or(0, |c| c.1.len());
    let cols = columns.iter().map(|(name, v)| Column::new((*name).into(), v.clone())).collect();
    let df = DataFrame::new(n, cols).map_err(SweepError::parquet("building", path))?;
    write_frame_atomic(path, &df, Vec::new())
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

/// Writes named columns (all of one length) as a parquet file with file metadata `kv`,
/// atomically.
pub fn write_columns(
    path: &Path,
    columns: Vec<(String, ColumnData)>,
    kv: Vec<(String, String)>,
) -> Result<(), SweepError> {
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
    let df = DataFrame::new(n, cols).map_err(SweepError::parquet("building", path))?;
    write_frame_atomic(path, &df, kv)
}
