//! The paper reproduced: every stage of `csea reproduce` as a function returning a typed section
//! of REPORT.md ([`Sections`]: numbers, not prose) and its files as [`Artefact`]s. The report's
//! text is rendered from the sections elsewhere (`csea-report`).

use csea_dynamics::paper;

use csea_dynamics::{
    Design, Integrator, KinematicPoint, Outcome, ParamName, ParamValue, Params, Sample, Tolerances,
    Transmission, convergence, kinematic_profile, simulate_traced,
};
use csea_figures::{Fig5Maps, Panel, TracePair};
use csea_fit::PolyModel;
use csea_fit::crossover::YVar;
use csea_grid::Spec;
use csea_results::table::{self, ColumnData};
use csea_study::table1::{Comparison, table1_comparison};

use csea_fit::Line;
use csea_sweep::horizon::HorizonCheck;
use serde::Serialize;

use crate::best_cvt::BestCvtSection;
use crate::best_shape::BestShapeSection;
use crate::families::FamilySection;
use csea_study::Error;
use csea_study::analysis::{Exact, Request};
use csea_study::fig5::{Fig5Plane, FitInput, FitReport, fit_report};
use csea_study::{Artefact, optimum};

/// Number of stages of [`reproduce`].
pub const STAGES: usize = 13;

pub use crate::inputs::Inputs;

/// The whole study: REPORT.md's sections and every other file.
pub struct Study {
    pub sections: Sections,
    pub artefacts: Vec<Artefact>,
}

impl Study {
    /// The relative paths of the artefacts, REPORT.md first.
    pub fn files(&self) -> Vec<&str> {
        std::iter::once("REPORT.md").chain(self.artefacts.iter().map(|a| a.path.as_str())).collect()
    }
}

/// Every section of REPORT.md, in order, as the values it states.
#[derive(Debug, Serialize)]
pub struct Sections {
    /// How the run was made: the output directory as named, the engine and its commit.
    pub out_label: String,
    pub engine_version: String,
    pub git_commit: Option<String>,
    /// Table I, Simulation 2 and the Sec. IV-A claims.
    pub table1: Vec<Comparison>,
    pub fig5: Fig5Section,
    pub convergence: ConvergenceSection,
    pub best_cvt: BestCvtSection,
    pub best_shape: BestShapeSection,
    pub families: Vec<FamilySection>,
    pub sensitivity: crate::sensitivity::SensitivitySection,
    pub real_build: crate::real_build::RealBuildSection,
    /// The break-even CVT efficiency of the best-CVT grid's motors.
    pub breakeven_map: crate::breakeven_map::BreakevenMap,
    /// Every file of the run, REPORT.md first.
    pub files: Vec<String>,
}

/// Fig. 5: the sweep, its fit, the exact crossover, and what the horizon, the take-off velocity
/// and the contact rule change.
#[derive(Debug, Serialize)]
pub struct Fig5Section {
    pub spec_label: String,
    pub designs: u64,
    pub spec_sha256: String,
    pub fit: FitReport,
    pub exact: Exact,
    /// The exact crossover's km at each stated m2 (its points joined in order of m2), and its
    /// straight lines: log10 m2 and m2 \[kg\] against km.
    pub exact_km_at: Vec<csea_fit::crossover::KmAt>,
    pub exact_log10_m2: Option<Line>,
    pub exact_m2: Option<Line>,
    /// The sweep's horizon \[s\] and whether its strokes without lift-off are its verdict.
    pub horizon: f64,
    pub horizon_check: HorizonCheck,
    pub by_liftoff: ByLiftoff,
    pub contact: ContactRule,
}

/// Fig. 5 judged by v_liftoff beside v_max.
#[derive(Debug, Serialize)]
pub struct ByLiftoff {
    /// Designs where all four strokes lift off; of them, where C-SEA wins by v_liftoff, and where
    /// the winner differs from v_max's.
    pub both: usize,
    pub wins: usize,
    pub changed: usize,
    /// C-SEA's share of wins by v_max (the grid's).
    pub v_max_share: f64,
    /// The crossover (log10 m2 against km) of the grid and of the poly23 fit, by each outcome.
    pub grid_by_liftoff: Vec<csea_fit::crossover::KmAt>,
    pub grid_by_v_max: Vec<csea_fit::crossover::KmAt>,
    pub fit_by_liftoff: Vec<csea_fit::crossover::KmAt>,
    pub fit_by_v_max: Vec<csea_fit::crossover::KmAt>,
    /// Strokes where v_liftoff = v_max, of those that lift off.
    pub cvt_equal: usize,
    pub cvt_lifted: usize,
    pub sea_equal: usize,
    pub sea_lifted: usize,
}

