//! A plan before work (`csea sweep --dry-run`, and the check every run makes): how many designs
//! and chunks, the compute time estimated from a short calibration run of a few hundred of the
//! sweep's own designs on this machine's kernel and threads, the results and checkpoint sizes
//! estimated from encoding the run's first chunk (with the outcomes of a few hundred designs
//! spread over the run), and the free space where the output goes. Nothing
//! in it visits every design, so it answers at once for any grid.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::size;
use csea_dynamics::Design;
use csea_grid::Spec;
use csea_results::error::bytes;
use csea_results::{CHUNK_DESIGNS, Engine, provenance};
use rayon::prelude::*;

use crate::error::SweepError;
use crate::execute::{Kernel, compute_block, pool};
use crate::options::{RunOptions, WINDOW_CHUNKS, coverage, output_path};

/// Designs computed to calibrate the time estimate (spread evenly over the grid).
const CALIBRATION: u64 = 256;
/// Rows encoded to estimate the results' size.
const SIZE_SAMPLE: u64 = 512;

/// What a run will do and need.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The file the run writes.
    pub path: PathBuf,
    /// Designs in the grid, and those this run covers (a shard covers fewer).
    pub designs: u64,
    pub rows: u64,
    pub chunks: u64,
    pub threads: usize,
    /// Estimated compute time \[s\] and the calibration's designs/s.
    pub seconds: f64,
    pub designs_per_second: f64,
    /// Estimated bytes of the results file, and of what a resume keeps beside it while it runs
    /// (the earlier run's results stream, which its checkpoints point into).
    pub results_bytes: u64,
    pub checkpoint_bytes: u64,
    /// Estimated memory of the chunks in flight (outcomes and encoded row groups) \[bytes\].
    pub buffer_bytes: u64,
    /// Free bytes on the file system of the output, where known.
    pub free_bytes: Option<u64>,
}

impl Plan {
    /// Bytes the run writes: the results and, until the end, its checkpoints.
    pub fn needed_bytes(&self) -> u64 {
        self.results_bytes + self.checkpoint_bytes
    }
}

/// Free bytes for an unprivileged writer on the file system holding `path` (or its nearest
/// existing ancestor).
pub fn free_bytes(path: &Path) -> Option<u64> {
    let mut dir = path.to_path_buf();
    while !dir.exists() {
        dir = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if dir == Path::new(".") {
            break;
        }
    }
    statvfs(&dir)
}

#[cfg(unix)]
fn statvfs(dir: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    // SAFETY: `c` is a NUL-terminated path and `st` a properly sized out-parameter.
    let rc = unsafe { libc::statvfs(c.as_ptr(), &mut st) };
    (rc == 0).then(|| st.f_bavail as u64 * st.f_frsize as u64)
}

#[cfg(not(unix))]
fn statvfs(_dir: &Path) -> Option<u64> {
    None
}

/// The plan of running `spec` into `out` with `opts` (`csea sweep --dry-run`).
pub fn plan(spec: &Spec, out: &Path, opts: &RunOptions) -> Result<Plan, SweepError> {
    plan_with(spec, out, opts, true)
}

/// What a run checks before work: `Some((needed, free))` if the file system of its output has
/// fewer free bytes than the run writes (the plan's estimate, without the time calibration).
/// Where the free space holds twice the bound of the results ([`size::bound`]: the results, and
/// the earlier run's stream a resume keeps beside them), nothing is estimated.
pub(crate) fn short_of_space(
    spec: &Spec,
    out: &Path,
    opts: &RunOptions,
) -> Result<Option<(u64, u64)>, SweepError> {
    let path = output_path(spec, out, opts.shard);
    let Some(free) = free_bytes(&path) else {
        return Ok(None);
    };
    let cov = coverage(spec.grid().len(), opts.shard);
    let engine = Engine::of_build(Some(&"0".repeat(40)));
    let kv = provenance::of_run(spec, &engine, cov.shard(opts.shard));
    if size::bound(spec.grid(), &kv, cov.designs.1 - cov.designs.0).saturating_mul(2) <= free {
        return Ok(None);
    }
    let needed = plan_with(spec, out, opts, false)?.needed_bytes();
    Ok((needed > free).then_some((needed, free)))
}

