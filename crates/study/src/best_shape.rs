//! Beyond the paper: the best CVT *shape* (a piecewise-linear gear-ratio profile of 5 knots,
//! docs/profiles.md) for Simulation 2's motor and for every motor of the best-CVT grid, against
//! the best straight line, the paper's CVT and the SEA: REPORT.md's section, its table and figure.

use csea_dynamics::{
    Integrator, Knots, Params, Sample, Transmission, integrate, paper, simulate_traced,
};
use csea_figures::{BestShapes, ShapeCurve, ShapeCurves};
use csea_optimize::{
    GR_BOX, Optimum, PAPER_G0, PAPER_R, ShapeOptimum, ShapeProblem, line_knots,
    optimize_shape_from, with_shape,
};
use csea_sweep::Grid;

use crate::Artefact;
use crate::best_cvt::stats;
use crate::error::Error;
use crate::optimum::{MapRow, ShapeRow, shape_map_bytes, shape_map_from};
use crate::paper::Inputs;
use crate::table::{Align, Table};

/// Knots of the shapes of the report.
pub const KNOTS: usize = 5;

/// The shape problem of a base design: the largest v_max, adaptive strokes, the default boxes.
pub fn template(base: Params) -> ShapeProblem {
    let line = crate::best_cvt::template(base);
    ShapeProblem { line, knots: KNOTS, gr: GR_BOX, full_travel: false }
}

