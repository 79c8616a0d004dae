//! `optimize --vary`: the best values of any numeric parameters of one design at once, by any
//! outcome, under bounds on any outcomes ([`csea_optimize::codesign`]); the box of each
//! parameter as given, or ¼ to 4 times its base value, and every optimum that sits on its box
//! named.

use csea_dynamics::{Integrator, ParamName, ParamValue, Params, outcome_column};
use csea_optimize::codesign::{Bound, CoDesign, CoOptimum, Sense, Side, Vary, codesign};
use serde_json::{Value, json};

use csea_grid::{Grid, Spec};
use csea_results::Engine;
use csea_study::codesign_map::{codesign_map, codesign_map_bytes, describe};
use csea_study::optimum::MapExec;
use csea_sweep::Progress;

use crate::optimize::grid::{plan_text, refused, sweep_designs};
use crate::optimize::{MapJob, MapOutput};
use crate::{DesignRequest, Error, Report, outcome, outcomes_json};

/// A parameter to vary, with its box if one is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VaryRequest {
    pub name: ParamName,
    pub range: Option<(f64, f64)>,
}

/// A bound on an outcome, as named: `outcome <= value` (`at_most`) or `outcome >= value`.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundRequest {
    pub outcome: String,
    pub at_most: bool,
    pub value: f64,
}

/// A co-design: the base design, what is varied, the objective (an outcome and its sense) and the
/// bounds.
#[derive(Debug, Clone)]
pub struct CoDesignRequest {
    pub design: DesignRequest,
    pub vary: Vec<VaryRequest>,
    pub objective: String,
    pub sense: Sense,
    pub bounds: Vec<BoundRequest>,
}

/// The default box of a parameter whose base value is `x` > 0: x/4 to 4·x.
const DEFAULT_SPAN: f64 = 4.0;

impl CoDesignRequest {
    /// The problem the request describes, every inconsistency named first; with it, whether each
    /// box was the default.
    pub fn problem(&self) -> Result<(CoDesign, Vec<bool>), Error> {
        self.problem_at(self.design.params()?, true)
    }

