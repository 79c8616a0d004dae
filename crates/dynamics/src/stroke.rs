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
//!
//! A real actuator (docs/model.md, "A real actuator"): the driver clamps F_act to ±`force_limit`
//! in step 1, the CVT passes on F_out = η·F_in/Gr (`cvt_efficiency`), and every step adds to the
//! energy budget ([`Sums`]): the motor's work F_act·Δx_u (x_u after the hard stop), F_act² for the
//! Joule heat, F_in·Δx_in for the CVT's loss, and v_u² where the hard stop takes a v_u > 0.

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
    /// The body's highest point above its crouched rest position, x_liftoff + v_liftoff²/(2g)
    /// \[m\] (eq. 5 from where the foot left): the jump a designer compares.
    pub apex_height: f64,
    /// The motor's mechanical work W = Σ F_act·Δx_u \[J\].
    pub motor_work: f64,
    /// The winding's Joule heat Σ F_act²/km·dt \[J\]; None where km = 0 (an ideal force source).
    pub joule_heat: Option<f64>,
    /// The supply's energy, motor_work + joule_heat \[J\]; None where km = 0.
    pub electrical_energy: Option<f64>,
    /// The energy the CVT dissipates, Σ (1 − η)·F_in·Δx_in \[J\]; None for the SEA.
    pub cvt_loss: Option<f64>,
    /// The actuator's kinetic energy lost at the hard stop, Σ ½·m2·v_u² \[J\].
    pub hard_stop_loss: f64,
    /// The spring's energy left at the lift-off state, ½·F_in²/k \[J\].
    pub spring_energy_liftoff: f64,
    /// The body's kinetic energy at take-off over the supply's energy, ½·M·v_liftoff² /
    /// electrical_energy \[-\]; None where km = 0.
    pub jump_efficiency: Option<f64>,
    /// The energy balance's residual at the lift-off state \[J\]: motor_work − the energy stored
    /// (spring, the actuator's and the body's kinetic and potential) − cvt_loss − hard_stop_loss;
    /// the integrator's error (docs/model.md, "A real actuator").
    pub energy_residual: f64,
}

/// One outcome of a stroke that lifted off: its name (the results column, the JSON key), its SI
/// unit, what it is, how it is read off a [`LiftOff`] (None where it is null), and how a results
/// file stores it.
#[derive(Debug, Clone, Copy)]
pub struct OutcomeColumn {
    pub name: &'static str,
    pub unit: &'static str,
    pub meaning: &'static str,
    pub get: fn(&LiftOff) -> Option<f64>,
    /// Whether a results file compresses the column (Snappy). Measured quantities whose low
    /// mantissa bits are noise are stored plain: on a 10^6-design grid of the Fig. 5 ranges v_max,
    /// height and peak_actuator_velocity came out larger compressed and peak_output_force only
    /// 3 % smaller; the other measured velocities, positions and energies are alike. t_liftoff, a
    /// multiple of dt, compresses.
    pub compressed: bool,
}

/// Every outcome of a stroke that lifted off, in the order of result columns: the one
/// declaration from which the results schema, `csea stroke`'s text and JSON, the cube's columns,
/// the maps' axis titles and the README's outputs table are made.
pub const OUTCOMES: [OutcomeColumn; 17] = [
    plain(
        "v_max",
        "m/s",
        "largest body velocity up to and including lift-off (the number the paper printed)",
        |l| Some(l.v_max),
    ),
    OutcomeColumn {
        name: "t_liftoff",
        unit: "s",
        meaning: "time of lift-off (Euler: steps·dt)",
        get: |l| Some(l.t_liftoff),
        compressed: true,
    },
    plain("height", "m", "v_max²/(2g) (eq. 5)", |l| Some(l.height)),
    plain("peak_output_force", "N", "largest ground force F_out over the states in contact", |l| {
        Some(l.peak_output_force)
    }),
    plain(
        "peak_actuator_velocity",
        "m/s",
        "largest actuator velocity v_u, the lift-off state included",
        |l| Some(l.peak_actuator_velocity),
    ),
    plain(
        "v_liftoff",
        "m/s",
        "body velocity at the lift-off state: the take-off velocity (the paper's definition)",
        |l| Some(l.v_liftoff),
    ),
    plain("height_liftoff", "m", "v_liftoff²/(2g): the rise after the foot leaves", |l| {
        Some(l.height_liftoff)
    }),
    plain(
        "x_liftoff",
        "m",
        "body position at the lift-off state (the stroke, or less where the ground force ran out first)",
        |l| Some(l.x_liftoff),
    ),
    plain(
        "apex_height",
        "m",
        "x_liftoff + v_liftoff²/(2g): the body's highest point above its crouched rest position",
        |l| Some(l.apex_height),
    ),
    plain("motor_work", "J", "the motor's mechanical work Σ F_act·Δx_u", |l| Some(l.motor_work)),
    plain("joule_heat", "J", "the winding's heat Σ F_act²/km·dt (null where km = 0)", |l| {
        l.joule_heat
    }),
    plain(
        "electrical_energy",
        "J",
        "motor_work + joule_heat: the supply's energy (null where km = 0)",
        |l| l.electrical_energy,
    ),
    plain(
        "cvt_loss",
        "J",
        "energy the CVT dissipates, Σ (1 − η)·F_in·Δx_in (null for the SEA)",
        |l| l.cvt_loss,
    ),
    plain(
        "hard_stop_loss",
        "J",
        "the actuator's kinetic energy lost at the hard stop, Σ ½·m2·v_u²",
        |l| Some(l.hard_stop_loss),
    ),
    plain(
        "spring_energy_liftoff",
        "J",
        "½·F_in²/k at the lift-off state: the spring's energy left behind",
        |l| Some(l.spring_energy_liftoff),
    ),
    plain(
        "jump_efficiency",
        "–",
        "½·M·v_liftoff² / electrical_energy (null where km = 0)",
        |l| l.jump_efficiency,
    ),
    plain(
        "energy_residual",
        "J",
        "motor_work − stored energy − cvt_loss − hard_stop_loss at lift-off: the integrator's error",
        |l| Some(l.energy_residual),
    ),
];