/// A profile's curves over its input travel, from 0 to where the output reaches the stroke (past
/// x_in = stroke where it gets there later: the spring then ends the stroke stretched past the
/// actuator's end stop), at most 4 strokes.
fn curves(gr: &[f64], stroke: f64) -> ShapeCurve {
    let k = Knots::new(gr, stroke);
    let end = (1..=400)
        .map(|i| stroke * i as f64 / 100.0)
        .find(|&x| k.at_input(x).1 >= stroke || k.at_input(x).0 <= 0.0)
        .unwrap_or(4.0 * stroke);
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

/// Simulation 2's motor: its best shape against the lines and the SEA, and what changes.
fn sim2(s: &mut String) -> Result<(ShapeOptimum, Params), Error> {
    let problem = template(paper::simulation2(Transmission::Cvt));
    let o = optimize_shape_from(&problem, None)?;
    let full = optimize_shape_from(&ShapeProblem { full_travel: true, ..problem }, o.line)?;
    let base = problem.line.base;
    let line = o.line.expect("max-v always has a best line");
    let stroke = base.stroke;
    let designs = [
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
    s.push_str("### Simulation 2's motor (km = 2 N·s/m, m2 = 10 g)\n\n");
    let r = Align::Right;
    let mut t = Table::new(&[
        ("transmission", Align::Left),
        ("Gr at x_in = 0, 1/4, 1/2, 3/4, 1 of the stroke", Align::Left),
        ("v_max [m/s]", r),
        ("peak F_out [N]", r),
        ("peak v_u [m/s]", r),
        ("t_liftoff [s]", r),
        ("time near best-power speed", r),
        ("mean motor power / max", r),
    ]);
    for (name, p, gr) in &designs {
        let Some(l) = p.validate().ok().and_then(|d| integrate(&d).outcome.lift_off) else {
            continue;
        };
        let knots = gr.as_ref().map_or("1 (no gearbox)".to_string(), |g| {
            g.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(", ")
        });
        let (share, power) = motor_use(p).map_or(("-".into(), "-".into()), |(a, b)| {
            (format!("{:.0} %", 100.0 * a), format!("{b:.3}"))
        });
        t.row(vec![
            name.to_string(),
            knots,
            format!("{:.4}", l.v_max),
            format!("{:.3}", l.peak_output_force),
            format!("{:.3}", l.peak_actuator_velocity),
            format!("{:.4}", l.t_liftoff),
            share,
            power,
        ]);
    }
    s.push_str(&t.markdown());
    let lift = |p: &Params| p.validate().ok().and_then(|d| integrate(&d).outcome.lift_off);
    if let (Some(a), Some(b)) = (lift(&designs[1].1), lift(&designs[2].1)) {
        s.push_str(&format!(
            "\nWhat changes: the best shape's stroke lasts {:.1} times the best line's ({:.4} s \
             against {:.4} s, adaptive integrator; the horizon is {} s). Its ratio sits at the \
             lower bound through the middle of the input travel, where the output moves little \
             per unit of input, and its peak output force is {:.1} times the best line's.\n",
            b.t_liftoff / a.t_liftoff,
            b.t_liftoff,
            a.t_liftoff,
            base.horizon,
            b.peak_output_force / a.peak_output_force
        ));
    }
    // How robust the best shape's stroke is: its output at full input travel, and Euler strokes.
    let travel = Knots::new(&o.gr, stroke).at_input(stroke).1;
    let euler = |dt: f64| {
        let p = Params { integrator: Integrator::Euler, dt, ..designs[2].1 };
        p.validate().map(|d| csea_dynamics::simulate(&d)).ok()
    };
    let said = |dt: f64| match euler(dt).and_then(|o| o.lift_off) {
        Some(l) => format!("lifts off at {:.4} s with v_max {:.4} m/s", l.t_liftoff, l.v_max),
        None => format!("does not lift off within the {} s horizon", base.horizon),
    };
    if travel < stroke {
        s.push_str(&format!(
            "\n**Caveat.** v_max is the largest body velocity up to lift-off (MODEL.md, the \
             paper's definition). The best shape's output has moved only {travel:.4} m when its \
             input has moved the whole stroke ({stroke} m): the body reaches the stroke's end with \
             the spring stretched past the actuator's end stop, pulling it back. Its stroke is \
             fragile: the semi-implicit Euler scheme at dt = 1e-4 s {}, at dt = 1e-5 s {}, \
             against the adaptive integrator's {:.4} s. The search exploits the definition of \
             v_max; maximising the velocity at lift-off, or requiring x_out(stroke) ≥ stroke, is a \
             different problem. Requiring full travel (`--constraint full-travel`: \
             x_out(x_in = stroke) ≥ stroke, whose boundary is the paper's equal-stroke line) gives \
             the row \"best shape with full travel\": v_max {:.4} m/s, {:+.4} m/s over the best \
             line, at {:.3} N peak output force.\n",
            said(1e-4),
            said(1e-5),
            lift(&designs[2].1).map_or(f64::NAN, |l| l.t_liftoff),
            full.v_max,
            full.v_max - line.v_max,
            full.peak_output_force,
        ));
    }
    s.push_str(&format!(
        "\nThe best shape raises v_max by {:+.4} m/s over the best line ({} Nelder–Mead \
         iterations, {} strokes; {} of its {KNOTS} gear ratios on a bound of the box [{}, {}]). \
         \"Near best-power speed\": the share of the stroke's time the motor runs within 25 % of \
         F0/(2·km) = {:.3} m/s, where it gives its most power F0²/(4·km) = {:.3} W; mean power is \
         F_act·v_u over the stroke (Euler traces at dt = 1e-4 s; \"-\" where that stroke does not lift \
         off).\n\n",
        o.v_max - line.v_max,
        o.iterations,
        o.evaluations,
        o.at_bound.iter().filter(|&&b| b).count(),
        GR_BOX.0,
        GR_BOX.1,
        base.stall_force / (2.0 * base.km),
        base.stall_force * base.stall_force / (4.0 * base.km),
    ));
    Ok((o, base))
}

/// The REPORT.md section and its files; `lines` are the best lines of `grid`'s motors (the
/// best-CVT section's map), which the shapes start from.
pub fn section(
    inp: &Inputs,
    grid: &Grid,
    lines: &[MapRow],
) -> Result<(String, Vec<Artefact>), Error> {
    let mut s = String::from("## Beyond the paper: the best CVT shape\n\n");
    s.push_str(&format!(
        "A cam or a variable-radius pulley can realise almost any monotone x_out(x_in). Here the \
         gear ratio is piecewise linear through {KNOTS} knots at x_in = 0, 1/4, …, 1 of the stroke \
         (docs/profiles.md), each ratio in [{}, {}], and chosen per motor for the largest v_max \
         (`csea optimize --profile knots --knots {KNOTS}`): argmin's Nelder–Mead over the {KNOTS} \
         ratios from the best line's knots and the paper's line's; the answer is never worse than \
         the best line. Strokes by the adaptive integrator, each knot a located event.\n\n",
        GR_BOX.0, GR_BOX.1
    ));
    let (sim2_shape, sim2_base) = sim2(&mut s)?;

    let template_all = template(*grid.base());
    let known = |p: &Params| -> Option<Optimum> {
        lines.iter().find(|r| r.params == *p).and_then(|r| r.optimum.as_ref().ok().copied())
    };
    let rows = shape_map_from(grid, &template_all, &known, None, inp.progress)?;
    let mut files = vec![Artefact::new(
        "optimum_shape.parquet",
        shape_map_bytes(&inp.optimize_spec, grid, &template_all, &rows, &inp.engine)?,
    )];
    let ok: Vec<(&ShapeRow, &ShapeOptimum)> =
        rows.iter().filter_map(|r| r.optimum.as_ref().ok().map(|o| (r, o))).collect();
    let gain = |f: &dyn Fn(&ShapeRow, &ShapeOptimum) -> Option<f64>| -> Vec<f64> {
        ok.iter().filter_map(|(r, o)| f(r, o)).collect()
    };
    let over_line = gain(&|_, o| Some(o.v_max - o.line?.v_max));
    let force_ratio = gain(&|_, o| Some(o.peak_output_force / o.line?.peak_output_force));
    s.push_str(&format!(
        "### Every motor of `{}` ({} designs)\n\nOptimised: {} ({} converged); the best line \
         itself won at {}; a gear ratio on a bound of the box at {}.\n\n",
        inp.optimize_label,
        rows.len(),
        ok.len(),
        ok.iter().filter(|(_, o)| o.converged).count(),
        ok.iter().filter(|(_, o)| o.line_won).count(),
        ok.iter().filter(|(_, o)| o.at_bound.iter().any(|&b| b)).count(),
    ));
    s.push_str(&format!("- Gain in v_max over the best line: {}.\n", stats(&over_line)));
    s.push_str(&format!(
        "- Over the paper's CVT: {}.\n",
        stats(&gain(&|r, o| Some(o.v_max - r.v_paper?)))
    ));
    s.push_str(&format!("- Over the SEA: {}.\n", stats(&gain(&|r, o| Some(o.v_max - r.v_sea?)))));
    let overtravel = ok
        .iter()
        .filter(|(r, o)| {
            Knots::new(&o.gr, r.params.stroke).at_input(r.params.stroke).1 < r.params.stroke
        })
        .count();
    s.push_str(&format!(
        "- At {overtravel} of the {} motors the best shape's output has not reached the stroke when \
         its input has (the caveat above: the spring ends the stroke stretched past the \
         actuator's end stop).\n",
        ok.len()
    ));
    let mut fr = force_ratio.clone();
    fr.sort_by(f64::total_cmp);
    if !fr.is_empty() {
        s.push_str(&format!(
            "- Peak output force of the best shape over the best line's: median {:.2}×, from \
             {:.2}× to {:.2}× (the speed is bought with force on the structure).\n\n",
            fr[fr.len() / 2],
            fr[0],
            fr[fr.len() - 1]
        ));
    }
    files.extend(figure(grid, &rows, &sim2_shape, &sim2_base)?);
    s.push_str("![Best CVT shapes](best_shapes.png)\n\n");
    Ok((s, files))
}

/// The figure: Sim. 2's motor and two corners of the grid, and the gain map.
fn figure(
    grid: &Grid,
    rows: &[ShapeRow],
    sim2: &ShapeOptimum,
    sim2_base: &Params,
) -> Result<Vec<Artefact>, Error> {
    let axis = |name| crate::best_cvt::axis_values(grid, name);
    let (km, m2) = (axis(csea_dynamics::ParamName::Km), axis(csea_dynamics::ParamName::M2));
    if km.len() * m2.len() != rows.len() || km.is_empty() || m2.is_empty() {
        return Ok(Vec::new());
    }
    let stroke = sim2_base.stroke;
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
            gain[j * km.len() + i] = o.line.map(|l| o.v_max - l.v_max);
        }
    }
    let paper = curves(&line_knots(PAPER_G0, PAPER_R, stroke, KNOTS), stroke);
    let figure = csea_figures::best_shapes(&BestShapes {
        motors: &motors,
        paper: &paper,
        km: &km,
        m2: &m2,
        gain_over_line: &gain,
    })?;
    Ok(Artefact::figure("best_shapes", figure).into())
}
