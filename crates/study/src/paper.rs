//! The paper reproduced: every stage of `csea reproduce` as a function returning typed results and
//! its files as [`Artefact`]s, and REPORT.md rendered from the computed values.

use csea_dynamics::paper;

use crate::table1::{Comparison, table1_comparison};
use csea_dynamics::{
    Design, Integrator, KinematicPoint, Outcome, ParamName, ParamValue, Params, Sample, Tolerances,
    Transmission, convergence, kinematic_profile, simulate_traced,
};
use csea_figures::{Fig5Maps, Panel, TracePair};
use csea_fit::PolyModel;
use csea_fit::crossover::YVar;
use csea_grid::Spec;
use csea_results::table::{self, ColumnData};

use crate::analysis::{Exact, Request};
use crate::error::Error;
use crate::fig5::{Fig5Plane, FitInput, FitReport, fit_report};
use crate::table::{comparison_table, convergence_table};
use crate::{Artefact, optimum};

/// Number of stages of [`reproduce`].
pub const STAGES: usize = 11;

pub use crate::inputs::Inputs;

/// The whole study: REPORT.md and every other file.
pub struct Study {
    pub report: String,
    pub artefacts: Vec<Artefact>,
}

impl Study {
    /// The relative paths of the artefacts, REPORT.md first.
    pub fn files(&self) -> Vec<&str> {
        std::iter::once("REPORT.md").chain(self.artefacts.iter().map(|a| a.path.as_str())).collect()
    }
}

/// Checks that the best-CVT grid has exactly the axes m2 and km (and optionally transmission).
fn check_optimize_grid(spec: &Spec, file: &str) -> Result<csea_grid::Grid, Error> {
    let grid = optimum::cvt_grid(spec, file)?;
    let names: Vec<ParamName> = grid.axes().iter().map(|a| a.name).collect();
    if names.len() != 2 || !names.contains(&ParamName::M2) || !names.contains(&ParamName::Km) {
        let axes: Vec<&str> = names.iter().map(|n| n.as_str()).collect();
        return Err(Error::input(
            format!("{file}: axes {axes:?}"),
            "the best-CVT grid needs exactly the axes m2 and km (besides an optional \
             transmission axis)",
        ));
    }
    Ok(grid)
}

/// Both strokes of a simulation as traces.
pub fn traces(sim: fn(Transmission) -> Params) -> Result<TracePair, Error> {
    let run = |t| -> Result<(Vec<Sample>, Option<f64>), Error> {
        let (o, s) = simulate_traced(&sim(t).validate()?);
        Ok((s, o.lift_off.map(|l| l.t_liftoff)))
    };
    let (cvt, t_liftoff_cvt) = run(Transmission::Cvt)?;
    let (sea, t_liftoff_sea) = run(Transmission::Sea)?;
    Ok(TracePair { cvt, sea, t_liftoff_cvt, t_liftoff_sea })
}

/// A trace as a parquet table (columns [`Sample::COLUMNS`]).
pub fn trace_bytes(samples: &[Sample]) -> Result<Vec<u8>, Error> {
    Ok(table::rows_bytes(samples, Sample::COLUMNS, "a trace")?)
}

/// One stroke with every state recorded (`csea trace`): each Euler step's state, or with the
/// adaptive integrator the start, each accepted step's end and each located event.
pub fn traced(design: &Design) -> Result<(Outcome, Vec<Sample>), Error> {
    let p = design.params();
    if p.integrator == Integrator::Adaptive {
        let tol = Tolerances { rtol: p.rtol, atol: p.atol };
        let (out, trace) = csea_dynamics::simulate_adaptive_traced(design, tol);
        return Ok((out.outcome, trace));
    }
    Ok(simulate_traced(design))
}

/// A kinematic profile as a parquet table (columns [`KinematicPoint::COLUMNS`]).
pub fn kinematic_bytes(points: &[KinematicPoint]) -> Result<Vec<u8>, Error> {
    Ok(table::rows_bytes(points, KinematicPoint::COLUMNS, "a kinematic profile")?)
}

