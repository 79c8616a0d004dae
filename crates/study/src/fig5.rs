//! The Fig. 5 analysis of a results table (x = km, y = m2, C-SEA against SEA, no other axis):
//! both crossovers (`csea_fit::crossover`), their sensitivity to the fit model, the second
//! predictor and the grid resolution, and the verdict against the paper's line. `csea fit` and
//! `reproduce` both call [`fit_report`]; its renderings (terminal, REPORT.md) are `csea-report`'s.

use csea_cube::Cube;
use csea_dynamics::{ParamName, ParamValue};
use csea_fit::crossover::{Analysis, LineSummary, PAPER_LINE, Plane, YVar, analyse};
use csea_fit::{Line, PolyModel};
use csea_grid::Spec;
use ndarray::ArrayView2;
use serde::Serialize;

use crate::analysis::{Request, planes, resolve};
use crate::error::{Error, GridError};

/// The Fig. 5 plane of a cube: km and m2 values, and v_max of C-SEA and SEA as (m2, km) arrays
/// (NaN without lift-off). A cube with any other axis is not Fig. 5-shaped.
pub struct Fig5Plane<'a> {
    pub km: Vec<f64>,
    pub m2: Vec<f64>,
    /// Views of the cube (no copies).
    pub cvt: ArrayView2<'a, f64>,
    pub sea: ArrayView2<'a, f64>,
    pub log_km: bool,
    pub log_m2: bool,
}

impl<'a> Fig5Plane<'a> {
    /// The plane of `cube`'s `column` (it must hold the column).
    pub fn of(cube: &'a Cube, column: &str) -> Result<Fig5Plane<'a>, Error> {
        let grid_err = |problem| Error::Grid { results: cube.path.display().to_string(), problem };
        let req = Request::fig5(PolyModel::parse("poly11")?, YVar::M2);
        let r = resolve(&cube.path.display().to_string(), &cube.axes, &req)?;
        if !r.slices.is_empty() {
            return Err(grid_err(GridError::Repeated));
        }
        let values = cube.column(column).expect("the cube holds the column").view();
        let (_, a, b) = planes(values, &cube.axes, &r).pop().expect("one plane");
        Ok(Fig5Plane {
            km: cube.axes[r.x].numbers(),
            m2: cube.axes[r.y].numbers(),
            cvt: a,
            sea: b,
            log_km: cube.axes[r.x].log,
            log_m2: cube.axes[r.y].log,
        })
    }

    /// The view the fit and the figures take.
    pub fn plane(&self) -> Plane<'_> {
        Plane {
            x: &self.km,
            y: &self.m2,
            a: self.cvt,
            b: self.sea,
            log_x: self.log_km,
            log_y: self.log_m2,
        }
    }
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
    pub verdict: Verdict,
}

/// Whether the simulated grid reproduces the paper's red line: `None` where the grid has no
/// crossover (one transmission wins everywhere), else the rule's inputs and its answer. It is
/// written (JSON, REPORT.md) as its sentence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    pub line: Option<VerdictLine>,
}

/// The comparison of the simulated crossover with the paper's line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerdictLine {
    /// Mean distance of the simulated crossover from the paper's line \[decades of m2\].
    pub distance: f64,
    /// Share of the designs where C-SEA wins, simulated and top-right of the paper's line.
    pub csea_wins_share: f64,
    pub paper_share: f64,
    /// The rule: within 0.1 decades and 5 percentage points.
    pub reproduced: bool,
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Some(v) = self.line else {
            return f.write_str(
                "The simulated grid has no crossover: one transmission wins everywhere.",
            );
        };
        write!(
            f,
            "This model {} the paper's red line: the simulated crossover lies on average {:.2} \
             decades of m2 from it, and C-SEA wins on {:.1}% of the designs against {:.1}% \
             top-right of the paper's line (read on a log m2 axis, the only reading under which \
             Sim. 2's design, where C-SEA wins, lies top-right of it).",
            if v.reproduced { "reproduces" } else { "does not reproduce" },
            v.distance,
            100.0 * v.csea_wins_share,
            100.0 * v.paper_share,
        )
    }
}

impl Serialize for Verdict {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// A results table as the fit needs it: its name, the Fig. 5 plane of v_max, and its sweep file.
pub struct FitInput<'a> {
    /// How the results are named in the report (their path).
    pub results: String,
    pub plane: Fig5Plane<'a>,
    pub spec: Spec,
}

impl<'a> FitInput<'a> {
    /// The Fig. 5 plane of a cube of v_max.
    pub fn of(cube: &'a Cube) -> Result<FitInput<'a>, Error> {
        Ok(FitInput {
            results: cube.path.display().to_string(),
            plane: Fig5Plane::of(cube, "v_max")?,
            spec: cube.spec.clone(),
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
        summary: c.summary.clone(),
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
    let grid = &input.plane.plane();
    let other = if y == YVar::M2 { YVar::Log10M2 } else { YVar::M2 };
    let primary = analyse(grid, model, y, true)?;
    let other_y = analyse(grid, model, other, true)?;
    let size = format!("{}×{}", grid.x.len(), grid.y.len());
    let mut sensitivity: Vec<SensitivityRow> = rows(&primary, &size).into();
    sensitivity.extend(rows(&other_y, &size).into_iter().skip(1));
    for alt in ["poly23", "poly33"] {
        if alt != model.name() {
            let a = analyse(grid, PolyModel::parse(alt)?, y, true)?;
            sensitivity.extend(rows(&a, &size).into_iter().skip(1));
        }
    }
    {
        let spec = &input.spec;
        let km_axis = spec.grid().axes().iter().find(|a| a.name == ParamName::Km);
        let zero = km_axis.is_some_and(|a| a.values.first() == Some(&ParamValue::Number(0.0)));
        for n in [10usize, 25, 50, 100] {
            let km_points = if zero { n - 1 } else { n };
            let Ok(s) = spec.with_axis_points(&[(ParamName::M2, n), (ParamName::Km, km_points)])
            else {
                break; // not a ranged km × m2 sweep: no resolution study
            };
            let outcomes = csea_sweep::execute::compute_all(&s, None)?;
            let cube = Cube::from_outcomes(&s, &outcomes, &["v_max"])?;
            let Ok(rg) = Fig5Plane::of(&cube, "v_max") else { break };
            let a = analyse(&rg.plane(), model, y, true)?;
            sensitivity.extend(rows(&a, &format!("{}×{}", rg.km.len(), rg.m2.len())));
        }
    }
    let d = primary.paper_vs_grid_log10_distance;
    let paper_share = primary.paper.as_ref().map_or(f64::NAN, |p| p.csea_wins_share);
    let share_gap = (primary.from_grid.csea_wins_share - paper_share).abs();
    let verdict = Verdict {
        line: d.map(|distance| VerdictLine {
            distance,
            csea_wins_share: primary.from_grid.csea_wins_share,
            paper_share,
            reproduced: distance < 0.1 && share_gap < 0.05,
        }),
    };
    Ok(FitReport {
        results: input.results,
        spec_sha256: Some(input.spec.sha256.clone()),
        primary,
        other_y,
        sensitivity,
        sim2_top_right_log_axis: sim2_side(true),
        sim2_top_right_linear_axis: sim2_side(false),
        verdict,
    })
}
