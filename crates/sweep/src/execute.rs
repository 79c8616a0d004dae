//! The executor of every grid run: designs in blocks across a rayon pool, the one place a sweep
//! picks its kernel, and the progress every run reports.

use csea_dynamics::{Design, Integrated, Integrator, Transmission, integrate, simulate_batch};
use csea_grid::{Grid, Spec};
use csea_results::CHUNK_DESIGNS;
use rayon::prelude::*;

use crate::error::SweepError;

/// Most designs per unit of parallel work (and per progress report): large enough that the batched
/// kernel's lanes idle only for the last few strokes of a block. Those strokes are the longest of
/// the block's last designs; in a grid, neighbours take about as long and the lanes finish
/// together (under 1 % of the work idles), while a sample's neighbours differ and its last lanes
/// idle longer: about 2 % of the work at 1,024 designs per transmission, 8 % at 256.
const BLOCK: u64 = 2048;

/// Fewest designs per unit of parallel work, for small ranges split finer so every thread has
/// several blocks.
const MIN_BLOCK: u64 = 256;

/// Which kernel computes a sweep's Euler designs. Both give the same results bit for bit; designs
/// with `integrator = "adaptive"` always run one at a time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// Many designs side by side in SIMD lanes ([`csea_dynamics::simulate_batch`]): the default.
    #[default]
    Batched,
    /// One design at a time ([`csea_dynamics::simulate`]), the reference.
    Scalar,
}

impl Kernel {
    /// `batched` or `scalar`.
    pub fn as_str(self) -> &'static str {
        match self {
            Kernel::Batched => "batched",
            Kernel::Scalar => "scalar",
        }
    }
}

/// Told about progress; called from worker threads.
pub trait Progress: Sync {
    /// The run covers `total` designs, of which `done` come from checkpoints.
    fn begin(&self, _total: u64, _done: u64) {}
    /// `n` more designs computed.
    fn advance(&self, _n: u64) {}
    /// Assembling the results file.
    fn assembling(&self) {}
}

/// A progress sink that ignores everything.
pub struct NoProgress;
impl Progress for NoProgress {}

/// Every design's outcome, in id order, computed in memory on `threads` threads (no files).
pub fn compute_all(spec: &Spec, threads: Option<usize>) -> Result<Vec<Integrated>, SweepError> {
    let pool = pool(threads)?;
    Ok(pool.install(|| compute_on_pool(spec, 0, spec.grid().len(), Kernel::Batched, &NoProgress)))
}

/// [`compute_all`] with progress, in windows of two chunks per thread: when `stop` is set (to a
/// signal number, say) the run ends after the current window with [`SweepError::Stopped`].
pub fn compute_all_until(
    spec: &Spec,
    threads: Option<usize>,
    stop: &std::sync::atomic::AtomicUsize,
    progress: &dyn Progress,
) -> Result<Vec<Integrated>, SweepError> {
    let pool = pool(threads)?;
    let total = spec.grid().len();
    let window = 2 * CHUNK_DESIGNS * pool.current_num_threads() as u64;
    progress.begin(total, 0);
    let mut out = Vec::with_capacity(total as usize);
    let mut lo = 0;
    while lo < total {
        if stop.load(std::sync::atomic::Ordering::Relaxed) != 0 {
            return Err(SweepError::Stopped { done: lo, total });
        }
        let hi = (lo + window).min(total);
        out.extend(pool.install(|| compute_on_pool(spec, lo, hi, Kernel::Batched, progress)));
        lo = hi;
    }
    progress.assembling();
    Ok(out)
}

/// A pool of `threads` workers (`None`: rayon's default, all cores or `RAYON_NUM_THREADS`).
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, SweepError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        builder = builder.num_threads(t);
    }
    builder
        .build()
        .map_err(|e| SweepError::Threads { threads: threads.unwrap_or(0), reason: e.to_string() })
}

/// Runs `work` on each of `chunks` across `pool`, handing them out in order, one at a time, to
/// whichever worker is free (so they finish nearly in order and few wait for the writer), with no
/// barrier between them: a worker that finishes its chunk takes the next at once, and once none
/// is left the idle workers share the blocks of the last ones. The first error stops the hand-out
/// (chunks already taken finish) and is returned.
pub(crate) fn chunks_in_order<E: Send>(
    pool: &rayon::ThreadPool,
    chunks: &[u64],
    work: impl Fn(u64) -> Result<(), E> + Sync,
) -> Result<(), E> {
    use rayon::iter::ParallelBridge;
    pool.install(|| chunks.iter().par_bridge().try_for_each(|&c| work(c)))
}

