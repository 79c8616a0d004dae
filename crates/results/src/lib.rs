//! The results file and nothing that simulates: its columns as a value of the grid ([`schema`]),
//! its provenance ([`provenance`]), the row-group encoder ([`encode`], [`rowgroup`]), the writer
//! and readers ([`table`]), checkpoints of a run's chunks ([`checkpoint`]), atomic files and the
//! output lock ([`atomic`], [`lock`]), the merge of shards ([`merge()`]), a file's summary
//! ([`info`]), its N-D cube for analysis ([`Cube`]) and the size estimate of a run's results
//! ([`size`]).
//!
//! It writes only the files it is asked to write.

pub mod atomic;
pub mod checkpoint;
pub mod cube;
pub mod encode;
pub mod error;
pub mod info;
pub mod lock;
mod merge;
pub mod provenance;
pub mod rowgroup;
pub mod schema;
pub mod size;
pub mod table;

pub use cube::{Cube, CubeAxis};
pub use error::{Remedy, ResultsError};
pub use merge::{MergeSummary, merge};
pub use provenance::{CHUNK_DESIGNS, Engine, Shard, ShardRange};
