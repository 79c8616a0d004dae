//! The one error type of the application layer: every library error, plus the input errors of the
//! studies themselves, each knowing whether it is the user's input (exit code 2) or not (1).

use thiserror::Error;

/// Why the rows of a results file do not form a Fig. 5 grid (km × m2 per transmission).
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum GridError {
    #[error("the results need at least 2 km and 2 m2 values (found {km} and {m2})")]
    TooFewPoints { km: usize, m2: usize },
    #[error("km or m2 is null")]
    Null,
    #[error("unknown transmission `{0}`")]
    UnknownTransmission(String),
    #[error("no `{0}` rows: a crossover needs both transmissions (cvt and sea)")]
    Missing(&'static str),
    #[error("the `{transmission}` rows cover {covered} of the {total} (km, m2) grid points")]
    Incomplete { transmission: &'static str, covered: usize, total: usize },
    #[error(
        "some (transmission, km, m2) appear more than once: the results vary another parameter \
         too; fit needs one km × m2 grid per transmission"
    )]
    Repeated,
}

impl GridError {
    /// Results that do not form the grid a fit needs are the user's input (exit code 2).
    pub fn is_input(&self) -> bool {
        true
    }
}

/// What can go wrong in a study or a command built on the libraries.
#[derive(Debug, Error)]
pub enum Error {
    #[error(transparent)]
    Param(#[from] csea_dynamics::ParamError),
    #[error(transparent)]
    Spec(#[from] csea_grid::SpecError),
    #[error(transparent)]
    Results(#[from] csea_results::ResultsError),
    #[error(transparent)]
    Sweep(#[from] csea_sweep::SweepError),
    #[error(transparent)]
    Fit(#[from] csea_fit::FitError),
    #[error(transparent)]
    Optimize(#[from] csea_optimize::OptimizeError),
    #[error(transparent)]
    Figure(#[from] csea_figures::FigureError),
    /// The rows of a results file are not a Fig. 5 grid.
    #[error("{results}: {problem}")]
    Grid { results: String, problem: GridError },
    /// A flag or a file of the user's that the command cannot use.
    #[error("{what}: {allowed}")]
    Input { what: String, allowed: String },
    /// A spec file that a study cannot use, with the hint how to run it.
    #[error("{source} ({hint})")]
    StudySpec {
        #[source]
        source: csea_grid::SpecError,
        hint: String,
    },
    /// A run stopped by a signal: what was done, how to continue, and the exit code (128 + the
    /// signal: 143 for SIGTERM, 130 for SIGINT).
    #[error("{message}")]
    Interrupted { message: String, code: u8 },
    /// A check that ran and found what it checks false (`csea verify`: exit 1).
    #[error("{0}")]
    Check(String),
    /// Encoding JSON or CSV failed (not expected).
    #[error("encoding {what}: {reason}")]
    Encode { what: &'static str, reason: String },
}

impl Error {
    /// A flag or input the user must change: `what` names it with its value, `allowed` says what
    /// would do.
    pub fn input(what: impl Into<String>, allowed: impl Into<String>) -> Error {
        Error::Input { what: what.into(), allowed: allowed.into() }
    }

    /// What the user can do about it, where the error has a remedy (each edge spells it).
    pub fn remedy(&self) -> Option<csea_results::Remedy> {
        match self {
            Error::Results(e) => e.remedy(),
            Error::Sweep(e) => e.remedy(),
            _ => None,
        }
    }

    /// Whether the error is in the user's input (flags, parameters, sweep and results files).
    pub fn is_input(&self) -> bool {
        match self {
            Error::Param(e) => e.is_input(),
            Error::Spec(e) | Error::StudySpec { source: e, .. } => e.is_input(),
            Error::Fit(e) => e.is_input(),
            Error::Grid { problem, .. } => problem.is_input(),
            Error::Results(e) => e.is_input(),
            Error::Sweep(e) => e.is_input(),
            Error::Optimize(e) => e.is_input(),
            Error::Figure(e) => e.is_input(),
            Error::Input { .. } => true,
            Error::Encode { .. } | Error::Interrupted { .. } | Error::Check(_) => false,
        }
    }
}

impl Error {
    /// A file-system operation on `path` that failed (as the results crate reports its own).
    pub fn io(
        action: &'static str,
        path: &std::path::Path,
    ) -> impl FnOnce(std::io::Error) -> Error {
        let path = path.to_path_buf();
        move |source| Error::Results(csea_results::ResultsError::Io { action, path, source })
    }
}

impl From<serde_json::Error> for Error {
    fn from(e: serde_json::Error) -> Error {
        Error::Encode { what: "JSON", reason: e.to_string() }
    }
}

impl From<csv::Error> for Error {
    fn from(e: csv::Error) -> Error {
        Error::Encode { what: "CSV", reason: e.to_string() }
    }
}
