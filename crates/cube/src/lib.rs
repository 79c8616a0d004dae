//! A results table as an N-D cube: one `ndarray::ArrayD<f64>` per requested outcome column, one
//! array axis per sweep axis in the file's axis order, `NaN` where the stroke did not lift off
//! (and a lift-off mask). Rows are in design-id order and the id is the mixed-radix index over
//! the axes, last fastest, so the column in row order *is* the array in C order: no index
//! arithmetic, no copies beyond the decoded column. [`info`] summarises a file's rows (`csea info`).

pub mod info;
pub mod reading;

use std::path::{Path, PathBuf};

use csea_dynamics::{ParamName, ParamValue};
use ndarray::{ArrayD, IxDyn};
use polars::prelude::{DataType, ParquetReader, SerReader};

use csea_grid::{Name, Spec};
use csea_results::provenance;
use csea_results::{ResultsError, table};

use reading::Checking;
pub use reading::PageCheck;

/// One axis of a cube: its parameter and its points (numbers, or labels of a choice).
#[derive(Debug, Clone, PartialEq)]
pub struct CubeAxis {
    pub name: Name,
    pub values: Vec<ParamValue>,
    /// The points are spaced evenly in log (all > 0, constant ratio): interpolate geometrically.
    pub log: bool,
}

impl CubeAxis {
    fn new(name: Name, values: Vec<ParamValue>) -> CubeAxis {
        let xs: Vec<f64> = values
            .iter()
            .filter_map(|v| if let ParamValue::Number(x) = v { Some(*x) } else { None })
            .collect();
        let ratio = |w: &[f64]| w[1] / w[0];
        let log = xs.len() >= 3
            && xs.iter().all(|&x| x > 0.0)
            && xs.windows(2).all(|w| (ratio(w) / ratio(&xs[..2]) - 1.0).abs() < 1e-9);
        CubeAxis { name, values, log }
    }

    /// Whether the axis holds numbers (not `transmission`, `integrator`, …).
    pub fn is_numeric(&self) -> bool {
        self.name.is_numeric()
    }

    /// The points as numbers (NaN for a label).
    pub fn numbers(&self) -> Vec<f64> {
        let number = |v: &ParamValue| if let ParamValue::Number(x) = v { *x } else { f64::NAN };
        self.values.iter().map(number).collect()
    }

    /// The points as text (`cvt`, or the number as written).
    pub fn labels(&self) -> Vec<String> {
        self.values.iter().map(ParamValue::to_string).collect()
    }

    /// The index of the point whose text is `label` (or whose number equals it).
    pub fn position(&self, label: &str) -> Option<usize> {
        let number = label.trim().parse::<f64>().ok();
        self.values.iter().position(|v| match (v, number) {
            (ParamValue::Number(x), Some(y)) => *x == y,
            (v, _) => v.to_string() == label.trim(),
        })
    }
}

/// A results file (or shard directory) opened as a cube.
#[derive(Debug, Clone)]
pub struct Cube {
    /// The file or directory, as given.
    pub path: PathBuf,
    /// The sweep the results hold (from their metadata).
    pub spec: Spec,
    pub axes: Vec<CubeAxis>,
    /// The requested columns, each with one array axis per sweep axis.
    pub columns: Vec<(String, ArrayD<f64>)>,
    /// Whether each design's stroke lifted off.
    pub lifted: ArrayD<bool>,
}

impl Cube {
    /// Opens `path` (a results file, or a directory of the shard files of one sweep) and decodes
    /// only the requested numeric `columns` (and `status`, for the lift-off mask), their pages
    /// checked against their CRC-32 ([`check_every_page`] checks the others too).
    pub fn open(path: &Path, columns: &[&str]) -> Result<Cube, ResultsError> {
        Cube::open_with(path, columns, PageCheck::Crc)
    }

