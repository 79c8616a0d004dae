//! `csea optimize`'s report of one optimisation — the best straight line (`--profile linear`) or
//! the best shape of K knots (`--profile knots`) — as JSON and as text, with the paper's CVT and
//! the SEA beside it.

use csea_dynamics::{Integrator, LiftOff, ParamName, ParamValue, Params, Transmission};
use csea_optimize::{
    Objective, Optimum, PAPER_G0, PAPER_R, Problem, SearchBox, ShapeOptimum, ShapeProblem,
    with_shape,
};
use serde_json::{Value, json};

use crate::Error;
use crate::optimum::{at, describe, euler_check};

/// The outcomes of the paper's CVT and of the SEA on the problem's base design.
pub fn references(problem: &Problem) -> [Option<LiftOff>; 2] {
    [at(&problem.base, Some((PAPER_G0, PAPER_R))), at(&problem.base, None)]
}

fn pair(x: Option<LiftOff>) -> Value {
    x.map_or(Value::Null, |l| {
        json!({ "v_liftoff": l.v_liftoff, "v_max": l.v_max, "x_liftoff": l.x_liftoff,
                "peak_output_force": l.peak_output_force })
    })
}

/// (name, required v_liftoff, what it optimises, its unit).
fn objective(problem: &Problem) -> (&'static str, Value, &'static str, &'static str) {
    let o = problem.objective;
    match o {
        Objective::MaxHeight => {
            (o.name(), Value::Null, "largest take-off velocity v_liftoff", "m/s")
        }
        Objective::MaxV => (o.name(), Value::Null, "largest v_max", "m/s"),
        Objective::MinPeakForce { min_v } => {
            (o.name(), json!(min_v), "least peak output force", "N")
        }
    }
}

/// The optimum's gain over the reference `other` in the objective's velocity \[m/s\].
fn gain(objective: Objective, v: f64, other: Option<LiftOff>) -> Option<f64> {
    other.map(|l| v - objective.velocity(&l))
}

/// The JSON of the best line.
pub fn line_json(problem: &Problem, o: &Optimum) -> Value {
    let [paper, sea] = references(problem);
    let (objective, min_v, _, _) = objective(problem);
    let s = &problem.search;
    let params = Params { g0: o.g0, r: o.r, ..problem.base };
    json!({
        "profile": "linear",
        "g0": o.g0, "r": o.r, "v_liftoff": o.v_liftoff, "x_liftoff": o.x_liftoff,
        "v_max": o.v_max, "peak_output_force": o.peak_output_force,
        "converged": o.converged, "objective": objective, "objective_value": o.objective,
        "iterations": o.iterations, "evaluations": o.evaluations,
        "g0_at_bound": o.g0_at_bound, "r_at_bound": o.r_at_bound, "min_v_liftoff": min_v,
        "max_peak_output_force": problem.max_force,
        "equal_stroke": problem.equal_stroke,
        "euler_check": euler_check(&params),
        "search": {
            "g0_min": s.g0.0, "g0_max": s.g0.1, "r_min": s.r_min, "r_max": s.r_max,
            "r_limit_fraction": s.r_limit_fraction,
        },
        "paper_cvt": pair(paper),
        "sea": pair(sea),
        "params": serde_json::to_value(params).expect("parameters serialise"),
    })
}

/// The text of the best line.
pub fn line_text(problem: &Problem, o: &Optimum) -> String {
    let (_, _, what, unit) = objective(problem);
    let mut s = format!("best CVT ({what}): {}\n", describe(problem));
    s += &format!("  g0                     {:.6}\n", o.g0);
    s += &format!("  r                      {:.6} 1/m\n", o.r);
    s += &outcome_lines(
        [o.v_liftoff, o.x_liftoff, o.v_max, o.peak_output_force, o.objective],
        unit,
        (o.iterations, o.evaluations, o.converged),
    );
    s += &euler_lines(&Params { g0: o.g0, r: o.r, ..problem.base });
    if o.g0_at_bound || o.r_at_bound {
        s += &format!(
            "  at a bound of the box: {}{}\n",
            if o.g0_at_bound { "g0 " } else { "" },
            if o.r_at_bound {
                "r (its lower bound, or the gear-ratio limit / --r-max)"
            } else {
                ""
            }
        );
    }
    s + &references_text(problem)
}

/// The lines of what an optimum achieves and what its search cost.
fn outcome_lines(
    [v_liftoff, x_liftoff, v_max, force, objective]: [f64; 5],
    unit: &str,
    (iterations, evaluations, converged): (u64, u64, bool),
) -> String {
    format!(
        "  v_liftoff              {v_liftoff:.6} m/s\n  x_liftoff              {x_liftoff:.6} m\n  \
         v_max                  {v_max:.6} m/s\n  peak_output_force      {force:.6} N\n  \
         objective              {objective:.6} {unit}\n  search                 {iterations} \
         iterations from the best start, {evaluations} strokes, converged: {converged}\n"
    )
}

