//! The rough edges a new user hits, each one fixed: flags refused by name, a missing file as bad
//! input (exit 2), a closed pipe that ends the command quietly, the paper's verdict only on the
//! paper's design, and warnings where an answer is the horizon's.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command as Process, Stdio};

use assert_cmd::Command;
use assert_cmd::cargo::CommandCargoExt;

fn csea() -> Command {
    Command::cargo_bin("csea").unwrap()
}

fn stderr_of(args: &[&str], path: &Path, code: i32) -> String {
    let o = csea().args(args).arg(path).output().unwrap();
    assert_eq!(o.status.code(), Some(code), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stderr).unwrap()
}

fn sweep(dir: &Path, name: &str, text: &str) -> PathBuf {
    let spec = dir.join(format!("{name}.toml"));
    std::fs::write(&spec, text).unwrap();
    let out = dir.join(format!("{name}.parquet"));
    csea().arg("sweep").arg(&spec).arg("--out").arg(&out).arg("--quiet").assert().success();
    out
}

/// The Fig. 5 grid at a coarse resolution: its 0.2 s horizon cuts the slowest strokes short.
const FIG5: &str = r#"name = "coarse"
[base]
horizon = 0.2
[axes]
transmission = { values = ["cvt", "sea"] }
m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 12 }
km = { spacing = "geometric", from = 0.01, to = 5.0, points = 11, include_zero = true }
"#;

#[test]
fn a_log10_prefix_on_x_and_a_by_without_compare_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let r = sweep(dir.path(), "coarse", FIG5);
    let err = stderr_of(&["fit", "--x", "log10_km", "--y", "m2"], &r, 2);
    assert!(err.contains("--x log10_km") && err.contains("goes on y only"), "{err}");
    let library = err.replacen("--x log10_km", "", 1);
    assert!(
        !library.contains("--"),
        "the library's words name no flag (the CLI words the input): {err}"
    );
    let err = stderr_of(&["fit", "--y", "log10_km"], &r, 2);
    assert!(err.contains("log10 of the x axis"), "{err}");
    let out = dir.path().join("maps");
    let err = stderr_of(&["map", "--by", "m2", "--out", out.to_str().unwrap()], &r, 2);
    assert!(err.contains("--by m2") && err.contains("compare = AXIS=A,B"), "{err}");
}

#[test]
fn a_missing_input_file_is_bad_input() {
    let missing = Path::new("/nonexistent/results.parquet");
    for args in [vec!["info"], vec!["fit"], vec!["sweep"]] {
        let err = stderr_of(&args, missing, 2);
        assert!(err.contains("/nonexistent/results.parquet"), "{args:?}: {err}");
    }
}

#[test]
fn a_closed_pipe_ends_the_command_quietly() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps/fig5.toml");
    let mut child = Process::cargo_bin("csea")
        .unwrap()
        .args(["sweep", "--dry-run"])
        .arg(&spec)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read one byte and hang up, as `| head -c 1` does.
    let mut stdout = child.stdout.take().unwrap();
    let mut one = [0u8; 1];
    stdout.read_exact(&mut one).unwrap();
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{err}");
}

#[test]
fn the_papers_verdict_is_given_on_the_papers_design_only_and_the_horizon_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let paper = sweep(dir.path(), "coarse", FIG5);
    let fit = |path: &Path| -> serde_json::Value {
        let o = csea().args(["fit", "--z", "v_max", "--json"]).arg(path).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let v = fit(&paper);
    assert!(v["verdict"].is_string(), "the paper's design gets the paper's verdict: {v}");
    // The horizon cuts some of its strokes, which lift off with 5× the horizon.
    assert!(v["horizon"]["no_lift_off"].as_u64().unwrap() > 0, "{v}");
    assert!(v["horizon"]["lift_off_later"].as_u64().unwrap() > 0, "{v}");
    let text = csea().args(["fit", "--z", "v_max"]).arg(&paper).output().unwrap();
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("warning:") && text.contains("the horizon's"), "{text}");
    let info = csea().arg("info").arg(&paper).output().unwrap();
    let info = String::from_utf8(info.stdout).unwrap();
    assert!(info.contains("horizon      warning"), "{info}");
    // Another stroke length: no red-line verdict, and a horizon long enough to decide nothing.
    let other = FIG5.replace("horizon = 0.2", "horizon = 1.0\nstroke = 0.15\nr = 9.9");
    let other = sweep(dir.path(), "other", &other.replace("\"coarse\"", "\"other\""));
    let v = fit(&other);
    assert_eq!(
        v.get("verdict"),
        Some(&serde_json::Value::Null),
        "no paper's verdict for another stroke: {v}"
    );
    assert_eq!(v["horizon"]["lift_off_later"].as_u64(), Some(0), "{v}");
}

