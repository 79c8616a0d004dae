//! The paper's cases and every number it prints, with where each is printed.
//!
//! These are data, not results: the engine's own numbers always come from [`crate::simulate`].

use crate::params::{Params, Transmission};

/// A number as printed in the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Printed {
    /// The printed value, in SI units (percentages as fractions are not used: see `unit`).
    pub value: f64,
    /// Decimals printed.
    pub decimals: u32,
    /// Where in the paper it is printed.
    pub source: &'static str,
}

impl Printed {
    const fn new(value: f64, decimals: u32, source: &'static str) -> Self {
        Printed { value, decimals, source }
    }

    /// One unit in the last printed place, e.g. 0.01 for 3.93.
    pub fn last_place(&self) -> f64 {
        10f64.powi(-(self.decimals as i32))
    }

    /// Whether `x` agrees with the printed value to the printed precision: within one unit in the
    /// last printed place. (The paper does not always round to nearest: docs/model.md's 3.9377 m/s is
    /// printed 3.93, and its heights come from the printed, not the simulated, v_max.)
    pub fn agrees(&self, x: f64) -> bool {
        (x - self.value).abs() < self.last_place()
    }
}

/// Simulation 1 (Sec. IV-A): ideal constant-force actuator, km = 0, m2 = 10 g.
pub fn simulation1(transmission: Transmission) -> Params {
    Params { transmission, km: 0.0, m2: 0.010, ..Params::default() }
}

/// Simulation 2 (Sec. IV-B): linear motor, km = 2 N·s/m (no-load velocity 4.905 m/s), m2 = 10 g.
pub fn simulation2(transmission: Transmission) -> Params {
    Params { transmission, km: 2.0, m2: 0.010, ..Params::default() }
}

/// One row of Table I: v_max, time to lift-off, height, peak force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableRow {
    pub v_max: Printed,
    /// Absent for the ideal scenario (printed "–").
    pub t_liftoff: Option<Printed>,
    pub height: Printed,
    pub peak_force: Printed,
}

/// Table I, "Ideal scenario": energy conservation, M·g·h = ½·k·x_max² = ½·M·v² (eq. 5).
pub const TABLE1_IDEAL: TableRow = TableRow {
    v_max: Printed::new(4.43, 2, "Table I, ideal"),
    t_liftoff: None,
    height: Printed::new(1.000, 3, "Table I, ideal"),
    peak_force: Printed::new(9.81, 2, "Table I, ideal"),
};

/// Table I, "C-SEA actuated".
pub const TABLE1_CSEA: TableRow = TableRow {
    v_max: Printed::new(3.93, 2, "Table I, C-SEA"),
    t_liftoff: Some(Printed::new(0.117, 3, "Table I, C-SEA")),
    height: Printed::new(0.787, 3, "Table I, C-SEA"),
    peak_force: Printed::new(4.91, 2, "Table I, C-SEA"),
};

/// Table I, "SEA actuated". Its peak force 9.81 N is the full spring force F0; a simulated stroke
/// compresses the spring to about 9.66 N (docs/model.md).
pub const TABLE1_SEA: TableRow = TableRow {
    v_max: Printed::new(3.97, 2, "Table I, SEA"),
    t_liftoff: Some(Printed::new(0.091, 3, "Table I, SEA")),
    height: Printed::new(0.803, 3, "Table I, SEA"),
    peak_force: Printed::new(9.81, 2, "Table I, SEA"),
};

