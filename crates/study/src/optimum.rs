//! The best CVT over a grid of motors (`csea optimize --sweep`, and `reproduce`'s maps): one
//! optimisation per design through the sweep crate's executor, and the tables and figures made of
//! them, as bytes.

use csea_dynamics::{LiftOff, ParamName, ParamValue, Params, Transmission, integrate};
use csea_grid::{Grid, Spec};
use csea_optimize::{
    Objective, OptimizeError, Optimum, ParetoPoint, Problem, ShapeOptimum, ShapeProblem,
};
use csea_results::Engine;
use csea_results::provenance;
use csea_results::table::{self, ColumnData};
use csea_sweep::Progress;
use csea_sweep::maprun::MapRun;
use std::sync::atomic::AtomicUsize;

use crate::error::Error;

/// The outcomes of `base` with the CVT (g0, r), or as an SEA (`None`); `None` without lift-off.
pub fn at(base: &Params, cvt: Option<(f64, f64)>) -> Option<LiftOff> {
    let p = match cvt {
        Some((g0, r)) => Params { transmission: Transmission::Cvt, g0, r, ..*base },
        None => Params { transmission: Transmission::Sea, ..*base },
    };
    integrate(&p.validate().ok()?).outcome.lift_off
}

/// The paper's criteria's CVT ([`csea_optimize::paper_criteria`]) and the SEA on `base`, judged by `objective`'s measure (the apex height \[m\],
/// or v_max \[m/s\] for `max-v`); `None` without lift-off.
pub fn reference_velocities(base: &Params, objective: Objective) -> (Option<f64>, Option<f64>) {
    let v = |cvt| at(base, cvt).map(|l| objective.velocity(&l));
    (v(Some(csea_optimize::paper_criteria(base))), v(None))
}

/// Euler's take-off velocity at one time step, beside the adaptive integrator's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EulerStroke {
    /// The time step \[s\].
    pub dt: f64,
    /// v_liftoff by Euler at `dt` \[m/s\] (None: no lift-off within the horizon).
    pub v_liftoff: Option<f64>,
    /// `lift_off`, `no_lift_off` or `diverged`.
    pub status: &'static str,
}

/// Whether the paper's integrator agrees with a reported optimum: its v_liftoff by Euler at dt =
/// 1e-4 s (the paper's) and 1e-5 s beside the adaptive value the optimiser found.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EulerCheck {
    /// The adaptive integrator's v_liftoff of the design \[m/s\].
    pub v_liftoff_adaptive: Option<f64>,
    pub euler: Vec<EulerStroke>,
}

/// The time steps of an [`EulerCheck`] \[s\].
pub const EULER_CHECK_DTS: [f64; 2] = [1e-4, 1e-5];

/// The design `p`'s stroke with `integrator` (and, for Euler, `dt`); None where it is invalid.
fn stroke_by(
    p: &Params,
    integrator: csea_dynamics::Integrator,
    dt: f64,
) -> Option<csea_dynamics::Outcome> {
    let q = Params { integrator, dt, ..*p };
    q.validate().ok().map(|d| integrate(&d).outcome)
}

/// Euler's strokes of the design `p` at each of [`EULER_CHECK_DTS`].
fn euler_strokes(p: &Params) -> Vec<EulerStroke> {
    let euler = csea_dynamics::Integrator::Euler;
    EULER_CHECK_DTS
        .iter()
        .map(|&dt| {
            let o = stroke_by(p, euler, dt);
            EulerStroke {
                dt,
                v_liftoff: o.and_then(|o| o.lift_off).map(|l| l.v_liftoff),
                status: o.map_or("invalid", |o| o.status.as_str()),
            }
        })
        .collect()
}

/// The [`EulerCheck`] of the design `p` (run adaptive for the reference, Euler at each of
/// [`EULER_CHECK_DTS`]).
pub fn euler_check(p: &Params) -> EulerCheck {
    let adaptive = stroke_by(p, csea_dynamics::Integrator::Adaptive, p.dt);
    EulerCheck {
        v_liftoff_adaptive: adaptive.and_then(|o| o.lift_off).map(|l| l.v_liftoff),
        euler: euler_strokes(p),
    }
}

