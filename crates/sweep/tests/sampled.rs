//! Sampled sweeps (`[sample]`) run like grids: a stopped run resumes to the uninterrupted file
//! byte for byte, shards merge to it, and the kernel and thread count change no byte.

use std::fs;

use csea_grid::Spec;
use csea_results::{CHUNK_DESIGNS, Engine, Shard, merge};
use csea_sweep::{Kernel, NoProgress, RunOptions, SweepError, run};

/// 2 × 3 × 4,096 = 24,576 designs: three chunks of Sobol' points crossed with two axes.
const SAMPLED: &str = r#"
name = "sampled"
[base]
horizon = 0.2
dt = 5e-4
[sample]
method = "sobol"
points = 4096
scramble = true
seed = 3
m2 = { from = 0.001, to = 0.1, spacing = "geometric" }
km = { from = 0.0, to = 5.0 }
[axes]
transmission = { values = ["cvt", "sea"] }
body_mass = { values = [0.08, 0.1, 0.12] }
"#;

fn engine() -> Engine {
    Engine { version: "test".into(), git_commit: Some("abc".into()) }
}

struct StopAtOnce(std::sync::Arc<std::sync::atomic::AtomicUsize>);
impl csea_sweep::Progress for StopAtOnce {
    fn advance(&self, _n: u64) {
        self.0.store(1, std::sync::atomic::Ordering::Relaxed);
    }
}

#[test]
fn a_stopped_sampled_sweep_resumes_to_the_same_file_and_shards_merge_to_it() {
    let s = Spec::parse("sampled.toml", SAMPLED).unwrap();
    assert_eq!(s.grid().len(), 24_576);
    assert!(s.grid().len() > 2 * CHUNK_DESIGNS);
    let dir = tempfile::tempdir().unwrap();
    let opts = |threads| RunOptions { threads: Some(threads), ..RunOptions::default() };
    let reference = dir.path().join("reference.parquet");
    run(&s, &reference, &opts(2), &engine(), &NoProgress).unwrap();
    let bytes = fs::read(&reference).unwrap();

    let scalar = dir.path().join("scalar.parquet");
    let o = RunOptions { kernel: Kernel::Scalar, ..opts(1) };
    run(&s, &scalar, &o, &engine(), &NoProgress).unwrap();
    assert_eq!(bytes, fs::read(&scalar).unwrap(), "batched (2 threads) vs scalar (1 thread)");

    let path = dir.path().join("stopped.parquet");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let o = RunOptions { stop: Some(stop.clone()), ..opts(1) };
    let e = run(&s, &path, &o, &engine(), &StopAtOnce(stop)).unwrap_err();
    assert!(matches!(e, SweepError::Stopped { .. }), "{e}");
    let sum =
        run(&s, &path, &RunOptions { resume: true, ..opts(2) }, &engine(), &NoProgress).unwrap();
    assert!(sum.resumed > 0 && sum.computed > 0, "{sum:?}");
    assert_eq!(sum.resumed + sum.computed, s.grid().len());
    assert_eq!(bytes, fs::read(&path).unwrap(), "resumed vs uninterrupted");

    let shards = dir.path().join("shards");
    for i in 0..3 {
        let o = RunOptions { shard: Some(Shard { index: i, count: 3 }), ..opts(2) };
        run(&s, &shards, &o, &engine(), &NoProgress).unwrap();
    }
    let merged = dir.path().join("merged.parquet");
    merge(&shards, &merged, false).unwrap();
    assert_eq!(bytes, fs::read(&merged).unwrap(), "merged shards vs one run");

    // Each row holds its own sampled values, the design's own.
    let df = csea_results::table::read(&reference).unwrap();
    let m2 = df.column("m2").unwrap().f64().unwrap().clone();
    let body = df.column("body_mass").unwrap().f64().unwrap().clone();
    for id in [0u64, 1, 5, 6, 7, 12_345, 24_575] {
        let p = s.grid().params(id);
        assert_eq!(m2.get(id as usize), Some(p.m2));
        assert_eq!(body.get(id as usize), Some(p.body_mass));
    }
    // Six designs per sample point: the first point's m2 on rows 0–5, the next one's on row 6.
    assert_eq!(m2.get(0), m2.get(5));
    assert_ne!(m2.get(5), m2.get(6));
}