/// Sec. IV-B: "the v_max achieved by C-SEA this time is 3.81 m/s".
pub const SIM2_CSEA_V_MAX: Printed = Printed::new(3.81, 2, "Sec. IV-B, C-SEA");
/// Sec. IV-B: "exceeding the 3.57 m/s of the SEA".
pub const SIM2_SEA_V_MAX: Printed = Printed::new(3.57, 2, "Sec. IV-B, SEA");
/// Sec. IV-A: "The maximum velocity reached by the actuator ... is a whopping 13.87 m/s".
pub const SIM1_PEAK_ACTUATOR_VELOCITY: Printed = Printed::new(13.87, 2, "Sec. IV-A, Fig. 3");
/// Sec. IV-A: the kinematic output force has "a peak value of 4.91N".
pub const FIG2_PEAK_OUTPUT_FORCE: Printed = Printed::new(4.91, 2, "Sec. IV-A, Fig. 2");
/// Sec. IV-A: "half of the peak input force of 9.81N".
pub const FIG2_PEAK_INPUT_FORCE: Printed = Printed::new(9.81, 2, "Sec. IV-A, Fig. 2");
/// Sec. IV-A: "a regular SEA would have produced 99.8% more peak ground reaction force" \[%\].
pub const SEA_MORE_PEAK_FORCE_PERCENT: Printed = Printed::new(99.8, 1, "Sec. IV-A");
/// Sec. IV-A: "while reducing the time duration by 22.1%" \[%\].
pub const SEA_SHORTER_STROKE_PERCENT: Printed = Printed::new(22.1, 1, "Sec. IV-A");

/// The ideal scenario of Table I in closed form (eq. 5), for the given parameters:
/// v = x_max·sqrt(k/M) \[m/s\], h = k·x_max²/(2·M·g) \[m\], peak force F = k·x_max \[N\].
pub fn ideal(params: &Params) -> (f64, f64, f64) {
    let v = params.stroke * (params.spring_k / params.body_mass).sqrt();
    let h =
        params.spring_k * params.stroke * params.stroke / (2.0 * params.body_mass * params.gravity);
    (v, h, params.spring_k * params.stroke)
}

/// Points of the Fig. 2 kinematic profile used for its peaks and figure.
pub const FIG2_POINTS: usize = 401;

/// One number of the paper next to this engine's value for it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Comparison {
    /// The case, e.g. "Sim. 1 C-SEA".
    pub case: &'static str,
    /// The quantity, with the output name where there is one, e.g. "v_max".
    pub quantity: &'static str,
    /// SI unit of the values (`%` for the percentage claims).
    pub unit: &'static str,
    /// The printed value.
    pub paper: f64,
    /// Decimals printed in the paper.
    pub paper_decimals: u32,
    /// Where it is printed.
    pub source: &'static str,
    /// This engine's value (docs/model.md's model, the given time step).
    pub engine: f64,
    /// engine − paper.
    pub difference: f64,
    /// Whether they agree to the paper's printed precision (see [`Printed::agrees`]).
    pub agrees: bool,
    /// What the two numbers are, where they are not the same thing.
    pub note: &'static str,
}

fn compare(
    case: &'static str,
    quantity: &'static str,
    unit: &'static str,
    printed: Printed,
    engine: f64,
    note: &'static str,
) -> Comparison {
    Comparison {
        case,
        quantity,
        unit,
        paper: printed.value,
        paper_decimals: printed.decimals,
        source: printed.source,
        engine,
        difference: engine - printed.value,
        agrees: printed.agrees(engine),
        note,
    }
}

/// The note of the rows that hold the paper's printed v_max against the take-off velocity.
const LIFTOFF_NOTE: &str = "paper printed v_max; its text defines the velocity at lift-off";

