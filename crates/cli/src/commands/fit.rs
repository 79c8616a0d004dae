//! `csea fit`: surfaces over any two axes of a sweep, slice by slice, and where A beats B
//! (`csea_commands::fit`).

use std::path::Path;

use csea_commands::fit::FitRequest;

use crate::output::{Result, check_overwrite, write};

pub fn fit(
    results: &Path,
    req: &FitRequest,
    json: bool,
    out: Option<&Path>,
    force: bool,
) -> Result<()> {
    if let Some(o) = out {
        check_overwrite(o, force)?;
    }
    let fit = req.run(results)?;
    let body = serde_json::to_string_pretty(&fit.value)?;
    if let Some(o) = out {
        write(o, body.as_bytes())?;
    }
    match json {
        true => println!("{body}"),
        false => print!("{}", fit.text),
    }
    Ok(())
}
