//! Throughput measurements behind `csea bench`: the compute alone, and a whole run with writing,
//! progress and bookkeeping, on the same grid and pool.

use std::time::Instant;

use csea_grid::Spec;
use csea_results::{CHUNK_DESIGNS, Engine};

use crate::error::SweepError;
use crate::execute::{Kernel, NoProgress, chunks_in_order, compute_on_pool, pool};
use crate::options::RunOptions;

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

/// Computes every design of `spec` `passes` times, chunk by chunk as `run` schedules them (handed
/// out in order, no barrier between them), on one pool of `threads` threads with `kernel`,
/// keeping nothing.
pub fn compute_only(
    spec: &Spec,
    threads: Option<usize>,
    kernel: Kernel,
    passes: u64,
) -> Result<Timing, SweepError> {
    let pool = pool(threads)?;
    let n = spec.grid().len();
    let chunks: Vec<u64> = (0..n.div_ceil(CHUNK_DESIGNS)).collect();
    let steps = std::sync::atomic::AtomicU64::new(0);
    let t0 = Instant::now();
    for _ in 0..passes.max(1) {
        let Ok(()) = chunks_in_order(&pool, &chunks, |c| {
            let (start, end) = (c * CHUNK_DESIGNS, ((c + 1) * CHUNK_DESIGNS).min(n));
            let outcomes = compute_on_pool(spec, start, end, kernel, &NoProgress);
            let s = outcomes.iter().map(|o| o.outcome.steps).sum::<u64>();
            steps.fetch_add(s, std::sync::atomic::Ordering::Relaxed);
            Ok::<(), std::convert::Infallible>(())
        });
    }
    let steps = steps.into_inner();
    Ok(Timing { designs: n * passes.max(1), seconds: t0.elapsed().as_secs_f64(), steps })
}

/// A whole `run` of `spec` into a new file `out` (an earlier one is removed before the clock
/// starts, and its removal synced: freeing its blocks, which a file system mounted with
/// `discard` does at its next commit, is not part of a sweep), on `threads` threads with
/// `kernel`.
pub fn full_run(
    spec: &Spec,
    out: &std::path::Path,
    threads: Option<usize>,
    kernel: Kernel,
) -> Result<Timing, SweepError> {
    let opts = RunOptions { threads, force: true, kernel, ..RunOptions::default() };
    let engine = Engine { version: env!("CARGO_PKG_VERSION").into(), git_commit: None };
    match std::fs::remove_file(out) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(SweepError::io("removing", out)(e));
        }
        _ => {}
    }
    // On ext4 any fsync commits the journal, and with it the removal (an error here only leaves
    // the commit to the run).
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        let _ = std::fs::File::open(dir).and_then(|d| d.sync_all());
    }
    let t0 = Instant::now();
    let s = crate::run::run(spec, out, &opts, &engine, &NoProgress)?;
    Ok(Timing { designs: s.rows, seconds: t0.elapsed().as_secs_f64(), steps: 0 })
}

/// One integrator setting's accuracy and speed on a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Accuracy {
    /// e.g. `adaptive rtol 1e-8` or `euler dt 1e-7`.
    pub label: String,
    /// Designs computed (a sample of the grid for slow settings).
    pub designs: u64,
    pub seconds: f64,
    /// Largest |v_max − reference| over the designs computed \[m/s\].
    pub max_error: f64,
    pub rhs_evals: u64,
}

impl Accuracy {
    pub fn designs_per_second(&self) -> f64 {
        self.designs as f64 / self.seconds
    }
}

/// Computes `ids` of `spec` with the integrator settings `base` on the pool, against `reference`
/// v_max values (by id); returns the accuracy and the time taken.
pub fn accuracy(
    spec: &Spec,
    base: &[(csea_dynamics::ParamName, csea_dynamics::ParamValue)],
    ids: &[u64],
    reference: &[Option<f64>],
    label: String,
    threads: Option<usize>,
) -> Result<Accuracy, SweepError> {
    use rayon::prelude::*;
    let pool = pool(threads)?;
    let designs: Vec<csea_dynamics::Design> = ids
        .iter()
        .map(|&id| {
            let mut p = spec.grid().params(id);
            for &(n, v) in base {
                let _ = p.set(n, v);
            }
            p.validate().map_err(|source| SweepError::BenchSetting { label: label.clone(), source })
        })
        .collect::<Result<_, _>>()?;
    let t0 = Instant::now();
    // As a sweep computes them: Euler designs on the batched kernel, in blocks across the pool.
    let runs: Vec<csea_dynamics::Integrated> = pool.install(|| {
        designs
            .par_chunks(64)
            .flat_map_iter(|block| crate::execute::compute_block(block, Kernel::Batched))
            .collect()
    });
    let seconds = t0.elapsed().as_secs_f64();
    let mut max_error = 0.0f64;
    for (r, &id) in runs.iter().zip(ids) {
        if let (Some(l), Some(v)) = (r.outcome.lift_off, reference[id as usize]) {
            max_error = max_error.max((l.v_max - v).abs());
        }
    }
    Ok(Accuracy {
        label,
        designs: ids.len() as u64,
        seconds,
        max_error,
        rhs_evals: runs.iter().map(|r| r.rhs_evals).sum(),
    })
}

/// The divider-bound floor of the batched kernel on this CPU: ns per design-step of a loop that
/// does only a step's square root and two divisions, in independent lanes, on one thread.
pub fn divider_floor_ns() -> f64 {
    let level = csea_dynamics::SimdLevel::detect();
    let iters = 200_000;
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t0 = Instant::now();
        let (sum, lanes) = csea_dynamics::divider_probe(level, std::hint::black_box(iters));
        let s = t0.elapsed().as_secs_f64();
        std::hint::black_box(sum);
        best = best.min(s * 1e9 / (iters as f64 * lanes as f64));
    }
    best
}
