//! Beyond the paper: the best CVT *shape* (a piecewise-linear gear-ratio profile of 5 knots,
//! docs/profiles.md) for Simulation 2's motor and for every motor of the best-CVT grid, against
//! the best straight line, the paper's CVT and the SEA: REPORT.md's section, its table and figure.

use csea_dynamics::{
    Contact, Integrator, Knots, Params, Sample, Transmission, integrate, paper, simulate_traced,
};
use csea_figures::{BestShapes, ShapeCurve, ShapeCurves};
use csea_grid::Grid;
use csea_optimize::{
    GR_BOX, Optimum, PAPER_G0, PAPER_R, ShapeOptimum, ShapeProblem, line_knots,
    optimize_shape_from, with_shape,
};

use crate::Artefact;
use crate::best_cvt::stats;
use crate::error::Error;
use crate::inputs::Inputs;
use crate::optimum::{MapRow, ShapeRow, shape_map_bytes, shape_map_from};
use crate::table::{Align, Table};

/// Knots of the shapes of the report.
pub const KNOTS: usize = 5;

/// The shape problem of a base design: the highest jump (`max-height`), adaptive strokes, the
/// default boxes.
pub fn template(base: Params) -> ShapeProblem {
    let line = crate::best_cvt::template(base);
    ShapeProblem { line, knots: KNOTS, gr: GR_BOX, full_travel: false }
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

/// The strokes of Simulation 2's motor under each design: its gear ratios, take-off, peaks and
/// how the motor is used (a design that does not lift off is left out).
fn designs_table(designs: &[(&str, Params, Option<Vec<f64>>)]) -> Table {
    let r = Align::Right;
    let mut t = Table::new(&[
        ("transmission", Align::Left),
        ("Gr at x_in = 0, 1/4, 1/2, 3/4, 1 of the stroke", Align::Left),
        ("v_liftoff [m/s]", r),
        ("x_liftoff [m]", r),
        ("v_max [m/s]", r),
        ("peak F_out [N]", r),
        ("peak v_u [m/s]", r),
        ("t_liftoff [s]", r),
        ("time near best-power speed", r),
        ("mean motor power / max", r),
    ]);
    for (name, p, gr) in designs {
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
            format!("{:.4}", l.v_liftoff),
            format!("{:.4}", l.x_liftoff),
            format!("{:.4}", l.v_max),
            format!("{:.3}", l.peak_output_force),
            format!("{:.3}", l.peak_actuator_velocity),
            format!("{:.4}", l.t_liftoff),
            share,
            power,
        ]);
    }
    t
}

/// How robust the best shape's take-off is: Euler at the paper's step and finer against the
/// adaptive integrator, and what the bilateral rule (the foot held down until full extension)
/// makes of the same shape.
fn take_off_robustness(shape: &Params) -> String {
    let lift = |p: &Params| p.validate().ok().and_then(|d| integrate(&d).outcome.lift_off);
    let check = crate::optimum::euler_check(shape);
    let v = |x: Option<f64>| x.map_or("no lift-off".to_string(), |v| format!("{v:.4} m/s"));
    let euler: Vec<String> =
        check.euler.iter().map(|e| format!("{} at dt = {:e} s", v(e.v_liftoff), e.dt)).collect();
    let bilateral = Params { contact: Contact::Bilateral, ..*shape };
    let said = match lift(&bilateral) {
        Some(l) => format!(
            "lifts off only at {:.4} s, at x_b = {:.4} m, with v_liftoff {:.4} m/s and v_max \
             {:.4} m/s (the stretched spring pulls the body back while the foot is held down)",
            l.t_liftoff, l.x_liftoff, l.v_liftoff, l.v_max
        ),
        None => format!("does not lift off within the {} s horizon", shape.horizon),
    };
    format!(
        "\nThe semi-implicit Euler scheme agrees with the adaptive integrator's v_liftoff {} for \
         this shape: {}. Under the bilateral rule (`contact = \"bilateral\"`, the reference \
         specification's stroke end, in which the foot may pull the ground) the same shape {said}. \
         That rule let an optimiser of v_max report shapes whose speed the body never kept.\n",
        v(check.v_liftoff_adaptive),
        euler.join(", "),
    )
}

