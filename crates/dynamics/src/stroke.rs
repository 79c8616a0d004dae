//! One stroke: from rest on the ground to lift-off, by the paper's semi-implicit Euler method.
//!
//! State: actuator position and velocity (x_u, v_u), body position and velocity (x_b = x_out,
//! v_b). Each step of dt (MODEL.md, "Time stepping"):
//! 1. compute x_in, Gr, F_in, F_out, F_act, a_u, a_b from the current state, ground contact applied;
//! 2. v_u += a_u·dt; x_u += v_u·dt; v_b += a_b·dt; x_b += v_b·dt;
//! 3. hard stop: if x_u ≥ x_max then x_u = x_max and v_u = min(v_u, 0);
//! 4. x_b = max(x_b, 0);
//! 5. v_max = max(v_max, v_b);
//! 6. lift-off when x_b ≥ x_max: t_liftoff = steps·dt, and the stroke ends.
//!
//! At most N = round(horizon/dt) steps are taken; a lift-off on step N counts.

use serde::Serialize;

use crate::params::{Design, Transmission};
use crate::transmission::{Gearing, Knots, gearing, input_force};

/// How a stroke ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The body reached x_out = x_max within the horizon.
    LiftOff,
    /// The horizon ran out first (e.g. a motor too weak or too damped to finish the stroke).
    NoLiftOff,
    /// The state became non-finite (the explicit step was unstable for this design).
    Diverged,
}

impl Status {
    /// The name used in result tables: `lift_off`, `no_lift_off` or `diverged`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::LiftOff => "lift_off",
            Status::NoLiftOff => "no_lift_off",
            Status::Diverged => "diverged",
        }
    }
}

/// The outcomes of a stroke that lifted off. A stroke that did not has none (no invented numbers).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LiftOff {
    /// Largest body velocity reached up to and including lift-off \[m/s\] (the paper's v_max).
    pub v_max: f64,
    /// Time of lift-off, steps·dt \[s\].
    pub t_liftoff: f64,
    /// Jump height v_max²/(2g) \[m\] (eq. 5).
    pub height: f64,
    /// Largest output force F_out over the states in contact \[N\] (the peak ground reaction force).
    pub peak_output_force: f64,
    /// Largest actuator velocity v_u over every state, the lift-off state included \[m/s\].
    pub peak_actuator_velocity: f64,
}

/// The result of one stroke.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Outcome {
    /// How the stroke ended.
    pub status: Status,
    /// Euler steps taken.
    pub steps: u64,
    /// The outcomes, present only when `status` is [`Status::LiftOff`].
    pub lift_off: Option<LiftOff>,
}

impl Outcome {
    /// A stroke that lifted off after `steps` steps at `t_liftoff` \[s\], with its maxima; its
    /// height is v_max²/(2·g) (eq. 5).
    pub(crate) fn lifted(
        steps: u64,
        t_liftoff: f64,
        v_max: f64,
        peak_output_force: f64,
        peak_actuator_velocity: f64,
        gravity: f64,
    ) -> Outcome {
        Outcome {
            status: Status::LiftOff,
            steps,
            lift_off: Some(LiftOff {
                v_max,
                t_liftoff,
                height: v_max * v_max / (2.0 * gravity),
                peak_output_force,
                peak_actuator_velocity,
            }),
        }
    }

    /// A stroke that ran out of steps: `no_lift_off`, or `diverged` where the final `state` is not
    /// finite.
    pub(crate) fn ended(steps: u64, state: &[f64]) -> Outcome {
        let finite = state.iter().all(|x| x.is_finite());
        let status = if finite { Status::NoLiftOff } else { Status::Diverged };
        Outcome { status, steps, lift_off: None }
    }
}

/// Everything known at one state of a stroke: one row of a trace.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Time \[s\].
    pub time: f64,
    /// Actuator position \[m\].
    pub x_u: f64,
    /// Actuator velocity \[m/s\].
    pub v_u: f64,
    /// Gearbox input displacement \[m\].
    pub x_in: f64,
    /// Gearbox output (= body) displacement \[m\].
    pub x_out: f64,
    /// Body velocity \[m/s\] (after the ground-contact rule).
    pub v_body: f64,
    /// Body acceleration \[m/s²\] (after the ground-contact rule).
    pub a_body: f64,
    /// Spring force F_in \[N\] (eq. 1).
    #[serde(rename = "F_in")]
    pub f_in: f64,
    /// Output (ground reaction) force F_out = F_in/Gr \[N\] (eq. 4).
    #[serde(rename = "F_out")]
    pub f_out: f64,
    /// Gear ratio \[-\] (eq. 2).
    #[serde(rename = "Gr")]
    pub gr: f64,
    /// Actuator force F_act = F0 − km·v_u \[N\] (eq. 11).
    #[serde(rename = "F_act")]
    pub f_act: f64,
}

