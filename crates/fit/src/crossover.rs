//! Where design A beats design B (Fig. 5: C-SEA against SEA): the zero isoline of
//! Δ = v_max(A) − v_max(B) over a plane (x, y) of a results cube (Fig. 5: (km, m2)), from the
//! fitted surfaces and from the simulated grid itself, with straight-line summaries, and on the
//! Fig. 5 plane beside the paper's red line (from (km, m2) = (0, 0.1 kg) to (3 N·s/m, 0.001 kg)).

use ndarray::ArrayView2;
use serde::Serialize;

use crate::isoline::{GridField, Line, Polyline, isolines, restrict};
use crate::poly::{Fit, FitError, PolyModel, fit_plane};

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

/// v_max of designs A and B over one plane of a results cube: `a[[j, i]]` is v_max of A at
/// (x\[i\], y\[j\]), NaN where its stroke did not lift off. `log_x`/`log_y`: the axis is spaced
/// evenly in log (the paper's "exponential manner" for m2): between samples it is interpolated so,
/// and the fitted surfaces are contoured on a grid uniform in log.
#[derive(Debug, Clone, PartialEq)]
pub struct Plane<'a> {
    /// x values, increasing (Fig. 5: km \[N·s/m\]).
    pub x: &'a [f64],
    /// y values, increasing (Fig. 5: m2 \[kg\]).
    pub y: &'a [f64],
    pub a: ArrayView2<'a, f64>,
    pub b: ArrayView2<'a, f64>,
    pub log_x: bool,
    pub log_y: bool,
}

/// Summaries of one crossover polyline set: where it crosses stated motor masses (the crossover is
/// nearly vertical in (km, log m2), so a straight line's slope says little of it), and the
/// straight lines fitted to it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LineSummary {
    /// The crossover's km at each m2 of [`KM_AT_M2`].
    pub km_at: Vec<KmAt>,
    /// log10(m2) = intercept + slope·km.
    pub log10_m2: Option<Line>,
    /// m2 = intercept + slope·km.
    pub m2: Option<Line>,
}

/// The m2 values \[kg\] at which a crossover's km is stated: 1, 3, 10 and 30 g.
pub const KM_AT_M2: [f64; 4] = [0.001, 0.003, 0.01, 0.03];

/// Where a crossover crosses one motor mass.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KmAt {
    /// The motor's moving mass \[kg\].
    pub m2: f64,
    /// Each km \[N·s/m\] where a crossover line crosses it, in increasing order (none: it does
    /// not).
    pub km: Vec<f64>,
}

impl LineSummary {
    pub fn of(lines: &[Polyline]) -> LineSummary {
        LineSummary {
            km_at: KM_AT_M2.iter().map(|&m2| KmAt { m2, km: crossings(lines, m2) }).collect(),
            log10_m2: Line::fit(lines, f64::log10),
            m2: Line::fit(lines, |y| y),
        }
    }
}

/// The km \[N·s/m\] where the polylines (in (km, m2)) cross m2, interpolated in log m2, in
/// increasing order.
pub fn crossings(lines: &[Polyline], m2: f64) -> Vec<f64> {
    let l = m2.log10();
    let mut out = Vec::new();
    for line in lines {
        for w in line.windows(2) {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            let (a, b) = (y0.log10(), y1.log10());
            if a == b || (l - a) * (l - b) > 0.0 {
                continue;
            }
            let t = (l - a) / (b - a);
            out.push(x0 + t * (x1 - x0));
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    out
}

/// One way of locating the crossover.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Crossover {
    /// `grid`, a fit model such as `poly23`, or `paper`.
    pub method: String,
    /// Zero isolines of Δ in (km, m2), open polylines.
    pub polylines: Vec<Polyline>,
    pub summary: LineSummary,
    /// Share of the simulated designs where both lifted off (`Analysis::counts.both`, the
    /// denominator of every share) on which this method says C-SEA wins.
    pub csea_wins_share: f64,
}

/// How the designs of a plane ended: both strokes lifted off (the designs every share and every
/// crossover is about), only A's, only B's, or neither (`no_lift_off` or `diverged`: decided by
/// the horizon, never a win or a loss); and the grid edges along which a stroke stops lifting off
/// (a lift-off boundary, not a crossover).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct LiftCounts {
    pub both: usize,
    pub only_a: usize,
    pub only_b: usize,
    pub neither: usize,
    pub boundary_edges: usize,
}

impl LiftCounts {
    fn of(a: &ArrayView2<f64>, b: &ArrayView2<f64>) -> LiftCounts {
        let mut c = LiftCounts { both: 0, only_a: 0, only_b: 0, neither: 0, boundary_edges: 0 };
        for (&x, &y) in a.iter().zip(b.iter()) {
            match (!x.is_nan(), !y.is_nan()) {
                (true, true) => c.both += 1,
                (true, false) => c.only_a += 1,
                (false, true) => c.only_b += 1,
                (false, false) => c.neither += 1,
            }
        }
        let (ny, nx) = a.dim();
        let status = |j: usize, i: usize| (a[[j, i]].is_nan(), b[[j, i]].is_nan());
        for j in 0..ny {
            for i in 0..nx {
                let here = status(j, i);
                c.boundary_edges += usize::from(i + 1 < nx && status(j, i + 1) != here)
                    + usize::from(j + 1 < ny && status(j + 1, i) != here);
            }
        }
        c
    }

