//! The single-stroke commands, run as a user runs them.

use assert_cmd::Command;
use serde_json::Value;

fn csea() -> Command {
    Command::cargo_bin("csea").unwrap()
}

fn json(args: &[&str]) -> Value {
    let out = csea().args(args).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// docs/model.md, Simulation 2, SEA: v_max 3.5688 m/s.
/// `csea stroke --json` holds every parameter and every outcome the model declares; of an SEA the
/// CVT's parameters are null (as in a results file), and the text says they are the CVT's.
#[test]
fn stroke_json_has_every_output_and_parameter() {
    let v = json(&["stroke", "--transmission", "sea", "--km", "2", "--json"]);
    let m = v.as_object().unwrap();
    for p in csea_dynamics::ParamName::ALL {
        let value = m.get(p.as_str()).unwrap_or_else(|| panic!("missing {p:?}"));
        assert_eq!(value.is_null(), p.cvt_only() || p.as_str() == "force_limit", "{p:?}: {value}");
    }
    for c in csea_dynamics::OUTCOMES {
        assert!(m.contains_key(c.name), "missing {}", c.name);
    }
    for key in ["steps", "status", "rhs_evals"] {
        assert!(m.contains_key(key), "missing {key}");
    }
    assert!((v["v_max"].as_f64().unwrap() - 3.5688).abs() < 5e-5);
    assert_eq!(v["status"], "lift_off");
    assert_eq!(v["transmission"], "sea");
    // The C-SEA's own: numbers.
    let v = json(&["stroke", "--km", "2", "--json"]);
    assert_eq!((v["g0"].as_f64(), v["r"].as_f64()), (Some(2.0), Some(9.9)));
    let out = csea().args(["stroke", "--transmission", "sea"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    let g0 = text.lines().find(|l| l.trim_start().starts_with("g0 ")).unwrap();
    assert!(g0.contains("- (the CVT's: not used by the SEA)"), "{g0}");
}

#[test]
fn set_overrides_any_parameter() {
    let v = json(&["stroke", "--set", "m2=0.05", "--set", "r=0", "--set", "g0=1", "--json"]);
    assert_eq!(
        (v["m2"].as_f64(), v["r"].as_f64(), v["g0"].as_f64()),
        (Some(0.05), Some(0.0), Some(1.0))
    );
}

#[test]
fn a_stroke_without_lift_off_has_null_outcomes() {
    let v = json(&["stroke", "--km", "8", "--set", "horizon=0.2", "--json"]);
    assert_eq!(v["status"], "no_lift_off");
    for c in csea_dynamics::OUTCOMES {
        assert!(v[c.name].is_null(), "{} should be null", c.name);
    }
}

#[test]
fn stroke_table_is_readable_with_units() {
    let out = csea().args(["stroke"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    // Every outcome on a line of its own: its name, then its value in its unit, or why it has
    // none (docs/model.md's ideal actuator has no Joule heat).
    for c in csea_dynamics::OUTCOMES {
        let line = text.lines().find(|l| l.split_whitespace().next() == Some(c.name));
        let line = line.unwrap_or_else(|| panic!("no line for {}: {text}", c.name));
        let unit = line.trim_end().ends_with(&format!(" {}", c.unit));
        assert!(unit || line.contains("not defined for this design"), "{line}");
    }
    assert!(text.contains("km                       0 N·s/m"), "{text}");
}

#[test]
fn every_invalid_input_exits_2_with_one_clear_line() {
    let cases: &[(&[&str], &str)] = &[
        (&["--m2", "0"], "m2"),
        (&["--m2", "-1"], "m2"),
        (&["--km", "-0.1"], "km"),
        (&["--set", "m2=nan"], "m2"),
        (&["--set", "body_mass=0"], "body_mass"),
        (&["--set", "spring_k=-1"], "spring_k"),
        (&["--set", "stroke=0"], "stroke"),
        (&["--set", "stall_force=0"], "stall_force"),
        (&["--set", "dt=0"], "dt"),
        (&["--set", "horizon=-1"], "horizon"),
        (&["--set", "dt=2"], "dt"),
        (&["--set", "gravity=inf"], "gravity"),
        (&["--set", "r=10"], "r"),
        (&["--set", "g0=0"], "g0"),
        (&["--set", "mass=1"], "mass"),
        (&["--set", "transmission=gearbox"], "transmission"),
        (&["--set", "km"], "km"),
    ];
    for (args, name) in cases {
        let out = csea().arg("stroke").args(*args).output().unwrap();
        if *name == "r" {
            // The gear ratio's rule, as it is: positive until the output reaches the stroke.
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains("until the output reaches the stroke"), "{err}");
        }
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(name), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn table1_json_compares_every_printed_number() {
    let v = json(&["table1", "--json"]);
    let rows = v.as_array().unwrap();
    let find = |case: &str, q: &str| {
        rows.iter()
            .find(|r| r["case"] == case && r["quantity"] == q)
            .unwrap_or_else(|| panic!("{case} {q}"))
    };
    // docs/model.md "this specification" column.
    assert!((find("Sim. 1 C-SEA", "v_max")["engine"].as_f64().unwrap() - 3.9377).abs() < 5e-5);
    assert!((find("Sim. 2 C-SEA", "v_max")["engine"].as_f64().unwrap() - 3.8126).abs() < 5e-5);
    assert_eq!(find("Sim. 2 SEA", "v_max")["paper"].as_f64(), Some(3.57));
    assert_eq!(
        find("Sim. 1 SEA", "peak_output_force")["agrees"],
        false,
        "9.81 N is F0, not the simulated 9.657 N"
    );
    let table = csea().arg("table1").output().unwrap();
    let text = String::from_utf8(table.stdout).unwrap();
    assert!(text.contains("Sim. 2 SEA") && text.contains("3.5688"), "{text}");
}

#[test]
fn trace_and_kinematic_write_csv_with_named_columns() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("trace.csv");
    csea().args(["trace", "--transmission", "cvt", "--out"]).arg(&trace).assert().success();
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time,x_u,v_u,x_in,x_out,v_body,a_body,F_in,F_out,Gr,F_act");
    assert_eq!(
        lines.count(),
        1175,
        "1174 steps (docs/model.md: t_liftoff 0.1174 s) plus the initial state"
    );
    // An existing file is not overwritten without --force.
    csea().args(["trace", "--out"]).arg(&trace).assert().code(2);
    csea().args(["trace", "--force", "--out"]).arg(&trace).assert().success();

    let kin = dir.path().join("kin.csv");
    csea().args(["kinematic", "--points", "11", "--out"]).arg(&kin).assert().success();
    let text = std::fs::read_to_string(&kin).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "x_in,F_in,Gr,MA,x_out,F_out");
    let first: Vec<f64> = lines.next().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(first[0], 0.0);
    assert!((first[5] - 4.905).abs() < 1e-12, "F_out(0) = k·x_max/G0");
    csea().args(["kinematic", "--set", "r=11", "--force", "--out"]).arg(&kin).assert().code(2);
}

#[test]
fn trace_and_kinematic_write_parquet_by_extension() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let dir = tempfile::tempdir().unwrap();
    for (cmd, rows, first) in [("trace", 1175, "time"), ("kinematic", 401, "x_in")] {
        let path = dir.path().join(format!("{cmd}.parquet"));
        csea().args([cmd, "--out"]).arg(&path).assert().success();
        let r = SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap();
        assert_eq!(r.metadata().file_metadata().num_rows(), rows, "{cmd}");
        let schema = r.metadata().file_metadata().schema_descr();
        assert_eq!(schema.column(0).name(), first);
        assert!((0..schema.num_columns()).any(|i| schema.column(i).name() == "F_out"));
    }
}

/// `csea converge`: Euler rows at each dt and the adaptive reference (docs/model.md: Sim. 2 SEA
/// converges to 3.5692 m/s).
#[test]
fn converge_lists_euler_rows_and_the_adaptive_reference() {
    let v =
        json(&["converge", "--transmission", "sea", "--km", "2", "--dts", "1e-4,1e-5", "--json"]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[2]["integrator"], "adaptive");
    assert!((rows[2]["v_max"].as_f64().unwrap() - 3.5692).abs() < 1e-4);
    let (e4, e5) =
        (rows[0]["v_max_error"].as_f64().unwrap(), rows[1]["v_max_error"].as_f64().unwrap());
    assert!((e4 / e5 - 10.0).abs() < 1.0, "first order: {e4} / {e5}");
    let v = json(&["stroke", "--set", "integrator=adaptive", "--json"]);
    assert_eq!(v["integrator"], "adaptive");
    // Dormand–Prince's seven stages, the first one the step before's last: six new evaluations
    // per step, one for the first step's start, more for rejected steps and located events.
    assert!(v["rhs_evals"].as_u64().unwrap() > 6 * v["steps"].as_u64().unwrap());
    // The adaptive integrator's stroke traced: its start, accepted steps and located events,
    // ending at the state the stroke's outcome reports.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("adaptive.csv");
    let o = csea()
        .args(["trace", "--km", "2", "--set", "integrator=adaptive", "--out"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stroke = json(&["stroke", "--km", "2", "--set", "integrator=adaptive", "--json"]);
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert!(rows.len() as u64 > stroke["steps"].as_u64().unwrap(), "a row per step and event");
    let last = rows.last().unwrap();
    let (t, v): (f64, f64) = (last[0].parse().unwrap(), last[5].parse().unwrap());
    assert_eq!(t, stroke["t_liftoff"].as_f64().unwrap());
    assert_eq!(v, stroke["v_liftoff"].as_f64().unwrap());
}

#[test]
fn a_knots_profile_runs_and_an_invalid_one_exits_2_naming_the_knot() {
    let knots = ["profile=knots", "knots=3", "gr_0=2", "gr_1=1.2"];
    let set = |extra: &str| {
        let mut args = vec!["stroke".to_string(), "--json".to_string()];
        for a in knots.iter().copied().chain([extra]) {
            args.extend(["--set".to_string(), a.to_string()]);
        }
        csea().args(&args).output().unwrap()
    };
    let ok = set("gr_2=0.6");
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let v: Value = serde_json::from_slice(&ok.stdout).unwrap();
    assert_eq!(v["gr_2"], 0.6, "{v}");
    assert_eq!(v["gr_3"], Value::Null, "unset knots are null");
    let bad = set("gr_2=-2");
    assert_eq!(bad.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(msg.contains("gr_2") && msg.contains("Gr reaches 0 at x_in"), "{msg}");
}
