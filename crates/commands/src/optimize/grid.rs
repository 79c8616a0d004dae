//! `optimize` beyond one design: the Pareto front of take-off velocity against peak output force,
//! and the best CVT (line or shape) of every design of a grid, as files for the caller to write.

use std::path::Path;
use std::sync::atomic::AtomicUsize;

use csea_grid::Spec;
use csea_grid::spec::sha256_hex;
use csea_optimize::Optimum;
use csea_results::Engine;
use csea_results::lock::OutputLock;
use csea_study::optimum::{
    MapExec, at, cvt_grid, describe, map_bytes, optimum_map, pareto_files, shape_map,
    shape_map_bytes,
};
use csea_sweep::Progress;
use csea_sweep::maprun::{MAP_CHUNK, MapRun};
use serde_json::{Value, json};

use super::OptimizeRequest;
use crate::{Artefact, Error, Report};

/// A Pareto front: its files (`STEM.csv`, `STEM.png`, `STEM.svg`) and its points.
pub struct Pareto {
    pub files: Vec<Artefact>,
    pub report: Report,
}

impl Pareto {
    /// The names of the files of a front written as `stem`.
    pub fn file_names(stem: &str) -> [String; 3] {
        ["csv", "png", "svg"].map(|ext| format!("{stem}.{ext}"))
    }
}

/// The best CVT of every design of a grid: the results table's bytes and what it holds, in one
/// line; the lock on the output and the checkpoints, for [`MapOutput::written`].
pub struct MapOutput {
    pub bytes: Vec<u8>,
    pub designs: usize,
    pub summary: String,
    checkpoints: MapRun,
    lock: OutputLock,
}

impl MapOutput {
    pub(crate) fn new(
        bytes: Vec<u8>,
        (designs, summary): (usize, String),
        checkpoints: MapRun,
        lock: OutputLock,
    ) -> MapOutput {
        MapOutput { bytes, designs, summary, checkpoints, lock }
    }

    /// Once the table is written: its checkpoints removed and the lock on its output released.
    pub fn written(self) -> Result<(), Error> {
        self.checkpoints.finish()?;
        self.lock.release();
        Ok(())
    }
}

/// How `csea optimize --sweep` runs its map: its output file (the checkpoints beside it),
/// whether to resume or start over, and the stop request (set to a signal number by SIGINT or
/// SIGTERM).
pub struct MapJob<'a> {
    pub out: &'a Path,
    pub resume: bool,
    pub force: bool,
    pub stop: &'a AtomicUsize,
}

impl MapJob<'_> {
    /// The checkpointed run of `spec`'s map searched as `search` (any change of either, or of the
    /// engine, is another run).
    pub(crate) fn run(&self, spec: &Spec, search: &str, engine: &Engine) -> MapRun {
        let search = sha256_hex(search.as_bytes());
        MapRun {
            out: self.out.to_path_buf(),
            identity: format!(
                "sweep file sha256 {}, search {}, csea {} (git {})",
                &spec.sha256[..12.min(spec.sha256.len())],
                &search[..12],
                engine.version,
                engine.git_commit.as_deref().unwrap_or("unknown")
            ),
            chunk: MAP_CHUNK,
            resume: self.resume,
            force: self.force,
        }
    }
}