    /// [`Cube::open`] with its pages checked or not ([`PageCheck::Skip`] only to measure the
    /// check). A file's pages are checked on a thread of their own while its footer's metadata is
    /// read here ([`reading`]), and decoded only once they have passed.
    pub fn open_with(
        path: &Path,
        columns: &[&str],
        check: PageCheck,
    ) -> Result<Cube, ResultsError> {
        let not = |reason: String| ResultsError::NotResults { path: path.to_path_buf(), reason };
        let wanted: Vec<&str> = columns.to_vec();
        // The columns read: the wanted ones and `status`, whose `lift_off` is the lift-off mask.
        let read: Vec<&str> = wanted.iter().copied().chain(["status"]).collect();
        let start = |f: &Path| Checking::start(f, &read, false, check);
        let mut first = (!path.is_dir()).then(|| start(path));
        let (files, spec) = if path.is_dir() {
            csea_results::shard_paths(path)?
        } else {
            let (provenance, rows) = table::read_provenance(path)?;
            if provenance.shard.is_some() {
                return Err(not("a shard file; open its directory (all shards) instead".into()));
            }
            let spec = csea_results::spec_in(&provenance, &[path.to_path_buf()])?;
            if rows != spec.grid().len() {
                return Err(not(format!(
                    "{rows} rows where the sweep has {} designs",
                    spec.grid().len()
                )));
            }
            (vec![path.to_path_buf()], spec)
        };
        if let Some(rows) = spec.grid().sample() {
            let what = match (&spec.sample, &spec.designs) {
                (Some(s), _) => format!("a sampled sweep (method \"{}\")", s.method.as_str()),
                (None, Some(d)) => format!("a designs sweep (the table {})", d.file),
                (None, None) => "a sampled sweep".to_string(),
            };
            let names: Vec<&str> = rows.names().iter().map(|n| n.as_str()).collect();
            return Err(not(format!(
                "{what}, {} rows over {}, not a grid: fits and maps need a grid; analyse it with \
                 `csea sensitivity`",
                rows.rows(),
                names.join(", ")
            )));
        }
        let numeric = numeric_columns(&files[0])?;
        let version = provenance::schema_version(&files[0], &table::read_metadata(&files[0])?.0)?;
        for c in &wanted {
            check_column(path, &spec, version, &numeric, c)?;
        }
        let n = spec.grid().len() as usize;
        let mut data: Vec<Vec<f64>> = wanted.iter().map(|_| Vec::with_capacity(n)).collect();
        let mut lifted: Vec<bool> = Vec::with_capacity(n);
        for f in &files {
            let df = first.take().unwrap_or_else(|| start(f)).first()?.read(&read)?;
            let status = df.column("status").map_err(ResultsError::parquet("decoding", f))?;
            let status = status.str().map_err(ResultsError::parquet("decoding", f))?;
            lifted
                .extend(status.iter().map(|s| s == Some(csea_dynamics::Status::LiftOff.as_str())));
            for (c, out) in wanted.iter().zip(&mut data) {
                let col = df
                    .column(c)
                    .and_then(|s| s.cast(&DataType::Float64))
                    .map_err(ResultsError::parquet("decoding", f))?;
                let ca = col.f64().map_err(ResultsError::parquet("decoding", f))?;
                out.extend(ca.iter().map(|x| x.unwrap_or(f64::NAN)));
            }
        }
        let axes = axes_of(&spec);
        let shape: Vec<usize> = axes.iter().map(|a| a.values.len()).collect();
        let array = |v: Vec<f64>| {
            ArrayD::from_shape_vec(IxDyn(&shape), v).map_err(|e| not(format!("shape: {e}")))
        };
        let lifted = ArrayD::from_shape_vec(IxDyn(&shape), lifted)
            .map_err(|e| not(format!("shape: {e}")))?;
        let mut out = Vec::new();
        for (c, v) in wanted.iter().zip(data) {
            out.push((c.to_string(), array(v)?));
        }
        Ok(Cube { path: path.to_path_buf(), spec, axes, columns: out, lifted })
    }