#[test]
fn bad_sample_tables_are_refused_naming_the_key() {
    let cases = [
        (SAMPLED.replace("\"sobol\"", "\"sobel\""), "sample.method", "\"sobel\" is not allowed"),
        (SAMPLED.replace("points = 4096", "points = 0"), "sample.points", "0 is not allowed"),
        (SAMPLED.replace("to = 5.0", "to = -1.0"), "sample.km.from", "must be < `to`"),
        (SAMPLED.replace("from = 0.001", "from = 0.0"), "sample.m2.from", "geometric"),
        (
            SAMPLED.replace("[sample]", "[sample]\nsecond_order = true"),
            "sample.second_order",
            "saltelli",
        ),
        (
            SAMPLED.replace("[sample]", "[sample]\nlength = { from = 1, to = 2 }"),
            "sample.length",
            "numeric parameters",
        ),
        (
            SAMPLED.replace("horizon = 0.2", "horizon = 0.2\nkm = 1.0"),
            "sample.km",
            "also set in [base]",
        ),
        (
            SAMPLED.replace("km = { from = 0.0, to = 5.0 }", "km = { from = -1.0, to = 5.0 }"),
            "km",
            "design",
        ),
    ];
    for (text, key, says) in cases {
        let e = Spec::parse("bad.toml", &text).unwrap_err();
        let message = e.to_string();
        assert!(e.key.as_deref() == Some(key) || message.contains(key), "{key}: {message}");
        assert!(message.contains(says), "{key}: {message}");
        assert!(message.starts_with("bad.toml:"), "{message}");
    }
}

/// A designs table of `rows` rows over m2 and km (the k-th changed by `bump` in km).
fn designs(rows: usize, bump: f64) -> csea_grid::DesignsTable {
    use csea_grid::DesignsColumn::Numbers;
    let m2 = (0..rows).map(|i| 0.001 + 0.099 * (i as f64 / rows as f64)).collect();
    let km = (0..rows).map(|i| 5.0 * ((i * 7919) % rows) as f64 / rows as f64 + bump).collect();
    let names = ["m2".to_string(), "km".to_string()];
    csea_grid::DesignsTable::new(
        "d.csv",
        &format!("sha-{bump}"),
        &names,
        vec![Numbers(m2), Numbers(km)],
        None,
    )
    .unwrap()
}

const DESIGNS: &str = r#"
name = "designs"
[base]
horizon = 0.2
dt = 5e-4
[designs]
file = "d.csv"
[axes]
transmission = { values = ["cvt", "sea"] }
"#;

#[test]
fn a_stopped_designs_sweep_resumes_to_the_same_file_and_refuses_a_changed_table() {
    let s = Spec::parse_with("designs.toml", DESIGNS, Some(designs(10_000, 0.0))).unwrap();
    assert_eq!(s.grid().len(), 20_000);
    let p = s.grid().params(2 * 1234 + 1);
    assert_eq!(p.m2, 0.001 + 0.099 * (1234.0 / 10_000.0));
    let dir = tempfile::tempdir().unwrap();
    let opts = |threads| RunOptions { threads: Some(threads), ..RunOptions::default() };
    let reference = dir.path().join("reference.parquet");
    run(&s, &reference, &opts(2), &engine(), &NoProgress).unwrap();
    let bytes = fs::read(&reference).unwrap();

    let path = dir.path().join("stopped.parquet");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let o = RunOptions { stop: Some(stop.clone()), ..opts(1) };
    assert!(run(&s, &path, &o, &engine(), &StopAtOnce(stop)).is_err());
    // The same sweep file over a changed table is another sweep: its resume is refused.
    let changed = Spec::parse_with("designs.toml", DESIGNS, Some(designs(10_000, 1e-3))).unwrap();
    assert_ne!(changed.sha256, s.sha256);
    let resume = RunOptions { resume: true, ..opts(2) };
    let e = run(&changed, &path, &resume, &engine(), &NoProgress).unwrap_err();
    assert!(e.to_string().contains("sha256") || e.to_string().contains("changed"), "{e}");
    let sum = run(&s, &path, &resume, &engine(), &NoProgress).unwrap();
    assert!(sum.resumed > 0 && sum.computed > 0, "{sum:?}");
    assert_eq!(bytes, fs::read(&path).unwrap(), "resumed vs uninterrupted");

    // The file's own rows give its table back: its sweep reads as the one that ran.
    let read = csea_results::spec_of(&reference).unwrap();
    assert_eq!(read.sha256, s.sha256);
    assert_eq!(read.grid().params(2 * 1234 + 1), p);
    // Shards of it merge to the one run's file, their table read back from all of them.
    let shards = dir.path().join("shards");
    for i in 0..3 {
        let o = RunOptions { shard: Some(Shard { index: i, count: 3 }), ..opts(2) };
        run(&s, &shards, &o, &engine(), &NoProgress).unwrap();
    }
    assert_eq!(csea_results::spec_of(&shards).unwrap().sha256, s.sha256);
    let merged = dir.path().join("merged.parquet");
    merge(&shards, &merged, false).unwrap();
    assert_eq!(bytes, fs::read(&merged).unwrap(), "merged shards vs one run");
}
