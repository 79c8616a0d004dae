//! The human-readable outputs, pinned: `csea stroke`, `csea table1`, `csea converge`, `csea info`
//! and `csea fit`. A change in any number or any wording shows up as a snapshot diff
//! (`cargo insta review`, or read the `.snap.new` file beside the snapshot).

use assert_cmd::Command;

fn stdout(args: &[&str]) -> String {
    let o = Command::cargo_bin("csea").unwrap().args(args).output().unwrap();
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn stroke_text() {
    insta::assert_snapshot!(
        "stroke_sim2_sea",
        stdout(&["stroke", "--transmission", "sea", "--km", "2"])
    );
    insta::assert_snapshot!("stroke_no_lift_off", stdout(&["stroke", "--set", "stall_force=0.5"]));
}

#[test]
fn table1_text() {
    insta::assert_snapshot!("table1", stdout(&["table1"]));
}

#[test]
fn converge_text() {
    insta::assert_snapshot!("converge", stdout(&["converge", "--dts", "1e-4,1e-5"]));
}

#[test]
fn info_and_fit_text_of_the_fig5_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("fig5.parquet");
    let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/../../sweeps/fig5.toml");
    let r = results.to_str().unwrap();
    stdout(&["sweep", spec, "--out", r, "--quiet"]);
    // The run-dependent parts: where the file is, and the commit the binary was built from.
    let redact = |text: String| {
        text.replace(dir.path().to_str().unwrap(), "[DIR]")
            .lines()
            .map(|l| if l.starts_with("engine ") { "engine       [ENGINE]" } else { l })
            .collect::<Vec<_>>()
            .join("\n")
    };
    insta::assert_snapshot!("info_fig5", redact(stdout(&["info", r])));
    insta::assert_snapshot!("fit_fig5", redact(stdout(&["fit", "--z", "v_max", r])));
}
