//! Beyond the paper: the best CVT *shape* (a piecewise-linear gear-ratio profile of 5 knots,
//! docs/profiles.md) for Simulation 2's motor and for every motor of the best-CVT grid, against
//! the best straight line, the paper's CVT and the SEA: REPORT.md's section (its values), its
//! table and figure.

use csea_dynamics::{
    Contact, Integrator, Knots, LiftOff, Params, Sample, Transmission, integrate, paper,
    simulate_traced,
};
use csea_figures::{BestShapes, ShapeCurve, ShapeCurves};
use csea_grid::Grid;
use csea_optimize::{
    Optimum, PAPER_G0, PAPER_R, ShapeOptimum, ShapeProblem, line_knots, optimize_shape_from,
    with_shape,
};

use serde::Serialize;

use crate::best_cvt::Stats;
use crate::inputs::Inputs;
use csea_study::Artefact;
use csea_study::Error;
use csea_study::optimum::{EulerCheck, MapExec, MapRow, ShapeRow, shape_map_bytes, shape_map_from};

/// The section: Simulation 2's motor and every motor of the grid.
#[derive(Debug, Serialize)]
pub struct BestShapeSection {
    pub knots: usize,
    /// The box of every gear ratio.
    pub gr_box: (f64, f64),
    pub sim2: Sim2Shape,
    pub grid: ShapeGrid,
}

/// A design of Simulation 2's motor, its stroke (adaptive) and how it uses the motor.
#[derive(Debug, Serialize)]
pub struct ShapeDesign {
    pub name: String,
    /// The gear ratios at the knots (none for the SEA).
    pub gr: Option<Vec<f64>>,
    /// Whether the design is a shape (a `knots` profile through `gr`; else a line, whose ratios
    /// at the knots are only shown).
    pub shape: bool,
    pub lift_off: LiftOff,
    /// Share of the stroke's time near the motor's best-power speed, and its mean power over the
    /// most it can give (Euler trace).
    pub motor_use: Option<(f64, f64)>,
}

/// The best shape of Simulation 2's motor against the best line.
#[derive(Debug, Serialize)]
pub struct Sim2Shape {
    /// Every design that lifts off: the paper's line, the best line, the best shape, the best
    /// shape with full travel, the SEA.
    pub designs: Vec<ShapeDesign>,
    pub stroke: f64,
    pub best_line: Optimum,
    pub best: ShapeOptimum,
    pub full_travel: ShapeOptimum,
    /// The stroke of the best line and of the best shape, where both lift off.
    pub line_lift_off: Option<LiftOff>,
    pub shape_lift_off: Option<LiftOff>,
    pub paper_lift_off: Option<LiftOff>,
    /// The best shape by Euler and under the bilateral rule.
    pub euler_check: EulerCheck,
    pub bilateral: Option<LiftOff>,
    pub horizon: f64,
    /// The motor's best-power speed F0/(2·km) \[m/s\] and its most power F0²/(4·km) \[W\].
    pub best_power_speed: f64,
    pub max_power: f64,
}

/// Every motor of the grid.
#[derive(Debug, Serialize)]
pub struct ShapeGrid {
    pub label: String,
    pub designs: usize,
    pub optimised: usize,
    pub converged: usize,
    pub line_won: usize,
    pub at_bound: usize,
    /// Gains in apex height \[m\] over the best line, the paper's CVT and the SEA.
    pub over_line: Option<Stats>,
    pub over_paper: Option<Stats>,
    pub over_sea: Option<Stats>,
    /// Over the SEA with its best spring (`best_sea.parquet`).
    pub over_best_sea: Option<Stats>,
    /// Motors whose foot leaves the ground before full extension.
    pub early: usize,
    /// Peak output force of the best shape over the best line's.
    pub force_ratio: Option<Stats>,
}

/// Knots of the shapes of the report.
pub const KNOTS: usize = 5;

/// The range of every gear ratio of the report's shapes: one a cam or a variable-radius pulley
/// realises (a radius ratio of 16 from end to end), not the optimiser's default box
/// (`csea_optimize::GR_BOX`, 0.05 to 6), whose ends the best shapes otherwise sit on at hundreds
/// of newtons.
pub const REALISABLE_GR: (f64, f64) = (0.25, 4.0);

/// The shape problem of a base design: the highest jump (`max-height`), adaptive strokes, the
/// default boxes.
pub fn template(base: Params) -> ShapeProblem {
    let line = crate::best_cvt::template(base);
    ShapeProblem { line, knots: KNOTS, gr: REALISABLE_GR, full_travel: false }
}

