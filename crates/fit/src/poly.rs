//! Polynomial surfaces z ≈ f(x, y) with the semantics of MATLAB's Curve Fitting Toolbox `polyIJ`:
//! i is the largest power of x, j the largest power of y, and the total degree is at most
//! max(i, j). Terms are ordered by total degree, then by decreasing power of x, and named `pAB`
//! (x^A·y^B): poly23 has the 9 terms p00, p10, p01, p20, p11, p02, p21, p12, p03.
//!
//! As with MATLAB's `'Normalize','on'`, each predictor is centred on its mean and scaled by its
//! sample standard deviation before fitting; the least-squares problem is solved by faer's
//! column-pivoted QR (no normal equations). Coefficients are reported for the normalised
//! predictors and, expanded binomially, in original units.

use serde::Serialize;
use thiserror::Error;

use faer::Mat;
use faer::linalg::solvers::SolveLstsq;
use ndarray::ArrayView2;
use rayon::prelude::*;

/// A `polyIJ` model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct PolyModel {
    /// Largest power of x (I).
    pub deg_x: u32,
    /// Largest power of y (J).
    pub deg_y: u32,
}

/// Why a fit could not be made.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FitError {
    #[error("unknown model `{0}`: expected polyIJ with I, J from 0 to 5, e.g. poly23")]
    Model(String),
    #[error(
        "{n} points are too few for {model} ({terms} terms): a fit needs more points than terms"
    )]
    TooFew { model: String, n: usize, terms: usize },
    #[error("x, y and z have different lengths ({0}, {1}, {2})")]
    Lengths(usize, usize, usize),
    #[error(
        "a predictor is constant or not finite (standard deviation {0}): it cannot be normalised"
    )]
    Degenerate(f64),
}

impl std::str::FromStr for PolyModel {
    type Err = FitError;

    /// `polyIJ` with I, J from 0 to 5 (MATLAB's names).
    fn from_str(name: &str) -> Result<PolyModel, FitError> {
        PolyModel::parse(name)
    }
}

impl FitError {
    /// Every fit error comes from the data or the model asked for (exit code 2).
    pub fn is_input(&self) -> bool {
        true
    }
}

impl PolyModel {
    /// Parses `polyIJ`, e.g. `poly23`.
    pub fn parse(name: &str) -> Result<PolyModel, FitError> {
        let digits = name.strip_prefix("poly").filter(|d| d.len() == 2);
        let parsed = digits.and_then(|d| {
            let mut c = d.chars().map(|c| c.to_digit(10));
            Some((c.next()??, c.next()??))
        });
        match parsed {
            Some((i, j)) if i <= 5 && j <= 5 => Ok(PolyModel { deg_x: i, deg_y: j }),
            _ => Err(FitError::Model(name.to_string())),
        }
    }

    /// The model's name, `polyIJ`.
    pub fn name(&self) -> String {
        format!("poly{}{}", self.deg_x, self.deg_y)
    }

    /// The terms (power of x, power of y) in MATLAB's order.
    pub fn terms(&self) -> Vec<(u32, u32)> {
        let max = self.deg_x.max(self.deg_y);
        let mut t = Vec::new();
        for d in 0..=max {
            for px in (0..=d).rev() {
                let py = d - px;
                if px <= self.deg_x && py <= self.deg_y {
                    t.push((px, py));
                }
            }
        }
        t
    }
}

/// MATLAB's goodness-of-fit statistics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gof {
    /// Sum of squared residuals.
    pub sse: f64,
    /// 1 − SSE/SST.
    pub r2: f64,
    /// 1 − (SSE/dfe)/(SST/(n − 1)).
    pub adj_r2: f64,
    /// sqrt(SSE/dfe).
    pub rmse: f64,
    /// Degrees of freedom of the error, n − m.
    pub dfe: usize,
}

/// One fitted coefficient.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Coefficient {
    /// `pAB`: the coefficient of x^A·y^B.
    pub name: String,
    pub power_x: u32,
    pub power_y: u32,
    /// For the normalised predictors ((x − mean)/std, (y − mean)/std).
    pub normalized: f64,
    /// For the predictors in original units.
    pub original: f64,
}

/// A fitted surface.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    pub model: String,
    pub coefficients: Vec<Coefficient>,
    pub gof: Gof,
    /// Points fitted.
    pub n: usize,
    /// Mean and sample standard deviation of x and of y (the normalisation).
    pub x_mean: f64,
    pub x_std: f64,
    pub y_mean: f64,
    pub y_std: f64,
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

fn binomial(n: u32, k: u32) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Rows of a plane per block of the streaming least squares: about 2^16 points each.
const BLOCK_POINTS: usize = 1 << 16;

