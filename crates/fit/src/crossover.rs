//! Where C-SEA beats SEA: the zero isoline of Δ = v_max(C-SEA) − v_max(SEA) over (km, m2), from
//! the fitted surfaces and from the simulated grid itself, with straight-line summaries beside the
//! paper's red line (Fig. 5: from (km, m2) = (0, 0.1 kg) to (3 N·s/m, 0.001 kg)).

use serde::Serialize;

use crate::isoline::{GridField, Line, Polyline, isolines};
use crate::poly::{Fit, FitError, PolyModel, fit};

/// The paper's red dotted line, in (km \[N·s/m\], m2 \[kg\]): its two end points.
pub const PAPER_LINE: [(f64, f64); 2] = [(0.0, 0.1), (3.0, 0.001)];

/// The second predictor of the fits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum YVar {
    /// y = m2 \[kg\], as the paper's axes are labelled.
    M2,
    /// y = log10(m2 / 1 kg).
    Log10M2,
}

impl std::str::FromStr for YVar {
    type Err = String;

    /// `m2` or `log10_m2`.
    fn from_str(s: &str) -> Result<YVar, String> {
        YVar::parse(s).ok_or_else(|| format!("`{s}`: expected `m2` or `log10_m2`"))
    }
}

impl YVar {
    pub fn parse(s: &str) -> Option<YVar> {
        match s {
            "m2" => Some(YVar::M2),
            "log10_m2" => Some(YVar::Log10M2),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            YVar::M2 => "m2",
            YVar::Log10M2 => "log10_m2",
        }
    }

    /// The predictor's value for m2 \[kg\].
    pub fn of(self, m2: f64) -> f64 {
        match self {
            YVar::M2 => m2,
            YVar::Log10M2 => m2.log10(),
        }
    }
}

/// v_max of both transmissions on the simulated grid `km × m2`; index `j * km.len() + i` is
/// (km\[i\], m2\[j\]). `None` where the stroke did not lift off. The m2 axis is taken to be
/// spaced evenly in log (the paper's "exponential manner"; between samples it is interpolated so).
#[derive(Debug, Clone, PartialEq)]
pub struct Fig5Grid {
    /// km values \[N·s/m\], increasing.
    pub km: Vec<f64>,
    /// m2 values \[kg\], increasing.
    pub m2: Vec<f64>,
    pub cvt: Vec<Option<f64>>,
    pub sea: Vec<Option<f64>>,
}

/// Straight-line summaries of one crossover polyline set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LineSummary {
    /// log10(m2) = intercept + slope·km.
    pub log10_m2: Option<Line>,
    /// m2 = intercept + slope·km.
    pub m2: Option<Line>,
}

impl LineSummary {
    fn of(lines: &[Polyline]) -> LineSummary {
        LineSummary { log10_m2: Line::fit(lines, f64::log10), m2: Line::fit(lines, |y| y) }
    }
}

/// One way of locating the crossover.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Crossover {
    /// `grid`, a fit model such as `poly23`, or `paper`.
    pub method: String,
    /// Zero isolines of Δ in (km, m2), open polylines.
    pub polylines: Vec<Polyline>,
    pub summary: LineSummary,
    /// Share of the simulated designs (where both lifted off) on which this method says C-SEA wins.
    pub csea_wins_share: f64,
}

/// The fits, both crossovers, and how they compare with each other and with the paper.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    pub model: String,
    pub y: YVar,
    pub fit_cvt: Fit,
    pub fit_sea: Fit,
    /// Designs left out of each fit (no lift-off).
    pub left_out_cvt: usize,
    pub left_out_sea: usize,
    /// (a) from the fitted surfaces.
    pub from_fit: Crossover,
    /// (b) from the simulated grid (marching squares on Δ; a stroke that did not lift off counts
    /// as v_max = 0, i.e. the other transmission wins there).
    pub from_grid: Crossover,
    /// The paper's red line.
    pub paper: Crossover,
    /// Share of designs on which the fit's and the grid's verdicts differ.
    pub disagreement_share: f64,
    /// RMS of Δ_fit − Δ_sim over the designs next to the simulated crossover \[m/s\].
    pub fit_residual_near_line: f64,
    /// The paper's line against the grid crossover: mean |log10 m2| distance along km \[decades\].
    pub paper_vs_grid_log10_distance: Option<f64>,
}

/// Resolution of the fine grid on which fitted surfaces are contoured.
const FINE: usize = 201;

