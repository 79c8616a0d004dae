//! The best CVT *shape* for a motor: the K gear ratios of a piecewise-linear profile
//! (`profile = "knots"`, docs/profiles.md) that maximise the take-off velocity v_liftoff (or
//! v_max), or minimise the peak output force under v_liftoff ≥ V, optionally under a force limit,
//! each ratio in a box (default [0.05, 6]) and the profile valid (its gear ratio
//! positive until the output reaches the stroke; an invalid profile costs as a stroke that does not
//! lift off).
//!
//! **Method.** First the best straight line ([`crate::optimize`] on the same problem). Then the
//! shared search (the crate's `search` module) in the K normalised coordinates t ∈ [0, 1]^K (gr_j =
//! lo + t_j·(hi − lo), clamped into the box): a compass search in SIMD lanes of the Euler kernel
//! from the best line's K knots and the paper's line's (clamped into the box), then polished and
//! converged by strokes of the problem's integrator. The answer is the better of that search and
//! of the best line itself written as K knots (evaluated as such, even where a knot of it lies
//! outside the box), so it is never worse than the best line; every reported number is a stroke
//! of the reported shape.

use csea_dynamics::{
    Design, GEAR_RATIOS, Knots, LiftOff, MAX_KNOTS, ParamValue, Params, Profile, Transmission,
    integrate,
};

use crate::search::{self, Space, Work};
use crate::{Objective, OptimizeError, Optimum, Point, Problem};

/// The screen's first compass step in the normalised gear ratios.
const SCREEN_STEP: f64 = 0.25;

/// One shape optimisation: the problem of the straight line (its base design, objective and box),
/// the number of knots and the box of every gear ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeProblem {
    pub line: Problem,
    /// K, 2 ≤ K ≤ 8.
    pub knots: usize,
    /// Range of every gear ratio gr_j \[-\].
    pub gr: (f64, f64),
    /// Require the output to reach the stroke within the input's travel, x_out(x_in = stroke) ≥
    /// stroke (so at lift-off the spring is not stretched past the actuator's end stop); a shape
    /// that does not counts as infeasible. The paper's equal-stroke line is its boundary, and the
    /// best equal-stroke line is then one more start and candidate.
    pub full_travel: bool,
}

/// The default range of every gear ratio of a shape.
pub const GR_BOX: (f64, f64) = (0.05, 6.0);

/// The result of a shape optimisation.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShapeOptimum {
    /// The K gear ratios gr_0 … gr_{K−1}.
    pub gr: Vec<f64>,
    /// v_max of a stroke of this shape \[m/s\].
    pub v_max: f64,
    /// Its take-off velocity \[m/s\].
    pub v_liftoff: f64,
    /// The body position at take-off \[m\].
    pub x_liftoff: f64,
    /// The apex height x_liftoff + v_liftoff²/(2g) \[m\].
    pub apex_height: f64,
    /// Its peak output force \[N\].
    pub peak_output_force: f64,
    /// The objective's value (the apex height for `max-height`, v_max for `max-v`, the peak
    /// force for `min-peak-force`).
    pub objective: f64,
    /// Iterations of the search (compass steps of the polish, Brent's or Nelder–Mead's).
    pub iterations: u64,
    /// Strokes of the problem's integrator for the shape (the line's search not included).
    pub evaluations: u64,
    /// How the search went: Euler strokes screened in lanes, their batches, polish strokes.
    pub search: Work,
    /// The search's last local solve stopped on its tolerance (true if the best line won).
    pub converged: bool,
    /// The best straight line for the same objective, found first (None if no line meets the
    /// objective's constraint: the search then starts from the fastest line).
    pub line: Option<Optimum>,
    /// A line itself (the best line, or with `full_travel` the best equal-stroke line), as K knots,
    /// is the answer: no shape in the box did better.
    pub line_won: bool,
    /// Which gear ratios sit at a bound of the box.
    pub at_bound: Vec<bool>,
}

/// The design `base` with the shape `gr` (a CVT with a `knots` profile).
pub fn with_shape(base: &Params, gr: &[f64]) -> Params {
    let mut p = Params { transmission: Transmission::Cvt, profile: Profile::Knots, ..*base };
    p.g0 = Params::default().g0;
    p.r = Params::default().r;
    p.knots = gr.len() as f64;
    for (j, name) in GEAR_RATIOS.into_iter().enumerate() {
        let x = gr.get(j).copied().unwrap_or(f64::NAN);
        p.set(name, ParamValue::Number(x)).expect("a number");
    }
    p
}

/// The K knots of the line Gr = g0 − r·x_in, at x_j = j·stroke/(K − 1).
pub fn line_knots(g0: f64, r: f64, stroke: f64, k: usize) -> Vec<f64> {
    (0..k).map(|j| g0 - r * stroke * j as f64 / (k - 1) as f64).collect()
}

struct Shapes<'a> {
    problem: &'a ShapeProblem,
}

