//! REPORT.md's section on what a real build changes: the paper strokes' energy budgets, the fair
//! comparison and the break-even efficiency and force limit.

use csea_paper::real_build::RealBuildSection;

use crate::table::{Align, Table};

fn joules(x: Option<f64>) -> String {
    x.map_or("-".into(), |x| format!("{x:.4}"))
}

/// The section.
pub fn section(s: &RealBuildSection) -> String {
    let mut r = String::from(
        "## Beyond the paper: what a real build changes\n\n### Where the motor's work goes\n\n\
         The energy budget of the paper's four strokes at lift-off (J; Euler at dt = 1e-4 s, \
         docs/model.md \"A real actuator\"): the motor's work W is the body's kinetic and \
         potential energy, the spring's energy left, the actuator's own (its mass m2 moving and \
         raised, from the balance), the hard stop's loss, the CVT's loss (none at η = 1) and the \
         integrator's residual. The supply also pays the winding's Joule heat (none for the ideal \
         actuator of Simulation 1, km = 0).\n\n",
    );
    r.push_str(&budget_table(s).markdown());
    r.push_str(&format!(
        "\n### A fair comparison on Simulation 2's motor\n\nThe paper's SEA keeps the spring chosen \
         for the C-SEA. Here the SEA gets its best spring too (by apex height, `csea optimize \
         --transmission sea --km 2 --vary spring_k`), and the C-SEA's spring and CVT line are \
         tuned together (`--vary spring_k --vary g0=0.5:4 --vary r=-10:20`) under a structural \
         limit: a peak output force at most the best SEA's, {:.4} N. Adaptive strokes; apex height \
         above the crouched rest position. \"Set by\": what holds each tuned value where it is, its \
         own optimum, an end of its box, or the model's limit (a step further is a design the \
         model refuses, e.g. a gear ratio that reaches 0 within the stroke); the force limit \
         holds where the peak force equals it.\n\n",
        s.force_bound
    ));
    let mut f = Table::new(&[
        ("design", Align::Left),
        ("spring_k [N/m]", Align::Right),
        ("g0, r", Align::Left),
        ("apex_height [m]", Align::Right),
        ("v_liftoff [m/s]", Align::Right),
        ("peak_output_force [N]", Align::Right),
        ("electrical [J]", Align::Right),
        ("set by", Align::Left),
    ]);
    for d in &s.fair {
        let l = &d.lift_off;
        f.row(vec![
            d.name.to_string(),
            format!("{:.2}", d.spring_k),
            d.line.map_or("-".into(), |(g, r)| format!("{g:.4}, {r:.4}")),
            format!("{:.4}", l.apex_height),
            format!("{:.4}", l.v_liftoff),
            format!("{:.4}", l.peak_output_force),
            joules(l.electrical_energy),
            match (d.tuned, d.limited.is_empty()) {
                (false, _) => "the paper's design".into(),
                (true, true) => "its optimum".into(),
                (true, false) => d.limited.join("; "),
            },
        ]);
    }
    r.push_str(&f.markdown());
    r.push_str(
        "\n### Where the verdict flips\n\nThe paper's C-SEA and SEA of Simulation 2's motor tie on \
         apex height (`csea breakeven --km 2 --param … --range …`; adaptive strokes, Brent's \
         bracketing root find to 1e-9 of the range):\n\n",
    );
    for t in &s.ties {
        let (lo, hi) = t.range;
        r.push_str(&match &t.tie {
            Ok(x) => format!(
                "- `{}` = {x:.6} {} (searched from {lo} to {hi}): {} it the SEA jumps higher.\n",
                t.param,
                t.unit,
                if t.cvt_above { "below" } else { "above" }
            ),
            Err(why) => format!("- `{}` from {lo} to {hi}: {why}.\n", t.param),
        });
    }
    r.push_str(&energy_front(s));
    r.push('\n');
    r
}

