//! The search both optimisers share, over a box [0, 1]^n of normalised coordinates (a point
//! outside it is clamped into it): candidates screened in SIMD lanes by the batched Euler kernel,
//! then polished by strokes of the problem's own integrator (the adaptive one for `csea optimize`).
//!
//! 1. **Screen (lanes).** A compass search from every start at once: each iteration polls every
//!    start's 2n neighbours t ± s·e_i (those the box does not clamp back onto the point itself),
//!    all in one batch of [`csea_dynamics::simulate_batch`]; a start moves to its best poll if that
//!    is better and doubles its step s, else halves it, from `screen_step` down to [`SCREEN_MIN`].
//!    The searches of a map's motors screen in lockstep ([`minimize_many`]): one batch per
//!    iteration holds the polls of all, so the lanes are full where one search's few polls would
//!    leave most of them idle; each lane is its scalar stroke bit for bit, so every search goes
//!    as it would alone.
//!    A point the caller names (`Search::also`) is screened from a small first step,
//!    [`LOCAL_STEP`], so that it climbs to the Euler maximum nearest it rather than the highest.
//! 2. **Polish (the problem's integrator).** From each of the best few distinct screened points,
//!    and from the screened ends of the caller's points (in parallel), the coordinates inside the
//!    box are solved for with the others held at their bounds: one by argmin's Brent (to
//!    [`BRENT_TOL`] in the coordinate) on an interval found by walking downhill from the point,
//!    the step doubling from [`SCREEN_MIN`] until the cost rises (so an optimum that Euler's
//!    error put a few screen steps away is still bracketed); more by argmin's Nelder–Mead (to
//!    `tol` in the spread of the simplex's costs). Then every coordinate is polled at
//!    ±[`POLISH_MIN`], which also moves a coordinate off a bound; if one improves, the solve runs
//!    again from there (at most [`ROUNDS`] times). For a constrained problem
//!    (`Space::constrained`) each round first runs a compass search by the same strokes, from
//!    half the screen's last step (then from [`POLISH_MIN`]) down to [`POLISH_MIN`], which can
//!    follow the constraint's boundary. These
//!    strokes run the adaptive integrator at a
//!    relative tolerance of [`POLISH_RTOL`] and, where the cost is the lift-off alone, without
//!    locating the maxima of v_b, v_u and F_out (`Space::polish_stroke`).
//! 3. **Judge.** Each polished point is judged by one stroke at the design's own tolerance; the
//!    best is the answer. Where that stroke's cost differs from the polish's at the same point by
//!    more than 1e-6 (relative), the looser strokes misled the polish (near a grazing event, e.g.
//!    the hard stop just at lift-off, an rtol of 1e-8 can locate the events apart from where a
//!    tighter one does, and move the cost by millimetres): step 2 runs again from there by
//!    strokes at the design's own tolerance.
//!
//! The cost the answer is judged by is a stroke of the problem's integrator at the design's own
//! tolerance; the kernel and the looser strokes only choose where to look. The screen's Euler
//! strokes at the design's dt are off the adaptive values by up to about 1e-2 m/s for the
//! stiffest shapes, which moves their optimum by up to a few screen steps: the bracket's walk
//! follows it.

use argmin::core::{CostFunction, Error as ArgminError, Executor, State, TerminationReason};
use argmin::solver::brent::BrentOpt;
use argmin::solver::neldermead::NelderMead;
use csea_dynamics::{Design, LiftOff, Params, integrate, simulate_batch};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::OptimizeError;

/// The screen's smallest compass step (in normalised coordinates).
pub const SCREEN_MIN: f64 = 1.0 / 32.0;
/// The adaptive integrator's relative tolerance in the polish and the local solve (at least; a
/// design asking for a looser one keeps it): every reported number uses the design's own.
pub const POLISH_RTOL: f64 = 1e-8;
/// The compass step of the screen from a point of `Search::also`: the smallest, so that it
/// climbs to the Euler maximum nearest the point (not the highest).
const LOCAL_STEP: f64 = 1.0 / 32.0;
/// The largest step of a constrained problem's compass polish.
const MAX_STEP: f64 = 0.25;
/// The polish's smallest compass step.
pub const POLISH_MIN: f64 = 1.0 / 1024.0;
/// Brent's tolerance in a normalised coordinate: the cost's error from it is of the order of its
/// curvature times the tolerance squared (about 1e-16 m/s), far below every printed digit.
const BRENT_TOL: f64 = 1e-8;
/// Most rounds of polish and convergence.
pub const ROUNDS: usize = 3;
/// Most compass iterations of one phase (a cap that no smooth problem reaches).
const MAX_COMPASS: usize = 200;

