//! The co-design of every design of a grid (`csea optimize --vary … --sweep`): one
//! [`csea_optimize::codesign::codesign`] per design through the sweep crate's executor (in memory
//! or checkpointed, as the CVT maps), and the table made of them, as bytes.

use csea_dynamics::{OUTCOMES, Params};
use csea_grid::{Grid, Spec};
use csea_optimize::codesign::{CoDesign, Sense, Side, codesign};
use csea_optimize::{OptimizeError, Work, recorded};
use csea_results::Engine;
use csea_results::provenance;
use csea_results::table::{self, ColumnData};
use csea_sweep::Progress;

use crate::error::Error;
use crate::optimum::{MapExec, design_columns, run_blocks};

/// What one design's co-design found (a map's checkpoint keeps it as MessagePack, every f64 to
/// the bit).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CoRecord {
    /// The varied parameters' values, in the problem's order (None: the parameter does not apply
    /// to this design, e.g. the CVT's g0 of an SEA row, so it was not varied).
    pub values: Vec<Option<f64>>,
    /// What limits each: "" (nothing), "lower", "upper", "model: REASON", or "not used".
    pub limited_by: Vec<String>,
    /// Every outcome of the best design's stroke, in the order of [`OUTCOMES`] (None: null).
    pub outcomes: Vec<Option<f64>>,
    pub objective: f64,
    pub converged: bool,
    pub work: Work,
}

/// One design of a co-designed grid: its parameters before the co-design, and what it found.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct CoRow {
    pub params: Params,
    #[serde(with = "recorded")]
    pub optimum: Result<CoRecord, OptimizeError>,
}

fn ok(r: &CoRow) -> Option<&CoRecord> {
    r.optimum.as_ref().ok()
}

/// How a limit is written in the `NAME_limited_by` columns.
pub fn limited_text(side: &Option<Side>) -> String {
    match side {
        None => String::new(),
        Some(Side::Lower) => "lower".into(),
        Some(Side::Upper) => "upper".into(),
        Some(Side::Model(why)) => format!("model: {why}"),
    }
}

/// The co-design `template` (its varied parameters, boxes, objective and bounds) of every design
/// of `grid`, each design the base of its own problem with the template's integrator.
pub fn codesign_map(
    grid: &Grid,
    template: &CoDesign,
    threads: Option<usize>,
    progress: &dyn Progress,
    exec: MapExec,
) -> Result<Vec<CoRow>, Error> {
    run_blocks(grid, threads, progress, exec, |block| {
        block.into_iter().map(|base| row(template, base)).collect()
    })
}

/// The co-design of one design: `template` around `base`, varying only what applies to it (an
/// SEA row's spring, not the CVT's g0 and r beside it).
fn row(template: &CoDesign, mut base: Params) -> CoRow {
    base.integrator = template.base.integrator;
    let used: Vec<bool> = template.vary.iter().map(|v| base.applies(v.name)).collect();
    let vary = (template.vary.iter().zip(&used)).filter(|(_, u)| **u).map(|(v, _)| *v).collect();
    let problem = CoDesign { base, vary, ..template.clone() };
    let optimum = codesign(&problem).map(|o| {
        let (mut values, mut limited) = (o.values.into_iter(), o.limited.iter());
        let (values, limited_by) = used
            .iter()
            .map(|&u| match u {
                true => (values.next(), limited_text(limited.next().expect("one per value"))),
                false => (None, "not used".to_string()),
            })
            .unzip();
        CoRecord {
            values,
            limited_by,
            outcomes: OUTCOMES.iter().map(|c| (c.get)(&o.lift)).collect(),
            objective: o.objective,
            converged: o.converged,
            work: o.work,
        }
    });
    CoRow { params: base, optimum }
}

/// The search, objective and bounds of a co-design in one line (the `csea.optimize` metadata,
/// and the identity of a map's checkpoints).
pub fn describe(p: &CoDesign) -> String {
    let vary: Vec<String> =
        p.vary.iter().map(|v| format!("{} in [{}, {}]", v.name.as_str(), v.lo, v.hi)).collect();
    let sense = match p.sense {
        Sense::Maximize => "maximise",
        Sense::Minimize => "minimise",
    };
    let mut text = format!("co-design: {sense} {}; vary {}", p.objective.name, vary.join(", "));
    for b in &p.bounds {
        text.push_str(&format!(", {}", b.text()));
    }
    text.push_str(&format!(", integrator {}", p.base.integrator.name()));
    text
}

/// The parquet table of a co-designed grid (columns in docs/optimize.md): the design and its axes,
/// each varied parameter's value and what limits it, every outcome of the best design, the
/// objective, the search's work and `status`.
pub fn codesign_map_bytes(
    spec: &Spec,
    grid: &Grid,
    template: &CoDesign,
    rows: &[CoRow],
    engine: &Engine,
) -> Result<Vec<u8>, Error> {
    let mut cols = design_columns(grid, rows.iter().map(|r| &r.params));
    for (i, v) in template.vary.iter().enumerate() {
        let values = rows.iter().map(|r| ok(r).and_then(|o| o.values[i])).collect();
        cols.push((v.name.as_str().to_string(), ColumnData::OptF64(values)));
        let limited = rows.iter().map(|r| ok(r).map_or(String::new(), |o| o.limited_by[i].clone()));
        cols.push((format!("{}_limited_by", v.name.as_str()), ColumnData::Str(limited.collect())));
    }
    for (k, c) in OUTCOMES.iter().enumerate() {
        let values = rows.iter().map(|r| ok(r).and_then(|o| o.outcomes[k])).collect();
        cols.push((c.name.to_string(), ColumnData::OptF64(values)));
    }
    let count = |f: fn(&Work) -> u64| {
        ColumnData::U64(rows.iter().map(|r| ok(r).map_or(0, |o| f(&o.work))).collect())
    };
    cols.push((
        "objective".into(),
        ColumnData::OptF64(rows.iter().map(|r| ok(r).map(|o| o.objective)).collect()),
    ));
    cols.push((
        "converged".into(),
        ColumnData::Bool(rows.iter().map(|r| ok(r).is_some_and(|o| o.converged)).collect()),
    ));
    cols.push(("evaluations".into(), count(|w| w.strokes)));
    cols.push(("lane_strokes".into(), count(|w| w.lane_strokes)));
    let status = rows.iter().map(|r| match &r.optimum {
        Ok(_) => "ok".to_string(),
        Err(e) => e.to_string(),
    });
    cols.push(("status".into(), ColumnData::Str(status.collect())));
    let kv = provenance::of_optimized(spec, grid, engine, describe(template));
    Ok(table::columns_bytes(cols, kv, "the co-design table")?)
}