impl Shapes<'_> {
    /// Whether `gr` meets the travel rule (always, without `full_travel`).
    fn travels(&self, gr: &[f64]) -> bool {
        let stroke = self.problem.line.base.stroke;
        !self.problem.full_travel
            || Knots::new(gr, stroke).at_input(stroke).1 >= stroke * (1.0 - 1e-12)
    }

    /// The design of shape `gr` (None where it breaks the travel rule or is invalid).
    fn design_of(&self, gr: &[f64]) -> Option<Design> {
        Some(with_shape(&self.problem.line.base, gr))
            .filter(|_| self.travels(gr))
            .and_then(|p| p.validate().ok())
    }

    /// A stroke of shape `gr` by the problem's integrator (no lift-off where it is invalid).
    fn point(&self, gr: &[f64]) -> Point {
        let lift = self.design_of(gr).and_then(|d| integrate(&d).outcome.lift_off);
        Point { g0: gr[0], r: f64::NAN, lift }
    }

    fn gr(&self, t: &[f64]) -> Vec<f64> {
        let (lo, hi) = self.problem.gr;
        t.iter().map(|&x| lo + x.clamp(0.0, 1.0) * (hi - lo)).collect()
    }

    fn t(&self, gr: &[f64]) -> Vec<f64> {
        let (lo, hi) = self.problem.gr;
        gr.iter().map(|&g| ((g - lo) / (hi - lo)).clamp(0.0, 1.0)).collect()
    }
}

impl Space for Shapes<'_> {
    fn design(&self, t: &[f64]) -> Option<Design> {
        self.design_of(&self.gr(t))
    }
    fn cost(&self, lift: Option<&LiftOff>) -> f64 {
        crate::cost(&self.problem.line, &Point { g0: f64::NAN, r: f64::NAN, lift: lift.copied() })
    }
    fn polish_stroke(&self, design: &Design) -> Option<LiftOff> {
        crate::polish_stroke(&self.problem.line, design)
    }
    fn constrained(&self) -> bool {
        self.problem.full_travel || self.problem.line.constrained()
    }
}

fn check(problem: &ShapeProblem) -> Result<(), OptimizeError> {
    let bad = |key: &'static str, value: f64, allowed: String| {
        Err(OptimizeError::Box { key, value: value.to_string(), allowed })
    };
    if !(2..=MAX_KNOTS).contains(&problem.knots) {
        return bad("knots", problem.knots as f64, format!("an integer from 2 to {MAX_KNOTS}"));
    }
    let (lo, hi) = problem.gr;
    if !(lo.is_finite() && lo > 0.0) {
        return bad("gr lower bound", lo, "a number > 0 (a gear ratio)".into());
    }
    if !(hi.is_finite() && hi > lo) {
        return bad("gr upper bound", hi, "a number above the lower bound".into());
    }
    if problem.line.equal_stroke {
        return Err(OptimizeError::Infeasible {
            constraint: "equal input and output stroke".into(),
            reason: "it is a rule of the linear profile (r = 2·(g0 − 1)/stroke); a shape has none"
                .into(),
        });
    }
    Ok(())
}

/// Finds the shape of K knots that optimises the problem's objective (see the module docs).
pub fn optimize_shape(problem: &ShapeProblem) -> Result<ShapeOptimum, OptimizeError> {
    optimize_shape_from(problem, None)
}

/// [`optimize_shape`] with the best line of `problem.line` already known (`csea optimize`'s
/// answer for that problem, e.g. from a map of best lines), so it is not searched again.
pub fn optimize_shape_from(
    problem: &ShapeProblem,
    known_line: Option<Optimum>,
) -> Result<ShapeOptimum, OptimizeError> {
    let mut out = optimize_shapes_from(std::slice::from_ref(problem), &[known_line]);
    out.pop().expect("one problem")
}

/// [`optimize_shape_from`] of each problem (e.g. the motors of a map), with its best line where
/// `known` gives it: the best lines still to find by [`crate::optimize_many`], then the screens of
/// all shapes in lockstep (one batch of SIMD lanes per iteration for all), then each polish, in
/// parallel. Every answer is the one [`optimize_shape_from`] gives for its problem alone.
pub fn optimize_shapes_from(
    problems: &[ShapeProblem],
    known: &[Option<Optimum>],
) -> Vec<Result<ShapeOptimum, OptimizeError>> {
    let checked: Vec<Result<(), OptimizeError>> = problems.iter().map(check).collect();
    // The best lines not known yet, in lockstep.
    let asked: Vec<usize> = (0..problems.len())
        .filter(|&i| checked[i].is_ok() && known.get(i).copied().flatten().is_none())
        .collect();
    let lines = crate::optimize_many(&asked.iter().map(|&i| problems[i].line).collect::<Vec<_>>());
    let mut line_of: Vec<Option<Result<Optimum, OptimizeError>>> =
        (0..problems.len()).map(|i| known.get(i).copied().flatten().map(Ok)).collect();
    for (&i, l) in asked.iter().zip(lines) {
        line_of[i] = Some(l);
    }
    let starts: Vec<Result<Start, OptimizeError>> = (problems.iter().zip(checked).zip(line_of))
        .map(|((problem, ok), line)| {
            ok?;
            start(problem, line.expect("a line for every problem that passed its check"))
        })
        .collect();
    let shapes: Vec<Shapes> = problems.iter().map(|problem| Shapes { problem }).collect();
    let ready: Vec<usize> = (0..problems.len()).filter(|&i| starts[i].is_ok()).collect();
    let searches: Vec<search::Search<Shapes>> = (ready.iter())
        .map(|&i| {
            let s = starts[i].as_ref().expect("ready");
            let starts = s.starts.iter().map(|g| shapes[i].t(g)).collect();
            search::Search {
                space: &shapes[i],
                starts,
                also: Vec::new(),
                screen_step: SCREEN_STEP,
                keep: 1,
                tol: 1e-10,
            }
        })
        .collect();
    let mut found: Vec<Option<Result<search::Found, OptimizeError>>> =
        (0..problems.len()).map(|_| None).collect();
    for (&i, f) in ready.iter().zip(search::minimize_many(&searches)) {
        found[i] = Some(f);
    }
    (starts.into_iter().zip(found).zip(&shapes))
        .map(|((start, found), shapes)| finish(shapes, start?, found.expect("searched")?))
        .collect()
}