/// A problem in normalised coordinates: the design at a point (None: infeasible, costs as no
/// lift-off) and the cost of a stroke's outcomes (None: no lift-off).
pub(crate) trait Space: Sync {
    fn design(&self, t: &[f64]) -> Option<Design>;
    fn cost(&self, lift: Option<&LiftOff>) -> f64;
    /// A stroke of `design` at the polish's tolerance (its lift-off, if it lifts off).
    fn polish_stroke(&self, design: &Design) -> Option<LiftOff>;
    /// Whether the problem has a constraint beside its box (a required velocity, a force limit,
    /// full travel): its cost jumps at the constraint's boundary, along which the optimum lies,
    /// so the polish first runs a compass search that can follow it.
    fn constrained(&self) -> bool;
}

/// How the answer was found: the strokes and batches it took.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Work {
    /// Euler strokes screened in SIMD lanes.
    pub lane_strokes: u64,
    /// Batches those ran in.
    pub batches: u64,
    /// Strokes of the problem's integrator (polish and convergence).
    pub strokes: u64,
    /// Iterations: compass steps of the polish, and Brent's or Nelder–Mead's.
    pub iterations: u64,
    /// Rounds of polish and convergence.
    pub rounds: u64,
}

impl Work {
    /// Adds the work of another search.
    pub fn add(&mut self, other: &Work) {
        self.lane_strokes += other.lane_strokes;
        self.batches += other.batches;
        self.strokes += other.strokes;
        self.iterations += other.iterations;
        self.rounds += other.rounds;
    }
}

/// The best point found, its cost, whether the last local solve met its tolerance, and the work.
#[derive(Debug, Clone)]
pub(crate) struct Found {
    pub t: Vec<f64>,
    pub cost: f64,
    /// The lift-off of the stroke at `t` by the design's integrator (None: none).
    pub lift: Option<LiftOff>,
    pub converged: bool,
    pub work: Work,
}

/// Counts the strokes of one search; `exact`: its polish strokes are the design's own (after the
/// looser ones disagreed with it at their answer).
struct Counter<'a, S: Space> {
    space: &'a S,
    strokes: AtomicU64,
    exact: bool,
}

impl<S: Space> Counter<'_, S> {
    /// The cost at `t` by one stroke of the design's integrator, and its lift-off.
    fn stroke(&self, t: &[f64]) -> (f64, Option<LiftOff>) {
        let lift = self.space.design(&clamp(t)).and_then(|d| {
            self.strokes.fetch_add(1, Ordering::Relaxed);
            integrate(&d).outcome.lift_off
        });
        (self.space.cost(lift.as_ref()), lift)
    }

    /// The cost at `t` by one polish stroke ([`Space::polish_stroke`]; the design's own stroke
    /// where `exact`).
    fn polish(&self, t: &[f64]) -> f64 {
        if self.exact {
            return self.stroke(t).0;
        }
        let lift = self.space.design(&clamp(t)).and_then(|d| {
            self.strokes.fetch_add(1, Ordering::Relaxed);
            self.space.polish_stroke(&d)
        });
        self.space.cost(lift.as_ref())
    }
}

/// The design `d` with the adaptive integrator's relative tolerance at least [`POLISH_RTOL`].
pub(crate) fn loosen(d: &Design) -> Option<Design> {
    let p = d.params();
    match p.rtol < POLISH_RTOL {
        true => Params { rtol: POLISH_RTOL, ..*p }.validate().ok(),
        false => Some(*d),
    }
}

fn clamp(t: &[f64]) -> Vec<f64> {
    t.iter().map(|x| x.clamp(0.0, 1.0)).collect()
}

/// The compass polls of `t` at step `s`: t ± s·e_i clamped into the box, leaving out those
/// that clamp back onto `t`.
fn polls(t: &[f64], s: f64) -> Vec<Vec<f64>> {
    let mut out = Vec::with_capacity(2 * t.len());
    for i in 0..t.len() {
        for sign in [1.0, -1.0] {
            let x = (t[i] + sign * s).clamp(0.0, 1.0);
            if x != t[i] {
                let mut p = t.to_vec();
                p[i] = x;
                out.push(p);
            }
        }
    }
    out
}

