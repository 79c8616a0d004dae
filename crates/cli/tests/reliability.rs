//! One writer per output, and clean stops on SIGTERM and SIGINT: a second run on a held output
//! exits 2 naming the holder, whatever its flags; a signalled run exits 143 / 130 within 2 s,
//! keeps its checkpoints and says how to resume; the resumed or the held run's table equals the
//! uninterrupted one byte for byte; so for an optimiser map (`csea optimize --sweep`).

use std::path::{Path, PathBuf};
use std::process::{Child, Command as Process, Stdio};
use std::time::{Duration, Instant};

use assert_cmd::Command;
use assert_cmd::cargo::cargo_bin;

/// Long enough on one thread to be caught running (800,000 designs, about 1 µs to 10 µs each).
const SPEC: &str = r#"name = "slow"
[axes]
transmission = { values = ["cvt", "sea"] }
m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 400 }
km = { spacing = "geometric", from = 0.01, to = 5.0, points = 1000 }
"#;

/// `csea sweep SPEC --out OUT FLAGS…`, run to its end.
fn sweep(spec: &Path, out: &Path, flags: &[&str]) -> std::process::Output {
    Command::cargo_bin("csea")
        .unwrap()
        .arg("sweep")
        .arg(spec)
        .arg("--out")
        .arg(out)
        .args(flags)
        .output()
        .unwrap()
}

fn setup(dir: &Path) -> PathBuf {
    let spec = dir.join("slow.toml");
    std::fs::write(&spec, SPEC).unwrap();
    spec
}

