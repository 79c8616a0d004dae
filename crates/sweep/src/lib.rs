//! Running grid sweeps: one executor for every grid run ([`execute`]: designs in blocks across a
//! rayon pool, the one kernel switch), runs with checkpoints ([`checkpoint`]) and resume ([`run()`]), a plan before
//! work ([`plan`]), the horizon check ([`horizon`]), throughput measurements ([`bench`]), SLURM
//! job arrays ([`cluster`]) and progress on standard error ([`progress`]).
//!
//! The physics is `csea_dynamics`', the sweep file and grid `csea_grid`'s, the results file
//! `csea_results`'; this crate decides which designs run where and hands their outcomes to the
//! results writer.

pub mod bench;
pub mod checkpoint;
pub mod cluster;
pub mod error;
pub mod execute;
pub mod horizon;
pub mod maprun;
pub mod options;
pub mod plan;
pub mod progress;
pub mod run;
pub mod size;

pub use error::SweepError;
pub use execute::{Kernel, NoProgress, Progress, compute_all, map_grid_blocks};
pub use options::{RunOptions, Summary};
pub use run::{Manifest, run};
