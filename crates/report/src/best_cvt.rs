//! REPORT.md's best-CVT section: Simulation 2's motor (the optimum, with equal stroke, the Pareto
//! front) and every motor of the grid.

use csea_dynamics::LiftOff;
use csea_optimize::{PAPER_G0, PAPER_R};
use csea_paper::best_cvt::{BestCvtSection, CvtGrid, LimitedGrid, Sim2Cvt};
use csea_paper::fair_grid::FairGrid;

use crate::stats;
use crate::table::{Align, Table};

/// The section.
pub fn section(b: &BestCvtSection) -> String {
    let search = &b.search;
    let mut s = String::from("## Beyond the paper: the best CVT for every motor\n\n");
    s.push_str(&format!(
        "The paper fixes G0 = {PAPER_G0}, R = {PAPER_R}. Here (G0, R) is chosen per motor to \
         maximise the apex height x_liftoff + v_liftoff²/(2g), the body's highest point above \
         its crouched rest position (`csea optimize`, objective `max-height`; counted from where \
         the foot leaves, not only the rise after it): G0 in [{}, {}], R from {} up to {} of g0²/(2·stroke), \
         where the gear ratio would reach zero at the end of the stroke. A 9 × 9 scan and a compass \
         search from its four best points and the paper's CVT, by Euler strokes in SIMD lanes, \
         choose where to look; from the two best points found and from the paper's CVT (screened \
         once more from a small step, to its nearest maximum), argmin's Brent (or Nelder–Mead) \
         by adaptive strokes (rtol 1e-8) on the coordinates off the box's edges, and a last poll \
         of every coordinate, find the optimum, every number of which is a stroke by \
         the adaptive integrator (rtol {:e}), whose lift-off is smooth in (G0, R).\n\n",
        search.g0.0, search.g0.1, search.r_min, search.r_limit_fraction, b.rtol
    ));
    s.push_str(&sim2(&b.sim2));
    s.push_str(&grid(&b.grid));
    s.push_str(&limited(&b.limited, &b.grid.label));
    s.push_str(&fair(&b.fair, &b.grid.label));
    s
}

/// Every motor under the SEA's peak force.
fn limited(l: &LimitedGrid, label: &str) -> String {
    let mut s = format!(
        "### Under a structural limit: no more force than the SEA's\n\nThe best CVT above sits \
         on the gear-ratio limit, where the last millimetres of apex cost peak force without \
         bound. Here every motor of `{label}` has its best CVT again with its peak output force \
         at most the SEA's at that motor (the paper's spring; the stall force F0 where that SEA \
         does not lift off), no more force on the structure than the SEA puts on it \
         (`csea optimize --constraint 'peak_output_force<=F'` per motor). Optimised: {} ({} \
         converged); the limit holds the optimum at {} motors, the gear-ratio limit at {}.\n\n",
        l.optimised, l.converged, l.held, l.r_at_bound
    );
    s.push_str(&format!("- What the limit costs in apex height: {}.\n", stats(l.cost)));
    s.push_str(&format!(
        "- Gain over the paper's CVT: {} (the paper's CVT itself exceeds the limit at {} \
         motors); over the SEA: {}; below the SEA at {} motors.\n",
        stats(l.over_paper),
        l.paper_over_limit,
        stats(l.over_sea),
        l.over_sea.map_or(0, |s| s.below_zero)
    ));
    s.push_str(&format!(
        "- Over the SEA with its best spring (below): {}; below it at {} motors.\n\n",
        stats(l.over_best_sea),
        l.over_best_sea.map_or(0, |s| s.below_zero)
    ));
    s
}

