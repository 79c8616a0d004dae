//! Parameters of one design, their names, units and allowed ranges, and validation.
//!
//! Every parameter has one name used everywhere: on the command line (`--set m2=0.01`), in sweep
//! files, and as a result column. [`Params`] holds raw values; [`Params::validate`] turns them into
//! a [`Design`], the only thing the integrator accepts, so an invalid design can never be stepped.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::ParamError;

/// What sits between the spring and the end-effector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Transmission {
    /// A continuously variable transmission, Gr(x_in) = G0 − R·x_in (paper eq. 2): the C-SEA.
    Cvt,
    /// No gearbox: x_in = x_out, Gr = 1 (the regular SEA).
    Sea,
}

impl Transmission {
    /// The name used on the command line, in sweep files and in result columns.
    pub fn name(self) -> &'static str {
        match self {
            Transmission::Cvt => "cvt",
            Transmission::Sea => "sea",
        }
    }

    /// Parses `cvt` or `sea`.
    pub fn parse(s: &str) -> Result<Self, ParamError> {
        match s {
            "cvt" => Ok(Transmission::Cvt),
            "sea" => Ok(Transmission::Sea),
            other => Err(ParamError::Invalid {
                name: "transmission",
                value: other.to_string(),
                allowed: "`cvt` or `sea`".to_string(),
            }),
        }
    }
}

impl fmt::Display for Transmission {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which integrator runs a stroke.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// The paper's semi-implicit Euler at fixed `dt` (MODEL.md), the default.
    Euler,
    /// Dormand–Prince 5(4) with error control (`rtol`, `atol`) and located events
    /// ([`crate::adaptive`]); `dt` is not used.
    Adaptive,
}

impl Integrator {
    /// The name used on the command line, in sweep files and in result columns.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Euler => "euler",
            Integrator::Adaptive => "adaptive",
        }
    }
}

impl fmt::Display for Integrator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The raw parameters of one design, in SI units. Defaults are MODEL.md's (Sun & Zhou, Sec. III-B).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Moving mass of the actuator, m2 \[kg\]. Default 0.010 (Simulations 1 and 2).
    pub m2: f64,
    /// Viscous damping coefficient of the motor, km \[N·s/m\] (eq. 11). Default 0 (ideal actuator).
    pub km: f64,
    /// Body mass M \[kg\]. Default 0.100.
    pub body_mass: f64,
    /// Spring constant k \[N/m\], from M·g·h = ½·k·x_max² (eq. 5). Default 49.05.
    pub spring_k: f64,
    /// Stroke length x_max \[m\]: the actuator's limit and the lift-off displacement. Default 0.2.
    pub stroke: f64,
    /// Motor stall force F0 \[N\] (eq. 11), equal to the full spring force k·x_max. Default 9.81.
    pub stall_force: f64,
    /// CVT gear ratio at x_in = 0, G0 \[-\] (eq. 2). Default 2.
    pub g0: f64,
    /// CVT slope R \[1/m\] (eq. 2). Default 9.9, just below the critical 10 (eq. 7).
    pub r: f64,
    /// Gravitational acceleration g \[m/s²\] on both masses. Default 9.81.
    pub gravity: f64,
    /// Time step \[s\] of the semi-implicit Euler integrator. Default 1e-4 (the paper's 0.1 ms).
    pub dt: f64,
    /// Longest simulated stroke \[s\]; a stroke that has not lifted off by then is `no_lift_off`.
    /// Default 1.0.
    pub horizon: f64,
    /// C-SEA (`cvt`) or SEA (`sea`). Default `cvt`.
    pub transmission: Transmission,
    /// `euler` (the paper's, default) or `adaptive`.
    pub integrator: Integrator,
    /// Relative tolerance of the adaptive integrator \[-\]. Default 1e-10.
    pub rtol: f64,
    /// Absolute tolerance of the adaptive integrator (m for positions, m/s for velocities).
    /// Default 1e-12.
    pub atol: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            m2: 0.010,
            km: 0.0,
            body_mass: 0.100,
            spring_k: 49.05,
            stroke: 0.2,
            stall_force: 9.81,
            g0: 2.0,
            r: 9.9,
            gravity: 9.81,
            dt: 1e-4,
            horizon: 1.0,
            transmission: Transmission::Cvt,
            integrator: Integrator::Euler,
            rtol: 1e-10,
            atol: 1e-12,
        }
    }
}

