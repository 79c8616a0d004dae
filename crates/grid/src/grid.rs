//! Grids of designs: axes of parameter values and their Cartesian product.
//!
//! Every design has a stable id, its index in the product with the last axis varying fastest.
//! Axis points come from their integer index (never an accumulated `x += step`), with both
//! endpoints exact.

use csea_dynamics::{ParamName, ParamValue, Params};
use exmex::Express;

use crate::variables::{Declared, Name, Variable};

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

/// One axis of a grid: a parameter (or a declared variable) and the values it takes, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub name: Name,
    pub values: Vec<ParamValue>,
}

/// A parameter given as an expression of other parameters (a sweep file's `[derived]`), e.g.
/// `spring_k = "2 * body_mass * gravity * 1.0 / stroke^2"`: evaluated per design, after the base
/// and the axes, in an order where every parameter it reads is known.
#[derive(Debug, Clone)]
pub struct Derived {
    pub name: ParamName,
    /// The expression as written.
    pub text: String,
    expr: exmex::FlatEx<f64>,
    /// The parameters and variables it reads, in the order `expr` takes their values.
    vars: Vec<Name>,
}

impl PartialEq for Derived {
    fn eq(&self, other: &Derived) -> bool {
        self.name == other.name && self.text == other.text
    }
}

/// Why a `[derived]` expression cannot be used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DerivedError {
    /// Not an expression.
    Syntax(String),
    /// It reads a name that is no numeric parameter and no declared variable.
    Unknown { name: String },
}

impl DerivedError {
    /// An expression that cannot be used is the user's input (exit code 2).
    pub fn is_input(&self) -> bool {
        true
    }
}