/// Fits `model` to the points of a plane: z\[\[j, i\]\] at (x\[i\], g(y\[j\])), NaN values left out.
///
/// Up to [`BLOCK_POINTS`] points the points are gathered and fitted by [`fit`]. Beyond, the fit
/// streams with bounded memory: a first pass over the rows gives MATLAB's normalisation (means,
/// then standard deviations) and z's mean; then each block of rows becomes its design matrix
/// augmented by z, whose QR factor R (m + 1 square) is all that is kept (a tall-skinny QR: the
/// blocks in parallel, stacked in row order, so the result does not depend on the thread count);
/// the stacked factors are solved by column-pivoted QR, which gives the same least-squares solution
/// as the whole matrix; SSE and SST come from a last pass over the blocks. Never normal equations.
pub fn fit_plane(
    model: PolyModel,
    x: &[f64],
    y: &[f64],
    z: ArrayView2<f64>,
    g: impl Fn(f64) -> f64 + Sync,
) -> Result<Fit, FitError> {
    let n = z.iter().filter(|v| !v.is_nan()).count();
    if n <= BLOCK_POINTS {
        let (mut px, mut py, mut pz) = (Vec::new(), Vec::new(), Vec::new());
        for ((j, i), &v) in z.indexed_iter() {
            if !v.is_nan() {
                px.push(x[i]);
                py.push(g(y[j]));
                pz.push(v);
            }
        }
        return fit(model, &px, &py, &pz);
    }
    let terms = model.terms();
    let m = terms.len();
    let (ny, nx) = z.dim();
    let rows = (BLOCK_POINTS / nx.max(1)).max(1);
    let blocks: Vec<(usize, usize)> =
        (0..ny.div_ceil(rows)).map(|b| (b * rows, ((b + 1) * rows).min(ny))).collect();
    // Each block's points in row order, as (x, predictor y, z).
    let g = &g;
    let points = |(j0, j1): (usize, usize)| {
        (j0..j1).flat_map(move |j| {
            let gy = g(y[j]);
            (0..nx).filter_map(move |i| {
                let v = z[[j, i]];
                (!v.is_nan()).then_some((x[i], gy, v))
            })
        })
    };
    // Pass 1: sums, then sums of squared deviations, per block in order.
    let sums: Vec<[f64; 3]> = blocks
        .par_iter()
        .map(|&b| points(b).fold([0.0; 3], |a, (u, v, w)| [a[0] + u, a[1] + v, a[2] + w]))
        .collect();
    let total = sums.iter().fold([0.0; 3], |a, s| [a[0] + s[0], a[1] + s[1], a[2] + s[2]]);
    let (xm, ym, zm) = (total[0] / n as f64, total[1] / n as f64, total[2] / n as f64);
    let devs: Vec<[f64; 3]> = blocks
        .par_iter()
        .map(|&b| {
            points(b).fold([0.0; 3], |a, (u, v, w)| {
                [a[0] + (u - xm).powi(2), a[1] + (v - ym).powi(2), a[2] + (w - zm).powi(2)]
            })
        })
        .collect();
    let dev = devs.iter().fold([0.0; 3], |a, s| [a[0] + s[0], a[1] + s[1], a[2] + s[2]]);
    let (xs, ys) = ((dev[0] / (n - 1) as f64).sqrt(), (dev[1] / (n - 1) as f64).sqrt());
    let sst = dev[2];
    for s in [xs, ys] {
        if !(s.is_finite() && s > 0.0) {
            return Err(FitError::Degenerate(s));
        }
    }
    let row = |u: f64, v: f64, c: usize| {
        let (px, py) = terms[c];
        ((u - xm) / xs).powi(px as i32) * ((v - ym) / ys).powi(py as i32)
    };
    // Pass 2: the R factor of each block's [A | z].
    let factors: Vec<Mat<f64>> = blocks
        .par_iter()
        .map(|&b| {
            let pts: Vec<(f64, f64, f64)> = points(b).collect();
            if pts.is_empty() {
                return Mat::<f64>::zeros(0, m + 1);
            }
            let a = Mat::<f64>::from_fn(pts.len(), m + 1, |r, c| {
                let (u, v, w) = pts[r];
                if c < m { row(u, v, c) } else { w }
            });
            let r = a.qr();
            let k = pts.len().min(m + 1);
            Mat::<f64>::from_fn(k, m + 1, |i, j| if j >= i { r.thin_R()[(i, j)] } else { 0.0 })
        })
        .collect();
    let beta = solve_stacked(&factors, m);
    // Pass 3: the residuals, block by block.
    let sse_parts: Vec<f64> = blocks
        .par_iter()
        .map(|&b| {
            points(b)
                .map(|(u, v, w)| (w - (0..m).map(|c| row(u, v, c) * beta[c]).sum::<f64>()).powi(2))
                .sum()
        })
        .collect();
    let sse: f64 = sse_parts.iter().sum();
    Ok(finish(model, n, beta, sse, sst, (xm, xs), (ym, ys)))
}

/// The least-squares solution of the blocks' stacked R factors of [A | z] (each `m + 1` wide):
/// the same as that of the whole matrix, by column-pivoted QR.
fn solve_stacked(factors: &[Mat<f64>], m: usize) -> Vec<f64> {
    let stacked_rows: usize = factors.iter().map(|f| f.nrows()).sum();
    let mut a = Mat::<f64>::zeros(stacked_rows, m);
    let mut rhs = Mat::<f64>::zeros(stacked_rows, 1);
    let mut at = 0;
    for f in factors {
        for i in 0..f.nrows() {
            for c in 0..m {
                a[(at + i, c)] = f[(i, c)];
            }
            rhs[(at + i, 0)] = f[(i, m)];
        }
        at += f.nrows();
    }
    let sol = a.col_piv_qr().solve_lstsq(&rhs);
    (0..m).map(|i| sol[(i, 0)]).collect()
}