/// The Euler check of a design, one line.
fn euler_lines(p: &Params) -> String {
    let c = euler_check(p);
    let v = |x: Option<f64>| x.map_or("no lift-off".to_string(), |v| format!("{v:.6} m/s"));
    let euler: Vec<String> =
        c.euler.iter().map(|e| format!("dt {:e} s: {}", e.dt, v(e.v_liftoff))).collect();
    format!("  euler check            v_liftoff by Euler at {}\n", euler.join(", "))
}

fn references_text(problem: &Problem) -> String {
    let [paper, sea] = references(problem);
    let show = |label: &str, l: Option<LiftOff>| match l {
        Some(l) => format!(
            "  {label:<22} v_liftoff {:.6} m/s, v_max {:.6} m/s, peak force {:.6} N\n",
            l.v_liftoff, l.v_max, l.peak_output_force
        ),
        None => format!("  {label:<22} no lift-off\n"),
    };
    show("paper's CVT (2, 9.9)", paper) + &show("SEA", sea)
}

/// The JSON of the best shape: its gear ratios `gr`, what a stroke of it achieves, the best line
/// it started from, and the design's parameters (for `csea stroke --set …`).
pub fn shape_json(problem: &ShapeProblem, o: &ShapeOptimum) -> Value {
    let [paper, sea] = references(&problem.line);
    let (objective, min_v, _, _) = objective(&problem.line);
    let best_line = o.line.map_or(Value::Null, |l| {
        json!({ "g0": l.g0, "r": l.r, "v_liftoff": l.v_liftoff, "x_liftoff": l.x_liftoff,
                "v_max": l.v_max, "peak_output_force": l.peak_output_force })
    });
    let ob = problem.line.objective;
    let v = ob.pick(o.v_max, o.v_liftoff);
    let params = with_shape(&problem.line.base, &o.gr);
    json!({
        "profile": "knots", "knots": problem.knots, "gr": o.gr,
        "v_liftoff": o.v_liftoff, "x_liftoff": o.x_liftoff,
        "v_max": o.v_max, "peak_output_force": o.peak_output_force,
        "objective": objective, "objective_value": o.objective, "min_v_liftoff": min_v,
        "max_peak_output_force": problem.line.max_force,
        "euler_check": euler_check(&params),
        "converged": o.converged, "iterations": o.iterations, "evaluations": o.evaluations,
        "gr_at_bound": o.at_bound, "line_won": o.line_won,
        "search": { "gr_min": problem.gr.0, "gr_max": problem.gr.1 },
        "full_travel": problem.full_travel,
        "best_line": best_line,
        "gain_over_best_line": o.line.map(|l| v - ob.velocity_of_line(&l)),
        "gain_over_paper_cvt": gain(ob, v, paper),
        "gain_over_sea": gain(ob, v, sea),
        "paper_cvt": pair(paper),
        "sea": pair(sea),
        "params": serde_json::to_value(params).expect("parameters serialise"),
    })
}

/// The text of the best shape.
pub fn shape_text(problem: &ShapeProblem, o: &ShapeOptimum) -> String {
    let (_, _, what, unit) = objective(&problem.line);
    let mut s = format!(
        "best CVT shape of {} knots ({what}): gr in [{}, {}]{}, integrator {}\n",
        problem.knots,
        problem.gr.0,
        problem.gr.1,
        if problem.full_travel { ", full travel" } else { "" },
        problem.line.base.integrator.name()
    );
    for (j, g) in o.gr.iter().enumerate() {
        let bound = if o.at_bound[j] { "  (at a bound of the box)" } else { "" };
        s += &format!("  gr_{j}                   {g:.6}{bound}\n");
    }
    s += &outcome_lines(
        [o.v_liftoff, o.x_liftoff, o.v_max, o.peak_output_force, o.objective],
        unit,
        (o.iterations, o.evaluations, o.converged),
    );
    s += &euler_lines(&with_shape(&problem.line.base, &o.gr));
    s += &match &o.line {
        Some(l) => format!(
            "  best line (g0 {:.6}, r {:.6}) v_liftoff {:.6} m/s, v_max {:.6} m/s, peak force \
             {:.6} N{}\n",
            l.g0,
            l.r,
            l.v_liftoff,
            l.v_max,
            l.peak_output_force,
            if o.line_won { "  (no shape in the box did better)" } else { "" }
        ),
        None => "  best line              none meets the requirement\n".to_string(),
    };
    s + &references_text(&problem.line)
}

/// The objective a request names: `max-height` (the default), `max-v` or `min-peak-force`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ObjectiveKind {
    #[default]
    MaxHeight,
    MaxV,
    MinPeakForce,
}

impl ObjectiveKind {
    /// Every objective, by name.
    pub const ALL: [ObjectiveKind; 3] =
        [ObjectiveKind::MaxHeight, ObjectiveKind::MaxV, ObjectiveKind::MinPeakForce];

