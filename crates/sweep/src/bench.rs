//! Throughput measurements behind `csea bench`: the compute alone, and a whole run with writing,
//! progress and bookkeeping, on the same grid and pool.

use std::time::Instant;

use crate::error::SweepError;
use crate::run::{CHUNK_DESIGNS, NoProgress, RunOptions, compute_on_pool, pool};
use crate::spec::Spec;
use crate::table::Engine;

/// One measurement: designs computed and wall-clock seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    pub designs: u64,
    pub seconds: f64,
    /// Sum of all steps taken (so the work cannot be optimised away, and for ns per step).
    pub steps: u64,
}

impl Timing {
    pub fn designs_per_second(&self) -> f64 {
        self.designs as f64 / self.seconds
    }

    pub fn ns_per_step(&self) -> f64 {
        self.seconds * 1e9 / self.steps as f64
    }
}

/// Computes every design of `spec` chunk by chunk on `threads` threads, keeping nothing.
pub fn compute_only(spec: &Spec, threads: Option<usize>) -> Result<Timing, SweepError> {
    let pool = pool(threads)?;
    let n = spec.grid().len();
    let t0 = Instant::now();
    let mut steps = 0;
    for start in (0..n).step_by(CHUNK_DESIGNS as usize) {
        let end = (start + CHUNK_DESIGNS).min(n);
        let outcomes = pool.install(|| compute_on_pool(spec, start, end, &NoProgress));
        steps += outcomes.iter().map(|o| o.outcome.steps).sum::<u64>();
    }
    Ok(Timing { designs: n, seconds: t0.elapsed().as_secs_f64(), steps })
}

/// A whole `run` of `spec` into `out` (replaced), on `threads` threads.
pub fn full_run(
    spec: &Spec,
    out: &std::path::Path,
    threads: Option<usize>,
) -> Result<Timing, SweepError> {
    let opts = RunOptions { threads, force: true, ..RunOptions::default() };
    let engine = Engine { version: env!("CARGO_PKG_VERSION").into(), git_commit: None };
    let t0 = Instant::now();
    let s = crate::run::run(spec, out, &opts, &engine, &NoProgress)?;
    Ok(Timing { designs: s.rows, seconds: t0.elapsed().as_secs_f64(), steps: 0 })
}