    /// The cube of outcomes computed in memory (e.g. by `run::compute_all`): columns `v_max`
    /// and any of the other outcome columns named in `columns`.
    pub fn from_outcomes(
        spec: &Spec,
        outcomes: &[csea_dynamics::Integrated],
        columns: &[&str],
    ) -> Result<Cube, ResultsError> {
        let axes = axes_of(spec);
        let shape: Vec<usize> = axes.iter().map(|a| a.values.len()).collect();
        let path = PathBuf::from(&spec.file);
        let not = |reason: String| ResultsError::NotResults { path: path.clone(), reason };
        let value = |o: &csea_dynamics::Integrated, c: &str| -> Result<f64, ResultsError> {
            let l = o.outcome.lift_off;
            if let Some(col) = csea_dynamics::outcome_column(c) {
                return Ok(l.and_then(|l| (col.get)(&l)).unwrap_or(f64::NAN));
            }
            Ok(match c {
                "steps" => Some(o.outcome.steps as f64),
                "rhs_evals" => Some(o.rhs_evals as f64),
                other => {
                    return Err(ResultsError::UnknownColumn {
                        path: path.clone(),
                        column: other.to_string(),
                        columns: vec![],
                    });
                }
            }
            .unwrap_or(f64::NAN))
        };
        let mut out = Vec::new();
        for &c in columns {
            let v = outcomes.iter().map(|o| value(o, c)).collect::<Result<Vec<f64>, _>>()?;
            let a = ArrayD::from_shape_vec(IxDyn(&shape), v).map_err(|e| not(e.to_string()))?;
            out.push((c.to_string(), a));
        }
        let lifted: Vec<bool> = outcomes.iter().map(|o| o.outcome.lift_off.is_some()).collect();
        let lifted =
            ArrayD::from_shape_vec(IxDyn(&shape), lifted).map_err(|e| not(e.to_string()))?;
        Ok(Cube { path, spec: spec.clone(), axes, columns: out, lifted })
    }

    /// The index of the axis of parameter `name`.
    pub fn axis(&self, name: &str) -> Option<usize> {
        self.axes.iter().position(|a| a.name.as_str() == name)
    }

    /// The ids of the designs whose stroke did not lift off (the cube is in design-id order).
    pub fn not_lifted(&self) -> Vec<u64> {
        self.lifted.iter().enumerate().filter(|(_, l)| !**l).map(|(i, _)| i as u64).collect()
    }

    /// A requested column's array.
    pub fn column(&self, name: &str) -> Option<&ArrayD<f64>> {
        self.columns.iter().find(|(c, _)| c == name).map(|(_, a)| a)
    }
}

/// Every page of `path` (a results file, or each shard file of a directory) checked against its
/// CRC-32, whatever columns a cube of it would decode: what an analysis of the whole file checks
/// first (`csea fit`, `csea map`), so that it does not run on a file that is partly corrupted.
pub fn check_every_page(path: &Path) -> Result<csea_parquet::Pages, ResultsError> {
    let files = match path.is_dir() {
        true => csea_results::shard_paths(path)?.0,
        false => vec![path.to_path_buf()],
    };
    let mut pages = csea_parquet::Pages::default();
    for f in &files {
        pages += csea_results::checked::pages(f, None)?;
    }
    Ok(pages)
}

/// Whether a results file of `spec` at layout `version`, whose numeric columns are `numeric`, has
/// the numeric column `c`: if not, why (a column its layout predates, an outcome its sweep did not
/// store, or an unknown name with the nearest known one).
pub fn check_column(
    path: &Path,
    spec: &Spec,
    version: u32,
    numeric: &[String],
    c: &str,
) -> Result<(), ResultsError> {
    if numeric.iter().any(|n| n == c) {
        return Ok(());
    }
    if let Some(e) = provenance::older_schema(path, version, c) {
        return Err(e);
    }
    if csea_dynamics::outcome_column(c).is_some() && !spec.grid().stores(c) {
        let stored = spec.grid().outcomes().iter().map(|c| c.name.to_string()).collect();
        return Err(ResultsError::NotStored {
            path: path.to_path_buf(),
            column: c.to_string(),
            stored,
        });
    }
    Err(ResultsError::UnknownColumn {
        path: path.to_path_buf(),
        column: c.to_string(),
        columns: numeric.to_vec(),
    })
}

/// The axes of a sweep, as a cube has them.
pub fn axes_of(spec: &Spec) -> Vec<CubeAxis> {
    spec.grid().axes().iter().map(|a| CubeAxis::new(a.name, a.values.clone())).collect()
}

/// The names of the numeric columns of a parquet file (from its schema alone).
pub fn numeric_columns(path: &Path) -> Result<Vec<String>, ResultsError> {
    let file = std::fs::File::open(path).map_err(ResultsError::io("opening", path))?;
    let schema = ParquetReader::new(file)
        .schema()
        .map_err(csea_results::checked::unreadable("reading the schema of", path))?;
    Ok(schema
        .iter()
        .filter(|(_, f)| DataType::from_arrow_field(f).is_primitive_numeric())
        .map(|(n, _)| n.to_string())
        .collect())
}

