//! Parameters of one design, their names, units and allowed ranges, and validation.
//!
//! Every parameter has one name used everywhere: on the command line (`--set m2=0.01`), in sweep
//! files, and as a result column. [`Params`] holds raw values; [`Params::validate`] turns them into
//! a [`Design`], the only thing the integrator accepts, so an invalid design can never be stepped.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::ParamError;
pub use crate::transmission::Transmission;
use crate::transmission::{Knots, MAX_KNOTS, knots_valid};

/// The shape of the CVT's gear ratio along its input travel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    /// The paper's straight line, Gr = G0 − R·x_in (eq. 2), the default.
    Linear,
    /// Piecewise linear through the gear ratios `gr_0` … `gr_{K−1}` at K evenly spaced input
    /// positions ([`crate::transmission::Knots`]).
    Knots,
}

impl Profile {
    /// The name used on the command line, in sweep files and in result columns.
    pub fn name(self) -> &'static str {
        match self {
            Profile::Linear => "linear",
            Profile::Knots => "knots",
        }
    }
}

impl fmt::Display for Profile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which integrator runs a stroke.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// The paper's semi-implicit Euler at fixed `dt` (docs/model.md), the default.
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

/// How the foot meets the ground during a stroke: whether it can pull (the take-off rule of
/// `docs/model.md`, "Take-off").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Contact {
    /// A foot can only push: the stroke also ends (take-off) at the first state, once the body has
    /// left rest (x_b > 0), whose ground force F_out is ≤ 0. The default.
    Unilateral,
    /// The foot stays down until the leg is fully extended (x_b ≥ x_max), pulling the ground where
    /// F_out < 0: the reference specification's original rule, which reproduces the paper.
    Bilateral,
}

impl Contact {
    /// The name used on the command line, in sweep files and in result columns.
    pub fn name(self) -> &'static str {
        match self {
            Contact::Unilateral => "unilateral",
            Contact::Bilateral => "bilateral",
        }
    }
}

impl fmt::Display for Contact {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A parameter's value type: a number, or one of the choice enums.
pub trait ParamType: Copy {
    /// The allowed texts of a choice type (empty for a number).
    const CHOICES: &'static [&'static str];
    fn into_value(self) -> ParamValue;
    fn from_value(value: ParamValue) -> Option<Self>;
}

impl ParamType for f64 {
    const CHOICES: &'static [&'static str] = &[];
    fn into_value(self) -> ParamValue {
        ParamValue::Number(self)
    }
    fn from_value(value: ParamValue) -> Option<Self> {
        if let ParamValue::Number(x) = value { Some(x) } else { None }
    }
}

impl ParamType for Transmission {
    const CHOICES: &'static [&'static str] = &["cvt", "sea"];
    fn into_value(self) -> ParamValue {
        ParamValue::Transmission(self)
    }
    fn from_value(value: ParamValue) -> Option<Self> {
        if let ParamValue::Transmission(t) = value { Some(t) } else { None }
    }
}

impl ParamType for Profile {
    const CHOICES: &'static [&'static str] = &["linear", "knots"];
    fn into_value(self) -> ParamValue {
        ParamValue::Profile(self)
    }
    fn from_value(value: ParamValue) -> Option<Self> {
        if let ParamValue::Profile(p) = value { Some(p) } else { None }
    }
}

impl ParamType for Integrator {
    const CHOICES: &'static [&'static str] = &["euler", "adaptive"];
    fn into_value(self) -> ParamValue {
        ParamValue::Integrator(self)
    }
    fn from_value(value: ParamValue) -> Option<Self> {
        if let ParamValue::Integrator(i) = value { Some(i) } else { None }
    }
}

impl ParamType for Contact {
    const CHOICES: &'static [&'static str] = &["unilateral", "bilateral"];
    fn into_value(self) -> ParamValue {
        ParamValue::Contact(self)
    }
    fn from_value(value: ParamValue) -> Option<Self> {
        if let ParamValue::Contact(c) = value { Some(c) } else { None }
    }
}

/// The range check [`Params::validate`] applies to a number (besides being finite, and the rules
/// that couple parameters: `dt ≤ horizon`, the CVT's `g0` and `r`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Check {
    /// > 0.
    Positive,
    /// ≥ 0.
    NonNegative,
    /// Any finite value (or a choice).
    Any,
}