impl OptimizeRequest {
    /// The front of `points` points (at least 2) of the request's design, its files named `stem`.
    pub fn pareto(
        &self,
        points: usize,
        threads: Option<usize>,
        stem: &str,
    ) -> Result<Pareto, Error> {
        if points < 2 {
            return Err(Error::input(format!("pareto = {points}"), "give at least 2 points"));
        }
        let problem = self.problem()?;
        let paper = at(&problem.base, Some(csea_optimize::paper_criteria(&problem.base)));
        let extra: Vec<f64> = paper.map(|p| p.v_liftoff).into_iter().collect();
        let front = csea_sweep::execute::pool(threads)?
            .install(|| csea_optimize::pareto(&problem, points, &extra))?;
        let sea = at(&problem.base, None);
        let (csv, figure) = pareto_files(&problem, &front, paper, sea)?;
        let mut files = vec![Artefact::new(format!("{stem}.csv"), csv)];
        files.extend(Artefact::figure(stem, figure));
        let value = Value::Array(
            front
                .iter()
                .map(|p| {
                    let o = &p.optimum;
                    json!({"min_v_liftoff": p.min_v, "g0": o.g0, "r": o.r,
                           "v_liftoff": o.v_liftoff, "v_max": o.v_max, "x_liftoff": o.x_liftoff,
                           "peak_output_force": o.peak_output_force, "converged": o.converged})
                })
                .collect(),
        );
        let mut text = format!(
            "Pareto front of take-off velocity against peak output force ({})\n",
            describe(&problem)
        );
        text += &format!(
            "  {:>10} {:>10} {:>16} {:>12} {:>12} {:>10}\n",
            "g0", "r [1/m]", "v_liftoff [m/s]", "v_max [m/s]", "F_peak [N]", "converged"
        );
        for p in &front {
            let o = &p.optimum;
            text += &format!(
                "  {:>10.5} {:>10.5} {:>16.6} {:>12.6} {:>12.6} {:>10}\n",
                o.g0, o.r, o.v_liftoff, o.v_max, o.peak_output_force, o.converged
            );
        }
        Ok(Pareto { files, report: Report { value, text } })
    }

    /// The best CVT of every design of `spec` (its file named `label` in messages; axes of the
    /// motor and the body, not g0 or r), by the request's objective and constraints, in chunks
    /// kept as checkpoints beside `job.out` (a stop request ends the run with
    /// `SweepError::Stopped`; `job.resume` continues it).
    pub fn map(
        &self,
        spec: &Spec,
        label: &str,
        threads: Option<usize>,
        progress: &dyn Progress,
        engine: &Engine,
        job: &MapJob,
    ) -> Result<MapOutput, Error> {
        let grid = cvt_grid(spec, label)?;
        sweep_designs(&self.design, label)?;
        let problem = self.problem_at(*spec.grid().base())?;
        // One writer per output, as for a sweep: a second run on it is refused, naming this one.
        let lock = csea_results::lock::lock(job.out)?;
        if let Some(shape) = self.shape(problem) {
            let run = job.run(spec, &format!("{shape:?}"), engine);
            let exec = MapExec::Checkpointed { run: &run, stop: job.stop };
            let rows =
                shape_map(&grid, &shape, threads, progress, exec).map_err(|e| refused(e, &lock))?;
            let ok = rows.iter().filter(|r| r.optimum.is_ok()).count();
            return Ok(MapOutput {
                bytes: shape_map_bytes(spec, &grid, &shape, &rows, engine)?,
                designs: rows.len(),
                summary: format!("{ok} shapes optimised"),
                checkpoints: run,
                lock,
            });
        }
        let run = job.run(spec, &format!("{problem:?}"), engine);
        let exec = MapExec::Checkpointed { run: &run, stop: job.stop };
        let rows =
            optimum_map(&grid, &problem, threads, progress, exec).map_err(|e| refused(e, &lock))?;
        let ok: Vec<&Optimum> = rows.iter().filter_map(|r| r.optimum.as_ref().ok()).collect();
        let sea_wins = rows
            .iter()
            .filter(|r| {
                matches!((&r.optimum, r.v_sea),
                    (Ok(o), Some(s)) if s > problem.objective.velocity_of_line(o))
            })
            .count();
        let summary = format!(
            "{} optimised ({} converged), {} without an optimum; the SEA beats the best CVT at \
             {sea_wins}",
            ok.len(),
            ok.iter().filter(|o| o.converged).count(),
            rows.len() - ok.len(),
        );
        Ok(MapOutput {
            bytes: map_bytes(spec, &grid, &problem, &rows, engine)?,
            designs: rows.len(),
            summary,
            checkpoints: run,
            lock,
        })
    }

