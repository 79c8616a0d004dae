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
    Ok(Fit {
        model: model.name(),
        coefficients,
        gof,
        n,
        x_mean: xm,
        x_std: xs,
        y_mean: ym,
        y_std: ys,
    })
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