/// Declares every parameter once: its `Params` field and type, its `ParamName`, the name used on
/// the CLI, in sweep files and as a column, its SI unit, its default (docs/model.md), its range check,
/// what is allowed (for documents and help), and its meaning. Everything else — `Params` access,
/// `ParamName::ALL` (in result-column order), parsing, validation messages, CLI help and the
/// README's parameter table ([`markdown_table`]) — comes from here.
macro_rules! parameters {
    ($(
        $(#[$attr:meta])*
        $variant:ident $field:ident: $ty:ty = $default:expr,
            $name:literal, $unit:literal, $check:ident, $allowed:literal, $meaning:literal;
    )*) => {
        /// The raw parameters of one design, in SI units. Defaults are docs/model.md's (Sun & Zhou,
        /// Sec. III-B). Two `Params` are equal when every parameter is, unset (NaN) knot
        /// parameters included.
        #[derive(Debug, Clone, Copy, Serialize, Deserialize)]
        pub struct Params {
            $( $(#[$attr])* pub $field: $ty, )*
        }

        impl Default for Params {
            fn default() -> Self {
                Params { $( $field: $default, )* }
            }
        }

        /// The name of one parameter. `ParamName::ALL` lists them in the order of result columns.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum ParamName { $( $variant, )* }

        impl ParamName {
            /// Every parameter, in the order used for result columns.
            pub const ALL: [ParamName; [$( stringify!($variant) ),*].len()] =
                [ $( ParamName::$variant, )* ];

            /// The parameter's name as written on the CLI, in sweep files and as a column.
            pub fn as_str(self) -> &'static str {
                match self { $( ParamName::$variant => $name, )* }
            }

            /// The SI unit of the parameter (`–` for dimensionless, empty for a choice).
            pub fn unit(self) -> &'static str {
                match self { $( ParamName::$variant => $unit, )* }
            }

            /// What the parameter is, in a few words.
            pub fn meaning(self) -> &'static str {
                match self { $( ParamName::$variant => $meaning, )* }
            }

            /// The allowed values, as documents and help show them.
            pub fn allowed(self) -> &'static str {
                match self { $( ParamName::$variant => $allowed, )* }
            }

            /// The range check of a number.
            pub fn check(self) -> Check {
                match self { $( ParamName::$variant => Check::$check, )* }
            }

            /// The allowed values of a choice parameter (empty for a numeric one).
            pub fn choices(self) -> &'static [&'static str] {
                match self { $( ParamName::$variant => <$ty as ParamType>::CHOICES, )* }
            }
        }

        impl Params {
            /// Every number's own range check ([`check_number`]), one parameter after another
            /// (no dispatch by name: this runs for every design).
            fn check_numbers(&self) -> Result<(), ParamError> {
                $( check_number(ParamName::$variant, Check::$check, self.$field.into_value())?; )*
                Ok(())
            }

            /// The value of one parameter.
            pub fn get(&self, name: ParamName) -> ParamValue {
                match name { $( ParamName::$variant => self.$field.into_value(), )* }
            }

            /// Sets one parameter. A number given for a choice, or a choice given for a numeric
            /// parameter, is an error naming both.
            pub fn set(&mut self, name: ParamName, value: ParamValue) -> Result<(), ParamError> {
                match name {
                    $( ParamName::$variant => {
                        self.$field = <$ty as ParamType>::from_value(value)
                            .ok_or_else(|| wrong_kind(name, value))?;
                    } )*
                }
                Ok(())
            }
        }
    };
}

