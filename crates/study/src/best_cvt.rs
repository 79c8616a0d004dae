//! Beyond the paper: the best CVT for Simulation 2's motor (optimum, equal-stroke optimum, Pareto
//! front) and for every motor of a grid, as REPORT.md's section and its files.

use csea_dynamics::{Integrator, LiftOff, ParamName, ParamValue, Params, Transmission, paper};
use csea_grid::Grid;
use csea_optimize::{Objective, PAPER_G0, PAPER_R, Problem, SearchBox};

use crate::Artefact;
use crate::error::Error;
use crate::inputs::Inputs;
use crate::optimum::{MapRow, map_bytes, optimum_map, pareto_files};
use crate::table::{Align, Table};

/// The problem of the maps: the highest jump (`max-height`, the largest take-off velocity
/// v_liftoff), CVT strokes by the adaptive integrator.
pub(crate) fn template(base: Params) -> Problem {
    Problem {
        base: Params { transmission: Transmission::Cvt, integrator: Integrator::Adaptive, ..base },
        objective: Objective::MaxHeight,
        search: SearchBox::default(),
        equal_stroke: false,
        max_force: None,
    }
}

pub(crate) fn stats(v: &[f64]) -> String {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return "-".to_string();
    }
    format!("min {:+.4}, median {:+.4}, max {:+.4} m/s", v[0], v[v.len() / 2], v[v.len() - 1])
}

/// The numeric values of one axis of `grid` (empty if it is not an axis).
pub(crate) fn axis_values(grid: &Grid, name: ParamName) -> Vec<f64> {
    let axis = grid.axes().iter().find(|a| a.name == name);
    let number = |v: &ParamValue| if let ParamValue::Number(x) = v { Some(*x) } else { None };
    axis.map(|a| a.values.iter().filter_map(number).collect()).unwrap_or_default()
}

/// Simulation 2's motor: the optimum, the equal-stroke optimum and the Pareto front.
fn sim2(s: &mut String, files: &mut Vec<Artefact>) -> Result<(), Error> {
    let search = SearchBox::default();
    let sim2 = template(paper::simulation2(Transmission::Cvt));
    let opt = csea_optimize::optimize(&sim2)?;
    let eq = csea_optimize::optimize(&Problem { equal_stroke: true, ..sim2 })?;
    let at = |p: Params| -> Option<LiftOff> {
        p.validate().ok().and_then(|d| csea_dynamics::integrate(&d).outcome.lift_off)
    };
    let paper_l = at(Params { g0: PAPER_G0, r: PAPER_R, ..sim2.base });
    let sea_l = at(Params { transmission: Transmission::Sea, ..sim2.base });
    s.push_str("### Simulation 2's motor (km = 2 N·s/m, m2 = 10 g)\n\n");
    let r = Align::Right;
    let mut t = Table::new(&[
        ("CVT", Align::Left),
        ("G0", r),
        ("R [1/m]", r),
        ("v_liftoff [m/s]", r),
        ("height_liftoff [m]", r),
        ("v_max [m/s]", r),
        ("x_liftoff [m]", r),
        ("peak F_out [N]", r),
    ]);
    let g = sim2.base.gravity;
    let mut row = |name: &str, g0: String, r: String, [v, v_max, x, f]: [f64; 4]| {
        let cells = [v, v * v / (2.0 * g), v_max, x, f].map(|x| format!("{x:.4}"));
        t.row([name.to_string(), g0, r].into_iter().chain(cells).collect());
    };
    let of = |l: &LiftOff| [l.v_liftoff, l.v_max, l.x_liftoff, l.peak_output_force];
    if let Some(l) = paper_l {
        row("paper's", PAPER_G0.to_string(), PAPER_R.to_string(), of(&l));
    }
    for (name, o) in [("best (max-height)", &opt), ("best with equal input/output stroke", &eq)] {
        let cells = [o.v_liftoff, o.v_max, o.x_liftoff, o.peak_output_force];
        row(name, format!("{:.4}", o.g0), format!("{:.4}", o.r), cells);
    }
    if let Some(l) = sea_l {
        row("none (SEA)", "-".into(), "-".into(), of(&l));
    }
    s.push_str(&t.markdown());
    let limit = search.r_limit_fraction * opt.g0 * opt.g0 / (2.0 * sim2.base.stroke);
    if eq.r_at_bound {
        s.push_str(&format!(
            "\nWith equal input and output stroke (R = 2·(G0 − 1)/stroke) the best CVT is where \
             that curve meets the gear-ratio bound (G0 = {:.4}; at G0 = 2 the curve reaches \
             R_crit = 10, where the ratio would be zero at the end of the stroke).\n",
            eq.g0
        ));
    }
    s.push_str(&format!(
        "\nThe best CVT sits {} (R = {:.4} against the bound {:.4} 1/m there); it converged in {} \
         Nelder–Mead iterations ({} strokes in all).{}\n\n",
        if opt.r_at_bound { "on the gear-ratio limit" } else { "inside the box" },
        opt.r,
        limit,
        opt.iterations,
        opt.evaluations,
        paper_l.map_or(String::new(), |l| format!(
            " It raises v_liftoff by {:+.4} m/s over the paper's CVT, at {:+.1} % peak output \
             force.",
            opt.v_liftoff - l.v_liftoff,
            100.0 * (opt.peak_output_force / l.peak_output_force - 1.0)
        ))
    ));
    pareto_section(s, files, &sim2, paper_l, sea_l)?;
    s.push_str("\n![Pareto front](pareto_sim2.png)\n\n");
    Ok(())
}

