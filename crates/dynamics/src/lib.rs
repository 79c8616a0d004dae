//! Pure physics of a hopping robot's powertrain: a series-elastic actuator with (C-SEA) or without
//! (SEA) a continuously variable transmission, after Sun & Zhou, "Advancing Robotic Jumping with
//! CVT Enhanced SEA" (TAROS 2024), exactly as pinned down by `docs/model.md`.
//!
//! Parameters in ([`Params`], validated into a [`Design`]), outcomes out ([`Outcome`]), with an
//! optional per-state [`Recorder`]. This crate does no IO: no files, no printing, no dataframes.
//!
//! ```
//! use csea_dynamics::{Params, Transmission, simulate};
//! let design = Params { transmission: Transmission::Sea, km: 2.0, ..Params::default() }
//!     .validate()
//!     .unwrap();
//! let lift_off = simulate(&design).lift_off.unwrap();
//! assert!((lift_off.v_max - 3.5688).abs() < 5e-5); // docs/model.md, Simulation 2, SEA
//! ```

pub mod adaptive;
pub mod batch;
mod error;
pub mod kinematic;
pub mod paper;
mod params;
pub mod stroke;
pub mod transmission;

pub use adaptive::{
    AdaptiveOutcome, ConvergenceRow, Tolerances, convergence, simulate_adaptive,
    simulate_adaptive_lift_off, simulate_adaptive_traced,
};
pub use batch::{
    SimdLevel, divider_probe, simulate_batch, simulate_batch_configurations, simulate_batch_on,
};
pub use error::ParamError;
pub use kinematic::{KinematicPoint, kinematic_profile};
pub use transmission::{Knots, MAX_KNOTS};
/// A named f64 column of a table of rows of `T` (traces, kinematic profiles): how such a table
/// declares its schema beside the type of its rows.
pub type Column<T> = (&'static str, fn(&T) -> f64);

pub use params::{
    Assignment, Check, Contact, Design, GEAR_RATIOS, Integrator, ParamName, ParamType, ParamValue,
    Params, Profile, Transmission, markdown_table,
};
pub use stroke::{
    COUNTS, LiftOff, OUTCOMES, Outcome, OutcomeColumn, Recorder, Sample, Status, Stop,
    outcome_column, outcomes_markdown_table, simulate, simulate_traced, simulate_with,
};

/// One stroke by the design's integrator, and the right-hand-side evaluations it cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integrated {
    pub outcome: Outcome,
    /// Evaluations of the model's forces: one per Euler step; all stages and event location
    /// for the adaptive integrator.
    pub rhs_evals: u64,
}

/// Runs one stroke with the integrator the design names (`integrator = euler | adaptive`).
pub fn integrate(design: &Design) -> Integrated {
    match design.params().integrator {
        Integrator::Euler => {
            let outcome = simulate(design);
            Integrated { outcome, rhs_evals: outcome.steps }
        }
        Integrator::Adaptive => {
            let p = design.params();
            let a = simulate_adaptive(design, Tolerances { rtol: p.rtol, atol: p.atol });
            Integrated { outcome: a.outcome, rhs_evals: a.rhs_evals }
        }
    }
}
