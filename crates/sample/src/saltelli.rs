//! The Saltelli (2010) sample: for each of N base points, the rows A, A_B^(1..d), (B_A^(1..d),)
//! B, in that order, as SALib's `sample.sobol.sample` writes them.
//!
//! A is the first d coordinates of a Sobol' point of 2d coordinates and B its last d; A_B^(i) is A
//! with coordinate i taken from B, and B_A^(i) (written only for second-order indices) B with
//! coordinate i taken from A. Each base point thus gives d + 2 rows, or 2d + 2.

use serde::Serialize;

/// A sample: `rows()` points of `dims` coordinates in [0, 1), row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitSample {
    pub dims: usize,
    pub values: Vec<f64>,
}

impl UnitSample {
    pub fn rows(&self) -> usize {
        self.values.len().checked_div(self.dims).unwrap_or(0)
    }

    pub fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.dims..(i + 1) * self.dims]
    }
}

/// Where the rows of a Saltelli sample come from: d parameters, N base points, with or without
/// the B_A rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Layout {
    pub params: usize,
    pub base: usize,
    pub second_order: bool,
}

impl Layout {
    /// Rows per base point: d + 2, or 2d + 2 with second order.
    pub fn step(&self) -> usize {
        if self.second_order { 2 * self.params + 2 } else { self.params + 2 }
    }

    /// Rows in all.
    pub fn rows(&self) -> usize {
        self.step() * self.base
    }

    /// The layout of `rows` outputs for `params` parameters, if they divide into whole blocks.
    pub fn of_rows(rows: usize, params: usize, second_order: bool) -> Option<Layout> {
        let l = Layout { params, base: 0, second_order };
        (params > 0 && rows > 0 && rows.is_multiple_of(l.step()))
            .then_some(Layout { base: rows / l.step(), ..l })
    }
}

/// The Saltelli rows of `base` (N points of 2d coordinates, row-major).
pub fn layout(base: &[f64], d: usize, second_order: bool) -> UnitSample {
    let n = base.len() / (2 * d);
    let step = Layout { params: d, base: n, second_order }.step();
    let mut values = Vec::with_capacity(n * step * d);
    for i in 0..n {
        let point = &base[i * 2 * d..(i + 1) * 2 * d];
        let (a, b) = point.split_at(d);
        values.extend_from_slice(a);
        for k in 0..d {
            values.extend((0..d).map(|j| if j == k { b[j] } else { a[j] }));
        }
        if second_order {
            for k in 0..d {
                values.extend((0..d).map(|j| if j == k { a[j] } else { b[j] }));
            }
        }
        values.extend_from_slice(b);
    }
    UnitSample { dims: d, values }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_come_in_salib_order() {
        // One base point: A = (1, 2), B = (3, 4).
        let s = layout(&[1.0, 2.0, 3.0, 4.0], 2, true);
        let rows: Vec<&[f64]> = (0..s.rows()).map(|i| s.row(i)).collect();
        let want: [&[f64]; 6] = [&[1., 2.], &[3., 2.], &[1., 4.], &[1., 4.], &[3., 2.], &[3., 4.]];
        assert_eq!(rows, want);
        let s = layout(&[1.0, 2.0, 3.0, 4.0], 2, false);
        assert_eq!(s.values, vec![1., 2., 3., 2., 1., 4., 3., 4.]);
        assert_eq!(Layout::of_rows(60, 4, true).map(|l| l.base), Some(6));
        assert_eq!(Layout::of_rows(61, 4, true), None);
    }
}
