//! `csea fit`: polynomial surfaces over (km, m2) and the C-SEA/SEA crossover of Fig. 5.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use csea_dynamics::{ParamName, ParamValue, Transmission};
use csea_fit::crossover::{Analysis, Fig5Grid, LineSummary, PAPER_LINE, YVar, analyse};
use csea_fit::{Line, PolyModel};
use csea_sweep::Spec;
use csea_sweep::table::{self, keys};
use serde::Serialize;

use crate::output::{InputError, check_overwrite, write_atomic};

/// Rows (transmission, km, m2, v_max) into the km × m2 grid of both transmissions.
pub fn grid_from_rows(
    transmission: &[String],
    km: &[Option<f64>],
    m2: &[Option<f64>],
    v_max: &[Option<f64>],
) -> Result<Fig5Grid, String> {
    let mut kms: Vec<f64> = km.iter().flatten().copied().collect();
    let mut m2s: Vec<f64> = m2.iter().flatten().copied().collect();
    for v in [&mut kms, &mut m2s] {
        v.sort_by(f64::total_cmp);
        v.dedup();
    }
    let (nx, ny) = (kms.len(), m2s.len());
    if nx < 2 || ny < 2 {
        return Err(format!(
            "the results need at least 2 km and 2 m2 values (found {nx} and {ny})"
        ));
    }
    let mut cvt = vec![None; nx * ny];
    let mut sea = vec![None; nx * ny];
    let mut seen: BTreeMap<(&str, usize), u32> = BTreeMap::new();
    for r in 0..transmission.len() {
        let (Some(k), Some(m)) = (km[r], m2[r]) else { return Err("km or m2 is null".into()) };
        let i = kms.binary_search_by(|x| x.total_cmp(&k)).expect("from the same values");
        let j = m2s.binary_search_by(|x| x.total_cmp(&m)).expect("from the same values");
        let slot = match transmission[r].as_str() {
            "cvt" => &mut cvt,
            "sea" => &mut sea,
            other => return Err(format!("unknown transmission `{other}`")),
        };
        *seen
            .entry((if transmission[r] == "cvt" { "cvt" } else { "sea" }, j * nx + i))
            .or_default() += 1;
        slot[j * nx + i] = v_max[r];
    }
    for t in ["cvt", "sea"] {
        let n = seen.keys().filter(|(tt, _)| *tt == t).count();
        if n == 0 {
            return Err(format!(
                "no `{t}` rows: a crossover needs both transmissions (cvt and sea)"
            ));
        }
        if n != nx * ny {
            return Err(format!(
                "the `{t}` rows cover {n} of the {} (km, m2) grid points",
                nx * ny
            ));
        }
    }
    if seen.values().any(|&c| c > 1) {
        return Err("some (transmission, km, m2) appear more than once: the results vary another \
                    parameter too; fit needs one km × m2 grid per transmission"
            .into());
    }
    Ok(Fig5Grid { km: kms, m2: m2s, cvt, sea })
}

/// Sim. 2 (km = 2 N·s/m, m2 = 10 g), where the C-SEA wins: which reading of the paper's line puts
/// it on the C-SEA side ("top-right")?
fn sim2_side(log_axis: bool) -> bool {
    let (km, m2) = (2.0_f64, 0.010_f64);
    if log_axis {
        let l = Line::through(
            (PAPER_LINE[0].0, PAPER_LINE[0].1.log10()),
            (PAPER_LINE[1].0, PAPER_LINE[1].1.log10()),
        );
        m2.log10() > l.at(km)
    } else {
        m2 > Line::through(PAPER_LINE[0], PAPER_LINE[1]).at(km)
    }
}

#[derive(Debug, Serialize)]
pub struct SensitivityRow {
    /// `poly23`, `poly33`, or `grid`.
    pub method: String,
    pub y: String,
    /// Designs per transmission (km points × m2 points).
    pub grid: String,
    pub summary: LineSummary,
    pub csea_wins_share: f64,
}

#[derive(Debug, Serialize)]
pub struct FitReport {
    pub results: String,
    pub spec_sha256: Option<String>,
    pub primary: Analysis,
    pub other_y: Analysis,
    pub sensitivity: Vec<SensitivityRow>,
    /// Whether Sim. 2's design (C-SEA wins) lies top-right of the paper's line when m2 is read on
    /// a log axis, and on a linear axis.
    pub sim2_top_right_log_axis: bool,
    pub sim2_top_right_linear_axis: bool,
    pub verdict: String,
}

