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
    /// A `--shard` that is not `I/N` with 0 ≤ I < N.
    #[error(
        "--shard {text}: expected I/N with whole numbers 0 <= I < N (shards count from 0), e.g. 0/4"
    )]
    BadShard { text: String },
    /// `--shard slurm` outside a job array.
    #[error(
        "--shard slurm: {name} is not set; run this inside a SLURM job array \
         (sbatch --array=0-<N-1>, e.g. the script `csea slurm` writes), or give --shard I/N"
    )]
    SlurmUnset { name: &'static str },
    /// A SLURM variable that is not a whole number in range.
    #[error("{name} = {value:?} is not a whole number >= {min}")]
    SlurmValue { name: &'static str, value: String, min: u64 },
    /// A SLURM task id not below the shard count.
    #[error(
        "--shard slurm: task id {index} is not below the shard count {count}; the array must \
         count from 0 (--array=0-{}), or give the count with --shard slurm/N",
        count.saturating_sub(1)
    )]
    SlurmTaskId { index: u64, count: u64 },
    /// A flag of a cluster job (`csea slurm`) out of its range.
    #[error("{flag} {value}: {allowed}")]
    BadFlag { flag: &'static str, value: String, allowed: String },
    /// A directory without shard files.
    #[error("{dir}: no shard files (*.parquet) to merge")]
    NoShards { dir: PathBuf },
    /// Two shard files of different sweeps or engines.
    #[error(
        "{a} and {b} differ in {key} ({value_a} vs {value_b}): shards of different sweeps or engines"
    )]
    ShardsDiffer { a: PathBuf, b: PathBuf, key: &'static str, value_a: String, value_b: String },
    /// Shard files of different shard counts.
    #[error("{path} is shard {shard} but {other} is of {other_count} shards")]
    ShardCounts { path: PathBuf, shard: crate::run::Shard, other: PathBuf, other_count: u64 },
    /// One shard index in two files.
    #[error("shard {index} appears twice: {a} and {b}")]
    DuplicateShard { index: u64, a: PathBuf, b: PathBuf },
    /// Shards that are not there.
    #[error(
        "{dir}: missing shard(s) {} of {count}; rerun them with `csea sweep SPEC --shard I/N --out {dir}`",
        missing.iter().map(|i| format!("{i}/{count}")).collect::<Vec<_>>().join(", ")
    )]
    MissingShards { dir: PathBuf, missing: Vec<u64>, count: u64 },
    /// A shard whose designs do not follow the ones before it.
    #[error("{path} starts at design {first} but the shards before it end at {expected}")]
    ShardGap { path: PathBuf, first: u64, expected: u64 },
    /// Shards that do not add up to the grid.
    #[error("the shards hold {rows} designs but the sweep has {designs}")]
    ShardTotal { rows: u64, designs: u64 },
    /// A benchmark's own setting that does not validate.
    #[error("benchmark setting {label}: {source}")]
    BenchSetting {
        label: String,
        #[source]
        source: csea_dynamics::ParamError,
    },
    /// A results file that is not what csea writes.
    #[error("{path}: {reason}")]
    NotResults { path: PathBuf, reason: String },
    /// A results file of a newer layout than this engine reads: refused, never misread.
    #[error(
        "{path}: results of csea.schema_version {found}, newer than this engine's {supported}; \
         read it with a newer csea"
    )]
    NewerSchema { path: PathBuf, found: String, supported: &'static str },
    /// A column asked for that the results file's older layout does not have.
    #[error(
        "{path}: no column `{column}`: its csea.schema_version {found} predates it (it came with \
         version {since}); re-run the sweep with this engine to get it"
    )]
    OlderSchema { path: PathBuf, column: String, found: u32, since: u32 },
    /// A column asked for that a results file does not have (or that is not numeric).
    #[error("{path}: no numeric column `{column}`; the numeric columns are: {}", columns.join(", "))]
    UnknownColumn { path: PathBuf, column: String, columns: Vec<String> },
    /// Another process holds the output's lock.
    #[error("{path} is being written by {holder}; wait for it to finish (or stop it) first")]
    Locked { path: PathBuf, holder: String },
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

/// A byte count for people: `12.3 MB`, `45.6 TB`.
pub fn bytes(n: u64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut x = n as f64;
    let mut u = 0;
    while x >= 1000.0 && u + 1 < units.len() {
        x /= 1000.0;
        u += 1;
    }
    if u == 0 { format!("{n} B") } else { format!("{x:.1} {}", units[u]) }
}

impl SpecError {
    /// A bad sweep file is always the user's input (exit code 2).
    pub fn is_input(&self) -> bool {
        true
    }
}

impl SweepError {
    /// Whether the error is in the user's input (exit code 2) rather than the environment.
    pub fn is_input(&self) -> bool {
        // A file the user named that is not there (or not a file) is bad input, not the machine.
        if let SweepError::Io { action: "opening" | "reading", source, .. } = self {
            use std::io::ErrorKind::{IsADirectory, NotADirectory, NotFound};
            return matches!(source.kind(), NotFound | NotADirectory | IsADirectory);
        }
        !matches!(
            self,
            SweepError::Io { .. }
                | SweepError::Parquet { .. }
                | SweepError::BenchSetting { .. }
                | SweepError::Stopped { .. }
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