/// The Euler check of `p` as its take-off velocities alone, one per [`EULER_CHECK_DTS`].
pub fn euler_velocities(p: &Params) -> Vec<Option<f64>> {
    euler_strokes(p).into_iter().map(|e| e.v_liftoff).collect()
}

/// [`euler_velocities`] of many designs (None: no optimum, so no check), by the batched kernel on
/// `threads` threads: the same numbers, bit for bit (a map's Euler checks, after its searches).
pub fn euler_velocities_batched(
    designs: &[Option<Params>],
    threads: Option<usize>,
) -> Result<Vec<Vec<Option<f64>>>, Error> {
    let mut out = vec![Vec::new(); designs.len()];
    for &dt in &EULER_CHECK_DTS {
        let euler = csea_dynamics::Integrator::Euler;
        let at_dt: Vec<_> = designs
            .iter()
            .map(|p| p.and_then(|p| Params { integrator: euler, dt, ..p }.validate().ok()))
            .collect();
        for (o, r) in csea_sweep::execute::euler_batched(&at_dt, threads)?.into_iter().zip(&mut out)
        {
            r.push(o.and_then(|o| o.lift_off).map(|l| l.v_liftoff));
        }
    }
    Ok(out)
}

/// The columns of the Euler check of an optimised grid: `euler_v_liftoff_dt_1e-4`, … \[m/s\].
fn euler_columns(rows: impl Iterator<Item = Vec<Option<f64>>>) -> Vec<(String, ColumnData)> {
    let rows: Vec<Vec<Option<f64>>> = rows.collect();
    EULER_CHECK_DTS
        .iter()
        .enumerate()
        .map(|(k, dt)| {
            let col = rows.iter().map(|r| r.get(k).copied().flatten()).collect();
            (format!("euler_v_liftoff_dt_{dt:e}"), ColumnData::OptF64(col))
        })
        .collect()
}

/// The search, objective and constraints of a problem, in one line (the `csea.optimize`
/// metadata, and `csea optimize`'s heading).
pub fn describe(p: &Problem) -> String {
    let s = &p.search;
    let r_hi = match s.r_max {
        Some(m) => format!("min({m}, {} g0²/(2·stroke))", s.r_limit_fraction),
        None => format!("{} g0²/(2·stroke)", s.r_limit_fraction),
    };
    let mut text = match p.objective {
        Objective::MinPeakForce { min_v } => {
            format!("min-peak-force with v_liftoff >= {min_v} m/s")
        }
        o => o.name().to_string(),
    };
    if let Some(f) = p.max_force {
        text.push_str(&format!(", peak_output_force <= {f} N"));
    }
    text.push_str(&format!("; g0 in [{}, {}], r in [{}, {r_hi}]", s.g0.0, s.g0.1, s.r_min));
    if p.equal_stroke {
        text.push_str(", equal stroke");
    }
    text.push_str(&format!(", integrator {}", p.base.integrator.name()));
    text
}

/// One design of an optimised grid (a map's checkpoint keeps it as MessagePack).
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct MapRow {
    pub params: Params,
    #[serde(with = "csea_optimize::recorded")]
    pub optimum: Result<Optimum, OptimizeError>,
    /// The objective's velocity (v_liftoff, or v_max for `max-v`) \[m/s\] with the paper's CVT
    /// and as an SEA (None: no lift-off).
    pub v_paper: Option<f64>,
    pub v_sea: Option<f64>,
    /// The optimum's v_liftoff by Euler at each of [`EULER_CHECK_DTS`] (its `euler_check`).
    pub euler: Vec<Option<f64>>,
}

/// The grid of `spec` without its transmission axis (the CVT is what is optimised). Refuses g0
/// and r axes: the optimiser chooses them.
pub fn cvt_grid(spec: &Spec, file: &str) -> Result<Grid, Error> {
    let axes = spec.grid().axes();
    if let Some(rows) = spec.grid().sample() {
        return Err(Error::input(
            format!("{file}: {} sampled rows", rows.rows()),
            "the best CVT is searched over a grid of axes, not over a sample or a designs table",
        ));
    }
    if let Some(a) = axes.iter().find(|a| a.name == ParamName::G0 || a.name == ParamName::R) {
        return Err(Error::input(
            format!("{file}: axis {}", a.name),
            "optimize chooses g0 and r itself, so they cannot be axes of the grid; bound the \
             search with g0_min, g0_max, r_min, r_max",
        ));
    }
    let axes = axes.iter().filter(|a| a.name != ParamName::Transmission).cloned().collect();
    // The derived parameters and the variables they read follow each design's axes.
    let grid = Grid::new(*spec.grid().base(), axes).expect("a sub-grid of a valid grid");
    Ok(grid
        .with_derived(spec.grid().derived().to_vec())
        .with_variables(spec.grid().variables().to_vec()))
}

