//! The results table's columns, as a value of the grid: one row per design, in design-id order:
//! `design` (u64), one column per sampled parameter or variable (in the sample's order, f64), a
//! designs table's text columns (string), one column per axis (in axis order), the outcomes of
//! `csea_dynamics::OUTCOMES` in their order (f64, null without lift-off), `steps` (u64), `status`
//! (string), `rhs_evals` (u64), then every parameter that is not an axis (its value; null where it
//! does not apply: a profile's unset knot parameters, the CVT's own on SEA rows), then every
//! declared variable that is not an axis or sampled (its value). Numbers are SI, each column's
//! unit in its field metadata ([`unit`], a variable's as declared).

use csea_dynamics::{Integrated, ParamName, ParamValue, Transmission};
use csea_grid::{Grid, Name};
use polars::prelude::*;
use polars_arrow::array::{Array, PrimitiveArray, Utf8ViewArray};
use polars_arrow::bitmap::Bitmap;
use polars_arrow::datatypes::ArrowDataType;

/// The schema of the results table of `grid` (the columns of [`frame`], without rows).
pub fn schema(grid: &Grid) -> Schema {
    frame(grid, 0, &[]).expect("an empty frame of the table's columns").schema().as_ref().clone()
}

/// Whether the outcome column `name` is written without compression (its declaration's
/// [`csea_dynamics::OutcomeColumn::compressed`]); every other column is compressed with Snappy.
pub(crate) fn uncompressed(name: &str) -> bool {
    csea_dynamics::outcome_column(name).is_some_and(|c| !c.compressed)
}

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
pub fn chunk_columns<'g>(
    grid: &'g Grid,
    start: u64,
    results: &[Integrated],
) -> Vec<(&'g str, ChunkColumn)> {
    use ChunkColumn::Values;
    let n = results.len();
    let mut columns: Vec<(&'g str, ChunkColumn)> = Vec::with_capacity(8 + ParamName::ALL.len());
    let ids: Vec<u64> = (start..start + n as u64).collect();
    columns.push(("design", Values(Box::new(PrimitiveArray::from_vec(ids)))));
    // Each sampled parameter's own value on every row (the sample's row is the slowest digit).
    if let Some(sample) = grid.sample() {
        let per = grid.axes_len();
        // The rows of the chunk, in order: row r's key is r − the first row (first appearance).
        let (first, last) = (start / per, (start + n as u64).div_ceil(per));
        let keys: Vec<u32> =
            (start..start + n as u64).map(|id| (id / per - first) as u32).collect();
        for (k, &name) in sample.names().iter().enumerate() {
            let values = (first..last).map(|r| sample.row(r)[k]);
            let values = param_array(name, values, (last - first) as usize);
            columns.push((name.as_str(), ChunkColumn::Keys { keys: keys.clone(), values }));
        }
        // A designs table's text columns: the row's own texts.
        if let Some(labels) = grid.labels() {
            for (k, name) in labels.names.iter().enumerate() {
                let texts: Vec<&str> = (first..last).map(|r| labels.text(r, k)).collect();
                let values = Box::new(Utf8ViewArray::from_slice_values(texts));
                columns.push((name.as_str(), ChunkColumn::Keys { keys: keys.clone(), values }));
            }
        }
    }
    // Each axis column by the mixed-radix rule (design id = index over the axes, last fastest):
    // the value index of axis k at id is (id / stride_k) % len_k, walked from `start` without a
    // division per row (it moves on every stride_k ids and wraps at len_k).
    let mut stride = grid.axes_len();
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
    columns.extend(outcome_columns(grid, results));
    columns.extend(parameter_columns(grid, start, n, transmission.as_ref()));
    // The declared variables no axis or sample sets: their one value.
    for d in grid.variables() {
        let name = Name::Var(d.var);
        if !grid.is_axis(name) && !grid.is_sampled(name) {
            let value = ParamValue::Number(d.value.unwrap_or(f64::NAN));
            columns.push((d.var.name.as_str(), ChunkColumn::Constant(value)));
        }
    }
    columns
}

/// The outcome columns the grid stores ([`Grid::outcomes`]) and the counts (`steps`, `status`,
/// `rhs_evals`) of `results`, in the table's order.
fn outcome_columns(grid: &Grid, results: &[Integrated]) -> Vec<(&'static str, ChunkColumn)> {
    use ChunkColumn::Values;
    let n = results.len();
    let stored = grid.outcomes();
    let k_stored = stored.len();
    let mut columns: Vec<(&'static str, ChunkColumn)> = Vec::with_capacity(k_stored + 3);
    // The outcome columns and the counts, gathered in one pass over the outcomes (a chunk's
    // outcomes fill most of a core's L2 cache; a pass per column read them again each time) into
    // one buffer, column after column, that the columns share: the values (0 where a stroke did
    // not lift off, which the validity then marks null).
    let lifted: Bitmap = results.iter().map(|r| r.outcome.lift_off.is_some()).collect();
    let validity = (lifted.unset_bits() > 0).then_some(lifted);
    let mut flat = vec![0.0f64; k_stored * n];
    let (mut steps, mut rhs_evals) = (vec![0u64; n], vec![0u64; n]);
    // The rows, per outcome, where a stroke lifted off but the outcome is null (e.g. the Joule
    // heat where km = 0, the CVT's loss on SEA rows).
    let mut nulls: Vec<Vec<usize>> = vec![Vec::new(); k_stored];
    {
        let mut outcomes: Vec<&mut [f64]> = flat.chunks_exact_mut(n.max(1)).collect();
        for (i, r) in results.iter().enumerate() {
            if let Some(l) = &r.outcome.lift_off {
                for (k, (column, c)) in outcomes.iter_mut().zip(&stored).enumerate() {
                    match (c.get)(l) {
                        Some(v) => column[i] = v,
                        None => nulls[k].push(i),
                    }
                }
            }
            steps[i] = r.outcome.steps;
            rhs_evals[i] = r.rhs_evals;
        }
    }
    let flat = polars_buffer::Buffer::from_vec(flat);
    for (k, c) in stored.iter().enumerate() {
        let values = flat.clone().sliced(k * n..(k + 1) * n);
        let validity = match nulls[k].is_empty() {
            true => validity.clone(),
            false => {
                let mut valid: Vec<bool> =
                    results.iter().map(|r| r.outcome.lift_off.is_some()).collect();
                nulls[k].iter().for_each(|&i| valid[i] = false);
                Some(valid.into_iter().collect::<Bitmap>())
            }
        };
        let array = PrimitiveArray::new(ArrowDataType::Float64, values, validity);
        columns.push((c.name, Values(Box::new(array))));
    }
    columns.push(("steps", Values(Box::new(PrimitiveArray::from_vec(steps)))));
    let statuses = results.iter().map(|r| r.outcome.status);
    // A fieldless enum's discriminant is below 256.
    let (keys, order) = ChunkColumn::keys(statuses, |s| s as usize, 256);
    let values =
        Utf8ViewArray::from_slice_values(order.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    columns.push(("status", ChunkColumn::Keys { keys, values: Box::new(values) }));
    columns.push(("rhs_evals", Values(Box::new(PrimitiveArray::from_vec(rhs_evals)))));
    columns
}

/// The columns of the parameters that are not axes, for the `n` rows of designs from `start`: a
/// derived parameter's own value on each row (keys into its distinct values, as an axis), a
/// CVT-only parameter null on SEA rows (keys through the transmission axis's, `transmission`,
/// where it has one), and otherwise the base's one value.
fn parameter_columns(
    grid: &Grid,
    start: u64,
    n: usize,
    transmission: Option<&(Vec<u32>, Vec<ParamValue>)>,
) -> Vec<(&'static str, ChunkColumn)> {
    let derived: Vec<ParamName> = grid.derived().iter().map(|d| d.name).collect();
    let rows: Vec<csea_dynamics::Params> = match derived.is_empty() {
        true => Vec::new(),
        false => grid.params_range(start, start + n as u64).collect(),
    };
    let base = grid.base();
    let mut columns = Vec::new();
    for name in ParamName::ALL {
        if grid.axes().iter().any(|a| a.name == name) || grid.is_sampled(name) {
            continue;
        }
        let column = match (transmission, name.cvt_only()) {
            _ if derived.contains(&name) => derived_column(name, &rows),
            // A CVT-only parameter on a transmission axis: its value on CVT rows, null on SEA's
            // (a chunk of one transmission holds one of them).
            (Some((keys, order)), true) => {
                let value = |t: &ParamValue| match t {
                    ParamValue::Transmission(Transmission::Sea) => NOT_APPLICABLE,
                    _ => base.get(name),
                };
                match order.as_slice() {
                    [one] => ChunkColumn::Constant(value(one)),
                    _ => {
                        let values = param_array(name.into(), order.iter().map(value), order.len());
                        ChunkColumn::Keys { keys: keys.clone(), values }
                    }
                }
            }
            _ if !base.applies(name) => ChunkColumn::Constant(NOT_APPLICABLE),
            _ => ChunkColumn::Constant(base.get(name)),
        };
        columns.push((name.as_str(), column));
    }
    columns
}

/// A derived parameter's column: each row's own value (null where it does not apply), as keys
/// into the distinct values in order of first appearance.
fn derived_column(name: ParamName, rows: &[csea_dynamics::Params]) -> ChunkColumn {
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
    let values = param_array(name.into(), order.iter().copied(), order.len());
    ChunkColumn::Keys { keys, values }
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
fn param_array(name: Name, values: impl Iterator<Item = ParamValue>, n: usize) -> Box<dyn Array> {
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

/// The footer key of the arrow schema (parquet's key-value metadata), where field metadata lives.
pub(crate) const ARROW_SCHEMA_KEY: &str = "ARROW:schema";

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

/// The units of the columns of `grid`'s declared variables, as declared.
pub fn variable_units(grid: &Grid) -> Vec<(&'static str, &'static str)> {
    grid.variables().iter().map(|d| (d.var.name.as_str(), d.var.unit.as_str())).collect()
}

/// The arrow schema of `schema` stored in the footer, each column whose [`unit`] is known (or
/// given in `declared`, a variable's) carrying it in its field metadata under [`UNIT_KEY`]. Text
/// columns are `large_string` (arrow's oldest string type, which every reader's filters take;
/// pyarrow has no filter kernel for `string_view`): the pages are the same either way.
pub(crate) fn with_units(schema: &Schema, declared: &[(&str, &str)]) -> ArrowSchema {
    schema
        .to_arrow(CompatLevel::oldest())
        .into_iter()
        .map(|(name, mut field)| {
            let given = declared.iter().find(|(n, _)| *n == name.as_str()).map(|(_, u)| *u);
            if let Some(u) = unit(&name).or(given) {
                let metadata = [(PlSmallStr::from_static(UNIT_KEY), PlSmallStr::from(u))];
                field.metadata = Some(std::sync::Arc::new(metadata.into_iter().collect()));
            }
            (name, field)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use csea_dynamics::OUTCOMES;

    /// Each outcome column holds, on every row, its own design's outcome (null where the stroke
    /// did not lift off), and the counts their own design's, whether or not a chunk has rows
    /// without lift-off: the columns gathered in one pass are each the outcome's own.
    #[test]
    fn outcome_columns_hold_each_rows_own_outcomes() {
        let spec = csea_grid::Spec::parse(
            "outcomes.toml",
            "name = \"outcomes\"\n[axes]\nkm = { values = [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0] }\n",
        )
        .unwrap();
        let grid = spec.grid();
        let strokes: Vec<Integrated> = (0..7)
            .map(|id| csea_dynamics::integrate(&grid.params(id).validate().unwrap()))
            .collect();
        let mut some_not = strokes.clone();
        for i in [1, 4] {
            some_not[i].outcome.lift_off = None;
            some_not[i].outcome.status = csea_dynamics::Status::NoLiftOff;
            some_not[i].rhs_evals += 11;
        }
        for results in [strokes, some_not] {
            let df = frame(grid, 0, &results).unwrap();
            for (row, r) in results.iter().enumerate() {
                for c in &OUTCOMES {
                    let got = df.column(c.name).unwrap().get(row).unwrap().extract::<f64>();
                    let want = r.outcome.lift_off.as_ref().and_then(c.get);
                    assert_eq!(
                        got.map(f64::to_bits),
                        want.map(f64::to_bits),
                        "{} at {row}",
                        c.name
                    );
                }
                let count =
                    |name: &str| df.column(name).unwrap().get(row).unwrap().extract::<u64>();
                assert_eq!(count("steps"), Some(r.outcome.steps), "steps at {row}");
                assert_eq!(count("rhs_evals"), Some(r.rhs_evals), "rhs_evals at {row}");
            }
        }
    }

    /// Each axis column holds, on every row of any span of ids (chunks that start and end inside
    /// an axis's runs and wrap it), the value `Grid::params` gives that design.
    #[test]
    fn axis_columns_hold_each_designs_own_values() {
        let spec = csea_grid::Spec::parse(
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
                    let want = grid.params(start + row as u64).get(axis.name.param().unwrap());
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
