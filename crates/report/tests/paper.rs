//! The paper study as a library function: every file it returns, its typed sections pinned as a
//! YAML snapshot (numbers to 10 significant digits; the fits and isolines are fit.json's), and
//! REPORT.md, rendered from them, pinned beside it (the engine is fixed here, so neither holds a
//! run-dependent line).

use csea_grid::Spec;
use csea_paper::paper::{Inputs, STAGES, reproduce};
use csea_results::Engine;
use csea_sweep::NoProgress;

const FILES: &[&str] = &[
    "REPORT.md",
    "table1.json",
    "fig2_kinematic_r9.9.parquet",
    "fig2_kinematic_rcrit.parquet",
    "fig2.png",
    "fig2.svg",
    "fig3_trace_cvt.parquet",
    "fig3_trace_sea.parquet",
    "fig3.png",
    "fig3.svg",
    "fig4_trace_cvt.parquet",
    "fig4_trace_sea.parquet",
    "fig4.png",
    "fig4.svg",
    "fig5.parquet",
    "fit.json",
    "fig5.png",
    "fig5.svg",
    "fig5_euler_error.parquet",
    "fig5_euler_error.png",
    "fig5_euler_error.svg",
    "pareto_sim2.csv",
    "pareto_sim2.png",
    "pareto_sim2.svg",
    "optimum.parquet",
    "optimum_equal_stroke.parquet",
    "optimum_maps.png",
    "optimum_maps.svg",
    "best_sea.parquet",
    "optimum_shape.parquet",
    "best_shapes.png",
    "best_shapes.svg",
    "crossover_spring_map.png",
    "crossover_spring_map.svg",
    "crossover_spring_family.png",
    "crossover_spring_family.svg",
    "crossover_body_mass_map.png",
    "crossover_body_mass_map.svg",
    "crossover_body_mass_family.png",
    "crossover_body_mass_family.svg",
    "crossover_stroke_map.png",
    "crossover_stroke_map.svg",
    "crossover_stroke_family.png",
    "crossover_stroke_family.svg",
    "crossover_efficiency_map.png",
    "crossover_efficiency_map.svg",
    "crossover_efficiency_family.png",
    "crossover_efficiency_family.svg",
    "crossover_force_limit_map.png",
    "crossover_force_limit_map.svg",
    "crossover_force_limit_family.png",
    "crossover_force_limit_family.svg",
    "sensitivity.parquet",
    "sensitivity.json",
    "sensitivity.png",
    "sensitivity.svg",
    "breakeven_efficiency.png",
    "breakeven_efficiency.svg",
];