impl Derived {
    /// Parses `text` as the value of parameter `name`, reading numeric parameters and the
    /// declared `variables`.
    pub fn parse(
        name: ParamName,
        text: &str,
        variables: &[&'static Variable],
    ) -> Result<Derived, DerivedError> {
        let expr = exmex::parse::<f64>(text).map_err(|e| DerivedError::Syntax(e.to_string()))?;
        let vars = expr
            .var_names()
            .iter()
            .map(|v| {
                let param = ParamName::parse(v).ok().filter(|n| n.is_numeric()).map(Name::Param);
                param
                    .or_else(|| variables.iter().find(|d| d.name == *v).map(|&d| Name::Var(d)))
                    .ok_or_else(|| DerivedError::Unknown { name: v.clone() })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Derived { name, text: text.to_string(), expr, vars })
    }

    /// The parameters and variables the expression reads.
    pub fn reads(&self) -> &[Name] {
        &self.vars
    }

    /// The value at the design `p` whose variables (declared `decl`) have the values `vars`
    /// (NaN where the expression has none).
    fn value(&self, p: &Params, decl: &[Declared], vars: &[f64]) -> f64 {
        let at: Vec<f64> = self
            .vars
            .iter()
            .map(|&n| match n {
                Name::Param(n) => match p.get(n) {
                    ParamValue::Number(x) => x,
                    _ => f64::NAN,
                },
                Name::Var(v) => slot(decl, v).map_or(f64::NAN, |i| vars[i]),
            })
            .collect();
        self.expr.eval(&at).unwrap_or(f64::NAN)
    }
}

/// Where variable `v` is among the declared `decl`.
fn slot(decl: &[Declared], v: &'static Variable) -> Option<usize> {
    decl.iter().position(|d| std::ptr::eq(d.var, v))
}

/// Text columns of a designs table that name its rows (e.g. `motor`), kept in the results.
#[derive(Debug, Clone, PartialEq)]
pub struct Labels {
    pub names: Vec<String>,
    /// Row-major: row i is `texts[i * names.len()..][..names.len()]`.
    pub texts: std::sync::Arc<Vec<String>>,
}

impl Labels {
    /// Label `k` of row `row`.
    pub fn text(&self, row: u64, k: usize) -> &str {
        &self.texts[row as usize * self.names.len() + k]
    }
}

/// Parameters given per sample point: a table whose rows are points and whose columns are
/// parameters (a sweep file's `[sample]`, or a designs table).
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled {
    names: Vec<Name>,
    /// Row-major: row i is `values[i * names.len()..][..names.len()]`.
    values: std::sync::Arc<Vec<ParamValue>>,
}

impl Sampled {
    /// A table of `values` (row-major) over `names`; `None` if there are no names or rows, two
    /// names are the same, or the values do not fill whole rows. Values are of their column's
    /// kind (the caller parsed them so).
    pub fn new(names: Vec<Name>, values: Vec<ParamValue>) -> Option<Sampled> {
        let ok = !names.is_empty()
            && names.iter().enumerate().all(|(i, n)| !names[..i].contains(n))
            && values.len().is_multiple_of(names.len())
            && !values.is_empty();
        ok.then(|| Sampled { names, values: std::sync::Arc::new(values) })
    }

    /// A table of numbers (each name numeric).
    pub fn of_numbers(names: Vec<Name>, values: Vec<f64>) -> Option<Sampled> {
        if !names.iter().all(|n| n.is_numeric()) {
            return None;
        }
        Sampled::new(names, values.into_iter().map(ParamValue::Number).collect())
    }

    /// The sampled parameters (and variables), in the table's column order.
    pub fn names(&self) -> &[Name] {
        &self.names
    }

    /// Number of rows (sample points).
    pub fn rows(&self) -> u64 {
        (self.values.len() / self.names.len()) as u64
    }

    /// The values of row `i`, in the order of [`Sampled::names`].
    pub fn row(&self, i: u64) -> &[ParamValue] {
        let d = self.names.len();
        &self.values[i as usize * d..(i as usize + 1) * d]
    }

    /// The number in column `k` of row `i` (NaN for a choice).
    pub fn number(&self, i: u64, k: usize) -> f64 {
        match self.row(i)[k] {
            ParamValue::Number(x) => x,
            _ => f64::NAN,
        }
    }

    fn set(&self, p: &mut Params, at: &mut Vars, row: u64) {
        for (&name, &v) in self.names.iter().zip(self.row(row)) {
            at.set(p, name, v);
        }
    }
}

/// A design's variables while its parameters are assembled: their declarations and values.
struct Vars<'a> {
    decl: &'a [Declared],
    values: Vec<f64>,
}

impl<'a> Vars<'a> {
    /// The declared values (NaN where a variable has none).
    fn new(decl: &'a [Declared]) -> Vars<'a> {
        Vars { decl, values: decl.iter().map(|d| d.value.unwrap_or(f64::NAN)).collect() }
    }

    /// Sets `name` of the design `p` to `v`: a parameter in `p`, a variable here.
    fn set(&mut self, p: &mut Params, name: Name, v: ParamValue) {
        match name {
            // Values were checked against their parameter's kind when the spec was read.
            Name::Param(n) => {
                let _ = p.set(n, v);
            }
            Name::Var(var) => {
                if let (Some(i), ParamValue::Number(x)) = (slot(self.decl, var), v) {
                    self.values[i] = x;
                }
            }
        }
    }
}

/// The Cartesian product of the axes over a base design, with derived parameters evaluated per
/// design. Design `id` decodes in mixed radix, the last axis varying fastest; with a sample, the
/// sample's row is the first and slowest digit (every sample point crossed with every axis
/// combination, so the designs of one point sit together).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    base: Params,
    axes: Vec<Axis>,
    len: u64,
    /// In order of evaluation.
    derived: Vec<Derived>,
    sample: Option<Sampled>,
    /// Designs per sample row: the product of the axes' lengths.
    axes_len: u64,
    /// The declared variables, in declaration order.
    variables: Vec<Declared>,
    /// A designs table's text columns, per sample row.
    labels: Option<Labels>,
    /// The outcomes a results file of the grid stores (indices into `OUTCOMES`, in its order);
    /// `None`: all of them.
    outcomes: Option<Vec<usize>>,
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
        Some(Grid {
            base,
            axes,
            len,
            derived: Vec::new(),
            sample: None,
            axes_len: len,
            variables: Vec::new(),
            labels: None,
            outcomes: None,
        })
    }

    /// The grid crossed with `sample` (its rows the slowest digit of a design id); `None` if the
    /// product overflows u64.
    pub fn with_sample(self, sample: Sampled) -> Option<Grid> {
        let len = self.axes_len.checked_mul(sample.rows())?;
        Some(Grid { len, sample: Some(sample), ..self })
    }

    /// The sampled parameters, if the grid has a sample.
    pub fn sample(&self) -> Option<&Sampled> {
        self.sample.as_ref()
    }

    /// Designs per sample row (the product of the axes' lengths; the grid's length without a
    /// sample).
    pub fn axes_len(&self) -> u64 {
        self.axes_len
    }

    /// Whether parameter (or variable) `name` is sampled.
    pub fn is_sampled(&self, name: impl Into<Name>) -> bool {
        let name = name.into();
        self.sample.as_ref().is_some_and(|s| s.names.contains(&name))
    }