/// The outcome columns a cube can hold, as a results table names them: every
/// [`csea_dynamics::OUTCOMES`], `steps` and `rhs_evals`.
fn outcome_columns() -> impl Iterator<Item = &'static str> {
    csea_dynamics::OUTCOMES.iter().map(|c| c.name).chain(["steps", "rhs_evals"])
}

impl Cube {
    /// A whole results table held in memory (e.g. a data frame handed over from Python) as a cube.
    /// A frame carries no metadata, so the sweep is read off its columns: the axes are the
    /// parameter columns between `design` and the first outcome (as every results table orders
    /// them), each
    /// with its values in order of first appearance; the base is the first row's other parameters.
    /// The frame must then be that grid, row for row in design order (not filtered, not
    /// re-sorted), which is checked; `what` names it in errors.
    pub fn from_frame(df: &polars::prelude::DataFrame, what: &str) -> Result<Cube, ResultsError> {
        let path = PathBuf::from(what);
        let not = |reason: String| ResultsError::NotResults { path: path.clone(), reason };
        let names: Vec<String> = df.get_column_names().iter().map(|c| c.to_string()).collect();
        let first_outcome = names.iter().position(|c| outcome_columns().any(|o| o == c));
        let (Some(0), Some(end), true) = (
            names.iter().position(|c| c == "design"),
            first_outcome,
            names.iter().any(|c| c == "status"),
        ) else {
            return Err(not(format!(
                "not a csea results table: it needs `design` as its first column, an outcome \
                 column and `status` (columns: {})",
                names.join(", ")
            )));
        };
        let (spec, axis_names, axis_columns) = frame_spec(df, what, &names, end)?;
        let grid = spec.grid();
        let rows = df.height();
        let ids = df
            .column("design")
            .and_then(|c| c.cast(&DataType::UInt64))
            .map_err(ResultsError::parquet("reading", what))?;
        let ids = ids.u64().map_err(ResultsError::parquet("reading", what))?;
        let in_order = ids.iter().enumerate().all(|(i, id)| id == Some(i as u64));
        let on_grid = grid.len() == rows as u64
            && grid.params_range(0, grid.len()).enumerate().all(|(i, p)| {
                axis_names.iter().zip(&axis_columns).all(|(&n, c)| {
                    let v = p.get(n);
                    c[i].as_deref().is_some_and(|t| t.trim_matches('"') == cell_text(v))
                })
            });
        if !in_order || !on_grid {
            return Err(not(format!(
                "its {rows} rows are not the whole grid of its axis columns ({}) in design order; \
                 a filtered or re-sorted frame cannot be fitted: pass the results file, or the \
                 whole frame",
                axis_names.iter().map(|n| n.as_str()).collect::<Vec<_>>().join(", ")
            )));
        }
        let axes = axes_of(&spec);
        let (columns, lifted) = frame_outcomes(df, what, &names, &axes)?;
        Ok(Cube { path, spec, axes, columns, lifted })
    }
}

/// One column of a frame as the text of its values in a sweep file (numbers as `{:?}`, choices
/// quoted; null, and an empty choice, as `None`).
fn frame_values(
    df: &polars::prelude::DataFrame,
    what: &str,
    name: ParamName,
) -> Result<Vec<Option<String>>, ResultsError> {
    let c = df.column(name.as_str()).map_err(ResultsError::parquet("reading", what))?;
    let text = |v: Option<String>| v.filter(|t| !t.is_empty());
    Ok(match name.is_numeric() {
        true => {
            let c = c.cast(&DataType::Float64).map_err(ResultsError::parquet("reading", what))?;
            let f = c.f64().map_err(ResultsError::parquet("reading", what))?;
            f.iter().map(|x| x.map(|x| format!("{x:?}"))).collect()
        }
        false => {
            let c = c.cast(&DataType::String).map_err(ResultsError::parquet("reading", what))?;
            let s = c.str().map_err(ResultsError::parquet("reading", what))?;
            s.iter().map(|x| text(x.map(|x| format!("\"{x}\"")))).collect()
        }
    })
}