/// Runs the Fig. 5 analysis for `model` with second predictor `y`.
pub fn analyse(grid: &Fig5Grid, model: PolyModel, y: YVar) -> Result<Analysis, FitError> {
    let (nx, ny) = (grid.km.len(), grid.m2.len());
    let points = |v: &[Option<f64>]| {
        let (mut xs, mut ys, mut zs) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..ny {
            for i in 0..nx {
                if let Some(z) = v[j * nx + i] {
                    xs.push(grid.km[i]);
                    ys.push(y.of(grid.m2[j]));
                    zs.push(z);
                }
            }
        }
        (xs, ys, zs)
    };
    let (xc, yc, zc) = points(&grid.cvt);
    let (xs_, ys_, zs_) = points(&grid.sea);
    let fit_cvt = fit(model, &xc, &yc, &zc)?;
    let fit_sea = fit(model, &xs_, &ys_, &zs_)?;
    let delta_fit = |km: f64, m2: f64| fit_cvt.eval(km, y.of(m2)) - fit_sea.eval(km, y.of(m2));

    // (b) The simulated grid.
    let delta_sim: Vec<f64> =
        (0..nx * ny).map(|k| grid.cvt[k].unwrap_or(0.0) - grid.sea[k].unwrap_or(0.0)).collect();
    let grid_field = GridField {
        xs: grid.km.clone(),
        ys: grid.m2.clone(),
        values: delta_sim.clone(),
        log_x: false,
        log_y: true,
    };
    let grid_lines = isolines(&grid_field, 0.0);

    // (a) The fitted surfaces, on a fine grid uniform in km and in log10 m2.
    let (k0, k1) = (grid.km[0], grid.km[nx - 1]);
    let (l0, l1) = (grid.m2[0].log10(), grid.m2[ny - 1].log10());
    let fine_km: Vec<f64> =
        (0..FINE).map(|i| k0 + (k1 - k0) * i as f64 / (FINE - 1) as f64).collect();
    let fine_m2: Vec<f64> =
        (0..FINE).map(|j| 10f64.powf(l0 + (l1 - l0) * j as f64 / (FINE - 1) as f64)).collect();
    let mut fine = Vec::with_capacity(FINE * FINE);
    for &m2 in &fine_m2 {
        for &km in &fine_km {
            fine.push(delta_fit(km, m2));
        }
    }
    let fit_lines = isolines(
        &GridField { xs: fine_km, ys: fine_m2, values: fine, log_x: false, log_y: true },
        0.0,
    );

    // Verdicts on the simulated designs where both lifted off.
    let paper_line = Line::through(
        (PAPER_LINE[0].0, PAPER_LINE[0].1.log10()),
        (PAPER_LINE[1].0, PAPER_LINE[1].1.log10()),
    );
    let (mut n, mut wins_sim, mut wins_fit, mut wins_paper, mut differ) = (0usize, 0, 0, 0, 0);
    for j in 0..ny {
        for i in 0..nx {
            let k = j * nx + i;
            if grid.cvt[k].is_none() || grid.sea[k].is_none() {
                continue;
            }
            n += 1;
            let sim = delta_sim[k] > 0.0;
            let fitted = delta_fit(grid.km[i], grid.m2[j]) > 0.0;
            wins_sim += sim as usize;
            wins_fit += fitted as usize;
            wins_paper += (grid.m2[j].log10() > paper_line.at(grid.km[i])) as usize;
            differ += (sim != fitted) as usize;
        }
    }
    let share = |w: usize| if n == 0 { f64::NAN } else { w as f64 / n as f64 };

    // Designs next to the simulated crossover: a neighbour on the other side.
    let mut near = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let k = j * nx + i;
            let s = delta_sim[k] > 0.0;
            let flips = [(i + 1, j), (i, j + 1)]
                .iter()
                .any(|&(a, b)| a < nx && b < ny && (delta_sim[b * nx + a] > 0.0) != s);
            if flips && grid.cvt[k].is_some() && grid.sea[k].is_some() {
                near.push((delta_fit(grid.km[i], grid.m2[j]) - delta_sim[k]).powi(2));
            }
        }
    }
    let rms = if near.is_empty() {
        f64::NAN
    } else {
        (near.iter().sum::<f64>() / near.len() as f64).sqrt()
    };

    let grid_summary = LineSummary::of(&grid_lines);
    let paper_vs_grid = {
        let d: Vec<f64> = grid_lines
            .iter()
            .flatten()
            .map(|&(km, m2)| (m2.log10() - paper_line.at(km)).abs())
            .collect();
        (!d.is_empty()).then(|| d.iter().sum::<f64>() / d.len() as f64)
    };
    let paper_poly = vec![PAPER_LINE.to_vec()];
    Ok(Analysis {
        model: model.name(),
        y,
        left_out_cvt: grid.cvt.iter().filter(|v| v.is_none()).count(),
        left_out_sea: grid.sea.iter().filter(|v| v.is_none()).count(),
        fit_cvt,
        fit_sea,
        from_fit: Crossover {
            method: model.name(),
            summary: LineSummary::of(&fit_lines),
            polylines: fit_lines,
            csea_wins_share: share(wins_fit),
        },
        from_grid: Crossover {
            method: "grid".into(),
            summary: grid_summary,
            polylines: grid_lines,
            csea_wins_share: share(wins_sim),
        },
        paper: Crossover {
            method: "paper".into(),
            summary: LineSummary::of(&paper_poly),
            polylines: paper_poly,
            csea_wins_share: share(wins_paper),
        },
        disagreement_share: share(differ),
        fit_residual_near_line: rms,
        paper_vs_grid_log10_distance: paper_vs_grid,
    })
}
