//! The studies `csea` runs on top of its libraries, as values: the paper reproduced
//! ([`paper::reproduce`]: every stage a typed section of REPORT.md, every file as bytes), the
//! analysis of any sweep ([`analysis`], [`map`]), the Fig. 5 fit report of a results table
//! ([`fig5`]), and the best CVT over a grid of motors ([`optimum`]). Nothing here writes a file,
//! prints or words a report: the caller decides where the [`Artefact`]s go, and `csea-report`
//! renders the sections.

pub mod analysis;
pub mod best_cvt;
pub mod best_shape;
pub mod error;
pub mod families;
pub mod fig5;
pub mod inputs;
pub mod map;
pub mod optimum;
pub mod paper;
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