fn rows(a: &Analysis, grid: &str) -> Vec<SensitivityRow> {
    let y = a.y.name().to_string();
    vec![
        SensitivityRow {
            method: "grid".into(),
            y: "-".into(),
            grid: grid.into(),
            summary: a.from_grid.summary,
            csea_wins_share: a.from_grid.csea_wins_share,
        },
        SensitivityRow {
            method: a.model.clone(),
            y,
            grid: grid.into(),
            summary: a.from_fit.summary,
            csea_wins_share: a.from_fit.csea_wins_share,
        },
    ]
}

/// The analysis and its sensitivity to the fit model, the y variable and the grid resolution.
pub fn report(results: &Path, model: PolyModel, y: YVar) -> Result<FitReport> {
    let (nums, strs) = table::read_columns(results, &["km", "m2", "v_max"], &["transmission"])?;
    let grid = grid_from_rows(&strs[0], &nums[0], &nums[1], &nums[2])
        .map_err(|e| InputError(format!("{}: {e}", results.display())))?;
    let other = if y == YVar::M2 { YVar::Log10M2 } else { YVar::M2 };
    let primary = analyse(&grid, model, y)?;
    let other_y = analyse(&grid, model, other)?;
    let size = format!("{}×{}", grid.km.len(), grid.m2.len());
    let mut sensitivity = rows(&primary, &size);
    sensitivity.extend(rows(&other_y, &size).into_iter().skip(1));
    for alt in ["poly23", "poly33"] {
        if alt != model.name() {
            let a = analyse(&grid, PolyModel::parse(alt)?, y)?;
            sensitivity.extend(rows(&a, &size).into_iter().skip(1));
        }
    }
    // Resolution: the stored sweep file, resampled, computed in memory.
    let (meta, _) = table::read_metadata(results)?;
    if let Some(text) = meta.get(keys::SPEC) {
        let spec = Spec::parse(&results.display().to_string(), text)?;
        let km_axis = spec.grid().axes().iter().find(|a| a.name == ParamName::Km);
        let zero = km_axis.is_some_and(|a| a.values.first() == Some(&ParamValue::Number(0.0)));
        for n in [10usize, 25, 50, 100] {
            let km_points = if zero { n - 1 } else { n };
            let Ok(s) = spec.with_axis_points(&[(ParamName::M2, n), (ParamName::Km, km_points)])
            else {
                break; // not a ranged km × m2 sweep: no resolution study
            };
            let outcomes = csea_sweep::run::compute_all(&s, None)?;
            let g = s.grid();
            let mut t = Vec::new();
            let (mut k, mut m, mut v) = (Vec::new(), Vec::new(), Vec::new());
            for (id, o) in outcomes.iter().enumerate() {
                let p = g.params(id as u64);
                t.push(p.transmission.name().to_string());
                k.push(Some(p.km));
                m.push(Some(p.m2));
                v.push(o.outcome.lift_off.map(|l| l.v_max));
            }
            let Ok(rg) = grid_from_rows(&t, &k, &m, &v) else { break };
            let a = analyse(&rg, model, y)?;
            sensitivity.extend(rows(&a, &format!("{}×{}", rg.km.len(), rg.m2.len())));
        }
    }
    let _ = Transmission::Cvt;
    let (log_side, lin_side) = (sim2_side(true), sim2_side(false));
    let d = primary.paper_vs_grid_log10_distance;
    let share_gap = (primary.from_grid.csea_wins_share - primary.paper.csea_wins_share).abs();
    let reproduced = d.is_some_and(|d| d < 0.1) && share_gap < 0.05;
    let verdict = match d {
        None => {
            "The simulated grid has no crossover: one transmission wins everywhere.".to_string()
        }
        Some(d) => format!(
            "This model {} the paper's red line: the simulated crossover lies on average {d:.2} \
             decades of m2 from it, and C-SEA wins on {:.1}% of the designs against {:.1}% \
             top-right of the paper's line (read on a log m2 axis, the only reading under which \
             Sim. 2's design, where C-SEA wins, lies top-right of it).",
            if reproduced { "reproduces" } else { "does not reproduce" },
            100.0 * primary.from_grid.csea_wins_share,
            100.0 * primary.paper.csea_wins_share,
        ),
    };
    let spec_sha256 = meta.get(keys::SPEC_SHA256).cloned();
    Ok(FitReport {
        results: results.display().to_string(),
        spec_sha256,
        primary,
        other_y,
        sensitivity,
        sim2_top_right_log_axis: log_side,
        sim2_top_right_linear_axis: lin_side,
        verdict,
    })
}

