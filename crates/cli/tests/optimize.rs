//! `csea optimize` as a user runs it: one design (checked against `csea stroke` of the CVT it
//! reports), refusals with exit code 2, the sweep mode's parquet table, and the Pareto front.

use std::fs;

use assert_cmd::Command;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use serde_json::Value;

fn csea() -> Command {
    Command::cargo_bin("csea").unwrap()
}

fn json(args: &[&str]) -> Value {
    let o = csea().args(args).output().unwrap();
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn one_design_reports_a_cvt_that_csea_stroke_confirms() {
    let opt = json(&["optimize", "--km", "2", "--json"]);
    for key in ["g0", "r", "v_liftoff", "x_liftoff", "v_max", "peak_output_force", "converged"] {
        assert!(!opt[key].is_null(), "{key} missing: {opt}");
    }
    assert_eq!(opt["converged"], Value::Bool(true));
    let (g0, r) = (opt["g0"].as_f64().unwrap(), opt["r"].as_f64().unwrap());
    assert!((0.5..=4.0).contains(&g0) && r >= -10.0 && r < g0 * g0 / 0.4, "{g0}, {r}");
    // The same CVT simulated on its own gives the same numbers.
    let stroke = json(&[
        "stroke",
        "--km",
        "2",
        "--set",
        &format!("g0={g0:e}"),
        "--set",
        &format!("r={r:e}"),
        "--set",
        "integrator=adaptive",
        "--json",
    ]);
    assert_eq!(opt["objective"], "max-height");
    let v = opt["v_liftoff"].as_f64().unwrap();
    assert!((stroke["v_liftoff"].as_f64().unwrap() - v).abs() < 1e-9, "{stroke} vs {opt}");
    // Better than the paper's CVT and than the SEA, which it reports beside it.
    assert!(v > opt["paper_cvt"]["v_liftoff"].as_f64().unwrap());
    assert!(v > opt["sea"]["v_liftoff"].as_f64().unwrap());
}

#[test]
fn impossible_or_malformed_requests_exit_2_and_say_why() {
    for (args, says) in [
        (
            &[
                "optimize",
                "--km",
                "2",
                "--objective",
                "min-peak-force",
                "--constraint",
                "v_liftoff>=9",
            ][..],
            "the constraint v_liftoff >= 9 m/s cannot be met",
        ),
        (
            &["optimize", "--km", "2", "--constraint", "peak_output_force<=0.5"][..],
            "the constraint peak_output_force <= 0.5 N cannot be met",
        ),
        (
            &["optimize", "--objective", "min-peak-force"][..],
            "needs a take-off velocity to keep, v_liftoff >= V",
        ),
        (&["optimize", "--constraint", "v_liftoff>=3"][..], "goes with objective min-peak-force"),
        (&["optimize", "--constraint", "v_max>=3"][..], "write v_liftoff>=V"),
        (&["optimize", "--constraint", "lighter"][..], "allowed: `v_liftoff>=V`"),
        (&["optimize", "--g0-min", "0"][..], "--g0-min 0"),
        (&["optimize", "--r-min", "50"][..], "positive gear ratio over the stroke"),
        (&["optimize", "--pareto", "1"][..], "at least 2"),
        (&["optimize", "--transmission", "sea"][..], "the SEA has none"),
        (&["optimize", "--set", "g0=3"][..], "optimize chooses g0 itself"),
    ] {
        let o = csea().args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

#[test]
fn the_sweep_mode_writes_one_optimum_per_motor_never_worse_than_the_papers_cvt() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("motors.toml");
    // A transmission axis is dropped (the CVT is what is optimised): 4 × 4 motors.
    fs::write(
        &spec,
        "name = \"motors\"\n[base]\nhorizon = 0.2\n[axes]\ntransmission = { values = [\"cvt\", \"sea\"] }\n\
         m2 = { spacing = \"geometric\", from = 0.001, to = 0.1, points = 4 }\n\
         km = { spacing = \"linear\", from = 0.0, to = 5.0, points = 4 }\n",
    )
    .unwrap();
    let out = dir.path().join("motors.optimize.parquet");
    let o =
        csea().arg("optimize").arg("--sweep").arg(&spec).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let reader = SerializedFileReader::new(fs::File::open(&out).unwrap()).unwrap();
    let rows: Vec<_> = reader.get_row_iter(None).unwrap().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 16);
    let get = |r: &parquet::record::Row, name: &str| -> Field {
        r.get_column_iter()
            .find(|(n, _)| n.as_str() == name)
            .unwrap_or_else(|| panic!("{name}"))
            .1
            .clone()
    };
    let (mut compared, mut checked) = (0, 0);
    for r in &rows {
        assert_eq!(get(r, "status"), Field::Str("ok".into()));
        assert_eq!(get(r, "converged"), Field::Bool(true));
        let (Field::Double(v), Field::Double(apex), Field::Double(g0)) =
            (get(r, "v_liftoff"), get(r, "apex_height"), get(r, "g0"))
        else {
            panic!("v_liftoff, apex_height, g0")
        };
        assert!((0.5..=4.0).contains(&g0));
        // Every optimum carries its Euler check: dt = 1e-5 s agrees with the adaptive value
        // (null where that Euler stroke does not lift off within the horizon).
        match get(r, "euler_v_liftoff_dt_1e-5") {
            Field::Double(euler) => {
                assert!((euler - v).abs() < 1e-3, "Euler {euler} vs adaptive {v}");
                checked += 1;
            }
            Field::Null => {}
            other => panic!("euler: {other:?}"),
        }
        // max-height, the default: the apex, never below the paper's CVT's.
        if let Field::Double(paper) = get(r, "apex_height_paper_cvt") {
            assert!(apex >= paper, "worse than the paper's CVT: {apex} < {paper}");
            let Field::Double(gain) = get(r, "gain_over_paper_cvt") else { panic!("gain") };
            assert!((gain - (apex - paper)).abs() < 1e-12);
            compared += 1;
        }
    }
    assert!(compared >= 14, "the paper's CVT lifts off at most motors ({compared})");
    assert!(checked >= 12, "Euler agrees at most motors ({checked})");
    // `csea info` summarises it like any results file.
    let info = csea().arg("info").arg(&out).output().unwrap();
    assert!(info.status.success(), "{}", String::from_utf8_lossy(&info.stderr));
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(
        text.contains("optimised    the best CVT per design") && text.contains("best cvt"),
        "{text}"
    );
    // An existing output is not replaced without --force.
    let again =
        csea().arg("optimize").arg("--sweep").arg(&spec).arg("--out").arg(&out).output().unwrap();
    assert_eq!(again.status.code(), Some(2));
}

#[test]
fn the_pareto_front_is_written_as_csv_and_a_figure() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("front");
    let o = csea()
        .args(["optimize", "--km", "2", "--pareto", "6", "--out"])
        .arg(&stem)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(stem.with_extension("csv")).unwrap();
    let rows: Vec<(f64, f64)> = r
        .records()
        .map(|rec| {
            let rec = rec.unwrap();
            (rec[3].parse().unwrap(), rec[6].parse().unwrap())
        })
        .collect();
    assert!(rows.len() >= 4, "{rows:?}");
    for w in rows.windows(2) {
        assert!(w[1].0 > w[0].0 && w[1].1 > w[0].1, "a trade-off: {rows:?}");
    }
    assert!(fs::metadata(stem.with_extension("png")).unwrap().len() > 10_000);
    assert!(fs::read_to_string(stem.with_extension("svg")).unwrap().contains("<svg"));
}