parameters! {
    /// C-SEA (`cvt`) or SEA (`sea`). Default `cvt`.
    Transmission transmission: Transmission = Transmission::Cvt,
        "transmission", "", Any, "`cvt`, `sea`", "`cvt` (C-SEA) or `sea`";
    /// Moving mass of the actuator, m2 \[kg\]. Default 0.010 (Simulations 1 and 2).
    M2 m2: f64 = 0.010, "m2", "kg", Positive, "> 0", "moving mass of the actuator";
    /// Viscous damping coefficient of the motor, km \[N·s/m\] (eq. 11). Default 0 (ideal actuator).
    Km km: f64 = 0.0, "km", "N·s/m", NonNegative, "≥ 0", "motor viscous damping (F = F0 − km·v)";
    /// Body mass M \[kg\]. Default 0.100.
    BodyMass body_mass: f64 = 0.100, "body_mass", "kg", Positive, "> 0", "body mass M";
    /// Spring constant k \[N/m\], from M·g·h = ½·k·x_max² (eq. 5). Default 49.05.
    SpringK spring_k: f64 = 49.05, "spring_k", "N/m", Positive, "> 0", "spring constant k";
    /// Stroke length x_max \[m\]: the actuator's limit and the lift-off displacement. Default 0.2.
    Stroke stroke: f64 = 0.2, "stroke", "m", Positive, "> 0", "stroke length x_max";
    /// Motor stall force F0 \[N\] (eq. 11), equal to the full spring force k·x_max. Default 9.81.
    StallForce stall_force: f64 = 9.81, "stall_force", "N", Positive, "> 0", "motor stall force F0";
    /// The driver's force limit F_lim \[N\]: F_act = clamp(F0 − km·v_u, −F_lim, +F_lim) (a current
    /// limit I_max of a motor of force constant k_e: F_lim = k_e·I_max). Default +∞ (the paper's
    /// ideal driver).
    ForceLimit force_limit: f64 = f64::INFINITY, "force_limit", "N", Positive, "> 0 (inf: none)",
        "driver force limit F_lim: F_act = clamp(F0 − km·v, ±F_lim)";
    /// CVT gear ratio at x_in = 0, G0 \[-\] (eq. 2). Default 2.
    G0 g0: f64 = 2.0, "g0", "–", Any, "> 0 (CVT)", "CVT gear ratio at x_in = 0";
    /// CVT slope R \[1/m\] (eq. 2). Default 9.9, just below the critical 10 (eq. 7).
    R r: f64 = 9.9, "r", "1/m", Any, "< g0²/(2·stroke) (CVT); any sign", "CVT slope R";
    /// Efficiency η of the CVT \[-\]: F_out = η·F_in/Gr, the kinematics (eqs. 2–4) unchanged.
    /// Default 1 (the paper's lossless gearbox).
    CvtEfficiency cvt_efficiency: f64 = 1.0, "cvt_efficiency", "–", Positive, "> 0, ≤ 1 (CVT)",
        "CVT efficiency η: F_out = η·F_in/Gr";
    /// Shape of the CVT's gear ratio: `linear` (eq. 2, `g0` and `r`) or `knots` (`knots`, `gr_j`).
    Profile profile: Profile = Profile::Linear,
        "profile", "", Any, "`linear`, `knots`", "CVT gear-ratio shape: `linear` (g0, r) or `knots` (gr_j)";
    /// Number of knots K of a `knots` profile (2 ≤ K ≤ 8); unset (NaN) with `linear`.
    Knots knots: f64 = f64::NAN, "knots", "–", Any, "integer 2 … 8 (profile = knots)",
        "knots K of a `knots` profile";
    /// Gear ratio at knot 0, x_in = 0·stroke/(knots − 1) \[-\] (`profile = "knots"`, 0 < knots).
    Gr0 gr_0: f64 = f64::NAN, "gr_0", "–", Any, "> 0 (knots > 0)", "gear ratio at knot 0";
    /// Gear ratio at knot 1, x_in = 1·stroke/(knots − 1) \[-\] (`profile = "knots"`, 1 < knots).
    Gr1 gr_1: f64 = f64::NAN, "gr_1", "–", Any, "> 0 (knots > 1)", "gear ratio at knot 1";
    /// Gear ratio at knot 2, x_in = 2·stroke/(knots − 1) \[-\] (`profile = "knots"`, 2 < knots).
    Gr2 gr_2: f64 = f64::NAN, "gr_2", "–", Any, "> 0 (knots > 2)", "gear ratio at knot 2";
    /// Gear ratio at knot 3, x_in = 3·stroke/(knots − 1) \[-\] (`profile = "knots"`, 3 < knots).
    Gr3 gr_3: f64 = f64::NAN, "gr_3", "–", Any, "> 0 (knots > 3)", "gear ratio at knot 3";
    /// Gear ratio at knot 4, x_in = 4·stroke/(knots − 1) \[-\] (`profile = "knots"`, 4 < knots).
    Gr4 gr_4: f64 = f64::NAN, "gr_4", "–", Any, "> 0 (knots > 4)", "gear ratio at knot 4";
    /// Gear ratio at knot 5, x_in = 5·stroke/(knots − 1) \[-\] (`profile = "knots"`, 5 < knots).
    Gr5 gr_5: f64 = f64::NAN, "gr_5", "–", Any, "> 0 (knots > 5)", "gear ratio at knot 5";
    /// Gear ratio at knot 6, x_in = 6·stroke/(knots − 1) \[-\] (`profile = "knots"`, 6 < knots).
    Gr6 gr_6: f64 = f64::NAN, "gr_6", "–", Any, "> 0 (knots > 6)", "gear ratio at knot 6";
    /// Gear ratio at knot 7, x_in = 7·stroke/(knots − 1) \[-\] (`profile = "knots"`, 7 < knots).
    Gr7 gr_7: f64 = f64::NAN, "gr_7", "–", Any, "> 0 (knots > 7)", "gear ratio at knot 7";
    /// Gravitational acceleration g \[m/s²\] on both masses. Default 9.81.
    Gravity gravity: f64 = 9.81, "gravity", "m/s²", Positive, "> 0", "g";
    /// Time step \[s\] of the semi-implicit Euler integrator. Default 1e-4 (the paper's 0.1 ms).
    Dt dt: f64 = 1e-4, "dt", "s", Positive, "> 0, ≤ horizon", "time step";
    /// Longest simulated stroke \[s\]; a stroke that has not lifted off by then is `no_lift_off`.
    /// Default 1.0.
    Horizon horizon: f64 = 1.0, "horizon", "s", Positive, "> 0", "longest stroke simulated";
    /// `unilateral` (default: the foot can only push, take-off where the ground force ends) or
    /// `bilateral` (the foot stays down until x_b = x_max).
    Contact contact: Contact = Contact::Unilateral,
        "contact", "", Any, "`unilateral`, `bilateral`",
        "`unilateral` (take-off where F_out reaches 0 or at x_max) or `bilateral` (only at x_max)";
    /// `euler` (the paper's, default) or `adaptive`.
    Integrator integrator: Integrator = Integrator::Euler,
        "integrator", "", Any, "`euler`, `adaptive`",
        "`euler` (the paper's semi-implicit Euler at `dt`) or `adaptive` (Dormand–Prince 5(4), events located)";
    /// Relative tolerance of the adaptive integrator \[-\]. Default 1e-10.
    Rtol rtol: f64 = 1e-10, "rtol", "–", Positive, "> 0", "relative tolerance of `adaptive`";
    /// Absolute tolerance of the adaptive integrator (m for positions, m/s for velocities).
    /// Default 1e-12.
    Atol atol: f64 = 1e-12, "atol", "m or m/s", Positive, "> 0", "absolute tolerance of `adaptive`";
}

