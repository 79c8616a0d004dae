//! Variance-based sensitivity: first-order, total and second-order Sobol' indices of a model's
//! outputs on a Saltelli sample, with bootstrap confidence intervals.
//!
//! The estimators are those of SALib 1.6's `analyze.sobol`, so that on the same outputs the two
//! agree to rounding:
//! - the outputs are first standardised, y ← (y − mean y) / std y (population std);
//! - V = var([A; B]) (population), the variance of the A and B rows together;
//! - S1_i = mean(B·(A_B^(i) − A)) / V (Saltelli et al. 2010, their eq. (b));
//! - ST_i = mean((A − A_B^(i))²) / (2V) (Jansen 1999, as Saltelli et al. 2010, eq. (f));
//! - S2_ij = mean(B_A^(i)·A_B^(j) − A·B) / V − S1_i − S1_j (Saltelli 2002);
//! - an index is 0 where the rows it reads are constant (range ≤ machine epsilon) or V ≤ ε;
//! - its interval is ±z·s over `resamples` bootstrap draws of the N base points (s the draws'
//!   standard deviation with n − 1, z the normal quantile of (1 + level)/2).
//!
//! The draws come from this crate's seeded generator, not numpy's, so the intervals agree with
//! SALib's in distribution only.

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, Normal};

use crate::saltelli::Layout;

/// How the intervals are drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bootstrap {
    /// Draws (SALib's `num_resamples`, default 100).
    pub resamples: usize,
    /// Confidence level of the intervals, in (0, 1) (default 0.95).
    pub level: f64,
    pub seed: u64,
}

impl Default for Bootstrap {
    fn default() -> Bootstrap {
        Bootstrap { resamples: 100, level: 0.95, seed: 0 }
    }
}

/// The indices of d parameters, in their order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Indices {
    pub s1: Vec<f64>,
    /// Half-width of S1's interval.
    pub s1_conf: Vec<f64>,
    pub st: Vec<f64>,
    pub st_conf: Vec<f64>,
    /// `s2[i][j]` for i < j (NaN elsewhere), where the layout has the B_A rows.
    pub s2: Option<Vec<Vec<f64>>>,
    pub s2_conf: Option<Vec<Vec<f64>>>,
}

/// Why the indices cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IndicesError {
    #[error("{got} outputs for a Saltelli layout of {want} rows")]
    Rows { got: usize, want: usize },
    #[error("output {row} is {value}: every output must be a finite number")]
    NotFinite { row: usize, value: f64 },
    #[error("confidence level {0} is not allowed: expected a number in (0, 1)")]
    Level(f64),
    #[error("{0} bootstrap resamples is not allowed: expected at least 2")]
    Resamples(usize),
}

impl IndicesError {
    /// Outputs, a level or resamples the indices cannot take are the user's input (exit code 2).
    pub fn is_input(&self) -> bool {
        true
    }
}

/// The rows of one base point's block, split by role.
struct Split {
    a: Vec<f64>,
    b: Vec<f64>,
    /// ab[j][i]: row A_B^(j) of base point i.
    ab: Vec<Vec<f64>>,
    ba: Vec<Vec<f64>>,
}

impl Split {
    fn of(y: &[f64], l: Layout) -> Split {
        let (d, step) = (l.params, l.step());
        let col = |k: usize| -> Vec<f64> { y.iter().skip(k).step_by(step).copied().collect() };
        Split {
            a: col(0),
            b: col(step - 1),
            ab: (0..d).map(|j| col(j + 1)).collect(),
            ba: if l.second_order { (0..d).map(|j| col(j + 1 + d)).collect() } else { Vec::new() },
        }
    }

    /// The same roles at base points `draw` (a bootstrap resample).
    fn at(&self, draw: &[usize]) -> Split {
        let pick = |v: &[f64]| -> Vec<f64> { draw.iter().map(|&i| v[i]).collect() };
        Split {
            a: pick(&self.a),
            b: pick(&self.b),
            ab: self.ab.iter().map(|v| pick(v)).collect(),
            ba: self.ba.iter().map(|v| pick(v)).collect(),
        }
    }
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = xs.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    s / n as f64
}

/// The estimators over one set of rows: V and whether A and B are constant, computed once.
struct Estimator<'a> {
    s: &'a Split,
    var: f64,
    constant: bool,
}

