//! `csea reproduce`: every table and figure of the paper next to this engine's, and REPORT.md.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use csea_dynamics::paper::{self, Comparison, table1_comparison};
use csea_dynamics::{Params, Sample, Transmission, kinematic_profile, simulate_traced};
use csea_figures::{Fig5Maps, Panel, TracePair};
use csea_fit::PolyModel;
use csea_fit::crossover::YVar;
use csea_sweep::table;
use csea_sweep::{RunOptions, Spec};

use super::fit::{FitReport, grid_from_rows, report};
use super::sweep::engine;
use crate::output::{InputError, write_atomic};

/// Number of stages of `reproduce`.
const STAGES: usize = 9;

/// Prints one stage line to stderr.
struct Stages {
    start: Instant,
    n: usize,
}

impl Stages {
    fn stage(&mut self, what: &str) {
        self.n += 1;
        eprintln!("[{}/{STAGES} {:>5.1} s] {what}", self.n, self.start.elapsed().as_secs_f64());
    }
}

fn traces(sim: fn(Transmission) -> Params) -> Result<TracePair> {
    let run = |t| -> Result<(Vec<Sample>, Option<f64>)> {
        let (o, s) = simulate_traced(&sim(t).validate()?);
        Ok((s, o.lift_off.map(|l| l.t_liftoff)))
    };
    let (cvt, t_liftoff_cvt) = run(Transmission::Cvt)?;
    let (sea, t_liftoff_sea) = run(Transmission::Sea)?;
    Ok(TracePair { cvt, sea, t_liftoff_cvt, t_liftoff_sea })
}

/// Both strokes of a simulation: their traces as `STEM_trace_{cvt,sea}.parquet`, and the figure.
fn trace_figure(
    out: &Path,
    stem: &str,
    title: &str,
    sim: fn(Transmission) -> Params,
    panels: &[Panel; 4],
) -> Result<()> {
    let pair = traces(sim)?;
    for (t, samples) in [("cvt", &pair.cvt), ("sea", &pair.sea)] {
        let path = out.join(format!("{stem}_trace_{t}.parquet"));
        table::write_frame_atomic(&path, &table::trace_frame(samples)?, Vec::new())?;
    }
    csea_figures::traces(&out.join(stem), title, &pair, panels)?;
    Ok(())
}

/// The Markdown table of every printed number.
fn comparison_table(rows: &[Comparison]) -> Result<String> {
    let mut s = String::new();
    writeln!(s, "| case | quantity | unit | paper | this engine | difference | agrees | note |")?;
    writeln!(s, "|---|---|---|---:|---:|---:|---|---|")?;
    for r in rows {
        let d = r.paper_decimals as usize;
        writeln!(
            s,
            "| {} | {} | {} | {:.d$} | {:.4} | {:+.4} | {} | {} |",
            r.case,
            r.quantity,
            r.unit,
            r.paper,
            r.engine,
            r.difference,
            if r.agrees { "yes" } else { "no" },
            r.note
        )?;
    }
    Ok(s)
}

