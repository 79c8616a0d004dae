//! Errors of the sweep crate: a bad spec file ([`SpecError`]), and what can go wrong running,
//! resuming or merging a sweep ([`SweepError`]).

use std::path::PathBuf;

use thiserror::Error;

/// A sweep file that cannot be run. Found before any design is computed or any output touched.
/// The message names the file, the line (where known), the key, the value and what is allowed.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{file}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct SpecError {
    /// The spec file.
    pub file: String,
    /// 1-based line of the offending key, where known.
    pub line: Option<usize>,
    /// The key, as a dotted path (e.g. `axes.m2.points`), where known.
    pub key: Option<String>,
    /// What is wrong: the value given and what is allowed.
    pub message: String,
}

/// Why a sweep, resume, merge or read did not complete.
#[derive(Debug, Error)]
pub enum SweepError {
    /// The output exists and neither `--force` nor a matching `--resume` allows touching it.
    #[error("{path} exists; pass --force to overwrite it{hint}")]
    OutputExists { path: PathBuf, hint: &'static str },
    /// `--resume` against a run of a different spec or engine.
    #[error("cannot resume {path}: {reason}")]
    ResumeMismatch { path: PathBuf, reason: String },
    /// An interrupted run's checkpoints exist and the user asked for neither resume nor force.
    #[error(
        "{path} holds the checkpoints of an interrupted run; pass --resume to continue it or \
         --force to start over"
    )]
    Interrupted { path: PathBuf },
    /// A bad `--shard` or an inconsistent set of shards.
    #[error("{0}")]
    Shards(String),
    /// A results file that is not what csea writes.
    #[error("{path}: {reason}")]
    NotResults { path: PathBuf, reason: String },
    /// A file-system operation failed.
    #[error("{action} {path}: {source}")]
    Io {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Encoding or decoding parquet failed.
    #[error("parquet {action} {path}: {source}")]
    Parquet {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: polars::error::PolarsError,
    },
    /// The worker thread pool could not be built.
    #[error("building a pool of {threads} threads: {reason}")]
    Threads { threads: usize, reason: String },
}

impl SweepError {
    /// Whether the error is in the user's input (exit code 2) rather than the environment.
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            SweepError::OutputExists { .. }
                | SweepError::ResumeMismatch { .. }
                | SweepError::Interrupted { .. }
                | SweepError::Shards(_)
                | SweepError::NotResults { .. }
                | SweepError::Threads { .. }
        )
    }

    pub(crate) fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| SweepError::Io { action, path, source }
    }

    pub(crate) fn parquet(
        action: &'static str,
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(polars::error::PolarsError) -> Self {
        let path = path.into();
        move |source| SweepError::Parquet { action, path, source }
    }
}
