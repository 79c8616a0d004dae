//! `csea fit`: polynomial surfaces over (km, m2) and the C-SEA/SEA crossover of Fig. 5
//! (`csea_study::fig5`).

use std::path::Path;

use csea_fit::PolyModel;
use csea_fit::crossover::YVar;
use csea_study::fig5::{FitInput, fit_report, text};

use crate::output::{Result, check_overwrite, write};

pub fn fit(
    results: &Path,
    model: PolyModel,
    y: YVar,
    json: bool,
    out: Option<&Path>,
    force: bool,
) -> Result<()> {
    if let Some(o) = out {
        check_overwrite(o, force)?;
    }
    let r = fit_report(FitInput::read(results)?, model, y)?;
    let body = serde_json::to_string_pretty(&r)?;
    if let Some(o) = out {
        write(o, body.as_bytes())?;
    }
    if json {
        println!("{body}");
    } else {
        print!("{}", text(&r));
    }
    Ok(())
}
