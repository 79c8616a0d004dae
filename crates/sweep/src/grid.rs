//! Grids of designs: axes of parameter values and their Cartesian product.
//!
//! Every design has a stable id, its index in the product with the last axis varying fastest.
//! Axis points come from their integer index (never an accumulated `x += step`), with both
//! endpoints exact.

use csea_dynamics::{ParamName, ParamValue, Params};

/// How the points of a ranged axis are spread between `from` and `to`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    /// x_i = from + (to − from)·i/(n − 1).
    Linear,
    /// x_i = from·(to/from)^(i/(n − 1)), i.e. evenly spaced in log x ("exponential" in the paper).
    Geometric,
}

/// `points` values from `from` to `to`, endpoints exact; a single point is `from`.
///
/// Callers check the arguments first (the spec parser does): `points ≥ 1`, `from ≤ to`, and for
/// geometric spacing `from > 0`.
pub fn axis_points(spacing: Spacing, from: f64, to: f64, points: usize) -> Vec<f64> {
    let last = points.saturating_sub(1);
    (0..points)
        .map(|i| {
            if i == 0 {
                return from;
            }
            if i == last {
                return to;
            }
            let t = i as f64 / last as f64;
            match spacing {
                Spacing::Linear => from + (to - from) * t,
                Spacing::Geometric => (from.ln() + (to.ln() - from.ln()) * t).exp(),
            }
        })
        .collect()
}

/// One axis of a grid: a parameter and the values it takes, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub name: ParamName,
    pub values: Vec<ParamValue>,
}

/// The Cartesian product of the axes over a base design. Design `id` decodes in mixed radix,
/// the last axis varying fastest.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    base: Params,
    axes: Vec<Axis>,
    len: u64,
}

impl Grid {
    /// A grid of `axes` over `base`; `None` if the product overflows u64 or an axis is empty.
    pub fn new(base: Params, axes: Vec<Axis>) -> Option<Grid> {
        let mut len: u64 = 1;
        for a in &axes {
            if a.values.is_empty() {
                return None;
            }
            len = len.checked_mul(a.values.len() as u64)?;
        }
        Some(Grid { base, axes, len })
    }

    /// Number of designs.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether the grid has no designs (never: an empty axis is refused).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The axes, in order.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The base design every grid point starts from.
    pub fn base(&self) -> &Params {
        &self.base
    }

    /// The index along each axis of design `id`.
    pub fn indices(&self, id: u64, out: &mut Vec<usize>) {
        out.clear();
        out.resize(self.axes.len(), 0);
        let mut rest = id;
        for (slot, axis) in out.iter_mut().zip(&self.axes).rev() {
            let n = axis.values.len() as u64;
            *slot = (rest % n) as usize;
            rest /= n;
        }
    }

    /// The parameters of designs `lo..hi`, in order: one mixed-radix decode for `lo`, then an
    /// odometer that sets only the axes that change from one design to the next.
    pub fn params_range(&self, lo: u64, hi: u64) -> impl Iterator<Item = Params> + '_ {
        let mut idx = Vec::new();
        self.indices(lo, &mut idx);
        let mut p = self.params(lo);
        let mut first = true;
        (lo..hi).map(move |_| {
            if !first {
                // Advance the last axis, carrying into the ones before it.
                for (k, axis) in self.axes.iter().enumerate().rev() {
                    idx[k] += 1;
                    if idx[k] < axis.values.len() {
                        let _ = p.set(axis.name, axis.values[idx[k]]);
                        break;
                    }
                    idx[k] = 0;
                    let _ = p.set(axis.name, axis.values[0]);
                }
            }
            first = false;
            p
        })
    }

    /// The parameters of design `id` (`id < len`).
    pub fn params(&self, id: u64) -> Params {
        let mut p = self.base;
        let mut rest = id;
        for axis in self.axes.iter().rev() {
            let n = axis.values.len() as u64;
            let v = axis.values[(rest % n) as usize];
            rest /= n;
            // Axis values were checked against their parameter's kind when the spec was read.
            let _ = p.set(axis.name, v);
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use csea_dynamics::Transmission;

    #[test]
    fn params_range_walks_the_grid_like_params() {
        use csea_dynamics::ParamValue as V;
        let axes = vec![
            Axis {
                name: ParamName::Transmission,
                values: vec![
                    V::Transmission(Transmission::Cvt),
                    V::Transmission(Transmission::Sea),
                ],
            },
            Axis {
                name: ParamName::M2,
                values: vec![V::Number(0.01), V::Number(0.02), V::Number(0.03)],
            },
            Axis { name: ParamName::Km, values: vec![V::Number(0.0), V::Number(1.0)] },
        ];
        let g = Grid::new(Params::default(), axes).unwrap();
        for lo in 0..g.len() {
            let walked: Vec<Params> = g.params_range(lo, g.len()).collect();
            let direct: Vec<Params> = (lo..g.len()).map(|id| g.params(id)).collect();
            assert_eq!(walked, direct, "from {lo}");
        }
    }

    #[test]
    fn endpoints_are_exact_and_geometric_points_are_log_even() {
        let g = axis_points(Spacing::Geometric, 0.001, 0.1, 50);
        assert_eq!((g[0], g[49]), (0.001, 0.1));
        let ratio = (0.1f64 / 0.001).powf(1.0 / 49.0);
        for w in g.windows(2) {
            assert!((w[1] / w[0] - ratio).abs() < 1e-12);
        }
        let l = axis_points(Spacing::Linear, -1.0, 3.0, 5);
        assert_eq!(l, vec![-1.0, 0.0, 1.0, 2.0, 3.0]);
        assert_eq!(axis_points(Spacing::Linear, 2.0, 2.0, 1), vec![2.0]);
    }

    #[test]
    fn last_axis_varies_fastest() {
        let axes = vec![
            Axis {
                name: ParamName::Transmission,
                values: vec![
                    ParamValue::Transmission(Transmission::Cvt),
                    ParamValue::Transmission(Transmission::Sea),
                ],
            },
            Axis {
                name: ParamName::Km,
                values: vec![
                    ParamValue::Number(0.0),
                    ParamValue::Number(1.0),
                    ParamValue::Number(2.0),
                ],
            },
        ];
        let grid = Grid::new(Params::default(), axes).unwrap();
        assert_eq!(grid.len(), 6);
        let p4 = grid.params(4);
        assert_eq!((p4.transmission, p4.km), (Transmission::Sea, 1.0));
        let mut idx = Vec::new();
        grid.indices(5, &mut idx);
        assert_eq!(idx, vec![1, 2]);
    }

    #[test]
    fn overflowing_products_are_refused() {
        let big = Axis { name: ParamName::M2, values: vec![ParamValue::Number(0.01); 1 << 20] };
        assert!(
            Grid::new(Params::default(), vec![big.clone(), big.clone(), big.clone(), big])
                .is_none()
        );
    }
}