/// The height–electrical-energy front and the max-efficiency design.
fn energy_front(s: &RealBuildSection) -> String {
    let mut r = format!(
        "\n### Height against electrical energy\n\nThe least electrical energy (the motor's work \
         plus the winding's Joule heat, J) for an apex height of at least h on Simulation 2's \
         motor, the spring (and the C-SEA's line) tuned as above under the same peak force of at \
         most {:.4} N (`csea optimize --vary spring_k --vary g0=0.5:4 --vary r=-10:20 --minimize \
         electrical_energy --constraint 'apex_height>=h' --constraint 'peak_output_force<=F'`), \
         and the C-SEA of the highest jump efficiency ½Mv²/electrical (`--maximize \
         jump_efficiency`). A height the SEA cannot reach under the bound has no SEA row.\n\n",
        s.force_bound
    );
    let mut t = Table::new(&[
        ("design", Align::Left),
        ("apex ≥ [m]", Align::Right),
        ("k [N/m]", Align::Right),
        ("G0, R", Align::Left),
        ("apex_height [m]", Align::Right),
        ("electrical [J]", Align::Right),
        ("½Mv² / electrical", Align::Right),
        ("set by", Align::Left),
    ]);
    let rows = s.energy_front.iter().map(|p| (p.transmission.to_string(), p));
    let best = std::iter::once(("C-SEA, highest jump efficiency".to_string(), &s.max_efficiency));
    for (name, p) in rows.chain(best) {
        let l = &p.lift_off;
        let opt = |x: Option<f64>, d: usize| x.map_or("-".into(), |x| format!("{x:.d$}"));
        t.row(vec![
            name,
            opt(p.at_least, 4),
            format!("{:.2}", p.spring_k),
            p.line.map_or("-".into(), |(g, r)| format!("{g:.3}, {r:.3}")),
            format!("{:.4}", l.apex_height),
            opt(l.electrical_energy, 4),
            opt(l.jump_efficiency, 4),
            if p.limited.is_empty() { "-".into() } else { p.limited.join("; ") },
        ]);
    }
    r.push_str(&t.markdown());
    r
}

/// The break-even efficiency over the best-CVT grid's motors.
pub fn breakeven_map(m: &csea_paper::breakeven_map::BreakevenMap) -> String {
    let (lo, hi) = m.range;
    let mut r = format!(
        "### The break-even CVT efficiency of {} motors

The same tie on apex height for every \
         motor of `{}` (the paper's C-SEA and SEA at each km × m2; `csea breakeven --param \
         cvt_efficiency --range {lo}:{hi}` at each): ",
        m.motors, m.label
    );
    r.push_str(&match (&m.stats, m.quartiles) {
        (Some(st), Some((q1, q3))) => format!(
            "at {} motors the C-SEA loses its lead below an η between {:.4} and {:.4} (median \
             {:.4}, quartiles {q1:.4} and {q3:.4}); ",
            st.n, st.min, st.max, st.median
        ),
        _ => "at no motor is there a tie in the range; ".to_string(),
    });
    r.push_str(&format!(
        "at {} the C-SEA is below the SEA even with a lossless CVT (η = 1), and at {} it stays \
         above it down to η = {lo}.\n\n![Break-even CVT efficiency](breakeven_efficiency.png)\n\n",
        m.cvt_below_at_one, m.cvt_above_at_low
    ));
    r
}

/// The paper strokes' energy budgets as a table.
fn budget_table(s: &RealBuildSection) -> Table {
    let mut t = Table::new(&[
        ("stroke", Align::Left),
        ("W", Align::Right),
        ("body ½Mv²", Align::Right),
        ("body Mgx", Align::Right),
        ("spring", Align::Right),
        ("actuator", Align::Right),
        ("hard stop", Align::Right),
        ("CVT", Align::Right),
        ("residual", Align::Right),
        ("Joule heat", Align::Right),
        ("electrical", Align::Right),
        ("½Mv² / electrical", Align::Right),
    ]);
    for b in &s.budgets {
        t.row(vec![
            b.name.to_string(),
            format!("{:.4}", b.motor_work),
            format!("{:.4}", b.body_kinetic),
            format!("{:.4}", b.body_potential),
            format!("{:.4}", b.spring),
            format!("{:.4}", b.actuator),
            format!("{:.4}", b.hard_stop_loss),
            joules(b.cvt_loss),
            format!("{:+.4}", b.residual),
            joules(b.joule_heat),
            joules(b.electrical_energy),
            b.jump_efficiency.map_or("-".into(), |e| format!("{:.1} %", 100.0 * e)),
        ]);
    }
    t
}
