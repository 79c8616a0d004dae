//! A map of co-designs (`csea optimize --vary … --sweep`) checkpointed: stopped after its first
//! chunk and resumed, it gives every row of the uninterrupted run to the bit (the checkpoints keep
//! each row's values, limits, outcomes and work as MessagePack), and its table byte for byte.

use std::sync::atomic::{AtomicUsize, Ordering};

use csea_dynamics::{Integrator, OUTCOMES, ParamName, Params};
use csea_grid::Spec;
use csea_optimize::codesign::{CoDesign, Sense, Vary};
use csea_results::Engine;
use csea_study::codesign_map::{codesign_map, codesign_map_bytes};
use csea_study::optimum::MapExec;
use csea_sweep::maprun::{MAP_CHUNK, MapRun};
use csea_sweep::{NoProgress, Progress};

/// Sets the stop flag once the first designs are computed.
struct StopAfterFirst<'a>(&'a AtomicUsize);

impl Progress for StopAfterFirst<'_> {
    fn advance(&self, _n: u64) {
        self.0.store(15, Ordering::Relaxed);
    }
}

#[test]
fn a_stopped_codesign_map_resumes_to_the_uninterrupted_rows() {
    // 2 × 160 = 320 designs: three chunks of 128.
    let spec = Spec::parse(
        "motors.toml",
        "name = \"motors\"\n[base]\nhorizon = 1.0\n[axes]\n\
         transmission = { values = [\"cvt\", \"sea\"] }\n\
         m2 = { spacing = \"geometric\", from = 0.001, to = 0.1, points = 10 }\n\
         km = { spacing = \"geometric\", from = 0.01, to = 5.0, points = 16 }\n",
    )
    .unwrap();
    let grid = spec.grid();
    assert!(grid.len() > 2 * MAP_CHUNK);
    let apex = OUTCOMES.iter().find(|c| c.name == "apex_height").unwrap();
    let template = CoDesign {
        base: Params { integrator: Integrator::Adaptive, ..Params::default() },
        vary: vec![Vary { name: ParamName::SpringK, lo: 20.0, hi: 400.0 }],
        objective: apex,
        sense: Sense::Maximize,
        bounds: Vec::new(),
    };
    let engine = Engine { version: "0.1.0".into(), git_commit: None };
    let whole = codesign_map(grid, &template, Some(2), &NoProgress, MapExec::Memory).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = |resume| MapRun {
        out: dir.path().join("map.parquet"),
        identity: "a test".into(),
        chunk: MAP_CHUNK,
        resume,
        force: false,
    };
    let stop = AtomicUsize::new(0);
    let stopped = codesign_map(
        grid,
        &template,
        Some(1),
        &StopAfterFirst(&stop),
        MapExec::Checkpointed { run: &run(false), stop: &stop },
    );
    assert!(stopped.is_err(), "the run stops at the next chunk");
    let (_, done) = run(true).chunks(grid.len());
    assert!((1..3).contains(&done), "{done} chunks kept");
    let never = AtomicUsize::new(0);
    let exec = MapExec::Checkpointed { run: &run(true), stop: &never };
    let resumed = codesign_map(grid, &template, Some(2), &NoProgress, exec).unwrap();
    let json = |rows: &[csea_study::codesign_map::CoRow]| serde_json::to_string(rows).unwrap();
    assert_eq!(json(&resumed), json(&whole));
    let bytes = |rows| codesign_map_bytes(&spec, grid, &template, rows, &engine).unwrap();
    assert!(bytes(&resumed) == bytes(&whole), "the resumed table differs");
    // Every row found its spring inside the box.
    for row in &whole {
        let o = row.optimum.as_ref().unwrap();
        assert!(o.values[0].is_some_and(|k| (20.0..=400.0).contains(&k)), "{row:?}");
    }
}
