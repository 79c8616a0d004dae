//! What a run is asked to do ([`RunOptions`]), what it covers ([`Coverage`]: whole chunks of the
//! grid, or a shard's), where it writes, and what it did ([`Summary`]).

use std::path::{Path, PathBuf};

use csea_grid::Spec;
use csea_results::{CHUNK_DESIGNS, Shard, ShardRange};

use crate::execute::Kernel;

/// Chunks a run holds in memory at once besides those being computed (about 0.5 MB each): the
/// channel to the writer holds twice this many.
pub(crate) const WINDOW_CHUNKS: usize = 4;

/// What a run is asked to do.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Worker threads; `None` for rayon's default (all cores, or `RAYON_NUM_THREADS`).
    pub threads: Option<usize>,
    /// Continue an interrupted run of the same spec.
    pub resume: bool,
    /// Replace an existing output (and any checkpoints).
    pub force: bool,
    /// Compute only this shard.
    pub shard: Option<Shard>,
    /// The Euler kernel (results do not depend on it).
    pub kernel: Kernel,
    /// Set (to a signal number, say) to stop the run at the next chunk: finished chunks are kept
    /// as checkpoints and the run returns [`SweepError::Stopped`].
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicUsize>>,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Summary {
    /// The results file written.
    pub path: PathBuf,
    /// Designs (rows) in it.
    pub rows: u64,
    /// Designs computed by this run.
    pub computed: u64,
    /// Designs taken from checkpoints of an earlier run.
    pub resumed: u64,
    /// The output was already complete (a `--resume` after a finished run).
    pub already_complete: bool,
}

/// The range of chunk indices and design ids a run covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Coverage {
    pub chunks: (u64, u64),
    pub designs: (u64, u64),
}

/// Which chunks and designs `shard` covers in a grid of `designs` designs.
pub fn coverage(designs: u64, shard: Option<Shard>) -> Coverage {
    let chunks = designs.div_ceil(CHUNK_DESIGNS);
    let (c0, c1) = match shard {
        None => (0, chunks),
        Some(s) => {
            let at = |i: u64| ((i as u128 * chunks as u128) / s.count as u128) as u64;
            (at(s.index), at(s.index + 1))
        }
    };
    Coverage {
        chunks: (c0, c1),
        designs: ((c0 * CHUNK_DESIGNS).min(designs), (c1 * CHUNK_DESIGNS).min(designs)),
    }
}

impl Coverage {
    /// The shard and the designs it holds, as a shard file's metadata names them (`None`: the
    /// whole grid).
    pub fn shard(&self, shard: Option<Shard>) -> Option<(Shard, ShardRange)> {
        let range = ShardRange { first: self.designs.0, rows: self.designs.1 - self.designs.0 };
        shard.map(|s| (s, range))
    }
}

/// Where a run writes: `out` itself, or the shard's file inside the directory `out`.
pub fn output_path(spec: &Spec, out: &Path, shard: Option<Shard>) -> PathBuf {
    match shard {
        None => out.to_path_buf(),
        Some(s) => out.join(s.file_name(&spec.name)),
    }
}
