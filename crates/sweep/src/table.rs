//! The results table: its columns, its provenance metadata, and parquet encoding with polars.
//!
//! One row per design, in design-id order: `design` (u64), one column per axis (in axis order),
//! the outcomes of `csea_dynamics::OUTCOMES` in their order (f64, null without lift-off), `steps`
//! (u64), `status` (string), `rhs_evals` (u64), then every parameter that is not an axis (its
//! constant value; null for a profile's unset knot parameters). Numbers are SI (see
//! `csea_dynamics::ParamName::unit` and `OutcomeColumn::unit`).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write;
use std::path::Path;

use csea_dynamics::{Integrated, LiftOff, OUTCOMES, ParamName, ParamValue, Transmission};
use polars::prelude::*;
use polars_arrow::array::{Array, PrimitiveArray, Utf8ViewArray};
use polars_arrow::bitmap::Bitmap;
use polars_arrow::datatypes::ArrowDataType;

use crate::encode::{Encoder, RowGroup};
use crate::error::SweepError;
use crate::grid::Grid;

/// Version of the table layout; bumped when columns or metadata keys change meaning. Version 3
/// added the `contact` parameter and the outcomes `v_liftoff`, `height_liftoff` and `x_liftoff`;
/// version 4 writes the CVT-only parameters null on SEA rows (unless they are axes) and each
/// column's unit in its field metadata. Files of versions 2 and 3 are still read (version 2 holds
/// strokes of the `bilateral` rule).
pub const SCHEMA_VERSION: &str = "4";

/// The oldest layout this engine reads.
pub const OLDEST_SCHEMA_VERSION: u32 = 2;

/// The columns each layout version added, for the message that names a column an older file
/// lacks.
const ADDED_IN: [(&str, u32); 4] =
    [("v_liftoff", 3), ("height_liftoff", 3), ("x_liftoff", 3), ("contact", 3)];

/// The layout version of a results file's metadata (files without one are not csea's and are
/// judged by their columns elsewhere); a version newer than this engine's is refused.
pub fn schema_version(path: &Path, meta: &BTreeMap<String, String>) -> Result<u32, SweepError> {
    let supported: u32 = SCHEMA_VERSION.parse().expect("a whole number");
    let Some(text) = meta.get(keys::SCHEMA_VERSION) else { return Ok(supported) };
    match text.trim().parse::<u32>() {
        Ok(v) if v <= supported => Ok(v),
        _ => Err(SweepError::NewerSchema {
            path: path.to_path_buf(),
            found: text.clone(),
            supported: SCHEMA_VERSION,
        }),
    }
}

/// The error for a column `column` that a file of layout `version` lacks, if a later layout
/// added it.
pub fn older_schema(path: &Path, version: u32, column: &str) -> Option<SweepError> {
    let since = ADDED_IN.iter().find(|(c, v)| *c == column && version < *v)?.1;
    Some(SweepError::OlderSchema {
        path: path.to_path_buf(),
        column: column.to_string(),
        found: version,
        since,
    })
}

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

/// Outcome columns written without compression: measured quantities whose low mantissa bits are
/// noise, which Snappy does not shrink (on a 10^6-design grid of the Fig. 5 ranges, v_max, height
/// and peak_actuator_velocity came out larger compressed, peak_output_force 3 % smaller; v_liftoff,
/// height_liftoff and x_liftoff are measured velocities and positions alike); t_liftoff (a
/// multiple of dt) and every other column are compressed with Snappy.
pub(crate) const UNCOMPRESSED: [&str; 7] = [
    "v_max",
    "height",
    "peak_output_force",
    "peak_actuator_velocity",
    "v_liftoff",
    "height_liftoff",
    "x_liftoff",
];

/// One column of a chunk of results rows: its values, or the one value of a parameter on every
/// row (left unmaterialised: the encoder writes such a column from the bytes it keeps for it).
pub enum ChunkColumn {
    Values(Box<dyn Array>),
    Constant(ParamValue),
    /// Values given as keys into their distinct values, numbered in order of first appearance
    /// (an axis, the status): row `i` holds `values[keys[i]]`.
    Keys {
        keys: Vec<u32>,
        values: Box<dyn Array>,
    },
}

