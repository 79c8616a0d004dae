//! The best CVT for a motor — the paper's "parameter optimization for the CVT" (Sun & Zhou, TAROS
//! 2024, Sec. V): the (G0, R) of eqs. 2 and 4 that maximise the apex height x_liftoff +
//! v_liftoff²/(2g) (the body's highest point above its crouched rest position, `max-height`, the
//! default) or the largest body velocity v_max (`max-v`), or that
//! minimise the peak output force F_out (eq. 4) subject to v_liftoff ≥ a required value, for one
//! design of the rest of the powertrain, optionally with the structure's limit
//! peak_output_force ≤ F. Pure: no IO.
//!
//! **Search box.** g0 ∈ [0.5, 4] and r from −10 up to 0.999 of the slope at which the gear ratio
//! reaches zero at the end of the stroke, g0²/(2·stroke) (so Gr = sqrt(g0² − 2·r·x_out) > 0 over
//! the stroke); all bounds can be changed. The upper bound of r depends on g0, so the search runs
//! in normalised coordinates (a, b) ∈ [0, 1]²: g0 = g0_lo + a·(g0_hi − g0_lo), r = r_lo + b·(r_hi(g0)
//! − r_lo).
//!
//! **Method.** The landscape has its optima on the box's edges and near the r limit, so a local
//! method alone is not enough: a 9 × 9 scan of the box by Euler strokes in SIMD lanes, then the
//! shared search (the `search` module: a compass search in lanes, then Brent or Nelder–Mead on
//! the coordinates off the box's edges by strokes of the problem's integrator) from the four best scan points and from the paper's CVT (G0 = 2, R = 9.9, when inside
//! the box), on the objective evaluated at the point clamped into the box. With the paper's equal input/output stroke (x_out(x_max) = x_max, i.e.
//! r = 2·(g0 − 1)/stroke) the search is one-dimensional: argmin's bounded Brent on each feasible
//! interval of g0, around the best of a scan (unless that is an end of the interval and the curve
//! rises from it), with the interval's ends compared too (by single
//! polish strokes, at a relative tolerance of 1e-8 and, for `max-height` without a force limit,
//! for the lift-off alone: Euler's error along the curve hides which of its local maxima is
//! highest), the answer judged by a stroke at the design's own.
//!
//! **Objective.** Strokes run with the integrator the base design names; `csea optimize` uses the
//! adaptive one, whose velocities are smooth functions of (G0, R) (Euler's change in steps of dt).
//! The required v_liftoff of `min-peak-force` enters as a penalty: a point short of it costs F_out +
//! 1 N + 10⁴ N·s/m · (v_req − v_liftoff), so every point that meets it is preferred; a force limit
//! makes a point above it cost 1 + (F_out − F)/1 N, above every point that meets it (whose cost is
//! −apex or −v_max ≤ 0). The search aims inside both by a relative 1e-7 (v_req·(1 + 1e-7), F·(1 − 1e-7)),
//! ten times its polish strokes' tolerance, so that the answer meets them by the stroke at the
//! design's own tolerance too. Each result is checked against its constraints (to a relative
//! 1e-9).

use std::sync::atomic::{AtomicU64, Ordering};

use argmin::core::{CostFunction, Error as ArgminError, Executor, State, TerminationReason};
use argmin::solver::brent::BrentOpt;
use csea_dynamics::{Design, LiftOff, ParamError, Params, Transmission, integrate};

use rayon::prelude::*;

pub mod breakeven;
pub mod codesign;
mod search;
mod shape;
pub use search::Work;
pub use shape::{
    GR_BOX, ShapeOptimum, ShapeProblem, line_knots, optimize_shape, optimize_shape_from,
    optimize_shapes_from, with_shape,
};

/// The paper's CVT: G0 = 2, R = 9.9 (docs/model.md).
pub const PAPER_G0: f64 = 2.0;
/// The paper's CVT slope R \[1/m\].
pub const PAPER_R: f64 = 9.9;

/// The paper's design criteria (Sec. IV) applied to a design: G0 = 2, and the slope that keeps the
/// output force at the start's as the spring is compressed, R = 0.99·G0/x_c with x_c = min(x_max,
/// F0/k) the compression the motor reaches, within 0.99 of the gear-ratio limit G0²/(2·x_max).
/// On the paper's robot (x_max = 0.2 m, F0/k = 0.2 m) it is the paper's CVT (2, 9.9); with a
/// 0.15 m stroke, (2, 13.2).
pub fn paper_criteria(base: &Params) -> (f64, f64) {
    let x_c = base.stroke.min(base.stall_force / base.spring_k);
    let r = (PAPER_G0 / x_c).min(PAPER_G0 * PAPER_G0 / (2.0 * base.stroke));
    (PAPER_G0, 0.99 * r)
}