    /// `max-height`, `max-v` or `min-peak-force`.
    pub fn name(self) -> &'static str {
        match self {
            ObjectiveKind::MaxHeight => "max-height",
            ObjectiveKind::MaxV => "max-v",
            ObjectiveKind::MinPeakForce => "min-peak-force",
        }
    }

    /// The objective named `text`.
    pub fn parse(text: &str) -> Result<ObjectiveKind, Error> {
        ObjectiveKind::ALL.into_iter().find(|o| o.name() == text).ok_or_else(|| {
            Error::input(
                format!("objective {text:?}"),
                "allowed: \"max-height\", \"max-v\", \"min-peak-force\"",
            )
        })
    }
}

/// What to optimise, as `csea optimize`'s flags (and the Python package's `csea.optimize`) say it.
#[derive(Debug, Clone)]
pub struct Request {
    /// The base design, every assignment applied (its G0 and R are what is searched).
    pub base: Params,
    /// The parameters the user assigned (`--set NAME=VALUE`), with their values.
    pub set: Vec<(ParamName, ParamValue)>,
    /// The user asked for the SEA (which has no (G0, R) to search).
    pub sea: bool,
    /// What is optimised.
    pub objective: ObjectiveKind,
    /// `v_liftoff>=V` \[m/s\].
    pub min_v: Option<f64>,
    /// `peak_output_force<=F` \[N\].
    pub max_force: Option<f64>,
    pub equal_stroke: bool,
    pub full_travel: bool,
    /// `Some(K)`: the best shape of K knots (`--profile knots`); `None`: the best line.
    pub knots: Option<usize>,
    /// The box of every gear ratio of a shape.
    pub gr: (f64, f64),
    pub search: SearchBox,
}

impl Request {
    /// The best-line problem the request describes, every inconsistency named first.
    pub fn problem(&self) -> Result<Problem, Error> {
        if self.sea {
            return Err(Error::input(
                "--transmission sea",
                "optimize searches the CVT's (G0, R); the SEA has none (its v_max is reported \
                 beside the optimum)",
            ));
        }
        let chosen = [ParamName::G0, ParamName::R, ParamName::Transmission];
        if let Some((name, value)) = self.set.iter().find(|(n, _)| chosen.contains(n)) {
            return Err(Error::input(
                format!("--set {name}={value}"),
                format!(
                    "optimize chooses {name} itself; bound the search with --g0-min, --g0-max, \
                     --r-min, --r-max instead"
                ),
            ));
        }
        let mut base = self.base;
        base.transmission = Transmission::Cvt;
        // The adaptive integrator (smooth v_max) unless the user chose one.
        if !self.set.iter().any(|(n, _)| *n == ParamName::Integrator) {
            base.integrator = Integrator::Adaptive;
        }
        if self.full_travel && self.knots.is_none() {
            return Err(Error::input(
                "--constraint full-travel",
                "goes with --profile knots (for a line, x_out(stroke) = stroke is equal-stroke)",
            ));
        }
        let objective = match (self.objective, self.min_v) {
            (ObjectiveKind::MaxHeight, None) => Objective::MaxHeight,
            (ObjectiveKind::MaxV, None) => Objective::MaxV,
            (ObjectiveKind::MinPeakForce, Some(v)) => Objective::MinPeakForce { min_v: v },
            (kind, Some(v)) => {
                return Err(Error::input(
                    format!("--constraint v_liftoff>={v}"),
                    format!(
                        "goes with --objective min-peak-force ({} maximises a velocity)",
                        kind.name()
                    ),
                ));
            }
            (ObjectiveKind::MinPeakForce, None) => {
                return Err(Error::input(
                    "--objective min-peak-force",
                    "needs --constraint v_liftoff>=V: the take-off velocity to keep (without \
                     one, the least force is a CVT that barely lifts off)",
                ));
            }
        };
        Ok(Problem {
            base,
            objective,
            search: self.search,
            equal_stroke: self.equal_stroke,
            max_force: self.max_force,
        })
    }

    /// The shape problem around the line problem `line`, where the request asks for knots.
    pub fn shape(&self, line: Problem) -> Option<ShapeProblem> {
        let (gr, full_travel) = (self.gr, self.full_travel);
        self.knots.map(|knots| ShapeProblem { line, knots, gr, full_travel })
    }

    /// Optimises one design: the report as JSON and as text.
    pub fn run(&self) -> Result<(Value, String), Error> {
        let line = self.problem()?;
        if let Some(shape) = self.shape(line) {
            let o = csea_optimize::optimize_shape(&shape)?;
            return Ok((shape_json(&shape, &o), shape_text(&shape, &o)));
        }
        let o = csea_optimize::optimize(&line)?;
        Ok((line_json(&line, &o), line_text(&line, &o)))
    }
}