/// Figs. 3 and 4: both strokes' traces (`STEM_trace_{cvt,sea}.parquet`) and the figure.
fn trace_figure(
    stem: &str,
    title: &str,
    sim: fn(Transmission) -> Params,
    panels: &[Panel; 4],
) -> Result<Vec<Artefact>, Error> {
    let pair = traces(sim)?;
    let mut files = vec![
        Artefact::new(format!("{stem}_trace_cvt.parquet"), trace_bytes(&pair.cvt)?),
        Artefact::new(format!("{stem}_trace_sea.parquet"), trace_bytes(&pair.sea)?),
    ];
    files.extend(Artefact::figure(stem, csea_figures::traces(title, &pair, panels)?));
    Ok(files)
}

/// Fig. 2: the kinematic profile at the paper's R and at R_crit.
fn fig2() -> Result<Vec<Artefact>, Error> {
    let used = Params::default();
    let crit = Params { r: used.r_critical().min(used.g0 / used.stroke), ..used };
    let p_used = kinematic_profile(&used, paper::FIG2_POINTS)?;
    let p_crit = kinematic_profile(&crit, paper::FIG2_POINTS)?;
    let labels = (format!("R = {}", used.r), format!("R = R_crit = {:.4}", crit.r));
    let mut files = vec![
        Artefact::new("fig2_kinematic_r9.9.parquet", kinematic_bytes(&p_used)?),
        Artefact::new("fig2_kinematic_rcrit.parquet", kinematic_bytes(&p_crit)?),
    ];
    let figure = csea_figures::fig2(&p_used, &p_crit, (&labels.0, &labels.1))?;
    files.extend(Artefact::figure("fig2", figure));
    Ok(files)
}

/// Runs every stage and renders the report.
pub fn reproduce(inp: &Inputs) -> Result<Study, Error> {
    let stage = |n: usize, what: &str| (inp.stage)(n, what);
    let opt_grid = check_optimize_grid(&inp.optimize_spec, &inp.optimize_label)?;
    let mut files = Vec::new();

    stage(1, "Table I and Simulation 2");
    let rows = table1_comparison(1e-4)?;
    files.push(Artefact::new("table1.json", serde_json::to_string_pretty(&rows)?));

    stage(2, "Fig. 2: kinematic CVT profile");
    files.extend(fig2()?);

    stage(3, "Fig. 3: Simulation 1 traces (ideal actuator)");
    let p3 = [
        Panel { label: "output force F_out", unit: "N", value: |s| s.f_out },
        Panel { label: "body acceleration", unit: "m/s²", value: |s| s.a_body },
        Panel { label: "body velocity", unit: "m/s", value: |s| s.v_body },
        Panel { label: "actuator velocity", unit: "m/s", value: |s| s.v_u },
    ];
    let title = "Fig. 3: Simulation 1, ideal actuator (km = 0, m2 = 10 g)";
    files.extend(trace_figure("fig3", title, paper::simulation1, &p3)?);

    stage(4, "Fig. 4: Simulation 2 traces (motor model, km = 2)");
    let p4 = [
        Panel { label: "input (spring) force F_in", unit: "N", value: |s| s.f_in },
        Panel { label: "output force F_out", unit: "N", value: |s| s.f_out },
        Panel { label: "actuator velocity", unit: "m/s", value: |s| s.v_u },
        Panel { label: "end-effector velocity", unit: "m/s", value: |s| s.v_body },
    ];
    let title = "Fig. 4: Simulation 2, linear motor (km = 2 N·s/m, m2 = 10 g)";
    files.extend(trace_figure("fig4", title, paper::simulation2, &p4)?);

    let spec = &inp.spec;
    stage(5, &format!("Fig. 5 sweep: {} ({} designs)", inp.spec_label, spec.grid().len()));
    let euler = csea_sweep::execute::compute_all(spec, None)?;
    files.push(Artefact::new(
        "fig5.parquet",
        csea_sweep::run::results_bytes(spec, &inp.engine, &euler)?,
    ));

    stage(6, "Fig. 5 fits and crossover");
    let results = format!("{}/fig5.parquet", inp.out_label.trim_end_matches('/'));
    let cube = csea_cube::Cube::from_outcomes(spec, &euler, &["v_max", "v_liftoff"])?;
    let input = FitInput { results, plane: Fig5Plane::of(&cube, "v_max")?, spec: spec.clone() };
    let plane = input.plane.plane();
    let fit = fit_report(
        FitInput { plane: Fig5Plane::of(&cube, "v_max")?, ..input },
        PolyModel::parse("poly23")?,
        YVar::M2,
    )?;
    files.push(Artefact::new("fit.json", serde_json::to_string_pretty(&fit)?));
    let fig5 = csea_figures::fig5(&Fig5Maps { grid: &plane, analysis: &fit.primary })?;
    let exact_req = Request { exact: true, ..Request::fig5(PolyModel::parse("poly23")?, YVar::M2) };
    let exact =
        crate::analysis::report(&cube, &exact_req)?.slices.remove(0).exact.expect("asked for");
    files.extend(Artefact::figure("fig5", fig5));
    let ids = cube.not_lifted();
    let horizon = csea_sweep::horizon::horizon_check(spec.grid(), &ids);
    let horizon_note = format!(
        "Fig. 5 keeps the {} s horizon: it reproduces the paper's statement that strokes fail for \
         km > 5, and that boundary is the horizon's, not the model's. {}\n\n",
        spec.grid().base().horizon,
        crate::families::horizon_sentence(&horizon)
    );
    let by_liftoff = liftoff_paragraph(&cube, &fit)?;
    let contact = contact_paragraph(spec, &euler)?;

    stage(7, "Convergence: Euler against the adaptive integrator");
    let (conv, conv_files) = convergence_section(spec, &euler)?;
    files.extend(conv_files);

    let what = format!(
        "Beyond the paper: the best CVT for {} motors ({})",
        inp.optimize_spec.grid().len(),
        inp.optimize_label
    );
    stage(8, &what);
    let (best, best_files, lines) = crate::best_cvt::section(inp, &opt_grid)?;
    files.extend(best_files);

    stage(9, &format!("Beyond the paper: the best CVT shape for {} motors", lines.len()));
    let (shapes, shape_files) = crate::best_shape::section(inp, &opt_grid, &lines)?;
    files.extend(shape_files);

    stage(10, "Beyond the paper: how the crossover moves");
    let (moves, moves_files) = crate::families::section(&inp.families)?;
    files.extend(moves_files);

    stage(11, "REPORT.md");
    let best = best + &shapes + &moves;
    // The Fig. 5 section ends with the take-off velocity's and the contact rule's paragraphs.
    let after_fig5 = format!("{horizon_note}{by_liftoff}{contact}{conv}");
    let report = render(inp, &rows, &fit, &exact, &after_fig5, &best, &files);
    Ok(Study { report, artefacts: files })
}