/// Penalty per m/s of missing v_liftoff in `min-peak-force` \[N·s/m\].
const PENALTY: f64 = 1e4;
/// How far inside a required v_liftoff or a force limit the search aims (relative): ten times
/// the polish strokes' relative tolerance ([`search::POLISH_RTOL`]).
const MARGIN: f64 = 10.0 * search::POLISH_RTOL;

/// Where the optimum is looked for.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SearchBox {
    /// Range of G0 \[-\].
    pub g0: (f64, f64),
    /// Smallest R \[1/m\].
    pub r_min: f64,
    /// Largest R \[1/m\], if any besides the gear-ratio limit.
    pub r_max: Option<f64>,
    /// R stays below this fraction of g0²/(2·stroke), where the gear ratio reaches zero.
    pub r_limit_fraction: f64,
}

impl Default for SearchBox {
    fn default() -> Self {
        SearchBox { g0: (0.5, 4.0), r_min: -10.0, r_max: None, r_limit_fraction: 0.999 }
    }
}

impl SearchBox {
    /// The largest R allowed at `g0` for a stroke of `stroke` metres.
    pub fn r_hi(&self, g0: f64, stroke: f64) -> f64 {
        let limit = self.r_limit_fraction * g0 * g0 / (2.0 * stroke);
        self.r_max.map_or(limit, |m| m.min(limit))
    }

    /// Whether (g0, r) is inside the box.
    pub fn contains(&self, g0: f64, r: f64, stroke: f64) -> bool {
        (self.g0.0..=self.g0.1).contains(&g0) && r >= self.r_min && r <= self.r_hi(g0, stroke)
    }
}

/// What is optimised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Objective {
    /// The highest apex, apex_height = x_liftoff + v_liftoff²/(2g): the body's highest point
    /// above its crouched rest position (`max-height`).
    MaxHeight,
    /// The largest take-off velocity v_liftoff (`max-takeoff-velocity`): the rise after the foot
    /// leaves, v_liftoff²/(2g), not counting where it leaves.
    MaxTakeoffVelocity,
    /// The largest body velocity up to lift-off, v_max (the number the paper printed; `max-v`).
    MaxV,
    /// The smallest peak output force, with v_liftoff at least `min_v` \[m/s\].
    MinPeakForce { min_v: f64 },
}

impl Objective {
    /// The name used on the command line and in reports: `max-height`, `max-v` or
    /// `min-peak-force`.
    pub fn name(self) -> &'static str {
        match self {
            Objective::MaxHeight => "max-height",
            Objective::MaxTakeoffVelocity => "max-takeoff-velocity",
            Objective::MaxV => "max-v",
            Objective::MinPeakForce { .. } => "min-peak-force",
        }
    }

    /// Of a jump's measures (v_max, v_liftoff \[m/s\], the apex height \[m\]), the one the
    /// objective judges it by: v_max for `max-v`, v_liftoff for `max-takeoff-velocity`, else the
    /// apex height.
    pub fn pick(self, v_max: f64, v_liftoff: f64, apex_height: f64) -> f64 {
        match self {
            Objective::MaxV => v_max,
            Objective::MaxTakeoffVelocity => v_liftoff,
            _ => apex_height,
        }
    }

    /// [`Objective::pick`] of a stroke.
    pub fn velocity(self, l: &LiftOff) -> f64 {
        self.pick(l.v_max, l.v_liftoff, l.apex_height)
    }

    /// The name of [`Objective::velocity`]: `v_max`, `v_liftoff` or `apex_height`.
    pub fn velocity_name(self) -> &'static str {
        match self {
            Objective::MaxV => "v_max",
            Objective::MaxTakeoffVelocity => "v_liftoff",
            _ => "apex_height",
        }
    }

    /// The unit of [`Objective::velocity`]: `m/s` (a velocity) or `m` (the apex height).
    pub fn velocity_unit(self) -> &'static str {
        match self {
            Objective::MaxV | Objective::MaxTakeoffVelocity => "m/s",
            _ => "m",
        }
    }

    /// [`Objective::pick`] of a found line.
    pub fn velocity_of_line(self, o: &Optimum) -> f64 {
        self.pick(o.v_max, o.v_liftoff, o.apex_height)
    }

    /// The objective's value at a stroke: the apex height, v_max or the peak output force.
    pub fn value(self, l: &LiftOff) -> f64 {
        match self {
            Objective::MaxHeight => l.apex_height,
            Objective::MaxTakeoffVelocity => l.v_liftoff,
            Objective::MaxV => l.v_max,
            Objective::MinPeakForce { .. } => l.peak_output_force,
        }
    }
}

