//! `csea fit`: surfaces over any two axes of a sweep, slice by slice, and where A beats B
//! (`csea_study::analysis`); on a Fig. 5-shaped file also the paper's analysis
//! (`csea_study::fig5`).

use std::path::Path;

use csea_study::analysis::{Request, report, resolve};
use csea_study::fig5::{FitInput, fit_report, text};
use csea_sweep::Cube;
use csea_sweep::cube::{axes_of, spec_of};
use serde_json::Value;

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
    // Everything checked against the file's axes (its metadata) before any row is decoded.
    let resolved = resolve(&results.display().to_string(), &axes_of(&spec_of(results)?), req)?;
    let cube = Cube::open(results, &["v_max"])?;
    let r = report(&cube, req)?;
    let fig5 = if resolved.fig5 && resolved.slices.is_empty() {
        Some(fit_report(FitInput::of(&cube)?, req.model, req.y_var)?)
    } else {
        None
    };
    // The JSON: the Fig. 5 report's fields (where there is one), then the slices.
    let mut body = match &fig5 {
        Some(f) => serde_json::to_value(f)?,
        None => serde_json::json!({ "results": r.results }),
    };
    if let (Value::Object(m), Value::Object(extra)) = (&mut body, serde_json::to_value(&r)?) {
        for (k, v) in extra {
            m.entry(k).or_insert(v);
        }
    }
    let body = serde_json::to_string_pretty(&body)?;
    if let Some(o) = out {
        write(o, body.as_bytes())?;
    }
    if json {
        println!("{body}");
    } else {
        if let Some(f) = &fig5 {
            print!("{}", text(f));
        }
        print!("{}", csea_study::analysis::text(&r));
    }
    Ok(())
}
