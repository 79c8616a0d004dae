//! `csea fit`: surfaces over any two axes of a sweep, slice by slice, and where A beats B
//! (`csea_study::analysis`); on a Fig. 5-shaped file also the paper's analysis
//! (`csea_study::fig5`).

use std::path::Path;

use csea_study::analysis::{Report, Request, report, resolve};
use csea_study::fig5::{FitInput, fit_report, text};
use csea_sweep::Cube;
use csea_sweep::cube::{axes_of, spec_of};
use serde_json::Value;

use crate::output::{Result, check_overwrite, write};

/// One line per slice: where it is, both crossovers' shares, the fits' R², the exact crossover.
fn slices_text(r: &Report) -> String {
    let mut s = format!(
        "fit of {}: {}, x = {}, y = {}, Δ = v_max({}={}) − v_max({}={})\n",
        r.results,
        r.model,
        r.x,
        r.y_predictor,
        r.compare.axis,
        r.compare.a,
        r.compare.axis,
        r.compare.b
    );
    for sl in &r.slices {
        let at: Vec<String> = sl.at.iter().map(|(k, v)| format!("{k} = {v}")).collect();
        let at = if at.is_empty() { "the whole grid".to_string() } else { at.join(", ") };
        s += &format!(
            "{at}: A wins on {:.1} % of the points (grid), {:.1} % (fit; R² A {:.6}, B {:.6}); {} crossover line(s)",
            100.0 * sl.grid.share_a,
            100.0 * sl.fit.share_a,
            sl.fit.gof_a.r2,
            sl.fit.gof_b.r2,
            sl.grid.polylines.len()
        );
        if let Some(e) = &sl.exact {
            s += &format!(
                "; exact: {} points on {} edges (largest |Δ| {:.1e} m/s), the grid's crossover {:.3} cells off on average",
                e.points.len(),
                e.edges,
                e.max_abs_delta,
                e.grid_distance.0
            );
        }
        s.push('\n');
    }
    s
}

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
        print!("{}", slices_text(&r));
    }
    Ok(())
}