    /// Whether `name` is an axis.
    pub fn is_axis(&self, name: impl Into<Name>) -> bool {
        let name = name.into();
        self.axes.iter().any(|a| a.name == name)
    }

    /// The grid with declared variables (every name an axis, a sampled column or a derived
    /// expression reads is among them).
    pub fn with_variables(self, variables: Vec<Declared>) -> Grid {
        Grid { variables, ..self }
    }

    /// The declared variables, in declaration order.
    pub fn variables(&self) -> &[Declared] {
        &self.variables
    }

    /// The grid with a designs table's text columns (one row of texts per sample row).
    pub fn with_labels(self, labels: Labels) -> Grid {
        Grid { labels: Some(labels), ..self }
    }

    /// The grid whose results store only the outcomes `indices` (into `OUTCOMES`; kept in
    /// `OUTCOMES`' order, each once).
    pub fn with_outcomes(self, mut indices: Vec<usize>) -> Grid {
        indices.sort_unstable();
        indices.dedup();
        Grid { outcomes: Some(indices), ..self }
    }

    /// The outcomes a results file of the grid stores, in `OUTCOMES`' order (a sweep file's
    /// `outcomes = [...]`; all by default).
    pub fn outcomes(&self) -> Vec<&'static csea_dynamics::OutcomeColumn> {
        match &self.outcomes {
            None => csea_dynamics::OUTCOMES.iter().collect(),
            Some(ix) => ix.iter().map(|&i| &csea_dynamics::OUTCOMES[i]).collect(),
        }
    }

    /// Whether a results file of the grid stores the outcome `name` (false for a name that is
    /// no outcome).
    pub fn stores(&self, name: &str) -> bool {
        self.outcomes().iter().any(|c| c.name == name)
    }

    /// A designs table's text columns, if it has any.
    pub fn labels(&self) -> Option<&Labels> {
        self.labels.as_ref()
    }

    /// The values of the declared variables at design `id` (`id < len`), in declaration order.
    pub fn variable_values(&self, id: u64) -> Vec<f64> {
        self.assemble(id).1
    }

    /// The grid with parameters derived per design, in their order of evaluation (each reads
    /// only the base, the axes and the ones before it).
    pub fn with_derived(self, derived: Vec<Derived>) -> Grid {
        Grid { derived, ..self }
    }

    /// The derived parameters, in order of evaluation.
    pub fn derived(&self) -> &[Derived] {
        &self.derived
    }

    /// Whether parameter `name` is derived per design.
    pub fn is_derived(&self, name: ParamName) -> bool {
        self.derived.iter().any(|d| d.name == name)
    }

    /// Sets the derived parameters of `p` from its other values and its variables'.
    fn derive(&self, p: &mut Params, vars: &Vars) {
        for d in &self.derived {
            let _ = p.set(d.name, ParamValue::Number(d.value(p, vars.decl, &vars.values)));
        }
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
        let mut rest = id % self.axes_len;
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
        let mut row = lo / self.axes_len;
        let mut first = true;
        (lo..hi).map(move |_| {
            if !first && !self.derived.is_empty() {
                // Derived values read the axes: decode afresh (the odometer below would keep the
                // previous design's derived values as inputs).
                let mut carried = true;
                for (k, axis) in self.axes.iter().enumerate().rev() {
                    idx[k] += 1;
                    if idx[k] < axis.values.len() {
                        carried = false;
                        break;
                    }
                    idx[k] = 0;
                }
                row += carried as u64;
                p = self.base;
                let mut at = Vars::new(&self.variables);
                if let Some(s) = &self.sample {
                    s.set(&mut p, &mut at, row);
                }
                for (k, axis) in self.axes.iter().enumerate() {
                    at.set(&mut p, axis.name, axis.values[idx[k]]);
                }
                self.derive(&mut p, &at);
            } else if !first {
                // Advance the last axis, carrying into the ones before it and, past the first,
                // into the sample's row.
                let mut carried = true;
                // Without derived parameters no variable is read (every declared one is).
                let mut none = Vars::new(&[]);
                for (k, axis) in self.axes.iter().enumerate().rev() {
                    idx[k] += 1;
                    if idx[k] < axis.values.len() {
                        none.set(&mut p, axis.name, axis.values[idx[k]]);
                        carried = false;
                        break;
                    }
                    idx[k] = 0;
                    none.set(&mut p, axis.name, axis.values[0]);
                }
                if carried && let Some(s) = &self.sample {
                    row += 1;
                    s.set(&mut p, &mut none, row);
                }
            }
            first = false;
            p
        })
    }

    /// The parameters of design `id` (`id < len`).
    pub fn params(&self, id: u64) -> Params {
        self.assemble(id).0
    }

    /// The design with `values` set (parameters or variables) over the base, and the derived
    /// parameters evaluated from them: a point between a grid's designs (e.g. on a crossover).
    pub fn params_with(&self, values: &[(Name, ParamValue)]) -> Params {
        let mut p = self.base;
        let mut at = Vars::new(&self.variables);
        for &(name, v) in values {
            at.set(&mut p, name, v);
        }
        self.derive(&mut p, &at);
        p
    }

    /// The parameters and the variables' values of design `id`.
    fn assemble(&self, id: u64) -> (Params, Vec<f64>) {
        let mut p = self.base;
        let mut at = Vars::new(&self.variables);
        if let Some(s) = &self.sample {
            s.set(&mut p, &mut at, id / self.axes_len);
        }
        let mut rest = id % self.axes_len;
        for axis in self.axes.iter().rev() {
            let n = axis.values.len() as u64;
            let v = axis.values[(rest % n) as usize];
            rest /= n;
            at.set(&mut p, axis.name, v);
        }
        self.derive(&mut p, &at);
        (p, at.values)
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
                name: ParamName::Transmission.into(),
                values: vec![
                    V::Transmission(Transmission::Cvt),
                    V::Transmission(Transmission::Sea),
                ],
            },
            Axis {
                name: ParamName::M2.into(),
                values: vec![V::Number(0.01), V::Number(0.02), V::Number(0.03)],
            },
            Axis { name: ParamName::Km.into(), values: vec![V::Number(0.0), V::Number(1.0)] },
        ];
        let g = Grid::new(Params::default(), axes).unwrap();
        for lo in 0..g.len() {
            let walked: Vec<Params> = g.params_range(lo, g.len()).collect();
            let direct: Vec<Params> = (lo..g.len()).map(|id| g.params(id)).collect();
            assert_eq!(walked, direct, "from {lo}");
        }
    }

    #[test]
    fn a_sample_is_the_slowest_digit() {
        use csea_dynamics::ParamValue as V;
        let axes = vec![
            Axis {
                name: ParamName::Transmission.into(),
                values: vec![
                    V::Transmission(Transmission::Cvt),
                    V::Transmission(Transmission::Sea),
                ],
            },
            Axis { name: ParamName::Km.into(), values: vec![V::Number(0.0), V::Number(1.0)] },
        ];
        let sample = Sampled::of_numbers(
            vec![ParamName::M2.into(), ParamName::BodyMass.into()],
            vec![0.01, 1.0, 0.02, 2.0, 0.03, 3.0],
        )
        .unwrap();
        let g = Grid::new(Params::default(), axes).unwrap().with_sample(sample).unwrap();
        assert_eq!((g.len(), g.axes_len()), (12, 4));
        let p = g.params(6);
        assert_eq!((p.m2, p.body_mass, p.transmission, p.km), (0.02, 2.0, Transmission::Sea, 0.0));
        for lo in 0..g.len() {
            let walked: Vec<Params> = g.params_range(lo, g.len()).collect();
            let direct: Vec<Params> = (lo..g.len()).map(|id| g.params(id)).collect();
            assert_eq!(walked, direct, "from {lo}");
        }
        let with_derived = g.clone().with_derived(vec![
            Derived::parse(ParamName::SpringK, "100 * body_mass", &[]).unwrap(),
        ]);
        for lo in 0..g.len() {
            let walked: Vec<Params> = with_derived.params_range(lo, g.len()).collect();
            let direct: Vec<Params> = (lo..g.len()).map(|id| with_derived.params(id)).collect();
            assert_eq!(walked, direct, "from {lo}, derived");
        }
        assert!(
            Sampled::of_numbers(vec![ParamName::M2.into(), ParamName::M2.into()], vec![1.0, 2.0])
                .is_none()
        );
        assert!(Sampled::of_numbers(vec![ParamName::Transmission.into()], vec![1.0]).is_none());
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
                name: ParamName::Transmission.into(),
                values: vec![
                    ParamValue::Transmission(Transmission::Cvt),
                    ParamValue::Transmission(Transmission::Sea),
                ],
            },
            Axis {
                name: ParamName::Km.into(),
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
        let big =
            Axis { name: ParamName::M2.into(), values: vec![ParamValue::Number(0.01); 1 << 20] };
        assert!(
            Grid::new(Params::default(), vec![big.clone(), big.clone(), big.clone(), big])
                .is_none()
        );
    }
}