/// The sweep a frame's columns describe: the axes are the parameter columns before the first outcome
/// (column `end`), each with its values in order of first appearance; the base the first value
/// that is not null of every other parameter. Returns it with the axes and their columns.
#[allow(clippy::type_complexity)]
fn frame_spec(
    df: &polars::prelude::DataFrame,
    what: &str,
    names: &[String],
    end: usize,
) -> Result<(Spec, Vec<ParamName>, Vec<Vec<Option<String>>>), ResultsError> {
    let not = |reason: String| ResultsError::NotResults { path: PathBuf::from(what), reason };
    let param = |c: &str| {
        ParamName::parse(c).map_err(|_| {
            not(format!("column `{c}` sits among the axis columns but is not a parameter"))
        })
    };
    let axis_names = names[1..end].iter().map(|c| param(c)).collect::<Result<Vec<_>, _>>()?;
    let mut text = String::from("name = \"frame\"\n[base]\n");
    for name in ParamName::ALL {
        if axis_names.contains(&name) || !names.iter().any(|c| c == name.as_str()) {
            continue;
        }
        // The first value that is not null: a CVT-only parameter is null on SEA rows.
        if let Some(v) = frame_values(df, what, name)?.into_iter().flatten().next() {
            text += &format!("{} = {v}\n", name.as_str());
        }
    }
    text += "[axes]\n";
    let mut axis_columns = Vec::new();
    for &name in &axis_names {
        let column = frame_values(df, what, name)?;
        let mut distinct: Vec<&str> = Vec::new();
        for v in &column {
            let v = v.as_deref().ok_or_else(|| not(format!("axis `{name}` has nulls")))?;
            if !distinct.contains(&v) {
                distinct.push(v);
            }
        }
        text += &format!("{} = {{ values = [{}] }}\n", name.as_str(), distinct.join(", "));
        axis_columns.push(column);
    }
    let spec = Spec::parse(what, &text)
        .map_err(|e| not(format!("its columns do not make a sweep: {e}")))?;
    Ok((spec, axis_names, axis_columns))
}

/// The outcome columns a frame holds, as arrays over `axes` (NaN where a stroke did not lift
/// off), and the lift-off mask from `status`.
#[allow(clippy::type_complexity)]
fn frame_outcomes(
    df: &polars::prelude::DataFrame,
    what: &str,
    names: &[String],
    axes: &[CubeAxis],
) -> Result<(Vec<(String, ArrayD<f64>)>, ArrayD<bool>), ResultsError> {
    let not = |reason: String| ResultsError::NotResults { path: PathBuf::from(what), reason };
    let present: Vec<&str> = outcome_columns().filter(|c| names.iter().any(|n| n == c)).collect();
    let frame_columns =
        df.select(present.iter().copied()).map_err(ResultsError::parquet("reading", what))?;
    let shape: Vec<usize> = axes.iter().map(|a| a.values.len()).collect();
    let mut columns = Vec::new();
    for c in frame_columns.columns() {
        let f = c.cast(&DataType::Float64).map_err(ResultsError::parquet("reading", what))?;
        let f = f.f64().map_err(ResultsError::parquet("reading", what))?;
        let v: Vec<f64> = f.iter().map(|x| x.unwrap_or(f64::NAN)).collect();
        let array = ArrayD::from_shape_vec(IxDyn(&shape), v);
        columns.push((c.name().to_string(), array.map_err(|e| not(format!("shape: {e}")))?));
    }
    let status = df.column("status").map_err(ResultsError::parquet("reading", what))?;
    let status = status.str().map_err(ResultsError::parquet("reading", what))?;
    let lift_off = csea_dynamics::Status::LiftOff.as_str();
    let mask: Vec<bool> = status.iter().map(|s| s == Some(lift_off)).collect();
    let lifted = ArrayD::from_shape_vec(IxDyn(&shape), mask);
    Ok((columns, lifted.map_err(|e| not(format!("shape: {e}")))?))
}

/// A parameter value as [`Cube::from_frame`] writes it into the sweep text (numbers as `{:?}`).
fn cell_text(v: ParamValue) -> String {
    match v {
        ParamValue::Number(x) => format!("{x:?}"),
        other => other.to_string(),
    }
}