/// How a map runs: in memory (`csea reproduce`), or in chunks kept as checkpoints, which a stop
/// request (set to a signal number) ends and a resume continues (`csea optimize --sweep`).
#[derive(Clone, Copy)]
pub enum MapExec<'a> {
    Memory,
    Checkpointed { run: &'a MapRun, stop: &'a AtomicUsize },
}

/// `f` of each block of `grid`'s designs, run as `exec` says.
pub(crate) fn run_blocks<T: serde::Serialize + serde::de::DeserializeOwned + Send>(
    grid: &Grid,
    threads: Option<usize>,
    progress: &dyn Progress,
    exec: MapExec,
    f: impl Fn(Vec<Params>) -> Vec<T> + Sync,
) -> Result<Vec<T>, Error> {
    Ok(match exec {
        MapExec::Memory => csea_sweep::execute::map_grid_blocks(grid, threads, progress, f)?,
        MapExec::Checkpointed { run, stop } => {
            csea_sweep::maprun::run_map(grid, run, threads, stop, progress, f)?
        }
    })
}

/// The optimum of every design of `grid` (each a copy of `template` with that design as its
/// base), with the paper's CVT and the SEA beside it.
pub fn optimum_map(
    grid: &Grid,
    template: &Problem,
    threads: Option<usize>,
    progress: &dyn Progress,
    exec: MapExec,
) -> Result<Vec<MapRow>, Error> {
    // A block's motors at once: their searches screen in lockstep, in full lanes.
    let mut rows = run_blocks(grid, threads, progress, exec, |block| {
        let problems: Vec<Problem> = (block.into_iter())
            .map(|mut base| {
                base.transmission = Transmission::Cvt;
                base.integrator = template.base.integrator;
                Problem { base, ..*template }
            })
            .collect();
        (problems.iter().zip(csea_optimize::optimize_many(&problems)))
            .map(|(p, optimum)| {
                let (v_paper, v_sea) = reference_velocities(&p.base, template.objective);
                MapRow { params: p.base, optimum, v_paper, v_sea, euler: Vec::new() }
            })
            .collect()
    })?;
    let designs: Vec<Option<Params>> = rows
        .iter()
        .map(|r| r.optimum.as_ref().ok().map(|o| Params { g0: o.g0, r: o.r, ..r.params }))
        .collect();
    for (r, e) in rows.iter_mut().zip(euler_velocities_batched(&designs, threads)?) {
        r.euler = e;
    }
    Ok(rows)
}

/// The columns every optimised grid ends with: the velocity `v` (`v_liftoff`, or `v_max` for
/// `max-v`) of the paper's CVT and of the SEA, the optimum's gains over them, and `status` (`ok`,
/// or why there is no optimum), from each row's optimum velocity (or error) and (paper, SEA) ones.
fn reference_columns(
    v_name: &str,
    optimum: impl Iterator<Item = Result<f64, String>>,
    references: impl Iterator<Item = (Option<f64>, Option<f64>)>,
) -> Vec<(String, ColumnData)> {
    let (v, status): (Vec<Option<f64>>, Vec<String>) =
        optimum.map(|o| (o.as_ref().ok().copied(), o.err().unwrap_or("ok".into()))).unzip();
    let (paper, sea): (Vec<Option<f64>>, Vec<Option<f64>>) = references.unzip();
    let gain = |other: &[Option<f64>]| {
        ColumnData::OptF64(v.iter().zip(other).map(|(a, b)| Some((*a)? - (*b)?)).collect())
    };
    vec![
        (format!("{v_name}_paper_cvt"), ColumnData::OptF64(paper.clone())),
        (format!("{v_name}_sea"), ColumnData::OptF64(sea.clone())),
        ("gain_over_paper_cvt".into(), gain(&paper)),
        ("gain_over_sea".into(), gain(&sea)),
        ("status".into(), ColumnData::Str(status)),
    ]
}

