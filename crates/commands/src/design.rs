//! The design a command simulates or optimises.

use csea_dynamics::{Assignment, Design, Params};

use crate::Error;

/// The model defaults changed by assignments, in order (`--transmission`, `--m2`, `--km` and
/// each `--set NAME=VALUE` on the command line; the keyword arguments in Python).
#[derive(Debug, Clone, Default)]
pub struct DesignRequest {
    pub set: Vec<Assignment>,
}

impl DesignRequest {
    /// The parameters, unchecked as a whole (each value checked as it is set).
    pub fn params(&self) -> Result<Params, Error> {
        let mut p = Params::default();
        for a in &self.set {
            p.set(a.name, a.value)?;
        }
        Ok(p)
    }

    /// The parameters, validated as a design.
    pub fn design(&self) -> Result<Design, Error> {
        Ok(self.params()?.validate()?)
    }
}
