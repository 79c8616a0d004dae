//! Surface fits and crossover lines for csea results: MATLAB-style `polyIJ` least-squares
//! surfaces ([`poly`]), zero isolines of gridded fields ([`isoline`]), and the C-SEA/SEA
//! crossover analysis of the paper's Fig. 5 ([`crossover`]). Pure numerics: no IO.

pub mod crossover;
pub mod isoline;
pub mod poly;

pub use isoline::{GridField, Line, Polyline, isolines};
pub use poly::{Coefficient, Fit, FitError, Gof, PolyModel, fit, fit_plane};
