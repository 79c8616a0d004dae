//! One stroke: from rest on the ground to lift-off, by the paper's semi-implicit Euler method.
//!
//! State: actuator position and velocity (x_u, v_u), body position and velocity (x_b = x_out,
//! v_b). Each step of dt (docs/model.md, "Time stepping"):
//! 1. compute x_in, Gr, F_in, F_out, F_act, a_u, a_b from the current state, ground contact applied;
//! 2. v_u += a_u·dt; x_u += v_u·dt; v_b += a_b·dt; x_b += v_b·dt;
//! 3. hard stop: if x_u ≥ x_max then x_u = x_max and v_u = min(v_u, 0);
//! 4. x_b = max(x_b, 0);
//! 5. v_max = max(v_max, v_b);
//! 6. lift-off when x_b ≥ x_max: t_liftoff = steps·dt, and the stroke ends.
//!
//! With `contact = "unilateral"` (the default) the stroke also ends at step 1 of a state where
//! the body has left rest (x_b > 0) and the ground force F_out is ≤ 0: a foot cannot pull the
//! ground, so it leaves it there (take-off by ground force). That state is the lift-off state; it
//! adds no peak force (no step is taken from it), and `steps` and t_liftoff count the steps taken.
//! With `contact = "bilateral"` only step 6 ends a stroke (`docs/model.md`, "Take-off").
//!
//! At most N = round(horizon/dt) steps are taken; a lift-off on step N counts.

use serde::Serialize;

use crate::params::{Contact, Design, Transmission};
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
/// Each field is declared, with its unit and meaning, in [`OUTCOMES`].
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
    /// Body velocity at the lift-off state \[m/s\]: the take-off velocity, which the paper's text
    /// defines as its v_max (Sec. II).
    pub v_liftoff: f64,
    /// Jump height from the take-off velocity, v_liftoff²/(2g) \[m\] (eq. 5).
    pub height_liftoff: f64,
    /// Body position x_b at the lift-off state \[m\]: the stroke (or just past it) when the leg
    /// extended fully, less when the ground force ran out first.
    pub x_liftoff: f64,
}

/// One outcome of a stroke that lifted off: its name (the results column, the JSON key), its SI
/// unit, what it is, and how it is read off a [`LiftOff`].
#[derive(Debug, Clone, Copy)]
pub struct OutcomeColumn {
    pub name: &'static str,
    pub unit: &'static str,
    pub meaning: &'static str,
    pub get: fn(&LiftOff) -> f64,
}

/// Every outcome of a stroke that lifted off, in the order of result columns: the one
/// declaration from which the results schema, `csea stroke`'s text and JSON, the cube's columns,
/// the maps' axis titles and the README's outputs table are made.
pub const OUTCOMES: [OutcomeColumn; 8] = [
    OutcomeColumn {
        name: "v_max",
        unit: "m/s",
        meaning: "largest body velocity up to and including lift-off (the number the paper printed)",
        get: |l| l.v_max,
    },
    OutcomeColumn {
        name: "t_liftoff",
        unit: "s",
        meaning: "time of lift-off (Euler: steps·dt)",
        get: |l| l.t_liftoff,
    },
    OutcomeColumn { name: "height", unit: "m", meaning: "v_max²/(2g) (eq. 5)", get: |l| l.height },
    OutcomeColumn {
        name: "peak_output_force",
        unit: "N",
        meaning: "largest ground force F_out over the states in contact",
        get: |l| l.peak_output_force,
    },
    OutcomeColumn {
        name: "peak_actuator_velocity",
        unit: "m/s",
        meaning: "largest actuator velocity v_u, the lift-off state included",
        get: |l| l.peak_actuator_velocity,
    },
    OutcomeColumn {
        name: "v_liftoff",
        unit: "m/s",
        meaning: "body velocity at the lift-off state: the take-off velocity (the paper's definition)",
        get: |l| l.v_liftoff,
    },
    OutcomeColumn {
        name: "height_liftoff",
        unit: "m",
        meaning: "v_liftoff²/(2g): the height the jump reaches",
        get: |l| l.height_liftoff,
    },
    OutcomeColumn {
        name: "x_liftoff",
        unit: "m",
        meaning: "body position at the lift-off state (the stroke, or less where the ground force ran out first)",
        get: |l| l.x_liftoff,
    },
];