impl Params {
    /// Whether parameter `name` applies to this design: all do, but an SEA has no CVT to shape
    /// ([`ParamName::cvt_only`]).
    pub fn applies(&self, name: ParamName) -> bool {
        !(self.transmission == Transmission::Sea && name.cvt_only())
    }
}

impl PartialEq for Params {
    fn eq(&self, other: &Params) -> bool {
        ParamName::ALL.into_iter().all(|n| match (self.get(n), other.get(n)) {
            (ParamValue::Number(a), ParamValue::Number(b)) => a == b || (a.is_nan() && b.is_nan()),
            (a, b) => a == b,
        })
    }
}

/// The value of one parameter: a number, or one of the choices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamValue {
    Number(f64),
    Transmission(Transmission),
    Integrator(Integrator),
    Profile(Profile),
    Contact(Contact),
}

impl ParamValue {
    /// The text of a choice value (`cvt`, `sea`, `euler`, `adaptive`); None for a number.
    pub fn text(&self) -> Option<&'static str> {
        match self {
            ParamValue::Number(_) => None,
            ParamValue::Transmission(t) => Some(t.name()),
            ParamValue::Integrator(i) => Some(i.name()),
            ParamValue::Profile(p) => Some(p.name()),
            ParamValue::Contact(c) => Some(c.name()),
        }
    }
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Number(x) => write!(f, "{x}"),
            ParamValue::Transmission(t) => write!(f, "{t}"),
            ParamValue::Integrator(i) => write!(f, "{i}"),
            ParamValue::Profile(p) => write!(f, "{p}"),
            ParamValue::Contact(c) => write!(f, "{c}"),
        }
    }
}