/// REPORT.md from the computed sections.
fn render(
    inp: &Inputs,
    rows: &[Comparison],
    fit: &FitReport,
    exact: &Exact,
    conv: &str,
    best: &str,
    files: &[Artefact],
) -> String {
    let e = &inp.engine;
    let mut r = format!(
        "# Sun & Zhou (TAROS 2024), reproduced by csea\n\nMade by `csea reproduce --out {}` (csea \
         {}, git {}), from the model of docs/model.md with the paper's semi-implicit Euler step dt = \
         1e-4 s. Every number below was computed in that run.\n\n",
        inp.out_label,
        e.version,
        e.git_commit.as_deref().unwrap_or("unknown")
    );
    r.push_str("## Table I, Simulation 2 and the Sec. IV-A claims\n\n");
    r.push_str(
        "\"agrees\": within one unit in the paper's last printed place. The paper printed v_max, \
         the largest body velocity up to lift-off, which is what its numbers reproduce; its text \
         (Sec. II) defines the velocity *at* lift-off, v_liftoff, which \"directly determines the \
         height the jump can reach\". Both are listed; for the SEA they differ, because its body \
         slows down before it leaves the ground.\n\n",
    );
    r.push_str(&comparison_table(rows).markdown());
    r.push_str("\n## Fig. 2: the kinematic CVT\n\n![Fig. 2](fig2.png)\n\n");
    r.push_str("## Fig. 3: Simulation 1\n\n![Fig. 3](fig3.png)\n\n");
    r.push_str("## Fig. 4: Simulation 2\n\n![Fig. 4](fig4.png)\n\n");
    r.push_str("## Fig. 5: where C-SEA beats SEA\n\n");
    r.push_str(&format!(
        "Sweep `{}` ({} designs, spec sha256 `{}`).\n\n",
        inp.spec_label,
        inp.spec.grid().len(),
        inp.spec.sha256
    ));
    r.push_str(&crate::fig5::markdown(fit));
    r.push_str(&exact_paragraph(exact));
    r.push_str("\n![Fig. 5](fig5.png)\n\n");
    r.push_str(conv);
    r.push_str(best);
    r.push_str("## Files\n\n- `REPORT.md`\n");
    for f in files {
        r.push_str(&format!("- `{}`\n", f.path));
    }
    r
}