/// One compass iteration's decision: the index of the best poll if it beats `cost`.
fn best_poll(costs: &[f64], cost: f64) -> Option<usize> {
    let (i, c) = costs.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1))?;
    (*c < cost).then_some(i)
}

/// The costs at the points of several searches (each its own space and points) by Euler strokes
/// in SIMD lanes, all in one batch: the lanes stay full where one search alone would leave most
/// idle. Every lane is the scalar stroke bit for bit, so each search's costs are those it would
/// get alone; each search counts its strokes and the batch (if it had a stroke in it).
pub(crate) fn lanes_many<S: Space>(
    asks: &[(&S, &[Vec<f64>])],
    works: &mut [Work],
) -> Vec<Vec<f64>> {
    let designs: Vec<Vec<Option<Design>>> = asks
        .iter()
        .map(|(space, ts)| ts.iter().map(|t| space.design(&clamp(t))).collect())
        .collect();
    let valid: Vec<Design> = designs.iter().flatten().flatten().copied().collect();
    for (d, work) in designs.iter().zip(works.iter_mut()) {
        let n = d.iter().flatten().count() as u64;
        work.lane_strokes += n;
        work.batches += u64::from(n > 0);
    }
    let mut outcomes = simulate_batch(&valid).into_iter();
    (designs.iter().zip(asks))
        .map(|(ds, (space, _))| {
            ds.iter()
                .map(|d| match d {
                    Some(_) => {
                        space.cost(outcomes.next().expect("one per design").lift_off.as_ref())
                    }
                    None => space.cost(None),
                })
                .collect()
        })
        .collect()
}

/// One search's screen: a compass search's state from each of its starts (cost, point, step).
type Screened = Vec<(f64, Vec<f64>, f64)>;

/// One search's screen to run: its space, its starts and each start's first compass step.
type Screen<'a, S> = (&'a S, &'a [Vec<f64>], &'a [f64]);

/// Step 1: the compass search from every start of every search in lockstep on the Euler kernel
/// (each search its space, its starts and their first steps), one batch per iteration for all.
fn screen_many<S: Space>(searches: &[Screen<S>], works: &mut [Work]) -> Vec<Vec<(f64, Vec<f64>)>> {
    let starts: Vec<Vec<Vec<f64>>> =
        searches.iter().map(|(_, ts, _)| ts.iter().map(|t| clamp(t)).collect()).collect();
    let asks: Vec<(&S, &[Vec<f64>])> =
        searches.iter().zip(&starts).map(|((s, _, _), ts)| (*s, &ts[..])).collect();
    let costs = lanes_many(&asks, works);
    let mut state: Vec<Screened> = (costs.into_iter().zip(starts).zip(searches))
        .map(|((c, ts), (_, _, steps))| {
            c.into_iter().zip(ts).zip(steps.iter()).map(|((c, t), &s)| (c, t, s)).collect()
        })
        .collect();
    for _ in 0..MAX_COMPASS {
        // Each search's active starts and their polls.
        let asked: Vec<Vec<(usize, Vec<Vec<f64>>)>> = (state.iter())
            .map(|st| {
                (0..st.len())
                    .filter(|&k| st[k].2 >= SCREEN_MIN)
                    .map(|k| (k, polls(&st[k].1, st[k].2)))
                    .collect()
            })
            .collect();
        if asked.iter().all(Vec::is_empty) {
            break;
        }
        let flat: Vec<Vec<Vec<f64>>> = (asked.iter())
            .map(|a| a.iter().flat_map(|(_, p)| p.iter().cloned()).collect())
            .collect();
        let asks: Vec<(&S, &[Vec<f64>])> =
            searches.iter().zip(&flat).map(|((s, _, _), ts)| (*s, &ts[..])).collect();
        let costs = lanes_many(&asks, works);
        for (((st, asked), costs), (_, _, steps)) in
            state.iter_mut().zip(asked).zip(costs).zip(searches)
        {
            let mut at = 0;
            for (k, p) in asked {
                let c = &costs[at..at + p.len()];
                at += p.len();
                match best_poll(c, st[k].0) {
                    Some(i) => {
                        (st[k].0, st[k].1) = (c[i], p[i].clone());
                        st[k].2 = (2.0 * st[k].2).min(steps[k]);
                    }
                    None => st[k].2 *= 0.5,
                }
            }
        }
    }
    state.into_iter().map(|st| st.into_iter().map(|(c, t, _)| (c, t)).collect()).collect()
}

