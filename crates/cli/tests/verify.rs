//! `csea verify`: a file written by `csea sweep` (or a shard directory) holds what its provenance
//! says, by every check; what cannot be read exits 2 and says why. Page checksums: every page a
//! reader reads is checked, and one flipped byte inside a data page is refused by `info`, `fit`,
//! `map`, `merge` and arrow-rs' reader, and makes `verify` exit 1, each naming the column. (A value
//! changed and rewritten by another tool is caught in `python/tests/test_verify.py`, which
//! rewrites it with pyarrow; pyarrow's own page check is in `python/tests/test_checksums.py`.)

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
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resimulate \"lots\""));
    let o = csea().arg("verify").arg(dir.path().join("missing.parquet")).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// The byte 4 bytes before the end of column `column`'s chunk in row group `group` of `path`: in
/// its last page's data (the chunk is its pages; its metadata follows it).
fn inside_last_page(path: &std::path::Path, group: usize, column: &str) -> u64 {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let reader = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    let g = reader.metadata().row_group(group);
    let c = g.columns().iter().find(|c| c.column_path().string() == column).unwrap();
    let (start, len) = c.byte_range();
    start + len - 4
}

/// A copy of `path` at `to` with bit 0 of byte `at` flipped.
fn flipped(path: &std::path::Path, to: &std::path::Path, at: u64) {
    let mut bytes = std::fs::read(path).unwrap();
    bytes[at as usize] ^= 1;
    std::fs::write(to, bytes).unwrap();
}

#[test]
fn a_flipped_byte_in_any_data_page_is_refused_naming_the_column() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("verify.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let out = dir.path().join("verify.parquet");
    csea().arg("sweep").arg(&spec).arg("--out").arg(&out).arg("--quiet").assert().success();
    // Every page carries its CRC-32: info checks them all, and arrow-rs (built with its `crc`
    // feature) reads every row of the file checking them too.
    let info = csea().arg("info").arg(&out).output().unwrap();
    let info = String::from_utf8(info.stdout).unwrap();
    assert!(info.contains("checked against their CRC-32: intact"), "{info}");
    let reader = SerializedFileReader::new(std::fs::File::open(&out).unwrap()).unwrap();
    let rows: Vec<_> = reader.get_row_iter(None).unwrap().collect::<Result<_, _>>().unwrap();
    assert_eq!(rows.len(), 9800);
    let (_, v) = report(&[out.as_os_str(), "--resimulate".as_ref(), "0".as_ref()]);
    let pages = &v["files"][0];
    assert!(pages["pages_checked"].as_u64().unwrap() >= 2 * 38, "{v}");
    assert_eq!(pages["pages_unchecked"], 0);
    // An outcome, a parameter (dictionary-encoded) and the status, in either row group.
    let bad = dir.path().join("bad.parquet");
    for (group, column) in [(0, "t_liftoff"), (1, "m2"), (1, "status"), (0, "v_max")] {
        flipped(&out, &bad, inside_last_page(&out, group, column));
        let designs = ["designs 0..=8191", "designs 8192..=9799"][group];
        let named = format!("row group {group}, column `{column}` ({designs})");
        for args in [&["info"][..], &["fit"], &["map", "--out", "maps"]] {
            let o = csea().args(args).arg(&bad).current_dir(dir.path()).output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{args:?} {column}: {err}");
            assert!(err.contains(&named) && err.contains("fails its CRC-32"), "{args:?}: {err}");
        }
        let (code, v) = report(&[bad.as_os_str()]);
        assert_eq!((code, v["ok"].as_bool()), (1, Some(false)), "{v}");
        assert_eq!(v["files"][0]["corrupt"]["column"], column, "{v}");
        let text = csea().arg("verify").arg(&bad).output().unwrap();
        let text = String::from_utf8(text.stdout).unwrap();
        assert!(
            text.contains(&format!("CORRUPTED: row group {group}, column `{column}`")),
            "{text}"
        );
        let reader = SerializedFileReader::new(std::fs::File::open(&bad).unwrap()).unwrap();
        let rows: Result<Vec<_>, _> = reader.get_row_iter(None).unwrap().collect();
        assert!(rows.is_err(), "arrow-rs read {column}'s corrupted page");
    }
    // A shard with a corrupted page is not merged.
    let shards = dir.path().join("shards");
    for s in ["0/2", "1/2"] {
        let args = ["--shard", s, "--quiet"];
        csea().arg("sweep").arg(&spec).arg("--out").arg(&shards).args(args).assert().success();
    }
    let second = shards.join("verify.shard-00001-of-00002.parquet");
    assert!(second.exists(), "{:?}", std::fs::read_dir(&shards).unwrap().collect::<Vec<_>>());
    let at = inside_last_page(&second, 0, "height");
    flipped(&second.clone(), &second, at);
    let merged = dir.path().join("merged.parquet");
    let o = csea().arg("merge").arg(&shards).arg("--out").arg(&merged).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("column `height` (designs 8192..=9799)"), "{err}");
    assert!(!merged.exists());
}

#[test]
fn a_file_written_by_the_scalar_reference_verifies_on_every_simd_width_compiled_in() {
    use csea_dynamics::{OUTCOMES, SimdLevel, simulate_batch_configurations, simulate_batch_on};
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("verify.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let out = dir.path().join("scalar.parquet");
    // The scalar kernel: the results of a CPU without SIMD lanes.
    let args = ["--kernel", "scalar", "--quiet"];
    csea().arg("sweep").arg(&spec).arg("--out").arg(&out).args(args).assert().success();
    let (code, v) = report(&[out.as_os_str(), "--resimulate".as_ref(), "all".as_ref()]);
    assert_eq!((code, v["files"][0]["resimulated"].as_u64()), (0, Some(9800)), "{v}");
    // Every lane configuration compiled in, on this CPU (a level it lacks runs the baseline's
    // instructions; the wider builds' lane logic also runs on the baseline), against the file.
    let (provenance, _) = csea_results::table::read_provenance(&out).unwrap();
    let spec = provenance.spec().unwrap();
    let designs: Vec<_> =
        (0..spec.grid().len()).map(|id| spec.grid().params(id).validate().unwrap()).collect();
    let df = csea_results::table::read(&out).unwrap();
    let status = df.column("status").unwrap().str().unwrap().clone();
    let steps = df.column("steps").unwrap().u64().unwrap().clone();
    let mut runs: Vec<(String, Vec<csea_dynamics::Outcome>)> =
        [SimdLevel::Baseline, SimdLevel::Avx2, SimdLevel::Avx512]
            .into_iter()
            .map(|l| (format!("{l:?}"), simulate_batch_on(l, &designs)))
            .collect();
    runs.extend(simulate_batch_configurations(&designs).into_iter().map(|(n, o)| (n.into(), o)));
    for (name, outcomes) in &runs {
        for (i, o) in outcomes.iter().enumerate() {
            assert_eq!(status.get(i), Some(o.status.as_str()), "{name}: design {i}");
            assert_eq!(steps.get(i), Some(o.steps), "{name}: design {i}");
            for c in OUTCOMES {
                let stored = df.column(c.name).unwrap().f64().unwrap().get(i);
                let computed = o.lift_off.and_then(|l| (c.get)(&l));
                assert_eq!(
                    stored.map(f64::to_bits),
                    computed.map(f64::to_bits),
                    "{name}: design {i} {}",
                    c.name
                );
            }
        }
    }
}
