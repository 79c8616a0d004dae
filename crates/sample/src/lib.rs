//! Samples beyond grids and what they say: space-filling points of the unit cube ([`sequence`]:
//! Sobol', Halton, Latin hypercube, random), the Saltelli layout over them ([`saltelli`]), and the
//! Sobol' sensitivity indices of a model's outputs on that layout ([`indices`], SALib's
//! estimators). Pure numerics: no IO.

pub mod indices;
pub mod saltelli;
pub mod sequence;

pub use indices::{Bootstrap, Indices, IndicesError, sobol_indices};
pub use saltelli::Layout;
pub use sequence::{Method, Plan, SampleError, UnitSample};