/// The executor of every grid run: designs `start..end` of a run of `run` designs in blocks across
/// the current rayon pool, `work(lo, hi)` giving the results of designs `lo..hi`, progress told
/// after each block; the results in id order. A run of many chunks per thread takes two blocks
/// per thread of each chunk (its chunk of 8,192 designs is four blocks of 2,048 on two threads,
/// while the chunks keep every thread busy); a smaller one, eight (its few chunks shared finely,
/// so C-SEA and SEA blocks, whose strokes differ in cost, balance).
pub fn execute<T: Send>(
    start: u64,
    end: u64,
    run: u64,
    progress: &dyn Progress,
    work: impl Fn(u64, u64) -> Vec<T> + Sync,
) -> Vec<T> {
    let threads = rayon::current_num_threads() as u64;
    let per_thread = if run >= 8 * CHUNK_DESIGNS * threads { 2 } else { 8 };
    execute_in_blocks(start, end, (MIN_BLOCK, BLOCK, per_thread), progress, work)
}

/// [`execute`] with blocks of `lo..=hi` designs, `per_thread` of them per thread where that fits
/// (a range in one call ends with a block of at most a few milliseconds of one thread's work). A
/// map, whose every design is a search, takes eight, of at most [`MAP_BLOCK`] ([`map_range`]).
fn execute_in_blocks<T: Send>(
    start: u64,
    end: u64,
    (lo, hi, per_thread): (u64, u64, u64),
    progress: &dyn Progress,
    work: impl Fn(u64, u64) -> Vec<T> + Sync,
) -> Vec<T> {
    let threads = rayon::current_num_threads() as u64;
    let block = ((end - start) / (per_thread * threads)).clamp(lo, hi);
    let blocks = (end - start).div_ceil(block);
    let parts: Vec<Vec<T>> = (0..blocks)
        .into_par_iter()
        .map(|b| {
            let lo = start + b * block;
            let hi = (lo + block).min(end);
            let v = work(lo, hi);
            progress.advance(hi - lo);
            v
        })
        .collect();
    parts.into_iter().flatten().collect()
}

/// Most designs per unit of parallel work of [`map_grid_blocks`], whose every design is a search of many
/// strokes: small blocks keep every thread busy to the end of a grid of a few hundred designs.
const MAP_BLOCK: u64 = 16;

/// `f` of every design of `grid`, a block of consecutive designs at a time (at most
/// [`MAP_BLOCK`]), one result per design, in id order, on `threads` threads (`None`: all cores),
/// with progress: how grid runs other than sweeps (the best CVT per motor, whose searches of a
/// block's motors screen in lockstep) use the executor.
pub fn map_grid_blocks<T: Send>(
    grid: &Grid,
    threads: Option<usize>,
    progress: &dyn Progress,
    f: impl Fn(Vec<csea_dynamics::Params>) -> Vec<T> + Sync,
) -> Result<Vec<T>, SweepError> {
    let pool = pool(threads)?;
    progress.begin(grid.len(), 0);
    let out = pool.install(|| map_range(grid, 0, grid.len(), progress, &f));
    progress.assembling();
    Ok(out)
}

/// [`map_grid_blocks`] for a list that is not a grid (designs, or the problems of motors, e.g.
/// each with a spring or a force limit found for it): `f` of each block of `designs`, one result
/// per item, in order.
pub fn map_designs_blocks<P: Sync, T: Send>(
    designs: &[P],
    threads: Option<usize>,
    progress: &dyn Progress,
    f: impl Fn(&[P]) -> Vec<T> + Sync,
) -> Result<Vec<T>, SweepError> {
    let pool = pool(threads)?;
    let n = designs.len() as u64;
    progress.begin(n, 0);
    let out = pool.install(|| {
        execute_in_blocks(0, n, (1, MAP_BLOCK, 8), progress, |a, b| {
            let out = f(&designs[a as usize..b as usize]);
            assert_eq!(out.len() as u64, b - a, "one result per design of the block");
            out
        })
    });
    progress.assembling();
    Ok(out)
}

