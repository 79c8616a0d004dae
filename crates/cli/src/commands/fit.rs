//! `csea fit`: surfaces over any two axes of a sweep, slice by slice, and where A beats B
//! (`csea_study::analysis`); on a Fig. 5-shaped file also the paper's analysis
//! (`csea_study::fig5`).

use std::path::Path;

use csea_study::analysis::Request;
use csea_study::commands::fit::fit_file;

use crate::output::{Result, check_overwrite, write};

pub fn fit(
    results: &Path,
    req: &Request,
    json: bool,
    out: Option<&Path>,
    force: bool,
) -> Result<()> {
    if let Some(o) = out {
        check_overwrite(o, force)?;
    }
    let fit = fit_file(results, req)?;
    let body = serde_json::to_string_pretty(&fit.json)?;
    if let Some(o) = out {
        write(o, body.as_bytes())?;
    }
    match json {
        true => println!("{body}"),
        false => print!("{}", fit.text),
    }
    Ok(())
}