/// The name of one parameter. `ParamName::ALL` lists them in the order of result columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ParamName {
    M2,
    Km,
    BodyMass,
    SpringK,
    Stroke,
    StallForce,
    G0,
    R,
    Gravity,
    Dt,
    Horizon,
    Transmission,
    Integrator,
    Rtol,
    Atol,
}

/// The value of one parameter: a number, or the transmission kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamValue {
    Number(f64),
    Transmission(Transmission),
    Integrator(Integrator),
}

impl ParamValue {
    /// The text of a choice value (`cvt`, `sea`, `euler`, `adaptive`); None for a number.
    pub fn text(&self) -> Option<&'static str> {
        match self {
            ParamValue::Number(_) => None,
            ParamValue::Transmission(t) => Some(t.name()),
            ParamValue::Integrator(i) => Some(i.name()),
        }
    }
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Number(x) => write!(f, "{x}"),
            ParamValue::Transmission(t) => write!(f, "{t}"),
            ParamValue::Integrator(i) => write!(f, "{i}"),
        }
    }
}

impl ParamName {
    /// Every parameter, in the order used for result columns.
    pub const ALL: [ParamName; 15] = [
        ParamName::Transmission,
        ParamName::M2,
        ParamName::Km,
        ParamName::BodyMass,
        ParamName::SpringK,
        ParamName::Stroke,
        ParamName::StallForce,
        ParamName::G0,
        ParamName::R,
        ParamName::Gravity,
        ParamName::Dt,
        ParamName::Horizon,
        ParamName::Integrator,
        ParamName::Rtol,
        ParamName::Atol,
    ];

    /// The parameter's name as written on the CLI, in sweep files and as a column.
    pub fn as_str(self) -> &'static str {
        match self {
            ParamName::M2 => "m2",
            ParamName::Km => "km",
            ParamName::BodyMass => "body_mass",
            ParamName::SpringK => "spring_k",
            ParamName::Stroke => "stroke",
            ParamName::StallForce => "stall_force",
            ParamName::G0 => "g0",
            ParamName::R => "r",
            ParamName::Gravity => "gravity",
            ParamName::Dt => "dt",
            ParamName::Horizon => "horizon",
            ParamName::Transmission => "transmission",
            ParamName::Integrator => "integrator",
            ParamName::Rtol => "rtol",
            ParamName::Atol => "atol",
        }
    }

    /// The SI unit of the parameter (`-` for dimensionless, empty for the transmission kind).
    pub fn unit(self) -> &'static str {
        match self {
            ParamName::M2 | ParamName::BodyMass => "kg",
            ParamName::Km => "N·s/m",
            ParamName::SpringK => "N/m",
            ParamName::Stroke => "m",
            ParamName::StallForce => "N",
            ParamName::G0 => "-",
            ParamName::R => "1/m",
            ParamName::Gravity => "m/s²",
            ParamName::Dt | ParamName::Horizon => "s",
            ParamName::Transmission | ParamName::Integrator => "",
            ParamName::Rtol => "-",
            ParamName::Atol => "m or m/s",
        }
    }

    /// Looks a parameter up by name; the error lists the known names.
    pub fn parse(name: &str) -> Result<Self, ParamError> {
        ParamName::ALL.into_iter().find(|p| p.as_str() == name).ok_or_else(|| ParamError::Unknown {
            name: name.to_string(),
            known: ParamName::known_list(),
        })
    }

    /// The known names, comma separated, for error messages.
    pub fn known_list() -> String {
        ParamName::ALL.iter().map(|p| p.as_str()).collect::<Vec<_>>().join(", ")
    }

    /// Whether the parameter holds a number (all but `transmission` and `integrator`).
    pub fn is_numeric(self) -> bool {
        self.choices().is_empty()
    }

    /// The allowed values of a choice parameter (empty for a numeric one).
    pub fn choices(self) -> &'static [&'static str] {
        match self {
            ParamName::Transmission => &["cvt", "sea"],
            ParamName::Integrator => &["euler", "adaptive"],
            _ => &[],
        }
    }

    /// Parses a textual value for this parameter (a number, or `cvt`/`sea`). Range checks are
    /// [`Params::validate`]'s job.
    pub fn parse_value(self, text: &str) -> Result<ParamValue, ParamError> {
        if self == ParamName::Transmission {
            return Transmission::parse(text.trim()).map(ParamValue::Transmission);
        }
        if self == ParamName::Integrator {
            return match text.trim() {
                "euler" => Ok(ParamValue::Integrator(Integrator::Euler)),
                "adaptive" => Ok(ParamValue::Integrator(Integrator::Adaptive)),
                other => Err(ParamError::Invalid {
                    name: "integrator",
                    value: other.to_string(),
                    allowed: "`euler` or `adaptive`".to_string(),
                }),
            };
        }
        text.trim().parse::<f64>().map(ParamValue::Number).map_err(|_| ParamError::Invalid {
            name: self.as_str(),
            value: text.to_string(),
            allowed: format!("a number in {}", self.unit()),
        })
    }
}