impl Problem {
    /// Whether the problem has a constraint beside its box: a required v_liftoff
    /// (`min-peak-force`) or a force limit.
    fn constrained(&self) -> bool {
        matches!(self.objective, Objective::MinPeakForce { .. }) || self.max_force.is_some()
    }
}

/// A polish stroke of `design`: at the polish's tolerance ([`search::POLISH_RTOL`], at least), and,
/// where the problem's cost needs the lift-off alone (`max-height` without a force limit),
/// without locating the maxima of v_b, v_u and F_out (`simulate_adaptive_lift_off`).
pub(crate) fn polish_stroke(problem: &Problem, design: &Design) -> Option<LiftOff> {
    let p = design.params();
    let lean = matches!(problem.objective, Objective::MaxHeight | Objective::MaxTakeoffVelocity)
        && problem.max_force.is_none();
    match (p.integrator, lean) {
        (csea_dynamics::Integrator::Adaptive, true) => {
            let tol =
                csea_dynamics::Tolerances { rtol: p.rtol.max(search::POLISH_RTOL), atol: p.atol };
            csea_dynamics::simulate_adaptive_lift_off(design, tol).outcome.lift_off
        }
        _ => search::loosen(design).and_then(|d| integrate(&d).outcome.lift_off),
    }
}

/// One optimisation: a base design (its G0 and R are what is searched), the objective, the box
/// and the optional equal-stroke constraint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Problem {
    pub base: Params,
    pub objective: Objective,
    pub search: SearchBox,
    /// Require x_out(x_max) = x_max: r = 2·(g0 − 1)/stroke (the paper's equal input and output
    /// stroke, which gave it G0 = 2, R = 10).
    pub equal_stroke: bool,
    /// The structure's limit: peak_output_force ≤ this \[N\].
    pub max_force: Option<f64>,
}

/// Why an optimisation cannot run or has no answer.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    /// A bound of the search box is not usable.
    #[error("{key} = {value}: {allowed}")]
    Box { key: &'static str, value: String, allowed: String },
    /// No design in the box meets a constraint.
    #[error("the constraint {constraint} cannot be met: {reason}")]
    Infeasible { constraint: String, reason: String },
    /// The base design is invalid.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A tie that cannot be found as asked: why, with the numbers (a break-even).
    #[error("{0}")]
    NoTie(String),
    /// The optimiser itself failed (not expected).
    #[error("the optimiser failed: {0}")]
    Solver(String),
    /// An error an earlier run recorded (a map's checkpoint), as it printed.
    #[error("{0}")]
    Recorded(String),
}

/// Serde for a search's answer or its error, as a map's checkpoint keeps it: the error as the
/// text it prints, read back as [`OptimizeError::Recorded`] (which prints the same).
pub mod recorded {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use crate::OptimizeError;

    pub fn serialize<T: Serialize, S: Serializer>(
        r: &Result<T, OptimizeError>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        r.as_ref().map_err(|e| e.to_string()).serialize(s)
    }

    pub fn deserialize<'de, T: Deserialize<'de>, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Result<T, OptimizeError>, D::Error> {
        Ok(Result::<T, String>::deserialize(d)?.map_err(OptimizeError::Recorded))
    }
}

impl OptimizeError {
    /// Whether the error is in the user's input (exit code 2): everything but a solver failure.
    pub fn is_input(&self) -> bool {
        !matches!(self, OptimizeError::Solver(_) | OptimizeError::Recorded(_))
    }
}

/// A CVT and what it achieves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub g0: f64,
    pub r: f64,
    /// The stroke's outcomes; None: no lift-off within the horizon.
    pub lift: Option<LiftOff>,
}

/// The result of one optimisation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Optimum {
    pub g0: f64,
    pub r: f64,
    /// v_max at the optimum \[m/s\].
    pub v_max: f64,
    /// The take-off velocity at the optimum \[m/s\].
    pub v_liftoff: f64,
    /// The body position at take-off \[m\].
    pub x_liftoff: f64,
    /// The apex height x_liftoff + v_liftoff²/(2g) \[m\].
    pub apex_height: f64,
    /// Peak output force at the optimum \[N\].
    pub peak_output_force: f64,
    /// The objective's value: the apex height for `max-height`, v_max for `max-v`, the peak
    /// output force for `min-peak-force`.
    pub objective: f64,
    /// Iterations of the local method from the winning start.
    pub iterations: u64,
    /// Strokes of the problem's integrator in all (every start, the polish and the local solve).
    pub evaluations: u64,
    /// How the search went: Euler strokes screened in lanes, their batches, polish strokes
    /// (all zero along the equal-stroke curve, which is searched by single strokes alone).
    pub search: Work,
    /// The local method from the winning start stopped on its tolerance, not its iteration cap.
    pub converged: bool,
    /// G0 is at a bound of its range.
    pub g0_at_bound: bool,
    /// R is at its lower bound or its upper bound (the gear-ratio limit or `r_max`).
    pub r_at_bound: bool,
}

