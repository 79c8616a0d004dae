//! `csea sweep`, `merge` and `info` as a user runs them, including real processes killed mid-run.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command as Std, Stdio};
use std::time::{Duration, Instant};

use assert_cmd::Command;
use assert_cmd::cargo::cargo_bin;

fn csea() -> Command {
    Command::cargo_bin("csea").unwrap()
}

/// 2 × 60 × 1000 = 120,000 designs, 15 chunks: a few seconds on two cores.
const LONG: &str = r#"
name = "long"
[base]
horizon = 0.2
[axes]
transmission = { values = ["cvt", "sea"] }
m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 60 }
km = { spacing = "linear", from = 0.0, to = 6.0, points = 1000 }
"#;

fn write_spec(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

fn spawn(spec: &Path, out: &Path, extra: &[&str]) -> Child {
    Std::new(cargo_bin("csea"))
        .arg("sweep")
        .arg(spec)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--threads", "2"])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn chunks(out: &Path) -> usize {
    let partial =
        out.with_file_name(format!(".{}.partial", out.file_name().unwrap().to_string_lossy()));
    fs::read(partial.join("checkpoints.log"))
        .map(|log| csea_sweep::checkpoint::records(&log).len())
        .unwrap_or(0)
}

/// Kills a running sweep once it has checkpointed a chunk or two, with `signal`.
fn interrupt(spec: &Path, out: &Path, signal: &str) {
    let mut child = spawn(spec, out, &[]);
    let t0 = Instant::now();
    while chunks(out) < 2 {
        assert!(t0.elapsed() < Duration::from_secs(120), "no checkpoint appeared");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before it could be interrupted"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    Std::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    let status = child.wait().unwrap();
    assert!(!status.success(), "{signal} ended the run");
    assert!(!out.exists(), "an interrupted run leaves no results file");
}

#[test]
fn a_killed_sweep_resumes_to_exactly_the_uninterrupted_table() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), "long.toml", LONG);
    let clean = dir.path().join("clean.parquet");
    csea().arg("sweep").arg(&spec).arg("--out").arg(&clean).arg("--quiet").assert().success();
    let expected = fs::read(&clean).unwrap();

    for signal in ["-KILL", "-INT"] {
        let out = dir.path().join(format!("r{signal}.parquet"));
        interrupt(&spec, &out, signal);
        // Without --resume (or --force) the checkpoints are not thrown away.
        let o = csea().arg("sweep").arg(&spec).arg("--out").arg(&out).output().unwrap();
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
        // Killed again during the resume, then resumed to the end.
        interrupt_resume(&spec, &out);
        let o = csea()
            .arg("sweep")
            .arg(&spec)
            .arg("--out")
            .arg(&out)
            .args(["--resume", "--quiet"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let msg = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(!msg.contains(" 0 from checkpoints"), "the resume reused checkpoints: {msg}");
        assert_eq!(
            fs::read(&out).unwrap(),
            expected,
            "{signal}: resumed table equals the clean one"
        );
    }
}

/// A resume that is itself killed after checkpointing more chunks.
fn interrupt_resume(spec: &Path, out: &Path) {
    let before = chunks(out);
    let mut child = spawn(spec, out, &["--resume"]);
    let t0 = Instant::now();
    while chunks(out) < before + 2 {
        if child.try_wait().unwrap().is_some() || t0.elapsed() > Duration::from_secs(120) {
            return; // it finished first: nothing more to interrupt
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
}

#[test]
fn a_resume_against_a_changed_spec_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), "long.toml", LONG);
    let out = dir.path().join("r.parquet");
    interrupt(&spec, &out, "-KILL");
    let n = chunks(&out);
    fs::write(&spec, LONG.replace("to = 6.0", "to = 5.0")).unwrap();
    let o = csea().arg("sweep").arg(&spec).arg("--out").arg(&out).arg("--resume").output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(msg.contains("cannot resume") && msg.contains("different spec"), "{msg}");
    assert_eq!(chunks(&out), n, "the checkpoints are untouched");
}

#[test]
fn a_bad_spec_exits_2_and_touches_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("keep.parquet");
    fs::write(&out, b"precious").unwrap();
    let spec = write_spec(
        dir.path(),
        "bad.toml",
        "name = \"bad\"\n[axes]\nm2 = { spacing = \"geometric\", from = 0.0, to = 0.1, points = 5 }\n",
    );
    let o = csea().arg("sweep").arg(&spec).arg("--out").arg(&out).arg("--force").output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        msg.contains("bad.toml:3") && msg.contains("axes.m2.from") && msg.contains("> 0"),
        "{msg}"
    );
    assert_eq!(fs::read(&out).unwrap(), b"precious");
    let o = csea().args(["sweep", "no/such/file.toml"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no/such/file.toml"));
}

#[test]
fn plain_progress_is_a_few_lines_and_info_summarises() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), "long.toml", LONG);
    let out = dir.path().join("r.parquet");
    let o = csea().arg("sweep").arg(&spec).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success());
    let lines = String::from_utf8_lossy(&o.stderr).lines().count();
    assert!((2..=7).contains(&lines), "{lines} lines of progress");
    let o = csea().arg("info").arg(&out).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("120000 of 120000")
            && text.contains("lift_off")
            && text.contains("spec sha256"),
        "{text}"
    );
    // Sharded into a directory, merged back: same bytes.
    let shards = dir.path().join("shards");
    for i in 0..3 {
        csea()
            .arg("sweep")
            .arg(&spec)
            .arg("--out")
            .arg(&shards)
            .args(["--quiet", "--shard", &format!("{i}/3")])
            .assert()
            .success();
    }
    let merged = dir.path().join("merged.parquet");
    csea().arg("merge").arg(&shards).arg("--out").arg(&merged).assert().success();
    assert_eq!(fs::read(&merged).unwrap(), fs::read(&out).unwrap());
    csea().arg("merge").arg(&shards).arg("--out").arg(&merged).assert().code(2);
    // The shard directory reads as one dataset in Python polars, where it is installed.
    let script = format!(
        "import polars as pl\ndf = pl.scan_parquet('{}/*.parquet').collect()\nassert df.height == 120000\nassert df['design'].to_list() == list(range(120000))\nprint('ok')",
        shards.display()
    );
    match Std::new("python3").args(["-c", "import polars"]).status() {
        Ok(s) if s.success() => {
            let o = Std::new("python3").args(["-c", &script]).output().unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
        _ => eprintln!("skipped the Python polars check: python3 with polars is not installed"),
    }
}