    /// What [`OptimizeRequest::map`] would do, without doing it (`--dry-run`): the motors, the
    /// chunks (and how many a resume would keep), where the checkpoints go, and an estimate of
    /// the time from one motor's search, timed here.
    pub fn map_plan(
        &self,
        spec: &Spec,
        label: &str,
        threads: Option<usize>,
        engine: &Engine,
        job: &MapJob,
    ) -> Result<String, Error> {
        let grid = cvt_grid(spec, label)?;
        sweep_designs(&self.design, label)?;
        let problem = self.problem_at(*spec.grid().base())?;
        let shape = self.shape(problem);
        let run = match &shape {
            Some(s) => job.run(spec, &format!("{s:?}"), engine),
            None => job.run(spec, &format!("{problem:?}"), engine),
        };
        let (chunks, done) = run.chunks(grid.len());
        let first = grid.params_range(0, 1).next().expect("a grid has a design");
        let at = csea_optimize::Problem {
            base: csea_dynamics::Params {
                transmission: csea_dynamics::Transmission::Cvt,
                integrator: problem.base.integrator,
                ..first
            },
            ..problem
        };
        let t0 = std::time::Instant::now();
        let _ = match &shape {
            Some(s) => {
                csea_optimize::optimize_shape(&csea_optimize::ShapeProblem { line: at, ..*s })
                    .map(|_| ())
            }
            None => csea_optimize::optimize(&at).map(|_| ()),
        };
        let one = t0.elapsed().as_secs_f64();
        let what = if shape.is_some() { "best shape each" } else { "best CVT (G0, R) each" };
        let job_of = (job, &run, (chunks, done));
        Ok(plan_text(job_of, (grid.len(), "motors", what), ("one motor's search", one), threads))
    }
}

/// A map's plan (`--dry-run`): its `designs` (`unit`) and what each gets, its chunks (and how many
/// a resume keeps), where the checkpoints go, and the estimate from `timed` taking `one` second.
pub(crate) fn plan_text(
    (job, run, (chunks, done)): (&MapJob, &MapRun, (u64, u64)),
    (designs, unit, what): (u64, &str, &str),
    (timed, one): (&str, f64),
    threads: Option<usize>,
) -> String {
    let threads = threads.unwrap_or_else(rayon::current_num_threads).max(1);
    let left = designs.saturating_sub(done * MAP_CHUNK) as f64;
    let kept = match (job.resume, done) {
        (true, d) => format!(" ({d} of the chunks done: a resume keeps them)"),
        (false, _) if run.partial().exists() => {
            " (an interrupted run's: a resume continues it, a forced run starts over)".into()
        }
        _ => String::new(),
    };
    format!(
        "plan: {designs} {unit}, {what}, in {chunks} chunks of {MAP_CHUNK} into {}\n  \
         checkpoints  {}{kept}\n  compute      about {:.1} s on {threads} threads ({timed} took \
         {one:.3} s here)\n",
        job.out.display(),
        run.partial().display(),
        left * one / threads as f64,
    )
}

/// With a sweep file the designs are the file's: a design flag beside it (which the map would not
/// use) is refused, naming it.
pub(crate) fn sweep_designs(design: &crate::DesignRequest, label: &str) -> Result<(), Error> {
    match design.set.first() {
        None => Ok(()),
        Some(a) => Err(Error::input(
            format!("{} = {}", a.name, a.value),
            format!(
                "the designs of a map are those of its sweep file {label}: set {} in its [base] \
                 (or make it an axis)",
                a.name
            ),
        )),
    }
}

/// `e`, from a map's run: where the run was refused before any work (its checkpoints are of an
/// interrupted run and neither `--resume` nor `--force` was given, or of another run), the lock
/// file `lock` holds is removed, as a refused sweep removes its own; a run stopped or failed
/// part-way keeps it beside its checkpoints.
pub(crate) fn refused(e: Error, lock: &OutputLock) -> Error {
    use csea_sweep::SweepError::{Interrupted, ResumeMismatch};
    if matches!(e, Error::Sweep(Interrupted { .. } | ResumeMismatch { .. })) {
        lock.remove_file();
    }
    e
}