/// The gearbox input travel x_in at the end of the stroke, 2·x_max/(G0 + sqrt(G0² − 2·R·x_max))
/// (eq. 4 inverted) \[m\]. Above the actuator's stroke x_max the spring must stretch past the
/// actuator's end stop: the body then finishes its stroke on momentum (the paper's equal input and
/// output stroke makes it exactly x_max).
pub fn input_travel(g0: f64, r: f64, stroke: f64) -> f64 {
    2.0 * stroke / (g0 + (g0 * g0 - 2.0 * r * stroke).sqrt())
}

/// Evaluates CVT designs and counts the strokes.
struct Evaluator<'a> {
    problem: &'a Problem,
    strokes: AtomicU64,
}

impl Evaluator<'_> {
    fn stroke_len(&self) -> f64 {
        self.problem.base.stroke
    }

    fn point(&self, g0: f64, r: f64) -> Point {
        self.strokes.fetch_add(1, Ordering::Relaxed);
        let p = Params { transmission: Transmission::Cvt, g0, r, ..self.problem.base };
        let lift = p.validate().ok().and_then(|d| integrate(&d).outcome.lift_off);
        Point { g0, r, lift }
    }

    /// [`Evaluator::point`] by a polish stroke ([`polish_stroke`]).
    fn polish_point(&self, g0: f64, r: f64) -> Point {
        self.strokes.fetch_add(1, Ordering::Relaxed);
        let p = Params { transmission: Transmission::Cvt, g0, r, ..self.problem.base };
        let lift = p.validate().ok().and_then(|d| polish_stroke(self.problem, &d));
        Point { g0, r, lift }
    }

    /// The cost to minimise at a point.
    fn cost_of(&self, p: &Point) -> f64 {
        cost(self.problem, p)
    }

    /// (g0, r) of normalised coordinates, clamped into the box.
    fn map(&self, a: f64, b: f64) -> (f64, f64) {
        let s = &self.problem.search;
        let (a, b) = (a.clamp(0.0, 1.0), b.clamp(0.0, 1.0));
        let g0 = s.g0.0 + a * (s.g0.1 - s.g0.0);
        let r_hi = s.r_hi(g0, self.stroke_len());
        (g0, s.r_min + b * (r_hi - s.r_min))
    }

    fn unmap(&self, g0: f64, r: f64) -> (f64, f64) {
        let s = &self.problem.search;
        let a = if s.g0.1 > s.g0.0 { (g0 - s.g0.0) / (s.g0.1 - s.g0.0) } else { 0.0 };
        let r_hi = s.r_hi(g0, self.stroke_len());
        let b = if r_hi > s.r_min { (r - s.r_min) / (r_hi - s.r_min) } else { 0.0 };
        (a, b)
    }

    fn equal_stroke_r(&self, g0: f64) -> f64 {
        2.0 * (g0 - 1.0) / self.stroke_len()
    }
}

/// The cost to minimise at a point, for the problem's objective: −apex_height for `max-height`,
/// −v_max for `max-v` (0 without lift-off; 1 + the excess force in N above a force limit); the
/// peak force for `min-peak-force`, with the penalty below the required v_liftoff.
pub(crate) fn cost(problem: &Problem, p: &Point) -> f64 {
    let objective = problem.objective;
    let Some(l) = p.lift else {
        return if let Objective::MinPeakForce { .. } = objective { 1e9 } else { 0.0 };
    };
    let f = l.peak_output_force;
    // The search aims inside each constraint by MARGIN, more than its polish strokes' error, so
    // that the answer meets the constraint by the stroke at the design's own tolerance too.
    match objective {
        Objective::MinPeakForce { min_v } if l.v_liftoff >= min_v * (1.0 + MARGIN) => f,
        // Short of the requirement: worse than any feasible point near it by a step of 1 N,
        // and the more so the further it falls short.
        Objective::MinPeakForce { min_v } => {
            f + 1.0 + PENALTY * (min_v * (1.0 + MARGIN) - l.v_liftoff)
        }
        _ => match problem.max_force {
            Some(limit) if f > limit * (1.0 - MARGIN) => 1.0 + (f - limit * (1.0 - MARGIN)),
            _ => -objective.value(&l),
        },
    }
}