/// Simulation 2's motor: its best shape against the lines and the SEA, and what changes.
fn sim2(s: &mut String) -> Result<(ShapeOptimum, Params), Error> {
    let problem = template(paper::simulation2(Transmission::Cvt));
    let o = optimize_shape_from(&problem, None)?;
    let full = optimize_shape_from(&ShapeProblem { full_travel: true, ..problem }, o.line)?;
    let base = problem.line.base;
    let line = o.line.expect("max-height always has a best line");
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
    s.push_str(&designs_table(&designs).markdown());
    let lift = |p: &Params| p.validate().ok().and_then(|d| integrate(&d).outcome.lift_off);
    if let (Some(a), Some(b)) = (lift(&designs[1].1), lift(&designs[2].1)) {
        s.push_str(&format!(
            "\nWhat changes: the best shape's stroke lasts {:.2} times the best line's ({:.4} s \
             against {:.4} s, adaptive integrator), its foot leaves the ground at x_b = {:.4} m \
             of the {stroke} m stroke (the best line's at {:.4} m), and its peak output force is \
             {:.2} times the best line's. What a designer pays for the gain: that force on the \
             structure, and a ratio range from {:.3} to {:.3} (the best line's: {:.3} to {:.3}).\n",
            b.t_liftoff / a.t_liftoff,
            b.t_liftoff,
            a.t_liftoff,
            b.x_liftoff,
            a.x_liftoff,
            b.peak_output_force / a.peak_output_force,
            o.gr.iter().copied().fold(f64::INFINITY, f64::min),
            o.gr.iter().copied().fold(0.0, f64::max),
            line.g0.min(line.g0 - line.r * stroke),
            line.g0.max(line.g0 - line.r * stroke),
        ));
    }
    s.push_str(&take_off_robustness(&designs[2].1));
    s.push_str(&format!(
        "\nThe best shape raises v_liftoff by {:+.4} m/s over the best line and {} over the \
         paper's CVT ({} Nelder–Mead iterations, {} strokes; {} of its {KNOTS} gear ratios on a \
         bound of the box [{}, {}]); requiring full travel (`--constraint full-travel`, \
         x_out(x_in = stroke) ≥ stroke) gives {:.4} m/s ({:+.4} m/s over the best line) at {:.3} \
         N. \"Near best-power speed\": the share of the stroke's time the motor runs within 25 % \
         of F0/(2·km) = {:.3} m/s, where it gives its most power F0²/(4·km) = {:.3} W; mean power \
         is F_act·v_u over the stroke (Euler traces at dt = 1e-4 s; \"-\" where that stroke does \
         not lift off).\n\n",
        o.v_liftoff - line.v_liftoff,
        lift(&designs[0].1)
            .map_or("-".to_string(), |l| format!("{:+.4} m/s", o.v_liftoff - l.v_liftoff)),
        o.iterations,
        o.evaluations,
        o.at_bound.iter().filter(|&&b| b).count(),
        GR_BOX.0,
        GR_BOX.1,
        full.v_liftoff,
        full.v_liftoff - line.v_liftoff,
        full.peak_output_force,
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
         (docs/profiles.md), each ratio in [{}, {}], and chosen per motor for the highest jump \
         (the largest take-off velocity v_liftoff, objective `max-height`) \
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
    let over_line = gain(&|_, o| Some(o.v_liftoff - o.line?.v_liftoff));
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
    s.push_str(&format!("- Gain in v_liftoff over the best line: {}.\n", stats(&over_line)));
    s.push_str(&format!(
        "- Over the paper's CVT: {}.\n",
        stats(&gain(&|r, o| Some(o.v_liftoff - r.v_paper?)))
    ));
    s.push_str(&format!(
        "- Over the SEA: {}.\n",
        stats(&gain(&|r, o| Some(o.v_liftoff - r.v_sea?)))
    ));
    let early = ok.iter().filter(|(r, o)| o.x_liftoff < r.params.stroke * (1.0 - 1e-9)).count();
    s.push_str(&format!(
        "- At {early} of the {} motors the best shape's foot leaves the ground before the leg is \
         fully extended (the ground force reaches zero first: x_liftoff < stroke).\n",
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
            gain[j * km.len() + i] = o.line.map(|l| o.v_liftoff - l.v_liftoff);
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
