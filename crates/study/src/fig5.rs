//! The Fig. 5 analysis of a results table: the rows as a km × m2 grid per transmission, both
//! crossovers (`csea_fit::crossover`), their sensitivity to the fit model, the second predictor and
//! the grid resolution, and the verdict against the paper's line. `csea fit` and `reproduce` both
//! call [`fit_report`]; its two renderings are [`text`] (terminal) and [`markdown`] (REPORT.md).

use std::collections::BTreeMap;
use std::path::Path;

use csea_dynamics::{Integrated, ParamName, ParamValue};
use csea_fit::crossover::{Analysis, Fig5Grid, LineSummary, PAPER_LINE, YVar, analyse};
use csea_fit::{Line, PolyModel};
use csea_sweep::table::{self, keys};
use csea_sweep::{Grid, Spec};
use serde::Serialize;

use crate::error::{Error, GridError};
use crate::table::{Align, Table};

/// Rows (transmission, km, m2, v_max) into the km × m2 grid of both transmissions.
pub fn grid_from_rows(
    transmission: &[&str],
    km: &[Option<f64>],
    m2: &[Option<f64>],
    v_max: &[Option<f64>],
) -> Result<Fig5Grid, GridError> {
    let axis = |v: &[Option<f64>]| {
        let mut v: Vec<f64> = v.iter().flatten().copied().collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (kms, m2s) = (axis(km), axis(m2));
    let (nx, ny) = (kms.len(), m2s.len());
    if nx < 2 || ny < 2 {
        return Err(GridError::TooFewPoints { km: nx, m2: ny });
    }
    let mut cvt = vec![None; nx * ny];
    let mut sea = vec![None; nx * ny];
    let mut seen: BTreeMap<(&str, usize), u32> = BTreeMap::new();
    for r in 0..transmission.len() {
        let (Some(k), Some(m)) = (km[r], m2[r]) else { return Err(GridError::Null) };
        let i = kms.binary_search_by(|x| x.total_cmp(&k)).expect("from the same values");
        let j = m2s.binary_search_by(|x| x.total_cmp(&m)).expect("from the same values");
        let (t, slot) = match transmission[r] {
            "cvt" => ("cvt", &mut cvt),
            "sea" => ("sea", &mut sea),
            other => return Err(GridError::UnknownTransmission(other.to_string())),
        };
        *seen.entry((t, j * nx + i)).or_default() += 1;
        slot[j * nx + i] = v_max[r];
    }
    for t in ["cvt", "sea"] {
        let covered = seen.keys().filter(|(tt, _)| *tt == t).count();
        if covered == 0 {
            return Err(GridError::Missing(t));
        }
        if covered != nx * ny {
            return Err(GridError::Incomplete { transmission: t, covered, total: nx * ny });
        }
    }
    if seen.values().any(|&c| c > 1) {
        return Err(GridError::Repeated);
    }
    Ok(Fig5Grid { km: kms, m2: m2s, cvt, sea })
}

/// The Fig. 5 grid of one outcome (`value` of each design's result) over the designs of `grid`.
pub fn grid_of<T>(
    grid: &Grid,
    results: &[T],
    value: impl Fn(&T) -> Option<f64>,
) -> Result<Fig5Grid, GridError> {
    let params: Vec<_> = grid.params_range(0, grid.len()).collect();
    let t: Vec<&str> = params.iter().map(|p| p.transmission.name()).collect();
    let km: Vec<Option<f64>> = params.iter().map(|p| Some(p.km)).collect();
    let m2: Vec<Option<f64>> = params.iter().map(|p| Some(p.m2)).collect();
    let v: Vec<Option<f64>> = results.iter().map(value).collect();
    grid_from_rows(&t, &km, &m2, &v)
}

/// v_max of a stroke, where it lifted off.
pub fn v_max(r: &Integrated) -> Option<f64> {
    r.outcome.lift_off.map(|l| l.v_max)
}

/// One row of the sensitivity table.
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

/// Everything `csea fit` computes (and writes as JSON with `--out`).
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

/// A results table as the fit needs it: its name, the grid of v_max, and its stored sweep file.
pub struct FitInput {
    /// How the results are named in the report (their path).
    pub results: String,
    pub grid: Fig5Grid,
    /// The sweep file stored in the results, and its hash, if any.
    pub spec_text: Option<String>,
    pub spec_sha256: Option<String>,
}

impl FitInput {
    /// Reads the columns the fit needs (transmission, km, m2, v_max) and the provenance of a
    /// results file.
    pub fn read(results: &Path) -> Result<FitInput, Error> {
        let (nums, strs) = table::read_columns(results, &["km", "m2", "v_max"], &["transmission"])?;
        let t: Vec<&str> = strs[0].iter().map(String::as_str).collect();
        let name = results.display().to_string();
        let grid = grid_from_rows(&t, &nums[0], &nums[1], &nums[2])
            .map_err(|problem| Error::Grid { results: name.clone(), problem })?;
        let (meta, _) = table::read_metadata(results)?;
        Ok(FitInput {
            results: name,
            grid,
            spec_text: meta.get(keys::SPEC).cloned(),
            spec_sha256: meta.get(keys::SPEC_SHA256).cloned(),
        })
    }
}

/// Sim. 2 (km = 2 N·s/m, m2 = 10 g), where the C-SEA wins: which reading of the paper's line puts
/// it on the C-SEA side ("top-right")?
fn sim2_side(log_axis: bool) -> bool {
    let (km, m2) = (2.0_f64, 0.010_f64);
    let (a, b) = (PAPER_LINE[0], PAPER_LINE[1]);
    if log_axis {
        m2.log10() > Line::through((a.0, a.1.log10()), (b.0, b.1.log10())).at(km)
    } else {
        m2 > Line::through(a, b).at(km)
    }
}

/// The grid's and the fit's crossover of one analysis as sensitivity rows.
fn rows(a: &Analysis, grid: &str) -> [SensitivityRow; 2] {
    let row = |method: String, y: String, c: &csea_fit::crossover::Crossover| SensitivityRow {
        method,
        y,
        grid: grid.into(),
        summary: c.summary,
        csea_wins_share: c.csea_wins_share,
    };
    [
        row("grid".into(), "-".into(), &a.from_grid),
        row(a.model.clone(), a.y.name().into(), &a.from_fit),
    ]
}

/// The analysis of `input` and its sensitivity to the fit model, the y variable and the grid
/// resolution (the stored sweep file resampled at 10², 25², 50², 100² designs per transmission
/// and computed in memory).
pub fn fit_report(input: FitInput, model: PolyModel, y: YVar) -> Result<FitReport, Error> {
    let grid = &input.grid;
    let other = if y == YVar::M2 { YVar::Log10M2 } else { YVar::M2 };
    let primary = analyse(grid, model, y)?;
    let other_y = analyse(grid, model, other)?;
    let size = format!("{}×{}", grid.km.len(), grid.m2.len());
    let mut sensitivity: Vec<SensitivityRow> = rows(&primary, &size).into();
    sensitivity.extend(rows(&other_y, &size).into_iter().skip(1));
    for alt in ["poly23", "poly33"] {
        if alt != model.name() {
            let a = analyse(grid, PolyModel::parse(alt)?, y)?;
            sensitivity.extend(rows(&a, &size).into_iter().skip(1));
        }
    }
    if let Some(text) = &input.spec_text {
        let spec = Spec::parse(&input.results, text)?;
        let km_axis = spec.grid().axes().iter().find(|a| a.name == ParamName::Km);
        let zero = km_axis.is_some_and(|a| a.values.first() == Some(&ParamValue::Number(0.0)));
        for n in [10usize, 25, 50, 100] {
            let km_points = if zero { n - 1 } else { n };
            let Ok(s) = spec.with_axis_points(&[(ParamName::M2, n), (ParamName::Km, km_points)])
            else {
                break; // not a ranged km × m2 sweep: no resolution study
            };
            let outcomes = csea_sweep::run::compute_all(&s, None)?;
            let Ok(rg) = grid_of(s.grid(), &outcomes, v_max) else { break };
            let a = analyse(&rg, model, y)?;
            sensitivity.extend(rows(&a, &format!("{}×{}", rg.km.len(), rg.m2.len())));
        }
    }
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
    Ok(FitReport {
        results: input.results,
        spec_sha256: input.spec_sha256,
        primary,
        other_y,
        sensitivity,
        sim2_top_right_log_axis: sim2_side(true),
        sim2_top_right_linear_axis: sim2_side(false),
        verdict,
    })
}

fn line(l: Option<Line>, digits: usize) -> String {
    l.map_or("-".into(), |l| format!("{:+.d$} {:+.d$}·km", l.intercept, l.slope, d = digits))
}

fn percent(share: f64) -> String {
    format!("{:.1} %", 100.0 * share)
}

/// The goodness of fit of both surfaces.
fn gof_table(a: &Analysis) -> Table {
    let r = Align::Right;
    let mut t = Table::new(&[
        ("surface", Align::Left),
        ("designs fitted", r),
        ("left out", r),
        ("SSE", r),
        ("R²", r),
        ("adj. R²", r),
        ("RMSE [m/s]", r),
    ]);
    for (name, f, left) in
        [("C-SEA", &a.fit_cvt, a.left_out_cvt), ("SEA", &a.fit_sea, a.left_out_sea)]
    {
        t.row(vec![
            format!("{name} ({})", f.model),
            f.n.to_string(),
            left.to_string(),
            format!("{:.4e}", f.gof.sse),
            format!("{:.6}", f.gof.r2),
            format!("{:.6}", f.gof.adj_r2),
            format!("{:.4e}", f.gof.rmse),
        ]);
    }
    t
}

/// The three crossovers: the grid's, the fit's, the paper's line.
fn crossover_table(a: &Analysis) -> Table {
    let mut t = Table::new(&[
        ("crossover", Align::Left),
        ("log10 m2 = a + b·km", Align::Left),
        ("m2 [kg] = a + b·km", Align::Left),
        ("C-SEA wins (share of designs)", Align::Right),
    ]);
    for c in [&a.from_grid, &a.from_fit, &a.paper] {
        t.row(vec![
            c.method.clone(),
            line(c.summary.log10_m2, 3),
            line(c.summary.m2, 4),
            percent(c.csea_wins_share),
        ]);
    }
    t
}

/// The sensitivity study.
fn sensitivity_table(r: &FitReport) -> Table {
    let mut t = Table::new(&[
        ("method", Align::Left),
        ("y", Align::Left),
        ("grid (km × m2)", Align::Left),
        ("log10 m2 = a + b·km", Align::Left),
        ("C-SEA wins", Align::Right),
    ]);
    for row in &r.sensitivity {
        t.row(vec![
            row.method.clone(),
            row.y.clone(),
            row.grid.clone(),
            line(row.summary.log10_m2, 3),
            percent(row.csea_wins_share),
        ]);
    }
    t
}

/// The comparison of the fit with the grid and of the paper's line with both.
fn comparison(r: &FitReport) -> String {
    let a = &r.primary;
    format!(
        "The fitted and the simulated verdicts differ on {:.1} % of the designs; next to the simulated \
         crossover the fit's Δ is off by {:.4} m/s (RMS). Mean distance of the simulated crossover from \
         the paper's line: {} decades of m2.\nThe paper's line puts Sim. 2's design (km = 2, m2 = 10 g, \
         where C-SEA wins) top-right on a log m2 axis: {}; on a linear m2 axis: {}.\n",
        100.0 * a.disagreement_share,
        a.fit_residual_near_line,
        a.paper_vs_grid_log10_distance.map_or("-".into(), |d| format!("{d:.2}")),
        r.sim2_top_right_log_axis,
        r.sim2_top_right_linear_axis
    )
}

/// The report's Fig. 5 section body (Markdown).
pub fn markdown(r: &FitReport) -> String {
    format!(
        "{}\n{}\n{}\nSensitivity to the fit model, the second predictor and the grid resolution:\n\n{}\n**{}**\n",
        gof_table(&r.primary).markdown(),
        crossover_table(&r.primary).markdown(),
        comparison(r),
        sensitivity_table(r).markdown(),
        r.verdict
    )
}

/// `csea fit`'s summary on the terminal.
pub fn text(r: &FitReport) -> String {
    let a = &r.primary;
    let y = if a.y == YVar::M2 { "m2 [kg]" } else { "log10(m2 / kg)" };
    let mut s = format!("fit of {}: {}, x = km [N·s/m], y = {y}\n", r.results, a.model);
    s.push_str(&gof_table(a).text(2));
    for (name, f) in [("C-SEA", &a.fit_cvt), ("SEA", &a.fit_sea)] {
        let c: Vec<String> = f
            .coefficients
            .iter()
            .map(|c| format!("{} {:.6e} ({:.6e})", c.name, c.original, c.normalized))
            .collect();
        s.push_str(&format!(
            "  {name} coefficients, original units (normalised), dfe {}: {}\n",
            f.gof.dfe,
            c.join(", ")
        ));
    }
    s.push_str("crossover, Δ = v_max(C-SEA) − v_max(SEA) = 0:\n");
    s.push_str(&crossover_table(a).text(2));
    s.push_str(&comparison(r));
    s.push_str("sensitivity:\n");
    s.push_str(&sensitivity_table(r).text(2));
    s.push_str(&r.verdict);
    s.push('\n');
    s
}