impl<'a> Estimator<'a> {
    fn new(s: &'a Split) -> Estimator<'a> {
        let both = || s.a.iter().chain(&s.b).copied();
        let (lo, hi) =
            both().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(x), h.max(x)));
        let m = mean(both());
        let var = mean(both().map(|x| (x - m) * (x - m)));
        // NaN-free outputs (checked): a range at most ε means constant.
        Estimator { s, var, constant: hi - lo <= f64::EPSILON }
    }

    fn ratio(&self, numerator: f64) -> f64 {
        if self.constant || self.var <= f64::EPSILON { 0.0 } else { numerator / self.var }
    }

    fn first(&self, j: usize) -> f64 {
        let s = self.s;
        self.ratio(mean(s.b.iter().zip(&s.ab[j]).zip(&s.a).map(|((b, ab), a)| b * (ab - a))))
    }

    fn total(&self, j: usize) -> f64 {
        let s = self.s;
        self.ratio(0.5 * mean(s.a.iter().zip(&s.ab[j]).map(|(a, ab)| (a - ab) * (a - ab))))
    }

    fn second(&self, j: usize, k: usize) -> f64 {
        let s = self.s;
        let terms = s.ba[j].iter().zip(&s.ab[k]).zip(s.a.iter().zip(&s.b));
        let vjk = self.ratio(mean(terms.map(|((ba, ab), (a, b))| ba * ab - a * b)));
        if self.constant {
            return 0.0;
        }
        vjk - self.first(j) - self.first(k)
    }
}

/// Standard deviation with n − 1.
fn std1(xs: &[f64]) -> f64 {
    let m = mean(xs.iter().copied());
    (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (xs.len() - 1) as f64).sqrt()
}

/// The Sobol' indices of outputs `y`, in the row order of `layout` (SALib's).
pub fn sobol_indices(y: &[f64], layout: Layout, boot: Bootstrap) -> Result<Indices, IndicesError> {
    if y.len() != layout.rows() {
        return Err(IndicesError::Rows { got: y.len(), want: layout.rows() });
    }
    if let Some((row, &value)) = y.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(IndicesError::NotFinite { row, value });
    }
    if !(boot.level > 0.0 && boot.level < 1.0) {
        return Err(IndicesError::Level(boot.level));
    }
    if boot.resamples < 2 {
        return Err(IndicesError::Resamples(boot.resamples));
    }
    // Standardised as SALib does (a constant output stays constant: zeros).
    let m = mean(y.iter().copied());
    let sd = mean(y.iter().map(|x| (x - m) * (x - m))).sqrt();
    let y: Vec<f64> = y.iter().map(|x| if sd > 0.0 { (x - m) / sd } else { 0.0 }).collect();
    let split = Split::of(&y, layout);
    let d = layout.params;
    let n = layout.base;

    let full = Estimator::new(&split);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(boot.seed);
    let draws: Vec<Split> = (0..boot.resamples)
        .map(|_| {
            let draw: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
            split.at(&draw)
        })
        .collect();
    let estimators: Vec<Estimator> = draws.iter().map(Estimator::new).collect();
    let z = Normal::standard().inverse_cdf(0.5 + boot.level / 2.0);
    let conf = |f: &dyn Fn(&Estimator) -> f64| -> f64 {
        let values: Vec<f64> = estimators.iter().map(f).collect();
        // SALib's S1 and ST intervals are 0 where every drawn A and B row is the same.
        if estimators.iter().all(|e| e.constant) { 0.0 } else { z * std1(&values) }
    };

    let s1 = (0..d).map(|j| full.first(j)).collect();
    let s1_conf = (0..d).map(|j| conf(&|e| e.first(j))).collect();
    let st = (0..d).map(|j| full.total(j)).collect();
    let st_conf = (0..d).map(|j| conf(&|e| e.total(j))).collect();
    let (s2, s2_conf) = match layout.second_order {
        false => (None, None),
        true => {
            let matrix = |f: &dyn Fn(usize, usize) -> f64| -> Vec<Vec<f64>> {
                (0..d)
                    .map(|j| (0..d).map(|k| if j < k { f(j, k) } else { f64::NAN }).collect())
                    .collect()
            };
            (
                Some(matrix(&|j, k| full.second(j, k))),
                Some(matrix(&|j, k| conf(&|e| e.second(j, k)))),
            )
        }
    };
    Ok(Indices { s1, s1_conf, st, st_conf, s2, s2_conf })
}
