//! REPORT.md's best-shape section: Simulation 2's motor (its designs, what changes, how robust the
//! take-off is) and every motor of the grid.

use csea_paper::best_shape::{BestShapeSection, ShapeDesign, ShapeGrid, Sim2Shape};

use crate::stats;
use crate::table::{Align, Table};

/// The section.
pub fn section(b: &BestShapeSection) -> String {
    let k = b.knots;
    let mut s = String::from("## Beyond the paper: the best CVT shape\n\n");
    s.push_str(&format!(
        "A cam or a variable-radius pulley can realise almost any monotone x_out(x_in). Here the \
         gear ratio is piecewise linear through {k} knots at x_in = 0, 1/4, …, 1 of the stroke \
         (docs/profiles.md), each ratio in [{}, {}] (a range a cam or a pulley realises: a \
         radius ratio of {:.0} from end to end; the optimiser's default box, 0.05 to 6, lets the \
         best shapes sit on its ends at hundreds of newtons), and chosen per motor for the highest jump \
         (the highest apex x_liftoff + v_liftoff²/(2g), objective `max-height`) \
         (`csea optimize --profile knots --knots {k}`): a compass search over the {k} ratios \
         from the best line's knots and the paper's line's by Euler strokes in SIMD lanes, then \
         argmin's Brent (or Nelder–Mead) by adaptive strokes (rtol 1e-8) on the ratios off the \
         box's bounds and a last poll of every ratio; the answer is never worse than the best \
         line. Every number is a stroke \
         by the adaptive integrator, each knot a located event.\n\n",
        b.gr_box.0,
        b.gr_box.1,
        b.gr_box.1 / b.gr_box.0
    ));
    s.push_str(&sim2(b));
    s.push_str(&grid(&b.grid));
    s.push_str("![Best CVT shapes](best_shapes.png)\n\n");
    s
}