/// The Pareto front of Simulation 2's motor: its files, its table, and the least peak force at
/// the paper's CVT's take-off velocity.
fn pareto_section(
    s: &mut String,
    files: &mut Vec<Artefact>,
    sim2: &Problem,
    paper_l: Option<LiftOff>,
    sea_l: Option<LiftOff>,
) -> Result<(), Error> {
    let r = Align::Right;
    let extra: Vec<f64> = paper_l.map(|l| l.v_liftoff).into_iter().collect();
    let front = csea_optimize::pareto(sim2, 10, &extra)?;
    let (csv, figure) = pareto_files(sim2, &front, paper_l, sea_l)?;
    files.push(Artefact::new("pareto_sim2.csv", csv));
    files.extend(Artefact::figure("pareto_sim2", figure));
    s.push_str(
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
    for p in &front {
        let o = &p.optimum;
        let cells = [p.min_v, o.g0, o.r, o.v_liftoff, o.peak_output_force];
        t.row(cells.map(|x| format!("{x:.4}")).into());
    }
    s.push_str(&t.markdown());
    if let Some(l) = paper_l
        && let Some(p) = front.iter().find(|p| (p.min_v - l.v_liftoff).abs() < 1e-12)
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
    Ok(())
}

/// Gains of the optimum over the paper's CVT and over the SEA, where both lift off.
fn gains(rows: &[MapRow]) -> (Vec<f64>, Vec<(f64, &MapRow)>) {
    let ok = |r: &MapRow| r.optimum.as_ref().ok().map(|o| o.v_liftoff);
    let paper = rows.iter().filter_map(|r| Some(ok(r)? - r.v_paper?)).collect();
    let sea = rows.iter().filter_map(|r| Some((ok(r)? - r.v_sea?, r))).collect();
    (paper, sea)
}

/// The REPORT.md section and its files.
pub fn section(inp: &Inputs, grid: &Grid) -> Result<(String, Vec<Artefact>, Vec<MapRow>), Error> {
    let search = SearchBox::default();
    let mut s = String::from("## Beyond the paper: the best CVT for every motor\n\n");
    s.push_str(&format!(
        "The paper fixes G0 = {PAPER_G0}, R = {PAPER_R}. Here (G0, R) is chosen per motor to \
         maximise the take-off velocity v_liftoff, i.e. the jump's height (`csea optimize`, \
         objective `max-height`): G0 in [{}, {}], R from {} up to {} of g0²/(2·stroke), \
         where the gear ratio would reach zero at the end of the stroke; a 7 × 7 scan, then \
         argmin's Nelder–Mead from the three best scan points and from the paper's CVT; strokes \
         by the adaptive integrator (rtol {:e}), whose v_liftoff is smooth in (G0, R).\n\n",
        search.g0.0,
        search.g0.1,
        search.r_min,
        search.r_limit_fraction,
        Params::default().rtol
    ));
    let mut files = Vec::new();
    sim2(&mut s, &mut files)?;

    // Every motor of the grid.
    let spec = &inp.optimize_spec;
    let template_all = template(*grid.base());
    let rows = optimum_map(grid, &template_all, None, inp.progress)?;
    files.push(Artefact::new(
        "optimum.parquet",
        map_bytes(spec, grid, &template_all, &rows, &inp.engine)?,
    ));
    let ok: Vec<_> = rows.iter().filter_map(|r| r.optimum.as_ref().ok()).collect();
    let (gains_paper, gains_sea) = gains(&rows);
    s.push_str(&format!(
        "### Every motor of `{}` ({} designs)\n\nOptimised: {} ({} converged; {} without an \
         optimum). The optimum lies on the gear-ratio limit at {} motors and at a bound of G0 at \
         {}.\n\n",
        inp.optimize_label,
        rows.len(),
        ok.len(),
        ok.iter().filter(|o| o.converged).count(),
        rows.len() - ok.len(),
        ok.iter().filter(|o| o.r_at_bound).count(),
        ok.iter().filter(|o| o.g0_at_bound).count(),
    ));
    s.push_str(&format!(
        "- Gain in v_liftoff over the paper's CVT (where both lift off): {}; worse than the paper's \
         at {} motors.\n",
        stats(&gains_paper),
        gains_paper.iter().filter(|&&d| d < 0.0).count()
    ));
    let gs: Vec<f64> = gains_sea.iter().map(|(d, _)| *d).collect();
    s.push_str(&format!("- Gain in v_liftoff over the SEA: {}.\n", stats(&gs)));
    let beyond = rows
        .iter()
        .filter_map(|r| r.optimum.as_ref().ok().map(|o| (r, o)))
        .filter(|(r, o)| {
            csea_optimize::input_travel(o.g0, o.r, r.params.stroke) > r.params.stroke * (1.0 + 1e-9)
        })
        .count();
    s.push_str(&format!(
        "- At {beyond} of them the best CVT needs a gearbox input travel x_in at lift-off beyond \
         the actuator's stroke x_max (G0 + Gr at the end of the stroke below 2): the spring then \
         ends the stroke stretched past the actuator's end stop and the body completes it on \
         momentum. The model allows this; a designer who does not adds `--constraint \
         equal-stroke` (x_in = x_out = x_max at the end, as the paper assumes), below.\n"
    ));
    // The same map with the paper's equal input and output stroke.
    let template_eq = Problem { equal_stroke: true, ..template_all };
    let rows_eq = optimum_map(grid, &template_eq, None, inp.progress)?;
    files.push(Artefact::new(
        "optimum_equal_stroke.parquet",
        map_bytes(spec, grid, &template_eq, &rows_eq, &inp.engine)?,
    ));
    let (gp_eq, gs_eq) = gains(&rows_eq);
    let gs_eq: Vec<f64> = gs_eq.iter().map(|(d, _)| *d).collect();
    s.push_str(&format!(
        "- With equal input and output stroke (`optimum_equal_stroke.parquet`, {} of {} \
         optimised): gain over the paper's CVT {} (the paper's R = 9.9 is just off that curve, \
         which has R = 10 at G0 = 2); over the SEA {} (G0 = 1, R = 0 on the curve is the SEA \
         itself, so this best CVT is never worse than the SEA); the SEA beats it at {} motors.\n",
        rows_eq.iter().filter(|r| r.optimum.is_ok()).count(),
        rows_eq.len(),
        stats(&gp_eq),
        stats(&gs_eq),
        gs_eq.iter().filter(|&&d| d < 0.0).count()
    ));
    s.push_str(&sea_wins_line(&gains_sea));
    files.extend(maps(grid, &rows, &mut s)?);
    Ok((s, files, rows))
}

/// The line of the section that says where the SEA still beats the best CVT (the first ten
/// motors of them listed).
fn sea_wins_line(gains_sea: &[(f64, &MapRow)]) -> String {
    let sea_wins: Vec<&(f64, &MapRow)> = gains_sea.iter().filter(|(d, _)| *d < 0.0).collect();
    if sea_wins.is_empty() {
        format!("- The SEA beats the best CVT at none of the {} motors.\n\n", gains_sea.len())
    } else {
        let list: Vec<String> = sea_wins
            .iter()
            .take(10)
            .map(|(d, r)| {
                format!("(km {:.3}, m2 {:.4} kg: {d:+.2e} m/s)", r.params.km, r.params.m2)
            })
            .collect();
        format!(
            "- The SEA still beats the best CVT at {} motors: {}{}.\n\n",
            sea_wins.len(),
            list.join(", "),
            if sea_wins.len() > 10 { ", …" } else { "" }
        )
    }
}

/// The four maps of the best CVT over (km, m2).
fn maps(grid: &Grid, rows: &[MapRow], s: &mut String) -> Result<Vec<Artefact>, Error> {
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
        gain_over_paper: &cell(&|r| Some(opt(r)?.v_liftoff - r.v_paper?)),
        gain_over_sea: &cell(&|r| Some(opt(r)?.v_liftoff - r.v_sea?)),
    })?;
    s.push_str("![Best CVT maps](optimum_maps.png)\n\n");
    Ok(Artefact::figure("optimum_maps", figure).into())
}
