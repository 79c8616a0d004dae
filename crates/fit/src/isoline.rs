//! Zero isolines of a field sampled on a rectilinear grid, by marching squares (the `contour`
//! crate), as open polylines in data coordinates.
//!
//! Marching squares runs in index space (sample (i, j) at (i, j)), where the grid is uniform, and
//! each vertex is then mapped to data coordinates by piecewise-linear interpolation of the axis
//! values. The `contour` crate places sample i at i + ½ and closes every ring along the padded
//! border of the grid; those border vertices are dropped here, which splits rings into the open
//! polylines that lie inside the domain.

use contour::ContourBuilder;
use ndarray::ArrayView2;
use serde::Serialize;

/// A field on the grid `xs × ys`; `values[[j, i]]` is the value at (xs\[i\], ys\[j\]).
/// `log_x`/`log_y`: between two samples the axis is interpolated geometrically (for axes spaced
/// evenly in log, all values > 0), otherwise linearly.
#[derive(Debug, Clone, PartialEq)]
pub struct GridField<'a> {
    pub xs: &'a [f64],
    pub ys: &'a [f64],
    pub values: ArrayView2<'a, f64>,
    pub log_x: bool,
    pub log_y: bool,
}

/// A polyline of (x, y) points.
pub type Polyline = Vec<(f64, f64)>;

/// Piecewise map from a fractional index into the axis values (linear, or geometric with `log`).
fn at_index(axis: &[f64], u: f64, log: bool) -> f64 {
    let last = axis.len() - 1;
    let u = u.clamp(0.0, last as f64);
    let i = (u.floor() as usize).min(last.saturating_sub(1));
    let t = u - i as f64;
    if last == 0 {
        axis[0]
    } else if log {
        axis[i] * (axis[i + 1] / axis[i]).powf(t)
    } else {
        axis[i] + t * (axis[i + 1] - axis[i])
    }
}

/// The isolines where the field crosses `level` (the region `value >= level` lies on one side).
/// A grid smaller than 2 × 2 has none.
pub fn isolines(field: &GridField, level: f64) -> Vec<Polyline> {
    let (nx, ny) = (field.xs.len(), field.ys.len());
    if nx < 2 || ny < 2 || field.values.dim() != (ny, nx) {
        return Vec::new();
    }
    // The crate takes the samples row by row: the view itself where it is laid out so.
    let values: std::borrow::Cow<[f64]> = match field.values.as_slice() {
        Some(s) => s.into(),
        None => field.values.iter().copied().collect::<Vec<f64>>().into(),
    };
    let builder = ContourBuilder::new(nx, ny, true);
    let Ok(lines) = builder.lines(&values, &[level]) else {
        return Vec::new();
    };
    // Samples span [½, n − ½] in the crate's coordinates; vertices outside run along the padding.
    let eps = 1e-9;
    let (hx, hy) = (nx as f64 - 0.5 + eps, ny as f64 - 0.5 + eps);
    let on_border = |x: f64, y: f64| x < 0.5 - eps || y < 0.5 - eps || x > hx || y > hy;
    let mut out = Vec::new();
    for line in lines {
        for ring in line.geometry().0.iter() {
            let pts: Vec<(f64, f64)> = ring.0.iter().map(|c| (c.x, c.y)).collect();
            let closed = pts.len() > 2 && pts.first() == pts.last();
            let mut pieces: Vec<Polyline> = vec![Vec::new()];
            for &(x, y) in &pts {
                if on_border(x, y) {
                    if !pieces.last().is_some_and(Vec::is_empty) {
                        pieces.push(Vec::new());
                    }
                } else {
                    // Sample i sits at i + ½ in the crate's coordinates.
                    let p = (
                        at_index(field.xs, x - 0.5, field.log_x),
                        at_index(field.ys, y - 0.5, field.log_y),
                    );
                    pieces.last_mut().expect("never empty").push(p);
                }
            }
            // A closed ring cut at the border: its last piece (ending at the closing vertex) and
            // its first piece (starting there) are one polyline.
            let cut = pts.iter().any(|&(x, y)| on_border(x, y));
            if closed && cut && pieces.len() >= 2 && !on_border(pts[0].0, pts[0].1) {
                let head = pieces.remove(0);
                let tail = pieces.last_mut().expect("two pieces");
                tail.extend(head.into_iter().skip(1));
            }
            pieces.retain(|p| p.len() >= 2);
            out.extend(pieces);
        }
    }
    out
}

/// The polylines `lines` of a field on the grid `xs × ys` cut to where `valid` holds: a vertex
/// is kept only if every sample of the grid cell (or edge) it lies on is valid (`valid[[j, i]]`
/// for the sample at (xs\[i\], ys\[j\])), and a polyline is split where vertices are dropped.
pub fn restrict(
    lines: Vec<Polyline>,
    xs: &[f64],
    ys: &[f64],
    valid: &ndarray::ArrayView2<bool>,
) -> Vec<Polyline> {
    // A vertex's fractional index on an axis: the two samples around it (one if it is on one).
    let around = |axis: &[f64], v: f64| -> (usize, usize) {
        let last = axis.len() - 1;
        let hi = axis.partition_point(|&a| a < v).min(last);
        if axis[hi] == v || hi == 0 { (hi, hi) } else { (hi - 1, hi) }
    };
    let mut out = Vec::new();
    for line in lines {
        let mut piece: Polyline = Vec::new();
        for (x, y) in line {
            let ((i0, i1), (j0, j1)) = (around(xs, x), around(ys, y));
            let ok = valid[[j0, i0]] && valid[[j0, i1]] && valid[[j1, i0]] && valid[[j1, i1]];
            if ok {
                piece.push((x, y));
            } else if !piece.is_empty() {
                out.push(std::mem::take(&mut piece));
            }
        }
        out.push(piece);
    }
    out.retain(|p| p.len() >= 2);
    out
}

