//! The definition of the CLI (clap derive). Every flag is parsed into its type here, once (see
//! `values.rs`); `commands` turns them into library inputs.

use std::path::PathBuf;

use clap::{Parser, Subcommand};
use csea_dynamics::Assignment;
use csea_fit::PolyModel;
use csea_study::analysis::Compare;

mod options;

pub use options::*;

use crate::values::parameter_help;
pub use crate::values::{Constraint, ShardArg};

/// Simulate, sweep and compare C-SEA and SEA jumping actuators (Sun & Zhou, TAROS 2024).
#[derive(Debug, Parser)]
#[command(name = "csea", version)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one stroke and print its outcome.
    #[command(after_long_help = parameter_help())]
    Stroke {
        #[command(flatten)]
        design: DesignArgs,
        /// Print one JSON object (parameters and outcomes) instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// How v_max, t_liftoff and peak force converge: Euler at several dt against the adaptive
    /// integrator, for one design (default: Simulation 1, C-SEA).
    Converge {
        #[command(flatten)]
        design: DesignArgs,
        /// Euler time steps [s].
        #[arg(long, value_delimiter = ',', default_values_t = [1e-4, 1e-5, 1e-6, 1e-7])]
        dts: Vec<f64>,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// The paper's Table I and Simulation 2, side by side with this engine.
    Table1 {
        /// Time step [s] of the strokes (the paper's is 1e-4).
        #[arg(long, default_value_t = 1e-4)]
        dt: f64,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Write the time series of one stroke (Figs. 3 and 4) to CSV (or parquet: FILE.parquet).
    Trace {
        #[command(flatten)]
        design: DesignArgs,
        /// Output file (.csv, or .parquet).
        #[arg(long)]
        out: PathBuf,
        /// Overwrite an existing output file.
        #[arg(long)]
        force: bool,
    },
    /// Write the kinematic CVT profile of Fig. 2 (x_u held at x_max) to CSV (or FILE.parquet).
    Kinematic {
        /// Output file (.csv, or .parquet).
        #[arg(long)]
        out: PathBuf,
        /// Number of x_in points over [0, stroke].
        #[arg(long, default_value_t = 401)]
        points: usize,
        /// Set a parameter (spring_k, stroke, g0, r are used), e.g. --set r=10.
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<Assignment>,
        /// Overwrite an existing output file.
        #[arg(long)]
        force: bool,
    },
    /// Run a grid sweep from a sweep file and write its results as parquet.
    Sweep(SweepArgs),
    /// The best CVT for a motor (a line G0, R or a shape of K knots): the highest jump (largest
    /// take-off velocity v_liftoff), the largest v_max, or the least peak output force at a
    /// required v_liftoff; for one design, every design of a sweep file, or as a Pareto front.
    Optimize(OptimizeArgs),
    /// Where the verdict flips: the value of a parameter (in --range) at which two variants of
    /// one design tie on an outcome, e.g. the CVT efficiency below which the SEA jumps higher.
    Breakeven(BreakevenArgs),
    /// Write (and with --submit, submit) a SLURM job array that runs a sweep in shards, and a
    /// dependent job that merges them.
    Slurm(SlurmArgs),
    /// Merge the shard files in a directory into one results file.
    Merge {
        /// Directory holding the shard files.
        dir: PathBuf,
        /// The merged results file.
        #[arg(long)]
        out: PathBuf,
        /// Overwrite an existing output.
        #[arg(long)]
        force: bool,
    },
    /// Print the provenance and a summary of a results file.
    Info {
        /// A results file written by `csea sweep` or `csea merge`.
        results: PathBuf,
        /// Also print the stored sweep file.
        #[arg(long)]
        spec: bool,
    },
    /// Fit surfaces of v_max over any two axes of a sweep, one analysis per slice of the other
    /// axes, and locate where design A beats design B (default: C-SEA against SEA over km × m2).
    Fit {
        /// A results file, or a directory of the shard files of one sweep.
        results: PathBuf,
        /// The x axis.
        #[arg(long, default_value = "km")]
        x: String,
        /// The y axis; `log10_AXIS` fits against log10 of it.
        #[arg(long, default_value = "m2")]
        y: String,
        /// The outcome compared: `apex_height` (the jump's highest point, the default), `v_max`
        /// (the paper's Fig. 5), `v_liftoff` (the take-off velocity), or any other outcome column.
        #[arg(long, default_value = "apex_height")]
        z: String,
        /// The axis and the two of its values whose outcomes are compared (Δ = A − B).
        #[arg(long, value_name = "AXIS=A,B", default_value = "transmission=cvt,sea")]
        compare: Compare,
        /// Surface model, polyIJ (MATLAB semantics).
        #[arg(long, default_value = "poly23")]
        model: PolyModel,
        /// Refine the crossover on the simulator: a root of Δ on every grid edge where it changes
        /// sign, by the adaptive integrator.
        #[arg(long)]
        exact: bool,
        /// Print the full JSON instead of the summary.
        #[arg(long)]
        json: bool,
        /// Also write the full JSON to this file.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Overwrite an existing --out file.
        #[arg(long)]
        force: bool,
    },
    /// Sobol' sensitivity indices (first order, total, second order) of an outcome over the
    /// sampled parameters of a Saltelli sweep (`[sample] method = "saltelli"`), for each
    /// combination of its grid axes and, with --compare, of their difference per sample point.
    Sensitivity {
        /// A results file of a sampled sweep, or a directory of its shard files.
        results: PathBuf,
        /// The outcome analysed: `apex_height` (the jump's highest point, the default), or any
        /// other outcome column (e.g. `v_liftoff`, the take-off speed).
        #[arg(long, default_value = "apex_height")]
        z: String,
        /// Also the indices of Δ = z(A) − z(B) per sample point, for two values of a grid axis.
        #[arg(long, value_name = "AXIS=A,B")]
        compare: Option<Compare>,
        /// Bootstrap resamples for the confidence intervals.
        #[arg(long, default_value_t = 100)]
        bootstrap: usize,
        /// Confidence level of the intervals.
        #[arg(long, default_value_t = 0.95)]
        level: f64,
        /// Seed of the bootstrap draws.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Designs that did not lift off (no outcome): refused unless `zero` (counted as 0) or
        /// `drop` (every base point with one left out).
        #[arg(long, value_name = "refuse|zero|drop", default_value = "refuse")]
        no_lift_off: String,
        /// For a file without its own `[sample]`: its rows are a Saltelli layout of N base points
        /// (design order), over the parameters of --params.
        #[arg(long, value_name = "N", requires = "params")]
        saltelli: Option<usize>,
        /// The parameters of a stated layout, in its column order.
        #[arg(long, value_delimiter = ',', requires = "saltelli")]
        params: Vec<String>,
        /// A stated layout has the B_A rows of second-order indices.
        #[arg(long, requires = "saltelli")]
        second_order: bool,
        /// Print the full JSON instead of the summary.
        #[arg(long)]
        json: bool,
        /// Also draw the indices as bars with their intervals into this directory
        /// (`sensitivity.png`, `sensitivity.svg`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Overwrite existing --out files.
        #[arg(long)]
        force: bool,
    },
    /// Filled contour maps of any outcome (or, with --compare, of Δ between two values of an axis)
    /// over any two axes, one panel per slice of the other axes; with --compare also the crossover
    /// family (every slice's crossover on one plane, coloured by --by).
    Map(MapArgs),
    /// Check a results file (or shard directory) against its own provenance: the row count, every
    /// design id, the layout, and N designs simulated again and compared bit for bit (exit 1 if
    /// anything differs, 2 if the file cannot be read).
    Verify {
        /// A results file, or a directory of the shard files of one sweep.
        results: PathBuf,
        /// Designs simulated again per file (spread over it, first and last included), or `all`.
        #[arg(long, value_name = "N|all", default_value = "1000")]
        resimulate: String,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Reproduce the paper: every table and figure beside this engine's, and REPORT.md.
    Reproduce {
        /// Output directory (its files are replaced).
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// The Fig. 5 sweep file.
        #[arg(long, default_value = "sweeps/fig5.toml")]
        spec: PathBuf,
        /// The grid of motors for the best-CVT section (m2 and km axes).
        #[arg(long, default_value = "sweeps/fig5_optimize.toml")]
        optimize_spec: PathBuf,
        /// The crossover families ("How the crossover moves"): Fig. 5's grid along one more axis.
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "sweeps/crossover_spring.toml,sweeps/crossover_body_mass.toml,sweeps/crossover_stroke.toml,sweeps/crossover_efficiency.toml,sweeps/crossover_force_limit.toml"
        )]
        families: Vec<PathBuf>,
        /// The Saltelli sample of "What matters for the jump" (`[sample] method = "saltelli"`
        /// crossed with `transmission = ["cvt", "sea"]`).
        #[arg(long, default_value = "sweeps/sensitivity.toml")]
        sensitivity_spec: PathBuf,
    },
    /// Measure throughput: the Fig. 5 grid at 1 thread and all threads, and a large whole sweep.
    Bench {
        /// Designs in the whole-sweep measurement (default 10^6; 0 skips it), or with --analysis
        /// in the cube opened (default 10^7).
        #[arg(long)]
        designs: Option<u64>,
        /// Repeats of each Fig. 5 measurement (the best is shown).
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Instead: designs/s of the Fig. 5 grid at |error in v_max| <= this [m/s], adaptive vs Euler.
        #[arg(long, value_name = "M_PER_S")]
        accuracy: Option<f64>,
        /// Instead: the analysis of a sweep, `csea fit --exact` on the Fig. 5 grid and opening a
        /// cube of --designs designs (default 10^7 here).
        #[arg(long, conflicts_with = "accuracy")]
        analysis: bool,
        /// With --accuracy: time Euler on every N-th design only (it needs dt near 1e-7).
        #[arg(long, default_value_t = 25)]
        euler_stride: usize,
        /// Also write every figure as one JSON object on standard output (the report goes to
        /// standard error).
        #[arg(long, conflicts_with_all = ["accuracy", "analysis"])]
        json: bool,
        /// Also time each stage of `csea reproduce` (the study in memory, nothing written).
        #[arg(long, conflicts_with_all = ["accuracy", "analysis"])]
        reproduce: bool,
        /// Instead: print the table of the main figures of a run's JSON (`--reproduce --json`),
        /// as crates/sweep/benches/README.md shows it.
        #[arg(long, value_name = "RUN.json", conflicts_with_all = ["accuracy", "analysis", "json", "reproduce"])]
        table: Option<PathBuf>,
    },
}
