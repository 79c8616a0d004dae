//! `sweep`: a grid sweep computed in memory (a table per chunk) or written to a results file (or
//! a shard's file) with checkpoints, resumable; and its plan.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

use csea_grid::Spec;
use csea_results::{CHUNK_DESIGNS, Engine, ResultsError, Shard};
use csea_sweep::{Kernel, Progress, RunOptions, Summary};
use polars::prelude::DataFrame;

use crate::Error;

/// `sweep`: the sweep `spec`, in memory (`out = None`) or into `out` (a file; a directory for a
/// shard's file).
#[derive(Debug, Clone)]
pub struct SweepRequest {
    pub spec: Spec,
    pub out: Option<PathBuf>,
    /// Worker threads (at least 1; `None`: all cores).
    pub threads: Option<usize>,
    /// Continue an interrupted run; replace an existing output.
    pub resume: bool,
    pub force: bool,
    pub shard: Option<Shard>,
    pub kernel: Kernel,
    /// Set (to a signal number) to stop at the next chunk, keeping what is done.
    pub stop: Option<Arc<AtomicUsize>>,
}

impl SweepRequest {
    /// Where the results go (`results/NAME.parquet` by default) and the run's options, every
    /// inconsistency named first.
    pub fn options(&self) -> Result<(PathBuf, RunOptions), Error> {
        if self.threads == Some(0) {
            return Err(Error::input("threads = 0", "give at least 1 (or none for all cores)"));
        }
        let out = match (&self.out, self.shard) {
            (Some(o), _) => o.clone(),
            (None, None) => PathBuf::from("results").join(format!("{}.parquet", self.spec.name)),
            (None, Some(s)) => {
                return Err(Error::input(
                    format!("shard = {s} without out"),
                    "give out, the directory the shard files go into",
                ));
            }
        };
        if self.shard.is_none() && out.is_dir() {
            return Err(Error::input(
                format!("out = {}: a directory", out.display()),
                "give a file path (…/NAME.parquet)",
            ));
        }
        let opts = RunOptions {
            threads: self.threads,
            resume: self.resume,
            force: self.force,
            shard: self.shard,
            kernel: self.kernel,
            stop: self.stop.clone(),
        };
        Ok((out, opts))
    }

    /// What the run would do, without doing it.
    pub fn plan(&self) -> Result<String, Error> {
        let (out, opts) = self.options()?;
        Ok(csea_sweep::plan::plan(&self.spec, &out, &opts)?.to_string())
    }

    /// Runs the sweep into its file, as [`csea_sweep::run`] does.
    pub fn run(&self, engine: &Engine, progress: &dyn Progress) -> Result<Summary, Error> {
        let (out, opts) = self.options()?;
        Ok(csea_sweep::run(&self.spec, &out, &opts, engine, progress)?)
    }

    /// Computes the sweep in memory: one table per chunk, in design order, as the file would
    /// hold them.
    pub fn compute(&self, progress: &dyn Progress) -> Result<Vec<DataFrame>, Error> {
        self.options()?;
        let never = AtomicUsize::new(0);
        let stop = self.stop.as_deref().unwrap_or(&never);
        let spec = &self.spec;
        let outcomes = csea_sweep::execute::compute_all_until(spec, self.threads, stop, progress)?;
        let file = PathBuf::from(&spec.name);
        let frame = |(i, rows): (usize, &[csea_dynamics::Integrated])| {
            let start = i as u64 * CHUNK_DESIGNS;
            csea_results::schema::frame(spec.grid(), start, rows).map_err(|source| {
                Error::Results(ResultsError::Parquet {
                    action: "building",
                    path: file.clone(),
                    source,
                })
            })
        };
        // Each chunk's frame on the run's threads, as a file's row groups are encoded.
        let pool = csea_sweep::execute::pool(self.threads)?;
        pool.install(|| {
            use rayon::prelude::*;
            outcomes.par_chunks(CHUNK_DESIGNS as usize).enumerate().map(frame).collect()
        })
    }
}
