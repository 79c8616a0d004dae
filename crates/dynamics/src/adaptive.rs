//! An event-located adaptive integrator for the same hybrid model: Dormand–Prince 5(4) with error
//! control, and every switch of the model located as a root in time.
//!
//! Between switches the model is a smooth ODE in (x_u, v_u, x_b, v_b) (docs/model.md's equations of
//! motion, eqs. 1–4 and 11). Its switches are events: the body leaving the ground (F_out = M·g),
//! touching it again (x_b = 0), the actuator reaching the hard stop (x_u = x_max; its velocity is
//! lost, as in the Euler scheme) and leaving it (net force F0 − F_in − m2·g falling below 0),
//! lift-off (x_b = x_max), take-off by ground force (`contact = "unilateral"`: F_out falling
//! through 0 while the body is off its rest), and the maxima of v_b (a_b = 0), v_u (a_u = 0) and F_out (dF_out/dt =
//! 0), so v_max, the peak actuator velocity and the peak output force are true maxima, not
//! samples. An event is located by the Illinois
//! variant of regula falsi on g(y(t0 + τ)), where y(t0 + τ) is a Dormand–Prince step of size τ
//! from the step's start, until τ is known to 1e-13 s.
//!
//! Butcher tableau: J. R. Dormand and P. J. Prince, "A family of embedded Runge–Kutta formulae",
//! J. Comp. Appl. Math. 6 (1980) 19–26; coefficients as in Hairer, Nørsett & Wanner, Solving
//! Ordinary Differential Equations I, Table 5.2 (DOPRI5).

use crate::params::{Contact, Design};
use crate::stroke::{Budget, Gear, Leave, Model, Outcome, Peaks};
use crate::transmission::input_force;

/// Error-control settings of the adaptive integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance per state component.
    pub rtol: f64,
    /// Absolute tolerance per state component (m or m/s).
    pub atol: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances { rtol: 1e-10, atol: 1e-12 }
    }
}

/// An adaptive stroke's outcome and its cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveOutcome {
    /// As for Euler; `steps` counts accepted steps.
    pub outcome: Outcome,
    /// Right-hand-side evaluations, event location included.
    pub rhs_evals: u64,
    /// Rejected steps.
    pub rejected: u64,
}

/// The state's components: (x_u, v_u, x_b, v_b), then the energy budget's quadratures, integrated
/// with it (docs/model.md, "A real actuator"): the motor's work ∫F_act·dx_u, the Joule heat
/// ∫F_act²/km dt and the CVT's loss ∫(1 − η)·F_in·dx_in. Only the first four are error-controlled
/// and watched by events, so the quadratures change no step.
const DIM: usize = 7;
/// The error-controlled components.
const MOTION: usize = 4;

type State = [f64; DIM];

/// Which one-sided constraints hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Mode {
    ground: bool,
    stopped: bool,
}

impl Model {
    /// Forces at a state: (F_in, F_out = η·F_in/Gr, F_act clamped to ±F_lim), and Gr.
    fn forces_and_ratio(&self, y: &State) -> (f64, f64, f64, f64) {
        let (gear, _) = self.gear.at(y[2].max(0.0));
        let f_in = input_force(self.k, y[0], gear.x_in);
        (f_in, self.eta * f_in / gear.gr, self.actuator_force(y[1]), gear.gr)
    }

    /// Forces at a state: (F_in, F_out, F_act).
    fn forces(&self, y: &State) -> (f64, f64, f64) {
        let (f_in, f_out, f_act, _) = self.forces_and_ratio(y);
        (f_in, f_out, f_act)
    }

    /// Unconstrained accelerations (a_u, a_b) from the forces at a state.
    fn accelerations_of(&self, (f_in, f_out, f_act): (f64, f64, f64)) -> (f64, f64) {
        ((f_act - f_in - self.m2 * self.g) / self.m2, f_out / self.m - self.g)
    }

    /// Unconstrained accelerations (a_u, a_b).
    fn accelerations(&self, y: &State) -> (f64, f64) {
        self.accelerations_of(self.forces(y))
    }

