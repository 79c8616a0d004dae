//! `csea map`: contour maps of any outcome over any two axes (`csea_study::map`).

use std::path::Path;

use csea_cube::Cube;
use csea_cube::axes_of;
use csea_results::spec_of;
use csea_study::map::{MapRequest, check, maps};

use crate::output::{Result, check_overwrite, write_all};

pub fn map(results: &Path, req: &MapRequest, out: &Path, force: bool) -> Result<()> {
    // The axes and the column are checked against the file's metadata and schema first.
    check(&results.display().to_string(), &axes_of(&spec_of(results)?), req)?;
    let cube = Cube::open(results, &[&req.z])?;
    let files = maps(&cube, req)?;
    for f in &files {
        check_overwrite(&out.join(&f.path), force)?;
    }
    write_all(out, &files)?;
    let names: Vec<&str> = files.iter().map(|f| f.path.as_str()).collect();
    eprintln!("wrote {} in {}", names.join(", "), out.display());
    Ok(())
}