    /// Designs where at least one stroke did not lift off.
    pub fn undecided(&self) -> usize {
        self.only_a + self.only_b + self.neither
    }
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
    /// How the designs ended; every share is over `counts.both`.
    pub counts: LiftCounts,
    /// (a) from the fitted surfaces.
    pub from_fit: Crossover,
    /// (b) from the simulated grid (marching squares on Δ, kept only inside cells whose every
    /// corner lifted off both ways: a crossover needs both strokes; where one stops lifting off
    /// the grid has a lift-off boundary instead, counted in `counts.boundary_edges`).
    pub from_grid: Crossover,
    /// The paper's red line (on the Fig. 5 plane only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper: Option<Crossover>,
    /// Share of designs on which the fit's and the grid's verdicts differ.
    pub disagreement_share: f64,
    /// RMS of Δ_fit − Δ_sim over the designs next to the simulated crossover \[m/s\].
    pub fit_residual_near_line: f64,
    /// The paper's line against the grid crossover: mean |log10 m2| distance along km \[decades\].
    pub paper_vs_grid_log10_distance: Option<f64>,
}

/// Resolution of the fine grid on which fitted surfaces are contoured.
const FINE: usize = 201;

/// Runs the crossover analysis of `plane` for `model` with second predictor `y` (`y` itself, or
/// its log10); with `paper`, the plane is Fig. 5's (km, m2) and the paper's line is compared too.
pub fn analyse(
    plane: &Plane,
    model: PolyModel,
    y: YVar,
    paper: bool,
) -> Result<Analysis, FitError> {
    let (xs, ys) = (plane.x, plane.y);
    let (nx, ny) = (xs.len(), ys.len());
    let fit_cvt = fit_plane(model, xs, ys, plane.a.view(), |v| y.of(v))?;
    let fit_sea = fit_plane(model, xs, ys, plane.b.view(), |v| y.of(v))?;
    let delta_fit = |x: f64, v: f64| fit_cvt.eval(x, y.of(v)) - fit_sea.eval(x, y.of(v));

    // (b) The simulated grid; a stroke that did not lift off counts as v_max = 0.
    let or0 = |v: f64| if v.is_nan() { 0.0 } else { v };
    let delta_sim =
        ndarray::Zip::from(&plane.a).and(&plane.b).map_collect(|&a, &b| or0(a) - or0(b));
    let lifted = |j: usize, i: usize| !plane.a[[j, i]].is_nan() && !plane.b[[j, i]].is_nan();
    let grid_field =
        GridField { xs, ys, values: delta_sim.view(), log_x: plane.log_x, log_y: plane.log_y };
    let both = ndarray::Array2::from_shape_fn((ny, nx), |(j, i)| lifted(j, i));
    let grid_lines = restrict(isolines(&grid_field, 0.0), xs, ys, &both.view());

    // (a) The fitted surfaces' zero isoline.
    let fit_lines = fit_isolines(plane, &delta_fit);

    // Verdicts on the simulated designs where both lifted off.
    let paper_line = Line::through(
        (PAPER_LINE[0].0, PAPER_LINE[0].1.log10()),
        (PAPER_LINE[1].0, PAPER_LINE[1].1.log10()),
    );
    let (mut n, mut wins_sim, mut wins_fit, mut wins_paper, mut differ) = (0usize, 0, 0, 0, 0);
    for j in 0..ny {
        for i in 0..nx {
            if !lifted(j, i) {
                continue;
            }
            n += 1;
            let sim = delta_sim[[j, i]] > 0.0;
            let fitted = delta_fit(xs[i], ys[j]) > 0.0;
            wins_sim += sim as usize;
            wins_fit += fitted as usize;
            wins_paper += (ys[j].log10() > paper_line.at(xs[i])) as usize;
            differ += (sim != fitted) as usize;
        }
    }
    let share = |w: usize| if n == 0 { f64::NAN } else { w as f64 / n as f64 };

    let rms = residual_near_crossover(plane, &delta_sim.view(), &delta_fit);

    let grid_summary = LineSummary::of(&grid_lines);
    let paper_vs_grid = paper
        .then(|| {
            let d: Vec<f64> = grid_lines
                .iter()
                .flatten()
                .map(|&(km, m2)| (m2.log10() - paper_line.at(km)).abs())
                .collect();
            (!d.is_empty()).then(|| d.iter().sum::<f64>() / d.len() as f64)
        })
        .flatten();
    let paper_poly = vec![PAPER_LINE.to_vec()];
    Ok(Analysis {
        model: model.name(),
        y,
        left_out_cvt: plane.a.iter().filter(|v| v.is_nan()).count(),
        left_out_sea: plane.b.iter().filter(|v| v.is_nan()).count(),
        counts: LiftCounts::of(&plane.a, &plane.b),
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
        paper: paper.then(|| Crossover {
            method: "paper".into(),
            summary: LineSummary::of(&paper_poly),
            polylines: paper_poly,
            csea_wins_share: share(wins_paper),
        }),
        disagreement_share: share(differ),
        fit_residual_near_line: rms,
        paper_vs_grid_log10_distance: paper_vs_grid,
    })
}