/// The constraints of `problem` that a found point `l` breaks, as an error naming the first
/// (`what` names the design: "CVT" or "shape").
pub(crate) fn check_constraints(
    problem: &Problem,
    l: &LiftOff,
    what: &str,
) -> Result<(), OptimizeError> {
    if let Objective::MinPeakForce { min_v } = problem.objective
        && l.v_liftoff < min_v * (1.0 - 1e-9)
    {
        return Err(OptimizeError::Infeasible {
            constraint: format!("v_liftoff >= {min_v} m/s"),
            reason: format!("the best {what} found keeps v_liftoff at {:.6} m/s", l.v_liftoff),
        });
    }
    if let Some(limit) = problem.max_force
        && l.peak_output_force > limit * (1.0 + 1e-9)
    {
        return Err(OptimizeError::Infeasible {
            constraint: format!("peak_output_force <= {limit} N"),
            reason: format!(
                "the best {what} found needs a peak output force of {:.6} N",
                l.peak_output_force
            ),
        });
    }
    Ok(())
}

/// Brent's view: cost at g0 on the equal-stroke curve (strokes at the polish's tolerance; the
/// answer is judged by a stroke at the design's own).
struct Curve<'a, 'b>(&'a Evaluator<'b>);

impl CostFunction for Curve<'_, '_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, g0: &f64) -> Result<f64, ArgminError> {
        let r = self.0.equal_stroke_r(*g0);
        Ok(self.0.cost_of(&self.0.polish_point(*g0, r)))
    }
}

fn check_box(problem: &Problem) -> Result<(), OptimizeError> {
    let s = &problem.search;
    let bad = |key: &'static str, value: f64, allowed: &str| {
        Err(OptimizeError::Box { key, value: value.to_string(), allowed: allowed.to_string() })
    };
    if !(s.g0.0.is_finite() && s.g0.0 > 0.0) {
        return bad("g0 lower bound", s.g0.0, "a number > 0 (the CVT's ratio at x_in = 0)");
    }
    if !(s.g0.1.is_finite() && s.g0.1 >= s.g0.0) {
        return bad("g0 upper bound", s.g0.1, "a number >= the lower bound");
    }
    if !s.r_min.is_finite() {
        return bad("r lower bound", s.r_min, "a finite number [1/m]");
    }
    if let Some(m) = s.r_max
        && !(m.is_finite() && m >= s.r_min)
    {
        return bad("r upper bound", m, "a number >= the lower bound [1/m]");
    }
    if !(s.r_limit_fraction > 0.0 && s.r_limit_fraction < 1.0) {
        return bad(
            "r limit fraction",
            s.r_limit_fraction,
            "between 0 and 1 (exclusive): r stays below this fraction of g0²/(2·stroke)",
        );
    }
    let stroke = problem.base.stroke;
    if s.r_hi(s.g0.1, stroke) < s.r_min {
        return Err(OptimizeError::Infeasible {
            constraint: "positive gear ratio over the stroke".into(),
            reason: format!(
                "r must stay below {} · g0²/(2·stroke) = {:.6} 1/m even at g0 = {}, which is \
                 below the lower bound r = {}",
                s.r_limit_fraction,
                s.r_hi(s.g0.1, stroke),
                s.g0.1,
                s.r_min
            ),
        });
    }
    if let Objective::MinPeakForce { min_v } = problem.objective
        && !(min_v.is_finite() && min_v >= 0.0)
    {
        return bad("v_liftoff>=", min_v, "a velocity >= 0 [m/s]");
    }
    if let Some(f) = problem.max_force
        && !(f.is_finite() && f > 0.0)
    {
        return bad("peak_output_force<=", f, "a force > 0 [N]");
    }
    Ok(())
}

/// Finds the CVT that optimises `problem.objective` (see the crate docs for the method).
pub fn optimize(problem: &Problem) -> Result<Optimum, OptimizeError> {
    optimize_many(std::slice::from_ref(problem)).pop().expect("one problem")
}