/// Every motor against the SEA with its best spring.
fn fair(f: &FairGrid, label: &str) -> String {
    let spring = f.spring.map_or("-".into(), |s| {
        format!("median {:.1} N/m, from {:.1} to {:.1} N/m", s.median, s.min, s.max)
    });
    let mut s = format!(
        "### Against the SEA with its best spring

The paper's SEA, and the SEA above, keep the \
         spring chosen for the C-SEA (49.05 N/m). Here every motor of `{label}` gets the SEA's \
         best spring too: its spring_k in [{}, {}] N/m for the highest apex (`best_sea.parquet`; \
         `csea optimize --transmission sea --vary spring_k={}:{}` per motor, or with `--sweep`). \
         Found at {} motors: {spring}; {} at the box's upper end, where a stiffer spring would \
         be better still (the motor is best coupled nearly rigidly there), and {} at its lower \
         end.\n\n",
        f.spring_box.0,
        f.spring_box.1,
        f.spring_box.0,
        f.spring_box.1,
        f.optimised,
        f.at_upper,
        f.at_lower,
    );
    s.push_str(&format!(
        "- The best spring raises the SEA's apex over the paper's SEA by {}.\n",
        stats(f.sea_gain)
    ));
    s.push_str(&format!(
        "- The best CVT line at the paper's spring (above) over the best SEA: {}; below it at {} \
         motors.\n",
        stats(f.paper_spring),
        f.paper_spring.map_or(0, |s| s.below_zero)
    ));
    s.push_str(&format!(
        "- The paper's criteria's CVT (G0 = 2, R = 0.99·G0/x_c, x_c = min(stroke, F0/k)) at the \
         best SEA's spring over the best SEA: {}; below it at {} motors.\n",
        stats(f.sea_spring),
        f.sea_spring.map_or(0, |s| s.below_zero)
    ));
    s.push_str(&format!(
        "- The better of those two C-SEAs over the best SEA: {}. It is a lower bound of the \
         best C-SEA (any spring, any CVT line), which is ahead of the best SEA at least at {} of \
         the {} motors compared. A co-design of every motor searches a box for it (e.g. `csea \
         optimize --vary spring_k=5:5000 --vary g0=0.5:4 --vary r=-10:20 --sweep \
         sweeps/fig5_fair.toml`, the best SEA and the best C-SEA of each motor in one file: \
         docs/optimize.md); it takes minutes, not the seconds of this run; Simulation \
         2's motor has it below (\"A fair comparison\").\n\n",
        stats(f.better),
        f.cvt_ahead,
        f.compared
    ));
    s
}

/// Simulation 2's motor.
fn sim2(m: &Sim2Cvt) -> String {
    let mut s = String::from("### Simulation 2's motor (km = 2 N·s/m, m2 = 10 g)\n\n");
    let r = Align::Right;
    let mut t = Table::new(&[
        ("CVT", Align::Left),
        ("G0", r),
        ("R [1/m]", r),
        ("apex_height [m]", r),
        ("x_liftoff [m]", r),
        ("v_liftoff [m/s]", r),
        ("v_max [m/s]", r),
        ("peak F_out [N]", r),
    ]);
    let g = m.gravity;
    let mut row = |name: &str, g0: String, r: String, [v, v_max, x, f]: [f64; 4]| {
        let cells = [x + v * v / (2.0 * g), x, v, v_max, f].map(|x| format!("{x:.4}"));
        t.row([name.to_string(), g0, r].into_iter().chain(cells).collect());
    };
    let of = |l: &LiftOff| [l.v_liftoff, l.v_max, l.x_liftoff, l.peak_output_force];
    if let Some(l) = m.paper {
        row("paper's", PAPER_G0.to_string(), PAPER_R.to_string(), of(&l));
    }
    let (opt, eq) = (&m.best, &m.equal_stroke);
    for (name, o) in [("best (max-height)", opt), ("best with equal input/output stroke", eq)] {
        let cells = [o.v_liftoff, o.v_max, o.x_liftoff, o.peak_output_force];
        row(name, format!("{:.4}", o.g0), format!("{:.4}", o.r), cells);
    }
    if let Some(l) = m.sea {
        row("none (SEA)", "-".into(), "-".into(), of(&l));
    }
    s.push_str(&t.markdown());
    if eq.r_at_bound {
        s.push_str(&format!(
            "\nWith equal input and output stroke (R = 2·(G0 − 1)/stroke) the best CVT is where \
             that curve meets the gear-ratio bound (G0 = {:.4}; at G0 = 2 the curve reaches \
             R_crit = 10, where the ratio would be zero at the end of the stroke).\n",
            eq.g0
        ));
    }
    s.push_str(&format!(
        "\nThe best CVT sits {} (R = {:.4} against the bound {:.4} 1/m there); it was found by {} \
         Euler strokes in {} batches of lanes, then {} iterations of the polish's local \
         solves ({} adaptive strokes in all).{}\n\n",
        if opt.r_at_bound { "on the gear-ratio limit" } else { "inside the box" },
        opt.r,
        m.r_limit,
        opt.search.lane_strokes,
        opt.search.batches,
        opt.iterations,
        opt.evaluations,
        m.paper.map_or(String::new(), |l| format!(
            " It raises the apex by {:+.4} m (v_liftoff by {:+.4} m/s) over the paper's CVT, at \
             {:+.1} % peak output force.",
            opt.apex_height - l.apex_height,
            opt.v_liftoff - l.v_liftoff,
            100.0 * (opt.peak_output_force / l.peak_output_force - 1.0)
        ))
    ));
    s.push_str(&pareto(m));
    s.push_str("\n![Pareto front](pareto_sim2.png)\n\n");
    s
}