/// The zero isoline of Δ of the fitted surfaces (`delta_fit(x, y)`), contoured on a fine grid
/// uniform in each axis (in log where the plane's axis is spaced so).
fn fit_isolines(plane: &Plane, delta_fit: &dyn Fn(f64, f64) -> f64) -> Vec<Polyline> {
    let fine_axis = |v: &[f64], log: bool| -> Vec<f64> {
        let (lo, hi) = (v[0], v[v.len() - 1]);
        let n = (FINE - 1) as f64;
        if log {
            let (l0, l1) = (lo.log10(), hi.log10());
            (0..FINE).map(|k| 10f64.powf(l0 + (l1 - l0) * k as f64 / n)).collect()
        } else {
            (0..FINE).map(|k| lo + (hi - lo) * k as f64 / n).collect()
        }
    };
    let (fine_x, fine_y) = (fine_axis(plane.x, plane.log_x), fine_axis(plane.y, plane.log_y));
    let fine =
        ndarray::Array2::from_shape_fn((FINE, FINE), |(j, i)| delta_fit(fine_x[i], fine_y[j]));
    isolines(
        &GridField {
            xs: &fine_x,
            ys: &fine_y,
            values: fine.view(),
            log_x: plane.log_x,
            log_y: plane.log_y,
        },
        0.0,
    )
}

/// The RMS of fit minus simulation over the designs next to the simulated crossover (a
/// neighbour on the other side of Δ = 0, both strokes lifted off); NaN where there are none.
fn residual_near_crossover(
    plane: &Plane,
    delta_sim: &ndarray::ArrayView2<f64>,
    delta_fit: &dyn Fn(f64, f64) -> f64,
) -> f64 {
    let (xs, ys) = (plane.x, plane.y);
    let (nx, ny) = (xs.len(), ys.len());
    let lifted = |j: usize, i: usize| !plane.a[[j, i]].is_nan() && !plane.b[[j, i]].is_nan();
    let mut near = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let s = delta_sim[[j, i]] > 0.0;
            let flips = [(i + 1, j), (i, j + 1)]
                .iter()
                .any(|&(a, b)| a < nx && b < ny && (delta_sim[[b, a]] > 0.0) != s);
            if flips && lifted(j, i) {
                near.push((delta_fit(xs[i], ys[j]) - delta_sim[[j, i]]).powi(2));
            }
        }
    }
    if near.is_empty() { f64::NAN } else { (near.iter().sum::<f64>() / near.len() as f64).sqrt() }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Δ = x − 0.5 on the unit square, with B failing (NaN) for y > 0.6: the grid crossover is the
    /// line x = 0.5 where both lift off and stops at the lift-off boundary; the shares are over the
    /// designs where both lift off; the failed points are counted apart.
    #[test]
    fn a_crossover_needs_both_strokes_and_failures_are_counted_apart() {
        let n = 11;
        let xs: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
        let ys = xs.clone();
        let a = ndarray::Array2::from_shape_fn((n, n), |(_, i)| 1.0 + xs[i]);
        let b = ndarray::Array2::from_shape_fn(
            (n, n),
            |(j, _)| if ys[j] > 0.6 { f64::NAN } else { 1.5 },
        );
        let plane = Plane { x: &xs, y: &ys, a: a.view(), b: b.view(), log_x: false, log_y: false };
        let r = analyse(&plane, PolyModel::parse("poly11").unwrap(), YVar::M2, false).unwrap();
        let lifted_rows = ys.iter().filter(|&&y| y <= 0.6).count();
        assert_eq!(r.counts.both, lifted_rows * n);
        assert_eq!(
            (r.counts.only_a, r.counts.only_b, r.counts.neither),
            ((n - lifted_rows) * n, 0, 0)
        );
        // One horizontal boundary between the last lifted row and the first failed one.
        assert_eq!(r.counts.boundary_edges, n);
        assert!(!r.from_grid.polylines.is_empty());
        for &(x, y) in r.from_grid.polylines.iter().flatten() {
            assert!((x - 0.5).abs() < 1e-9 && y <= 0.6 + 1e-12, "({x}, {y})");
        }
        // A wins where x > 0.5: 5 of 11 columns, over the designs where both lift off.
        assert!((r.from_grid.csea_wins_share - 5.0 / 11.0).abs() < 1e-12);
    }
}