/// Step 2's compass search for a constrained problem ([`Space::constrained`]): by polish strokes
/// from `t` (cost `cost`), the step doubling on a success (to at most [`MAX_STEP`]) and halving
/// on a failure, from `from` down to [`POLISH_MIN`].
fn compass<S: Space>(
    counter: &Counter<S>,
    mut t: Vec<f64>,
    mut cost: f64,
    from: f64,
    work: &mut Work,
) -> (f64, Vec<f64>) {
    let mut s = from;
    for _ in 0..MAX_COMPASS {
        if s < POLISH_MIN {
            break;
        }
        let p = polls(&t, s);
        let costs: Vec<f64> = p.par_iter().map(|x| counter.polish(x)).collect();
        work.iterations += 1;
        match best_poll(&costs, cost) {
            Some(i) => {
                (cost, t) = (costs[i], p[i].clone());
                s = (2.0 * s).min(MAX_STEP);
            }
            None => s *= 0.5,
        }
    }
    (cost, t)
}

/// The cost along free coordinates, the others fixed.
struct Sub<'a, 'b, S: Space> {
    counter: &'a Counter<'b, S>,
    at: &'a [f64],
    free: &'a [usize],
}

impl<S: Space> Sub<'_, '_, S> {
    fn point(&self, x: &[f64]) -> Vec<f64> {
        let mut t = self.at.to_vec();
        for (&i, &v) in self.free.iter().zip(x) {
            t[i] = v;
        }
        clamp(&t)
    }
}

impl<S: Space> CostFunction for Sub<'_, '_, S> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, ArgminError> {
        Ok(self.counter.polish(&self.point(x)))
    }
}

/// Brent's view of one free coordinate.
struct Line<'a, 'b, 'c, S: Space>(&'a Sub<'b, 'c, S>);

impl<S: Space> CostFunction for Line<'_, '_, '_, S> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, x: &f64) -> Result<f64, ArgminError> {
        Ok(self.0.counter.polish(&self.0.point(&[*x])))
    }
}

fn solver_error(e: ArgminError) -> OptimizeError {
    OptimizeError::Solver(e.to_string())
}

/// An interval of one coordinate holding a minimum of `f` near `x0` (cost `f0`): [x0 − step,
/// x0 + step] clamped into [0, 1] if `f` is higher at both ends (or they are the box's), else
/// walked downhill with the step doubling until `f` rises or the box ends.
fn bracket<F: CostFunction<Param = f64, Output = f64>>(
    f: &F,
    x0: f64,
    f0: f64,
    step: f64,
) -> Result<(f64, f64), OptimizeError> {
    let at = |x: f64| f.cost(&x).map_err(solver_error);
    let (lo, hi) = ((x0 - step).max(0.0), (x0 + step).min(1.0));
    let (f_lo, f_hi) = (at(lo)?, at(hi)?);
    let dir = match (f_lo < f0 && lo > 0.0, f_hi < f0 && hi < 1.0) {
        (false, false) => return Ok((lo, hi)),
        (true, false) => -1.0,
        (false, true) => 1.0,
        (true, true) => {
            if f_lo < f_hi {
                -1.0
            } else {
                1.0
            }
        }
    };
    // Downhill: (previous, best) points, the step doubling.
    let (mut prev, mut best, mut f_best) = (x0, if dir < 0.0 { lo } else { hi }, f_lo.min(f_hi));
    let mut s = step;
    for _ in 0..30 {
        s *= 2.0;
        let x = (best + dir * s).clamp(0.0, 1.0);
        let fx = at(x)?;
        if fx >= f_best || x == 0.0 || x == 1.0 {
            let (a, b) = if dir < 0.0 { (x, prev) } else { (prev, x) };
            return Ok((a, b));
        }
        (prev, best, f_best) = (best, x, fx);
    }
    Ok(if dir < 0.0 { (0.0, prev) } else { (prev, 1.0) })
}