fn wrong_kind(name: ParamName, value: ParamValue) -> ParamError {
    ParamError::Invalid { name: name.as_str(), value: value.to_string(), allowed: name.expected() }
}

impl ParamName {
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

    /// Whether the parameter holds a number (all but the choices).
    pub fn is_numeric(self) -> bool {
        self.choices().is_empty()
    }

    /// Whether the parameter belongs to the CVT only (its gear ratio: `g0`, `r`, `profile`,
    /// `knots`, `gr_j`; its efficiency), and so means nothing for an SEA design.
    pub fn cvt_only(self) -> bool {
        use ParamName::*;
        matches!(
            self,
            G0 | R
                | CvtEfficiency
                | Profile
                | Knots
                | Gr0
                | Gr1
                | Gr2
                | Gr3
                | Gr4
                | Gr5
                | Gr6
                | Gr7
        )
    }

    /// What a value must look like: `a number in UNIT`, or the choices.
    fn expected(self) -> String {
        if self.is_numeric() {
            format!("a number in {}", self.unit())
        } else {
            self.choices().iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(" or ")
        }
    }

    /// Parses a textual value for this parameter (a number, or one of its choices). Range checks
    /// are [`Params::validate`]'s job.
    pub fn parse_value(self, text: &str) -> Result<ParamValue, ParamError> {
        let invalid = || ParamError::Invalid {
            name: self.as_str(),
            value: text.to_string(),
            allowed: self.expected(),
        };
        match self {
            ParamName::Transmission => match text.trim() {
                "cvt" => Ok(ParamValue::Transmission(Transmission::Cvt)),
                "sea" => Ok(ParamValue::Transmission(Transmission::Sea)),
                _ => Err(invalid()),
            },
            ParamName::Profile => match text.trim() {
                "linear" => Ok(ParamValue::Profile(Profile::Linear)),
                "knots" => Ok(ParamValue::Profile(Profile::Knots)),
                _ => Err(invalid()),
            },
            ParamName::Contact => match text.trim() {
                "unilateral" => Ok(ParamValue::Contact(Contact::Unilateral)),
                "bilateral" => Ok(ParamValue::Contact(Contact::Bilateral)),
                _ => Err(invalid()),
            },
            ParamName::Integrator => match text.trim() {
                "euler" => Ok(ParamValue::Integrator(Integrator::Euler)),
                "adaptive" => Ok(ParamValue::Integrator(Integrator::Adaptive)),
                _ => Err(invalid()),
            },
            _ => text.trim().parse::<f64>().map(ParamValue::Number).map_err(|_| invalid()),
        }
    }

    /// The default value, as the parameter table shows it.
    pub fn default_text(self) -> String {
        match Params::default().get(self) {
            ParamValue::Number(x) if x.is_nan() => "unset".to_string(),
            ParamValue::Number(x) if x != 0.0 && x.abs() < 1e-3 => format!("{x:e}"),
            v @ ParamValue::Number(_) => v.to_string(),
            v => format!("`{v}`"),
        }
    }
}

impl fmt::Display for ParamName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The parameter table of the README (and of `csea stroke --help`), made from the declarations:
/// name, meaning, unit, default, allowed.
pub fn markdown_table() -> String {
    let mut s = String::from(
        "| name | meaning | unit | default (docs/model.md) | allowed |\n|---|---|---|---|---|\n",
    );
    for n in ParamName::ALL {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} |\n",
            n.as_str(),
            n.meaning(),
            n.unit(),
            n.default_text(),
            n.allowed()
        ));
    }
    s
}

/// A parameter assignment `NAME=VALUE` (as given to `--set`), parsed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assignment {
    pub name: ParamName,
    pub value: ParamValue,
}

