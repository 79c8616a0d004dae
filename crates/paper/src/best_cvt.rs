//! Beyond the paper: the best CVT for Simulation 2's motor (optimum, equal-stroke optimum, Pareto
//! front) and for every motor of a grid, as REPORT.md's section (its values) and its files.

use csea_dynamics::{Integrator, LiftOff, ParamName, ParamValue, Params, Transmission, paper};
use csea_grid::Grid;
use csea_optimize::{
    Objective, Optimum, PAPER_G0, PAPER_R, ParetoPoint, Problem, SearchBox, input_travel,
};
use serde::Serialize;

use crate::inputs::Inputs;
use csea_study::Artefact;
use csea_study::Error;
use csea_study::optimum::{MapExec, MapRow, map_bytes, optimum_map, pareto_files};

/// The section: the search, Simulation 2's motor, every motor of the grid.
#[derive(Debug, Serialize)]
pub struct BestCvtSection {
    pub search: SearchBox,
    /// The adaptive integrator's relative tolerance of the strokes.
    pub rtol: f64,
    pub sim2: Sim2Cvt,
    pub grid: CvtGrid,
    /// Every motor against the SEA with its best spring.
    pub fair: crate::fair_grid::FairGrid,
    /// Every motor's best CVT under a structural limit: the SEA's peak force there.
    pub limited: LimitedGrid,
}

/// The best CVT of every motor with its peak output force at most the SEA's at that motor (the
/// SEA with the paper's spring; its stall force F0 where that SEA does not lift off): no more
/// force on the structure than the SEA puts on it.
#[derive(Debug, Serialize)]
pub struct LimitedGrid {
    pub optimised: usize,
    pub converged: usize,
    /// Optima whose peak force is the limit (within 1e-6, relative): held by the structure.
    pub held: usize,
    /// Optima on the gear-ratio limit of R.
    pub r_at_bound: usize,
    /// Gains in apex height \[m\] over the paper's CVT, the SEA and the SEA with its best spring.
    pub over_paper: Option<Stats>,
    pub over_sea: Option<Stats>,
    pub over_best_sea: Option<Stats>,
    /// What the limit costs: the unlimited optimum's apex less this one's \[m\].
    pub cost: Option<Stats>,
    /// Motors where the paper's criteria's CVT itself exceeds the limit.
    pub paper_over_limit: usize,
}

/// Simulation 2's motor: the paper's CVT, the best, the best with equal stroke, the SEA, and the
/// Pareto front of v_liftoff against peak output force.
#[derive(Debug, Serialize)]
pub struct Sim2Cvt {
    /// Gravity \[m/s²\] (the heights).
    pub gravity: f64,
    pub paper: Option<LiftOff>,
    pub sea: Option<LiftOff>,
    pub best: Optimum,
    pub equal_stroke: Optimum,
    /// The gear-ratio bound of R at the best G0 \[1/m\].
    pub r_limit: f64,
    pub pareto: Vec<ParetoPoint>,
}

pub use crate::stats::Stats;

/// One motor and the best CVT's gain in apex height over the SEA there \[m\].
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MotorGain {
    pub km: f64,
    pub m2: f64,
    pub gain: f64,
}

/// Every motor of the grid.
#[derive(Debug, Serialize)]
pub struct CvtGrid {
    pub label: String,
    pub designs: usize,
    pub optimised: usize,
    pub converged: usize,
    pub r_at_bound: usize,
    pub g0_at_bound: usize,
    /// Gain in apex height \[m\] over the paper's CVT and over the SEA, where both lift off.
    pub over_paper: Option<Stats>,
    pub over_sea: Option<Stats>,
    /// Motors whose best CVT needs an input travel beyond the actuator's stroke.
    pub beyond_stroke: usize,
    /// The same with equal input and output stroke.
    pub equal_stroke_optimised: usize,
    pub equal_stroke_over_paper: Option<Stats>,
    pub equal_stroke_over_sea: Option<Stats>,
    /// The motors where the SEA beats the best CVT, of those compared.
    pub sea_wins: Vec<MotorGain>,
    pub sea_compared: usize,
    /// Whether the four maps were drawn (a full km × m2 grid).
    pub maps: bool,
}

/// The problem of the maps: the highest jump (`max-height`, the highest apex x_liftoff +
/// v_liftoff²/(2g)), CVT strokes by the adaptive integrator.
pub(crate) fn template(base: Params) -> Problem {
    Problem {
        base: Params { transmission: Transmission::Cvt, integrator: Integrator::Adaptive, ..base },
        objective: Objective::MaxHeight,
        search: SearchBox::default(),
        equal_stroke: false,
        max_force: None,
    }
}

/// The numeric values of one axis of `grid` (empty if it is not an axis).
pub(crate) fn axis_values(grid: &Grid, name: ParamName) -> Vec<f64> {
    let axis = grid.axes().iter().find(|a| a.name == name);
    let number = |v: &ParamValue| if let ParamValue::Number(x) = v { Some(*x) } else { None };
    axis.map(|a| a.values.iter().filter_map(number).collect()).unwrap_or_default()
}

