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
const STAGES: usize = 8;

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

pub fn reproduce(out: &Path, spec_path: &Path) -> Result<()> {
    let mut st = Stages { start: Instant::now(), n: 0 };
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let spec = Spec::read(spec_path).map_err(|e| {
        InputError(format!("{e} (run from the repository root, or pass --spec sweeps/fig5.toml)"))
    })?;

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
        "\nThe adaptive peak F_out is the largest at its step ends and events, not a located maximum.\n"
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