    /// The state's rates in `mode`, the budget's integrands with them: F_act·dx_u/dt, F_act²/km
    /// (0 where km = 0: not reported) and (1 − η)·F_in·dx_in/dt with dx_in/dt = (dx_b/dt)/Gr.
    fn rhs(&self, y: &State, mode: Mode) -> State {
        let (f_in, f_out, f_act, gr) = self.forces_and_ratio(y);
        let (a_u, a_b) = self.accelerations_of((f_in, f_out, f_act));
        let (dxu, dvu) = if mode.stopped { (0.0, 0.0) } else { (y[1], a_u) };
        let (dxb, dvb) = if mode.ground { (0.0, 0.0) } else { (y[3], a_b) };
        let joule = if self.km > 0.0 { f_act * f_act / self.km } else { 0.0 };
        [dxu, dvu, dxb, dvb, f_act * dxu, joule, (1.0 - self.eta) * f_in * dxb / gr]
    }

    /// dF_out/dt at a state, in the current mode: with v_in = v_b/Gr (eq. 2) and dGr/dt =
    /// −R·v_b/Gr (R the slope of the profile's segment there), dF_out/dt = (dF_in/dt·Gr −
    /// F_in·dGr/dt)/Gr², dF_in/dt = k·(v_u − v_in) (eq. 1).
    fn output_force_rate(&self, y: &State, mode: Mode) -> f64 {
        let d = self.rhs(y, mode);
        let (vu, vb) = (d[0], d[2]);
        match self.gear {
            Gear::Sea => self.k * (vu - vb),
            _ => {
                let (gear, r) = self.gear.at(y[2].max(0.0));
                let (s, f_in) = (gear.gr, input_force(self.k, y[0], gear.x_in));
                let df_in = self.k * (vu - vb / s);
                self.eta * ((df_in * s + f_in * r * vb / s) / (s * s))
            }
        }
    }

    /// Takes the state `y` (in `mode`) into the running maxima: v_b, v_u, and F_out while the
    /// foot is down or the stroke not at its end.
    fn record(&self, y: &State, mode: Mode, peaks: &mut Peaks) {
        peaks.v_max = peaks.v_max.max(y[3]);
        peaks.v_u = peaks.v_u.max(y[1]);
        let (_, f_out, _) = self.forces(y);
        if (mode.ground || y[2] < self.x_max) && f_out.is_finite() {
            peaks.force = peaks.force.max(f_out);
        }
    }

    /// Event functions in the current mode; each event fires when its value crosses 0 upwards.
    /// 0: leave the ground, 1: touch the ground, 2: hard stop, 3: leave the stop, 4: lift-off,
    /// 5: maximum of v_b, 6: maximum of v_u, 7: maximum of F_out, 8: take-off by ground force
    /// (F_out falling through 0 off the ground; `unilateral` only), 9 …: knots, then the driver's
    /// kinks: F0 − km·v_u rising through +F_lim, falling through it, falling through −F_lim and
    /// rising through it (with no limit, −∞ or +∞ from the start: they never fire). Inactive
    /// events are −1.
    fn events(&self, y: &State, mode: Mode, watch: Watch) -> [f64; EVENTS] {
        let (f_in, f_out, _) = self.forces(y);
        let raw = self.f0 - self.km * y[1];
        let off = -1.0;
        let (a_u, a_b) = match watch.peaks {
            true => self.accelerations(y),
            false => (0.0, 0.0),
        };
        // 8 …: the body passing knot j + 1 of a profile, where Gr's slope jumps (the step ends
        // there, so no step straddles a kink of the right-hand side).
        let breaks = self.gear.breaks();
        let knot = |j: usize| match breaks.get(j) {
            Some(&x) if x.is_finite() => y[2] - x,
            _ => off,
        };
        [
            if mode.ground { f_out / self.m - self.g } else { off },
            if mode.ground { off } else { -y[2] },
            if mode.stopped { off } else { y[0] - self.x_max },
            if mode.stopped { -(self.actuator_force(0.0) - f_in - self.m2 * self.g) } else { off },
            y[2] - self.x_max,
            if mode.ground || !watch.peaks { off } else { -a_b },
            if mode.stopped || !watch.peaks { off } else { -a_u },
            if watch.peaks { -self.output_force_rate(y, mode) } else { off },
            if watch.unilateral && !mode.ground { -f_out } else { off },
            knot(0),
            knot(1),
            knot(2),
            knot(3),
            knot(4),
            knot(5),
            raw - self.f_lim,
            -(raw - self.f_lim),
            -self.f_lim - raw,
            -(-self.f_lim - raw),
        ]
    }
}