/// Fig. 5 judged by the take-off velocity v_liftoff (the paper's definition) beside its printed
/// v_max: who wins where, both crossovers, and the designs that change side.
fn liftoff_paragraph(cube: &csea_cube::Cube, by_v_max: &FitReport) -> Result<String, Error> {
    let plane = Fig5Plane::of(cube, "v_liftoff")?;
    let v = Fig5Plane::of(cube, "v_max")?;
    let analysis =
        csea_fit::crossover::analyse(&plane.plane(), PolyModel::parse("poly23")?, YVar::M2, true)?;
    let (mut both, mut changed, mut wins) = (0usize, 0usize, 0usize);
    let lifted = |a: &ndarray::ArrayView2<f64>| a.iter().filter(|x| !x.is_nan()).count();
    let equal = |a: &ndarray::ArrayView2<f64>, b: &ndarray::ArrayView2<f64>| {
        a.iter().zip(b).filter(|(x, y)| !x.is_nan() && x == y).count()
    };
    let (cvt_lifted, cvt_equal) = (lifted(&plane.cvt), equal(&plane.cvt, &v.cvt));
    let (sea_lifted, sea_equal) = (lifted(&plane.sea), equal(&plane.sea, &v.sea));
    for ((j, i), &c) in plane.cvt.indexed_iter() {
        let (s, vc, vs) = (plane.sea[[j, i]], v.cvt[[j, i]], v.sea[[j, i]]);
        if [c, s, vc, vs].iter().any(|x| x.is_nan()) {
            continue;
        }
        both += 1;
        wins += usize::from(c > s);
        changed += usize::from((c > s) != (vc > vs));
    }
    let line = |c: &csea_fit::crossover::Crossover| {
        c.summary
            .log10_m2
            .map_or("-".into(), |l| format!("log10 m2 = {:+.3} {:+.3}·km", l.intercept, l.slope))
    };
    let p = &by_v_max.primary;
    Ok(format!(
        "### Fig. 5 by the take-off velocity\n\nThe paper's Fig. 5 compares v_max. Judged by \
         v_liftoff, the velocity at lift-off that sets the jump's height, C-SEA wins on {:.1} % of \
         the {both} designs where both lift off (by v_max: {:.1} %); {changed} designs ({:.1} %) \
         change side. Crossover of the simulated grid: by v_liftoff {}, by v_max {}; of the poly23 \
         fits: by v_liftoff {}, by v_max {}. v_liftoff equals v_max at {cvt_equal} of the \
         {cvt_lifted} C-SEA strokes that lift off (the body still accelerates at lift-off) and at \
         {sea_equal} of the {sea_lifted} SEA strokes.\n\n",
        100.0 * wins as f64 / both.max(1) as f64,
        100.0 * p.from_grid.csea_wins_share,
        100.0 * changed as f64 / both.max(1) as f64,
        line(&analysis.from_grid),
        line(&p.from_grid),
        line(&analysis.from_fit),
        line(&p.from_fit),
    ))
}