/// Simulation 2's motor: the optimum, the equal-stroke optimum and the Pareto front (its CSV and
/// figure).
fn sim2(files: &mut Vec<Artefact>) -> Result<Sim2Cvt, Error> {
    let search = SearchBox::default();
    let sim2 = template(paper::simulation2(Transmission::Cvt));
    let opt = csea_optimize::optimize(&sim2)?;
    let eq = csea_optimize::optimize(&Problem { equal_stroke: true, ..sim2 })?;
    let at = |p: Params| -> Option<LiftOff> {
        p.validate().ok().and_then(|d| csea_dynamics::integrate(&d).outcome.lift_off)
    };
    let paper_l = at(Params { g0: PAPER_G0, r: PAPER_R, ..sim2.base });
    let sea_l = at(Params { transmission: Transmission::Sea, ..sim2.base });
    let extra: Vec<f64> = paper_l.map(|l| l.v_liftoff).into_iter().collect();
    let front = csea_optimize::pareto(&sim2, 10, &extra)?;
    let (csv, figure) = pareto_files(&sim2, &front, paper_l, sea_l)?;
    files.push(Artefact::new("pareto_sim2.csv", csv));
    files.extend(Artefact::figure("pareto_sim2", figure));
    Ok(Sim2Cvt {
        gravity: sim2.base.gravity,
        paper: paper_l,
        sea: sea_l,
        best: opt,
        equal_stroke: eq,
        r_limit: search.r_limit_fraction * opt.g0 * opt.g0 / (2.0 * sim2.base.stroke),
        pareto: front,
    })
}

/// Gains of the optimum over the paper's CVT and over the SEA, where both lift off.
fn gains(rows: &[MapRow]) -> (Vec<f64>, Vec<(f64, &MapRow)>) {
    let ok = |r: &MapRow| r.optimum.as_ref().ok().map(|o| o.apex_height);
    let paper = rows.iter().filter_map(|r| Some(ok(r)? - r.v_paper?)).collect();
    let sea = rows.iter().filter_map(|r| Some((ok(r)? - r.v_sea?, r))).collect();
    (paper, sea)
}

/// The section, its files, and the best lines of the grid's motors (the shapes start from them).
pub fn section(
    inp: &Inputs,
    grid: &Grid,
) -> Result<(BestCvtSection, Vec<Artefact>, Vec<MapRow>), Error> {
    let mut files = Vec::new();
    let sim2 = sim2(&mut files)?;

    // Every motor of the grid.
    let spec = &inp.optimize_spec;
    let template_all = template(*grid.base());
    let rows = optimum_map(grid, &template_all, None, inp.progress, MapExec::Memory)?;
    files.push(Artefact::new(
        "optimum.parquet",
        map_bytes(spec, grid, &template_all, &rows, &inp.engine)?,
    ));
    let ok: Vec<_> = rows.iter().filter_map(|r| r.optimum.as_ref().ok()).collect();
    let (gains_paper, gains_sea) = gains(&rows);
    let beyond = rows
        .iter()
        .filter_map(|r| r.optimum.as_ref().ok().map(|o| (r, o)))
        .filter(|(r, o)| input_travel(o.g0, o.r, r.params.stroke) > r.params.stroke * (1.0 + 1e-9))
        .count();
    // The same map with the paper's equal input and output stroke.
    let template_eq = Problem { equal_stroke: true, ..template_all };
    let rows_eq = optimum_map(grid, &template_eq, None, inp.progress, MapExec::Memory)?;
    files.push(Artefact::new(
        "optimum_equal_stroke.parquet",
        map_bytes(spec, grid, &template_eq, &rows_eq, &inp.engine)?,
    ));
    let (gp_eq, gs_eq) = gains(&rows_eq);
    let gs_eq: Vec<f64> = gs_eq.iter().map(|(d, _)| *d).collect();
    let gs: Vec<f64> = gains_sea.iter().map(|(d, _)| *d).collect();
    let sea_wins = gains_sea
        .iter()
        .filter(|(d, _)| *d < 0.0)
        .map(|(d, r)| MotorGain { km: r.params.km, m2: r.params.m2, gain: *d })
        .collect();
    let map_files = maps(grid, &rows)?;
    let summary = CvtGrid {
        label: inp.optimize_label.clone(),
        designs: rows.len(),
        optimised: ok.len(),
        converged: ok.iter().filter(|o| o.converged).count(),
        r_at_bound: ok.iter().filter(|o| o.r_at_bound).count(),
        g0_at_bound: ok.iter().filter(|o| o.g0_at_bound).count(),
        over_paper: Stats::of(&gains_paper),
        over_sea: Stats::of(&gs),
        beyond_stroke: beyond,
        equal_stroke_optimised: rows_eq.iter().filter(|r| r.optimum.is_ok()).count(),
        equal_stroke_over_paper: Stats::of(&gp_eq),
        equal_stroke_over_sea: Stats::of(&gs_eq),
        sea_wins,
        sea_compared: gains_sea.len(),
        maps: !map_files.is_empty(),
    };
    files.extend(map_files);
    let (fair, fair_files) = crate::fair_grid::section(inp, grid, &rows)?;
    files.extend(fair_files);
    let limited = limited(inp, &template_all, &rows, &fair.apex)?;
    let section = BestCvtSection {
        search: SearchBox::default(),
        rtol: Params::default().rtol,
        sim2,
        grid: summary,
        fair,
        limited,
    };
    Ok((section, files, rows))
}

