//! Sweeps: `sweep`, `merge`, `info`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use anyhow::Result;
use csea_sweep::info::info as read_info;
use csea_sweep::table::keys;
use csea_sweep::{Engine, Kernel, Progress, RunOptions, Shard, Spec, cluster};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::args::{KernelArg, SweepArgs};
use crate::output::InputError;

/// The engine that is running: this binary's version and the commit it was built from.
pub fn engine() -> Engine {
    Engine {
        version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: option_env!("CSEA_GIT_COMMIT").map(str::to_string),
    }
}

/// Progress on a terminal: an indicatif bar with designs done, designs/s and ETA.
struct Bar(ProgressBar);

impl Progress for Bar {
    fn begin(&self, total: u64, done: u64) {
        self.0.set_length(total);
        self.0.set_position(done);
        self.0.reset_eta();
    }
    fn advance(&self, n: u64) {
        self.0.inc(n);
    }
    fn assembling(&self) {
        self.0.set_message("writing results");
    }
}

/// Progress without a terminal: a few plain lines (start, each quarter, assembling).
struct Lines {
    total: AtomicU64,
    done: AtomicU64,
    next_quarter: AtomicU64,
    start: Mutex<Option<Instant>>,
}

impl Progress for Lines {
    fn begin(&self, total: u64, done: u64) {
        self.total.store(total, Ordering::Relaxed);
        self.done.store(done, Ordering::Relaxed);
        *self.start.lock().unwrap_or_else(|e| e.into_inner()) = Some(Instant::now());
        eprintln!("sweep: {total} designs, {done} from checkpoints");
    }
    fn advance(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        let total = self.total.load(Ordering::Relaxed).max(1);
        let quarter = done * 4 / total;
        let q = self.next_quarter.load(Ordering::Relaxed).max(1);
        if quarter >= q
            && quarter < 4
            && self
                .next_quarter
                .compare_exchange(q, quarter + 1, Ordering::Relaxed, Ordering::Relaxed)
                .is_ok()
        {
            let secs = self
                .start
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .map_or(0.0, |s| s.elapsed().as_secs_f64());
            eprintln!("sweep: {done}/{total} designs ({}%), {secs:.1} s", done * 100 / total);
        }
    }
    fn assembling(&self) {
        eprintln!("sweep: writing results");
    }
}

pub fn sweep(args: &SweepArgs) -> Result<()> {
    let SweepArgs { ref spec, ref out, mut threads, resume, force, ref shard, quiet, kernel } =
        *args;
    let spec = Spec::read(spec)?;
    let env = |k: &str| std::env::var(k).ok();
    let shard = match shard.as_deref() {
        None => None,
        Some("slurm") => Some(cluster::slurm_shard(env, None)?),
        Some(text) => match text.strip_prefix("slurm/") {
            Some(n) => {
                let count = n.trim().parse::<u64>().map_err(|_| {
                    InputError(format!(
                        "--shard {text}: expected slurm/N with a whole number N >= 1"
                    ))
                })?;
                Some(cluster::slurm_shard(env, Some(count))?)
            }
            None => Some(Shard::parse(text)?),
        },
    };
    if shard.is_some() && args.shard.as_deref().is_some_and(|s| s.starts_with("slurm")) {
        threads = threads.or(cluster::slurm_threads(env)?);
    }
    let out = out.clone();
    if threads == Some(0) {
        return Err(InputError(
            "--threads 0: give at least 1 (or leave it out for all cores)".into(),
        )
        .into());
    }
    let out = match (out, shard) {
        (Some(o), _) => o,
        (None, None) => PathBuf::from("results").join(format!("{}.parquet", spec.name)),
        (None, Some(_)) => {
            return Err(InputError(
                "--shard needs --out DIR, the directory the shard files go into".into(),
            )
            .into());
        }
    };
    if shard.is_none() && out.is_dir() {
        return Err(InputError(format!(
            "--out {} is a directory; give a file path (…/NAME.parquet)",
            out.display()
        ))
        .into());
    }
    let kernel = match kernel {
        KernelArg::Batched => Kernel::Batched,
        KernelArg::Scalar => Kernel::Scalar,
    };
    let opts = RunOptions { threads, resume, force, shard, kernel };
    let started = Instant::now();
    let summary = if !quiet && std::io::stderr().is_terminal() {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} designs  {per_sec}  ETA {eta}  {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        let bar = Bar(bar);
        let s = csea_sweep::run(&spec, &out, &opts, &engine(), &bar);
        bar.0.finish_and_clear();
        s?
    } else if quiet {
        csea_sweep::run(&spec, &out, &opts, &engine(), &csea_sweep::NoProgress)?
    } else {
        let lines = Lines {
            total: AtomicU64::new(0),
            done: AtomicU64::new(0),
            next_quarter: AtomicU64::new(1),
            start: Mutex::new(None),
        };
        csea_sweep::run(&spec, &out, &opts, &engine(), &lines)?
    };
    let secs = started.elapsed().as_secs_f64();
    if summary.already_complete {
        eprintln!(
            "{} is already complete ({} designs); nothing to do",
            summary.path.display(),
            summary.rows
        );
    } else {
        eprintln!(
            "wrote {} designs to {} ({} computed, {} from checkpoints) in {secs:.2} s ({:.0} designs/s)",
            summary.rows,
            summary.path.display(),
            summary.computed,
            summary.resumed,
            summary.computed as f64 / secs.max(1e-9),
        );
    }
    Ok(())
}

pub fn merge(dir: &Path, out: &Path, force: bool) -> Result<()> {
    let s = csea_sweep::merge(dir, out, force)?;
    eprintln!("merged {} shards ({} designs) into {}", s.shards, s.rows, s.path.display());
    Ok(())
}

pub fn info(path: &Path, show_spec: bool) -> Result<()> {
    let i = read_info(path)?;
    let m = |k: &str| i.metadata.get(k).map_or("-", String::as_str);
    println!("results      {}", path.display());
    println!("rows         {} of {} designs in the grid", i.rows, m(keys::DESIGNS));
    if let Some(s) = i.metadata.get(keys::SHARD) {
        println!("shard        {s} (designs {})", m(keys::SHARD_RANGE));
    }
    println!("spec sha256  {}", m(keys::SPEC_SHA256));
    println!("engine       csea {} (git {})", m(keys::ENGINE_VERSION), m(keys::GIT_COMMIT));
    println!("axes         {}", m(keys::AXES));
    if let Some(o) = i.metadata.get(keys::OPTIMIZE) {
        println!("optimised    the best CVT per design: {o}");
    }
    println!("columns      {}", i.columns.join(", "));
    for (t, g) in &i.groups {
        let status: Vec<String> = g.status.iter().map(|(s, n)| format!("{s} {n}")).collect();
        let v = g.v_max.map_or("-".to_string(), |(lo, hi)| format!("{lo:.4} to {hi:.4} m/s"));
        println!("{t:<12} {} rows: {}; v_max {v}", g.rows, status.join(", "));
    }
    if show_spec {
        println!("--- sweep file ---\n{}", m(keys::SPEC));
    }
    Ok(())
}
