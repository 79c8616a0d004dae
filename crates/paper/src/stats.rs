//! Order statistics of the gains and ratios the sections state.

use serde::Serialize;

/// Order statistics of gains (or ratios): their number, least, median and largest, and how many
/// are below zero.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    pub n: usize,
    pub min: f64,
    pub median: f64,
    pub max: f64,
    pub below_zero: usize,
}

impl Stats {
    /// The statistics of `v` (`None` when empty); the median is the upper one of an even count.
    pub fn of(v: &[f64]) -> Option<Stats> {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        let below_zero = v.iter().filter(|&&d| d < 0.0).count();
        let (min, max) = (*v.first()?, *v.last()?);
        Some(Stats { n: v.len(), min, median: v[v.len() / 2], max, below_zero })
    }
}