impl fmt::Display for ParamName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Params {
    /// The value of one parameter.
    pub fn get(&self, name: ParamName) -> ParamValue {
        use ParamValue::Number as N;
        match name {
            ParamName::M2 => N(self.m2),
            ParamName::Km => N(self.km),
            ParamName::BodyMass => N(self.body_mass),
            ParamName::SpringK => N(self.spring_k),
            ParamName::Stroke => N(self.stroke),
            ParamName::StallForce => N(self.stall_force),
            ParamName::G0 => N(self.g0),
            ParamName::R => N(self.r),
            ParamName::Gravity => N(self.gravity),
            ParamName::Dt => N(self.dt),
            ParamName::Horizon => N(self.horizon),
            ParamName::Transmission => ParamValue::Transmission(self.transmission),
            ParamName::Integrator => ParamValue::Integrator(self.integrator),
            ParamName::Rtol => N(self.rtol),
            ParamName::Atol => N(self.atol),
        }
    }

    /// Sets one parameter. A number given for `transmission`, or a kind given for a numeric
    /// parameter, is an error naming both.
    pub fn set(&mut self, name: ParamName, value: ParamValue) -> Result<(), ParamError> {
        let wrong = |value: String| ParamError::Invalid {
            name: name.as_str(),
            value,
            allowed: if name.is_numeric() {
                format!("a number in {}", name.unit())
            } else {
                name.choices().iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(" or ")
            },
        };
        let x = match (name, value) {
            (ParamName::Transmission, ParamValue::Transmission(t)) => {
                self.transmission = t;
                return Ok(());
            }
            (ParamName::Integrator, ParamValue::Integrator(i)) => {
                self.integrator = i;
                return Ok(());
            }
            (_, ParamValue::Number(x)) if name.is_numeric() => x,
            (_, v) => return Err(wrong(v.to_string())),
        };
        let slot = match name {
            ParamName::M2 => &mut self.m2,
            ParamName::Km => &mut self.km,
            ParamName::BodyMass => &mut self.body_mass,
            ParamName::SpringK => &mut self.spring_k,
            ParamName::Stroke => &mut self.stroke,
            ParamName::StallForce => &mut self.stall_force,
            ParamName::G0 => &mut self.g0,
            ParamName::R => &mut self.r,
            ParamName::Gravity => &mut self.gravity,
            ParamName::Dt => &mut self.dt,
            ParamName::Horizon => &mut self.horizon,
            ParamName::Rtol => &mut self.rtol,
            ParamName::Atol => &mut self.atol,
            ParamName::Transmission | ParamName::Integrator => unreachable!("handled above"),
        };
        *slot = x;
        Ok(())
    }

