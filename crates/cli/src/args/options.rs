//! The argument groups of `sweep`, `optimize`, `slurm`, and the design flags.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use csea_dynamics::Assignment;

use csea_study::analysis::Compare;

use crate::values::{Constraint, RangeArg, ShardArg, VaryArg, at_least_one};

/// `csea sweep`'s arguments.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The sweep file (TOML; see sweeps/). With --designs it gives the base, axes and derived
    /// parameters of the table's designs.
    #[arg(required_unless_present = "designs")]
    pub spec: Option<PathBuf>,
    /// A designs table (CSV with a header of parameter names, or parquet): one design per row,
    /// the other parameters from the sweep file's [base] and the defaults.
    #[arg(long, value_name = "FILE.csv|FILE.parquet")]
    pub designs: Option<PathBuf>,
    /// Output file (default results/<name>.parquet); with --shard, a directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = at_least_one())]
    pub threads: Option<usize>,
    /// Continue an interrupted run of the same sweep file.
    #[arg(long)]
    pub resume: bool,
    /// Replace an existing output and any checkpoints.
    #[arg(long)]
    pub force: bool,
    /// Compute only shard I of N (0 <= I < N) into the directory given by --out; `slurm` takes
    /// I and N from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT (`slurm/N`: N fixed), and the
    /// threads from SLURM_CPUS_PER_TASK.
    #[arg(long, value_name = "I/N|slurm|slurm/N")]
    pub shard: Option<ShardArg>,
    /// No progress bar; a final summary line only.
    #[arg(long)]
    pub quiet: bool,
    /// Print the plan (designs, chunks, estimated time from a short calibration, sizes, free
    /// space) and stop before any work.
    #[arg(long)]
    pub dry_run: bool,
    /// Euler kernel: `batched` (SIMD lanes, the default) or `scalar` (one design at a time, the
    /// reference). The results are the same bit for bit.
    #[arg(long, value_enum, default_value_t = KernelArg::Batched)]
    pub kernel: KernelArg,
}

/// `csea optimize`'s arguments.
#[derive(Debug, Args)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub design: DesignArgs,
    /// What to optimise: `max-height` (the highest apex x_liftoff + v_liftoff²/(2g)),
    /// `max-takeoff-velocity` (largest v_liftoff), `max-v` (largest v_max, the paper's printed
    /// number) or `min-peak-force` (least peak output force, with a `v_liftoff>=V` constraint).
    #[arg(long, value_enum, default_value_t = ObjectiveArg::MaxHeight)]
    pub objective: ObjectiveArg,
    /// A constraint: `v_liftoff>=V` (m/s, the take-off velocity `min-peak-force` must keep),
    /// `peak_output_force<=F` (N, the structure's limit), `equal-stroke`
    /// (the paper's equal input and output stroke, R = 2·(G0 − 1)/stroke) or, for shapes,
    /// `full-travel` (the output reaches the stroke within the input's, x_out(stroke) ≥ stroke).
    /// Repeatable.
    #[arg(long = "constraint", value_name = "C")]
    pub constraints: Vec<Constraint>,
    /// Co-design: vary this numeric parameter too, in the box LO:HI (default: 1/4 to 4 times its
    /// base value), e.g. --vary spring_k=20:200 --vary g0 (repeatable). The answer names every
    /// parameter that sits on its box. Goes with either transmission; the objective is
    /// --maximize/--minimize, or --objective's outcome. With --sweep, every design of the sweep
    /// file is co-designed (the box from the file's base value).
    #[arg(long = "vary", value_name = "NAME[=LO:HI]", conflicts_with = "pareto")]
    pub vary: Vec<VaryArg>,
    /// With --vary: the outcome to maximise (default: --objective's, apex_height for max-height).
    #[arg(long, value_name = "OUTCOME", requires = "vary", conflicts_with = "minimize")]
    pub maximize: Option<String>,
    /// With --vary: the outcome to minimise (e.g. electrical_energy, with a bound on apex_height).
    #[arg(long, value_name = "OUTCOME", requires = "vary")]
    pub minimize: Option<String>,
    /// Lower bound of G0 [-].
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub g0_min: f64,
    /// Upper bound of G0 [-].
    #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
    pub g0_max: f64,
    /// Lower bound of R [1/m].
    #[arg(long, default_value_t = -10.0, allow_negative_numbers = true)]
    pub r_min: f64,
    /// Upper bound of R [1/m] (default: 0.999 of g0²/(2·stroke), where the gear ratio reaches 0).
    #[arg(long, allow_negative_numbers = true)]
    pub r_max: Option<f64>,
    /// The CVT's shape: `linear` (the best G0, R) or `knots` (the best K gear ratios).
    #[arg(long, value_enum, default_value_t = ProfileArg::Linear)]
    pub profile: ProfileArg,
    /// With --profile knots: the number of knots K (2 to 8).
    #[arg(long, default_value_t = 5, allow_negative_numbers = true)]
    pub knots: i64,
    /// With --profile knots: the lower bound of every gear ratio [-].
    #[arg(long, default_value_t = csea_optimize::GR_BOX.0)]
    pub gr_min: f64,
    /// With --profile knots: the upper bound of every gear ratio [-].
    #[arg(long, default_value_t = csea_optimize::GR_BOX.1)]
    pub gr_max: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Optimise every design of this sweep file's grid (a transmission axis is dropped: the CVT
    /// is what is optimised) into a parquet table.
    #[arg(long, value_name = "SPEC.toml", conflicts_with = "pareto")]
    pub sweep: Option<PathBuf>,
    /// The Pareto front of take-off velocity v_liftoff against peak output force with N points,
    /// as CSV and a figure.
    #[arg(long, value_name = "N")]
    pub pareto: Option<usize>,
    /// Output: with --sweep the parquet file (default results/<name>.optimize.parquet); with
    /// --pareto the path stem of STEM.csv, STEM.png, STEM.svg (default results/pareto).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite existing outputs (with --sweep, also start over from no checkpoints).
    #[arg(long)]
    pub force: bool,
    /// With --sweep: continue an interrupted run from its checkpoints (`.OUT.partial/`).
    #[arg(long, requires = "sweep")]
    pub resume: bool,
    /// With --sweep: print the plan (motors, chunks, checkpoints, estimated time) and stop.
    #[arg(long, requires = "sweep")]
    pub dry_run: bool,
    /// With --sweep: no progress lines; the final summary line only.
    #[arg(long, requires = "sweep")]
    pub quiet: bool,
    /// Worker threads for --sweep and --pareto (default: all cores).
    #[arg(long, value_parser = at_least_one())]
    pub threads: Option<usize>,
}