/// `csea optimize --profile knots`: the best 5-knot shape for the highest jump (`max-height`, the
/// default) reports gr, v_liftoff, x_liftoff, peak_output_force and euler_check; it is at least as
/// high as the best line (found by `--profile linear` on its own); `csea stroke` of the reported
/// shape with the adaptive integrator gives its v_liftoff within 1e-6 m/s, and Euler at dt = 1e-5 s
/// within 1e-3 m/s.
#[test]
fn the_best_shape_beats_the_best_line_and_csea_stroke_confirms_it() {
    let line = json(&["optimize", "--km", "2", "--json"]);
    let shape = json(&["optimize", "--km", "2", "--profile", "knots", "--knots", "5", "--json"]);
    assert_eq!((shape["profile"].as_str(), shape["knots"].as_u64()), (Some("knots"), Some(5)));
    assert_eq!(shape["objective"], "max-height");
    for key in ["x_liftoff", "peak_output_force", "euler_check"] {
        assert!(!shape[key].is_null(), "{key}: {shape}");
    }
    let gr: Vec<f64> =
        shape["gr"].as_array().unwrap().iter().map(|g| g.as_f64().unwrap()).collect();
    assert_eq!(gr.len(), 5);
    let v = shape["v_liftoff"].as_f64().unwrap();
    let v_line = line["v_liftoff"].as_f64().unwrap();
    assert!(v >= v_line - 1e-9, "shape {v} < line {v_line}");
    assert!((shape["best_line"]["v_liftoff"].as_f64().unwrap() - v_line).abs() < 1e-12);
    let check = &shape["euler_check"];
    assert_eq!(check["v_liftoff_adaptive"].as_f64(), Some(v));
    let stroke_of = |integrator: &str, dt: &str| {
        let mut args = vec!["stroke".to_string(), "--km".into(), "2".into(), "--json".into()];
        let sets = [
            "profile=knots".to_string(),
            "knots=5".into(),
            format!("integrator={integrator}"),
            format!("dt={dt}"),
        ];
        let knots = gr.iter().enumerate().map(|(j, g)| format!("gr_{j}={g:e}"));
        for s in sets.into_iter().chain(knots) {
            args.extend(["--set".to_string(), s]);
        }
        json(&args.iter().map(String::as_str).collect::<Vec<_>>())["v_liftoff"].as_f64().unwrap()
    };
    let v_stroke = stroke_of("adaptive", "1e-4");
    assert!((v_stroke - v).abs() <= 1e-6, "csea stroke {v_stroke} vs reported {v}");
    let v_euler = stroke_of("euler", "1e-5");
    assert!((v_euler - v).abs() <= 1e-3, "Euler at dt = 1e-5 s: {v_euler} vs reported {v}");
    let euler_fine = check["euler"][1]["v_liftoff"].as_f64().unwrap();
    assert_eq!((check["euler"][1]["dt"].as_f64(), euler_fine), (Some(1e-5), v_euler));
    // A requirement no line meets, met by a shape; and a box that cannot be used.
    let f = json(&[
        "optimize",
        "--km",
        "2",
        "--profile",
        "knots",
        "--objective",
        "min-peak-force",
        "--constraint",
        "v_liftoff>=3.9",
        "--json",
    ]);
    assert!(f["v_liftoff"].as_f64().unwrap() >= 3.9 * (1.0 - 1e-9) && f["best_line"].is_null());
    let o = csea().args(["optimize", "--profile", "knots", "--gr-min", "0"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--gr-min"));
}

#[test]
fn the_sweep_mode_optimises_one_shape_per_motor() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("motors.toml");
    fs::write(&spec, "name = \"motors\"\n[axes]\nkm = { values = [0.5, 2.0] }\n").unwrap();
    let out = dir.path().join("shapes.parquet");
    let o = csea()
        .args(["optimize", "--profile", "knots", "--knots", "3", "--sweep"])
        .arg(&spec)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let reader = SerializedFileReader::new(fs::File::open(&out).unwrap()).unwrap();
    let rows: Vec<_> = reader.get_row_iter(None).unwrap().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 2);
    // The same map again with --quiet (and --force): no progress lines, the summary line only.
    let quiet = csea()
        .args(["optimize", "--profile", "knots", "--knots", "3", "--quiet", "--force", "--sweep"])
        .arg(&spec)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let (loud, quiet) =
        (String::from_utf8_lossy(&o.stderr), String::from_utf8_lossy(&quiet.stderr));
    assert!(loud.lines().count() > 1, "progress lines without --quiet: {loud}");
    assert_eq!(quiet.lines().count(), 1, "{quiet}");
    assert!(quiet.starts_with("wrote 2 designs to "), "{quiet}");
    for row in &rows {
        let get = |name: &str| {
            row.get_column_iter().find(|(n, _)| n.as_str() == name).map(|(_, f)| f.clone())
        };
        let f = |name: &str| match get(name) {
            Some(Field::Double(x)) => x,
            other => panic!("{name}: {other:?}"),
        };
        for j in 0..3 {
            assert!(f(&format!("gr_{j}")) > 0.0);
        }
        assert!(get("gr_3").is_none(), "K = 3 columns only");
        assert!(f("apex_height") >= f("apex_height_best_line") - 1e-9);
    }
}

