//! The provenance a run writes, read back typed: every key of `of_run` comes back as the value
//! written, and two files of different runs are told apart by the first key that differs.

use std::collections::BTreeMap;
use std::path::Path;

use csea_grid::Spec;
use csea_results::provenance::{Provenance, of_run};
use csea_results::{Engine, Shard, ShardRange};

const SPEC: &str = "name = \"p\"\n[axes]\nkm = { values = [1.0, 2.0, 3.0] }\n";

fn read_back(kv: Vec<(String, String)>) -> Provenance {
    let meta: BTreeMap<String, String> = kv.into_iter().collect();
    Provenance::of_metadata(Path::new("p.parquet"), &meta)
}

#[test]
fn what_a_run_writes_reads_back_typed() {
    let spec = Spec::parse("p.toml", SPEC).unwrap();
    let engine = Engine { version: "9.9.9".into(), git_commit: Some("abc".into()) };
    let shard = (Shard { index: 1, count: 3 }, ShardRange { first: 8192, rows: 1 });
    let p = read_back(of_run(&spec, &engine, Some(shard)));
    assert!(p.is_results());
    assert_eq!(p.spec().unwrap().sha256, spec.sha256);
    assert_eq!(p.engine(), engine);
    assert_eq!(p.shard().unwrap(), shard);
    assert_eq!(p.designs.as_deref(), Some("3"));
    assert_eq!(p.axes.as_deref(), Some("[\"km\"]"));
    assert_eq!(p.schema_version.as_deref(), Some(csea_results::provenance::SCHEMA_VERSION));
    // An unknown commit reads back as none; a whole-grid file has no shard.
    let whole = read_back(of_run(&spec, &Engine { git_commit: None, ..engine.clone() }, None));
    assert_eq!(whole.engine().git_commit, None);
    assert!(whole.shard.is_none() && whole.shard().is_err());
    assert_eq!(whole.differs(&p), Some(("csea.git_commit", "unknown".into(), "abc".into())));
    assert_eq!(p.differs(&p), None);
}

#[test]
fn a_file_without_provenance_is_named_as_not_results() {
    let p = read_back(Vec::new());
    assert!(!p.is_results());
    let e = p.spec().unwrap_err().to_string();
    assert!(e.contains("p.parquet") && e.contains("no csea.spec metadata"), "{e}");
}