impl ChunkColumn {
    /// The key of each item (items told apart by `index`, below `distinct`), numbered in order
    /// of first appearance, and the distinct items in that order.
    fn keys<T: Copy>(
        items: impl Iterator<Item = T>,
        index: impl Fn(T) -> usize,
        distinct: usize,
    ) -> (Vec<u32>, Vec<T>) {
        let mut key_of = vec![u32::MAX; distinct];
        let mut order = Vec::new();
        let keys = items
            .map(|item| {
                let k = &mut key_of[index(item)];
                if *k == u32::MAX {
                    *k = order.len() as u32;
                    order.push(item);
                }
                *k
            })
            .collect();
        (keys, order)
    }

    /// The column's values on every row, as one array (a constant is left as it is).
    pub(crate) fn expanded(self) -> ChunkColumn {
        let ChunkColumn::Keys { keys, values } = self else {
            return self;
        };
        let any = values.as_any();
        let array: Box<dyn Array> = if let Some(v) = any.downcast_ref::<PrimitiveArray<f64>>() {
            Box::new(keys.iter().map(|&k| v.get(k as usize)).collect::<PrimitiveArray<f64>>())
        } else if let Some(v) = any.downcast_ref::<Utf8ViewArray>() {
            let texts: Vec<Option<&str>> = keys.iter().map(|&k| v.get(k as usize)).collect();
            Box::new(Utf8ViewArray::from_slice(texts))
        } else {
            unreachable!("keys index f64 or text values")
        };
        ChunkColumn::Values(array)
    }
}