fn start(spec: &Path, out: &Path) -> Child {
    Process::new(cargo_bin("csea"))
        .arg("sweep")
        .arg(spec)
        .arg("--out")
        .arg(out)
        .args(["--threads", "1", "--quiet"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits (up to 20 s) until `ready` holds.
fn wait_for(what: &str, ready: impl Fn() -> bool) {
    let t0 = Instant::now();
    while !ready() {
        assert!(t0.elapsed() < Duration::from_secs(20), "waited 20 s for {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn uninterrupted(dir: &Path, spec: &Path) -> Vec<u8> {
    let out = dir.join("reference.parquet");
    assert!(sweep(spec, &out, &["--quiet"]).status.success());
    std::fs::read(out).unwrap()
}

#[test]
fn a_second_run_on_a_held_output_is_refused_naming_the_holder() {
    let dir = tempfile::tempdir().unwrap();
    let spec = setup(dir.path());
    let out = dir.path().join("held.parquet");
    let mut child = start(&spec, &out);
    let lock = dir.path().join(".held.parquet.lock");
    wait_for("the lock", || std::fs::read_to_string(&lock).is_ok_and(|t| t.contains("pid")));
    for flags in [&[][..], &["--resume"][..], &["--force"][..]] {
        let o = sweep(&spec, &out, flags);
        assert_eq!(o.status.code(), Some(2), "{flags:?}");
        let msg = String::from_utf8_lossy(&o.stderr);
        assert!(
            msg.contains(&format!("is being written by pid {}", child.id())),
            "{flags:?}: {msg}"
        );
    }
    assert!(child.wait().unwrap().success(), "the held run finishes");
    assert!(
        std::fs::read(&out).unwrap() == uninterrupted(dir.path(), &spec),
        "the held run's table"
    );
}

#[test]
fn sigterm_and_sigint_stop_cleanly_and_resume_gives_the_uninterrupted_table() {
    let dir = tempfile::tempdir().unwrap();
    let spec = setup(dir.path());
    let reference = uninterrupted(dir.path(), &spec);
    for (signal, code) in [("TERM", 143), ("INT", 130)] {
        let out = dir.path().join(format!("{signal}.parquet"));
        let mut child = start(&spec, &out);
        let partial = dir.path().join(format!(".{signal}.parquet.partial"));
        wait_for("a checkpoint", || {
            std::fs::read(partial.join("checkpoints.log"))
                .is_ok_and(|log| !csea_sweep::checkpoint::records(&log).is_empty())
        });
        let sent = Instant::now();
        assert!(
            Process::new("kill")
                .arg(format!("-{signal}"))
                .arg(child.id().to_string())
                .status()
                .unwrap()
                .success()
        );
        let status = child.wait().unwrap();
        let took = sent.elapsed();
        let mut err = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
        assert_eq!(status.code(), Some(code), "SIG{signal}: {err}");
        // How soon it stops is measured by `csea bench` (`shards.stop_latency_seconds`).
        eprintln!("SIG{signal}: stopped {took:?} after the signal");
        assert!(err.contains("interrupted:") && err.contains("--resume"), "SIG{signal}: {err}");
        assert!(!out.exists(), "SIG{signal}: no results file before the run is complete");
        let o = sweep(&spec, &out, &["--resume", "--quiet"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let resumed = String::from_utf8_lossy(&o.stderr);
        assert!(
            !resumed.contains(" 0 from checkpoints"),
            "SIG{signal}: the checkpoints were used: {resumed}"
        );
        assert!(std::fs::read(&out).unwrap() == reference, "SIG{signal}: resumed table differs");
    }
}

/// A 10^12-design grid: `--dry-run` answers at once (no pass over the designs) with the designs,
/// the estimated time and sizes and the free space; a real run exits 2 before any work, naming the
/// space it needs and the space there is, and writes no results and no lock file; so for a run
/// whose output is there.
#[test]
fn a_plan_before_work_and_no_run_that_cannot_fit_on_the_disk() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("huge.toml");
    std::fs::write(
        &spec,
        "name = \"huge\"\n[axes]\ntransmission = { values = [\"cvt\", \"sea\"] }\n\
         m2 = { spacing = \"geometric\", from = 0.001, to = 0.1, points = 1000000 }\n\
         km = { spacing = \"linear\", from = 0.0, to = 5.0, points = 500000 }\n",
    )
    .unwrap();
    let out = dir.path().join("huge.parquet");
    let o = sweep(&spec, &out, &["--dry-run"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan = String::from_utf8_lossy(&o.stdout);
    for w in ["1000000000000 designs", "122070313 chunks", "days", "TB", "free space", "not enough"]
    {
        assert!(plan.contains(w), "`{w}` not in {plan}");
    }
    let o = sweep(&spec, &out, &[]);
    assert_eq!(o.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        msg.contains("TB (results and checkpoints)") && msg.contains("are free there"),
        "{msg}"
    );
    assert!(!out.exists() && !dir.path().join(".huge.parquet.partial").exists(), "no work done");
    assert!(!dir.path().join(".huge.parquet.lock").exists(), "a refused run leaves no lock file");
    // So for a run refused because its output is there.
    std::fs::write(&out, b"not results").unwrap();
    let o = sweep(&spec, &out, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("exists; pass --force"), "{o:?}");
    assert!(!dir.path().join(".huge.parquet.lock").exists(), "a refused run leaves no lock file");
    assert_eq!(std::fs::read(&out).unwrap(), b"not results", "the output is untouched");
}

/// `csea optimize --sweep` runs on the same footing: `--dry-run` plans without work; a second run
/// on a held output is refused; SIGINT stops the map at a chunk, keeping the finished ones;
/// `--resume` computes the rest and writes the uninterrupted map's table byte for byte.
#[test]
fn an_interrupted_optimiser_map_resumes_to_the_uninterrupted_table() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("motors.toml");
    // 384 motors: three chunks of 128.
    std::fs::write(
        &spec,
        "name = \"motors\"\n[base]\nhorizon = 1.0\n[axes]\n\
         m2 = { spacing = \"geometric\", from = 0.001, to = 0.1, points = 16 }\n\
         km = { spacing = \"geometric\", from = 0.01, to = 5.0, points = 24 }\n",
    )
    .unwrap();
    let optimize = |out: &Path, flags: &[&str]| {
        Command::cargo_bin("csea")
            .unwrap()
            .args(["optimize", "--profile", "knots", "--knots", "3", "--sweep"])
            .arg(&spec)
            .arg("--out")
            .arg(out)
            .args(flags)
            .output()
            .unwrap()
    };
    let reference = dir.path().join("reference.parquet");
    let o = optimize(&reference, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let out = dir.path().join("map.parquet");
    let plan = optimize(&out, &["--dry-run"]);
    let text = String::from_utf8_lossy(&plan.stdout);
    assert!(plan.status.success() && text.contains("384 motors") && text.contains("3 chunks"));
    assert!(!out.exists() && !dir.path().join(".map.parquet.partial").exists(), "{text}");

    let mut child = Process::new(cargo_bin("csea"))
        .args(["optimize", "--profile", "knots", "--knots", "3", "--threads", "1", "--sweep"])
        .arg(&spec)
        .arg("--out")
        .arg(&out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let partial = dir.path().join(".map.parquet.partial");
    wait_for("a checkpoint", || {
        std::fs::read_dir(&partial)
            .is_ok_and(|d| d.flatten().any(|e| e.file_name().to_string_lossy().ends_with(".bin")))
    });
    // One writer per output: a second run on it is refused, naming the first.
    let second = optimize(&out, &["--resume"]);
    let msg = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{msg}");
    assert!(msg.contains(&format!("is being written by pid {}", child.id())), "{msg}");
    assert!(
        Process::new("kill").arg("-INT").arg(child.id().to_string()).status().unwrap().success()
    );
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted:") && err.contains("--resume"), "{err}");
    assert!(!out.exists(), "no table before the map is complete");
    let o = optimize(&out, &["--resume"]);
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{said}");
    assert!(!said.contains(" 0 from checkpoints"), "the checkpoints were used: {said}");
    assert!(std::fs::read(&out).unwrap() == std::fs::read(&reference).unwrap(), "{said}");
    assert!(!partial.exists(), "the checkpoints are removed once the table is written");
}