/// [`optimize`] of each problem (e.g. the motors of a map), their searches over the plane in
/// lockstep: the scans of all in one batch of SIMD lanes and their screens one batch per
/// iteration for all, where one search alone leaves most of the lanes idle; then each polish,
/// in parallel. Every answer is the one [`optimize`] gives for its problem alone, bit for bit.
pub fn optimize_many(problems: &[Problem]) -> Vec<Result<Optimum, OptimizeError>> {
    let evs: Vec<Evaluator> =
        problems.iter().map(|problem| Evaluator { problem, strokes: AtomicU64::new(0) }).collect();
    let mut out: Vec<Option<Result<Optimum, OptimizeError>>> =
        evs.iter().map(|ev| check_problem(ev.problem).err().map(Err)).collect();
    // One-dimensional along the equal-stroke curve: by single strokes alone, one by one.
    for (o, ev) in out.iter_mut().zip(&evs) {
        if o.is_none() && ev.problem.equal_stroke {
            *o = Some(along_curve(ev).and_then(|(p, i, c)| finish(ev, p, i, c, Work::default())));
        }
    }
    let planar: Vec<usize> = (0..evs.len()).filter(|&i| out[i].is_none()).collect();
    let evs_planar: Vec<&Evaluator> = planar.iter().map(|&i| &evs[i]).collect();
    for (&i, found) in planar.iter().zip(over_plane(&evs_planar)) {
        let ev = &evs[i];
        out[i] = Some(found.and_then(|(best, iterations, converged, work)| {
            finish(ev, best, iterations, converged, work)
        }));
    }
    out.into_iter().map(|o| o.expect("every problem answered")).collect()
}

/// The box, the limits and the base design (valid apart from its CVT, checked with a CVT inside
/// the box) of a problem.
fn check_problem(problem: &Problem) -> Result<(), OptimizeError> {
    check_box(problem)?;
    let probe = Params {
        transmission: Transmission::Cvt,
        g0: problem.search.g0.1,
        r: problem.search.r_min,
        ..problem.base
    };
    probe.validate()?;
    Ok(())
}

fn finish(
    ev: &Evaluator,
    best: Point,
    iterations: u64,
    converged: bool,
    work: Work,
) -> Result<Optimum, OptimizeError> {
    let problem = ev.problem;
    let Some(l) = best.lift else {
        return Err(OptimizeError::Infeasible {
            constraint: "lift-off within the horizon".into(),
            reason: format!(
                "no CVT tried in the box lifts off within {} s ({} strokes)",
                problem.base.horizon,
                ev.strokes.load(Ordering::Relaxed)
            ),
        });
    };
    check_constraints(problem, &l, &format!("CVT (G0 = {:.6}, R = {:.6})", best.g0, best.r))?;
    let s = &problem.search;
    let near = |x: f64, y: f64| (x - y).abs() <= 1e-6 * (1.0 + y.abs());
    let r_hi = s.r_hi(best.g0, problem.base.stroke);
    Ok(Optimum {
        g0: best.g0,
        r: best.r,
        v_max: l.v_max,
        v_liftoff: l.v_liftoff,
        x_liftoff: l.x_liftoff,
        apex_height: l.apex_height,
        peak_output_force: l.peak_output_force,
        objective: problem.objective.value(&l),
        iterations,
        evaluations: ev.strokes.load(Ordering::Relaxed) + work.strokes,
        search: work,
        converged,
        g0_at_bound: near(best.g0, s.g0.0) || near(best.g0, s.g0.1),
        r_at_bound: near(best.r, s.r_min) || near(best.r, r_hi),
    })
}

/// Points per side of the scan in lanes that picks the starts of the search over the plane.
const SCAN: usize = 9;
/// Best scan points the search starts from (besides the paper's CVT).
const SCAN_STARTS: usize = 4;

/// Distinct screened points polished.
const POLISHED: usize = 2;

/// The plane (a, b) as the shared search sees it.
impl search::Space for Evaluator<'_> {
    fn design(&self, t: &[f64]) -> Option<Design> {
        let (g0, r) = self.map(t[0], t[1]);
        Params { transmission: Transmission::Cvt, g0, r, ..self.problem.base }.validate().ok()
    }
    fn cost(&self, lift: Option<&LiftOff>) -> f64 {
        cost(self.problem, &Point { g0: f64::NAN, r: f64::NAN, lift: lift.copied() })
    }
    fn polish_stroke(&self, design: &Design) -> Option<LiftOff> {
        polish_stroke(self.problem, design)
    }
    fn constrained(&self) -> bool {
        self.problem.constrained()
    }
}

