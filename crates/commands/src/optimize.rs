//! `optimize`: the best straight line (`profile = linear`) or the best shape of K knots
//! (`profile = knots`) for one design, as a value and as text with the paper's CVT and the SEA
//! beside it; the Pareto front of one design; and the best CVT of every design of a grid.

use csea_dynamics::{Integrator, LiftOff, MAX_KNOTS, ParamName, ParamValue, Params, Transmission};
use csea_optimize::{
    GR_BOX, Objective, Optimum, Problem, SearchBox, ShapeOptimum, ShapeProblem, Work,
    paper_criteria, with_shape,
};
use csea_study::optimum::{at, describe, euler_check};
use serde_json::{Value, json};

use crate::{DesignRequest, Error, Report};

pub(crate) mod grid;
pub use grid::{MapJob, MapOutput, Pareto};

/// The outcomes of the paper's criteria's CVT ([`csea_optimize::paper_criteria`]) and of the
/// SEA on the problem's base design.
pub fn references(problem: &Problem) -> [Option<LiftOff>; 2] {
    [at(&problem.base, Some(paper_criteria(&problem.base))), at(&problem.base, None)]
}

/// The paper's criteria's CVT of the problem's base design, as JSON.
fn criteria_json(problem: &Problem) -> Value {
    let (g0, r) = paper_criteria(&problem.base);
    json!({ "g0": g0, "r": r })
}

fn pair(x: Option<LiftOff>) -> Value {
    x.map_or(Value::Null, |l| {
        json!({ "v_liftoff": l.v_liftoff, "v_max": l.v_max, "x_liftoff": l.x_liftoff,
                "apex_height": l.apex_height, "peak_output_force": l.peak_output_force })
    })
}

/// (name, required v_liftoff, what it optimises, its unit).
fn objective(problem: &Problem) -> (&'static str, Value, &'static str, &'static str) {
    let o = problem.objective;
    match o {
        Objective::MaxHeight => {
            (o.name(), Value::Null, "highest apex x_liftoff + v_liftoff²/(2g)", "m")
        }
        Objective::MaxTakeoffVelocity => {
            (o.name(), Value::Null, "largest take-off velocity v_liftoff", "m/s")
        }
        Objective::MaxV => (o.name(), Value::Null, "largest v_max", "m/s"),
        Objective::MinPeakForce { min_v } => {
            (o.name(), json!(min_v), "least peak output force", "N")
        }
    }
}

/// The optimum's gain over the reference `other` in the objective's measure (the apex height
/// \[m\], or v_max \[m/s\] for `max-v`).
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
        "apex_height": o.apex_height, "v_max": o.v_max, "peak_output_force": o.peak_output_force,
        "converged": o.converged, "objective": objective, "objective_value": o.objective,
        "iterations": o.iterations, "evaluations": o.evaluations,
        "lane_strokes": o.search.lane_strokes, "batches": o.search.batches,
        "g0_at_bound": o.g0_at_bound, "r_at_bound": o.r_at_bound, "min_v_liftoff": min_v,
        "max_peak_output_force": problem.max_force,
        "equal_stroke": problem.equal_stroke,
        "euler_check": euler_check(&params),
        "search": {
            "g0_min": s.g0.0, "g0_max": s.g0.1, "r_min": s.r_min, "r_max": s.r_max,
            "r_limit_fraction": s.r_limit_fraction,
        },
        "paper_cvt": pair(paper),
        "paper_criteria": criteria_json(problem),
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
        [o.v_liftoff, o.x_liftoff, o.apex_height, o.v_max, o.peak_output_force, o.objective],
        unit,
        (o.iterations, o.evaluations, o.converged, o.search),
    );
    s += &euler_lines(&Params { g0: o.g0, r: o.r, ..problem.base });
    if o.g0_at_bound || o.r_at_bound {
        s += &format!(
            "  at a bound of the box: {}{}\n",
            if o.g0_at_bound { "g0 " } else { "" },
            if o.r_at_bound { "r (its lower bound, or the gear-ratio limit / r_max)" } else { "" }
        );
    }
    s + &references_text(problem)
}

/// The lines of what an optimum achieves and what its search cost.
fn outcome_lines(
    [v_liftoff, x_liftoff, apex, v_max, force, objective]: [f64; 6],
    unit: &str,
    (iterations, evaluations, converged, work): (u64, u64, bool, Work),
) -> String {
    format!(
        "  v_liftoff              {v_liftoff:.6} m/s\n  x_liftoff              {x_liftoff:.6} m\n  \
         apex_height            {apex:.6} m\n  \
         v_max                  {v_max:.6} m/s\n  peak_output_force      {force:.6} N\n  \
         objective              {objective:.6} {unit}\n  search                 {} Euler strokes \
         in {} batches of lanes, then {evaluations} strokes of its integrator ({iterations} \
         iterations), converged: {converged}\n",
        work.lane_strokes, work.batches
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
            "  {label:<22} apex_height {:.6} m, v_liftoff {:.6} m/s, x_liftoff {:.6} m, v_max {:.6} \
             m/s, peak force {:.6} N\n",
            l.apex_height, l.v_liftoff, l.x_liftoff, l.v_max, l.peak_output_force
        ),
        None => format!("  {label:<22} no lift-off\n"),
    };
    let (g0, r) = paper_criteria(&problem.base);
    show(&format!("paper's criteria (G0 {g0}, R {r:.4})"), paper) + &show("SEA", sea)
}