    /// Parses `NAME=VALUE` (as given to `--set`) and applies it.
    pub fn set_assignment(&mut self, assignment: &str) -> Result<(), ParamError> {
        let (name, value) = assignment.split_once('=').ok_or_else(|| ParamError::Syntax {
            text: assignment.to_string(),
            expected: "NAME=VALUE, e.g. m2=0.01".to_string(),
        })?;
        let name = ParamName::parse(name.trim())?;
        let value = name.parse_value(value)?;
        self.set(name, value)
    }

    /// The largest CVT slope R \[1/m\] for which the gear ratio stays positive over the whole
    /// stroke: Gr(x_out) = sqrt(G0² − 2·R·x_out) > 0 on [0, x_max] ⇔ R < G0²/(2·x_max).
    pub fn r_limit(&self) -> f64 {
        self.g0 * self.g0 / (2.0 * self.stroke)
    }

    /// The critical gear ratio constant R_crit = k·G0/F0 (eq. 7): the slope at which the CVT's
    /// output force is constant in the kinematic case.
    pub fn r_critical(&self) -> f64 {
        self.spring_k * self.g0 / self.stall_force
    }

    /// Checks every parameter against its allowed range and returns a [`Design`] ready to step.
    ///
    /// Rejected: non-finite values; non-positive `m2`, `body_mass`, `spring_k`, `stroke`,
    /// `stall_force`, `dt`, `horizon`, `gravity`; negative `km`; `dt > horizon`; and for the CVT a
    /// non-positive `g0` or a slope `r ≥ g0²/(2·stroke)` (the gear ratio would reach zero inside
    /// the stroke). The SEA ignores `g0` and `r` but still requires them finite.
    pub fn validate(&self) -> Result<Design, ParamError> {
        for name in ParamName::ALL {
            if let ParamValue::Number(x) = self.get(name)
                && !x.is_finite()
            {
                return Err(invalid(name, x, "a finite number".to_string()));
            }
        }
        let positive = [
            (ParamName::M2, self.m2),
            (ParamName::BodyMass, self.body_mass),
            (ParamName::SpringK, self.spring_k),
            (ParamName::Stroke, self.stroke),
            (ParamName::StallForce, self.stall_force),
            (ParamName::Dt, self.dt),
            (ParamName::Horizon, self.horizon),
            (ParamName::Gravity, self.gravity),
            (ParamName::Rtol, self.rtol),
            (ParamName::Atol, self.atol),
        ];
        for (name, x) in positive {
            if x <= 0.0 {
                return Err(invalid(name, x, format!("> 0 {}", name.unit())));
            }
        }
        if self.km < 0.0 {
            return Err(invalid(ParamName::Km, self.km, ">= 0 N·s/m".to_string()));
        }
        if self.dt > self.horizon {
            return Err(invalid(
                ParamName::Dt,
                self.dt,
                format!("<= horizon = {} s", self.horizon),
            ));
        }
        let steps = (self.horizon / self.dt).round();
        if steps > u64::MAX as f64 / 2.0 {
            return Err(invalid(
                ParamName::Dt,
                self.dt,
                format!(
                    "large enough that horizon/dt fits in 2^63 steps (horizon {} s)",
                    self.horizon
                ),
            ));
        }
        if self.transmission == Transmission::Cvt {
            if self.g0 <= 0.0 {
                return Err(invalid(ParamName::G0, self.g0, "> 0 for the CVT".to_string()));
            }
            let limit = self.r_limit();
            if self.r >= limit {
                return Err(invalid(
                    ParamName::R,
                    self.r,
                    format!(
                        "< g0²/(2·stroke) = {limit} 1/m (with g0 = {}, stroke = {} m) so that the \
                         CVT gear ratio stays positive over the stroke",
                        self.g0, self.stroke
                    ),
                ));
            }
        }
        Ok(Design { params: *self, max_steps: steps as u64 })
    }
}

fn invalid(name: ParamName, value: f64, allowed: String) -> ParamError {
    ParamError::Invalid { name: name.as_str(), value: value.to_string(), allowed }
}

/// A validated design: the only input [`crate::simulate`] accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    params: Params,
    max_steps: u64,
}

impl Design {
    /// The parameters this design was validated from.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// N = round(horizon / dt): the most steps a stroke takes.
    pub fn max_steps(&self) -> u64 {
        self.max_steps
    }
}