/// The searches over the plane of several problems, in lockstep: (point, iterations, converged,
/// work) of each.
fn over_plane(evs: &[&Evaluator]) -> Vec<Result<(Point, u64, bool, Work), OptimizeError>> {
    // The scans, in lanes: each one's best points start its search.
    let grid: Vec<Vec<f64>> = (0..SCAN * SCAN)
        .map(|k| vec![(k / SCAN) as f64 / (SCAN - 1) as f64, (k % SCAN) as f64 / (SCAN - 1) as f64])
        .collect();
    let mut works = vec![Work::default(); evs.len()];
    let asks: Vec<(&Evaluator, &[Vec<f64>])> = evs.iter().map(|&ev| (ev, &grid[..])).collect();
    let scans = search::lanes_many(&asks, &mut works);
    let step = 1.0 / (SCAN - 1) as f64;
    let searches: Vec<search::Search<Evaluator>> = (evs.iter().zip(scans))
        .map(|(&ev, costs)| {
            let mut order: Vec<usize> = (0..grid.len()).collect();
            order.sort_by(|&x, &y| costs[x].total_cmp(&costs[y]));
            let mut starts: Vec<Vec<f64>> =
                order.iter().take(SCAN_STARTS).map(|&k| grid[k].clone()).collect();
            // The paper's criteria's CVT starts the screen, and is screened from a small step too, its
            // screened end polished: where two maxima lie along the gear-ratio limit within
            // Euler's error of each other, the screen cannot tell which is higher, and every
            // start may climb to the one Euler ranks first.
            let mut also = Vec::new();
            let (g0, r) = paper_criteria(&ev.problem.base);
            if ev.problem.search.contains(g0, r, ev.stroke_len()) {
                let (a, b) = ev.unmap(g0, r);
                starts.push(vec![a, b]);
                also.push(vec![a, b]);
            }
            search::Search {
                space: ev,
                starts,
                also,
                screen_step: step,
                keep: POLISHED,
                tol: 1e-11,
            }
        })
        .collect();
    (search::minimize_many(&searches).into_iter().zip(works).zip(evs))
        .map(|((found, mut work), ev)| {
            let found = found?;
            work.add(&found.work);
            let (g0, r) = ev.map(found.t[0], found.t[1]);
            Ok((Point { g0, r, lift: found.lift }, found.work.iterations, found.converged, work))
        })
        .collect()
}

/// Brent's tolerance in g0 along the equal-stroke curve: the objective's error from it is of the
/// order of its curvature times the tolerance squared (about 1e-10 m/s), below the polish
/// strokes' own error (rtol 1e-8), which a tighter tolerance would only chase. On the 625 motors
/// of `sweeps/fig5_optimize.toml` it finds every optimum of 1e-8 to within 1.3e-9 m/s.
const BRENT_TOL: f64 = 1e-5;

/// How far inward from an interval's end (as a share of the interval) the equal-stroke search
/// probes whether the curve rises from that end.
const END_PROBE: f64 = 1e-3;

