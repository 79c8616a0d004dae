//! The results file and nothing that simulates: its columns as a value of the grid ([`schema`]),
//! its provenance ([`provenance`]), the row-group encoder ([`encode`]), the writer and readers
//! ([`table`]) with every page read checked against its CRC-32 ([`checked`]) and the footer's statistics against the rows ([`statistics`]), atomic files and the
//! output lock ([`atomic`], [`lock`]), the merge of shards ([`merge()`]) and the size estimate of
//! a run's results ([`size`]). Reading a file for analysis (its cube, its summary) is `csea-cube`'s.
//!
//! It writes only the files it is asked to write.

pub mod atomic;
pub mod checked;
pub mod encode;
pub mod error;
pub mod lock;
mod merge;
pub mod provenance;
pub mod schema;
pub mod statistics;
pub mod table;

pub use error::{Remedy, ResultsError};
pub use merge::{MergeSummary, merge, shard_paths, spec_in, spec_of};
pub use provenance::{CHUNK_DESIGNS, Engine, Provenance, Shard, ShardRange};