    /// [`CoDesignRequest::problem`] around the base design `base` (the request's own, or a sweep
    /// file's, whose rows each vary what applies to them: `whole` false).
    fn problem_at(&self, mut base: Params, whole: bool) -> Result<(CoDesign, Vec<bool>), Error> {
        // The adaptive integrator (smooth outcomes) unless the user chose one.
        if !self.design.set.iter().any(|a| a.name == ParamName::Integrator) {
            base.integrator = Integrator::Adaptive;
        }
        let mut vary = Vec::new();
        let mut defaults = Vec::new();
        for v in &self.vary {
            if whole && !base.applies(v.name) {
                return Err(Error::input(
                    format!("vary {}", v.name),
                    format!(
                        "{} does not apply to this design (e.g. a CVT parameter of the SEA)",
                        v.name
                    ),
                ));
            }
            let (lo, hi) = match (v.range, base.get(v.name)) {
                (Some(r), _) => r,
                (None, ParamValue::Number(x)) if x > 0.0 && x.is_finite() => {
                    (x / DEFAULT_SPAN, x * DEFAULT_SPAN)
                }
                (None, value) => {
                    return Err(Error::input(
                        format!("vary {} (base value {value})", v.name),
                        format!("give its box: {}=LO:HI", v.name),
                    ));
                }
            };
            vary.push(Vary { name: v.name, lo, hi });
            defaults.push(v.range.is_none());
        }
        let bounds = self
            .bounds
            .iter()
            .map(|b| {
                Ok(Bound {
                    outcome: outcome(&b.outcome, format!("bound on {:?}", b.outcome))?,
                    at_most: b.at_most,
                    value: b.value,
                })
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let objective = outcome(&self.objective, format!("objective {:?}", self.objective))?;
        Ok((CoDesign { base, vary, objective, sense: self.sense, bounds }, defaults))
    }

    /// Optimises: the report as a value and as text.
    pub fn run(&self) -> Result<Report, Error> {
        let (problem, defaults) = self.problem()?;
        let o = codesign(&problem)?;
        Ok(Report {
            value: json_of(&problem, &defaults, &o),
            text: text_of(&problem, &defaults, &o),
        })
    }
}

fn sense_text(s: Sense) -> &'static str {
    match s {
        Sense::Maximize => "maximised",
        Sense::Minimize => "minimised",
    }
}

fn side_text(side: &Option<Side>) -> String {
    match side {
        Some(Side::Lower) => "  <- limited by its lower bound".into(),
        Some(Side::Upper) => "  <- limited by its upper bound".into(),
        Some(Side::Model(why)) => format!("  <- limited by the model, which refuses beyond: {why}"),
        None => String::new(),
    }
}

fn json_of(p: &CoDesign, defaults: &[bool], o: &CoOptimum) -> Value {
    let vary: Vec<Value> = (p.vary.iter().zip(&o.values).zip(&o.limited).zip(defaults))
        .map(|(((v, x), side), default)| {
            json!({ "name": v.name.as_str(), "unit": v.name.unit(), "value": x, "lo": v.lo,
                    "hi": v.hi, "default_box": default, "log": v.log(), "limited_by": side })
        })
        .collect();
    let outcomes = outcomes_json(&o.lift);
    let bounds: Vec<Value> = p
        .bounds
        .iter()
        .map(|b| {
            json!({ "outcome": b.outcome.name, "at_most": b.at_most, "value": b.value,
                          "met_with": (b.outcome.get)(&o.lift) })
        })
        .collect();
    json!({
        "objective": p.objective.name, "sense": sense_text(p.sense), "value": o.objective,
        "unit": p.objective.unit, "transmission": p.base.transmission.name(),
        "vary": vary, "bounds": bounds, "outcomes": outcomes, "converged": o.converged,
        "work": o.work,
    })
}

fn text_of(p: &CoDesign, defaults: &[bool], o: &CoOptimum) -> String {
    let names: Vec<&str> = p.vary.iter().map(|v| v.name.as_str()).collect();
    let mut s = format!(
        "co-design: {} {} over {} ({}, {} integrator)\n",
        p.objective.name,
        sense_text(p.sense),
        names.join(", "),
        p.base.transmission.name(),
        p.base.integrator.name()
    );
    for (((v, x), side), default) in p.vary.iter().zip(&o.values).zip(&o.limited).zip(defaults) {
        let unit = v.name.unit();
        let boxed = match default {
            true => {
                format!("box {} to {} {unit}, the default (1/4 to 4 times the base)", v.lo, v.hi)
            }
            false => format!("box {} to {} {unit}", v.lo, v.hi),
        };
        s += &format!("  {:<22} {x:.6} {unit}   {boxed}{}\n", v.name.as_str(), side_text(side));
    }
    s += &format!("  {:<22} {:.6} {}\n", p.objective.name, o.objective, p.objective.unit);
    for name in ["apex_height", "v_liftoff", "x_liftoff", "peak_output_force", "electrical_energy"]
    {
        let c = outcome_column(name).expect("an outcome");
        if c.name == p.objective.name {
            continue;
        }
        let v = (c.get)(&o.lift)
            .map_or("- (not defined for this design)".into(), |x| format!("{x:.6} {}", c.unit));
        s += &format!("  {name:<22} {v}\n");
    }
    for b in &p.bounds {
        let v = (b.outcome.get)(&o.lift).map_or("null".into(), |x| format!("{x:.6}"));
        s += &format!("  bound {:<16} met: {} {}\n", b.text(), v, b.outcome.unit);
    }
    if !o.converged {
        s += "  (the last local solve stopped at its iteration limit)\n";
    }
    s
}

/// The grid of a co-design map: `spec`'s designs (named `label` in messages), each varied
/// parameter neither an axis nor derived, and applying to some design (an SEA row varies only
/// what it has: its spring, not the CVT's g0 and r).
fn map_grid<'a>(spec: &'a Spec, label: &str, p: &CoDesign) -> Result<&'a Grid, Error> {
    let grid = spec.grid();
    if let Some(rows) = grid.sample() {
        return Err(Error::input(
            format!("{label}: {} sampled rows", rows.rows()),
            "a co-design map runs over a grid of axes, not over a sample or a designs table",
        ));
    }
    for v in &p.vary {
        if grid.axes().iter().any(|a| a.name == csea_grid::Name::Param(v.name)) {
            return Err(Error::input(
                format!("{label}: axis {}", v.name),
                format!("{} is varied, so it cannot be an axis too", v.name),
            ));
        }
        if grid.derived().iter().any(|d| d.name == v.name) {
            return Err(Error::input(
                format!("{label}: [derived] {}", v.name),
                format!("{} is varied, so it cannot be derived too", v.name),
            ));
        }
        if !grid.params_range(0, grid.len()).any(|q| q.applies(v.name)) {
            return Err(Error::input(
                format!("{label}: vary {}", v.name),
                format!("{} applies to no design of the grid (a CVT parameter of SEAs)", v.name),
            ));
        }
    }
    Ok(grid)
}

