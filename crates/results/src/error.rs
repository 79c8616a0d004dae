//! What can go wrong writing, reading, merging or locking a results file ([`ResultsError`]).

use std::path::PathBuf;

use thiserror::Error;

/// What a user can do about an error. The library's messages stay neutral; each edge spells the
/// remedy in its own terms ([`Remedy::spelled`]: `--force` and `--resume` on the command line,
/// `force=True` and `resume=True` in Python).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Remedy {
    /// Replace the existing output.
    Overwrite,
    /// Replace the existing output, or finish an interrupted run of the same sweep into it.
    OverwriteOrResume,
    /// Replace finished results of another sweep.
    Replace,
    /// Continue the interrupted run, or start it over.
    ResumeOrRestart,
    /// Start the run over.
    Restart,
}

impl Remedy {
    /// The remedy as an edge spells it, given its words for "force" and "resume".
    pub fn spelled(self, force: &str, resume: &str) -> String {
        match self {
            Remedy::Overwrite => format!("pass {force} to overwrite it"),
            Remedy::OverwriteOrResume => format!(
                "pass {force} to overwrite it (or {resume} to finish an interrupted run of the \
                 same spec)"
            ),
            Remedy::Replace => format!("pass {force} to replace it"),
            Remedy::ResumeOrRestart => {
                format!("pass {resume} to continue it or {force} to start over")
            }
            Remedy::Restart => format!("pass {force} to start over"),
        }
    }
}

/// Why a results file could not be written, read or merged.
#[derive(Debug, Error)]
pub enum ResultsError {
    /// The output exists and neither replacing it nor a matching resume was asked for.
    #[error("{path} exists")]
    OutputExists { path: PathBuf, remedy: Remedy },
    /// A shard that is not `I/N` with 0 ≤ I < N.
    #[error(
        "shard = {text}: expected I/N with whole numbers 0 <= I < N (shards count from 0), e.g. 0/4"
    )]
    BadShard { text: String },
    /// A directory without shard files.
    #[error("{dir}: no shard files (*.parquet) to merge")]
    NoShards { dir: PathBuf },
    /// Two shard files of different sweeps or engines.
    #[error(
        "{a} and {b} differ in {key} ({value_a} vs {value_b}): shards of different sweeps or engines"
    )]
    ShardsDiffer { a: PathBuf, b: PathBuf, key: &'static str, value_a: String, value_b: String },
    /// Shard files of different shard counts (`shard`: `path`'s, as `I/N`).
    #[error("{path} is shard {shard} but {other} is of {other_count} shards")]
    ShardCounts { path: PathBuf, shard: String, other: PathBuf, other_count: u64 },
    /// One shard index in two files.
    #[error("shard {index} appears twice: {a} and {b}")]
    DuplicateShard { index: u64, a: PathBuf, b: PathBuf },
    /// Shards that are not there.
    #[error(
        "{dir}: missing shard(s) {} of {count}; rerun them (each shard I/N of the same sweep, into \
         {dir})",
        missing.iter().map(|i| format!("{i}/{count}")).collect::<Vec<_>>().join(", ")
    )]
    MissingShards { dir: PathBuf, missing: Vec<u64>, count: u64 },
    /// A shard whose designs do not follow the ones before it.
    #[error("{path} starts at design {first} but the shards before it end at {expected}")]
    ShardGap { path: PathBuf, first: u64, expected: u64 },
    /// Shards that do not add up to the grid.
    #[error("the shards hold {rows} designs but the sweep has {designs}")]
    ShardTotal { rows: u64, designs: u64 },
    /// A results file that is not what csea writes.
    #[error("{path}: {reason}")]
    NotResults { path: PathBuf, reason: String },
    /// A results file with a page whose bytes fail its CRC-32: refused, never misread.
    #[error(
        "{path} is corrupted: row group {row_group}, column `{column}` ({designs}): {fault}; its \
         numbers cannot be trusted (copy or compute the file again)"
    )]
    Corrupt { path: PathBuf, row_group: usize, column: String, designs: String, fault: String },
    /// A results file whose footer (or the page indexes before it) fails its digest, or cannot be
    /// found: refused, never misread.
    #[error(
        "{path} is corrupted: {fault}; its numbers cannot be trusted (copy or compute the file \
         again)"
    )]
    CorruptFooter { path: PathBuf, fault: String },
    /// A results file whose stored sweep file is not the one its hash names.
    #[error(
        "{path} is corrupted: its stored sweep file (csea.spec) does not give its csea.spec_sha256 \
         (stored {stored}…, the text gives {computed}…); its provenance cannot be trusted (copy or \
         compute the file again)"
    )]
    SpecAltered { path: PathBuf, stored: String, computed: String },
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
    #[error(
        "{path}: no numeric column `{column}`{}; the numeric columns are: {}",
        did_you_mean(column, columns),
        columns.join(", ")
    )]
    UnknownColumn { path: PathBuf, column: String, columns: Vec<String> },
    /// An outcome the results file's sweep chose not to store (`outcomes = [...]`).
    #[error(
        "{path}: no column `{column}`: its sweep stores only the outcomes {} (`outcomes = [...]` in \
         its sweep file); add `{column}` there and run the sweep again",
        stored.join(", ")
    )]
    NotStored { path: PathBuf, column: String, stored: Vec<String> },
    /// Another process holds the output's lock.
    #[error("{path} is being written by {holder}; wait for it to finish (or stop it) first")]
    Locked { path: PathBuf, holder: String },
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
}

/// ` (did you mean `v_liftoff`?)` where one of `columns` is within two edits of `column`.
pub fn did_you_mean<S: AsRef<str>>(column: &str, columns: &[S]) -> String {
    let near = columns
        .iter()
        .map(|c| c.as_ref())
        .map(|c| (strsim::damerau_levenshtein(column, c), c))
        .filter(|(d, _)| *d <= 2)
        .min_by_key(|(d, _)| *d);
    near.map_or(String::new(), |(_, c)| format!(" (did you mean `{c}`?)"))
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

impl ResultsError {
    /// What the user can do about it, where the error has a remedy.
    pub fn remedy(&self) -> Option<Remedy> {
        match self {
            ResultsError::OutputExists { remedy, .. } => Some(*remedy),
            _ => None,
        }
    }

    /// Whether the file read is damaged: a page, a page header, the footer or the stored sweep
    /// file is not what was written (Python raises `CorruptFileError`).
    pub fn is_corrupt(&self) -> bool {
        matches!(
            self,
            ResultsError::Corrupt { .. }
                | ResultsError::CorruptFooter { .. }
                | ResultsError::SpecAltered { .. }
        )
    }

    /// Whether the error is in the user's input (exit code 2) rather than the environment.
    pub fn is_input(&self) -> bool {
        // A file the user named that is not there (or not a file) is bad input, not the machine.
        if let ResultsError::Io { action: "opening" | "reading", source, .. } = self {
            use std::io::ErrorKind::{IsADirectory, NotADirectory, NotFound};
            return matches!(source.kind(), NotFound | NotADirectory | IsADirectory);
        }
        !matches!(self, ResultsError::Io { .. } | ResultsError::Parquet { .. })
    }

    /// The error of a failed file-system `action` on `path`.
    pub fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| ResultsError::Io { action, path, source }
    }

    /// The error of a failed parquet `action` on `path`.
    pub fn parquet(
        action: &'static str,
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(polars::error::PolarsError) -> Self {
        let path = path.into();
        move |source| ResultsError::Parquet { action, path, source }
    }
}
