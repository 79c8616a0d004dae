//! The analyses `csea` runs on top of its libraries, as values: the analysis of any sweep
//! ([`analysis`], [`map`]), the Fig. 5 fit report of a results table ([`fig5`]), the best CVT over
//! a grid of motors ([`optimum`]), the Sobol' indices of a Saltelli sweep ([`sensitivity`]) and
//! the paper's Table I beside the engine's ([`table1`]).
//! Nothing here writes a file, prints or words a report: the caller decides where the
//! [`Artefact`]s go (`csea-paper` composes them into `csea reproduce`).

pub mod analysis;
pub mod codesign_map;
pub mod error;
pub mod fig5;
pub mod map;
pub mod optimum;
pub mod sensitivity;
pub mod table1;

pub use error::{Error, GridError};

/// One file of a study: its path relative to the output directory, and its bytes.
#[derive(Debug, Clone)]
pub struct Artefact {
    pub path: String,
    pub bytes: Vec<u8>,
}

impl Artefact {
    pub fn new(path: impl Into<String>, bytes: impl Into<Vec<u8>>) -> Artefact {
        Artefact { path: path.into(), bytes: bytes.into() }
    }

    /// A figure's two files, `STEM.png` and `STEM.svg`.
    pub fn figure(stem: &str, f: csea_figures::Figure) -> [Artefact; 2] {
        [Artefact::new(format!("{stem}.png"), f.png), Artefact::new(format!("{stem}.svg"), f.svg)]
    }
}
