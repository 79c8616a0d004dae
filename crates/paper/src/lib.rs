//! The paper reproduced and gone beyond, as values ([`paper::reproduce`]: every stage a typed
//! section of REPORT.md, every file as bytes): Table I, the traces, the Fig. 5 sweep and fits,
//! the convergence study, the best CVT and the best shape per motor ([`best_cvt`],
//! [`best_shape`]), how the crossover moves ([`families`]) and what matters for the jump
//! ([`sensitivity`]), and what a real build changes ([`real_build`]). Nothing here writes a file, prints or words a report: the caller decides
//! where the artefacts go, and `csea-report` renders the sections.

pub mod best_cvt;
pub mod best_shape;
pub mod breakeven_map;
pub mod fair_grid;
pub mod families;
pub mod inputs;
pub mod paper;
pub mod real_build;
pub mod sensitivity;
pub mod stats;
