//! Results files across layout versions: a file of `csea.schema_version` 2 (written by the engine
//! before take-off by ground force and `v_liftoff` existed, kept as `crates/results/tests/fixtures/
//! v2.parquet`) still opens in `info`, `fit` and `map`; asking it for a column it predates says
//! so; a file of a newer version than this engine's is refused, never misread; `merge` refuses
//! shards of another version.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use csea_results::provenance;

fn csea() -> Command {
    Command::cargo_bin("csea").unwrap()
}

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../results/tests/fixtures/v2.parquet")
}

/// A copy of the fixture whose `csea.schema_version` reads `version` (one character, so the
/// footer keeps its length): the value follows the key in the footer's key-value metadata.
fn with_version(dir: &Path, version: u8) -> PathBuf {
    let mut bytes = std::fs::read(fixture()).unwrap();
    let key = b"csea.schema_version";
    let at = bytes.windows(key.len()).rposition(|w| w == key).expect("the key") + key.len();
    let value = (at..at + 8).find(|&i| bytes[i] == 1 && bytes[i + 1] == b'2').expect("the value");
    bytes[value + 1] = version;
    let path = dir.join(format!("v{}.parquet", version as char));
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn a_version_2_file_opens_in_info_fit_and_map() {
    let out = csea().arg("info").arg(fixture()).assert().success().get_output().stdout.clone();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("60 of 60 designs"), "{text}");
    // Written before units were stored: info says so and lists the bare column names.
    assert!(text.contains("units        none stored") && text.contains(", km, v_max,"), "{text}");
    let fit = csea()
        .args(["fit", "--json", "--z", "v_max", "--compare", "transmission=cvt,sea"])
        .arg(fixture())
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let json: serde_json::Value = serde_json::from_slice(&fit).unwrap();
    assert!(json.is_object(), "{json}");
    let dir = tempfile::tempdir().unwrap();
    let err = csea()
        .args(["map", "--z", "v_liftoff", "--out"])
        .arg(dir.path().join("maps"))
        .arg(fixture())
        .assert()
        .code(2)
        .get_output()
        .stderr
        .clone();
    let err = String::from_utf8(err).unwrap();
    assert!(err.contains("v_liftoff") && err.contains("schema_version 2"), "{err}");
}

#[test]
fn a_newer_version_is_refused_naming_both() {
    let dir = tempfile::tempdir().unwrap();
    let newer = with_version(dir.path(), b'9');
    for args in [vec!["info"], vec!["fit", "--compare", "transmission=cvt,sea"]] {
        let err = csea().args(&args).arg(&newer).assert().code(2).get_output().stderr.clone();
        let err = String::from_utf8(err).unwrap();
        let engines = format!("engine's {}", provenance::SCHEMA_VERSION);
        assert!(err.contains("schema_version 9") && err.contains(&engines), "{args:?}: {err}");
    }
    // The same bytes with the original version open: only the version was refused.
    let same = with_version(dir.path(), b'2');
    csea().arg("info").arg(&same).assert().success();
}

/// `merge` copies pages as they are, so it takes shards of this engine's layout only: a shard of
/// another version is refused, naming it.
#[test]
fn merge_refuses_shards_of_another_version() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("s.toml");
    std::fs::write(
        &spec,
        "name = \"s\"\n[axes]\nm2 = { spacing = \"linear\", from = 0.005, to = 0.05, points = 3 }\n",
    )
    .unwrap();
    let shards = dir.path().join("shards");
    for i in 0..2 {
        csea()
            .args(["sweep", "--quiet", "--shard", &format!("{i}/2"), "--out"])
            .arg(&shards)
            .arg(&spec)
            .assert()
            .success();
    }
    let out = dir.path().join("merged.parquet");
    csea().arg("merge").arg(&shards).arg("--out").arg(&out).assert().success();
    // Both shards rewritten as version 2 (one character in the footer).
    for entry in std::fs::read_dir(&shards).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "parquet") {
            let mut bytes = std::fs::read(&path).unwrap();
            let key = b"csea.schema_version";
            let at = bytes.windows(key.len()).rposition(|w| w == key).unwrap() + key.len();
            let current = provenance::SCHEMA_VERSION.as_bytes()[0];
            let v = (at..at + 8).find(|&i| bytes[i] == 1 && bytes[i + 1] == current).unwrap();
            bytes[v + 1] = b'2';
            std::fs::write(&path, bytes).unwrap();
        }
    }
    let o =
        csea().arg("merge").arg(&shards).arg("--out").arg(&out).arg("--force").output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    let only = format!("version {} only", provenance::SCHEMA_VERSION);
    assert!(err.contains("schema_version 2") && err.contains(&only), "{err}");
}