/// Where one shape search starts: the best line (None if no line meets the constraints), its
/// knots, and the knots of every start of the screen (the best line's, the paper's line's and,
/// with full travel, the best equal-stroke line's).
struct Start {
    line: Option<Optimum>,
    best_line: Vec<f64>,
    equal: Option<Vec<f64>>,
    starts: Vec<Vec<f64>>,
}

fn start(
    problem: &ShapeProblem,
    line: Result<Optimum, OptimizeError>,
) -> Result<Start, OptimizeError> {
    let line = match line {
        Ok(o) => Some(o),
        Err(OptimizeError::Infeasible { .. }) => None,
        Err(e) => return Err(e),
    };
    let start = match &line {
        Some(o) => *o,
        None => crate::optimize(&Problem {
            objective: Objective::MaxHeight,
            max_force: None,
            ..problem.line
        })?,
    };
    let k = problem.knots;
    let stroke = problem.line.base.stroke;
    let best_line = line_knots(start.g0, start.r, stroke, k);
    let (g0, r) = crate::paper_criteria(&problem.line.base);
    let mut starts = vec![best_line.clone(), line_knots(g0, r, stroke, k)];
    // With full travel, the best equal-stroke line (x_out(stroke) = stroke) starts too.
    let equal = match problem.full_travel {
        true => crate::optimize(&Problem { equal_stroke: true, ..problem.line })
            .ok()
            .map(|o| line_knots(o.g0, o.r, stroke, k)),
        false => None,
    };
    starts.extend(equal.clone());
    Ok(Start { line, best_line, equal, starts })
}

/// A line's knots `gr` as a candidate answer: (cost, knots, converged, line won, lift-off).
fn candidate(
    shapes: &Shapes,
    gr: Vec<f64>,
    (converged, won): (bool, bool),
) -> (f64, Vec<f64>, bool, bool, Option<LiftOff>) {
    let p = shapes.point(&gr);
    (crate::cost(&shapes.problem.line, &p), gr, converged, won, p.lift)
}

/// The answer of one shape search: the better of its search and of the best line itself (and the
/// best equal-stroke line) as K knots, its constraints checked.
fn finish(
    shapes: &Shapes,
    start: Start,
    found: search::Found,
) -> Result<ShapeOptimum, OptimizeError> {
    let problem = shapes.problem;
    let Start { line, best_line, equal, .. } = start;
    // The best line itself (and the best equal-stroke line), as K knots, are candidates too:
    // (cost, knots, converged, line won, lift-off).
    let line_won = line.is_some();
    let mut best = candidate(shapes, best_line, (true, line_won));
    let mut strokes = 1;
    if let Some(e) = equal {
        let c = candidate(shapes, e, (true, true));
        strokes += 1;
        if c.0 < best.0 {
            best = c;
        }
    }
    if found.cost < best.0 {
        best = (found.cost, shapes.gr(&found.t), found.converged, false, found.lift);
    }
    let (_, gr, converged, line_won, lift) = best;
    let Some(l) = lift else {
        return Err(OptimizeError::Infeasible {
            constraint: "lift-off within the horizon".into(),
            reason: "no shape tried lifts off".into(),
        });
    };
    crate::check_constraints(&problem.line, &l, "shape")?;
    let (lo, hi) = problem.gr;
    let near = |x: f64, y: f64| (x - y).abs() <= 1e-6 * (1.0 + y.abs());
    let at_bound = gr.iter().map(|&g| near(g, lo) || near(g, hi)).collect();
    Ok(ShapeOptimum {
        gr,
        v_max: l.v_max,
        v_liftoff: l.v_liftoff,
        x_liftoff: l.x_liftoff,
        apex_height: l.apex_height,
        peak_output_force: l.peak_output_force,
        objective: problem.line.objective.value(&l),
        iterations: found.work.iterations,
        evaluations: found.work.strokes + strokes,
        search: found.work,
        converged,
        line,
        line_won,
        at_bound,
    })
}