fn fit_tables(r: &FitReport) -> Result<String> {
    let mut s = String::new();
    let line = |l: Option<csea_fit::Line>, d: usize| {
        l.map_or("-".to_string(), |l| format!("{:+.d$} {:+.d$}·km", l.intercept, l.slope, d = d))
    };
    let a = &r.primary;
    writeln!(s, "| surface | designs fitted | left out | SSE | R² | adj. R² | RMSE [m/s] |")?;
    writeln!(s, "|---|---:|---:|---:|---:|---:|---:|")?;
    for (name, f, left) in
        [("C-SEA", &a.fit_cvt, a.left_out_cvt), ("SEA", &a.fit_sea, a.left_out_sea)]
    {
        writeln!(
            s,
            "| {name} ({}) | {} | {left} | {:.4e} | {:.6} | {:.6} | {:.4e} |",
            f.model, f.n, f.gof.sse, f.gof.r2, f.gof.adj_r2, f.gof.rmse
        )?;
    }
    writeln!(
        s,
        "\n| crossover | log10 m2 = a + b·km | m2 [kg] = a + b·km | C-SEA wins (share of designs) |"
    )?;
    writeln!(s, "|---|---|---|---:|")?;
    for c in [&a.from_grid, &a.from_fit, &a.paper] {
        writeln!(
            s,
            "| {} | {} | {} | {:.1} % |",
            c.method,
            line(c.summary.log10_m2, 3),
            line(c.summary.m2, 4),
            100.0 * c.csea_wins_share
        )?;
    }
    writeln!(
        s,
        "\nThe fitted and the simulated verdicts differ on {:.1} % of the designs; next to the simulated \
         crossover the fit's Δ is off by {:.4} m/s (RMS). Mean distance of the simulated crossover from \
         the paper's line: {} decades of m2.",
        100.0 * a.disagreement_share,
        a.fit_residual_near_line,
        a.paper_vs_grid_log10_distance.map_or("-".into(), |d| format!("{d:.2}"))
    )?;
    writeln!(
        s,
        "The paper's line puts Sim. 2's design (km = 2, m2 = 10 g, where C-SEA wins) top-right on a log m2 \
         axis: {}; on a linear m2 axis: {}.",
        r.sim2_top_right_log_axis, r.sim2_top_right_linear_axis
    )?;
    writeln!(s, "\nSensitivity to the fit model, the second predictor and the grid resolution:\n")?;
    writeln!(s, "| method | y | grid (km × m2) | log10 m2 = a + b·km | C-SEA wins |")?;
    writeln!(s, "|---|---|---|---|---:|")?;
    for row in &r.sensitivity {
        writeln!(
            s,
            "| {} | {} | {} | {} | {:.1} % |",
            row.method,
            row.y,
            row.grid,
            line(row.summary.log10_m2, 3),
            100.0 * row.csea_wins_share
        )?;
    }
    writeln!(s, "\n**{}**", r.verdict)?;
    Ok(s)
}

