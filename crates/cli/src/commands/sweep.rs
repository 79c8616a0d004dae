//! Sweeps: `sweep`, `merge`, `info`.

use std::path::Path;
use std::time::Instant;

use csea_commands::Error;
use csea_commands::designs::{designs_sweep, read_spec};
use csea_commands::sweep::SweepRequest;
use csea_cube::info::info as read_info;
use csea_dynamics::ParamName;
use csea_sweep::{Kernel, SweepError, cluster};
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

use crate::args::{KernelArg, ShardArg, SweepArgs};
use crate::output::{Result, engine, interrupted, stop_on_signals};
use csea_sweep::progress::progress;

pub fn sweep(args: &SweepArgs) -> Result<()> {
    let spec = match (&args.designs, &args.spec) {
        (Some(d), s) => designs_sweep(s.as_deref(), d)?,
        (None, Some(s)) => read_spec(s)?,
        (None, None) => unreachable!("clap requires the sweep file or --designs"),
    };
    let env = |k: &str| std::env::var(k).ok();
    let (shard, threads) = match args.shard {
        None => (None, args.threads),
        Some(ShardArg::Index(s)) => (Some(s), args.threads),
        Some(ShardArg::Slurm(count)) => {
            (Some(cluster::slurm_shard(env, count)?), args.threads.or(cluster::slurm_threads(env)?))
        }
    };
    // SIGTERM (what SLURM sends before a time limit) and SIGINT stop the run at a clean point.
    let stop = Arc::new(AtomicUsize::new(0));
    let req = SweepRequest {
        spec,
        out: args.out.clone(),
        threads,
        resume: args.resume,
        force: args.force,
        shard,
        kernel: match args.kernel {
            KernelArg::Batched => Kernel::Batched,
            KernelArg::Scalar => Kernel::Scalar,
        },
        stop: Some(Arc::clone(&stop)),
    };
    let (out, _) = req.options()?;
    stop_on_signals(&stop, &out)?;
    if args.dry_run {
        print!("{}", req.plan()?);
        return Ok(());
    }
    let started = Instant::now();
    let result = {
        let bar = progress("sweep", args.quiet);
        req.run(&engine(), bar.as_ref())
    };
    let summary = match result {
        Err(Error::Sweep(SweepError::Stopped { done, total })) => {
            return Err(interrupted("designs", done, total, &stop));
        }
        r => r?,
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
    if let Some(line) = none_lifted(&summary.path, &req.spec)? {
        eprintln!("{line}");
    }
    Ok(())
}

/// A warning where no design of the file written lifted off (every outcome null): most often a
/// horizon too short for the designs.
fn none_lifted(path: &Path, spec: &csea_grid::Spec) -> Result<Option<String>> {
    let df = csea_results::table::read_projection(path, &["status"])?;
    let status = df.column("status").and_then(|c| c.str().cloned());
    let Ok(status) = status else { return Ok(None) };
    let lift_off = csea_dynamics::Status::LiftOff.as_str();
    if df.height() == 0 || status.iter().any(|s| s == Some(lift_off)) {
        return Ok(None);
    }
    let grid = spec.grid();
    let set = grid.is_axis(ParamName::Horizon) || grid.is_sampled(ParamName::Horizon);
    let horizon = match set || grid.is_derived(ParamName::Horizon) {
        true => String::new(),
        false => format!(" of {} s", grid.base().horizon),
    };
    Ok(Some(format!(
        "warning: none of the {} designs lifted off, so every outcome is null: their strokes \
         ran out of time (the horizon{horizon}) or diverged; `csea info {}` counts them",
        df.height(),
        path.display()
    )))
}

pub fn merge(dir: &Path, out: &Path, force: bool) -> Result<()> {
    let s = csea_results::merge(dir, out, force)?;
    eprintln!("merged {} shards ({} designs) into {}", s.shards, s.rows, s.path.display());
    Ok(())
}

/// `csea info`'s summary of a results file.
pub(crate) fn info_text(path: &Path, show_spec: bool) -> Result<String> {
    let i = read_info(path)?;
    let p = &i.provenance;
    let m = |v: &Option<String>| v.clone().unwrap_or_else(|| "-".into());
    let mut s = format!("results      {}\n", path.display());
    s += &format!("rows         {} of {} designs in the grid\n", i.rows, m(&p.designs));
    if let Some(shard) = &p.shard {
        s += &format!("shard        {shard} (designs {})\n", m(&p.shard_range));
    }
    // Every reader checks the stored sweep file against its hash (a designs sweep's with its
    // table, when the table is read back from the rows).
    let checked = match p.designs_table {
        None => "the stored sweep file's: checked",
        Some(_) => "of the stored sweep file and its designs table: checked",
    };
    s += &format!("spec sha256  {} ({checked})\n", m(&p.spec_sha256));
    s += &format!("engine       csea {} (git {})\n", m(&p.engine_version), m(&p.git_commit));
    s += &format!("axes         {}\n", m(&p.axes));
    if let Some(sample) = p.spec_with(None).ok().and_then(|spec| spec.sample) {
        s += &format!("sample       {}\n", sample.describe());
    }
    if let Some(d) = p
        .designs_table
        .as_deref()
        .and_then(|j| serde_json::from_str::<csea_grid::DesignsRef>(j).ok())
    {
        s += &format!(
            "designs      {}: {} rows, columns {} (sha256 {})\n",
            d.file,
            d.rows,
            d.columns.join(", "),
            d.sha256
        );
    }
    if let Some(o) = &p.optimize {
        match o.strip_prefix("co-design: ") {
            Some(c) => s += &format!("optimised    each design co-designed: {c}\n"),
            None => s += &format!("optimised    the best CVT per design: {o}\n"),
        }
    }
    // Each column with its unit, as the file's field metadata gives it.
    let columns: Vec<String> = i
        .columns
        .iter()
        .map(|c| match i.units.get(c) {
            Some(u) => format!("{c} [{u}]"),
            None => c.clone(),
        })
        .collect();
    s += &format!("columns      {}\n", columns.join(", "));
    s += &pages_line(&i.pages);
    if i.units.is_empty() {
        s += "units        none stored (a file of layout 3 or older): see the README's tables\n";
    }
    if let Ok(spec) = csea_results::spec_of(path)
        && spec.grid().outcomes().len() < csea_dynamics::OUTCOMES.len()
    {
        let stored: Vec<&str> = spec.grid().outcomes().iter().map(|c| c.name).collect();
        s += &format!(
            "outcomes     {} of {} stored (the sweep file's `outcomes`): {}\n",
            stored.len(),
            csea_dynamics::OUTCOMES.len(),
            stored.join(", ")
        );
    }
    for (t, g) in &i.groups {
        let status: Vec<String> = g.status.iter().map(|(s, n)| format!("{s} {n}")).collect();
        let range = match i.summary {
            Some(c) => {
                let unit = csea_dynamics::outcome_column(c).map_or("", |o| o.unit);
                let v = g
                    .range
                    .map_or("-".to_string(), |(lo, hi)| format!("{lo:.4} to {hi:.4} {unit}"));
                format!("; {c} {v}")
            }
            None => String::new(),
        };
        s += &format!("{t:<12} {} rows: {}{range}\n", g.rows, status.join(", "));
    }
    if !i.no_lift_off.is_empty() {
        let spec = csea_results::spec_of(path)?;
        s += &horizon_line(&csea_sweep::horizon::horizon_check(spec.grid(), &i.no_lift_off));
    }
    if show_spec {
        s += &format!("--- sweep file ---\n{}\n", m(&p.spec_text));
    }
    Ok(s)
}

/// The lines that say whether the footer was checked against its digest and how many pages
/// against their CRC-32 (and how many had none).
fn pages_line(p: &csea_parquet::Pages) -> String {
    let footer = match p.footers_unchecked {
        0 => "footer       checked against its SHA-256 (csea.footer_sha256): intact\n",
        _ => "footer       unchecked: it stores no csea.footer_sha256 (written by another tool?)\n",
    };
    footer.to_string()
        + &match (p.checked, p.unchecked) {
            (n, 0) => format!("pages        all {n} checked against their CRC-32: intact\n"),
            (0, u) => format!(
                "pages        unchecked: none of the {u} pages has a CRC-32 (written by another tool?)\n"
            ),
            (n, u) => format!(
                "pages        {n} checked against their CRC-32: intact; {u} without one: unchecked\n"
            ),
        }
}

/// The line that says whether a grid's `no_lift_off` designs are the horizon's verdict.
pub(crate) fn horizon_line(h: &csea_sweep::horizon::HorizonCheck) -> String {
    let f = csea_sweep::horizon::HORIZON_FACTOR;
    let sample = if h.checked < h.no_lift_off {
        format!(" (an even sample of {})", h.checked)
    } else {
        String::new()
    };
    if h.depends() {
        format!(
            "horizon      warning: {} of the {} no_lift_off designs checked{sample} lift off with \
             {f}× the horizon: their verdict is the horizon's, not the design's\n",
            h.lift_off_later, h.checked
        )
    } else {
        format!(
            "horizon      none of the {} no_lift_off designs checked{sample} lifts off with {f}× \
             the horizon\n",
            h.checked
        )
    }
}

pub fn info(path: &Path, show_spec: bool) -> Result<()> {
    print!("{}", info_text(path, show_spec)?);
    Ok(())
}

pub fn verify(path: &Path, resimulate: &str, json: bool) -> Result<()> {
    use csea_commands::verify::{Resimulate, VerifyRequest, text};
    let req =
        VerifyRequest { path: path.to_path_buf(), resimulate: Resimulate::parse(resimulate)? };
    let report = req.run(&engine())?;
    match json {
        true => println!("{}", serde_json::to_string_pretty(&report)?),
        false => print!("{}", text(&report)),
    }
    match report.ok {
        true => Ok(()),
        false => Err(Error::Check(format!("{}: not what its provenance says", path.display()))),
    }
}
