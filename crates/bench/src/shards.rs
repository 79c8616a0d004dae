//! What the tests do not time: a sweep run as two shards and merged (the merge copies row groups,
//! so it takes a small share of what computing the shards took), and how soon a run stops once it
//! is asked to (SIGTERM or SIGINT set the same flag).

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use csea_grid::Spec;
use csea_results::Engine;
use csea_results::provenance::Shard;
use csea_study::Error;
use csea_sweep::{NoProgress, RunOptions, SweepError};
use serde_json::{Value, json};

/// The grid `spec` as shards 0/2 and 1/2 into `dir`, then merged, each timed: the merge's share of
/// the shards' time; and a whole run of it stopped 0.2 s after its start: how long after the
/// request it returned (None where it finished first).
pub fn shards_and_stop(spec: &Spec, dir: &Path, out: &dyn Fn(&str)) -> Result<Value, Error> {
    let engine = Engine { version: env!("CARGO_PKG_VERSION").into(), git_commit: None };
    let shards = dir.join("shards");
    let mut computing = 0.0;
    for index in 0..2 {
        let opts = RunOptions {
            shard: Some(Shard { index, count: 2 }),
            force: true,
            ..Default::default()
        };
        let t0 = Instant::now();
        csea_sweep::run(spec, &shards, &opts, &engine, &NoProgress)?;
        computing += t0.elapsed().as_secs_f64();
    }
    let merged = dir.join("merged.parquet");
    let t0 = Instant::now();
    csea_results::merge(&shards, &merged, true)?;
    let merging = t0.elapsed().as_secs_f64();
    say!(
        out,
        "  two shards {computing:.3} s, their merge {merging:.3} s ({:.1}% of the shards' time)",
        100.0 * merging / computing
    );
    let stop = Arc::new(AtomicUsize::new(0));
    let asked = Arc::new(std::sync::Mutex::new(None::<Instant>));
    let (flag, when) = (Arc::clone(&stop), Arc::clone(&asked));
    let timer = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(200));
        *when.lock().expect("the timer's lock") = Some(Instant::now());
        flag.store(15, Ordering::Relaxed);
    });
    let opts = RunOptions { force: true, stop: Some(Arc::clone(&stop)), ..Default::default() };
    let stopped = csea_sweep::run(spec, &dir.join("stopped.parquet"), &opts, &engine, &NoProgress);
    let returned = Instant::now();
    let _ = timer.join();
    let latency = match stopped {
        Err(SweepError::Stopped { .. }) => {
            let at = asked.lock().expect("the timer's lock").expect("set before the stop");
            Some(returned.duration_since(at).as_secs_f64())
        }
        Err(e) => return Err(e.into()),
        Ok(_) => None,
    };
    match latency {
        Some(s) => say!(out, "  a run asked to stop returned {:.0} ms later", 1e3 * s),
        None => say!(out, "  a run asked to stop after 0.2 s had finished first"),
    }
    Ok(json!({
        "shards_seconds": computing, "merge_seconds": merging,
        "merge_over_shards": merging / computing, "stop_latency_seconds": latency,
    }))
}