/// An outcome stored without compression (see [`OutcomeColumn::compressed`]).
const fn plain(
    name: &'static str,
    unit: &'static str,
    meaning: &'static str,
    get: fn(&LiftOff) -> Option<f64>,
) -> OutcomeColumn {
    OutcomeColumn { name, unit, meaning, get, compressed: false }
}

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

/// The lift-off state: the body's position and velocity (x_b, v_b), the actuator's (x_u, v_u),
/// and the spring force F_in there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Leave {
    pub(crate) x_b: f64,
    pub(crate) v_b: f64,
    pub(crate) x_u: f64,
    pub(crate) v_u: f64,
    pub(crate) f_in: f64,
}

/// The energy a stroke moved up to its lift-off state \[J\] (docs/model.md, "A real actuator"):
/// the motor's work, the winding's Joule heat (any number where km = 0: it is not reported), the
/// CVT's loss (0 for the SEA) and the hard stop's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Budget {
    pub(crate) motor_work: f64,
    pub(crate) joule_heat: f64,
    pub(crate) cvt_loss: f64,
    pub(crate) hard_stop_loss: f64,
}

/// The Euler scheme's running sums of the budget, each over the steps n → n+1 taken: W = Σ
/// F_act·(x_u,n+1 − x_u,n), Σ F_act², Σ F_in·(x_in,n+1 − x_in,n) and Σ v_u² over the hard stops
/// that set a v_u > 0 to 0; [`Sums::budget`] scales them (dt/km, 1 − η, ½·m2) once at the end.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Sums {
    pub(crate) work: f64,
    pub(crate) f_act_sq: f64,
    pub(crate) flow: f64,
    pub(crate) stop_sq: f64,
}

impl Sums {
    /// The budget of these sums for a design of parameters `p`.
    pub(crate) fn budget(&self, p: &crate::Params) -> Budget {
        let eta = p.transmission_efficiency();
        Budget {
            motor_work: self.work,
            joule_heat: self.f_act_sq * p.dt / p.km,
            cvt_loss: (1.0 - eta) * self.flow,
            hard_stop_loss: 0.5 * p.m2 * self.stop_sq,
        }
    }
}