/// Step 2's solve: the free coordinates of `t` (cost `cost`) solved for: Brent's to [`BRENT_TOL`]
/// in the coordinate on the interval [`bracket`] finds from a first step `reach`, Nelder–Mead's
/// from a simplex of size `reach` to `tol` in the standard deviation of the simplex's costs:
/// (cost, point, converged).
fn converge<S: Space>(
    counter: &Counter<S>,
    t: &[f64],
    cost: f64,
    tol: f64,
    reach: f64,
    work: &mut Work,
) -> Result<(f64, Vec<f64>, bool), OptimizeError> {
    let free: Vec<usize> = (0..t.len()).filter(|&i| t[i] > 0.0 && t[i] < 1.0).collect();
    let sub = Sub { counter, at: t, free: &free };
    let (c, x, iters, converged) = match free.len() {
        0 => return Ok((cost, t.to_vec(), true)),
        1 => {
            let i = free[0];
            let (lo, hi) = bracket(&Line(&sub), t[i], cost, reach)?;
            let res = Executor::new(
                Line(&sub),
                BrentOpt::new(lo, hi).set_tolerance(BRENT_TOL, BRENT_TOL),
            )
            .configure(|s| s.max_iters(200))
            .run()
            .map_err(solver_error)?;
            let st = res.state();
            let conv =
                matches!(st.get_termination_reason(), Some(TerminationReason::SolverConverged));
            (st.get_best_cost(), vec![*st.get_best_param().unwrap_or(&t[i])], st.get_iter(), conv)
        }
        n => {
            let x0: Vec<f64> = free.iter().map(|&i| t[i]).collect();
            let mut simplex = vec![x0.clone()];
            for k in 0..n {
                let mut v = x0.clone();
                v[k] = if v[k] + reach <= 1.0 { v[k] + reach } else { v[k] - reach };
                simplex.push(v);
            }
            let solver = NelderMead::new(simplex).with_sd_tolerance(tol).map_err(solver_error)?;
            let res = Executor::new(Sub { counter, at: t, free: &free }, solver)
                .configure(|s| s.max_iters(300 * n as u64))
                .run()
                .map_err(solver_error)?;
            let st = res.state();
            let conv =
                matches!(st.get_termination_reason(), Some(TerminationReason::SolverConverged));
            (st.get_best_cost(), st.get_best_param().cloned().unwrap_or(x0), st.get_iter(), conv)
        }
    };
    work.iterations += iters;
    if c < cost { Ok((c, sub.point(&x), converged)) } else { Ok((cost, t.to_vec(), converged)) }
}

/// One minimisation of [`minimize_many`]: `space`'s cost from `starts` (see the module docs),
/// `screen_step` the screen's first compass step, `keep` how many of the distinct screened points
/// are polished (in parallel, with the points `also`, each screened from [`LOCAL_STEP`] and its
/// screened end polished too; the best is the answer), `tol` the local solve's tolerance.
pub(crate) struct Search<'a, S> {
    pub space: &'a S,
    pub starts: Vec<Vec<f64>>,
    pub also: Vec<Vec<f64>>,
    pub screen_step: f64,
    pub keep: usize,
    pub tol: f64,
}

/// Minimises each search's cost: their screens in lockstep (one batch of lanes per iteration for
/// all), then each one's polish, in parallel. Each answer is the one its search gets alone.
pub(crate) fn minimize_many<S: Space>(searches: &[Search<S>]) -> Vec<Result<Found, OptimizeError>> {
    let mut works = vec![Work::default(); searches.len()];
    let starts: Vec<(Vec<Vec<f64>>, Vec<f64>)> = (searches.iter())
        .map(|s| {
            let mut ts = s.starts.clone();
            ts.extend(s.also.iter().cloned());
            let mut steps = vec![s.screen_step; s.starts.len()];
            steps.extend(s.also.iter().map(|_| LOCAL_STEP));
            (ts, steps)
        })
        .collect();
    let asks: Vec<Screen<S>> =
        searches.iter().zip(&starts).map(|(s, (ts, st))| (s.space, &ts[..], &st[..])).collect();
    let screened = screen_many(&asks, &mut works);
    (searches, screened, works)
        .into_par_iter()
        .map(|(s, screened, work)| polish_screened(s, screened, work))
        .collect()
}