/// The strokes of Simulation 2's motor under each design.
fn designs_table(designs: &[ShapeDesign]) -> Table {
    let r = Align::Right;
    let mut t = Table::new(&[
        ("transmission", Align::Left),
        ("Gr at x_in = 0, 1/4, 1/2, 3/4, 1 of the stroke", Align::Left),
        ("apex_height [m]", r),
        ("x_liftoff [m]", r),
        ("v_liftoff [m/s]", r),
        ("v_max [m/s]", r),
        ("peak F_out [N]", r),
        ("peak v_u [m/s]", r),
        ("t_liftoff [s]", r),
        ("time near best-power speed", r),
        ("mean motor power / max", r),
    ]);
    for d in designs {
        let l = &d.lift_off;
        let knots = d.gr.as_ref().map_or("1 (no gearbox)".to_string(), |g| {
            // A shape's ratios to the bit (the shortest decimal that reads back as it): rounded
            // ones give another stroke. A line's are only shown.
            let text = |x: &f64| if d.shape { format!("{x:?}") } else { format!("{x:.3}") };
            g.iter().map(text).collect::<Vec<_>>().join(", ")
        });
        let (share, power) = d.motor_use.map_or(("-".into(), "-".into()), |(a, b)| {
            (format!("{:.0} %", 100.0 * a), format!("{b:.3}"))
        });
        t.row(vec![
            d.name.clone(),
            knots,
            format!("{:.4}", l.apex_height),
            format!("{:.4}", l.x_liftoff),
            format!("{:.4}", l.v_liftoff),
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

/// How robust the best shape's take-off is: Euler against the adaptive integrator, and the
/// bilateral rule.
fn take_off_robustness(m: &Sim2Shape) -> String {
    let check = &m.euler_check;
    let v = |x: Option<f64>| x.map_or("no lift-off".to_string(), |v| format!("{v:.4} m/s"));
    let euler: Vec<String> =
        check.euler.iter().map(|e| format!("{} at dt = {:e} s", v(e.v_liftoff), e.dt)).collect();
    let said = match m.bilateral {
        Some(l) => format!(
            "lifts off only at {:.4} s, at x_b = {:.4} m, with v_liftoff {:.4} m/s and v_max \
             {:.4} m/s (the stretched spring pulls the body back while the foot is held down)",
            l.t_liftoff, l.x_liftoff, l.v_liftoff, l.v_max
        ),
        None => format!("does not lift off within the {} s horizon", m.horizon),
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

/// Simulation 2's motor.
fn sim2(b: &BestShapeSection) -> String {
    let (m, k) = (&b.sim2, b.knots);
    let (o, full, line, stroke) = (&m.best, &m.full_travel, &m.best_line, m.stroke);
    let mut s = String::from("### Simulation 2's motor (km = 2 N·s/m, m2 = 10 g)\n\n");
    s.push_str(&designs_table(&m.designs).markdown());
    s.push_str(
        "\nThe shapes' gear ratios are printed to the bit: `csea stroke --set profile=knots \
         --set knots=5 --set gr_0=… --set integrator=adaptive --km 2` with them gives the row's \
         stroke (rounded to three digits they give another); the lines' are their G0 − R·x_in \
         at the knots, rounded.\n",
    );
    if let (Some(a), Some(b)) = (m.line_lift_off, m.shape_lift_off) {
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
    s.push_str(&take_off_robustness(m));
    s.push_str(&format!(
        "\nThe best shape raises the apex by {:+.4} m over the best line and {} over the \
         paper's CVT ({} Euler strokes in {} batches of lanes, then {} iterations and {} \
         adaptive strokes; {} of its {k} gear ratios on a \
         bound of the box [{}, {}]); requiring full travel (`--constraint full-travel`, \
         x_out(x_in = stroke) ≥ stroke) gives an apex of {:.4} m ({:+.4} m over the best line) at {:.3} \
         N. \"Near best-power speed\": the share of the stroke's time the motor runs within 25 % \
         of F0/(2·km) = {:.3} m/s, where it gives its most power F0²/(4·km) = {:.3} W; mean power \
         is F_act·v_u over the stroke (Euler traces at dt = 1e-4 s; \"-\" where that stroke does \
         not lift off).\n\n",
        o.apex_height - line.apex_height,
        m.paper_lift_off
            .map_or("-".to_string(), |l| format!("{:+.4} m", o.apex_height - l.apex_height)),
        o.search.lane_strokes,
        o.search.batches,
        o.iterations,
        o.evaluations,
        o.at_bound.iter().filter(|&&b| b).count(),
        b.gr_box.0,
        b.gr_box.1,
        full.apex_height,
        full.apex_height - line.apex_height,
        full.peak_output_force,
        m.best_power_speed,
        m.max_power,
    ));
    s
}

/// Every motor of the grid.
fn grid(g: &ShapeGrid) -> String {
    let mut s = format!(
        "### Every motor of `{}` ({} designs)\n\nOptimised: {} ({} converged); the best line \
         itself won at {}; a gear ratio on a bound of the box at {}.\n\n",
        g.label, g.designs, g.optimised, g.converged, g.line_won, g.at_bound,
    );
    s.push_str(&format!("- Gain in apex height over the best line: {}.\n", stats(g.over_line)));
    s.push_str(&format!("- Over the paper's CVT: {}.\n", stats(g.over_paper)));
    s.push_str(&format!("- Over the SEA: {}.\n", stats(g.over_sea)));
    s.push_str(&format!(
        "- Over the SEA with its best spring (`best_sea.parquet`, above): {}; below it at {} \
         motors.\n",
        stats(g.over_best_sea),
        g.over_best_sea.map_or(0, |s| s.below_zero)
    ));
    s.push_str(&format!(
        "- At {} of the {} motors the best shape's foot leaves the ground before the leg is \
         fully extended (the ground force reaches zero first: x_liftoff < stroke).\n",
        g.early, g.optimised
    ));
    if let Some(f) = g.force_ratio {
        s.push_str(&format!(
            "- Peak output force of the best shape over the best line's: median {:.2}×, from \
             {:.2}× to {:.2}× (the height is bought with force on the structure).\n\n",
            f.median, f.min, f.max
        ));
    }
    s
}
