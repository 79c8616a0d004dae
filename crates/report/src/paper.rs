//! REPORT.md: the header, Table I, the paper's figures, Fig. 5 and the convergence study, then
//! the sections beyond the paper and the list of files.

use csea_paper::paper::{ByLiftoff, ContactRule, ConvergenceSection, Fig5Section, Sections};

use crate::table::{comparison_table, convergence_table};

/// REPORT.md from the sections of one run.
pub fn render(s: &Sections) -> String {
    let mut r = format!(
        "# Sun & Zhou (TAROS 2024), reproduced by csea\n\nMade by `csea reproduce --out {}` (csea \
         {}, git {}), from the model of docs/model.md with the paper's semi-implicit Euler step dt = \
         1e-4 s. Every number below was computed in that run.\n\n",
        s.out_label,
        s.engine_version,
        s.git_commit.as_deref().unwrap_or("unknown")
    );
    r.push_str("## Table I, Simulation 2 and the Sec. IV-A claims\n\n");
    r.push_str(
        "\"agrees\": yes where this engine's number rounds to the paper's printed digits; \"by one \
         in the last digit\" where it is within one unit of the paper's last printed place but \
         rounds to the next (the paper does not always round to nearest). The paper printed v_max, \
         the largest body velocity up to lift-off, which is what its numbers reproduce; its text \
         (Sec. II) defines the velocity *at* lift-off, v_liftoff, which \"directly determines the \
         height the jump can reach\". Both are listed; for the SEA they differ, because its body \
         slows down before it leaves the ground.\n\n",
    );
    r.push_str(&comparison_table(&s.table1).markdown());
    r.push_str("\n## Fig. 2: the kinematic CVT\n\n![Fig. 2](fig2.png)\n\n");
    r.push_str("## Fig. 3: Simulation 1\n\n![Fig. 3](fig3.png)\n\n");
    r.push_str("## Fig. 4: Simulation 2\n\n![Fig. 4](fig4.png)\n\n");
    r.push_str(&fig5(&s.fig5));
    r.push_str(&convergence(&s.convergence));
    r.push_str(&crate::best_cvt::section(&s.best_cvt));
    r.push_str(&crate::best_shape::section(&s.best_shape));
    r.push_str(&crate::families::section(&s.families));
    r.push_str(&crate::sensitivity::section(&s.sensitivity));
    r.push_str(&crate::real_build::section(&s.real_build));
    r.push_str(&crate::real_build::breakeven_map(&s.breakeven_map));
    r.push_str("## Files\n\n");
    for f in &s.files {
        r.push_str(&format!("- `{f}`\n"));
    }
    r
}

/// Fig. 5: the fit, the exact crossover, the horizon, v_liftoff and the contact rule.
fn fig5(f: &Fig5Section) -> String {
    let mut r = String::from("## Fig. 5: where C-SEA beats SEA\n\n");
    r.push_str(&format!(
        "Sweep `{}` ({} designs, spec sha256 `{}`).\n\n",
        f.spec_label, f.designs, f.spec_sha256
    ));
    r.push_str(&crate::fig5::markdown(&f.fit));
    r.push_str(&exact_paragraph(f));
    r.push_str("\n![Fig. 5](fig5.png)\n\n");
    r.push_str(&format!(
        "Fig. 5 runs with a {} s horizon, this engine's choice (the paper names none): it makes \
         the strokes at the km = 5 edge fail, as the paper says strokes fail for km > 5, and that \
         boundary is the horizon's, not the model's. {}\n\n",
        f.horizon,
        crate::horizon_sentence(&f.horizon_check)
    ));
    r.push_str(&liftoff_paragraph(&f.by_liftoff));
    r.push_str(&contact_paragraph(&f.contact));
    r
}

/// Fig. 5 judged by the take-off velocity v_liftoff beside its printed v_max.
fn liftoff_paragraph(b: &ByLiftoff) -> String {
    // The crossover's km at each stated m2 (1, 3, 10, 30 g).
    let line = |at: &[csea_fit::crossover::KmAt]| {
        let km: Vec<String> = at.iter().map(crate::fig5::km_cell).collect();
        let m2: Vec<String> = at.iter().map(|a| format!("{}", 1000.0 * a.m2)).collect();
        format!("km* = {} at m2 = {} g", km.join(" / "), m2.join(" / "))
    };
    format!(
        "### Fig. 5 by the take-off velocity\n\nThe paper's Fig. 5 compares v_max. Judged by \
         v_liftoff, the velocity at lift-off that sets the jump's height, C-SEA wins on {:.1} % of \
         the {} designs where both lift off (by v_max: {:.1} %); {} designs ({:.1} %) change side. \
         Crossover of the simulated grid: by v_liftoff {}, by v_max {}; of the poly23 fits: by \
         v_liftoff {}, by v_max {}. v_liftoff equals v_max at {} of the {} C-SEA strokes that lift \
         off (the body still accelerates at lift-off) and at {} of the {} SEA strokes.\n\n",
        100.0 * b.wins as f64 / b.both.max(1) as f64,
        b.both,
        100.0 * b.v_max_share,
        b.changed,
        100.0 * b.changed as f64 / b.both.max(1) as f64,
        line(&b.grid_by_liftoff),
        line(&b.grid_by_v_max),
        line(&b.fit_by_liftoff),
        line(&b.fit_by_v_max),
        b.cvt_equal,
        b.cvt_lifted,
        b.sea_equal,
        b.sea_lifted,
    )
}

