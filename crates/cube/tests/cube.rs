//! The cube of a sweep: the file a sweep writes and the outcomes it computed in memory give the
//! same arrays, each array index the design of that axis point (last axis fastest), the lift-off
//! mask the file's `status`; a shard file, an unknown column and a sampled sweep are refused,
//! each naming why.

use csea_cube::Cube;
use csea_grid::Spec;
use csea_results::Engine;
use csea_sweep::{NoProgress, RunOptions};

/// 2 × 3 × 4 designs; km = 8 with a 0.05 s horizon leaves some strokes without lift-off.
const SPEC: &str = "name = \"cube\"\n[base]\nhorizon = 0.05\n[axes]\n\
    transmission = { values = [\"cvt\", \"sea\"] }\n\
    m2 = { values = [0.005, 0.01, 0.05] }\n\
    km = { values = [0.0, 1.0, 2.0, 8.0] }\n";

#[test]
fn the_file_and_the_memory_give_the_same_cube_in_design_order() {
    let spec = Spec::parse("cube.toml", SPEC).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cube.parquet");
    let engine = Engine { version: "0.1.0".into(), git_commit: None };
    csea_sweep::run(&spec, &out, &RunOptions::default(), &engine, &NoProgress).unwrap();
    let outcomes = csea_sweep::compute_all(&spec, Some(1)).unwrap();
    let columns = ["v_max", "apex_height", "steps"];
    let file = Cube::open(&out, &columns).unwrap();
    let memory = Cube::from_outcomes(&spec, &outcomes, &columns).unwrap();
    assert_eq!(file.lifted, memory.lifted);
    for c in columns {
        let (a, b) = (file.column(c).unwrap(), memory.column(c).unwrap());
        assert_eq!(a.shape(), [2, 3, 4]);
        let bits = |x: &f64| x.to_bits();
        assert!(a.iter().map(bits).eq(b.iter().map(bits)), "{c}");
    }
    // Each index is its design: id = ((t · 3) + i) · 4 + j, and its stroke's outcome.
    let v = file.column("v_max").unwrap();
    let mut no_lift_off = 0;
    for (id, o) in outcomes.iter().enumerate() {
        let at = [id / 12, id / 4 % 3, id % 4];
        let p = spec.grid().params(id as u64);
        assert_eq!(file.axes[1].values[at[1]], csea_dynamics::ParamValue::Number(p.m2));
        assert_eq!(file.axes[2].values[at[2]], csea_dynamics::ParamValue::Number(p.km));
        match o.outcome.lift_off {
            Some(l) => assert_eq!(v[&at[..]], l.v_max, "design {id}"),
            None => {
                assert!(v[&at[..]].is_nan() && !file.lifted[&at[..]], "design {id}");
                no_lift_off += 1;
            }
        }
    }
    assert!(no_lift_off > 0, "the km = 8 column does not lift off within 0.05 s");
    assert_eq!(file.not_lifted().len(), no_lift_off);
}

#[test]
fn a_shard_an_unknown_column_and_a_sample_are_refused() {
    let spec = Spec::parse("cube.toml", SPEC).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let engine = Engine { version: "0.1.0".into(), git_commit: None };
    let shards = dir.path().join("shards");
    for index in 0..2 {
        let shard = Some(csea_results::provenance::Shard { index, count: 2 });
        let opts = RunOptions { shard, ..RunOptions::default() };
        csea_sweep::run(&spec, &shards, &opts, &engine, &NoProgress).unwrap();
    }
    let one = std::fs::read_dir(&shards).unwrap().flatten().next().unwrap().path();
    let e = Cube::open(&one, &["v_max"]).unwrap_err().to_string();
    assert!(e.contains("a shard file; open its directory"), "{e}");
    // The directory of the shards is the whole sweep.
    assert_eq!(Cube::open(&shards, &["v_max"]).unwrap().lifted.len(), 24);
    let e = Cube::open(&shards, &["v_maximum"]).unwrap_err().to_string();
    assert!(e.contains("v_maximum"), "{e}");
    let sampled = Spec::parse(
        "sampled.toml",
        "name = \"sampled\"\n[sample]\nmethod = \"random\"\npoints = 8\nseed = 1\n\
         km = { from = 0.5, to = 3.0 }\n",
    )
    .unwrap();
    let out = dir.path().join("sampled.parquet");
    csea_sweep::run(&sampled, &out, &RunOptions::default(), &engine, &NoProgress).unwrap();
    let e = Cube::open(&out, &["v_max"]).unwrap_err().to_string();
    assert!(e.contains("not a grid") && e.contains("csea sensitivity"), "{e}");
}