pub fn reproduce(out: &Path, spec_path: &Path, optimize_path: &Path) -> Result<()> {
    let mut st = Stages { start: Instant::now(), n: 0 };
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let spec = Spec::read(spec_path).map_err(|e| {
        InputError(format!("{e} (run from the repository root, or pass --spec sweeps/fig5.toml)"))
    })?;
    let optimize_spec = Spec::read(optimize_path).map_err(|e| {
        InputError(format!(
            "{e} (run from the repository root, or pass --optimize-spec sweeps/fig5_optimize.toml)"
        ))
    })?;
    {
        use csea_dynamics::ParamName;
        let names: Vec<ParamName> =
            super::optimize::cvt_grid(&optimize_spec).axes().iter().map(|a| a.name).collect();
        if names.len() != 2 || !names.contains(&ParamName::M2) || !names.contains(&ParamName::Km) {
            return Err(InputError(format!(
                "{}: the best-CVT grid needs exactly the axes m2 and km (besides an optional \
                 transmission axis); it has {:?}",
                optimize_path.display(),
                names.iter().map(|n| n.as_str()).collect::<Vec<_>>()
            ))
            .into());
        }
    }

    st.stage("Table I and Simulation 2");
    let rows = table1_comparison(1e-4)?;
    write_atomic(&out.join("table1.json"), serde_json::to_string_pretty(&rows)?.as_bytes())?;

    st.stage("Fig. 2: kinematic CVT profile");
    let used = Params::default();
    let crit = Params { r: used.r_critical(), ..used };
    let crit = Params { r: crit.r.min(used.g0 / used.stroke), ..crit };
    let p_used = kinematic_profile(&used, paper::FIG2_POINTS)?;
    let p_crit = kinematic_profile(&crit, paper::FIG2_POINTS)?;
    table::write_frame_atomic(
        &out.join("fig2_kinematic_r9.9.parquet"),
        &table::kinematic_frame(&p_used)?,
        Vec::new(),
    )?;
    table::write_frame_atomic(
        &out.join("fig2_kinematic_rcrit.parquet"),
        &table::kinematic_frame(&p_crit)?,
        Vec::new(),
    )?;
    csea_figures::fig2(
        &out.join("fig2"),
        &p_used,
        &p_crit,
        (&format!("R = {}", used.r), &format!("R = R_crit = {:.4}", crit.r)),
    )?;

    st.stage("Fig. 3: Simulation 1 traces (ideal actuator)");
    let p3 = [
        Panel { label: "output force F_out", unit: "N", value: |s| s.f_out },
        Panel { label: "body acceleration", unit: "m/s²", value: |s| s.a_body },
        Panel { label: "body velocity", unit: "m/s", value: |s| s.v_body },
        Panel { label: "actuator velocity", unit: "m/s", value: |s| s.v_u },
    ];
    let title = "Fig. 3: Simulation 1, ideal actuator (km = 0, m2 = 10 g)";
    trace_figure(out, "fig3", title, paper::simulation1, &p3)?;

    st.stage("Fig. 4: Simulation 2 traces (motor model, km = 2)");
    let p4 = [
        Panel { label: "input (spring) force F_in", unit: "N", value: |s| s.f_in },
        Panel { label: "output force F_out", unit: "N", value: |s| s.f_out },
        Panel { label: "actuator velocity", unit: "m/s", value: |s| s.v_u },
        Panel { label: "end-effector velocity", unit: "m/s", value: |s| s.v_body },
    ];
    let title = "Fig. 4: Simulation 2, linear motor (km = 2 N·s/m, m2 = 10 g)";
    trace_figure(out, "fig4", title, paper::simulation2, &p4)?;

    st.stage(&format!("Fig. 5 sweep: {} ({} designs)", spec_path.display(), spec.grid().len()));
    let results = out.join("fig5.parquet");
    let opts = RunOptions { force: true, ..RunOptions::default() };
    csea_sweep::run(&spec, &results, &opts, &engine(), &csea_sweep::NoProgress)?;

    st.stage("Fig. 5 fits and crossover");
    let fit = report(&results, PolyModel::parse("poly23")?, YVar::M2)?;
    write_atomic(&out.join("fit.json"), serde_json::to_string_pretty(&fit)?.as_bytes())?;
    let (nums, strs) = table::read_columns(&results, &["km", "m2", "v_max"], &["transmission"])?;
    let grid = grid_from_rows(&strs[0], &nums[0], &nums[1], &nums[2]).map_err(InputError)?;
    csea_figures::fig5(&out.join("fig5"), &Fig5Maps { grid: &grid, analysis: &fit.primary })?;

    st.stage("Convergence: Euler against the adaptive integrator");
    let conv = convergence_section(out, &spec)?;

    st.stage(&format!(
        "Beyond the paper: the best CVT for {} motors ({})",
        optimize_spec.grid().len(),
        optimize_path.display()
    ));
    let best = best_cvt_section(out, &optimize_spec, optimize_path)?;

    st.stage("REPORT.md");
    let e = engine();
    let mut r = String::new();
    writeln!(r, "# Sun & Zhou (TAROS 2024), reproduced by csea\n")?;
    writeln!(
        r,
        "Made by `csea reproduce --out {}` (csea {}, git {}), from the model of MODEL.md with the paper's \
         semi-implicit Euler step dt = 1e-4 s. Every number below was computed in that run.\n",
        out.display(),
        e.version,
        e.git_commit.as_deref().unwrap_or("unknown")
    )?;
    writeln!(r, "## Table I, Simulation 2 and the Sec. IV-A claims\n")?;
    writeln!(r, "\"agrees\": within one unit in the paper's last printed place.\n")?;
    r.push_str(&comparison_table(&rows)?);
    writeln!(r, "\n## Fig. 2: the kinematic CVT\n\n![Fig. 2](fig2.png)\n")?;
    writeln!(r, "## Fig. 3: Simulation 1\n\n![Fig. 3](fig3.png)\n")?;
    writeln!(r, "## Fig. 4: Simulation 2\n\n![Fig. 4](fig4.png)\n")?;
    writeln!(r, "## Fig. 5: where C-SEA beats SEA\n")?;
    writeln!(
        r,
        "Sweep `{}` ({} designs, spec sha256 `{}`).\n",
        spec_path.display(),
        spec.grid().len(),
        spec.sha256
    )?;
    r.push_str(&fit_tables(&fit)?);
    writeln!(r, "\n![Fig. 5](fig5.png)\n")?;
    r.push_str(&conv);
    r.push_str(&best);
    writeln!(r, "## Files\n")?;
    for f in FILES {
        writeln!(r, "- `{f}`")?;
    }
    write_atomic(&out.join("REPORT.md"), r.as_bytes())?;
    eprintln!(
        "done in {:.1} s: {}",
        st.start.elapsed().as_secs_f64(),
        out.join("REPORT.md").display()
    );
    Ok(())
}