impl Sample {
    /// The columns of a trace table (CSV and parquet), in order, named as the CSV header.
    pub const COLUMNS: &'static [crate::Column<Sample>] = &[
        ("time", |s| s.time),
        ("x_u", |s| s.x_u),
        ("v_u", |s| s.v_u),
        ("x_in", |s| s.x_in),
        ("x_out", |s| s.x_out),
        ("v_body", |s| s.v_body),
        ("a_body", |s| s.a_body),
        ("F_in", |s| s.f_in),
        ("F_out", |s| s.f_out),
        ("Gr", |s| s.gr),
        ("F_act", |s| s.f_act),
    ];
}

/// Where a velocity was reset by a one-sided constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// The actuator reached x_max: v_u = min(v_u, 0).
    HardStop,
    /// The body rests on the ground and would accelerate into it: v_b = 0.
    Ground,
}

/// Observes a stroke as it runs. Every method has an empty default, and [`simulate`] uses `()`,
/// so a stroke that records nothing pays nothing.
pub trait Recorder {
    /// Called for every state: each state a step is taken from, then the final state.
    #[inline(always)]
    fn state(&mut self, _sample: &Sample) {}
    /// Called when a constraint resets a velocity; `v_before` is the velocity it replaced.
    #[inline(always)]
    fn stop(&mut self, _which: Stop, _v_before: f64) {}
}

impl Recorder for () {}

/// Records every state of a stroke: the time series of Figs. 3 and 4.
impl Recorder for Vec<Sample> {
    fn state(&mut self, sample: &Sample) {
        self.push(*sample);
    }
}

/// Runs one stroke and returns its outcome.
pub fn simulate(design: &Design) -> Outcome {
    simulate_with(design, &mut ())
}

/// Runs one stroke and returns its outcome with every state (see [`Recorder`]).
pub fn simulate_traced(design: &Design) -> (Outcome, Vec<Sample>) {
    let mut trace = Vec::new();
    let outcome = simulate_with(design, &mut trace);
    (outcome, trace)
}

/// Constants of one design, hoisted out of the step loop (the Euler scheme's and, with its own
/// methods in `adaptive.rs`, the adaptive integrator's).
pub(crate) struct Model {
    pub(crate) gear: Gear,
    pub(crate) k: f64,
    pub(crate) f0: f64,
    pub(crate) km: f64,
    pub(crate) m2: f64,
    pub(crate) inv_m2: f64,
    pub(crate) m: f64,
    pub(crate) inv_m: f64,
    pub(crate) g: f64,
    pub(crate) x_max: f64,
}

/// The gearbox of one design: what [`Gear::at`] inverts.
// One per stroke, on the stack: boxing the profile would allocate once per design.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Gear {
    /// x_in = x_out, Gr = 1.
    Sea,
    /// The paper's CVT, Gr = G0 − R·x_in (eqs. 2, 4).
    Linear { g0: f64, r: f64 },
    /// A piecewise-linear profile ([`Knots`]).
    Knots(Knots),
}

impl Gear {
    /// Input displacement and gear ratio at output `x_out` \[m\], and R = −dGr/dx_in there.
    #[inline(always)]
    pub(crate) fn at(&self, x_out: f64) -> (Gearing, f64) {
        match *self {
            Gear::Sea => (gearing(Transmission::Sea, 0.0, 0.0, x_out), 0.0),
            Gear::Linear { g0, r } => (gearing(Transmission::Cvt, g0, r, x_out), r),
            Gear::Knots(ref k) => k.gearing(x_out),
        }
    }

    /// The output positions where the gear ratio's slope jumps (knots after the first).
    pub(crate) fn breaks(&self) -> &[f64] {
        match self {
            Gear::Knots(k) => k.breaks(),
            _ => &[],
        }
    }
}

