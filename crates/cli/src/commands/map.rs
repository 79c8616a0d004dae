//! `csea map`: contour maps of any outcome over any two axes (`csea_commands::map`).

use std::path::Path;

use csea_commands::map::MapRequest;

use crate::output::{Result, check_overwrite, write_all};

pub fn map(results: &Path, req: &MapRequest, out: &Path, force: bool) -> Result<()> {
    let files = csea_commands::map::run(results, req)?;
    for f in &files {
        check_overwrite(&out.join(&f.path), force)?;
    }
    write_all(out, &files)?;
    let names: Vec<&str> = files.iter().map(|f| f.path.as_str()).collect();
    eprintln!("wrote {} in {}", names.join(", "), out.display());
    Ok(())
}