/// The JSON of the best shape: its gear ratios `gr`, what a stroke of it achieves, the best line
/// it started from, and the design's parameters (for `csea stroke --set …`).
pub fn shape_json(problem: &ShapeProblem, o: &ShapeOptimum) -> Value {
    let [paper, sea] = references(&problem.line);
    let (objective, min_v, _, _) = objective(&problem.line);
    let best_line = o.line.map_or(Value::Null, |l| {
        json!({ "g0": l.g0, "r": l.r, "v_liftoff": l.v_liftoff, "x_liftoff": l.x_liftoff,
                "apex_height": l.apex_height, "v_max": l.v_max,
                "peak_output_force": l.peak_output_force })
    });
    let ob = problem.line.objective;
    let v = ob.pick(o.v_max, o.v_liftoff, o.apex_height);
    let params = with_shape(&problem.line.base, &o.gr);
    json!({
        "profile": "knots", "knots": problem.knots, "gr": o.gr,
        "v_liftoff": o.v_liftoff, "x_liftoff": o.x_liftoff, "apex_height": o.apex_height,
        "v_max": o.v_max, "peak_output_force": o.peak_output_force,
        "objective": objective, "objective_value": o.objective, "min_v_liftoff": min_v,
        "max_peak_output_force": problem.line.max_force,
        "euler_check": euler_check(&params),
        "converged": o.converged, "iterations": o.iterations, "evaluations": o.evaluations,
        "lane_strokes": o.search.lane_strokes, "batches": o.search.batches,
        "gr_at_bound": o.at_bound, "line_won": o.line_won,
        "search": { "gr_min": problem.gr.0, "gr_max": problem.gr.1 },
        "full_travel": problem.full_travel,
        "best_line": best_line,
        "gain_over_best_line": o.line.map(|l| v - ob.velocity_of_line(&l)),
        "gain_over_paper_cvt": gain(ob, v, paper),
        "gain_over_sea": gain(ob, v, sea),
        "paper_cvt": pair(paper),
        "paper_criteria": criteria_json(&problem.line),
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
        [o.v_liftoff, o.x_liftoff, o.apex_height, o.v_max, o.peak_output_force, o.objective],
        unit,
        (o.iterations, o.evaluations, o.converged, o.search),
    );
    s += &euler_lines(&with_shape(&problem.line.base, &o.gr));
    s += &match &o.line {
        Some(l) => format!(
            "  best line (g0 {:.6}, r {:.6}) apex_height {:.6} m, v_liftoff {:.6} m/s, v_max \
             {:.6} m/s, peak force {:.6} N{}\n",
            l.g0,
            l.r,
            l.apex_height,
            l.v_liftoff,
            l.v_max,
            l.peak_output_force,
            if o.line_won { "  (no shape in the box did better)" } else { "" }
        ),
        None => "  best line              none meets the requirement\n".to_string(),
    };
    s + &references_text(&problem.line)
}

/// The objective a request names: `max-height` (the default), `max-takeoff-velocity`, `max-v` or
/// `min-peak-force`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ObjectiveKind {
    #[default]
    MaxHeight,
    MaxTakeoffVelocity,
    MaxV,
    MinPeakForce,
}

impl ObjectiveKind {
    /// Every objective, by name.
    pub const ALL: [ObjectiveKind; 4] = [
        ObjectiveKind::MaxHeight,
        ObjectiveKind::MaxTakeoffVelocity,
        ObjectiveKind::MaxV,
        ObjectiveKind::MinPeakForce,
    ];

    /// `max-height`, `max-takeoff-velocity`, `max-v` or `min-peak-force`.
    pub fn name(self) -> &'static str {
        match self {
            ObjectiveKind::MaxHeight => "max-height",
            ObjectiveKind::MaxTakeoffVelocity => "max-takeoff-velocity",
            ObjectiveKind::MaxV => "max-v",
            ObjectiveKind::MinPeakForce => "min-peak-force",
        }
    }

    /// The objective named `text`.
    pub fn parse(text: &str) -> Result<ObjectiveKind, Error> {
        ObjectiveKind::ALL.into_iter().find(|o| o.name() == text).ok_or_else(|| {
            Error::input(
                format!("objective {text:?}"),
                "allowed: \"max-height\", \"max-takeoff-velocity\", \"max-v\", \"min-peak-force\"",
            )
        })
    }
}

/// The CVT's shape a request searches: a straight line (G0, R) or K gear ratios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shape {
    #[default]
    Linear,
    Knots,
}

impl Shape {
    /// `linear` or `knots`.
    pub fn parse(text: &str) -> Result<Shape, Error> {
        match text {
            "linear" => Ok(Shape::Linear),
            "knots" => Ok(Shape::Knots),
            _ => Err(Error::input(format!("profile = {text:?}"), "allowed: \"linear\", \"knots\"")),
        }
    }
}