/// Whether the contact rule changes any paper design: Table I's and Simulation 2's strokes and
/// every Fig. 5 design, `unilateral` (the default) against `bilateral`, compared bit for bit.
fn contact_paragraph(
    spec: &Spec,
    unilateral: &[csea_dynamics::Integrated],
) -> Result<String, Error> {
    use csea_dynamics::{Contact, simulate};
    let bilateral_spec =
        spec.with_base(&[(ParamName::Contact, ParamValue::Contact(Contact::Bilateral))])?;
    let bilateral = csea_sweep::execute::compute_all(&bilateral_spec, None)?;
    let fig5_same = unilateral.iter().zip(&bilateral).filter(|(a, b)| a == b).count();
    let mut paper_same = 0;
    let cases = [paper::simulation1, paper::simulation2];
    for sim in cases {
        for t in [Transmission::Cvt, Transmission::Sea] {
            let p = sim(t);
            let b = Params { contact: Contact::Bilateral, ..p };
            paper_same += usize::from(simulate(&p.validate()?) == simulate(&b.validate()?));
        }
    }
    Ok(format!(
        "### The contact rule on the paper's designs\n\nA foot can only push (`contact = \
         \"unilateral\"`, the default): a stroke also ends where the ground force F_out reaches \
         zero before the leg is fully extended. The rule of the reference specification \
         (`bilateral`) holds the foot down until x_b = x_max. On the paper's designs the two agree \
         bit for bit in every outcome: {paper_same} of the 4 strokes of Table I and Simulation 2, \
         and {fig5_same} of the {} designs of the Fig. 5 grid.\n\n",
        unilateral.len()
    ))
}

/// The exact crossover of Fig. 5 beside the grid's and the fit's.
fn exact_paragraph(e: &Exact) -> String {
    let line = |l: Option<csea_fit::Line>, d: usize| {
        l.map_or("-".into(), |l| format!("{:+.d$} {:+.d$}·km", l.intercept, l.slope, d = d))
    };
    let pts = vec![e.points.clone()];
    let cells =
        |d: Option<(f64, f64)>| d.map_or("-".into(), |(m, x)| format!("{m:.3} (largest {x:.3})"));
    format!(
        "\nThe exact crossover (`csea fit --exact`): on each of the {} grid edges where Δ changes \
         sign, Brent's method on Δ by the adaptive integrator: {} crossing points (largest |Δ| \
         there {:.1e} m/s), {} jumps where a stroke stops lifting off, {} edges where the converged \
         Δ does not change sign. Its straight lines: log10 m2 = {}, m2 [kg] = {}. Mean distance \
         along the edge, in cells, of the grid's crossover from it: {}; of the fit's: {}.\n",
        e.edges,
        e.points.len(),
        e.max_abs_delta,
        e.jumps.len(),
        e.unbracketed,
        line(csea_fit::Line::fit(&pts, f64::log10), 3),
        line(csea_fit::Line::fit(&pts, |y| y), 4),
        cells(Some(e.grid_distance)),
        cells(e.fit_distance),
    )
}

/// The Fig. 5 designs whose side of the crossover the step size changes (Euler `e` against the
/// adaptive integrator `a`, where all four strokes lift off), as REPORT.md lists them.
fn side_changes(e: &Fig5Plane, a: &Fig5Plane) -> Vec<String> {
    let mut out = Vec::new();
    for ((j, i), &e_cvt) in e.cvt.indexed_iter() {
        let (e_sea, a_cvt, a_sea) = (e.sea[[j, i]], a.cvt[[j, i]], a.sea[[j, i]]);
        if [e_cvt, e_sea, a_cvt, a_sea].iter().all(|v| !v.is_nan())
            && (e_cvt > e_sea) != (a_cvt > a_sea)
        {
            out.push(format!(
                "(km {:.3}, m2 {:.4} kg: Δ {:+.2e} → {:+.2e} m/s)",
                e.km[i],
                e.m2[j],
                e_cvt - e_sea,
                a_cvt - a_sea
            ));
        }
    }
    out
}