/// The results of [`map_grid_blocks`]'s `f` for designs `lo..hi` of `grid`, on the current pool:
/// the one place a map's range is cut into blocks (eight per thread, at most [`MAP_BLOCK`]).
pub(crate) fn map_range<T: Send>(
    grid: &Grid,
    lo: u64,
    hi: u64,
    progress: &dyn Progress,
    f: &(impl Fn(Vec<csea_dynamics::Params>) -> Vec<T> + Sync),
) -> Vec<T> {
    execute_in_blocks(lo, hi, (1, MAP_BLOCK, 8), progress, |a, b| {
        let out = f(grid.params_range(a, b).collect());
        assert_eq!(out.len() as u64, b - a, "one result per design of the block");
        out
    })
}

/// The Euler strokes of `designs` (None: no design, no stroke) in SIMD lanes on `threads` threads,
/// in order: how a grid run other than a sweep runs many Euler strokes at once.
pub fn euler_batched(
    designs: &[Option<Design>],
    threads: Option<usize>,
) -> Result<Vec<Option<csea_dynamics::Outcome>>, SweepError> {
    let valid: Vec<(usize, Design)> =
        designs.iter().enumerate().filter_map(|(i, d)| Some((i, (*d)?))).collect();
    let outcomes: Vec<csea_dynamics::Outcome> = pool(threads)?.install(|| {
        let batch =
            |c: &[(usize, Design)]| simulate_batch(&c.iter().map(|x| x.1).collect::<Vec<_>>());
        valid.par_chunks(64).flat_map_iter(batch).collect()
    });
    let mut out = vec![None; designs.len()];
    for ((i, _), o) in valid.iter().zip(outcomes) {
        out[*i] = Some(o);
    }
    Ok(out)
}

/// Outcomes of designs `start..end`, in id order, computed in parallel on the current pool: the one
/// place where a sweep picks its kernel.
pub(crate) fn compute_on_pool(
    spec: &Spec,
    start: u64,
    end: u64,
    kernel: Kernel,
    progress: &dyn Progress,
) -> Vec<Integrated> {
    execute(start, end, spec.grid().len(), progress, |lo, hi| {
        // Every design was validated when the spec was parsed. C-SEA and SEA designs go to the
        // kernel apart (an SEA stroke in a lane beside C-SEA ones waits through their CVT's
        // steps): a block that mixes them (a transmission axis last, or crossing a sample) is
        // computed as two, each in its order; the outcomes are the same bit for bit.
        let mut groups: [(Vec<usize>, Vec<Design>); 2] = Default::default();
        for (i, p) in spec.grid().params_range(lo, hi).enumerate() {
            let d = p.validate().expect("validated in Spec::parse");
            let g = &mut groups[usize::from(p.transmission == Transmission::Sea)];
            g.0.push(i);
            g.1.push(d);
        }
        match &groups {
            [(_, one), (_, none)] | [(_, none), (_, one)] if none.is_empty() => {
                compute_block(one, kernel)
            }
            _ => {
                let mut out: Vec<Option<Integrated>> = vec![None; (hi - lo) as usize];
                for (at, designs) in &groups {
                    for (&i, o) in at.iter().zip(compute_block(designs, kernel)) {
                        out[i] = Some(o);
                    }
                }
                out.into_iter().map(|o| o.expect("every design in one group")).collect()
            }
        }
    })
}

/// One block of designs by `kernel`: the Euler designs batched, any adaptive ones one by one.
pub fn compute_block(designs: &[Design], kernel: Kernel) -> Vec<Integrated> {
    let euler = |d: &Design| d.params().integrator == Integrator::Euler;
    if kernel == Kernel::Scalar || !designs.iter().any(euler) {
        return designs.iter().map(integrate).collect();
    }
    // The usual block is all Euler: batch it in place, copying only for a mixed block.
    let batch: std::borrow::Cow<[Design]> = if designs.iter().all(euler) {
        designs.into()
    } else {
        designs.iter().copied().filter(euler).collect::<Vec<_>>().into()
    };
    let mut batched = simulate_batch(&batch).into_iter();
    designs
        .iter()
        .map(|d| match euler(d) {
            true => {
                let outcome = batched.next().expect("one outcome per Euler design");
                Integrated { outcome, rhs_evals: outcome.steps }
            }
            false => integrate(d),
        })
        .collect()
}