/// The feasible intervals of g0 on the equal-stroke curve: r = 2(g0 − 1)/stroke within
/// [r_min, r_hi(g0)], found on a fine sample of g0 and refined by bisection.
fn curve_intervals(ev: &Evaluator) -> Vec<(f64, f64)> {
    let s = &ev.problem.search;
    let stroke = ev.stroke_len();
    let ok = |g0: f64| s.contains(g0, ev.equal_stroke_r(g0), stroke);
    let n = 2000;
    let at = |i: usize| s.g0.0 + (s.g0.1 - s.g0.0) * i as f64 / n as f64;
    let refine = |mut inside: f64, mut outside: f64| {
        for _ in 0..60 {
            let mid = 0.5 * (inside + outside);
            if ok(mid) { inside = mid } else { outside = mid }
        }
        inside
    };
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    for i in 0..=n {
        let g = at(i);
        match (ok(g), start) {
            (true, None) => start = Some(if i == 0 { g } else { refine(g, at(i - 1)) }),
            (false, Some(a)) => {
                out.push((a, refine(at(i - 1), g)));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(a) = start {
        out.push((a, s.g0.1));
    }
    out
}

fn along_curve(ev: &Evaluator) -> Result<(Point, u64, bool), OptimizeError> {
    let intervals = curve_intervals(ev);
    if intervals.is_empty() {
        let s = &ev.problem.search;
        return Err(OptimizeError::Infeasible {
            constraint: "equal input and output stroke (r = 2·(g0 − 1)/stroke)".into(),
            reason: format!(
                "for no g0 in [{}, {}] is that r inside [{}, {} · g0²/(2·stroke)]",
                s.g0.0, s.g0.1, s.r_min, s.r_limit_fraction
            ),
        });
    }
    let mut best: Option<(f64, f64, u64, bool)> = None;
    let mut consider = |cost: f64, g0: f64, iters: u64, conv: bool| {
        if best.is_none_or(|b| cost < b.0) {
            best = Some((cost, g0, iters, conv));
        }
    };
    for (lo, hi) in intervals {
        let m = 9;
        let gs: Vec<f64> = (0..m).map(|i| lo + (hi - lo) * i as f64 / (m - 1) as f64).collect();
        let costs: Vec<f64> = gs.iter().map(|&g| Curve(ev).cost(&g).unwrap_or(f64::MAX)).collect();
        let k = (0..m).min_by(|&x, &y| costs[x].total_cmp(&costs[y])).expect("points");
        consider(costs[0], gs[0], 0, true);
        consider(costs[m - 1], gs[m - 1], 0, true);
        // The best scan point an end, and the curve rising from it inward: that end is the
        // interval's optimum, so Brent (on the segment next to it) has nothing to find.
        let inward = match k {
            0 => Some(lo + END_PROBE * (hi - lo)),
            _ if k == m - 1 => Some(hi - END_PROBE * (hi - lo)),
            _ => None,
        };
        let end_wins = inward.is_some_and(|g| Curve(ev).cost(&g).unwrap_or(f64::MAX) > costs[k]);
        if hi > lo && !end_wins {
            let (a, b) = (gs[k.saturating_sub(1)], gs[(k + 1).min(m - 1)]);
            let solver = BrentOpt::new(a, b).set_tolerance(BRENT_TOL, BRENT_TOL);
            let res = Executor::new(Curve(ev), solver)
                .configure(|s| s.max_iters(200))
                .run()
                .map_err(|e| OptimizeError::Solver(e.to_string()))?;
            let state = res.state();
            let g = *state.get_best_param().unwrap_or(&gs[k]);
            let conv =
                matches!(state.get_termination_reason(), Some(TerminationReason::SolverConverged));
            consider(state.get_best_cost(), g, state.get_iter(), conv);
        }
    }
    let (_, g0, iters, conv) = best.expect("an interval");
    Ok((ev.point(g0, ev.equal_stroke_r(g0)), iters, conv))
}

/// One point of the Pareto front of jump velocity v_liftoff against peak output force.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ParetoPoint {
    /// The v_liftoff required \[m/s\].
    pub min_v: f64,
    /// The least-force CVT meeting it.
    pub optimum: Optimum,
}

/// The Pareto front of (v_liftoff ↑, peak output force ↓) over the box: least-force CVTs for `n ≥
/// 2` required velocities from the v_liftoff of the unconstrained least-force CVT up to the largest,
/// at v_lo + (v_hi − v_lo)·(1 − (1 − i/(n − 1))³), denser where the front is steep (that last point is the fastest CVT itself), computed in parallel. A target the
/// least-force search cannot meet (just below the fastest CVT, within the optimiser's accuracy) and
/// dominated points (force not below that of a faster point) are left out.
///
/// `extra` adds required velocities of interest (e.g. the v_liftoff of a reference design, so that the
/// front has a point at exactly that velocity; a spaced target within 0.1 % of the range of one is
/// replaced by it); those outside the front's range are ignored.
pub fn pareto(
    problem: &Problem,
    n: usize,
    extra: &[f64],
) -> Result<Vec<ParetoPoint>, OptimizeError> {
    let n = n.max(2);
    let fastest = optimize(&Problem { objective: Objective::MaxHeight, ..*problem })?;
    let lightest =
        optimize(&Problem { objective: Objective::MinPeakForce { min_v: 0.0 }, ..*problem })?;
    let (lo, hi) = (lightest.v_liftoff.min(fastest.v_liftoff), fastest.v_liftoff);
    // Denser towards the fastest CVT, where the least force rises steeply with v_liftoff.
    let extra: Vec<f64> = extra.iter().copied().filter(|v| (lo..hi).contains(v)).collect();
    let near_extra = |v: f64| extra.iter().any(|e| (e - v).abs() < 1e-3 * (hi - lo));
    let targets: Vec<f64> = (0..n - 1)
        .map(|i| lo + (hi - lo) * (1.0 - (1.0 - i as f64 / (n - 1) as f64).powi(3)))
        .filter(|&v| !near_extra(v))
        .chain(extra.iter().copied())
        .collect();
    let found: Vec<Result<ParetoPoint, OptimizeError>> = targets
        .par_iter()
        .map(|&v| {
            optimize(&Problem { objective: Objective::MinPeakForce { min_v: v }, ..*problem })
                .map(|optimum| ParetoPoint { min_v: v, optimum })
        })
        .collect();
    let mut points = vec![ParetoPoint { min_v: hi, optimum: fastest }];
    for f in found {
        match f {
            Ok(p) => points.push(p),
            Err(OptimizeError::Infeasible { .. }) => {}
            Err(e) => return Err(e),
        }
    }
    points.sort_by(|a, b| a.optimum.v_liftoff.total_cmp(&b.optimum.v_liftoff));
    // Keep the non-dominated points: walking down from the fastest, force must fall.
    let mut front: Vec<ParetoPoint> = Vec::new();
    for p in points.into_iter().rev() {
        if front.last().is_none_or(|q| p.optimum.peak_output_force < q.optimum.peak_output_force) {
            front.push(p);
        }
    }
    front.reverse();
    Ok(front)
}