/// `optimize`: what to optimise for which design, as the command line's flags and the Python
/// package's arguments say it.
#[derive(Debug, Clone)]
pub struct OptimizeRequest {
    /// The design (its G0 and R, or its gear ratios, are what is searched).
    pub design: DesignRequest,
    /// What is optimised.
    pub objective: ObjectiveKind,
    /// `v_liftoff>=V` \[m/s\].
    pub min_v: Option<f64>,
    /// `peak_output_force<=F` \[N\].
    pub max_force: Option<f64>,
    pub equal_stroke: bool,
    pub full_travel: bool,
    pub profile: Shape,
    /// The number of knots K of a shape (2 to [`MAX_KNOTS`]).
    pub knots: i64,
    /// The box of every gear ratio of a shape (default [`GR_BOX`]).
    pub gr: (Option<f64>, Option<f64>),
    pub search: SearchBox,
}

impl Default for OptimizeRequest {
    fn default() -> OptimizeRequest {
        OptimizeRequest {
            design: DesignRequest::default(),
            objective: ObjectiveKind::default(),
            min_v: None,
            max_force: None,
            equal_stroke: false,
            full_travel: false,
            profile: Shape::Linear,
            knots: 5,
            gr: (None, None),
            search: SearchBox::default(),
        }
    }
}

impl OptimizeRequest {
    /// The best-line problem the request describes for the base design `base` (the request's
    /// own design, or a grid's base), every inconsistency named first.
    pub fn problem_at(&self, base: Params) -> Result<Problem, Error> {
        let set = &self.design.set;
        let sea = ParamValue::Transmission(Transmission::Sea);
        if set.iter().any(|a| a.name == ParamName::Transmission && a.value == sea) {
            return Err(Error::input(
                "transmission = sea",
                "optimize searches the CVT's (G0, R); the SEA has none (its v_max is reported \
                 beside the optimum)",
            ));
        }
        let chosen = [ParamName::G0, ParamName::R];
        if let Some(a) = set.iter().find(|a| chosen.contains(&a.name)) {
            return Err(Error::input(
                format!("{} = {}", a.name, a.value),
                format!(
                    "optimize chooses {} itself; bound the search with g0_min, g0_max, r_min, \
                     r_max instead",
                    a.name
                ),
            ));
        }
        let mut base = base;
        base.transmission = Transmission::Cvt;
        // The adaptive integrator (smooth v_max) unless the user chose one.
        if !set.iter().any(|a| a.name == ParamName::Integrator) {
            base.integrator = Integrator::Adaptive;
        }
        if self.full_travel && self.profile == Shape::Linear {
            return Err(Error::input(
                "full_travel",
                "goes with profile = knots (for a line, x_out(stroke) = stroke is equal_stroke)",
            ));
        }
        if self.profile == Shape::Knots && !(2..=MAX_KNOTS as i64).contains(&self.knots) {
            return Err(Error::input(
                format!("knots = {}", self.knots),
                format!("a whole number from 2 to {MAX_KNOTS}"),
            ));
        }
        let objective = match (self.objective, self.min_v) {
            (ObjectiveKind::MaxHeight, None) => Objective::MaxHeight,
            (ObjectiveKind::MaxTakeoffVelocity, None) => Objective::MaxTakeoffVelocity,
            (ObjectiveKind::MaxV, None) => Objective::MaxV,
            (ObjectiveKind::MinPeakForce, Some(v)) => Objective::MinPeakForce { min_v: v },
            (kind, Some(v)) => {
                return Err(Error::input(
                    format!("v_liftoff >= {v} (min_v)"),
                    format!(
                        "goes with objective min-peak-force ({} maximises a velocity)",
                        kind.name()
                    ),
                ));
            }
            (ObjectiveKind::MinPeakForce, None) => {
                return Err(Error::input(
                    "objective = min-peak-force",
                    "needs a take-off velocity to keep, v_liftoff >= V (min_v): without one, \
                     the least force is a CVT that barely lifts off",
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

    /// The best-line problem of the request's own design.
    pub fn problem(&self) -> Result<Problem, Error> {
        self.problem_at(self.design.params()?)
    }

    /// The shape problem around the line problem `line`, where the request asks for knots.
    pub fn shape(&self, line: Problem) -> Option<ShapeProblem> {
        let gr = (self.gr.0.unwrap_or(GR_BOX.0), self.gr.1.unwrap_or(GR_BOX.1));
        let (knots, full_travel) = (self.knots as usize, self.full_travel);
        (self.profile == Shape::Knots).then_some(ShapeProblem { line, knots, gr, full_travel })
    }

    /// Optimises the request's design: the report as a value and as text.
    pub fn run(&self) -> Result<Report, Error> {
        let line = self.problem()?;
        if let Some(shape) = self.shape(line) {
            let o = csea_optimize::optimize_shape(&shape)?;
            return Ok(Report { value: shape_json(&shape, &o), text: shape_text(&shape, &o) });
        }
        let o = csea_optimize::optimize(&line)?;
        Ok(Report { value: line_json(&line, &o), text: line_text(&line, &o) })
    }
}