/// `csea breakeven`'s arguments.
#[derive(Debug, Args)]
pub struct BreakevenArgs {
    #[command(flatten)]
    pub design: DesignArgs,
    /// The numeric parameter moved (e.g. cvt_efficiency, force_limit, km, m2).
    #[arg(long)]
    pub param: String,
    /// Its range, LO:HI in its SI unit; Δ must change sign between the ends.
    #[arg(long, value_name = "LO:HI")]
    pub range: RangeArg,
    /// The two variants compared (Δ = A − B).
    #[arg(long, value_name = "AXIS=A,B", default_value = "transmission=cvt,sea")]
    pub compare: Compare,
    /// The outcome on which they tie.
    #[arg(long, default_value = "apex_height")]
    pub z: String,
    /// The root's tolerance in the parameter's unit (default 1e-9 of the range).
    #[arg(long)]
    pub tol: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `csea optimize --profile`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ProfileArg {
    Linear,
    Knots,
}

/// `csea optimize --objective`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ObjectiveArg {
    MaxHeight,
    MaxTakeoffVelocity,
    MaxV,
    MinPeakForce,
}

/// `csea slurm`'s arguments.
#[derive(Debug, Args)]
pub struct SlurmArgs {
    /// The sweep file (TOML; see sweeps/). It is copied into the run directory.
    pub spec: PathBuf,
    /// Array tasks, one shard each (at most the grid's number of 8192-design chunks).
    #[arg(long)]
    pub tasks: u64,
    /// SLURM partition (default: the cluster's default partition).
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per task, in a SLURM time format such as 30, 2:00:00 or 1-00:00:00.
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs per task: each task's sweep runs this many threads.
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: u64,
    /// The run directory: scripts, shards, logs, merged results (default results/<name>.slurm).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Submit the array and the merge job with sbatch.
    #[arg(long)]
    pub submit: bool,
    /// Rewrite the scripts of an existing run directory (its shards are kept).
    #[arg(long)]
    pub force: bool,
}

/// `csea map --scale`: one colour scale for all panels, or one per panel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ScaleArg {
    Shared,
    PerPanel,
}

/// The Euler kernel of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum KernelArg {
    Batched,
    Scalar,
}

/// The parameters of one design: the model defaults, changed by the flags given.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// C-SEA (`cvt`) or regular SEA (`sea`).
    #[arg(long, value_enum)]
    pub transmission: Option<TransmissionArg>,
    /// Moving mass of the actuator [kg].
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
    pub m2: Option<f64>,
    /// Viscous damping coefficient of the motor [N·s/m].
    #[arg(long, value_name = "NS_PER_M", allow_negative_numbers = true)]
    pub km: Option<f64>,
    /// Set any parameter, e.g. --set r=9.5 --set horizon=0.2 (repeatable; parameters below).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<Assignment>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum TransmissionArg {
    Cvt,
    Sea,
}

/// `csea map`'s arguments.
#[derive(Debug, Args)]
pub struct MapArgs {
    /// A results file, or a directory of the shard files of one sweep.
    pub results: PathBuf,
    /// The x axis.
    #[arg(long, default_value = "km")]
    pub x: String,
    /// The y axis.
    #[arg(long, default_value = "m2")]
    pub y: String,
    /// The outcome column drawn (apex_height, the default; v_max, t_liftoff, peak_output_force,
    /// …).
    #[arg(long, default_value = "apex_height")]
    pub z: String,
    /// Draw Δ = z(A) − z(B) between two values of an axis, with the crossover.
    #[arg(long, value_name = "AXIS=A,B")]
    pub compare: Option<Compare>,
    /// The slice axis whose value colours the crossover family.
    #[arg(long)]
    pub by: Option<String>,
    /// Draw only the slices where this slice axis has this value, e.g. --at stroke=0.15
    /// (repeatable: one per slice axis).
    #[arg(long, value_name = "AXIS=VALUE")]
    pub at: Vec<String>,
    /// One colour scale for every panel (`shared`: values compare across panels) or one per
    /// panel (`per-panel`: the detail within each).
    #[arg(long, value_enum, default_value = "shared")]
    pub scale: ScaleArg,
    /// The directory the figures go into.
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite existing figures.
    #[arg(long)]
    pub force: bool,
}
