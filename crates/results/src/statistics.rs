//! The footer's statistics of every column chunk (its minimum, maximum, null count and value
//! count, by which DuckDB and pyarrow skip row groups) recomputed from the rows its checked pages
//! decode to, and compared: a statistic that is not its rows' is refused, naming the row group,
//! the column and both values (`csea verify`).

use polars::prelude::*;
use polars_parquet::parquet::metadata::FileMetadata;
use polars_parquet::parquet::statistics::Statistics;

/// A statistic of the footer that its rows do not give.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct StatisticDiffers {
    pub row_group: usize,
    pub column: String,
    /// `min`, `max`, `null_count` or `num_values`.
    pub statistic: &'static str,
    pub footer: String,
    pub rows: String,
}

/// One statistic: the footer's and the rows', as text (floats to the bit).
type Pair = (&'static str, String, String);

/// Checks the statistics of every column chunk of row group `g` of a file whose footer is `meta`
/// against `df`, that row group's rows (every column): how many column chunks had statistics to
/// check, or the first that differs.
pub fn check_row_group(
    meta: &FileMetadata,
    g: usize,
    df: &DataFrame,
) -> Result<u64, StatisticDiffers> {
    let group = &meta.row_groups[g];
    let mut checked = 0;
    for chunk in group.parquet_columns() {
        let name = chunk.descriptor().path_in_schema.join(".");
        let Ok(column) = df.column(&name) else { continue };
        let differs = |(statistic, footer, rows): Pair| StatisticDiffers {
            row_group: g,
            column: name.clone(),
            statistic,
            footer,
            rows,
        };
        let values = (chunk.num_values().to_string(), column.len().to_string());
        if values.0 != values.1 {
            return Err(differs(("num_values", values.0, values.1)));
        }
        let Some(Ok(stats)) = chunk.statistics(&meta.footer_buf) else { continue };
        if let Some(pair) = first_difference(&stats, column.as_materialized_series()) {
            return Err(differs(pair));
        }
        checked += 1;
    }
    Ok(checked)
}

/// The first statistic of `stats` that `series` does not give (None if it gives them all, or its
/// type is not one the engine writes).
fn first_difference(stats: &Statistics, series: &Series) -> Option<Pair> {
    let nulls = series.null_count() as i64;
    let text = |x: Option<String>| x.unwrap_or_else(|| "none".into());
    // The footer's (null count, min, max) against the rows' (min, max), as text.
    let triple = |count: Option<i64>, (fmin, fmax): (String, String), (rmin, rmax)| -> Vec<Pair> {
        vec![
            ("null_count", text(count.map(|n| n.to_string())), nulls.to_string()),
            ("min", fmin, rmin),
            ("max", fmax, rmax),
        ]
    };
    let pairs: Vec<Pair> = match (stats, series.dtype()) {
        (Statistics::Double(s), DataType::Float64) => {
            let (lo, hi) = bounds(series.f64().ok()?.iter().flatten(), |a, b| a.total_cmp(b));
            // The format's rule for a zero bound: a minimum of ±0 is written −0, a maximum +0.
            let (lo, hi) = (lo.map(|x| if x == 0.0 { -0.0 } else { x }), hi.map(|x| x + 0.0));
            let f = |x: Option<f64>| text(x.map(|x| format!("{x:?}")));
            triple(s.null_count, (f(s.min_value), f(s.max_value)), (f(lo), f(hi)))
        }
        (Statistics::Int64(s), DataType::UInt64) => {
            let (lo, hi) = bounds(series.u64().ok()?.iter().flatten(), Ord::cmp);
            // An unsigned column's statistics are its values' bits as INT64.
            let f = |x: Option<i64>| text(x.map(|x| (x as u64).to_string()));
            let g = |x: Option<u64>| text(x.map(|x| x.to_string()));
            triple(s.null_count, (f(s.min_value), f(s.max_value)), (g(lo), g(hi)))
        }
        (Statistics::Binary(s), DataType::String) => {
            let (lo, hi) = bounds(series.str().ok()?.iter().flatten(), Ord::cmp);
            let f = |x: &Option<Vec<u8>>| {
                text(x.as_ref().map(|b| format!("{:?}", String::from_utf8_lossy(b))))
            };
            let g = |x: Option<&str>| text(x.map(|x| format!("{x:?}")));
            triple(s.null_count, (f(&s.min_value), f(&s.max_value)), (g(lo), g(hi)))
        }
        (Statistics::Boolean(s), DataType::Boolean) => {
            let (lo, hi) = bounds(series.bool().ok()?.iter().flatten(), Ord::cmp);
            let f = |x: Option<bool>| text(x.map(|x| x.to_string()));
            triple(s.null_count, (f(s.min_value), f(s.max_value)), (f(lo), f(hi)))
        }
        _ => return None,
    };
    // A statistic the footer does not hold ("none" there, a value in the rows) is not compared.
    pairs.into_iter().find(|(_, footer, rows)| footer != "none" && footer != rows)
}

/// The least and the greatest of `values` by `cmp`.
fn bounds<T: Copy>(
    values: impl Iterator<Item = T>,
    cmp: impl Fn(&T, &T) -> std::cmp::Ordering,
) -> (Option<T>, Option<T>) {
    values.fold((None, None), |(lo, hi), x| {
        let lo = match lo {
            Some(l) if cmp(&l, &x).is_le() => Some(l),
            _ => Some(x),
        };
        let hi = match hi {
            Some(h) if cmp(&h, &x).is_ge() => Some(h),
            _ => Some(x),
        };
        (lo, hi)
    })
}
