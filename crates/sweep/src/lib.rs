//! Grid sweeps of csea designs: sweep files ([`Spec`]), grids with stable design ids ([`Grid`]),
//! parallel runs with checkpoints and resume ([`run()`]), shards and their merge ([`merge()`]), and the
//! parquet results table with its provenance ([`table`]).
//!
//! The physics is `csea_dynamics`'; this crate decides which designs run where and records every
//! outcome. It writes only the results files (and their checkpoints) it is asked to write.

pub mod atomic;
pub mod bench;
pub mod checkpoint;
pub mod cluster;
pub mod cube;
pub mod encode;
pub mod error;
pub mod grid;
pub mod info;
pub mod lock;
mod merge;
pub mod plan;
pub mod progress;
pub mod rowgroup;
pub mod run;
pub mod shipped;
pub mod spec;
pub mod table;

pub use cube::{Cube, CubeAxis};
pub use error::{SpecError, SweepError};
pub use grid::{Axis, Grid, Spacing};
pub use merge::{MergeSummary, merge};
pub use run::{
    Kernel, Manifest, NoProgress, Progress, RunOptions, Shard, ShardRange, Summary, run,
};
pub use spec::Spec;
pub use table::Engine;