#[test]
fn the_paper_study_returns_every_file_and_its_report() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../sweeps/");
    let spec = Spec::read(format!("{root}fig5.toml").as_ref()).unwrap();
    let optimize_spec = Spec::read(format!("{root}fig5_optimize.toml").as_ref()).unwrap();
    let engine = Engine { version: "0.1.0".into(), git_commit: None };
    let stages = std::sync::Mutex::new(Vec::new());
    let record = |n: usize, what: &str| stages.lock().unwrap().push((n, what.to_string()));
    let inputs = Inputs {
        out_label: "results".into(),
        spec: spec.clone(),
        spec_label: "sweeps/fig5.toml".into(),
        optimize_spec,
        optimize_label: "sweeps/fig5_optimize.toml".into(),
        families: [
            "crossover_spring",
            "crossover_body_mass",
            "crossover_stroke",
            "crossover_efficiency",
            "crossover_force_limit",
        ]
        .iter()
        .map(|n| {
            let spec = Spec::read(format!("{root}{n}.toml").as_ref()).unwrap();
            (spec, format!("sweeps/{n}.toml"))
        })
        .collect(),
        sensitivity: (
            Spec::read(format!("{root}sensitivity.toml").as_ref()).unwrap(),
            "sweeps/sensitivity.toml".into(),
        ),
        engine: engine.clone(),
        stage: &record,
        progress: &NoProgress,
    };
    let study = reproduce(&inputs).unwrap();
    assert_eq!(study.files(), FILES);
    let stages = stages.into_inner().unwrap();
    assert_eq!(stages.iter().map(|s| s.0).collect::<Vec<_>>(), (1..=STAGES).collect::<Vec<_>>());
    // The Fig. 5 table is the one `csea sweep` writes for the same spec and engine.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fig5.parquet");
    let opts = csea_sweep::RunOptions::default();
    csea_sweep::run(&spec, &out, &opts, &engine, &NoProgress).unwrap();
    let fig5 = study.artefacts.iter().find(|a| a.path == "fig5.parquet").unwrap();
    assert!(std::fs::read(&out).unwrap() == fig5.bytes, "fig5.parquet differs from csea sweep's");
    // So is the sensitivity section's sample, for its sweep file.
    let sample = Spec::read(format!("{root}sensitivity.toml").as_ref()).unwrap();
    let out = dir.path().join("sensitivity.parquet");
    csea_sweep::run(&sample, &out, &opts, &engine, &NoProgress).unwrap();
    let written = study.artefacts.iter().find(|a| a.path == "sensitivity.parquet").unwrap();
    assert!(std::fs::read(&out).unwrap() == written.bytes, "sensitivity.parquet differs");
    for a in &study.artefacts {
        assert!(!a.bytes.is_empty(), "{} is empty", a.path);
    }
    insta::assert_yaml_snapshot!(
        "sections",
        rounded(serde_json::to_value(&study.sections).unwrap())
    );
    let report = csea_report::render(&study.sections);
    shapes_in_the_report_give_their_strokes(&report, &study.sections.best_shape);
    let optimize_spec = Spec::read(format!("{root}fig5_optimize.toml").as_ref()).unwrap();
    let rb = &study.sections.real_build;
    for p in rb.energy_front.iter().chain([&rb.max_efficiency]) {
        // Each design of the front meets its bounds, to the co-design's margin.
        assert!(p.lift_off.peak_output_force <= rb.force_bound * (1.0 + 1e-9), "{p:?}");
        assert!(p.at_least.is_none_or(|h| p.lift_off.apex_height >= h * (1.0 - 1e-9)), "{p:?}");
    }
    let efficiency = |p: &csea_paper::real_build::EnergyPoint| p.lift_off.jump_efficiency.unwrap();
    let best = efficiency(&rb.max_efficiency);
    assert!(rb.energy_front.iter().all(|p| efficiency(p) <= best + 1e-9), "the most efficient");
    ties_of_the_breakeven_map_are_ties(&optimize_spec, &study.sections.breakeven_map);
    let best_sea = study.artefacts.iter().find(|a| a.path == "best_sea.parquet").unwrap();
    best_seas_are_best(&optimize_spec, &best_sea.bytes, &study.sections.best_cvt.fair);
    insta::assert_snapshot!("report", report);
}

/// At every tenth motor's break-even η of the map, the C-SEA's and the SEA's apex heights (adaptive
/// strokes) agree to 1e-6 m; just above it the C-SEA is higher, just below it lower.
fn ties_of_the_breakeven_map_are_ties(spec: &Spec, map: &csea_paper::breakeven_map::BreakevenMap) {
    use csea_dynamics::{Integrator, Params, Transmission, integrate};
    let apex = |p: Params| integrate(&p.validate().unwrap()).outcome.lift_off.unwrap().apex_height;
    let mut checked = 0;
    for (id, eta) in map.eta.iter().enumerate().step_by(10) {
        let Some(eta) = *eta else { continue };
        let p = Params { integrator: Integrator::Adaptive, ..spec.grid().params(id as u64) };
        let sea = apex(Params { transmission: Transmission::Sea, ..p });
        let cvt = |e: f64| apex(Params { transmission: Transmission::Cvt, cvt_efficiency: e, ..p });
        assert!((cvt(eta) - sea).abs() < 1e-6, "motor {id}: {} against {sea}", cvt(eta));
        if eta < 0.999 {
            assert!(cvt(eta + 1e-3) > sea && cvt(eta - 1e-3) < sea, "motor {id} at {eta}");
        }
        checked += 1;
    }
    assert!(checked > 10, "{checked} ties checked");
}