/// The counts every stroke has, lifted off or not, after the [`OUTCOMES`] in a results table:
/// (name, unit, meaning).
pub const COUNTS: [(&str, &str, &str); 3] = [
    ("steps", "–", "steps taken (Euler) or accepted (adaptive)"),
    ("status", "", "`lift_off`, `no_lift_off` (the horizon ran out) or `diverged`"),
    ("rhs_evals", "–", "evaluations of the model's forces"),
];

/// The outcome named `name`, if it is one of [`OUTCOMES`].
pub fn outcome_column(name: &str) -> Option<&'static OutcomeColumn> {
    OUTCOMES.iter().find(|c| c.name == name)
}

/// The outputs table of the README, made from [`OUTCOMES`] and [`COUNTS`]: name, unit, meaning.
pub fn outcomes_markdown_table() -> String {
    let mut s = String::from("| column | unit | meaning |\n|---|---|---|\n");
    let rows = OUTCOMES.iter().map(|c| (c.name, c.unit, c.meaning)).chain(COUNTS);
    for (name, unit, meaning) in rows {
        s.push_str(&format!("| `{name}` | {unit} | {meaning} |\n"));
    }
    s
}

/// Where and how fast the body left the ground: its state at the lift-off state (x_b, v_b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Leave {
    pub(crate) x_b: f64,
    pub(crate) v_b: f64,
}

/// The running maxima of a stroke: v_max, the peak output force and the peak actuator velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Peaks {
    pub(crate) v_max: f64,
    pub(crate) force: f64,
    pub(crate) v_u: f64,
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
    /// A stroke that lifted off after `steps` steps at `t_liftoff` \[s\] from the state `at`,
    /// with its maxima; its heights are v²/(2·g) (eq. 5) of v_max and of v_liftoff.
    pub(crate) fn lifted(
        steps: u64,
        t_liftoff: f64,
        at: Leave,
        peaks: Peaks,
        gravity: f64,
    ) -> Outcome {
        let height = |v: f64| v * v / (2.0 * gravity);
        Outcome {
            status: Status::LiftOff,
            steps,
            lift_off: Some(LiftOff {
                v_max: peaks.v_max,
                t_liftoff,
                height: height(peaks.v_max),
                peak_output_force: peaks.force,
                peak_actuator_velocity: peaks.v_u,
                v_liftoff: at.v_b,
                height_liftoff: height(at.v_b),
                x_liftoff: at.x_b,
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
    pub(crate) fn evaluate(
        &self,
        time: f64,
        x_u: f64,
        v_u: f64,
        x_b: f64,
        v_b: f64,
    ) -> (Sample, f64) {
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
    let unilateral = p.contact == Contact::Unilateral;

    for i in 0..n {
        // 1. Forces and accelerations from the current state, contact rule applied.
        let (sample, a_u) = model.evaluate(i as f64 * dt, x_u, v_u, x_b, v_b);
        // Take-off by ground force: the body has left rest and the foot would have to pull.
        if unilateral && x_b > 0.0 && sample.f_out <= 0.0 {
            recorder.state(&sample);
            let peaks = Peaks { v_max, force: peak_force, v_u: peak_vu };
            return Outcome::lifted(i, i as f64 * dt, Leave { x_b, v_b }, peaks, p.gravity);
        }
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
            let peaks = Peaks { v_max, force: peak_force, v_u: peak_vu };
            return Outcome::lifted(steps, t_liftoff, Leave { x_b, v_b }, peaks, p.gravity);
        }
    }
    let (last, _) = model.evaluate(n as f64 * dt, x_u, v_u, x_b, v_b);
    recorder.state(&last);
    Outcome::ended(n, &[x_u, v_u, x_b, v_b])
}