fn plan_with(
    spec: &Spec,
    out: &Path,
    opts: &RunOptions,
    calibrate: bool,
) -> Result<Plan, SweepError> {
    let grid = spec.grid();
    let n = grid.len();
    let cov = coverage(n, opts.shard);
    let rows = cov.designs.1 - cov.designs.0;
    let path = output_path(spec, out, opts.shard);
    let pool = pool(opts.threads)?;
    let threads = pool.current_num_threads();
    // Calibration: designs spread over the grid, computed as a sweep computes them.
    let rate = match calibrate {
        false => 0.0,
        true => {
            let k = CALIBRATION.min(n).max(1);
            let designs: Vec<Design> = (0..k)
                .map(|i| grid.params(((i as u128 * n as u128) / k as u128) as u64))
                .map(|p| p.validate().expect("validated in Spec::parse"))
                .collect();
            let t0 = Instant::now();
            pool.install(|| {
                designs.par_chunks(64).for_each(|b| {
                    compute_block(b, opts.kernel);
                })
            });
            k as f64 / t0.elapsed().as_secs_f64().max(1e-9)
        }
    };
    // Size: a sample of designs spread over the run, computed on the batched kernel (its
    // outcomes are the scalar one's, bit for bit, in a fraction of the time), in the run's first
    // chunk as the run encodes it, with the file's provenance as the run writes it (for an
    // engine of this version at a commit).
    let s = SIZE_SAMPLE.min(rows.max(1));
    let sample: Vec<Design> = (0..s)
        .map(|i| grid.params(cov.designs.0 + ((i as u128 * rows as u128) / s as u128) as u64))
        .map(|p| p.validate().expect("validated in Spec::parse"))
        .collect();
    let outcomes = compute_block(&sample, Kernel::Batched);
    let engine = Engine::of_build(Some(&"0".repeat(40)));
    let kv = provenance::of_run(spec, &engine, cov.shard(opts.shard));
    let size = size::estimate(grid, &path, &kv, cov.designs.0, rows, &outcomes)?;
    let (results_bytes, per_row) = (size.file, size.per_row);
    let window = (WINDOW_CHUNKS as u64 + 3) * CHUNK_DESIGNS;
    Ok(Plan {
        path: path.clone(),
        designs: n,
        rows,
        chunks: cov.chunks.1 - cov.chunks.0,
        threads,
        seconds: if rate > 0.0 { rows as f64 / rate } else { 0.0 },
        designs_per_second: rate,
        results_bytes,
        // The checkpoints are a few words per chunk, but a resume reads the earlier run's results
        // stream (up to the results' size) while it writes the new one.
        checkpoint_bytes: results_bytes,
        // Each chunk in flight: its encoded row group and the copy of its column chunks.
        buffer_bytes: window * 2 * per_row as u64,
        free_bytes: free_bytes(&path),
    })
}

/// `csea sweep --dry-run`'s report.
impl std::fmt::Display for Plan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let days = self.seconds / 86_400.0;
        let time =
            if days >= 2.0 { format!("{days:.1} days") } else { format!("{:.1} s", self.seconds) };
        let free = self.free_bytes.map_or("unknown".into(), bytes);
        let verdict = match self.free_bytes {
            Some(f) if f < self.needed_bytes() => {
                "not enough: a run stops before any work (exit 2)"
            }
            Some(_) => "enough",
            None => "not checked",
        };
        write!(
            f,
            "plan: {} designs ({} of them in this run, {} chunks of {}) into {}\n  compute      about {time} \
             on {} threads ({:.0} designs/s in a calibration run of its own designs)\n  results      \
             about {}; with a resume, the earlier stream up to {} beside it\n  free space   {free} there: {verdict}\n  \
             memory       about {} for the chunks in flight, plus the program\n",
            self.designs,
            self.rows,
            self.chunks,
            CHUNK_DESIGNS,
            self.path.display(),
            self.threads,
            self.designs_per_second,
            bytes(self.results_bytes),
            bytes(self.checkpoint_bytes),
            bytes(self.buffer_bytes),
        )
    }
}