/// What a stroke watches for besides its switches: take-off by ground force (`unilateral`), and
/// the maxima of v_b, v_u and F_out (`peaks`; without them the peaks are the largest values at
/// the ends of steps and events, not located maxima).
#[derive(Debug, Clone, Copy)]
struct Watch {
    unilateral: bool,
    peaks: bool,
}

/// Number of event functions: the model's 9, one per knot where a profile's slope jumps, and the
/// driver's four kinks.
const EVENTS: usize = 9 + crate::transmission::MAX_KNOTS - 2 + 4;

// Dormand–Prince 5(4) coefficients (the nodes c = 0, 1/5, 3/10, 4/5, 8/9, 1, 1 are implicit:
// the right-hand side does not depend on time).
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// 5th-order weights (= the last row of A: the method is FSAL).
const B5: [f64; 7] =
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0];
/// 4th-order weights, for the error estimate.
const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// One Dormand–Prince step of size h from `y`, whose right-hand side in `mode` is `k0`: (5th-order
/// state, error estimate, right-hand side at the last stage's state). Six new RHS evaluations: the
/// first stage is `k0`, and the last stage's state is the 5th-order state (A's last row is B5, the
/// method is "first same as last"), so its right-hand side is the next step's `k0`.
fn dp_step(
    model: &Model,
    y: &State,
    k0: &State,
    mode: Mode,
    h: f64,
    evals: &mut u64,
) -> (State, State, Stage) {
    let mut k = [[0.0; DIM]; 7];
    k[0] = *k0;
    let mut last = *y;
    for s in 1..7 {
        let mut ys = *y;
        for (j, kj) in k.iter().enumerate().take(s) {
            for i in 0..DIM {
                ys[i] += h * A[s][j] * kj[i];
            }
        }
        k[s] = model.rhs(&ys, mode);
        last = ys;
    }
    *evals += 6;
    let mut y5 = *y;
    let mut err = [0.0; DIM];
    for i in 0..DIM {
        for s in 0..7 {
            y5[i] += h * B5[s] * k[s][i];
            err[i] += h * (B5[s] - B4[s]) * k[s][i];
        }
    }
    (y5, err, Stage { y: last, k: k[6] })
}

/// The last stage of a step: its state and the right-hand side there.
#[derive(Clone, Copy)]
struct Stage {
    y: State,
    k: State,
}

impl Stage {
    /// The right-hand side at `y` in the step's mode, if this stage's motion (x_u, v_u, x_b, v_b,
    /// all the right-hand side reads) is `y`'s bit for bit (it is the step's 5th-order state but
    /// for the sign of a zero, B5's last weight being 0).
    fn rhs_at(&self, y: &State) -> Option<State> {
        (0..MOTION).all(|i| self.y[i].to_bits() == y[i].to_bits()).then_some(self.k)
    }
}

fn error_norm(y0: &State, y1: &State, err: &State, tol: Tolerances) -> f64 {
    let mut sum = 0.0;
    for i in 0..MOTION {
        let sc = tol.atol + tol.rtol * y0[i].abs().max(y1[i].abs());
        sum += (err[i] / sc).powi(2);
    }
    (sum / 4.0).sqrt()
}

/// Runs one stroke with the adaptive integrator (the design's `dt` is ignored; its `horizon`
/// holds).
pub fn simulate_adaptive(design: &Design, tol: Tolerances) -> AdaptiveOutcome {
    run(design, tol, true, None)
}

/// [`simulate_adaptive`] for the lift-off alone: the maxima of v_b, v_u and F_out are not
/// located (the outcome's `v_max` and `peak_output_force` are the largest values at the ends of
/// steps, at most one step's change below the true maxima), which saves their event location and
/// the steps they cut. The lift-off (time, position, velocity) is located as in
/// [`simulate_adaptive`], to the same tolerance.
pub fn simulate_adaptive_lift_off(design: &Design, tol: Tolerances) -> AdaptiveOutcome {
    run(design, tol, false, None)
}