/// A profile's curves over its input travel, from 0 to where the output reaches the stroke, at
/// most 1.25 strokes (the part past x_in = stroke is the last segment continued, drawn apart).
fn curves(gr: &[f64], stroke: f64) -> ShapeCurve {
    let k = Knots::new(gr, stroke);
    let end = (1..=125)
        .map(|i| stroke * i as f64 / 100.0)
        .find(|&x| k.at_input(x).1 >= stroke || k.at_input(x).0 <= 0.0)
        .unwrap_or(1.25 * stroke);
    let xs = (0..=200).map(|i| end * i as f64 / 200.0);
    let pts: Vec<(f64, (f64, f64))> = xs.map(|x| (x, k.at_input(x))).collect();
    ShapeCurve {
        ratio: pts.iter().map(|&(x, (g, _))| (x, g)).collect(),
        output: pts.iter().map(|&(x, (_, o))| (x, o)).collect(),
    }
}

/// What a stroke does with the motor (Euler trace at the design's dt): the fraction of the
/// stroke's time the motor runs within 25 % of its best-power speed F0/(2·km), and its mean power
/// F_act·v_u against the most it can give, F0²/(4·km). None for km = 0 (no best-power speed) and
/// where the Euler stroke does not lift off.
fn motor_use(p: &Params) -> Option<(f64, f64)> {
    if p.km <= 0.0 {
        return None;
    }
    let euler = Params { integrator: Integrator::Euler, ..*p }.validate().ok()?;
    let (outcome, trace) = simulate_traced(&euler);
    outcome.lift_off?; // a stroke that does not lift off at this dt has no stroke to describe
    let best = p.stall_force / (2.0 * p.km);
    let near = |s: &Sample| (s.v_u - best).abs() <= 0.25 * best;
    let n = trace.len().max(1) as f64;
    let share = trace.iter().filter(|s| near(s)).count() as f64 / n;
    let power = trace.iter().map(|s| s.f_act * s.v_u).sum::<f64>() / n;
    Some((share, power / (p.stall_force * p.stall_force / (4.0 * p.km))))
}

/// The strokes of Simulation 2's motor under each design (a design that does not lift off is
/// left out).
fn designs(designs: &[(&str, Params, Option<Vec<f64>>)]) -> Vec<ShapeDesign> {
    let mut out = Vec::new();
    for (name, p, gr) in designs {
        let Some(l) = p.validate().ok().and_then(|d| integrate(&d).outcome.lift_off) else {
            continue;
        };
        out.push(ShapeDesign {
            name: name.to_string(),
            gr: gr.clone(),
            shape: p.profile == csea_dynamics::Profile::Knots,
            lift_off: l,
            motor_use: motor_use(p),
        });
    }
    out
}

/// Simulation 2's motor: its best shape against the lines and the SEA.
fn sim2() -> Result<Sim2Shape, Error> {
    let problem = template(paper::simulation2(Transmission::Cvt));
    let o = optimize_shape_from(&problem, None)?;
    let full = optimize_shape_from(&ShapeProblem { full_travel: true, ..problem }, o.line)?;
    let base = problem.line.base;
    let line = o.line.expect("max-height always has a best line");
    let stroke = base.stroke;
    let list = [
        (
            "paper's line (G0 2, R 9.9)",
            Params { g0: PAPER_G0, r: PAPER_R, ..base },
            Some(line_knots(PAPER_G0, PAPER_R, stroke, KNOTS)),
        ),
        (
            "best line",
            Params { g0: line.g0, r: line.r, ..base },
            Some(line_knots(line.g0, line.r, stroke, KNOTS)),
        ),
        ("best shape", with_shape(&base, &o.gr), Some(o.gr.clone())),
        ("best shape with full travel", with_shape(&base, &full.gr), Some(full.gr.clone())),
        ("SEA", Params { transmission: Transmission::Sea, ..base }, None),
    ];
    let lift = |p: &Params| p.validate().ok().and_then(|d| integrate(&d).outcome.lift_off);
    let shape = &list[2].1;
    Ok(Sim2Shape {
        designs: designs(&list),
        stroke,
        best_line: line,
        line_lift_off: lift(&list[1].1),
        shape_lift_off: lift(shape),
        paper_lift_off: lift(&list[0].1),
        euler_check: csea_study::optimum::euler_check(shape),
        bilateral: lift(&Params { contact: Contact::Bilateral, ..*shape }),
        horizon: shape.horizon,
        best_power_speed: base.stall_force / (2.0 * base.km),
        max_power: base.stall_force * base.stall_force / (4.0 * base.km),
        best: o,
        full_travel: full,
    })
}