/// `sweeps/crossover_stroke.toml`: one sweep over three strokes with the paper's design criteria
/// derived per design (k from M·g·h = ½·k·x_max², F0 = k·x_max, R = 0.99·k·G0/F0), which `fit`,
/// `info` and `map` read like any sweep; the derived values are the closed forms at each stroke.
#[test]
fn the_stroke_study_derives_the_design_criteria_per_design() {
    let dir = tempfile::tempdir().unwrap();
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps/crossover_stroke.toml");
    let out = dir.path().join("stroke.parquet");
    csea().arg("sweep").arg(&spec).arg("--out").arg(&out).arg("--quiet").assert().success();
    let file = std::fs::File::open(&out).unwrap();
    let reader = parquet::file::reader::SerializedFileReader::new(file).unwrap();
    use parquet::file::reader::FileReader;
    let mut seen = 0;
    for row in reader.get_row_iter(None).unwrap().step_by(997) {
        let row = row.unwrap();
        let get = |name: &str| match row.get_column_iter().find(|(n, _)| n.as_str() == name) {
            Some((_, parquet::record::Field::Double(x))) => *x,
            other => panic!("{name}: {other:?}"),
        };
        let (stroke, k) = (get("stroke"), get("spring_k"));
        let expected_k = 2.0 * 0.1 * 9.81 * 1.0 / stroke.powi(2);
        assert!((k - expected_k).abs() < 1e-12 * expected_k, "{stroke}: {k}");
        assert!((get("stall_force") - k * stroke).abs() < 1e-12 * k);
        let sea = row
            .get_column_iter()
            .any(|(n, f)| n == "transmission" && *f == parquet::record::Field::Str("sea".into()));
        let r = row.get_column_iter().find(|(n, _)| n.as_str() == "r").unwrap().1;
        if sea {
            // The CVT slope means nothing for an SEA: null there.
            assert_eq!(*r, parquet::record::Field::Null);
        } else {
            assert!((get("r") - 0.99 * 2.0 / stroke).abs() < 1e-12 * get("r"));
        }
        seen += 1;
    }
    assert!(seen >= 15);
    for args in [
        vec!["fit", "--compare", "stroke=0.1,0.3"],
        vec!["fit", "--compare", "transmission=cvt,sea"],
        vec!["info"],
    ] {
        csea().args(&args).arg(&out).assert().success();
    }
    let maps = dir.path().join("maps");
    csea()
        .args(["map", "--compare", "transmission=cvt,sea", "--out"])
        .arg(&maps)
        .arg(&out)
        .assert()
        .success();
    assert!(maps.join("family.png").exists());
}

#[test]
fn a_cyclic_unknown_or_invalid_derived_expression_exits_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    for (derived, says) in [
        (
            "spring_k = \"stall_force * 2\"\nstall_force = \"spring_k / 2\"",
            "read each other in a circle",
        ),
        ("spring_k = \"2 * mass\"", "reads `mass`, which is not a numeric parameter"),
        ("spring_k = \"2 * (stroke\"", "is not an expression"),
        ("r = \"20 * g0\"", "derived.r"),
    ] {
        let spec = dir.path().join("bad.toml");
        std::fs::write(&spec, format!("name = \"bad\"\n[derived]\n{derived}\n")).unwrap();
        let err = stderr_of(&["sweep", "--dry-run"], &spec, 2);
        assert!(err.contains(says) && err.contains("bad.toml"), "{derived}: {err}");
    }
}

/// `csea fit --z`: any outcome compared, `v_liftoff` (the jump) among them; an unknown one is
/// refused by name.
#[test]
fn fit_compares_any_outcome() {
    let dir = tempfile::tempdir().unwrap();
    let r = sweep(dir.path(), "coarse", FIG5);
    let o = csea().args(["fit", "--json", "--z", "v_liftoff"]).arg(&r).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["z"], "v_liftoff");
    assert_eq!(
        v.get("verdict"),
        Some(&serde_json::Value::Null),
        "the paper's verdict is about v_max: {v}"
    );
    let share = v["slices"][0]["grid"]["share_a"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&share));
    let err = stderr_of(&["fit", "--z", "speed"], &r, 2);
    assert!(err.contains("--z speed") && err.contains("v_liftoff"), "{err}");
}

/// An existing output, and the checkpoints of an interrupted run, name the remedy in the command
/// line's terms (the library's message is neutral; Python spells `force=True`), and the remedy
/// works.
#[test]
fn an_existing_output_names_the_command_lines_remedy() {
    let dir = tempfile::tempdir().unwrap();
    let out = sweep(dir.path(), "coarse", FIG5);
    let spec = dir.path().join("coarse.toml");
    let o = csea().arg("sweep").arg(&spec).arg("--out").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    let want = "exists; pass --force to overwrite it (or --resume to finish an interrupted run of \
                the same spec)";
    assert!(err.contains(want), "{err}");
    let shards = dir.path().join("shards");
    let shard = ["--shard", "0/1", "--quiet"];
    csea().arg("sweep").arg(&spec).arg("--out").arg(&shards).args(shard).assert().success();
    let o = csea().arg("merge").arg(&shards).arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.ends_with("exists; pass --force to overwrite it\n"), "{err}");
    // Checkpoints of an interrupted run beside a missing output.
    std::fs::remove_file(&out).unwrap();
    let partial = dir.path().join(".coarse.parquet.partial");
    std::fs::create_dir_all(&partial).unwrap();
    let o = csea().arg("sweep").arg(&spec).arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    let want = "interrupted run; pass --resume to continue it or --force to start over";
    assert!(err.contains(want), "{err}");
    csea()
        .arg("sweep")
        .arg(&spec)
        .arg("--out")
        .arg(&out)
        .args(["--force", "--quiet"])
        .assert()
        .success();
}
