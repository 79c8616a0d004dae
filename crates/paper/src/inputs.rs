//! What the paper's study ([`crate::paper::reproduce`]) runs on: the sweep files, the engine, and
//! whom it tells about its stages and progress. Its sections ([`crate::best_cvt`],
//! [`crate::best_shape`]) read the same.

use csea_grid::Spec;
use csea_results::Engine;
use csea_sweep::Progress;

/// What [`crate::paper::reproduce`] runs on.
pub struct Inputs<'a> {
    /// How the output directory is named in the report.
    pub out_label: String,
    /// The Fig. 5 sweep, and how its file is named in the report.
    pub spec: Spec,
    pub spec_label: String,
    /// The grid of motors of the best-CVT section (axes m2 and km), and its file's name.
    pub optimize_spec: Spec,
    pub optimize_label: String,
    /// The crossover families (Fig. 5's grid along one more axis), with their files' names.
    pub families: Vec<(Spec, String)>,
    /// The Saltelli sample of the sensitivity section, and its file's name.
    pub sensitivity: (Spec, String),
    /// The engine that runs (provenance of every table).
    pub engine: Engine,
    /// Told when each stage starts (`what`, 1-based number).
    pub stage: &'a dyn Fn(usize, &str),
    /// Progress of the best-CVT grids.
    pub progress: &'a dyn Progress,
}