/// The contact rule on the paper's designs: strokes equal bit for bit under both rules.
#[derive(Debug, Serialize)]
pub struct ContactRule {
    pub paper_same: usize,
    pub paper_strokes: usize,
    pub fig5_same: usize,
    pub fig5_designs: usize,
}

/// Euler against the adaptive integrator.
#[derive(Debug, Serialize)]
pub struct ConvergenceSection {
    pub rtol: f64,
    pub atol: f64,
    /// The paper's four strokes, each at several dt and by the adaptive integrator.
    pub cases: Vec<(String, Vec<csea_dynamics::ConvergenceRow>)>,
    /// Every Fig. 5 design at the paper's dt \[s\]: the largest |Euler − adaptive| in v_max
    /// \[m/s\], the designs whose lift-off differs, those that change side.
    pub dt: f64,
    pub largest_cvt: f64,
    pub largest_sea: f64,
    pub status_changes: usize,
    pub side_changes: Vec<SideChange>,
}

/// A Fig. 5 design whose side of the crossover the step size changes: Δ = v_max(C-SEA) −
/// v_max(SEA) \[m/s\] by Euler and by the adaptive integrator.
#[derive(Debug, Serialize)]
pub struct SideChange {
    pub km: f64,
    pub m2: f64,
    pub delta_euler: f64,
    pub delta_adaptive: f64,
}