/// The Pareto front of Simulation 2's motor, and the least peak force at the paper's CVT's
/// take-off velocity.
fn pareto(m: &Sim2Cvt) -> String {
    let r = Align::Right;
    let mut s = String::from(
        "Pareto front (`csea optimize --km 2 --pareto 10`): the least peak output force for each \
         required take-off velocity v_liftoff, one CVT per point (`pareto_sim2.csv`).\n\n",
    );
    let mut t = Table::new(&[
        ("required v_liftoff [m/s]", r),
        ("G0", r),
        ("R [1/m]", r),
        ("v_liftoff [m/s]", r),
        ("peak F_out [N]", r),
    ]);
    for p in &m.pareto {
        let o = &p.optimum;
        let cells = [p.min_v, o.g0, o.r, o.v_liftoff, o.peak_output_force];
        t.row(cells.map(|x| format!("{x:.4}")).into());
    }
    s.push_str(&t.markdown());
    if let Some(l) = m.paper
        && let Some(p) = m.pareto.iter().find(|p| (p.min_v - l.v_liftoff).abs() < 1e-12)
    {
        s.push_str(&format!(
            "\nAt the paper's CVT's take-off velocity ({:.4} m/s) the least peak force is {:.4} N \
             (G0 = {:.4}, R = {:.4}), against {:.4} N for the paper's CVT.\n",
            l.v_liftoff,
            p.optimum.peak_output_force,
            p.optimum.g0,
            p.optimum.r,
            l.peak_output_force
        ));
    }
    s
}

/// Every motor of the grid.
fn grid(g: &CvtGrid) -> String {
    let mut s = format!(
        "### Every motor of `{}` ({} designs)\n\nOptimised: {} ({} converged; {} without an \
         optimum). The optimum lies on the gear-ratio limit at {} motors and at a bound of G0 at \
         {}.\n\n",
        g.label,
        g.designs,
        g.optimised,
        g.converged,
        g.designs - g.optimised,
        g.r_at_bound,
        g.g0_at_bound,
    );
    s.push_str(&format!(
        "- Gain in apex height over the paper's CVT (where both lift off): {}; worse than the \
         paper's at {} motors.\n",
        stats(g.over_paper),
        g.over_paper.map_or(0, |s| s.below_zero)
    ));
    s.push_str(&format!("- Gain in apex height over the SEA: {}.\n", stats(g.over_sea)));
    s.push_str(&format!(
        "- At {} of them the best CVT needs a gearbox input travel x_in at lift-off beyond \
         the actuator's stroke x_max (G0 + Gr at the end of the stroke below 2): the gearbox \
         then draws the spring's input end past the actuator's end stop before the body reaches \
         the stroke. The model allows this; a designer who does not adds `--constraint \
         equal-stroke` (x_in = x_out = x_max at the end, as the paper assumes), below.\n",
        g.beyond_stroke
    ));
    s.push_str(&format!(
        "- With equal input and output stroke (`optimum_equal_stroke.parquet`, {} of {} \
         optimised): gain over the paper's CVT {} (the paper's R = 9.9 is just off that curve, \
         which has R = 10 at G0 = 2); over the SEA {} (G0 = 1, R = 0 on the curve is the SEA \
         itself, so this best CVT is never worse than the SEA); the SEA beats it at {} motors.\n",
        g.equal_stroke_optimised,
        g.designs,
        stats(g.equal_stroke_over_paper),
        stats(g.equal_stroke_over_sea),
        g.equal_stroke_over_sea.map_or(0, |s| s.below_zero)
    ));
    s.push_str(&sea_wins_line(g));
    if g.maps {
        s.push_str("![Best CVT maps](optimum_maps.png)\n\n");
    }
    s
}

/// Where the SEA still beats the best CVT (the first ten motors of them listed).
fn sea_wins_line(g: &CvtGrid) -> String {
    if g.sea_wins.is_empty() {
        return format!(
            "- The SEA beats the best CVT at none of the {} motors.\n\n",
            g.sea_compared
        );
    }
    let list: Vec<String> = g
        .sea_wins
        .iter()
        .take(10)
        .map(|w| format!("(km {:.3}, m2 {:.4} kg: {:+.2e} m)", w.km, w.m2, w.gain))
        .collect();
    format!(
        "- The SEA still beats the best CVT at {} motors: {}{}.\n\n",
        g.sea_wins.len(),
        list.join(", "),
        if g.sea_wins.len() > 10 { ", …" } else { "" }
    )
}