/// A map refused before any work (its checkpoints are an interrupted run's and neither `--resume`
/// nor `--force` is given, or another run's on a `--resume`) exits 2, leaves the checkpoints as
/// they are and no lock file behind, as a refused sweep does.
#[test]
fn a_refused_map_leaves_its_checkpoints_and_no_lock_file() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("motors.toml");
    fs::write(&spec, "name = \"motors\"\n[axes]\nkm = { values = [0.5, 2.0] }\n").unwrap();
    let out = dir.path().join("shapes.parquet");
    let partial = dir.path().join(".shapes.parquet.partial");
    fs::create_dir(&partial).unwrap();
    let manifest = r#"{"identity": "another run", "designs": 2, "chunk": 128}"#;
    fs::write(partial.join("manifest.json"), manifest).unwrap();
    for (extra, says) in [(None, "interrupted"), (Some("--resume"), "another run")] {
        let o = csea()
            .args(["optimize", "--profile", "knots", "--knots", "3", "--sweep"])
            .arg(&spec)
            .arg("--out")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(stderr.contains(says), "{extra:?}: {stderr}");
        assert!(!dir.path().join(".shapes.parquet.lock").exists(), "{extra:?}: a lock file left");
        assert_eq!(fs::read_to_string(partial.join("manifest.json")).unwrap(), manifest);
        assert!(!out.exists());
    }
}