/// Whether the contact rule changes any paper design.
fn contact_paragraph(c: &ContactRule) -> String {
    format!(
        "### The contact rule on the paper's designs\n\nA foot can only push (`contact = \
         \"unilateral\"`, the default): a stroke also ends where the ground force F_out reaches \
         zero before the leg is fully extended. The rule of the reference specification \
         (`bilateral`) holds the foot down until x_b = x_max. On the paper's designs the two agree \
         bit for bit in every outcome: {} of the {} strokes of Table I and Simulation 2, and {} of \
         the {} designs of the Fig. 5 grid.\n\n",
        c.paper_same, c.paper_strokes, c.fig5_same, c.fig5_designs
    )
}

/// The exact crossover of Fig. 5 beside the grid's and the fit's.
fn exact_paragraph(f: &Fig5Section) -> String {
    let e = &f.exact;
    let km_at = (f.exact_km_at.iter())
        .map(|a| format!("km* = {} at m2 = {} g", crate::fig5::km_cell(a), 1000.0 * a.m2))
        .collect::<Vec<_>>()
        .join(", ");
    let cells =
        |d: Option<(f64, f64)>| d.map_or("-".into(), |(m, x)| format!("{m:.3} (largest {x:.3})"));
    format!(
        "\nThe exact crossover (`csea fit --exact`): on each of the {} grid edges where Δ changes \
         sign, Brent's method on Δ by the adaptive integrator: {} crossing points (largest |Δ| \
         there {:.1e} m/s), {} jumps where a stroke stops lifting off, {} edges where the converged \
         Δ does not change sign. Where it crosses the stated motor masses (its points joined in \
         order of m2): {}. Mean distance along the edge, in cells, of the grid's crossover from \
         it: {}; of the fit's: {}.\n",
        e.edges,
        e.points.len(),
        e.max_abs_delta,
        e.jumps.len(),
        e.unbracketed,
        km_at,
        cells(Some(e.grid_distance)),
        cells(e.fit_distance),
    )
}

/// Euler at several dt against the adaptive integrator, and every Fig. 5 design at the paper's dt.
fn convergence(c: &ConvergenceSection) -> String {
    let mut s = String::from(
        "## Converged answers: the paper's Euler step against an adaptive integrator\n\n",
    );
    s.push_str(&format!(
        "Reference: Dormand–Prince 5(4), rtol {:e}, atol {:e}, every switch of the hybrid model \
         located as an event (`csea converge`).\n\n",
        c.rtol, c.atol
    ));
    let refs: Vec<(&str, &[csea_dynamics::ConvergenceRow])> =
        c.cases.iter().map(|(n, r)| (n.as_str(), r.as_slice())).collect();
    s.push_str(&convergence_table(&refs).markdown());
    s.push_str(
        "\nThe adaptive peak F_out is a located maximum (an event at dF_out/dt = 0) or its value \
         at lift-off, whichever is larger.\n\n",
    );
    s.push_str(&format!("### Every Fig. 5 design at the paper's dt = {:e} s\n\n", c.dt));
    let changes: Vec<String> = c
        .side_changes
        .iter()
        .map(|d| {
            format!(
                "(km {:.3}, m2 {:.4} kg: Δ {:+.2e} → {:+.2e} m/s)",
                d.km, d.m2, d.delta_euler, d.delta_adaptive
            )
        })
        .collect();
    s.push_str(&format!(
        "Largest |Euler − adaptive| in v_max: C-SEA {:.2e} m/s, SEA {:.2e} m/s. Designs whose \
         lift-off status differs between the integrators: {}. Designs that change side of the \
         crossover because of the step size: {}{}.\n\n",
        c.largest_cvt,
        c.largest_sea,
        c.status_changes,
        changes.len(),
        if changes.is_empty() { String::new() } else { format!(": {}", changes.join(", ")) }
    ));
    s.push_str("![Euler error map](fig5_euler_error.png)\n\n");
    s
}