fn line(l: Option<Line>, digits: usize) -> String {
    l.map_or("-".into(), |l| format!("{:+.d$} {:+.d$}·km", l.intercept, l.slope, d = digits))
}

pub fn text(r: &FitReport) -> Result<String> {
    let mut s = String::new();
    let a = &r.primary;
    writeln!(
        s,
        "fit of {}: {}, x = km [N·s/m], y = {}",
        r.results,
        a.model,
        if a.y == YVar::M2 { "m2 [kg]" } else { "log10(m2 / kg)" }
    )?;
    for (name, f, left) in
        [("C-SEA", &a.fit_cvt, a.left_out_cvt), ("SEA", &a.fit_sea, a.left_out_sea)]
    {
        writeln!(
            s,
            "{name:<6} {} designs fitted, {left} left out (no lift-off); SSE {:.4e}, R² {:.6}, adj. R² {:.6}, RMSE {:.4e} m/s (dfe {})",
            f.n, f.gof.sse, f.gof.r2, f.gof.adj_r2, f.gof.rmse, f.gof.dfe
        )?;
        let c: Vec<String> = f
            .coefficients
            .iter()
            .map(|c| format!("{} {:.6e} ({:.6e})", c.name, c.original, c.normalized))
            .collect();
        writeln!(s, "       coefficients, original units (normalised): {}", c.join(", "))?;
    }
    writeln!(s, "crossover, Δ = v_max(C-SEA) − v_max(SEA) = 0:")?;
    writeln!(
        s,
        "  {:<8} {:<26} {:<26} {:>10}",
        "method", "log10 m2 = a + b·km", "m2 [kg] = a + b·km", "C-SEA wins"
    )?;
    for c in [&a.from_grid, &a.from_fit, &a.paper] {
        writeln!(
            s,
            "  {:<8} {:<26} {:<26} {:>9.1}%",
            c.method,
            line(c.summary.log10_m2, 3),
            line(c.summary.m2, 4),
            100.0 * c.csea_wins_share
        )?;
    }
    writeln!(
        s,
        "  fit vs grid: verdicts differ on {:.1}% of designs; RMS of Δ_fit − Δ_sim next to the line {:.4} m/s",
        100.0 * a.disagreement_share,
        a.fit_residual_near_line
    )?;
    writeln!(
        s,
        "  the paper's line puts Sim. 2 (km = 2, m2 = 10 g, C-SEA wins) top-right on a log m2 axis: {}; on a linear axis: {}",
        r.sim2_top_right_log_axis, r.sim2_top_right_linear_axis
    )?;
    writeln!(s, "sensitivity (method, y, grid, log10 m2 line, C-SEA wins):")?;
    for row in &r.sensitivity {
        writeln!(
            s,
            "  {:<7} {:<9} {:<8} {:<26} {:>6.1}%",
            row.method,
            row.y,
            row.grid,
            line(row.summary.log10_m2, 3),
            100.0 * row.csea_wins_share
        )?;
    }
    writeln!(s, "{}", r.verdict)?;
    Ok(s)
}

pub fn fit(
    results: &Path,
    model: &str,
    y: &str,
    json: bool,
    out: Option<&Path>,
    force: bool,
) -> Result<()> {
    let model = PolyModel::parse(model)?;
    let y = YVar::parse(y)
        .ok_or_else(|| InputError(format!("--y {y}: expected `m2` or `log10_m2`")))?;
    if let Some(o) = out {
        check_overwrite(o, force)?;
    }
    let r = report(results, model, y)?;
    let body = serde_json::to_string_pretty(&r).context("encoding the fit as JSON")?;
    if let Some(o) = out {
        write_atomic(o, body.as_bytes())?;
    }
    if json {
        println!("{body}");
    } else {
        print!("{}", text(&r)?);
    }
    Ok(())
}