/// The section and its files; `lines` are the best lines of `grid`'s motors (the best-CVT
/// section's map), which the shapes start from, and `best_sea` each motor's best SEA apex (in
/// the grid's order).
pub fn section(
    inp: &Inputs,
    grid: &Grid,
    lines: &[MapRow],
    best_sea: &[Option<f64>],
) -> Result<(BestShapeSection, Vec<Artefact>), Error> {
    let sim2 = sim2()?;
    let template_all = template(*grid.base());
    let known = |p: &Params| -> Option<Optimum> {
        lines.iter().find(|r| r.params == *p).and_then(|r| r.optimum.as_ref().ok().copied())
    };
    let rows = shape_map_from(grid, &template_all, &known, None, inp.progress, MapExec::Memory)?;
    let mut files = vec![Artefact::new(
        "optimum_shape.parquet",
        shape_map_bytes(&inp.optimize_spec, grid, &template_all, &rows, &inp.engine)?,
    )];
    let ok: Vec<(&ShapeRow, &ShapeOptimum)> =
        rows.iter().filter_map(|r| r.optimum.as_ref().ok().map(|o| (r, o))).collect();
    let gain = |f: &dyn Fn(&ShapeRow, &ShapeOptimum) -> Option<f64>| -> Option<Stats> {
        Stats::of(&ok.iter().filter_map(|(r, o)| f(r, o)).collect::<Vec<f64>>())
    };
    let summary = ShapeGrid {
        label: inp.optimize_label.clone(),
        designs: rows.len(),
        optimised: ok.len(),
        converged: ok.iter().filter(|(_, o)| o.converged).count(),
        line_won: ok.iter().filter(|(_, o)| o.line_won).count(),
        at_bound: ok.iter().filter(|(_, o)| o.at_bound.iter().any(|&b| b)).count(),
        over_line: gain(&|_, o| Some(o.apex_height - o.line?.apex_height)),
        over_paper: gain(&|r, o| Some(o.apex_height - r.v_paper?)),
        over_sea: gain(&|r, o| Some(o.apex_height - r.v_sea?)),
        over_best_sea: Stats::of(
            &(rows.iter().zip(best_sea))
                .filter_map(|(r, b)| Some(r.optimum.as_ref().ok()?.apex_height - (*b)?))
                .collect::<Vec<f64>>(),
        ),
        early: ok.iter().filter(|(r, o)| o.x_liftoff < r.params.stroke * (1.0 - 1e-9)).count(),
        force_ratio: gain(&|_, o| Some(o.peak_output_force / o.line?.peak_output_force)),
    };
    files.extend(figure(grid, &rows, &sim2.best, sim2.stroke)?);
    let section = BestShapeSection { knots: KNOTS, gr_box: REALISABLE_GR, sim2, grid: summary };
    Ok((section, files))
}

/// The figure: Sim. 2's motor and two corners of the grid, and the gain map.
fn figure(
    grid: &Grid,
    rows: &[ShapeRow],
    sim2: &ShapeOptimum,
    stroke: f64,
) -> Result<Vec<Artefact>, Error> {
    let axis = |name| crate::best_cvt::axis_values(grid, name);
    let (km, m2) = (axis(csea_dynamics::ParamName::Km), axis(csea_dynamics::ParamName::M2));
    if km.len() * m2.len() != rows.len() || km.is_empty() || m2.is_empty() {
        return Ok(Vec::new());
    }
    let motor = |label: String, o: &ShapeOptimum| {
        let line = o.line.map(|l| line_knots(l.g0, l.r, stroke, KNOTS)).unwrap_or_default();
        ShapeCurves { label, shape: curves(&o.gr, stroke), line: curves(&line, stroke) }
    };
    let mut motors = vec![motor("km 2, m2 0.01".into(), sim2)];
    for (k, m) in [(km[km.len() - 1], m2[0]), (km[0], m2[m2.len() - 1])] {
        let row = rows.iter().find(|r| r.params.km == k && r.params.m2 == m);
        if let Some(o) = row.and_then(|r| r.optimum.as_ref().ok()).filter(|o| o.line.is_some()) {
            motors.push(motor(format!("km {k:.2}, m2 {m:.3}"), o));
        }
    }
    let mut gain = vec![None; rows.len()];
    for r in rows {
        let i = km.iter().position(|&k| k == r.params.km);
        let j = m2.iter().position(|&m| m == r.params.m2);
        if let (Some(i), Some(j), Ok(o)) = (i, j, &r.optimum) {
            gain[j * km.len() + i] = o.line.map(|l| o.apex_height - l.apex_height);
        }
    }
    let paper = curves(&line_knots(PAPER_G0, PAPER_R, stroke, KNOTS), stroke);
    let figure = csea_figures::best_shapes(&BestShapes {
        motors: &motors,
        paper: &paper,
        km: &km,
        m2: &m2,
        gain_over_line: &gain,
        stroke,
    })?;
    Ok(Artefact::figure("best_shapes", figure).into())
}