impl std::str::FromStr for Assignment {
    type Err = ParamError;

    fn from_str(text: &str) -> Result<Assignment, ParamError> {
        let (name, value) = text.split_once('=').ok_or_else(|| ParamError::Syntax {
            text: text.to_string(),
            expected: "NAME=VALUE, e.g. m2=0.01".to_string(),
        })?;
        let name = ParamName::parse(name.trim())?;
        Ok(Assignment { name, value: name.parse_value(value)? })
    }
}

impl Params {
    /// Parses `NAME=VALUE` (as given to `--set`) and applies it.
    pub fn set_assignment(&mut self, assignment: &str) -> Result<(), ParamError> {
        let a: Assignment = assignment.parse()?;
        self.set(a.name, a.value)
    }

    /// The largest CVT slope R \[1/m\] for which the gear ratio stays positive over the whole
    /// stroke: Gr(x_out) = sqrt(G0² − 2·R·x_out) > 0 on [0, x_max] ⇔ R < G0²/(2·x_max).
    pub fn r_limit(&self) -> f64 {
        self.g0 * self.g0 / (2.0 * self.stroke)
    }

    /// The share of the power the transmission passes on: the CVT's `cvt_efficiency` η, 1 for the
    /// SEA (no gearbox).
    pub fn transmission_efficiency(&self) -> f64 {
        match self.transmission {
            Transmission::Sea => 1.0,
            Transmission::Cvt => self.cvt_efficiency,
        }
    }

    /// The critical gear ratio constant R_crit = k·G0/F0 (eq. 7): the slope at which the CVT's
    /// output force is constant in the kinematic case.
    pub fn r_critical(&self) -> f64 {
        self.spring_k * self.g0 / self.stall_force
    }

    /// Checks every parameter against its allowed range and returns a [`Design`] ready to step.
    ///
    /// Rejected: non-finite values (but `force_limit = inf`, no limit); non-positive `m2`,
    /// `body_mass`, `spring_k`, `stroke`, `stall_force`, `force_limit`, `cvt_efficiency`, `dt`,
    /// `horizon`, `gravity`; `cvt_efficiency > 1`; negative `km`; `dt > horizon`; and for the CVT a
    /// non-positive `g0` or a slope `r ≥ g0²/(2·stroke)` (the gear ratio would reach zero inside
    /// the stroke). The SEA ignores `g0` and `r` but still requires them finite.
    pub fn validate(&self) -> Result<Design, ParamError> {
        self.check_numbers()?;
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
        if self.cvt_efficiency > 1.0 {
            return Err(invalid(
                ParamName::CvtEfficiency,
                self.cvt_efficiency,
                "> 0 and ≤ 1 (a share of the power the CVT passes on)".to_string(),
            ));
        }
        self.validate_profile()?;
        if self.transmission == Transmission::Cvt && self.profile == Profile::Linear {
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
                         CVT gear ratio Gr = sqrt(g0² − 2·r·x_out) stays positive until the output \
                         reaches the stroke (x_out = stroke)",
                        self.g0, self.stroke
                    ),
                ));
            }
        }
        Ok(Design { params: *self, max_steps: steps as u64 })
    }
}

/// One parameter's own rule, for a number: finite (the profile's knot parameters may also be
/// unset, NaN: their rules are [`Params::validate`]'s) and within its [`Check`]. A choice passes.
#[inline(always)]
fn check_number(name: ParamName, check: Check, value: ParamValue) -> Result<(), ParamError> {
    let ParamValue::Number(x) = value else { return Ok(()) };
    let optional = name == ParamName::Knots || GEAR_RATIOS.contains(&name);
    let unlimited = name == ParamName::ForceLimit && x == f64::INFINITY;
    if !(x.is_finite() || optional && x.is_nan() || unlimited) {
        return Err(invalid(name, x, "a finite number".to_string()));
    }
    match check {
        Check::Positive if x <= 0.0 => Err(invalid(name, x, format!("> 0 {}", name.unit()))),
        Check::NonNegative if x < 0.0 => Err(invalid(name, x, format!(">= 0 {}", name.unit()))),
        _ => Ok(()),
    }
}