/// Euler at several dt against the adaptive integrator for the paper's four strokes, and the
/// Euler error of every Fig. 5 design at the paper's dt: the REPORT.md section, and its files.
fn convergence_section(
    spec: &Spec,
    euler: &[csea_dynamics::Integrated],
) -> Result<(String, Vec<Artefact>), Error> {
    let tol = Tolerances::default();
    let mut s = String::from(
        "## Converged answers: the paper's Euler step against an adaptive integrator\n\n",
    );
    s.push_str(&format!(
        "Reference: Dormand–Prince 5(4), rtol {:e}, atol {:e}, every switch of the hybrid model \
         located as an event (`csea converge`).\n\n",
        tol.rtol, tol.atol
    ));
    let cases = [
        ("Sim. 1 C-SEA", paper::simulation1(Transmission::Cvt)),
        ("Sim. 1 SEA", paper::simulation1(Transmission::Sea)),
        ("Sim. 2 C-SEA", paper::simulation2(Transmission::Cvt)),
        ("Sim. 2 SEA", paper::simulation2(Transmission::Sea)),
    ];
    let mut rows = Vec::new();
    for (name, p) in cases {
        rows.push((name, convergence(&p.validate()?, &[1e-4, 1e-5, 1e-6], tol)?));
    }
    let refs: Vec<(&str, &[csea_dynamics::ConvergenceRow])> =
        rows.iter().map(|(n, r)| (*n, r.as_slice())).collect();
    s.push_str(&convergence_table(&refs).markdown());
    s.push_str(
        "\nThe adaptive peak F_out is a located maximum (an event at dF_out/dt = 0) or its value \
         at lift-off, whichever is larger.\n\n",
    );

    // Every Fig. 5 design, both ways.
    let adaptive_spec =
        spec.with_base(&[(ParamName::Integrator, ParamValue::Integrator(Integrator::Adaptive))])?;
    let adaptive = csea_sweep::execute::compute_all(&adaptive_spec, None)?;
    let (cube_e, cube_a) = (
        csea_cube::Cube::from_outcomes(spec, euler, &["v_max"])?,
        csea_cube::Cube::from_outcomes(spec, &adaptive, &["v_max"])?,
    );
    let ge = Fig5Plane::of(&cube_e, "v_max")?;
    let ga = Fig5Plane::of(&cube_a, "v_max")?;
    let ec = &ge.cvt - &ga.cvt;
    let es = &ge.sea - &ga.sea;
    let max_abs = |v: &ndarray::Array2<f64>| {
        v.iter().filter(|x| !x.is_nan()).fold(0.0f64, |a, e| a.max(e.abs()))
    };
    let lifted = |v: &ndarray::ArrayView2<f64>| v.mapv(|x| !x.is_nan());
    let status_changes = (lifted(&ge.cvt) ^ lifted(&ga.cvt)).iter().filter(|&&c| c).count()
        + (lifted(&ge.sea) ^ lifted(&ga.sea)).iter().filter(|&&c| c).count();
    let side_changes = side_changes(&ge, &ga);
    let flat = |v: &ndarray::ArrayView2<f64>| ColumnData::F64(v.iter().copied().collect());
    let (ny, nx) = ge.cvt.dim();
    let cols = vec![
        ("km".into(), ColumnData::F64((0..nx * ny).map(|k| ge.km[k % nx]).collect())),
        ("m2".into(), ColumnData::F64((0..nx * ny).map(|k| ge.m2[k / nx]).collect())),
        ("v_max_cvt_euler".into(), flat(&ge.cvt)),
        ("v_max_cvt_adaptive".into(), flat(&ga.cvt)),
        ("v_max_sea_euler".into(), flat(&ge.sea)),
        ("v_max_sea_adaptive".into(), flat(&ga.sea)),
    ];
    let dt = spec.grid().base().dt;
    let opt = |v: &ndarray::Array2<f64>| -> Vec<Option<f64>> {
        v.iter().map(|x| (!x.is_nan()).then_some(*x)).collect()
    };
    let (largest_cvt, largest_sea) = (max_abs(&ec), max_abs(&es));
    let (ec, es) = (opt(&ec), opt(&es));
    let map = csea_figures::ErrorMap { km: &ge.km, m2: &ge.m2, cvt: &ec, sea: &es, dt };
    let mut files = vec![Artefact::new(
        "fig5_euler_error.parquet",
        table::columns_bytes(cols, Vec::new(), "fig5_euler_error.parquet")?,
    )];
    files.extend(Artefact::figure("fig5_euler_error", csea_figures::error_map(&map)?));
    s.push_str(&format!("### Every Fig. 5 design at the paper's dt = {dt:e} s\n\n"));
    s.push_str(&format!(
        "Largest |Euler − adaptive| in v_max: C-SEA {:.2e} m/s, SEA {:.2e} m/s. Designs whose \
         lift-off status differs between the integrators: {status_changes}. Designs that change \
         side of the crossover because of the step size: {}{}.\n\n",
        largest_cvt,
        largest_sea,
        side_changes.len(),
        if side_changes.is_empty() {
            String::new()
        } else {
            format!(": {}", side_changes.join(", "))
        }
    ));
    s.push_str("![Euler error map](fig5_euler_error.png)\n\n");
    Ok((s, files))
}
