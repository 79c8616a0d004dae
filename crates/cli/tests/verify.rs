//! `csea verify`: a file written by `csea sweep` (or a shard directory) holds what its provenance
//! says, by every check; what cannot be read exits 2 and says why. (A value changed and rewritten
//! by another tool is caught in `python/tests/test_verify.py`, which rewrites it with pyarrow.)

use assert_cmd::Command;
use serde_json::Value;

const SPEC: &str = r#"
name = "verify"
[base]
horizon = 0.2
[axes]
transmission = { values = ["cvt", "sea"] }
m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 70 }
km = { spacing = "linear", from = 0.0, to = 5.0, points = 70 }
"#;

fn csea() -> Command {
    Command::cargo_bin("csea").unwrap()
}

fn report(args: &[&std::ffi::OsStr]) -> (i32, Value) {
    let o = csea().arg("verify").args(args).arg("--json").output().unwrap();
    let v = serde_json::from_slice(&o.stdout).unwrap_or(Value::Null);
    (o.status.code().unwrap(), v)
}

#[test]
fn a_sweeps_file_and_its_shards_verify_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("verify.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let out = dir.path().join("verify.parquet");
    csea().arg("sweep").arg(&spec).arg("--out").arg(&out).arg("--quiet").assert().success();
    // 9,800 designs in two row groups: 1,000 sampled, then every one.
    let (code, v) = report(&[out.as_os_str()]);
    assert_eq!(code, 0, "{v}");
    let f = &v["files"][0];
    assert_eq!((f["rows"].as_u64(), f["row_groups"].as_u64()), (Some(9800), Some(2)));
    assert_eq!(f["resimulated"], 1000);
    assert!(f["differences"].as_array().unwrap().is_empty() && v["ok"] == true);
    let (code, v) = report(&[out.as_os_str(), "--resimulate".as_ref(), "all".as_ref()]);
    assert_eq!((code, v["files"][0]["resimulated"].as_u64()), (0, Some(9800)));
    // Two shards: each file checked against its own range.
    let shards = dir.path().join("shards");
    for s in ["0/2", "1/2"] {
        let args = ["--shard", s, "--quiet"];
        csea().arg("sweep").arg(&spec).arg("--out").arg(&shards).args(args).assert().success();
    }
    let (code, v) = report(&[shards.as_os_str(), "--resimulate".as_ref(), "all".as_ref()]);
    assert_eq!(code, 0, "{v}");
    let firsts: Vec<u64> =
        v["files"].as_array().unwrap().iter().map(|f| f["first"].as_u64().unwrap()).collect();
    assert_eq!(firsts, [0, 8192]);
    let text = csea().arg("verify").arg(&out).output().unwrap();
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("all equal") && text.ends_with("verified\n"), "{text}");
}

#[test]
fn what_cannot_be_verified_exits_2_saying_why() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("trace.parquet");
    csea().args(["trace", "--out"]).arg(&trace).assert().success();
    let o = csea().arg("verify").arg(&trace).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a csea results file"));
    let o = csea().arg("verify").arg(&trace).args(["--resimulate", "lots"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("resimulate = \"lots\""));
    let o = csea().arg("verify").arg(dir.path().join("missing.parquet")).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}