impl Model {
    /// The constants of a design's parameters.
    pub(crate) fn new(p: &crate::Params) -> Model {
        let gear = match (p.transmission, p.knots_profile()) {
            (Transmission::Sea, _) => Gear::Sea,
            (Transmission::Cvt, None) => Gear::Linear { g0: p.g0, r: p.r },
            (Transmission::Cvt, Some(knots)) => Gear::Knots(knots),
        };
        Model {
            gear,
            k: p.spring_k,
            f0: p.stall_force,
            km: p.km,
            m2: p.m2,
            inv_m2: 1.0 / p.m2,
            m: p.body_mass,
            inv_m: 1.0 / p.body_mass,
            g: p.gravity,
            x_max: p.stroke,
        }
    }

    /// Step 1 of the scheme at state (x_u, v_u, x_b, v_b): the forces (eqs. 1–4, 11), the
    /// accelerations a_u = (F_act − F_in − m2·g)/m2 and a_b = F_out/M − g, and the ground-contact
    /// rule (while x_b ≤ 0, v_b ≤ 0 and a_b < 0: a_b = 0 and v_b = 0). Returns the sample and a_u.
    #[inline(always)]
    fn evaluate(&self, time: f64, x_u: f64, v_u: f64, x_b: f64, v_b: f64) -> (Sample, f64) {
        let (gear, _) = self.gear.at(x_b);
        let f_in = input_force(self.k, x_u, gear.x_in);
        let f_out = f_in / gear.gr;
        let f_act = self.f0 - self.km * v_u;
        let a_u = (f_act - f_in - self.m2 * self.g) * self.inv_m2;
        let mut a_body = f_out * self.inv_m - self.g;
        let mut v_body = v_b;
        if x_b <= 0.0 && v_b <= 0.0 && a_body < 0.0 {
            a_body = 0.0;
            v_body = 0.0;
        }
        let sample = Sample {
            time,
            x_u,
            v_u,
            x_in: gear.x_in,
            x_out: x_b,
            v_body,
            a_body,
            f_in,
            f_out,
            gr: gear.gr,
            f_act,
        };
        (sample, a_u)
    }
}

/// Runs one stroke, reporting every state and constraint reset to `recorder`.
pub fn simulate_with<R: Recorder>(design: &Design, recorder: &mut R) -> Outcome {
    let p = design.params();
    let model = Model::new(p);
    let dt = p.dt;
    let x_max = p.stroke;
    let n = design.max_steps();

    let (mut x_u, mut v_u, mut x_b, mut v_b) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let mut v_max = 0.0_f64;
    let mut peak_force = 0.0_f64;
    let mut peak_vu = 0.0_f64;

    for i in 0..n {
        // 1. Forces and accelerations from the current state, contact rule applied.
        let (sample, a_u) = model.evaluate(i as f64 * dt, x_u, v_u, x_b, v_b);
        if sample.v_body != v_b {
            recorder.stop(Stop::Ground, v_b);
        }
        v_b = sample.v_body;
        peak_force = peak_force.max(sample.f_out);
        recorder.state(&sample);

        // 2. Semi-implicit Euler: each velocity first, then its position.
        v_u += a_u * dt;
        x_u += v_u * dt;
        v_b += sample.a_body * dt;
        x_b += v_b * dt;
        // 3. Hard stop of the actuator.
        if x_u >= x_max {
            recorder.stop(Stop::HardStop, v_u);
            x_u = x_max;
            v_u = v_u.min(0.0);
        }
        // 4. The body cannot sink into the ground.
        x_b = x_b.max(0.0);
        // 5. Running maxima over every state (the lift-off state included).
        v_max = v_max.max(v_b);
        peak_vu = peak_vu.max(v_u);
        // 6. Lift-off.
        if x_b >= x_max {
            let steps = i + 1;
            let (last, _) = model.evaluate(steps as f64 * dt, x_u, v_u, x_b, v_b);
            recorder.state(&last);
            let t_liftoff = steps as f64 * dt;
            return Outcome::lifted(steps, t_liftoff, v_max, peak_force, peak_vu, p.gravity);
        }
    }
    let (last, _) = model.evaluate(n as f64 * dt, x_u, v_u, x_b, v_b);
    recorder.state(&last);
    Outcome::ended(n, &[x_u, v_u, x_b, v_b])
}