/// [`simulate_adaptive`] with every state it reaches: the start, each accepted step's end and
/// each located event (before its switch is applied), as rows of a trace (`csea trace --set
/// integrator=adaptive`).
pub fn simulate_adaptive_traced(
    design: &Design,
    tol: Tolerances,
) -> (AdaptiveOutcome, Vec<crate::Sample>) {
    let mut trace = Vec::new();
    let out = run(design, tol, true, Some(&mut trace));
    (out, trace)
}

fn run(
    design: &Design,
    tol: Tolerances,
    peaks: bool,
    mut trace: Option<&mut Vec<crate::Sample>>,
) -> AdaptiveOutcome {
    let p = design.params();
    let model = Model::new(p);
    let watch = Watch { unilateral: p.contact == Contact::Unilateral, peaks };
    let mut y: State = [0.0; DIM];
    // The actuator's kinetic energy lost at the hard stop (½·m2·v_u² at each of its events).
    let mut stop_loss = 0.0;
    let mut t = 0.0;
    let mut sample = |t: f64, y: &State| {
        if let Some(tr) = trace.as_mut() {
            tr.push(model.evaluate(t, y[0], y[1], y[2].max(0.0), y[3]).0);
        }
    };
    sample(t, &y);
    let mut mode = Mode { ground: true, stopped: false };
    let (mut evals, mut rejected, mut steps) = (0u64, 0u64, 0u64);
    let mut h: f64 = 1e-6;
    let mut peaks = Peaks { v_max: 0.0, force: 0.0, v_u: 0.0 };
    // A cap on work, so that no input can loop for ever.
    let max_steps = 50_000_000u64;
    // The right-hand side and the event functions at the step's start (y in `mode`), carried from
    // the step before where it ended without a switch: every stroke computes the same numbers,
    // each once.
    let mut k0: Option<State> = None;
    let mut g_start: Option<[f64; EVENTS]> = None;
    while t < p.horizon && steps < max_steps {
        let h_try = h.min(p.horizon - t);
        let k_start = *k0.get_or_insert_with(|| {
            evals += 1;
            model.rhs(&y, mode)
        });
        let (y1, err, last) = dp_step(&model, &y, &k_start, mode, h_try, &mut evals);
        let e = error_norm(&y, &y1, &err, tol);
        if !e.is_finite() {
            if h_try < 1e-15 {
                break;
            }
            h = h_try * 0.1;
            rejected += 1;
            continue;
        }
        if e > 1.0 {
            rejected += 1;
            h = h_try * (0.9 * e.powf(-0.2)).clamp(0.2, 1.0);
            continue;
        }
        // Accepted: look for the earliest event in (t, t + h_try].
        let g0 = *g_start.get_or_insert_with(|| model.events(&y, mode, watch));
        let g1 = model.events(&y1, mode, watch);
        let first =
            first_event(&model, (&y, &k_start), (mode, watch), h_try, (&g0, &g1), &mut evals);
        steps += 1;
        let Some((tau, j)) = first else {
            t += h_try;
            y = y1;
            k0 = last.rhs_at(&y);
            g_start = Some(g1);
            model.record(&y, mode, &mut peaks);
            sample(t, &y);
            h = h_try * (0.9 * e.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
            continue;
        };
        let (ye, _, _) = dp_step(&model, &y, &k_start, mode, tau, &mut evals);
        t += tau;
        y = ye;
        // A switch: the state or the mode may change, so both are computed afresh.
        (k0, g_start) = (None, None);
        model.record(&y, mode, &mut peaks);
        sample(t, &y);
        if let 4 | 8 = j {
            let outcome = model.lifted(p, (t, steps, j == 4), &y, peaks, stop_loss);
            return AdaptiveOutcome { outcome, rhs_evals: evals, rejected };
        }
        if j == 2 && y[1] > 0.0 {
            stop_loss += 0.5 * model.m2 * y[1] * y[1];
        }
        switch(&model, j, &mut y, &mut mode);
        h = h_try.max(1e-9);
    }
    AdaptiveOutcome { outcome: Outcome::ended(steps, &y[..MOTION]), rhs_evals: evals, rejected }
}

impl Model {
    /// The outcome of a stroke that lifted off at time `t` after `steps` steps, at full extension
    /// (`full`: event 4) or where the ground force ran out first (event 8), in state `y`, with its
    /// maxima and the hard stop's loss. At full extension the contact phase ends here: F_out's
    /// supremum over it includes its limit at x_b = x_max (where F_out is often largest: Gr is
    /// smallest at the end of the stroke), which Euler's last contact state approaches as dt → 0.
    fn lifted(
        &self,
        p: &crate::Params,
        (t, steps, full): (f64, u64, bool),
        y: &State,
        mut peaks: Peaks,
        stop_loss: f64,
    ) -> Outcome {
        let mut end = *y;
        end[2] = y[2].min(self.x_max);
        let (_, f_out, _) = self.forces(&end);
        if full && f_out.is_finite() {
            peaks.force = peaks.force.max(f_out);
        }
        let (f_in, _, _) = self.forces(y);
        let at = Leave { x_b: y[2], v_b: y[3], x_u: y[0], v_u: y[1], f_in };
        let budget = Budget {
            motor_work: y[4],
            joule_heat: y[5],
            cvt_loss: y[6],
            hard_stop_loss: stop_loss,
        };
        Outcome::lifted(steps, t, at, peaks, budget, p)
    }
}

/// The earliest event in (t, t + h] of a step from `y` (right-hand side `k`), as (τ, event),
/// from the event functions at both ends, `g`. A step that starts on an event's boundary (g = 0,
/// e.g. the actuator just released at the stop) brackets from just after its start, so a root at
/// τ = 0 is not taken for the crossing, and a crossing back within the step is not missed.
fn first_event(
    model: &Model,
    (y, k): (&State, &State),
    (mode, watch): (Mode, Watch),
    h: f64,
    (g0, g1): (&[f64; EVENTS], &[f64; EVENTS]),
    evals: &mut u64,
) -> Option<(f64, usize)> {
    let mut first: Option<(f64, usize)> = None;
    for j in 0..EVENTS {
        if g0[j] <= 0.0 && g1[j] > 0.0 {
            let (mut a, mut ga) = (0.0, g0[j]);
            let mut probe = h * 1e-9;
            while ga == 0.0 && probe < h {
                // Move off the boundary until g is distinguishable from 0 in floating point.
                a = probe;
                let (ya, _, _) = dp_step(model, y, k, mode, a, evals);
                ga = model.events(&ya, mode, watch)[j];
                probe *= 16.0;
            }
            let tau = if ga > 0.0 {
                a
            } else {
                locate(model, (y, k), (mode, watch), (a, h), j, (ga, g1[j]), evals)
            };
            if first.is_none_or(|(best, _)| tau < best) {
                first = Some((tau, j));
            }
        }
    }
    first
}

/// Applies the switch of event `j` (other than a lift-off) to the state and the mode: the foot
/// leaves the ground (0) or lands (1), the actuator reaches its stop (2, staying there only while
/// the motor pushes into it) or leaves it (3); the maxima of v_b, v_u and F_out (5–7) and the
/// knots a profile's body passes (9 …) only end the step.
fn switch(model: &Model, j: usize, y: &mut State, mode: &mut Mode) {
    match j {
        0 => mode.ground = false,
        1 => {
            mode.ground = true;
            y[2] = 0.0;
            y[3] = 0.0;
        }
        2 => {
            mode.stopped = true;
            y[0] = model.x_max;
            y[1] = 0.0;
            let (f_in, _, _) = model.forces(y);
            if model.actuator_force(0.0) - f_in - model.m2 * model.g < 0.0 {
                mode.stopped = false;
            }
        }
        3 => mode.stopped = false,
        _ => {}
    }
}

/// The time τ in (a, b] at which event `j` crosses zero (g(a) < 0 < g(b)), to 1e-13 s (Illinois
/// regula falsi on Dormand–Prince steps of size τ from y).
fn locate(
    model: &Model,
    (y, k0): (&State, &State),
    (mode, watch): (Mode, Watch),
    (a, b): (f64, f64),
    j: usize,
    (fa, fb): (f64, f64),
    evals: &mut u64,
) -> f64 {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let mut side = 0;
    for _ in 0..200 {
        if b - a <= 1e-13 {
            break;
        }
        let mut c = if fb != fa { b - fb * (b - a) / (fb - fa) } else { 0.5 * (a + b) };
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let (yc, _, _) = dp_step(model, y, k0, mode, c, evals);
        let fc = model.events(&yc, mode, watch)[j];
        if fc >= 0.0 {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
        if fc == 0.0 {
            return c;
        }
    }
    b
}

/// One row of a convergence study: a stroke by one integrator setting.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ConvergenceRow {
    /// `euler` or `adaptive`.
    pub integrator: &'static str,
    /// Euler's time step \[s\] (None for the adaptive integrator).
    pub dt: Option<f64>,
    pub v_max: Option<f64>,
    pub t_liftoff: Option<f64>,
    pub peak_output_force: Option<f64>,
    /// v_max − the adaptive integrator's v_max \[m/s\].
    pub v_max_error: Option<f64>,
    /// The motor's work \[J\] (docs/model.md, "A real actuator").
    pub motor_work: Option<f64>,
    /// motor_work − the adaptive integrator's \[J\]: the error of Euler's energy budget.
    pub motor_work_error: Option<f64>,
    /// The energy balance's residual at lift-off \[J\] (the adaptive one closes it to rounding).
    pub energy_residual: Option<f64>,
    pub rhs_evals: u64,
}

/// The design by Euler at each of `dts` and by the adaptive integrator at `tol` (the reference).
pub fn convergence(
    design: &Design,
    dts: &[f64],
    tol: Tolerances,
) -> Result<Vec<ConvergenceRow>, crate::ParamError> {
    let reference = simulate_adaptive(design, tol);
    let ref_v = reference.outcome.lift_off.map(|l| l.v_max);
    let ref_w = reference.outcome.lift_off.map(|l| l.motor_work);
    let row = |integrator, dt, o: &Outcome, rhs_evals| {
        let lo = o.lift_off;
        ConvergenceRow {
            integrator,
            dt,
            v_max: lo.map(|l| l.v_max),
            t_liftoff: lo.map(|l| l.t_liftoff),
            peak_output_force: lo.map(|l| l.peak_output_force),
            v_max_error: lo.and_then(|l| ref_v.map(|r| l.v_max - r)),
            motor_work: lo.map(|l| l.motor_work),
            motor_work_error: lo.and_then(|l| ref_w.map(|r| l.motor_work - r)),
            energy_residual: lo.map(|l| l.energy_residual),
            rhs_evals,
        }
    };
    let mut rows = Vec::new();
    for &dt in dts {
        let d = crate::Params { dt, ..*design.params() }.validate()?;
        let o = crate::simulate(&d);
        rows.push(row("euler", Some(dt), &o, o.steps));
    }
    rows.push(row("adaptive", None, &reference.outcome, reference.rhs_evals));
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Params;

    /// Dormand–Prince is "first same as last": the last stage's state is the step's 5th-order
    /// state, bit for bit here, so its right-hand side is the next step's first stage.
    #[test]
    fn the_last_stage_is_the_fifth_order_state() {
        let d = Params { km: 2.0, ..Params::default() }.validate().unwrap();
        let model = Model::new(d.params());
        let mode = Mode { ground: false, stopped: false };
        let y = [0.01, 1.5, 0.02, 0.8, 0.0, 0.0, 0.0];
        let k0 = model.rhs(&y, mode);
        let mut evals = 0;
        let (y5, _, last) = dp_step(&model, &y, &k0, mode, 1e-4, &mut evals);
        assert_eq!(evals, 6);
        assert_eq!(last.rhs_at(&y5), Some(model.rhs(&y5, mode)));
        let mut off = y5;
        off[3] = f64::from_bits(y5[3].to_bits() + 1);
        assert_eq!(last.rhs_at(&off), None);
    }
}