/// Every number of Table I, Simulation 2 and the Sec. IV-A claims, paper against engine: the
/// paper's printed v_max against the engine's v_max (what reproduces it) and against its
/// v_liftoff (what the paper's text defines, Sec. II).
///
/// `dt` is the time step of the strokes (the paper's is 1e-4 s). Strokes that do not lift off
/// (impossible with the paper's parameters and a positive dt of 1e-4 s or less) are an error.
pub fn table1_comparison(dt: f64) -> Result<Vec<Comparison>, crate::ParamError> {
    use crate::stroke::simulate;
    let run = |p: Params| -> Result<crate::LiftOff, crate::ParamError> {
        let design = Params { dt, ..p }.validate()?;
        simulate(&design).lift_off.ok_or(crate::ParamError::Invalid {
            name: "dt",
            value: dt.to_string(),
            allowed: "small enough for the paper's strokes to lift off within the horizon".into(),
        })
    };
    let c1 = run(simulation1(Transmission::Cvt))?;
    let s1 = run(simulation1(Transmission::Sea))?;
    let c2 = run(simulation2(Transmission::Cvt))?;
    let s2 = run(simulation2(Transmission::Sea))?;
    let (v, h, f) = ideal(&simulation1(Transmission::Sea));
    let profile = crate::kinematic::kinematic_profile(&Params::default(), FIG2_POINTS)?;
    let fig2_out = profile.iter().map(|p| p.f_out).fold(f64::MIN, f64::max);
    let fig2_in = profile.iter().map(|p| p.f_in).fold(f64::MIN, f64::max);
    let i = TABLE1_IDEAL;
    let (c, s) = (TABLE1_CSEA, TABLE1_SEA);
    let t = |row: TableRow| row.t_liftoff.expect("Table I prints the C-SEA and SEA times");
    Ok(vec![
        compare("Ideal", "v_max", "m/s", i.v_max, v, "closed form x_max·sqrt(k/M) (eq. 5)"),
        compare("Ideal", "height", "m", i.height, h, "closed form k·x_max²/(2·M·g) (eq. 5)"),
        compare("Ideal", "peak force", "N", i.peak_force, f, "F0 = k·x_max"),
        compare("Sim. 1 C-SEA", "v_max", "m/s", c.v_max, c1.v_max, ""),
        compare("Sim. 1 C-SEA", "t_liftoff", "s", t(c), c1.t_liftoff, ""),
        compare(
            "Sim. 1 C-SEA",
            "height",
            "m",
            c.height,
            c1.height,
            "paper: from its rounded v_max",
        ),
        compare("Sim. 1 C-SEA", "peak_output_force", "N", c.peak_force, c1.peak_output_force, ""),
        compare(
            "Sim. 1 C-SEA",
            "peak_actuator_velocity",
            "m/s",
            SIM1_PEAK_ACTUATOR_VELOCITY,
            c1.peak_actuator_velocity,
            "",
        ),
        compare("Sim. 1 C-SEA", "v_liftoff", "m/s", c.v_max, c1.v_liftoff, LIFTOFF_NOTE),
        compare("Sim. 1 SEA", "v_max", "m/s", s.v_max, s1.v_max, ""),
        compare("Sim. 1 SEA", "v_liftoff", "m/s", s.v_max, s1.v_liftoff, LIFTOFF_NOTE),
        compare("Sim. 1 SEA", "t_liftoff", "s", t(s), s1.t_liftoff, ""),
        compare("Sim. 1 SEA", "height", "m", s.height, s1.height, "paper: from its rounded v_max"),
        compare(
            "Sim. 1 SEA",
            "peak_output_force",
            "N",
            s.peak_force,
            s1.peak_output_force,
            "paper: F0 = k·x_max; engine: simulated peak F_out",
        ),
        compare("Sim. 2 C-SEA", "v_max", "m/s", SIM2_CSEA_V_MAX, c2.v_max, ""),
        compare("Sim. 2 C-SEA", "v_liftoff", "m/s", SIM2_CSEA_V_MAX, c2.v_liftoff, LIFTOFF_NOTE),
        compare("Sim. 2 SEA", "v_max", "m/s", SIM2_SEA_V_MAX, s2.v_max, ""),
        compare("Sim. 2 SEA", "v_liftoff", "m/s", SIM2_SEA_V_MAX, s2.v_liftoff, LIFTOFF_NOTE),
        compare(
            "Fig. 2",
            "peak F_out (kinematic)",
            "N",
            FIG2_PEAK_OUTPUT_FORCE,
            fig2_out,
            "max over the kinematic profile",
        ),
        compare(
            "Fig. 2",
            "peak F_in (kinematic)",
            "N",
            FIG2_PEAK_INPUT_FORCE,
            fig2_in,
            "max over the kinematic profile",
        ),
        compare(
            "Sim. 1",
            "SEA more peak force",
            "%",
            SEA_MORE_PEAK_FORCE_PERCENT,
            100.0 * (s1.peak_output_force / c1.peak_output_force - 1.0),
            "paper: 9.81/4.91 − 1 from its printed forces; engine: simulated peaks",
        ),
        compare(
            "Sim. 1",
            "SEA shorter stroke",
            "%",
            SEA_SHORTER_STROKE_PERCENT,
            100.0 * (1.0 - s1.t_liftoff / c1.t_liftoff),
            "1 − t_SEA/t_C-SEA",
        ),
    ])
}
