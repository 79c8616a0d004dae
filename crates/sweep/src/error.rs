//! What can go wrong running a sweep ([`SweepError`]): the results file's own errors, and those of
//! the run (resume, signals, disk space, threads, the cluster).

use std::path::PathBuf;

use csea_results::error::bytes;
use csea_results::{Remedy, ResultsError};
use thiserror::Error;

/// Why a sweep, resume or benchmark did not complete.
#[derive(Debug, Error)]
pub enum SweepError {
    /// Writing or reading the results file (or its checkpoints, lock or shards).
    #[error(transparent)]
    Results(#[from] ResultsError),

    /// A resume against a run of a different spec or engine.
    #[error("cannot resume {path}: {reason}")]
    ResumeMismatch { path: PathBuf, reason: String, remedy: Remedy },
    /// An interrupted run's checkpoints exist and the user asked for neither resume nor force.
    #[error("{path} holds the checkpoints of an interrupted run")]
    Interrupted { path: PathBuf },
    /// A SLURM shard outside a job array.
    #[error(
        "shard = slurm: {name} is not set; run this inside a SLURM job array \
         (sbatch --array=0-<N-1>, e.g. the script `csea slurm` writes), or give a shard I/N"
    )]
    SlurmUnset { name: &'static str },
    /// A SLURM variable that is not a whole number in range.
    #[error("{name} = {value:?} is not a whole number >= {min}")]
    SlurmValue { name: &'static str, value: String, min: u64 },
    /// A SLURM task id not below the shard count.
    #[error(
        "shard = slurm: task id {index} is not below the shard count {count}; the array must \
         count from 0 (sbatch --array=0-{}), or give the count (shard = slurm/N)",
        count.saturating_sub(1)
    )]
    SlurmTaskId { index: u64, count: u64 },
    /// A flag of a cluster job (`csea slurm`) out of its range.
    #[error("{flag} = {value}: {allowed}")]
    BadFlag { flag: &'static str, value: String, allowed: String },
    /// A benchmark's own setting that does not validate.
    #[error("benchmark setting {label}: {source}")]
    BenchSetting {
        label: String,
        #[source]
        source: csea_dynamics::ParamError,
    },
    /// The run was asked to stop (SIGTERM, SIGINT): finished chunks are kept as checkpoints.
    #[error("interrupted: {done} of {total} designs done")]
    Stopped { done: u64, total: u64 },
    /// Not enough free space for what the run will write.
    #[error(
        "{path}: the run needs about {} (results and checkpoints) and {} are free there",
        bytes(*needed),
        bytes(*free)
    )]
    NoSpace { path: PathBuf, needed: u64, free: u64 },
    /// The worker thread pool could not be built.
    #[error("building a pool of {threads} threads: {reason}")]
    Threads { threads: usize, reason: String },
}

impl SweepError {
    /// What the user can do about it, where the error has a remedy.
    pub fn remedy(&self) -> Option<Remedy> {
        match self {
            SweepError::Results(e) => e.remedy(),
            SweepError::ResumeMismatch { remedy, .. } => Some(*remedy),
            SweepError::Interrupted { .. } => Some(Remedy::ResumeOrRestart),
            _ => None,
        }
    }

    /// Whether the error is in the user's input (exit code 2) rather than the environment.
    pub fn is_input(&self) -> bool {
        match self {
            SweepError::Results(e) => e.is_input(),
            SweepError::BenchSetting { .. } | SweepError::Stopped { .. } => false,
            _ => true,
        }
    }

    pub(crate) fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(std::io::Error) -> Self {
        let f = ResultsError::io(action, path);
        move |source| SweepError::Results(f(source))
    }

    pub(crate) fn parquet(
        action: &'static str,
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(polars::error::PolarsError) -> Self {
        let f = ResultsError::parquet(action, path);
        move |source| SweepError::Results(f(source))
    }
}