/// The `design` column and one column per axis of an optimised grid, from each row's parameters.
pub(crate) fn design_columns<'a>(
    grid: &Grid,
    params: impl ExactSizeIterator<Item = &'a Params> + Clone,
) -> Vec<(String, ColumnData)> {
    let mut cols = vec![("design".into(), ColumnData::U64((0..params.len() as u64).collect()))];
    for axis in grid.axes() {
        let vals: Vec<ParamValue> = match axis.name {
            csea_grid::Name::Param(n) => params.clone().map(|p| p.get(n)).collect(),
            csea_grid::Name::Var(v) => {
                let k = grid.variables().iter().position(|d| std::ptr::eq(d.var, v));
                let value = |id| grid.variable_values(id)[k.expect("a declared variable")];
                (0..params.len() as u64).map(|id| ParamValue::Number(value(id))).collect()
            }
        };
        let vals = vals.into_iter();
        let data = if axis.name.is_numeric() {
            ColumnData::F64(
                vals.map(|v| if let ParamValue::Number(x) = v { x } else { f64::NAN }).collect(),
            )
        } else {
            ColumnData::Str(vals.map(|v| v.text().unwrap_or("").to_string()).collect())
        };
        cols.push((axis.name.as_str().into(), data));
    }
    cols
}

/// The parquet table of an optimised grid (columns in docs/optimize.md).
pub fn map_bytes(
    spec: &Spec,
    grid: &Grid,
    problem: &Problem,
    rows: &[MapRow],
    engine: &Engine,
) -> Result<Vec<u8>, Error> {
    let mut cols = design_columns(grid, rows.iter().map(|r| &r.params));
    let ok = |r: &MapRow| r.optimum.as_ref().ok().copied();
    let opt = |f: fn(&Optimum) -> f64| {
        ColumnData::OptF64(rows.iter().map(|r| ok(r).map(|o| f(&o))).collect())
    };
    let count = |f: fn(&Optimum) -> u64| {
        ColumnData::U64(rows.iter().map(|r| ok(r).map_or(0, |o| f(&o))).collect())
    };
    let flag = |f: fn(&Optimum) -> bool| {
        ColumnData::Bool(rows.iter().map(|r| ok(r).is_some_and(|o| f(&o))).collect())
    };
    let named: Vec<(&str, ColumnData)> = vec![
        ("g0", opt(|o| o.g0)),
        ("r", opt(|o| o.r)),
        ("v_max", opt(|o| o.v_max)),
        ("v_liftoff", opt(|o| o.v_liftoff)),
        ("x_liftoff", opt(|o| o.x_liftoff)),
        ("apex_height", opt(|o| o.apex_height)),
        ("peak_output_force", opt(|o| o.peak_output_force)),
        ("objective", opt(|o| o.objective)),
        ("iterations", count(|o| o.iterations)),
        ("evaluations", count(|o| o.evaluations)),
        ("lane_strokes", count(|o| o.search.lane_strokes)),
        ("batches", count(|o| o.search.batches)),
        ("converged", flag(|o| o.converged)),
        ("g0_at_bound", flag(|o| o.g0_at_bound)),
        ("r_at_bound", flag(|o| o.r_at_bound)),
    ];
    cols.extend(named.into_iter().map(|(n, c)| (n.to_string(), c)));
    cols.extend(euler_columns(rows.iter().map(|r| r.euler.clone())));
    let jump = |o: &Optimum| problem.objective.velocity_of_line(o);
    let status = rows.iter().map(|r| r.optimum.as_ref().map(jump).map_err(|e| e.to_string()));
    let v_name = problem.objective.velocity_name();
    cols.extend(reference_columns(v_name, status, rows.iter().map(|r| (r.v_paper, r.v_sea))));
    let kv = provenance::of_optimized(spec, grid, engine, describe(problem));
    Ok(table::columns_bytes(cols, kv, "the optimum table")?)
}