/// Every file `reproduce` writes.
pub const FILES: &[&str] = &[
    "REPORT.md",
    "table1.json",
    "fig2.png",
    "fig2.svg",
    "fig2_kinematic_r9.9.parquet",
    "fig2_kinematic_rcrit.parquet",
    "fig3.png",
    "fig3.svg",
    "fig3_trace_cvt.parquet",
    "fig3_trace_sea.parquet",
    "fig4.png",
    "fig4.svg",
    "fig4_trace_cvt.parquet",
    "fig4_trace_sea.parquet",
    "fig5.parquet",
    "fit.json",
    "fig5.png",
    "fig5.svg",
    "fig5_euler_error.parquet",
    "fig5_euler_error.png",
    "fig5_euler_error.svg",
    "optimum.parquet",
    "optimum_equal_stroke.parquet",
    "optimum_maps.png",
    "optimum_maps.svg",
    "pareto_sim2.csv",
    "pareto_sim2.png",
    "pareto_sim2.svg",
];

/// Euler at several dt against the adaptive integrator for the paper's four strokes, and the
/// Euler error of every Fig. 5 design at the paper's dt: the REPORT.md section, and its figure.
fn convergence_section(out: &Path, spec: &Spec) -> Result<String> {
    use csea_dynamics::{Integrator, ParamName, ParamValue, Tolerances, convergence};
    let mut s = String::new();
    writeln!(s, "## Converged answers: the paper's Euler step against an adaptive integrator\n")?;
    let tol = Tolerances::default();
    writeln!(
        s,
        "Reference: Dormand–Prince 5(4), rtol {:e}, atol {:e}, every switch of the hybrid model located \
         as an event (`csea converge`).\n",
        tol.rtol, tol.atol
    )?;
    writeln!(
        s,
        "| case | integrator | dt [s] | v_max [m/s] | t_liftoff [s] | peak F_out [N] | v_max error [m/s] | RHS evaluations |"
    )?;
    writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|")?;
    let cases = [
        ("Sim. 1 C-SEA", paper::simulation1(Transmission::Cvt)),
        ("Sim. 1 SEA", paper::simulation1(Transmission::Sea)),
        ("Sim. 2 C-SEA", paper::simulation2(Transmission::Cvt)),
        ("Sim. 2 SEA", paper::simulation2(Transmission::Sea)),
    ];
    let f = |x: Option<f64>, d: usize| x.map_or("-".to_string(), |x| format!("{x:.d$}"));
    for (name, p) in cases {
        for row in convergence(&p.validate()?, &[1e-4, 1e-5, 1e-6], tol)? {
            writeln!(
                s,
                "| {name} | {} | {} | {} | {} | {} | {} | {} |",
                row.integrator,
                row.dt.map_or("-".into(), |d| format!("{d:e}")),
                f(row.v_max, 6),
                f(row.t_liftoff, 6),
                f(row.peak_output_force, 4),
                row.v_max_error.map_or("-".into(), |e| format!("{e:+.2e}")),
                row.rhs_evals
            )?;
        }
    }
    writeln!(
        s,
        "\nThe adaptive peak F_out is a located maximum (an event at dF_out/dt = 0) or its value at \
         lift-off, whichever is larger.\n"
    )?;

    // Every Fig. 5 design, both ways.
    let euler = csea_sweep::run::compute_all(spec, None)?;
    let adaptive_spec =
        spec.with_base(&[(ParamName::Integrator, ParamValue::Integrator(Integrator::Adaptive))])?;
    let adaptive = csea_sweep::run::compute_all(&adaptive_spec, None)?;
    let g = spec.grid();
    let (mut t, mut k, mut m, mut ve, mut va) = (vec![], vec![], vec![], vec![], vec![]);
    for (id, (e, a)) in euler.iter().zip(&adaptive).enumerate() {
        let p = g.params(id as u64);
        t.push(p.transmission.name().to_string());
        k.push(Some(p.km));
        m.push(Some(p.m2));
        ve.push(e.outcome.lift_off.map(|l| l.v_max));
        va.push(a.outcome.lift_off.map(|l| l.v_max));
    }
    let ge = grid_from_rows(&t, &k, &m, &ve).map_err(InputError)?;
    let ga = grid_from_rows(&t, &k, &m, &va).map_err(InputError)?;
    let err = |e: &[Option<f64>], a: &[Option<f64>]| -> Vec<Option<f64>> {
        e.iter().zip(a).map(|(e, a)| e.zip(*a).map(|(e, a)| e - a)).collect()
    };
    let (ec, es) = (err(&ge.cvt, &ga.cvt), err(&ge.sea, &ga.sea));
    let max_abs = |v: &[Option<f64>]| v.iter().flatten().fold(0.0f64, |a, e| a.max(e.abs()));
    let status_changes = ge
        .cvt
        .iter()
        .zip(&ga.cvt)
        .chain(ge.sea.iter().zip(&ga.sea))
        .filter(|(e, a)| e.is_some() != a.is_some())
        .count();
    let mut side_changes = Vec::new();
    for idx in 0..ge.cvt.len() {
        if let (Some(ec_), Some(es_), Some(ac), Some(as_)) =
            (ge.cvt[idx], ge.sea[idx], ga.cvt[idx], ga.sea[idx])
        {
            if (ec_ > es_) != (ac > as_) {
                let (i, j) = (idx % ge.km.len(), idx / ge.km.len());
                side_changes.push(format!(
                    "(km {:.3}, m2 {:.4} kg: Δ {:+.2e} → {:+.2e} m/s)",
                    ge.km[i],
                    ge.m2[j],
                    ec_ - es_,
                    ac - as_
                ));
            }
        }
    }
    let nan = |v: &[Option<f64>]| v.iter().map(|x| x.unwrap_or(f64::NAN)).collect::<Vec<f64>>();
    let nx = ge.km.len();
    let cols = [
        ("km", (0..ge.cvt.len()).map(|i| ge.km[i % nx]).collect::<Vec<f64>>()),
        ("m2", (0..ge.cvt.len()).map(|i| ge.m2[i / nx]).collect()),
        ("v_max_cvt_euler", nan(&ge.cvt)),
        ("v_max_cvt_adaptive", nan(&ga.cvt)),
        ("v_max_sea_euler", nan(&ge.sea)),
        ("v_max_sea_adaptive", nan(&ga.sea)),
    ];
    table::write_f64_columns(&out.join("fig5_euler_error.parquet"), &cols)?;
    csea_figures::error_map(
        &out.join("fig5_euler_error"),
        &csea_figures::ErrorMap { km: &ge.km, m2: &ge.m2, cvt: &ec, sea: &es, dt: g.base().dt },
    )?;
    writeln!(s, "### Every Fig. 5 design at the paper's dt = {:e} s\n", g.base().dt)?;
    writeln!(
        s,
        "Largest |Euler − adaptive| in v_max: C-SEA {:.2e} m/s, SEA {:.2e} m/s. Designs whose lift-off \
         status differs between the integrators: {status_changes}. Designs that change side of the \
         crossover because of the step size: {}{}.\n",
        max_abs(&ec),
        max_abs(&es),
        side_changes.len(),
        if side_changes.is_empty() {
            String::new()
        } else {
            format!(": {}", side_changes.join(", "))
        }
    )?;
    writeln!(s, "![Euler error map](fig5_euler_error.png)\n")?;
    Ok(s)
}