/// Steps 2 and 3 of one search from its screened points: the best `keep` distinct ones and the
/// screened ends of its points `also` (where distinct from those), polished in parallel; the best
/// is the answer.
fn polish_screened<S: Space>(
    search: &Search<S>,
    mut screened: Vec<(f64, Vec<f64>)>,
    mut work: Work,
) -> Result<Found, OptimizeError> {
    let also: Vec<Vec<f64>> =
        screened[search.starts.len()..].iter().map(|(_, t)| t.clone()).collect();
    screened.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Distinct: apart by more than twice the screen's last step in some coordinate.
    let apart =
        |u: &Vec<f64>, t: &Vec<f64>| u.iter().zip(t).any(|(x, y)| (x - y).abs() > 2.0 * SCREEN_MIN);
    let mut kept: Vec<Vec<f64>> = Vec::new();
    for (_, t) in screened {
        if kept.len() < search.keep.max(1) && kept.iter().all(|u| apart(u, &t)) {
            kept.push(t);
        }
    }
    for t in also {
        if kept.iter().all(|u| apart(u, &t)) {
            kept.push(t);
        }
    }
    let polished: Vec<Result<Found, OptimizeError>> =
        kept.into_par_iter().map(|t| polish_from(search.space, t, search.tol)).collect();
    let mut best: Option<Found> = None;
    for f in polished {
        let f = f?;
        work.add(&f.work);
        if best.as_ref().is_none_or(|b| f.cost < b.cost) {
            best = Some(f);
        }
    }
    let best = best.expect("at least one start");
    Ok(Found { work, ..best })
}

/// Step 2 from the screened point `t0` by polish strokes, then step 3: its cost by one stroke at
/// the design's own tolerance. Where that stroke's cost differs from the polish's at the same
/// point by more than [`AGREE`] (relative), the looser strokes misled the polish (an event that
/// nearly coincides with another, e.g. the hard stop at lift-off, located differently): step 2
/// runs again from there with the design's own strokes.
fn polish_from<S: Space>(space: &S, t0: Vec<f64>, tol: f64) -> Result<Found, OptimizeError> {
    let loose = polish_with(space, t0, tol, false)?;
    if loose.agrees {
        return Ok(loose.found);
    }
    let mut exact = polish_with(space, loose.found.t.clone(), tol, true)?;
    exact.found.work.add(&loose.found.work);
    let better = exact.found.cost <= loose.found.cost;
    Ok(if better { exact.found } else { Found { work: exact.found.work, ..loose.found } })
}

/// How closely a polish stroke's cost must agree with the design's own at the polish's answer
/// (relative to the cost, at least 1).
const AGREE: f64 = 1e-6;

/// One polish ([`polish_from`]), and whether its strokes agreed with the design's at the answer.
struct Polished {
    found: Found,
    agrees: bool,
}

fn polish_with<S: Space>(
    space: &S,
    t0: Vec<f64>,
    tol: f64,
    exact: bool,
) -> Result<Polished, OptimizeError> {
    let mut work = Work::default();
    let counter = Counter { space, strokes: AtomicU64::new(0), exact };
    let mut t = t0;
    let mut reach = SCREEN_MIN;
    let mut converged = false;
    let mut cost = counter.polish(&t);
    for _ in 0..ROUNDS {
        work.rounds += 1;
        if space.constrained() {
            (cost, t) = compass(&counter, t, cost, reach / 2.0, &mut work);
            reach = 2.0 * POLISH_MIN;
        }
        (cost, t, converged) = converge(&counter, &t, cost, tol, reach, &mut work)?;
        // Optimal to the polish's resolution? Every coordinate polled once more.
        let p = polls(&t, POLISH_MIN);
        let costs: Vec<f64> = p.par_iter().map(|x| counter.polish(x)).collect();
        match best_poll(&costs, cost) {
            Some(i) => {
                (cost, t) = (costs[i], p[i].clone());
                reach = 2.0 * POLISH_MIN;
            }
            None => break,
        }
    }
    // Judged by one stroke at the design's own tolerance.
    let (judged, lift) = counter.stroke(&t);
    work.strokes = counter.strokes.load(Ordering::Relaxed);
    let agrees = exact || (judged - cost).abs() <= AGREE * cost.abs().max(1.0);
    Ok(Polished { found: Found { t, cost: judged, lift, converged, work }, agrees })
}