/// The Pareto front of take-off velocity against peak output force as CSV (one row per point)
/// and as a figure, beside the paper's CVT and the SEA (None without lift-off).
pub fn pareto_files(
    problem: &Problem,
    front: &[ParetoPoint],
    paper: Option<LiftOff>,
    sea: Option<LiftOff>,
) -> Result<(Vec<u8>, csea_figures::Figure), Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "min_v_liftoff",
        "g0",
        "r",
        "v_liftoff",
        "v_max",
        "x_liftoff",
        "peak_output_force",
        "converged",
        "euler_v_liftoff_dt_1e-4",
        "euler_v_liftoff_dt_1e-5",
    ])?;
    for p in front {
        let o = &p.optimum;
        let cells = [p.min_v, o.g0, o.r, o.v_liftoff, o.v_max, o.x_liftoff, o.peak_output_force]
            .map(|x| x.to_string());
        let euler = euler_velocities(&Params { g0: o.g0, r: o.r, ..problem.base });
        let euler = euler.iter().map(|v| v.map_or(String::new(), |v| v.to_string()));
        let row: Vec<String> =
            cells.into_iter().chain([o.converged.to_string()]).chain(euler).collect();
        w.write_record(&row)?;
    }
    let csv = w.into_inner().map_err(|e| Error::Encode { what: "CSV", reason: e.to_string() })?;
    let pts: Vec<(f64, f64)> =
        front.iter().map(|p| (p.optimum.v_liftoff, p.optimum.peak_output_force)).collect();
    let pair = |l: Option<LiftOff>| l.map(|l| (l.v_liftoff, l.peak_output_force));
    let (paper, sea) = (pair(paper), pair(sea));
    let title = format!(
        "Best CVT: take-off velocity against peak output force (m2 = {} kg, km = {} N·s/m)",
        problem.base.m2, problem.base.km
    );
    let figure = csea_figures::pareto(&csea_figures::ParetoFront {
        title: &title,
        front: &pts,
        paper_cvt: paper,
        sea,
    })?;
    Ok((csv, figure))
}

/// One design of a grid optimised for its shape (`csea optimize --sweep --profile knots`).
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct ShapeRow {
    pub params: Params,
    #[serde(with = "csea_optimize::recorded")]
    pub optimum: Result<ShapeOptimum, OptimizeError>,
    pub v_paper: Option<f64>,
    pub v_sea: Option<f64>,
    /// The shape's v_liftoff by Euler at each of [`EULER_CHECK_DTS`] (its `euler_check`).
    pub euler: Vec<Option<f64>>,
}

/// The best shape of every design of `grid` (each a copy of `template` with that design as the
/// base of its line problem), with the paper's CVT and the SEA beside it.
pub fn shape_map(
    grid: &Grid,
    template: &ShapeProblem,
    threads: Option<usize>,
    progress: &dyn Progress,
    exec: MapExec,
) -> Result<Vec<ShapeRow>, Error> {
    shape_map_from(grid, template, &|_| None, threads, progress, exec)
}

/// [`shape_map`] with the best line of each design given by `known` where it is known already
/// (e.g. from [`optimum_map`] of the same line problem), so it is not searched again.
pub fn shape_map_from(
    grid: &Grid,
    template: &ShapeProblem,
    known: &(dyn Fn(&Params) -> Option<Optimum> + Sync),
    threads: Option<usize>,
    progress: &dyn Progress,
    exec: MapExec,
) -> Result<Vec<ShapeRow>, Error> {
    // A block's motors at once: their searches screen in lockstep, in full lanes.
    let mut rows = run_blocks(grid, threads, progress, exec, |block| {
        let problems: Vec<ShapeProblem> = (block.into_iter())
            .map(|mut base| {
                base.transmission = Transmission::Cvt;
                base.integrator = template.line.base.integrator;
                ShapeProblem { line: Problem { base, ..template.line }, ..*template }
            })
            .collect();
        let lines: Vec<Option<Optimum>> = problems.iter().map(|p| known(&p.line.base)).collect();
        (problems.iter().zip(csea_optimize::optimize_shapes_from(&problems, &lines)))
            .map(|(p, optimum)| {
                let base = p.line.base;
                let (v_paper, v_sea) = reference_velocities(&base, template.line.objective);
                ShapeRow { params: base, optimum, v_paper, v_sea, euler: Vec::new() }
            })
            .collect()
    })?;
    let designs: Vec<Option<Params>> = rows
        .iter()
        .map(|r| r.optimum.as_ref().ok().map(|o| csea_optimize::with_shape(&r.params, &o.gr)))
        .collect();
    for (r, e) in rows.iter_mut().zip(euler_velocities_batched(&designs, threads)?) {
        r.euler = e;
    }
    Ok(rows)
}