/// The columns of the rows of designs `start..start + results.len()`, named and in the table's
/// order (the one definition of a results table's columns; [`frame`] materialises them).
pub fn chunk_columns(
    grid: &Grid,
    start: u64,
    results: &[Integrated],
) -> Vec<(&'static str, ChunkColumn)> {
    use ChunkColumn::{Constant, Values};
    let n = results.len();
    let mut columns: Vec<(&'static str, ChunkColumn)> =
        Vec::with_capacity(8 + ParamName::ALL.len());
    let ids: Vec<u64> = (start..start + n as u64).collect();
    columns.push(("design", Values(Box::new(PrimitiveArray::from_vec(ids)))));
    // Each axis column by the mixed-radix rule (design id = index over the axes, last fastest):
    // the value index of axis k at id is (id / stride_k) % len_k, walked from `start` without a
    // division per row (it moves on every stride_k ids and wraps at len_k).
    let mut stride = grid.len();
    // The transmission axis's keys and values, for the CVT-only parameters (null on SEA rows).
    let mut transmission: Option<(Vec<u32>, Vec<ParamValue>)> = None;
    for axis in grid.axes() {
        stride /= axis.values.len() as u64;
        let (len, s) = (axis.values.len(), stride);
        let (mut at, mut into) = (((start / s) % len as u64) as usize, start % s);
        let index = (0..n).map(|_| {
            let i = at;
            into += 1;
            if into == s {
                into = 0;
                at = if at + 1 == len { 0 } else { at + 1 };
            }
            i
        });
        let (keys, order) = ChunkColumn::keys(index, |i| i, len);
        let values = param_array(axis.name, order.iter().map(|&i| axis.values[i]), order.len());
        if axis.name == ParamName::Transmission {
            transmission = Some((keys.clone(), order.iter().map(|&i| axis.values[i]).collect()));
        }
        columns.push((axis.name.as_str(), ChunkColumn::Keys { keys, values }));
    }
    // Outcome columns, each gathered in a pass of its own over the outcomes: the values (0 where
    // a stroke did not lift off, which the validity then marks null) and the counts.
    let lifted: Bitmap = results.iter().map(|r| r.outcome.lift_off.is_some()).collect();
    let validity = (lifted.unset_bits() > 0).then_some(lifted);
    let out = |f: fn(&LiftOff) -> f64| -> ChunkColumn {
        let values: Vec<f64> =
            results.iter().map(|r| r.outcome.lift_off.as_ref().map_or(0.0, f)).collect();
        Values(Box::new(PrimitiveArray::new(
            ArrowDataType::Float64,
            values.into(),
            validity.clone(),
        )))
    };
    let counts = |f: fn(&Integrated) -> u64| -> ChunkColumn {
        Values(Box::new(PrimitiveArray::from_vec(results.iter().map(f).collect::<Vec<u64>>())))
    };
    for c in &OUTCOMES {
        columns.push((c.name, out(c.get)));
    }
    columns.push(("steps", counts(|r| r.outcome.steps)));
    let statuses = results.iter().map(|r| r.outcome.status);
    // A fieldless enum's discriminant is below 256.
    let (keys, order) = ChunkColumn::keys(statuses, |s| s as usize, 256);
    let values =
        Utf8ViewArray::from_slice_values(order.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    columns.push(("status", ChunkColumn::Keys { keys, values: Box::new(values) }));
    columns.push(("rhs_evals", counts(|r| r.rhs_evals)));
    let derived: Vec<ParamName> = grid.derived().iter().map(|d| d.name).collect();
    let rows: Vec<csea_dynamics::Params> = match derived.is_empty() {
        true => Vec::new(),
        false => grid.params_range(start, start + n as u64).collect(),
    };
    for name in ParamName::ALL {
        if grid.axes().iter().any(|a| a.name == name) {
            continue;
        }
        if derived.contains(&name) {
            // A derived parameter has its design's own value on each row: keys into its
            // distinct values, as an axis.
            let mut seen: std::collections::HashMap<u64, u32> = std::collections::HashMap::new();
            let mut order = Vec::new();
            let keys = rows
                .iter()
                .map(|p| {
                    let v = if p.applies(name) { p.get(name) } else { NOT_APPLICABLE };
                    let bits = if let ParamValue::Number(x) = v { x.to_bits() } else { 0 };
                    *seen.entry(bits).or_insert_with(|| {
                        order.push(v);
                        order.len() as u32 - 1
                    })
                })
                .collect();
            let values = param_array(name, order.iter().copied(), order.len());
            columns.push((name.as_str(), ChunkColumn::Keys { keys, values }));
            continue;
        }
        let base = grid.base();
        let column = match (&transmission, name.cvt_only()) {
            // A CVT-only parameter on a transmission axis: its value on CVT rows, null on SEA's.
            (Some((keys, order)), true) => {
                let value = |t: &ParamValue| match t {
                    ParamValue::Transmission(Transmission::Sea) => NOT_APPLICABLE,
                    _ => base.get(name),
                };
                let values = param_array(name, order.iter().map(value), order.len());
                ChunkColumn::Keys { keys: keys.clone(), values }
            }
            _ if !base.applies(name) => Constant(NOT_APPLICABLE),
            _ => Constant(base.get(name)),
        };
        columns.push((name.as_str(), column));
    }
    columns
}

/// What a parameter's column holds where the parameter does not apply (a CVT-only parameter on an
/// SEA row, [`ParamName::cvt_only`]): null, as for an unset knot.
const NOT_APPLICABLE: ParamValue = ParamValue::Number(f64::NAN);

/// The rows of designs `start..start + results.len()` as a data frame.
pub fn frame(grid: &Grid, start: u64, results: &[Integrated]) -> PolarsResult<DataFrame> {
    let n = results.len();
    let columns = chunk_columns(grid, start, results)
        .into_iter()
        .map(|(name, column)| match column.expanded() {
            ChunkColumn::Values(array) => {
                Series::from_arrow(name.into(), array).map(IntoColumn::into_column)
            }
            ChunkColumn::Constant(v) => Ok(constant_column(name, v, n)),
            ChunkColumn::Keys { .. } => unreachable!("expanded"),
        })
        .collect::<PolarsResult<Vec<Column>>>()?;
    DataFrame::new(n, columns)
}

/// A parameter that is the same on every row, filled at once (most columns of a table).
pub(crate) fn constant_column(name: &str, v: ParamValue, n: usize) -> Column {
    let col = name.into();
    let numeric = ParamName::parse(name).map_or(true, ParamName::is_numeric);
    match v {
        ParamValue::Number(x) if x.is_nan() && !numeric => {
            StringChunked::full_null(col, n).into_column()
        }
        ParamValue::Number(x) if x.is_nan() => Float64Chunked::full_null(col, n).into_column(),
        ParamValue::Number(x) => Float64Chunked::full(col, x, n).into_column(),
        other => StringChunked::full(col, other.text().unwrap_or(""), n).into_column(),
    }
}

/// An axis's values on the rows: f64 (null where a profile's knot parameter is unset, NaN) or
/// text.
fn param_array(
    name: ParamName,
    values: impl Iterator<Item = ParamValue>,
    n: usize,
) -> Box<dyn Array> {
    if name.is_numeric() {
        let xs: PrimitiveArray<f64> = values
            .map(|v| match v {
                ParamValue::Number(x) if !x.is_nan() => Some(x),
                _ => None,
            })
            .collect();
        Box::new(xs)
    } else {
        // A choice that does not apply (a number, NaN, in its place) is null.
        let mut xs: Vec<Option<&'static str>> = Vec::with_capacity(n);
        xs.extend(values.map(|v| v.text()));
        Box::new(Utf8ViewArray::from_slice(xs))
    }
}

/// Streams data frames into one parquet stream (a file, or bytes in memory), one row group per
/// frame, each encoded by an [`Encoder`] (see [`crate::encode`]).
pub struct TableWriter<W: Write> {
    inner: polars::io::parquet::write::BatchedWriter<W>,
    encoder: Encoder,
    path: std::path::PathBuf,
}

impl<W: Write> TableWriter<W> {
    /// Starts a parquet stream on `sink` for frames of `schema`, with file metadata `kv`; `path`
    /// names the destination in errors.
    pub fn new(
        sink: W,
        path: &Path,
        schema: &Schema,
        kv: Vec<(String, String)>,
    ) -> Result<Self, SweepError> {
        // The arrow schema in the footer, each known column's unit in its field metadata (in
        // place of the one polars would write without them).
        let mut kv: Vec<(String, String)> =
            kv.into_iter().filter(|(k, _)| k != ARROW_SCHEMA_KEY).collect();
        let units = polars_parquet::write::schema_to_metadata_key(&with_units(schema));
        kv.insert(0, (units.key, units.value.unwrap_or_default()));
        let mut inner = ParquetWriter::new(sink)
            .with_compression(ParquetCompression::Snappy)
            .with_key_value_metadata(Some(KeyValueMetadata::from_static(kv)))
            .set_parallel(false)
            .batched(schema)
            .map_err(SweepError::parquet("writing", path))?;
        let encoder = Encoder::new(schema, inner.parquet_schema());
        Ok(TableWriter { inner, encoder, path: path.to_path_buf() })
    }

    /// The encoder of this stream's row groups, to encode them elsewhere (e.g. on worker threads).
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

    /// Writes the footer.
    pub fn finish(self) -> Result<(), SweepError> {
        self.inner.finish().map_err(SweepError::parquet("writing", &self.path))?;
        Ok(())
    }
}

/// The footer key of the arrow schema (parquet's key-value metadata), where field metadata lives.
const ARROW_SCHEMA_KEY: &str = "ARROW:schema";

/// The field-metadata key of a column's unit.
pub const UNIT_KEY: &str = "unit";

/// The SI unit of a column the engine writes, as the README's tables give it (`–` for a
/// dimensionless number): a parameter's, an outcome's, a count's, and an Euler check's
/// (`euler_v_liftoff_dt_1e-4`: its outcome's). None for the design id, a choice, and a column it
/// does not know.
pub fn unit(column: &str) -> Option<&'static str> {
    let outcome = |name: &str| csea_dynamics::outcome_column(name).map(|c| c.unit);
    let unit = if let Ok(p) = ParamName::parse(column) {
        Some(p.unit())
    } else if let Some(u) = outcome(column) {
        Some(u)
    } else if let Some((_, u, _)) = csea_dynamics::COUNTS.iter().find(|c| c.0 == column) {
        Some(*u)
    } else {
        let checked = column.strip_prefix("euler_").and_then(|c| c.split_once("_dt_"));
        checked.and_then(|(name, _)| outcome(name))
    };
    unit.filter(|u| !u.is_empty())
}

/// The arrow schema of `schema` (as polars writes it), each column whose [`unit`] is known
/// carrying it in its field metadata under [`UNIT_KEY`].
fn with_units(schema: &Schema) -> ArrowSchema {
    schema
        .to_arrow(CompatLevel::newest())
        .into_iter()
        .map(|(name, mut field)| {
            if let Some(u) = unit(&name) {
                let metadata = [(PlSmallStr::from_static(UNIT_KEY), PlSmallStr::from_static(u))];
                field.metadata = Some(std::sync::Arc::new(metadata.into_iter().collect()));
            }
            (name, field)
        })
        .collect()
}

/// The unit of each column of a parquet file that names one in its field metadata (the files of
/// layout version 4 on), by column.
pub fn read_units(path: &Path) -> Result<BTreeMap<String, String>, SweepError> {
    let file = File::open(path).map_err(SweepError::io("opening", path))?;
    let mut reader = ParquetReader::new(file);
    let meta =
        reader.get_metadata().map_err(SweepError::parquet("reading the metadata of", path))?;
    let schema = polars_parquet::read::infer_schema(meta)
        .map_err(SweepError::parquet("reading the schema of", path))?;
    Ok(schema
        .iter_values()
        .filter_map(|f| {
            let u = f.metadata.as_ref()?.get(UNIT_KEY)?;
            Some((f.name.to_string(), u.to_string()))
        })
        .collect())
}

/// The encoder of the row groups of tables of `schema` (those a [`TableWriter`] of it appends;
/// `path` names the table in errors).
pub fn encoder(schema: &Schema, path: &Path) -> Result<Encoder, SweepError> {
    Ok(TableWriter::new(std::io::sink(), path, schema, Vec::new())?.encoder.clone())
}

/// One data frame as the bytes of a parquet file with file metadata `kv` (`what` names it in
/// errors).
pub fn frame_bytes(
    df: &DataFrame,
    kv: Vec<(String, String)>,
    what: &str,
) -> Result<Vec<u8>, SweepError> {
    let mut bytes = Vec::new();
    let mut w = TableWriter::new(&mut bytes, Path::new(what), df.schema(), kv)?;
    w.write(df)?;
    w.finish()?;
    Ok(bytes)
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

/// The named columns of a parquet file, one data frame per row group, read as they are asked
/// for (the footer once): what a summary of a file of any size reads.
pub fn row_groups<'a>(
    path: &'a Path,
    columns: &'a [&'a str],
) -> Result<impl Iterator<Item = Result<DataFrame, SweepError>> + 'a, SweepError> {
    let file = File::open(path).map_err(SweepError::io("opening", path))?;
    let mut reader = ParquetReader::new(file);
    let meta = reader
        .get_metadata()
        .map_err(SweepError::parquet("reading the metadata of", path))?
        .clone();
    let mut offset = 0;
    let sizes: Vec<usize> = meta.row_groups.iter().map(|g| g.num_rows()).collect();
    Ok(sizes.into_iter().map(move |rows| {
        let file = File::open(path).map_err(SweepError::io("opening", path))?;
        let mut reader = ParquetReader::new(file);
        reader.set_metadata(meta.clone());
        let df = reader
            .with_columns(Some(columns.iter().map(|c| c.to_string()).collect()))
            .with_slice(Some((offset, rows)))
            .finish()
            .map_err(SweepError::parquet("reading", path))?;
        offset += rows;
        Ok(df)
    }))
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
) -> Result<DataFrame, SweepError> {
    let cols = columns
        .iter()
        .map(|(name, f)| Column::new((*name).into(), rows.iter().map(f).collect::<Vec<f64>>()))
        .collect();
    DataFrame::new(rows.len(), cols).map_err(SweepError::parquet("building", what))
}