/// A straight-line summary y = intercept + slope·x of a set of polylines (least squares through
/// their vertices), or None with fewer than two distinct x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Line {
    pub intercept: f64,
    pub slope: f64,
}

impl Line {
    /// Least squares through the points (x, g(y)).
    pub fn fit(lines: &[Polyline], g: impl Fn(f64) -> f64) -> Option<Line> {
        let pts: Vec<(f64, f64)> = lines.iter().flatten().map(|&(x, y)| (x, g(y))).collect();
        let n = pts.len() as f64;
        if pts.len() < 2 {
            return None;
        }
        let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
        let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
        let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
        if sxx <= 0.0 {
            return None;
        }
        let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let slope = sxy / sxx;
        Some(Line { intercept: my - slope * mx, slope })
    }

    /// The line through two points.
    pub fn through(a: (f64, f64), b: (f64, f64)) -> Line {
        let slope = (b.1 - a.1) / (b.0 - a.0);
        Line { intercept: a.1 - slope * a.0, slope }
    }

    pub fn at(&self, x: f64) -> f64 {
        self.intercept + self.slope * x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear field's zero line is recovered exactly (marching squares is exact on linear data).
    #[test]
    fn a_known_straight_zero_line_is_recovered() {
        // f = y − (0.8 − 0.5·x) on a non-uniform grid; zero line y = 0.8 − 0.5·x.
        let xs: Vec<f64> = (0..21).map(|i| (i as f64 / 20.0).powi(2)).collect();
        let ys: Vec<f64> = (0..31).map(|j| j as f64 / 30.0).collect();
        let mut values = Vec::new();
        for &y in &ys {
            for &x in &xs {
                values.push(y - (0.8 - 0.5 * x));
            }
        }
        let values = ndarray::Array2::from_shape_vec((ys.len(), xs.len()), values).unwrap();
        let field =
            GridField { xs: &xs, ys: &ys, values: values.view(), log_x: false, log_y: false };
        let lines = isolines(&field, 0.0);
        assert_eq!(lines.len(), 1, "one open polyline: {lines:?}");
        let line = &lines[0];
        assert!(line.len() >= 20);
        // Interpolation along y is exact for a field linear in y; along x the grid is non-uniform,
        // where a vertex on a cell's x edge is exact too.
        for &(x, y) in line {
            assert!((0.0..=1.0).contains(&x) && (0.0..=1.0).contains(&y), "inside the domain");
            let on_x_node = xs.iter().any(|&g| (g - x).abs() < 1e-12);
            if on_x_node {
                assert!((y - (0.8 - 0.5 * x)).abs() < 1e-12, "({x}, {y})");
            }
        }
        let fit = Line::fit(&lines, |y| y).unwrap();
        assert!((fit.slope + 0.5).abs() < 0.02 && (fit.intercept - 0.8).abs() < 0.01, "{fit:?}");
    }

    #[test]
    fn a_field_without_a_crossing_has_no_line() {
        let values = ndarray::Array2::from_elem((2, 3), 1.0);
        let field = GridField {
            xs: &[0.0, 1.0, 2.0],
            ys: &[0.0, 1.0],
            values: values.view(),
            log_x: false,
            log_y: false,
        };
        assert!(isolines(&field, 0.0).is_empty());
    }
}

#[cfg(test)]
mod border_tests {
    use super::*;

    /// Two separate crossings that each meet the border stay two polylines (a ring running along
    /// the padding between them must not join them).
    #[test]
    fn separate_crossings_are_not_joined_along_the_border() {
        let xs: Vec<f64> = (0..30).map(|i| i as f64).collect();
        let ys = xs.clone();
        let mut values = Vec::new();
        for &y in &ys {
            for &x in &xs {
                // Positive in a band between the lines x + y = 10 and x + y = 40.
                values.push(((x + y - 10.0) * (40.0 - x - y)).signum());
            }
        }
        let values = ndarray::Array2::from_shape_vec((ys.len(), xs.len()), values).unwrap();
        let field =
            GridField { xs: &xs, ys: &ys, values: values.view(), log_x: false, log_y: false };
        let lines = isolines(&field, 0.0);
        assert_eq!(lines.len(), 2, "{lines:?}");
        for l in &lines {
            let s: Vec<f64> = l.iter().map(|(x, y)| x + y).collect();
            let (lo, hi) = s.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
            assert!(hi - lo < 1.01, "each line stays on its own diagonal: {lo}..{hi}");
            for &(x, y) in l {
                assert!((0.0..=29.0).contains(&x) && (0.0..=29.0).contains(&y));
            }
        }
    }
}