fn shape_ok(r: &ShapeRow) -> Option<&ShapeOptimum> {
    r.optimum.as_ref().ok()
}

/// The parquet table of a grid optimised for its shape: the axes, `gr_0` … `gr_{K−1}`, what a
/// stroke of the shape achieves, the best line and the references (docs/optimize.md).
pub fn shape_map_bytes(
    spec: &Spec,
    grid: &Grid,
    problem: &ShapeProblem,
    rows: &[ShapeRow],
    engine: &Engine,
) -> Result<Vec<u8>, Error> {
    let mut cols = design_columns(grid, rows.iter().map(|r| &r.params));
    let opt = |f: &dyn Fn(&ShapeOptimum) -> Option<f64>| {
        ColumnData::OptF64(rows.iter().map(|r| shape_ok(r).and_then(f)).collect())
    };
    for j in 0..problem.knots {
        cols.push((format!("gr_{j}"), opt(&|o| Some(o.gr[j]))));
    }
    let flag = |f: fn(&ShapeOptimum) -> bool| {
        ColumnData::Bool(rows.iter().map(|r| shape_ok(r).is_some_and(f)).collect())
    };
    let objective = problem.line.objective;
    let jump = move |o: &ShapeOptimum| objective.pick(o.v_max, o.v_liftoff, o.apex_height);
    let line_jump = move |l: &Optimum| objective.velocity_of_line(l);
    let v_name = objective.velocity_name();
    let named: Vec<(String, ColumnData)> = vec![
        ("v_max".into(), opt(&|o| Some(o.v_max))),
        ("v_liftoff".into(), opt(&|o| Some(o.v_liftoff))),
        ("x_liftoff".into(), opt(&|o| Some(o.x_liftoff))),
        ("apex_height".into(), opt(&|o| Some(o.apex_height))),
        ("peak_output_force".into(), opt(&|o| Some(o.peak_output_force))),
        ("objective".into(), opt(&|o| Some(o.objective))),
        (
            "iterations".into(),
            ColumnData::U64(rows.iter().map(|r| shape_ok(r).map_or(0, |o| o.iterations)).collect()),
        ),
        (
            "evaluations".into(),
            ColumnData::U64(
                rows.iter().map(|r| shape_ok(r).map_or(0, |o| o.evaluations)).collect(),
            ),
        ),
        (
            "lane_strokes".into(),
            ColumnData::U64(
                rows.iter().map(|r| shape_ok(r).map_or(0, |o| o.search.lane_strokes)).collect(),
            ),
        ),
        (
            "batches".into(),
            ColumnData::U64(
                rows.iter().map(|r| shape_ok(r).map_or(0, |o| o.search.batches)).collect(),
            ),
        ),
        ("converged".into(), flag(|o| o.converged)),
        ("line_won".into(), flag(|o| o.line_won)),
        ("gr_at_bound".into(), flag(|o| o.at_bound.iter().any(|&b| b))),
        (format!("{v_name}_best_line"), opt(&|o| o.line.as_ref().map(line_jump))),
        ("gain_over_best_line".into(), opt(&|o| o.line.as_ref().map(|l| jump(o) - line_jump(l)))),
    ];
    cols.extend(named);
    cols.extend(euler_columns(rows.iter().map(|r| r.euler.clone())));
    let status = rows.iter().map(|r| r.optimum.as_ref().map(jump).map_err(|e| e.to_string()));
    cols.extend(reference_columns(v_name, status, rows.iter().map(|r| (r.v_paper, r.v_sea))));
    let what = format!(
        "{}; shape of {} knots, gr in [{}, {}]{}",
        describe(&problem.line),
        problem.knots,
        problem.gr.0,
        problem.gr.1,
        if problem.full_travel { ", full travel" } else { "" }
    );
    let kv = provenance::of_optimized(spec, grid, engine, what);
    Ok(table::columns_bytes(cols, kv, "the optimum shape table")?)
}