/// `--constraint full-travel`: the output reaches the stroke within the input's travel (the
/// trapezoids of the knots add up to at least the stroke), never worse than the best equal-stroke
/// line (its boundary); refused for a line.
#[test]
fn a_full_travel_shape_reaches_the_stroke_within_the_input_travel() {
    let args = ["optimize", "--km", "2", "--profile", "knots", "--constraint", "full-travel"];
    let shape = json(&[&args[..], &["--json"]].concat());
    assert_eq!(shape["full_travel"], Value::Bool(true));
    let gr: Vec<f64> =
        shape["gr"].as_array().unwrap().iter().map(|g| g.as_f64().unwrap()).collect();
    let h = 0.2 / (gr.len() - 1) as f64;
    let travel: f64 = gr.windows(2).map(|w| 0.5 * (w[0] + w[1]) * h).sum();
    assert!(travel >= 0.2 * (1.0 - 1e-9), "x_out(stroke) = {travel}");
    let equal = json(&["optimize", "--km", "2", "--constraint", "equal-stroke", "--json"]);
    assert!(shape["v_liftoff"].as_f64().unwrap() >= equal["v_liftoff"].as_f64().unwrap() - 1e-9);
    let o = csea().args(["optimize", "--km", "2", "--constraint", "full-travel"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// `--vary`: the co-design's answer is a design `csea stroke` confirms, every varied value with
/// its box and what limits it; bad requests exit 2 naming what is wrong.
#[test]
fn a_codesign_reports_a_design_that_csea_stroke_confirms() {
    let opt = json(&[
        "optimize",
        "--transmission",
        "sea",
        "--km",
        "2",
        "--vary",
        "spring_k=20:40",
        "--json",
    ]);
    assert_eq!(opt["objective"], "apex_height");
    let k = &opt["vary"][0];
    assert_eq!(
        (&k["name"], &k["limited_by"], &k["default_box"]),
        (&"spring_k".into(), &"upper".into(), &false.into())
    );
    let stroke = json(&[
        "stroke",
        "--transmission",
        "sea",
        "--km",
        "2",
        "--set",
        "integrator=adaptive",
        "--set",
        &format!("spring_k={:e}", k["value"].as_f64().unwrap()),
        "--json",
    ]);
    assert_eq!(stroke["apex_height"], opt["value"], "{stroke}\n{opt}");
    assert_eq!(stroke["apex_height"], opt["outcomes"]["apex_height"]);
    // A bound on any outcome, the default box, and the text naming both.
    let o = csea()
        .args(["optimize", "--km", "2", "--vary", "spring_k", "--vary", "r=0:12"])
        .args(["--constraint", "peak_output_force<=12", "--minimize", "electrical_energy"])
        .args(["--constraint", "apex_height>=0.9"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("electrical_energy minimised over spring_k, r (cvt"), "{text}");
    assert!(text.contains("box 12.2625 to 196.2 N/m, the default"), "{text}");
    assert!(
        text.contains("bound apex_height >= 0.9") && text.contains("bound peak_output_force <= 12"),
        "{text}"
    );
    for (args, says) in [
        (vec!["--vary", "transmission"], "not a numeric parameter"),
        (vec!["--vary", "spring_k=5:1"], "LO < HI"),
        (vec!["--vary", "km"], "give its box"),
        (vec!["--transmission", "sea", "--vary", "g0=1:3"], "does not apply"),
        (vec!["--constraint", "x_liftoff>=0.1"], "goes with --vary"),
        (vec!["--vary", "spring_k", "--constraint", "x_lift>=0.1"], "is not an outcome"),
        (vec!["--vary", "spring_k", "--maximize", "apex"], "objective \"apex\""),
        (vec!["--vary", "spring_k", "--pareto", "5"], "cannot be used with"),
    ] {
        let o = csea().arg("optimize").args(&args).output().unwrap();
        let msg = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {msg}");
        assert!(msg.contains(says), "{args:?}: {msg}");
    }
}

/// `csea breakeven`: the tie's value, bracket and both variants there (each variant's outcome
/// what `csea stroke` gives at the value); each refusal exits 2 naming its cause.
#[test]
fn breakeven_reports_a_tie_that_csea_stroke_confirms() {
    let tie = json(&[
        "breakeven",
        "--km",
        "2",
        "--param",
        "cvt_efficiency",
        "--range",
        "0.5:1",
        "--json",
    ]);
    let x = tie["value"].as_f64().unwrap();
    let (lo, hi) = (tie["bracket"][0].as_f64().unwrap(), tie["bracket"][1].as_f64().unwrap());
    let tol = tie["tol"].as_f64().unwrap();
    assert!(lo <= x && x <= hi && hi - lo <= 2.0 * tol * (1.0 + 1e-6), "{tie}");
    for (k, t) in [("a", "cvt"), ("b", "sea")] {
        let stroke = json(&[
            "stroke",
            "--km",
            "2",
            "--transmission",
            t,
            "--set",
            "integrator=adaptive",
            "--set",
            &format!("cvt_efficiency={x:e}"),
            "--json",
        ]);
        assert_eq!(stroke["apex_height"], tie[k]["outcomes"]["apex_height"], "{t}");
    }
    for (args, says) in [
        (vec!["--param", "transmission", "--range", "0:1"], "a numeric parameter"),
        (vec!["--km", "2", "--param", "cvt_efficiency", "--range", "0.95:1"], "same sign"),
        (
            vec!["--param", "cvt_efficiency", "--range", "0.5:1", "--z", "joule_heat"],
            "joule_heat is null",
        ),
        (vec!["--param", "cvt_efficiency", "--range", "1:0.5"], "LO < HI"),
        (
            vec!["--param", "km", "--range", "0:3", "--compare", "km=0,1"],
            "other than the parameter",
        ),
    ] {
        let o = csea().arg("breakeven").args(&args).output().unwrap();
        let msg = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {msg}");
        assert!(msg.contains(says), "{args:?}: {msg}");
    }
}

/// docs/optimize.md names every column of the line and shape maps, and every `…_paper_cvt`,
/// `…_sea` and `…_best_line` name it gives is a column of one of them (by the objective that
/// names it).
#[test]
fn docs_name_the_columns_of_the_maps() {
    let docs =
        fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/optimize.md")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("motors.toml");
    fs::write(&spec, "name = \"motors\"\n[axes]\nkm = { values = [2.0] }\n").unwrap();
    let mut columns = Vec::new();
    for (i, args) in [
        &["--objective", "max-height"][..],
        &["--objective", "max-takeoff-velocity"],
        &["--objective", "max-v"],
        &["--profile", "knots", "--knots", "3"],
        &["--vary", "spring_k"],
    ]
    .iter()
    .enumerate()
    {
        let out = dir.path().join(format!("map{i}.parquet"));
        let mut cmd = csea();
        cmd.arg("optimize").args(*args).arg("--sweep").arg(&spec).arg("--out").arg(&out);
        let o = cmd.arg("--quiet").output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let reader = SerializedFileReader::new(fs::File::open(&out).unwrap()).unwrap();
        let schema = reader.metadata().file_metadata().schema_descr_ptr();
        let names = schema.columns().iter().map(|c| c.name().to_string());
        // The co-design map's outcome columns are docs/formats.md's (named there), its varied
        // parameter's docs/model.md's.
        let outcome = |c: &str| csea_dynamics::OUTCOMES.iter().any(|o| o.name == c);
        let elsewhere = |c: &String| i == 4 && (outcome(c) || c == "spring_k");
        columns.extend(names.filter(|c| !elsewhere(c)));
    }
    for c in columns.iter().filter(|c| !c.starts_with("gr_") && c.as_str() != "km") {
        let c = if c.ends_with("_limited_by") { "NAME_limited_by" } else { c.as_str() };
        assert!(docs.contains(&format!("`{c}`")), "docs/optimize.md does not name `{c}`");
    }
    let named = docs.split('`').skip(1).step_by(2);
    for n in named.filter(|n| ["_paper_cvt", "_sea", "_best_line"].iter().any(|s| n.ends_with(s))) {
        let n = n.trim_start_matches("gain_over");
        let known = columns.iter().any(|c| c.ends_with(n) || c == n);
        assert!(known, "docs/optimize.md names `{n}`, which no map has");
    }
}

/// The baseline "paper's CVT" is the paper's criteria applied to the design at hand: G0 = 2,
/// R = 0.99·G0/x_c with x_c = min(stroke, F0/k) — (2, 9.9) on the paper's robot, (2, 13.2) for a
/// 0.15 m stroke — and its outcomes are those of `csea stroke` at that CVT.
#[test]
fn the_baseline_is_the_papers_criteria_on_the_design_at_hand() {
    for (stroke, r) in [(0.2, 0.99 * 2.0 / 0.2), (0.15, 0.99 * 2.0 / 0.15)] {
        let set = format!("stroke={stroke}");
        let v = json(&["optimize", "--km", "2", "--set", &set, "--json"]);
        assert_eq!(v["paper_criteria"]["g0"].as_f64(), Some(2.0));
        let got = v["paper_criteria"]["r"].as_f64().unwrap();
        assert!((got - r).abs() < 1e-12, "{stroke}: {got} against {r}");
        let r_set = format!("r={got:?}");
        let s = json(&[
            "stroke",
            "--km",
            "2",
            "--set",
            &set,
            "--set",
            &r_set,
            "--set",
            "integrator=adaptive",
            "--json",
        ]);
        assert_eq!(v["paper_cvt"]["apex_height"], s["apex_height"], "{stroke}");
        assert_eq!(v["paper_cvt"]["v_liftoff"], s["v_liftoff"], "{stroke}");
    }
}

/// `--vary … --sweep`: one file holds the best spring of the SEA and of the C-SEA at each motor,
/// every row exactly the co-design of its design alone (`csea optimize --vary … --json`), with
/// what limits it; the Python package writes the same table (python/tests/test_parity.py).
/// Refusals before any work name the file and the cause.
#[test]
fn codesign_map_rows_are_each_designs_codesign() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("motors.toml");
    fs::write(
        &spec,
        "name = \"motors\"\n[axes]\ntransmission = { values = [\"cvt\", \"sea\"] }\n\
         km = { values = [1.0, 2.0] }\n",
    )
    .unwrap();
    let out = dir.path().join("motors.optimize.parquet");
    let o = csea()
        .args(["optimize", "--vary", "spring_k=10:200", "--quiet", "--sweep"])
        .arg(&spec)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("4 co-designed"));
    let reader = SerializedFileReader::new(fs::File::open(&out).unwrap()).unwrap();
    let rows: Vec<_> = reader.get_row_iter(None).unwrap().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 4);
    let get = |r: &parquet::record::Row, name: &str| -> Field {
        r.get_column_iter().find(|(n, _)| n.as_str() == name).expect(name).1.clone()
    };
    let mut limited = 0;
    for r in &rows {
        let (Field::Str(t), Field::Double(km)) = (get(r, "transmission"), get(r, "km")) else {
            panic!("axes")
        };
        let alone = json(&[
            "optimize",
            "--vary",
            "spring_k=10:200",
            "--transmission",
            &t,
            "--km",
            &format!("{km:e}"),
            "--json",
        ]);
        let vary = &alone["vary"][0];
        assert_eq!(get(r, "spring_k"), Field::Double(vary["value"].as_f64().unwrap()), "{t} {km}");
        let apex = alone["outcomes"]["apex_height"].as_f64().unwrap();
        assert_eq!(get(r, "apex_height"), Field::Double(apex));
        assert_eq!(get(r, "objective"), Field::Double(alone["value"].as_f64().unwrap()));
        let side = vary["limited_by"].as_str().unwrap_or("");
        assert_eq!(get(r, "spring_k_limited_by"), Field::Str(side.into()));
        limited += usize::from(!side.is_empty());
        assert_eq!(get(r, "status"), Field::Str("ok".into()));
    }
    // The SEA at km = 1 wants a spring stiffer than 200 N/m: the box holds it, and says so.
    assert_eq!(limited, 1);
    let info = csea().arg("info").arg(&out).output().unwrap();
    assert!(String::from_utf8_lossy(&info.stdout).contains("each design co-designed"));
    // With the CVT's r varied too, an SEA row varies only its spring (the same problem as above,
    // so the same answer), its r null and "not used".
    let both = dir.path().join("both.optimize.parquet");
    let o = csea()
        .args(["optimize", "--vary", "spring_k=10:200", "--vary", "r=0:12", "--quiet", "--sweep"])
        .arg(&spec)
        .arg("--out")
        .arg(&both)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let reader = SerializedFileReader::new(fs::File::open(&both).unwrap()).unwrap();
    let with_r: Vec<_> = reader.get_row_iter(None).unwrap().map(|r| r.unwrap()).collect();
    for (a, b) in rows.iter().zip(&with_r) {
        if get(a, "transmission") == Field::Str("sea".into()) {
            assert_eq!(get(a, "spring_k"), get(b, "spring_k"));
            assert_eq!(get(b, "r"), Field::Null);
            assert_eq!(get(b, "r_limited_by"), Field::Str("not used".into()));
        } else {
            assert!(matches!(get(b, "r"), Field::Double(r) if (0.0..=12.0).contains(&r)));
        }
    }
    // Refused before any work, naming the cause; no output written.
    let bad = dir.path().join("bad.optimize.parquet");
    for (args, says) in [
        (&["--vary", "km=0:3"][..], "axis km"),
        (&["--vary", "spring_k", "--set", "stroke=0.15"], "sweep file"),
    ] {
        let o = csea()
            .arg("optimize")
            .args(args)
            .arg("--sweep")
            .arg(&spec)
            .arg("--out")
            .arg(&bad)
            .output()
            .unwrap();
        let msg = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {msg}");
        assert!(msg.contains(says) && msg.contains("motors.toml"), "{args:?}: {msg}");
        assert!(!bad.exists());
    }
    // A parameter no design of the grid has is refused.
    let seas = dir.path().join("seas.toml");
    fs::write(
        &seas,
        "name = \"seas\"\n[base]\ntransmission = \"sea\"\n[axes]\nkm = { values = [1.0] }\n",
    )
    .unwrap();
    let o = csea().args(["optimize", "--vary", "g0=1:3", "--sweep"]).arg(&seas).output().unwrap();
    let msg = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.contains("applies to no design") && msg.contains("seas.toml"), "{msg}");
    // The CVT maps refuse a design flag beside a sweep file too (it would not be used).
    let o = csea().args(["optimize", "--km", "3", "--sweep"]).arg(&spec).output().unwrap();
    let msg = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.contains("--km") && msg.contains("sweep file"), "{msg}");
    // verify refuses an optimised table, saying what it is.
    let o = csea().arg("verify").arg(&out).output().unwrap();
    let msg = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.contains("optimised table"), "{msg}");
}
