//! `map`: contour maps of any outcome (or of its Δ between two values of an axis) over any two
//! axes of a results file, as figures for the caller to write.

use std::path::Path;

use csea_cube::{Cube, axes_of};
pub use csea_study::map::{MapRequest, Scale};
use csea_study::map::{check, maps};

use crate::{Artefact, Error};

/// The figures of `req` over the results file or shard directory `results`: the request is
/// checked against the file's axes and columns (its metadata and schema), and every page
/// against its CRC-32, before any row is decoded.
pub fn run(results: &Path, req: &MapRequest) -> Result<Vec<Artefact>, Error> {
    let spec = csea_results::spec_of(results)?;
    crate::sensitivity::grid_only(results, &spec)?;
    check(&results.display().to_string(), &axes_of(&spec), req)?;
    csea_cube::check_every_page(results)?;
    let cube = Cube::open(results, &[&req.z])?;
    maps(&cube, req)
}