/// The knot parameters `gr_0` … `gr_7`, in order.
pub const GEAR_RATIOS: [ParamName; MAX_KNOTS] = [
    ParamName::Gr0,
    ParamName::Gr1,
    ParamName::Gr2,
    ParamName::Gr3,
    ParamName::Gr4,
    ParamName::Gr5,
    ParamName::Gr6,
    ParamName::Gr7,
];

impl Params {
    /// The parameters that hold a value: all but the unset (NaN) knot parameters of a profile.
    pub fn set_names(&self) -> impl Iterator<Item = ParamName> + '_ {
        ParamName::ALL
            .into_iter()
            .filter(|&n| !matches!(self.get(n), ParamValue::Number(x) if x.is_nan()))
    }

    /// The gear ratios `gr_0` … `gr_7` (NaN where unset).
    pub fn gear_ratios(&self) -> [f64; MAX_KNOTS] {
        [self.gr_0, self.gr_1, self.gr_2, self.gr_3, self.gr_4, self.gr_5, self.gr_6, self.gr_7]
    }

    /// The `knots` profile of a validated design with `profile = "knots"`: its K gear ratios over
    /// the stroke. None for `linear`.
    pub fn knots_profile(&self) -> Option<Knots> {
        (self.profile == Profile::Knots)
            .then(|| Knots::new(&self.gear_ratios()[..self.knots as usize], self.stroke))
    }

    /// The rules of the gear-ratio profile: with `linear`, `knots` and every `gr_j` unset; with
    /// `knots`, `g0` and `r` at their defaults (unused), K = `knots` an integer from 2 to 8,
    /// `gr_0` … `gr_{K−1}` set and the others unset, and, for the CVT, a gear ratio that stays
    /// positive until the output reaches the stroke ([`knots_valid`]).
    fn validate_profile(&self) -> Result<(), ParamError> {
        let gr = self.gear_ratios();
        // The message is formatted only for a parameter that is set (this runs for every design).
        let unset = |name: ParamName, x: f64, why: &dyn Fn() -> String| -> Result<(), ParamError> {
            if x.is_nan() { Ok(()) } else { Err(invalid(name, x, format!("unset: {}", why()))) }
        };
        if self.profile == Profile::Linear {
            unset(ParamName::Knots, self.knots, &|| {
                "knots applies only with profile = knots".into()
            })?;
            for (j, name) in GEAR_RATIOS.into_iter().enumerate() {
                unset(name, gr[j], &|| format!("gr_{j} applies only with profile = knots"))?;
            }
            return Ok(());
        }
        let defaults = Params::default();
        for (name, x, d) in
            [(ParamName::G0, self.g0, defaults.g0), (ParamName::R, self.r, defaults.r)]
        {
            if x != d {
                return Err(invalid(
                    name,
                    x,
                    format!(
                        "unset ({d}, its default): {name} applies only with profile = linear; with \
                         profile = knots the gear ratios are gr_0 … gr_{{K−1}}"
                    ),
                ));
            }
        }
        let k = self.knots;
        if !(k.fract() == 0.0 && (2.0..=MAX_KNOTS as f64).contains(&k)) {
            return Err(invalid(
                ParamName::Knots,
                k,
                format!("an integer from 2 to {MAX_KNOTS} with profile = knots"),
            ));
        }
        let k = k as usize;
        for (j, name) in GEAR_RATIOS.into_iter().enumerate() {
            if j >= k {
                unset(name, gr[j], &|| format!("knots = {k} uses gr_0 … gr_{}", k - 1))?;
            } else if gr[j].is_nan() {
                return Err(invalid(
                    name,
                    gr[j],
                    format!("a number: gr_{j} is a knot of the profile (knots = {k})"),
                ));
            }
        }
        if self.transmission == Transmission::Cvt
            && let Err(z) = knots_valid(&gr[..k], self.stroke)
        {
            return Err(invalid(
                GEAR_RATIOS[z.knot],
                gr[z.knot],
                format!(
                    "a profile whose gear ratio stays > 0 until the output reaches the stroke: \
                     with these knots Gr reaches 0 at x_in = {:.6} m, before x_out = stroke = {} m",
                    z.x_in, self.stroke
                ),
            ));
        }
        Ok(())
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