/// Every motor's best CVT under the SEA's peak force there ([`LimitedGrid`]); `free` the same
/// map without the limit, `best_sea` each motor's best SEA apex. Where the free optimum already
/// meets the limit it is the limited one too (the best of a larger set, and inside the smaller):
/// only the other motors are searched again.
fn limited(
    inp: &Inputs,
    template: &Problem,
    free: &[MapRow],
    best_sea: &[Option<f64>],
) -> Result<LimitedGrid, Error> {
    let limit = |p: &Params| {
        let sea = csea_study::optimum::at(p, None);
        sea.map_or(p.stall_force, |l| l.peak_output_force)
    };
    let limits: Vec<f64> = free.iter().map(|r| limit(&r.params)).collect();
    let meets = |i: usize| free[i].optimum.as_ref().is_ok_and(|o| o.peak_output_force <= limits[i]);
    let again: Vec<usize> = (0..free.len()).filter(|&i| !meets(i)).collect();
    let problems: Vec<Problem> = (again.iter())
        .map(|&i| {
            let base = Params { transmission: Transmission::Cvt, ..free[i].params };
            Problem { base, max_force: Some(limits[i]), ..*template }
        })
        .collect();
    let searched =
        csea_sweep::execute::map_designs_blocks(&problems, None, inp.progress, |block| {
            csea_optimize::optimize_many(block)
        })?;
    let mut optima: Vec<Option<Optimum>> =
        free.iter().map(|r| r.optimum.as_ref().ok().copied()).collect();
    for (&i, o) in again.iter().zip(searched) {
        optima[i] = o.ok();
    }
    let gains = |f: &dyn Fn(usize, &MapRow, Optimum) -> Option<f64>| {
        let v: Vec<f64> =
            (free.iter().enumerate()).filter_map(|(i, r)| f(i, r, optima[i]?)).collect();
        Stats::of(&v)
    };
    let opt: Vec<(usize, Optimum)> =
        optima.iter().enumerate().filter_map(|(i, o)| Some((i, (*o)?))).collect();
    let paper_over = |r: &MapRow, f: f64| {
        let p = Params { transmission: Transmission::Cvt, ..r.params };
        let paper = csea_study::optimum::at(&p, Some(csea_optimize::paper_criteria(&p)));
        paper.is_some_and(|l| l.peak_output_force > f)
    };
    Ok(LimitedGrid {
        optimised: opt.len(),
        converged: opt.iter().filter(|(_, o)| o.converged).count(),
        held: opt.iter().filter(|(i, o)| o.peak_output_force >= limits[*i] * (1.0 - 1e-6)).count(),
        r_at_bound: opt.iter().filter(|(_, o)| o.r_at_bound).count(),
        over_paper: gains(&|_, r, o| Some(o.apex_height - r.v_paper?)),
        over_sea: gains(&|_, r, o| Some(o.apex_height - r.v_sea?)),
        over_best_sea: gains(&|i, _, o| Some(o.apex_height - best_sea.get(i).copied()??)),
        cost: gains(&|_, r, o| Some(r.optimum.as_ref().ok()?.apex_height - o.apex_height)),
        paper_over_limit: free.iter().zip(&limits).filter(|(r, f)| paper_over(r, **f)).count(),
    })
}

/// The four maps of the best CVT over (km, m2).
fn maps(grid: &Grid, rows: &[MapRow]) -> Result<Vec<Artefact>, Error> {
    let km = axis_values(grid, ParamName::Km);
    let m2 = axis_values(grid, ParamName::M2);
    if km.len() * m2.len() != rows.len() {
        return Ok(Vec::new());
    }
    let cell = |f: &dyn Fn(&MapRow) -> Option<f64>| -> Vec<Option<f64>> {
        let mut v = vec![None; rows.len()];
        for r in rows {
            let i = km.iter().position(|&k| k == r.params.km);
            let j = m2.iter().position(|&m| m == r.params.m2);
            if let (Some(i), Some(j)) = (i, j) {
                v[j * km.len() + i] = f(r);
            }
        }
        v
    };
    let opt = |r: &MapRow| r.optimum.as_ref().ok().copied();
    let figure = csea_figures::optimum_maps(&csea_figures::OptimumMaps {
        km: &km,
        m2: &m2,
        g0: &cell(&|r| opt(r).map(|o| o.g0)),
        r: &cell(&|r| opt(r).map(|o| o.r)),
        gain_over_paper: &cell(&|r| Some(opt(r)?.apex_height - r.v_paper?)),
        gain_over_sea: &cell(&|r| Some(opt(r)?.apex_height - r.v_sea?)),
    })?;
    Ok(Artefact::figure("optimum_maps", figure).into())
}