/// Fits `model` to the points (x\[k\], y\[k\], z\[k\]).
pub fn fit(model: PolyModel, x: &[f64], y: &[f64], z: &[f64]) -> Result<Fit, FitError> {
    if x.len() != y.len() || x.len() != z.len() {
        return Err(FitError::Lengths(x.len(), y.len(), z.len()));
    }
    let terms = model.terms();
    let (n, m) = (x.len(), terms.len());
    if n <= m {
        return Err(FitError::TooFew { model: model.name(), n, terms: m });
    }
    let (xm, xs) = mean_std(x);
    let (ym, ys) = mean_std(y);
    for s in [xs, ys] {
        if !(s.is_finite() && s > 0.0) {
            return Err(FitError::Degenerate(s));
        }
    }
    let a = Mat::<f64>::from_fn(n, m, |r, c| {
        let (px, py) = terms[c];
        ((x[r] - xm) / xs).powi(px as i32) * ((y[r] - ym) / ys).powi(py as i32)
    });
    let b = Mat::<f64>::from_fn(n, 1, |r, _| z[r]);
    let sol = a.col_piv_qr().solve_lstsq(&b);
    let beta: Vec<f64> = (0..m).map(|i| sol[(i, 0)]).collect();

    let fitted = |r: usize| (0..m).map(|c| a[(r, c)] * beta[c]).sum::<f64>();
    let sse: f64 = (0..n).map(|r| (z[r] - fitted(r)).powi(2)).sum();
    let zm = z.iter().sum::<f64>() / n as f64;
    let sst: f64 = z.iter().map(|v| (v - zm).powi(2)).sum();
    Ok(finish(model, n, beta, sse, sst, (xm, xs), (ym, ys)))
}

/// The fit from its normalised coefficients: goodness of fit, coefficients in original units.
fn finish(
    model: PolyModel,
    n: usize,
    beta: Vec<f64>,
    sse: f64,
    sst: f64,
    (xm, xs): (f64, f64),
    (ym, ys): (f64, f64),
) -> Fit {
    let terms = model.terms();
    let m = terms.len();
    let dfe = n - m;
    let gof = Gof {
        sse,
        r2: 1.0 - sse / sst,
        adj_r2: 1.0 - (sse / dfe as f64) / (sst / (n - 1) as f64),
        rmse: (sse / dfe as f64).sqrt(),
        dfe,
    };

    // ((x − μx)/σx)^a = Σ_p C(a, p)·x^p·(−μx)^(a−p) / σx^a, likewise for y.
    let mut original = vec![0.0; m];
    for (c, &(a_pow, b_pow)) in terms.iter().enumerate() {
        for p in 0..=a_pow {
            for q in 0..=b_pow {
                let k = binomial(a_pow, p) * (-xm).powi((a_pow - p) as i32) / xs.powi(a_pow as i32)
                    * binomial(b_pow, q)
                    * (-ym).powi((b_pow - q) as i32)
                    / ys.powi(b_pow as i32);
                let slot =
                    terms.iter().position(|&t| t == (p, q)).expect("terms are downward closed");
                original[slot] += beta[c] * k;
            }
        }
    }
    let coefficients = terms
        .iter()
        .enumerate()
        .map(|(c, &(px, py))| Coefficient {
            name: format!("p{px}{py}"),
            power_x: px,
            power_y: py,
            normalized: beta[c],
            original: original[c],
        })
        .collect();
    Fit { model: model.name(), coefficients, gof, n, x_mean: xm, x_std: xs, y_mean: ym, y_std: ys }
}

impl Fit {
    /// The fitted surface at (x, y), evaluated in normalised predictors.
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        let (u, v) = ((x - self.x_mean) / self.x_std, (y - self.y_mean) / self.y_std);
        self.coefficients
            .iter()
            .map(|c| c.normalized * u.powi(c.power_x as i32) * v.powi(c.power_y as i32))
            .sum()
    }

    /// The surface evaluated from the coefficients in original units (for checks).
    pub fn eval_original(&self, x: f64, y: f64) -> f64 {
        self.coefficients
            .iter()
            .map(|c| c.original * x.powi(c.power_x as i32) * y.powi(c.power_y as i32))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poly23_has_matlabs_nine_terms_in_order() {
        let m = PolyModel::parse("poly23").unwrap();
        assert_eq!(
            m.terms(),
            vec![(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2), (2, 1), (1, 2), (0, 3)]
        );
        assert_eq!(PolyModel::parse("poly33").unwrap().terms().len(), 10);
        assert_eq!(PolyModel::parse("poly11").unwrap().terms(), vec![(0, 0), (1, 0), (0, 1)]);
        for bad in ["poly", "poly2", "poly234", "quad23", "poly9x"] {
            assert!(PolyModel::parse(bad).is_err(), "{bad}");
        }
    }
}