/// The actuator force F_act = clamp(F0 − km·v_u, −F_lim, +F_lim) (eq. 11 behind a current-limited
/// driver) from `f` = F0 − km·v_u: two compares and selects, so a NaN passes through and an
/// infinite limit leaves every finite `f` as it is (the scalar kernel and the batched one share it).
#[inline(always)]
pub(crate) fn limit_force(f: f64, f_lim: f64) -> f64 {
    let f = if f > f_lim { f_lim } else { f };
    if f < -f_lim { -f_lim } else { f }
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
    /// A stroke of a design of parameters `p` that lifted off after `steps` steps at
    /// `t_liftoff` \[s\] from the state `at`, with its maxima and energy `budget`; its heights
    /// are v²/(2·g) (eq. 5) of v_max and of v_liftoff, the apex x_liftoff above the latter.
    pub(crate) fn lifted(
        steps: u64,
        t_liftoff: f64,
        at: Leave,
        peaks: Peaks,
        budget: Budget,
        p: &crate::Params,
    ) -> Outcome {
        let g = p.gravity;
        let height = |v: f64| v * v / (2.0 * g);
        let electric = p.km > 0.0;
        let sea = p.transmission == Transmission::Sea;
        let electrical_energy = budget.motor_work + budget.joule_heat;
        let kinetic = 0.5 * p.body_mass * at.v_b * at.v_b;
        let spring = 0.5 * at.f_in * at.f_in / p.spring_k;
        let stored = spring
            + 0.5 * p.m2 * at.v_u * at.v_u
            + p.m2 * g * at.x_u
            + kinetic
            + p.body_mass * g * at.x_b;
        let cvt_loss = if sea { 0.0 } else { budget.cvt_loss };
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
                apex_height: at.x_b + height(at.v_b),
                motor_work: budget.motor_work,
                joule_heat: electric.then_some(budget.joule_heat),
                electrical_energy: electric.then_some(electrical_energy),
                cvt_loss: (!sea).then_some(cvt_loss),
                hard_stop_loss: budget.hard_stop_loss,
                spring_energy_liftoff: spring,
                jump_efficiency: electric.then(|| kinetic / electrical_energy),
                energy_residual: budget.motor_work - stored - cvt_loss - budget.hard_stop_loss,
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
    /// Output (ground reaction) force F_out = η·F_in/Gr \[N\] (eq. 4, the CVT's efficiency η).
    #[serde(rename = "F_out")]
    pub f_out: f64,
    /// Gear ratio \[-\] (eq. 2).
    #[serde(rename = "Gr")]
    pub gr: f64,
    /// Actuator force F_act = clamp(F0 − km·v_u, ±F_lim) \[N\] (eq. 11, the driver's limit).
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
    /// The driver's force limit F_lim (+∞: none).
    pub(crate) f_lim: f64,
    /// The CVT's efficiency η (1 for the SEA).
    pub(crate) eta: f64,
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
            f_lim: p.force_limit,
            eta: p.transmission_efficiency(),
            m2: p.m2,
            inv_m2: 1.0 / p.m2,
            m: p.body_mass,
            inv_m: 1.0 / p.body_mass,
            g: p.gravity,
            x_max: p.stroke,
        }
    }

    /// The actuator force at actuator velocity `v_u`: F0 − km·v_u (eq. 11) clamped to ±F_lim.
    #[inline(always)]
    pub(crate) fn actuator_force(&self, v_u: f64) -> f64 {
        limit_force(self.f0 - self.km * v_u, self.f_lim)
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
        let f_out = self.eta * f_in / gear.gr;
        let f_act = self.actuator_force(v_u);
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
    let mut sums = Sums::default();
    // F_in and x_in of the state before (the budget's flow through the CVT over the step to this
    // one); none before the first step.
    let mut before: Option<(f64, f64)> = None;
    let flow = |sums: &mut Sums, s: &Sample, before: &mut Option<(f64, f64)>| {
        if let Some((f_in, x_in)) = *before {
            sums.flow += f_in * (s.x_in - x_in);
        }
        *before = Some((s.f_in, s.x_in));
    };

    for i in 0..n {
        // 1. Forces and accelerations from the current state, contact rule applied.
        let (sample, a_u) = model.evaluate(i as f64 * dt, x_u, v_u, x_b, v_b);
        flow(&mut sums, &sample, &mut before);
        // Take-off by ground force: the body has left rest and the foot would have to pull.
        if unilateral && x_b > 0.0 && sample.f_out <= 0.0 {
            recorder.state(&sample);
            let peaks = Peaks { v_max, force: peak_force, v_u: peak_vu };
            let at = Leave { x_b, v_b, x_u, v_u, f_in: sample.f_in };
            return Outcome::lifted(i, i as f64 * dt, at, peaks, sums.budget(p), p);
        }
        if sample.v_body != v_b {
            recorder.stop(Stop::Ground, v_b);
        }
        v_b = sample.v_body;
        peak_force = peak_force.max(sample.f_out);
        recorder.state(&sample);

        // 2. Semi-implicit Euler: each velocity first, then its position.
        let x_u_before = x_u;
        v_u += a_u * dt;
        x_u += v_u * dt;
        v_b += sample.a_body * dt;
        x_b += v_b * dt;
        // 3. Hard stop of the actuator (the kinetic energy it takes, into the budget).
        if x_u >= x_max {
            recorder.stop(Stop::HardStop, v_u);
            if v_u > 0.0 {
                sums.stop_sq += v_u * v_u;
            }
            x_u = x_max;
            v_u = v_u.min(0.0);
        }
        // 4. The body cannot sink into the ground.
        x_b = x_b.max(0.0);
        // 5. Running maxima over every state (the lift-off state included), and the budget.
        v_max = v_max.max(v_b);
        peak_vu = peak_vu.max(v_u);
        sums.work += sample.f_act * (x_u - x_u_before);
        sums.f_act_sq += sample.f_act * sample.f_act;
        // 6. Lift-off.
        if x_b >= x_max {
            let steps = i + 1;
            let (last, _) = model.evaluate(steps as f64 * dt, x_u, v_u, x_b, v_b);
            flow(&mut sums, &last, &mut before);
            recorder.state(&last);
            let t_liftoff = steps as f64 * dt;
            let peaks = Peaks { v_max, force: peak_force, v_u: peak_vu };
            let at = Leave { x_b, v_b, x_u, v_u, f_in: last.f_in };
            return Outcome::lifted(steps, t_liftoff, at, peaks, sums.budget(p), p);
        }
    }
    let (last, _) = model.evaluate(n as f64 * dt, x_u, v_u, x_b, v_b);
    recorder.state(&last);
    Outcome::ended(n, &[x_u, v_u, x_b, v_b])
}