/// The best CVT (largest v_max) for every motor of `spec`, the Pareto front of Simulation 2's
/// motor, and their REPORT.md section.
fn best_cvt_section(out: &Path, spec: &Spec, spec_path: &Path) -> Result<String> {
    use csea_dynamics::Integrator;
    use csea_optimize::{Objective, PAPER_G0, PAPER_R, Problem, SearchBox};

    use super::optimize::{cvt_grid, optimum_map, write_map, write_pareto};
    let mut s = String::new();
    writeln!(s, "## Beyond the paper: the best CVT for every motor\n")?;
    let search = SearchBox::default();
    let template = |base: Params| Problem {
        base: Params { transmission: Transmission::Cvt, integrator: Integrator::Adaptive, ..base },
        objective: Objective::MaxV,
        search,
        equal_stroke: false,
    };
    writeln!(
        s,
        "The paper fixes G0 = {PAPER_G0}, R = {PAPER_R}. Here (G0, R) is chosen per motor to maximise \
         v_max (`csea optimize`): G0 in [{}, {}], R from {} up to {} of g0²/(2·stroke), where the gear \
         ratio would reach zero at the end of the stroke; a 7 × 7 scan, then argmin's Nelder–Mead from \
         the three best scan points and from the paper's CVT; strokes by the adaptive integrator \
         (rtol {:e}), whose v_max is smooth in (G0, R).\n",
        search.g0.0,
        search.g0.1,
        search.r_min,
        search.r_limit_fraction,
        Params::default().rtol
    )?;

    // Simulation 2's motor: the optimum, the equal-stroke optimum, the Pareto front.
    let sim2 = template(paper::simulation2(Transmission::Cvt));
    let opt = csea_optimize::optimize(&sim2)?;
    let eq = csea_optimize::optimize(&Problem { equal_stroke: true, ..sim2 })?;
    let at =
        |p: Params| p.validate().ok().and_then(|d| csea_dynamics::integrate(&d).outcome.lift_off);
    let paper_l = at(Params { g0: PAPER_G0, r: PAPER_R, ..sim2.base });
    let sea_l = at(Params { transmission: Transmission::Sea, ..sim2.base });
    writeln!(s, "### Simulation 2's motor (km = 2 N·s/m, m2 = 10 g)\n")?;
    writeln!(s, "| CVT | G0 | R [1/m] | v_max [m/s] | height [m] | peak F_out [N] |")?;
    writeln!(s, "|---|---:|---:|---:|---:|---:|")?;
    let g = sim2.base.gravity;
    let row = |s: &mut String, name: &str, g0: String, r: String, v: f64, f: f64| {
        writeln!(s, "| {name} | {g0} | {r} | {v:.4} | {:.4} | {f:.4} |", v * v / (2.0 * g))
    };
    if let Some(l) = paper_l {
        row(
            &mut s,
            "paper's",
            format!("{PAPER_G0}"),
            format!("{PAPER_R}"),
            l.v_max,
            l.peak_output_force,
        )?;
    }
    for (name, o) in [("best (max v_max)", &opt), ("best with equal input/output stroke", &eq)] {
        let (g0, r) = (format!("{:.4}", o.g0), format!("{:.4}", o.r));
        row(&mut s, name, g0, r, o.v_max, o.peak_output_force)?;
    }
    if let Some(l) = sea_l {
        row(&mut s, "none (SEA)", "-".into(), "-".into(), l.v_max, l.peak_output_force)?;
    }
    let limit = search.r_limit_fraction * opt.g0 * opt.g0 / (2.0 * sim2.base.stroke);
    if eq.r_at_bound {
        writeln!(
            s,
            "\nWith equal input and output stroke (R = 2·(G0 − 1)/stroke) the best CVT is where that \
             curve meets the gear-ratio bound (G0 = {:.4}; at G0 = 2 the curve reaches R_crit = 10, \
             where the ratio would be zero at the end of the stroke).",
            eq.g0
        )?;
    }
    writeln!(
        s,
        "\nThe best CVT sits {} (R = {:.4} against the bound {:.4} 1/m there); it converged in {} \
         Nelder–Mead iterations ({} strokes in all).{}\n",
        if opt.r_at_bound { "on the gear-ratio limit" } else { "inside the box" },
        opt.r,
        limit,
        opt.iterations,
        opt.evaluations,
        paper_l.map_or(String::new(), |l| format!(
            " It raises v_max by {:+.4} m/s over the paper's CVT, at {:+.1} % peak output force.",
            opt.v_max - l.v_max,
            100.0 * (opt.peak_output_force / l.peak_output_force - 1.0)
        ))
    )?;
    let extra: Vec<f64> = paper_l.map(|l| l.v_max).into_iter().collect();
    let front = csea_optimize::pareto(&sim2, 10, &extra)?;
    let pair = |l: Option<csea_dynamics::LiftOff>| l.map(|l| (l.v_max, l.peak_output_force));
    write_pareto(&out.join("pareto_sim2"), &sim2, &front, pair(paper_l), pair(sea_l))?;
    writeln!(
        s,
        "Pareto front (`csea optimize --km 2 --pareto 10`): the least peak output force for each \
         required v_max, one CVT per point (`pareto_sim2.csv`).\n"
    )?;
    writeln!(s, "| required v_max [m/s] | G0 | R [1/m] | v_max [m/s] | peak F_out [N] |")?;
    writeln!(s, "|---:|---:|---:|---:|---:|")?;
    for p in &front {
        let o = &p.optimum;
        writeln!(
            s,
            "| {:.4} | {:.4} | {:.4} | {:.4} | {:.4} |",
            p.min_v, o.g0, o.r, o.v_max, o.peak_output_force
        )?;
    }
    if let Some(l) = paper_l
        && let Some(p) = front.iter().find(|p| (p.min_v - l.v_max).abs() < 1e-12)
    {
        writeln!(
            s,
            "\nAt the paper's v_max ({:.4} m/s) the least peak force is {:.4} N (G0 = {:.4}, R = {:.4}), \
             against {:.4} N for the paper's CVT.",
            l.v_max, p.optimum.peak_output_force, p.optimum.g0, p.optimum.r, l.peak_output_force
        )?;
    }
    writeln!(s, "\n![Pareto front](pareto_sim2.png)\n")?;

    // Every motor of the grid.
    let grid = cvt_grid(spec);
    let template_all = template(*grid.base());
    let rows = optimum_map(&grid, &template_all);
    write_map(&out.join("optimum.parquet"), spec, &grid, &template_all, &rows)?;
    let ok: Vec<_> = rows.iter().filter_map(|r| r.optimum.as_ref().ok().map(|o| (r, o))).collect();
    let failed = rows.len() - ok.len();
    let converged = ok.iter().filter(|(_, o)| o.converged).count();
    let at_limit = ok.iter().filter(|(_, o)| o.r_at_bound).count();
    let g0_edge = ok.iter().filter(|(_, o)| o.g0_at_bound).count();
    let gains_paper: Vec<f64> =
        ok.iter().filter_map(|(r, o)| r.v_paper.map(|v| o.v_max - v)).collect();
    let gains_sea: Vec<(f64, &super::optimize::MapRow)> =
        ok.iter().filter_map(|(r, o)| r.v_sea.map(|v| (o.v_max - v, *r))).collect();
    let worse_than_paper = gains_paper.iter().filter(|&&d| d < 0.0).count();
    let sea_wins: Vec<&(f64, &super::optimize::MapRow)> =
        gains_sea.iter().filter(|(d, _)| *d < 0.0).collect();
    let stats = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            return "-".to_string();
        }
        format!("min {:+.4}, median {:+.4}, max {:+.4} m/s", v[0], v[v.len() / 2], v[v.len() - 1])
    };
    writeln!(s, "### Every motor of `{}` ({} designs)\n", spec_path.display(), rows.len())?;
    writeln!(
        s,
        "Optimised: {} ({converged} converged; {failed} without an optimum). The optimum lies on the \
         gear-ratio limit at {at_limit} motors and at a bound of G0 at {g0_edge}.\n",
        ok.len()
    )?;
    writeln!(
        s,
        "- Gain in v_max over the paper's CVT (where both lift off): {}; worse than the paper's at \
         {worse_than_paper} motors.",
        stats(&gains_paper)
    )?;
    let gs: Vec<f64> = gains_sea.iter().map(|(d, _)| *d).collect();
    writeln!(s, "- Gain in v_max over the SEA: {}.", stats(&gs))?;
    let beyond = ok
        .iter()
        .filter(|(r, o)| {
            csea_optimize::input_travel(o.g0, o.r, r.params.stroke) > r.params.stroke * (1.0 + 1e-9)
        })
        .count();
    writeln!(
        s,
        "- At {beyond} of them the best CVT needs a gearbox input travel x_in at lift-off beyond the \
         actuator's stroke x_max (G0 + Gr at the end of the stroke below 2): the spring then ends \
         the stroke stretched past the actuator's end stop and the body completes it on momentum. \
         The model allows this; a designer who does not adds `--constraint equal-stroke` \
         (x_in = x_out = x_max at the end, as the paper assumes), below."
    )?;
    // The same map with the paper's equal input and output stroke.
    let template_eq = Problem { equal_stroke: true, ..template_all };
    let rows_eq = optimum_map(&grid, &template_eq);
    write_map(&out.join("optimum_equal_stroke.parquet"), spec, &grid, &template_eq, &rows_eq)?;
    let ok_eq: Vec<_> =
        rows_eq.iter().filter_map(|r| r.optimum.as_ref().ok().map(|o| (r, o))).collect();
    let gp_eq: Vec<f64> =
        ok_eq.iter().filter_map(|(r, o)| r.v_paper.map(|v| o.v_max - v)).collect();
    let gs_eq: Vec<f64> = ok_eq.iter().filter_map(|(r, o)| r.v_sea.map(|v| o.v_max - v)).collect();
    writeln!(
        s,
        "- With equal input and output stroke (`optimum_equal_stroke.parquet`, {} of {} optimised): \
         gain over the paper's CVT {} (the paper's R = 9.9 is just off that curve, which has R = 10 \
         at G0 = 2); over the SEA {} (G0 = 1, R = 0 on the curve is the SEA itself, so this best \
         CVT is never worse than the SEA); the SEA beats it at {} motors.",
        ok_eq.len(),
        rows_eq.len(),
        stats(&gp_eq),
        stats(&gs_eq),
        gs_eq.iter().filter(|&&d| d < 0.0).count()
    )?;
    if sea_wins.is_empty() {
        writeln!(s, "- The SEA beats the best CVT at none of the {} motors.\n", gains_sea.len())?;
    } else {
        let list: Vec<String> = sea_wins
            .iter()
            .take(10)
            .map(|(d, r)| {
                format!("(km {:.3}, m2 {:.4} kg: {:+.2e} m/s)", r.params.km, r.params.m2, d)
            })
            .collect();
        writeln!(
            s,
            "- The SEA still beats the best CVT at {} motors: {}{}.\n",
            sea_wins.len(),
            list.join(", "),
            if sea_wins.len() > 10 { ", …" } else { "" }
        )?;
    }
    // The maps (cells in the order of the grid: km fastest when it is the last axis).
    let km_axis: Vec<f64> = axis_values(&grid, csea_dynamics::ParamName::Km);
    let m2_axis: Vec<f64> = axis_values(&grid, csea_dynamics::ParamName::M2);
    if km_axis.len() * m2_axis.len() == rows.len() {
        let cell = |f: &dyn Fn(&super::optimize::MapRow) -> Option<f64>| -> Vec<Option<f64>> {
            let mut v = vec![None; rows.len()];
            for r in &rows {
                let i = km_axis.iter().position(|&k| k == r.params.km);
                let j = m2_axis.iter().position(|&m| m == r.params.m2);
                if let (Some(i), Some(j)) = (i, j) {
                    v[j * km_axis.len() + i] = f(r);
                }
            }
            v
        };
        let g0 = cell(&|r| r.optimum.as_ref().ok().map(|o| o.g0));
        let rr = cell(&|r| r.optimum.as_ref().ok().map(|o| o.r));
        let gp = cell(&|r| r.optimum.as_ref().ok().zip(r.v_paper).map(|(o, v)| o.v_max - v));
        let gsea = cell(&|r| r.optimum.as_ref().ok().zip(r.v_sea).map(|(o, v)| o.v_max - v));
        csea_figures::optimum_maps(
            &out.join("optimum_maps"),
            &csea_figures::OptimumMaps {
                km: &km_axis,
                m2: &m2_axis,
                g0: &g0,
                r: &rr,
                gain_over_paper: &gp,
                gain_over_sea: &gsea,
            },
        )?;
        writeln!(s, "![Best CVT maps](optimum_maps.png)\n")?;
    }
    Ok(s)
}

/// The numeric values of one axis of `grid` (empty if it is not an axis).
fn axis_values(grid: &csea_sweep::Grid, name: csea_dynamics::ParamName) -> Vec<f64> {
    grid.axes()
        .iter()
        .find(|a| a.name == name)
        .map(|a| {
            a.values
                .iter()
                .filter_map(|v| match v {
                    csea_dynamics::ParamValue::Number(x) => Some(*x),
                    _ => None,
                })
                .collect()
        })
        .unwrap_or_default()
}