/// Checks that the best-CVT grid has exactly the axes m2 and km (and optionally transmission).
fn check_optimize_grid(spec: &Spec, file: &str) -> Result<csea_grid::Grid, Error> {
    let grid = optimum::cvt_grid(spec, file)?;
    let names: Vec<csea_grid::Name> = grid.axes().iter().map(|a| a.name).collect();
    let has = |p: ParamName| names.contains(&p.into());
    if names.len() != 2 || !has(ParamName::M2) || !has(ParamName::Km) {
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

/// Runs every stage: the report's sections and every other file.
pub fn reproduce(inp: &Inputs) -> Result<Study, Error> {
    let stage = |n: usize, what: &str| (inp.stage)(n, what);
    let opt_grid = check_optimize_grid(&inp.optimize_spec, &inp.optimize_label)?;
    let mut files = Vec::new();

    stage(1, "Table I and Simulation 2");
    let table1 = table1_comparison(1e-4)?;
    files.push(Artefact::new("table1.json", serde_json::to_string_pretty(&table1)?));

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
    let (fig5, fig5_files) = fig5_section(inp, &euler)?;
    files.extend(fig5_files);

    stage(7, "Convergence: Euler against the adaptive integrator");
    let (convergence, conv_files) = convergence_section(spec, &euler)?;
    files.extend(conv_files);

    let what = format!(
        "Beyond the paper: the best CVT for {} motors ({})",
        inp.optimize_spec.grid().len(),
        inp.optimize_label
    );
    stage(8, &what);
    let (best_cvt, best_files, lines) = crate::best_cvt::section(inp, &opt_grid)?;
    files.extend(best_files);

    stage(9, &format!("Beyond the paper: the best CVT shape for {} motors", lines.len()));
    let (best_shape, shape_files) =
        crate::best_shape::section(inp, &opt_grid, &lines, &best_cvt.fair.apex)?;
    files.extend(shape_files);

    stage(10, "Beyond the paper: how the crossover moves");
    let (families, moves_files) = crate::families::section(&inp.families)?;
    files.extend(moves_files);

    let (spec, label) = &inp.sensitivity;
    stage(
        11,
        &format!("Beyond the paper: what matters for the jump ({} designs)", spec.grid().len()),
    );
    let (sensitivity, sensitivity_files) = crate::sensitivity::section(spec, label, &inp.engine)?;
    files.extend(sensitivity_files);

    stage(12, "Beyond the paper: what a real build changes");
    let real_build = crate::real_build::section()?;
    let (breakeven_map, breakeven_files) =
        crate::breakeven_map::section(inp.optimize_spec.grid(), &inp.optimize_label)?;
    files.extend(breakeven_files);

    stage(13, "REPORT.md");
    let sections = Sections {
        out_label: inp.out_label.clone(),
        engine_version: inp.engine.version.clone(),
        git_commit: inp.engine.git_commit.clone(),
        table1,
        fig5,
        convergence,
        best_cvt,
        best_shape,
        families,
        sensitivity,
        real_build,
        breakeven_map,
        files: std::iter::once("REPORT.md".to_string())
            .chain(files.iter().map(|f| f.path.clone()))
            .collect(),
    };
    Ok(Study { sections, artefacts: files })
}

/// Fig. 5's fits, its exact crossover and what the horizon, v_liftoff and the contact rule say;
/// `fit.json` and the figure.
fn fig5_section(
    inp: &Inputs,
    euler: &[csea_dynamics::Integrated],
) -> Result<(Fig5Section, Vec<Artefact>), Error> {
    let spec = &inp.spec;
    let results = format!("{}/fig5.parquet", inp.out_label.trim_end_matches('/'));
    let cube = csea_cube::Cube::from_outcomes(spec, euler, &["v_max", "v_liftoff"])?;
    let input = FitInput { results, plane: Fig5Plane::of(&cube, "v_max")?, spec: spec.clone() };
    let plane = input.plane.plane();
    let fit = fit_report(
        FitInput { plane: Fig5Plane::of(&cube, "v_max")?, ..input },
        PolyModel::parse("poly23")?,
        YVar::M2,
    )?;
    let mut files = vec![Artefact::new("fit.json", serde_json::to_string_pretty(&fit)?)];
    let fig5 = csea_figures::fig5(&Fig5Maps { grid: &plane, analysis: &fit.primary })?;
    let exact_req = Request { exact: true, ..Request::fig5(PolyModel::parse("poly23")?, YVar::M2) };
    let exact =
        csea_study::analysis::report(&cube, &exact_req)?.slices.remove(0).exact.expect("asked for");
    files.extend(Artefact::figure("fig5", fig5));
    let ids = cube.not_lifted();
    let pts = vec![exact.points.clone()];
    let mut by_m2 = exact.points.clone();
    by_m2.sort_by(|a, b| a.1.total_cmp(&b.1));
    let section = Fig5Section {
        exact_km_at: csea_fit::crossover::LineSummary::of(&[by_m2]).km_at,
        spec_label: inp.spec_label.clone(),
        designs: spec.grid().len(),
        spec_sha256: spec.sha256.clone(),
        by_liftoff: by_liftoff(&cube, &fit)?,
        contact: contact_rule(spec, euler)?,
        exact_log10_m2: Line::fit(&pts, f64::log10),
        exact_m2: Line::fit(&pts, |y| y),
        exact,
        fit,
        horizon: spec.grid().base().horizon,
        horizon_check: csea_sweep::horizon::horizon_check(spec.grid(), &ids),
    };
    Ok((section, files))
}

/// Fig. 5 judged by the take-off velocity v_liftoff (the paper's definition) beside its printed
/// v_max: who wins where, both crossovers, and the designs that change side.
fn by_liftoff(cube: &csea_cube::Cube, by_v_max: &FitReport) -> Result<ByLiftoff, Error> {
    let plane = Fig5Plane::of(cube, "v_liftoff")?;
    let v = Fig5Plane::of(cube, "v_max")?;
    let analysis =
        csea_fit::crossover::analyse(&plane.plane(), PolyModel::parse("poly23")?, YVar::M2, true)?;
    let (mut both, mut changed, mut wins) = (0usize, 0usize, 0usize);
    let lifted = |a: &ndarray::ArrayView2<f64>| a.iter().filter(|x| !x.is_nan()).count();
    let equal = |a: &ndarray::ArrayView2<f64>, b: &ndarray::ArrayView2<f64>| {
        a.iter().zip(b).filter(|(x, y)| !x.is_nan() && x == y).count()
    };
    for ((j, i), &c) in plane.cvt.indexed_iter() {
        let (s, vc, vs) = (plane.sea[[j, i]], v.cvt[[j, i]], v.sea[[j, i]]);
        if [c, s, vc, vs].iter().any(|x| x.is_nan()) {
            continue;
        }
        both += 1;
        wins += usize::from(c > s);
        changed += usize::from((c > s) != (vc > vs));
    }
    let p = &by_v_max.primary;
    Ok(ByLiftoff {
        both,
        wins,
        changed,
        v_max_share: p.from_grid.csea_wins_share,
        grid_by_liftoff: analysis.from_grid.summary.km_at.clone(),
        grid_by_v_max: p.from_grid.summary.km_at.clone(),
        fit_by_liftoff: analysis.from_fit.summary.km_at.clone(),
        fit_by_v_max: p.from_fit.summary.km_at.clone(),
        cvt_equal: equal(&plane.cvt, &v.cvt),
        cvt_lifted: lifted(&plane.cvt),
        sea_equal: equal(&plane.sea, &v.sea),
        sea_lifted: lifted(&plane.sea),
    })
}

/// Whether the contact rule changes any paper design: Table I's and Simulation 2's strokes and
/// every Fig. 5 design, `unilateral` (the default) against `bilateral`, compared bit for bit.
fn contact_rule(
    spec: &Spec,
    unilateral: &[csea_dynamics::Integrated],
) -> Result<ContactRule, Error> {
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
    Ok(ContactRule { paper_same, paper_strokes: 4, fig5_same, fig5_designs: unilateral.len() })
}

/// The Fig. 5 designs whose side of the crossover the step size changes (Euler `e` against the
/// adaptive integrator `a`, where all four strokes lift off).
fn side_changes(e: &Fig5Plane, a: &Fig5Plane) -> Vec<SideChange> {
    let mut out = Vec::new();
    for ((j, i), &e_cvt) in e.cvt.indexed_iter() {
        let (e_sea, a_cvt, a_sea) = (e.sea[[j, i]], a.cvt[[j, i]], a.sea[[j, i]]);
        if [e_cvt, e_sea, a_cvt, a_sea].iter().all(|v| !v.is_nan())
            && (e_cvt > e_sea) != (a_cvt > a_sea)
        {
            out.push(SideChange {
                km: e.km[i],
                m2: e.m2[j],
                delta_euler: e_cvt - e_sea,
                delta_adaptive: a_cvt - a_sea,
            });
        }
    }
    out
}

/// Euler at several dt against the adaptive integrator for the paper's four strokes, and the
/// Euler error of every Fig. 5 design at the paper's dt: the section and its files.
fn convergence_section(
    spec: &Spec,
    euler: &[csea_dynamics::Integrated],
) -> Result<(ConvergenceSection, Vec<Artefact>), Error> {
    let tol = Tolerances::default();
    let cases = [
        ("Sim. 1 C-SEA", paper::simulation1(Transmission::Cvt)),
        ("Sim. 1 SEA", paper::simulation1(Transmission::Sea)),
        ("Sim. 2 C-SEA", paper::simulation2(Transmission::Cvt)),
        ("Sim. 2 SEA", paper::simulation2(Transmission::Sea)),
    ];
    let mut rows = Vec::new();
    for (name, p) in cases {
        rows.push((name.to_string(), convergence(&p.validate()?, &[1e-4, 1e-5, 1e-6], tol)?));
    }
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
    let section = ConvergenceSection {
        rtol: tol.rtol,
        atol: tol.atol,
        cases: rows,
        dt,
        largest_cvt: max_abs(&ec),
        largest_sea: max_abs(&es),
        status_changes,
        side_changes: side_changes(&ge, &ga),
    };
    let (ec, es) = (opt(&ec), opt(&es));
    let map = csea_figures::ErrorMap { km: &ge.km, m2: &ge.m2, cvt: &ec, sea: &es, dt };
    let mut files = vec![Artefact::new(
        "fig5_euler_error.parquet",
        table::columns_bytes(cols, Vec::new(), "fig5_euler_error.parquet")?,
    )];
    files.extend(Artefact::figure("fig5_euler_error", csea_figures::error_map(&map)?));
    Ok((section, files))
}