/// At every 25th motor of `best_sea.parquet`, the SEA's spring is the best of its box by adaptive
/// strokes: no worse than the paper's 49.05 N/m nor than 0.1 % either side (inside the box), its
/// apex the row's; the section counts the springs at the box's upper end as the file has them.
fn best_seas_are_best(spec: &Spec, bytes: &[u8], fair: &csea_paper::fair_grid::FairGrid) {
    use csea_dynamics::{Integrator, Params, Transmission, integrate};
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let file = tempfile::NamedTempFile::new().unwrap();
    std::fs::write(file.path(), bytes).unwrap();
    let reader = SerializedFileReader::new(std::fs::File::open(file.path()).unwrap()).unwrap();
    let rows: Vec<_> = reader.get_row_iter(None).unwrap().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len() as u64, spec.grid().len());
    let get = |r: &parquet::record::Row, name: &str| -> Field {
        r.get_column_iter().find(|(n, _)| n.as_str() == name).expect(name).1.clone()
    };
    let upper = rows.iter().filter(|r| get(r, "spring_k_limited_by") == Field::Str("upper".into()));
    assert_eq!(upper.count(), fair.at_upper);
    let (lo, hi) = fair.spring_box;
    for (id, r) in rows.iter().enumerate().step_by(25) {
        let (Field::Double(k), Field::Double(apex)) = (get(r, "spring_k"), get(r, "apex_height"))
        else {
            panic!("motor {id}: no best spring")
        };
        let p = spec.grid().params(id as u64);
        let sea = Params { transmission: Transmission::Sea, integrator: Integrator::Adaptive, ..p };
        let at = |spring_k: f64| {
            let d = Params { spring_k, ..sea }.validate().unwrap();
            integrate(&d).outcome.lift_off.unwrap().apex_height
        };
        assert_eq!(at(k), apex, "motor {id}");
        for other in [49.05, (k * 0.999).max(lo), (k * 1.001).min(hi)] {
            assert!(at(other) <= apex + 1e-9, "motor {id}: {other} N/m beats {k} N/m");
        }
    }
}

/// The best shapes' gear ratios as REPORT.md prints them give, stroke for stroke, the lift-off the
/// section states (bit for bit): they are printed to the bit.
fn shapes_in_the_report_give_their_strokes(
    report: &str,
    section: &csea_paper::best_shape::BestShapeSection,
) {
    let base = csea_paper::best_shape::template(csea_dynamics::paper::simulation2(
        csea_dynamics::Transmission::Cvt,
    ))
    .line
    .base;
    let mut checked = 0;
    for d in section.sim2.designs.iter().filter(|d| d.shape) {
        let row = report.lines().find(|l| l.starts_with(&format!("| {} |", d.name))).unwrap();
        let cell = row.split('|').nth(2).unwrap();
        let gr: Vec<f64> = cell.split(',').map(|x| x.trim().parse().unwrap()).collect();
        let p = csea_optimize::with_shape(&base, &gr);
        let l = csea_dynamics::integrate(&p.validate().unwrap()).outcome.lift_off.unwrap();
        assert_eq!(l, d.lift_off, "{}: {cell}", d.name);
        checked += 1;
    }
    assert!(checked >= 2, "the best shape and the best shape with full travel");
}

/// A value with every number rounded to 10 significant digits and without the fit report's
/// arrays (written whole as fit.json): what the sections state, not the last bits of each float.
fn rounded(v: serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    match v {
        Value::Number(n) if n.is_f64() => {
            let x = n.as_f64().unwrap();
            let r = format!("{x:.9e}").parse::<f64>().unwrap();
            serde_json::Number::from_f64(r).map_or(Value::Null, Value::Number)
        }
        Value::Array(a) => Value::Array(a.into_iter().map(rounded).collect()),
        Value::Object(m) => Value::Object(
            m.into_iter().filter(|(k, _)| k != "fit").map(|(k, v)| (k, rounded(v))).collect(),
        ),
        other => other,
    }
}

/// The one table type: both renderings hold every cell in order.
#[test]
fn both_renderings_of_a_table_hold_every_cell_in_order() {
    use csea_report::table::{Align, Table};
    let mut t = Table::new(&[("case", Align::Left), ("v [m/s]", Align::Right)]);
    t.row(vec!["Sim. 1".into(), "3.9".into()]);
    t.row(vec!["Sim. 2 SEA".into(), "12.25".into()]);
    assert_eq!(
        t.markdown(),
        "| case | v [m/s] |\n|---|---:|\n| Sim. 1 | 3.9 |\n| Sim. 2 SEA | 12.25 |\n"
    );
    assert_eq!(t.text(2), "  case        v [m/s]\n  Sim. 1          3.9\n  Sim. 2 SEA    12.25\n");
}