impl CoDesignRequest {
    /// The co-design of every design of `spec` (its file named `label` in messages), in chunks
    /// kept as checkpoints beside `job.out` (a stop request ends the run with
    /// `SweepError::Stopped`; `job.resume` continues it). Each box is the request's, or 1/4 to 4
    /// times the sweep file's base value.
    pub fn map(
        &self,
        spec: &Spec,
        label: &str,
        threads: Option<usize>,
        progress: &dyn Progress,
        engine: &Engine,
        job: &MapJob,
    ) -> Result<MapOutput, Error> {
        sweep_designs(&self.design, label)?;
        let (problem, _) = self.problem_at(*spec.grid().base(), false)?;
        let grid = map_grid(spec, label, &problem)?;
        let lock = csea_results::lock::lock(job.out)?;
        let run = job.run(spec, &describe(&problem), engine);
        let exec = MapExec::Checkpointed { run: &run, stop: job.stop };
        let rows =
            codesign_map(grid, &problem, threads, progress, exec).map_err(|e| refused(e, &lock))?;
        let ok = rows.iter().filter(|r| r.optimum.is_ok()).count();
        let limited = (rows.iter().filter_map(|r| r.optimum.as_ref().ok()))
            .filter(|o| o.limited_by.iter().any(|l| !l.is_empty()))
            .count();
        let summary = format!(
            "{ok} co-designed, {} without an optimum; {limited} limited by a box or the model",
            rows.len() - ok
        );
        Ok(MapOutput::new(
            codesign_map_bytes(spec, grid, &problem, &rows, engine)?,
            (rows.len(), summary),
            run,
            lock,
        ))
    }

    /// What [`CoDesignRequest::map`] would do, without doing it (`--dry-run`): the designs, the
    /// chunks (and how many a resume would keep), where the checkpoints go, and an estimate of
    /// the time from the first design's co-design, timed here.
    pub fn map_plan(
        &self,
        spec: &Spec,
        label: &str,
        threads: Option<usize>,
        engine: &Engine,
        job: &MapJob,
    ) -> Result<String, Error> {
        sweep_designs(&self.design, label)?;
        let (problem, _) = self.problem_at(*spec.grid().base(), false)?;
        let grid = map_grid(spec, label, &problem)?;
        let run = job.run(spec, &describe(&problem), engine);
        let (chunks, done) = run.chunks(grid.len());
        let mut first = grid.params_range(0, 1).next().expect("a grid has a design");
        first.integrator = problem.base.integrator;
        let t0 = std::time::Instant::now();
        let _ = codesign(&CoDesign { base: first, ..problem.clone() });
        let one = t0.elapsed().as_secs_f64();
        let search = describe(&problem);
        let what = format!("co-designed each ({})", search.trim_start_matches("co-design: "));
        let job_of = (job, &run, (chunks, done));
        let timed = ("the first design's co-design", one);
        Ok(plan_text(job_of, (grid.len(), "designs", &what), timed, threads))
    }
}