/// Rows of `T` as the bytes of a parquet file of f64 columns, one per (name, field).
pub fn rows_bytes<T>(
    rows: &[T],
    columns: &[FieldColumn<T>],
    what: &str,
) -> Result<Vec<u8>, SweepError> {
    frame_bytes(&rows_frame(rows, columns, what)?, Vec::new(), what)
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
) -> Result<Vec<u8>, SweepError> {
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
    let df = DataFrame::new(n, cols).map_err(SweepError::parquet("building", what))?;
    frame_bytes(&df, kv, what)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each axis column holds, on every row of any span of ids (chunks that start and end inside
    /// an axis's runs and wrap it), the value `Grid::params` gives that design.
    #[test]
    fn axis_columns_hold_each_designs_own_values() {
        let spec = crate::Spec::parse(
            "axes.toml",
            "name = \"axes\"\n[axes]\ntransmission = { values = [\"cvt\", \"sea\"] }\n\
             m2 = { values = [0.001, 0.01, 0.1] }\nkm = { values = [0.0, 1.0, 2.0, 3.0, 4.0] }\n",
        )
        .unwrap();
        let grid = spec.grid();
        let design = csea_dynamics::Params::default().validate().unwrap();
        let outcome = csea_dynamics::integrate(&design);
        for (start, n) in [(0, 30), (0, 1), (4, 1), (7, 9), (13, 17), (29, 1), (5, 25)] {
            let results = vec![outcome; n];
            let df = frame(grid, start, &results).unwrap();
            for axis in grid.axes() {
                let column = df.column(axis.name.as_str()).unwrap();
                for row in 0..n {
                    let want = grid.params(start + row as u64).get(axis.name);
                    let got = column.get(row).unwrap();
                    let same = match want {
                        ParamValue::Number(x) => got.extract::<f64>() == Some(x),
                        other => got.get_str() == other.text(),
                    };
                    assert!(
                        same,
                        "{} at id {}: {got:?}, not {want:?}",
                        axis.name,
                        start + row as u64
                    );
                }
            }
        }
    }
}
