//! Analysis of any sweep: a results cube cut into (x, y) planes, one per combination of the other
//! axes' values (the slice axes), with design A against design B on each (`--compare AXIS=A,B`,
//! default `transmission=cvt,sea`): both fitted surfaces, Δ = v_max(A) − v_max(B), the crossover
//! from the fit and from the grid, and with `exact` the crossover refined on the simulator.

use argmin::core::{CostFunction, Error as ArgminError, Executor};
use argmin::solver::brent::BrentRoot;
use csea_cube::{Cube, CubeAxis};
use csea_dynamics::{Integrator, ParamName, ParamValue, Params};
use csea_fit::crossover::{Analysis, Plane, YVar, analyse};
use csea_fit::{Fit, Gof, PolyModel, Polyline};
use ndarray::{ArrayView2, ArrayViewD, Axis, Dimension};
use rayon::prelude::*;
use serde::Serialize;
use serde_json::{Map, Value};

use crate::error::Error;

/// Which two values of an axis are compared: v_max(A) − v_max(B).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Compare {
    pub axis: String,
    pub a: String,
    pub b: String,
}

impl Default for Compare {
    fn default() -> Compare {
        Compare { axis: "transmission".into(), a: "cvt".into(), b: "sea".into() }
    }
}

/// What `csea fit` is asked for.
#[derive(Debug, Clone)]
pub struct Request {
    pub x: String,
    pub y: String,
    /// The outcome compared (`v_max` by default, `v_liftoff` for the jump): one of
    /// `csea_dynamics::OUTCOMES`.
    pub z: String,
    /// The second predictor: y itself, or log10 y.
    pub y_var: YVar,
    pub compare: Compare,
    pub model: PolyModel,
    /// Refine the crossover on the simulator (adaptive integrator, root finder per edge).
    pub exact: bool,
}

impl Request {
    /// A request as `csea fit`'s flags give it: `y` = `log10_AXIS` fits against log10 of the axis.
    pub fn new(x: &str, y: &str, compare: Compare, model: PolyModel, exact: bool) -> Request {
        let y_var = if y.starts_with("log10_") { YVar::Log10M2 } else { YVar::M2 };
        let y = y.strip_prefix("log10_").unwrap_or(y).to_string();
        Request { x: x.to_string(), y, z: "v_max".into(), y_var, compare, model, exact }
    }

    /// The same request for outcome `z` (e.g. `v_liftoff`).
    pub fn with_z(self, z: &str) -> Request {
        Request { z: z.to_string(), ..self }
    }

    /// The paper's Fig. 5 analysis: x = km, y = m2, C-SEA against SEA.
    pub fn fig5(model: PolyModel, y_var: YVar) -> Request {
        Request {
            x: "km".into(),
            y: "m2".into(),
            z: "v_max".into(),
            y_var,
            compare: Compare::default(),
            model,
            exact: false,
        }
    }
}

impl std::str::FromStr for Compare {
    type Err = String;

    /// `AXIS=A,B`.
    fn from_str(text: &str) -> Result<Compare, String> {
        let bad = || "expected AXIS=A,B, e.g. transmission=cvt,sea or r=0,9.9".to_string();
        let (axis, values) = text.split_once('=').ok_or_else(bad)?;
        let (a, b) = values.split_once(',').ok_or_else(bad)?;
        let t = |s: &str| s.trim().to_string();
        if [axis, a, b].iter().any(|s| s.trim().is_empty()) {
            return Err(bad());
        }
        Ok(Compare { axis: t(axis), a: t(a), b: t(b) })
    }
}

/// A request checked against a cube's axes: the array axes of x, y, the compare axis and the
/// slice axes, and the indices of A and B.
#[derive(Debug, Clone)]
pub struct Resolved {
    pub x: usize,
    pub y: usize,
    pub compare: usize,
    pub a: usize,
    pub b: usize,
    pub slices: Vec<usize>,
    /// Whether this is the paper's Fig. 5 plane (km × m2, C-SEA against SEA).
    pub fig5: bool,
}

/// The axes of a results file, as requests name them: every lookup that fails names the file,
/// the flag, the value and what there is.
pub struct AxisNames<'a> {
    pub file: &'a str,
    pub axes: &'a [CubeAxis],
}

impl AxisNames<'_> {
    /// The index of axis `name`, given as the request's `field`.
    pub fn find(&self, field: &str, name: &str) -> Result<usize, Error> {
        self.axes.iter().position(|a| a.name.as_str() == name).ok_or_else(|| {
            let names: Vec<&str> = self.axes.iter().map(|a| a.name.as_str()).collect();
            Error::input(
                format!("{field} = {name}"),
                format!("{} has no axis `{name}`; its axes are: {}", self.file, names.join(", ")),
            )
        })
    }

    /// Two different numeric axes x and y with at least `points` points each.
    pub fn plane(&self, x: &str, y: &str, points: usize) -> Result<(usize, usize), Error> {
        let (xi, yi) = (self.find("x", x)?, self.find("y", y)?);
        if xi == yi {
            return Err(Error::input(format!("x = {x}, y = {y}"), "give two different axes"));
        }
        for (field, i) in [("x", xi), ("y", yi)] {
            let a = &self.axes[i];
            if !a.is_numeric() {
                return Err(Error::input(
                    format!("{field} = {}", a.name),
                    "a categorical axis cannot be x or y; compare its values (compare = AXIS=A,B)",
                ));
            }
            if a.values.len() < points {
                return Err(Error::input(
                    format!("{field} = {} ({} points)", a.name, a.values.len()),
                    format!("x and y need at least {points} points each"),
                ));
            }
        }
        Ok((xi, yi))
    }

    /// The compared axis (neither x nor y) and the indices of its values A and B.
    pub fn compare(&self, c: &Compare, x: usize, y: usize) -> Result<(usize, usize, usize), Error> {
        let k = self.find("compare", &c.axis)?;
        if k == x || k == y {
            return Err(Error::input(
                format!("compare = {}", c.axis),
                "compare along an axis that is neither x nor y",
            ));
        }
        let at = |v: &str| {
            self.axes[k].position(v).ok_or_else(|| {
                Error::input(
                    format!("compare = {}={v}", c.axis),
                    format!(
                        "`{v}` is not on the axis; its values are: {}",
                        self.axes[k].labels().join(", ")
                    ),
                )
            })
        };
        let (a, b) = (at(&c.a)?, at(&c.b)?);
        if a == b {
            return Err(Error::input(
                format!("compare = {}={},{}", c.axis, c.a, c.b),
                "give two different values",
            ));
        }
        Ok((k, a, b))
    }
}

/// Checks a request against the axes of a results file before any work: every problem named.
pub fn resolve(file: &str, axes: &[CubeAxis], req: &Request) -> Result<Resolved, Error> {
    let names = AxisNames { file, axes };
    if csea_dynamics::outcome_column(&req.z).is_none() {
        let known: Vec<&str> = csea_dynamics::OUTCOMES.iter().map(|c| c.name).collect();
        return Err(Error::input(
            format!("z = {}{}", req.z, csea_results::error::did_you_mean(&req.z, &known)),
            format!("one of the outcomes: {}", known.join(", ")),
        ));
    }
    if let Some(axis) = req.x.strip_prefix("log10_") {
        return Err(Error::input(
            format!("x = {}", req.x),
            format!(
                "the log10_ prefix goes on y only (the fits are polynomials in x and in y or \
                 log10 y); give x = {axis}, or make {axis} the y axis: y = log10_{axis}"
            ),
        ));
    }
    if req.y_var == YVar::Log10M2 && req.y == req.x {
        return Err(Error::input(
            format!("x = {}, y = log10_{}", req.x, req.y),
            "log10 of the x axis is the same axis: give two different axes",
        ));
    }
    let (x, y) = names.plane(&req.x, &req.y, 3)?;
    let c = &req.compare;
    let (compare, a, b) = names.compare(c, x, y)?;
    let terms = req.model.terms().len();
    let points = axes[x].values.len() * axes[y].values.len();
    if terms >= points {
        return Err(Error::input(
            format!("model = {}", req.model.name()),
            format!("{terms} terms need more than the {points} points of an (x, y) plane"),
        ));
    }
    let slices = (0..axes.len()).filter(|&i| i != x && i != y && i != compare).collect();
    let fig5 = req.x == "km" && req.y == "m2" && *c == Compare::default();
    Ok(Resolved { x, y, compare, a, b, slices, fig5 })
}

/// The planes of A and B for every combination of the slice axes' values, in order (the last
/// slice axis fastest), each with the values it is at.
pub fn planes<'a>(
    v_max: ArrayViewD<'a, f64>,
    axes: &[CubeAxis],
    r: &Resolved,
) -> Vec<(Vec<usize>, ArrayView2<'a, f64>, ArrayView2<'a, f64>)> {
    slice_planes(v_max, axes, &r.slices, Some((r.compare, &[r.a, r.b])), r.y, r.x)
        .into_iter()
        .map(|(at, mut p)| {
            let b = p.pop().expect("two planes");
            (at, p.pop().expect("two planes"), b)
        })
        .collect()
}

/// The (y, x) planes of `values` for every combination of the `slices` axes' values, in order
/// (the last slice axis fastest): with `compare` (an axis and some of its indices) one plane per
/// index, otherwise one. The cube is permuted to [slice axes…, compare, y, x] and cut with
/// `index_axis`: views, no copies.
pub fn slice_planes<'a>(
    values: ArrayViewD<'a, f64>,
    axes: &[CubeAxis],
    slices: &[usize],
    compare: Option<(usize, &[usize])>,
    y: usize,
    x: usize,
) -> Vec<(Vec<usize>, Vec<ArrayView2<'a, f64>>)> {
    let mut order = slices.to_vec();
    order.extend(compare.map(|c| c.0));
    order.extend([y, x]);
    let cube = values.permuted_axes(order);
    let shape: Vec<usize> = slices.iter().map(|&i| axes[i].values.len()).collect();
    let mut out = Vec::new();
    for at in ndarray::indices(shape.as_slice()) {
        let at: Vec<usize> = at.slice().to_vec();
        let mut view = cube.clone();
        for &k in &at {
            view = view.index_axis_move(Axis(0), k);
        }
        let plane = |v: ArrayViewD<'a, f64>| v.into_dimensionality().expect("a (y, x) plane");
        let planes = match compare {
            Some((_, which)) => {
                which.iter().map(|&i| plane(view.clone().index_axis_move(Axis(0), i))).collect()
            }
            None => vec![plane(view)],
        };
        out.push((at, planes));
    }
    out
}

/// One slice's result, as `csea fit --json` writes it.
#[derive(Debug, Serialize)]
pub struct Slice {
    /// The values of the slice axes.
    pub at: Map<String, Value>,
    /// How the slice's designs ended: `both` lifted off (the denominator of every share), only
    /// A's or only B's stroke, or neither (decided by the horizon: never a win or a loss), and
    /// the grid edges of a lift-off boundary.
    pub designs: csea_fit::crossover::LiftCounts,
    pub grid: GridCrossover,
    pub fit: FitCrossover,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact: Option<Exact>,
    /// The full analysis (both fits with coefficients, line summaries, agreement).
    #[serde(skip)]
    pub analysis: Analysis,
}

#[derive(Debug, Serialize)]
pub struct GridCrossover {
    /// Share of the designs where both strokes lifted off on which Δ > 0.
    pub share_a: f64,
    pub polylines: Vec<Polyline>,
}

#[derive(Debug, Serialize)]
pub struct FitCrossover {
    pub gof_a: Gof,
    pub gof_b: Gof,
    /// Share of the designs where both strokes lifted off on which the fitted Δ > 0.
    pub share_a: f64,
    pub polylines: Vec<Polyline>,
}

/// The crossover refined on the simulator (adaptive integrator), one point per grid edge where Δ
/// changes sign.
#[derive(Debug, Clone, Serialize)]
pub struct Exact {
    /// Converged crossover points, in the axes' units: |Δ| ≤ 1e-6 m/s there.
    pub points: Vec<(f64, f64)>,
    /// Where Δ changes sign by a jump instead (one of the strokes stops lifting off there, so Δ
    /// jumps by its v_max): located to the same precision, not a crossing of two v_max curves.
    pub jumps: Vec<(f64, f64)>,
    /// Edges where the grid's Δ changes sign, and those of them where the converged Δ does not.
    pub edges: usize,
    pub unbracketed: usize,
    /// Largest |Δ| at a converged point \[m/s\].
    pub max_abs_delta: f64,
    /// Mean and largest distance of the grid's crossover (marching squares) and of the fit's from
    /// the converged point along each edge, in cells of the grid.
    pub grid_distance: (f64, f64),
    pub fit_distance: Option<(f64, f64)>,
}

/// Everything `csea fit` computes for a cube.
#[derive(Debug, Serialize)]
pub struct Report {
    pub results: String,
    pub x: String,
    pub y: String,
    pub y_predictor: String,
    /// The outcome compared.
    pub z: String,
    pub model: String,
    pub compare: Compare,
    pub slices: Vec<Slice>,
}

/// `csea fit`'s summary of every slice, one line each: where it is, both crossovers' shares, the fits' R², the exact crossover.
pub fn text(r: &Report) -> String {
    let mut s = format!(
        "fit of {}: {}, x = {}, y = {}, Δ = {z}({}={}) − {z}({}={})\n",
        r.results,
        r.model,
        r.x,
        r.y_predictor,
        r.compare.axis,
        r.compare.a,
        r.compare.axis,
        r.compare.b,
        z = r.z,
    );
    for sl in &r.slices {
        let shown = |v: &Value| v.as_str().map_or_else(|| v.to_string(), str::to_string);
        let at: Vec<String> = sl.at.iter().map(|(k, v)| format!("{k} = {}", shown(v))).collect();
        let at = if at.is_empty() { "the whole grid".to_string() } else { at.join(", ") };
        let d = &sl.designs;
        s += &format!(
            "{at}: {a} wins on {:.1} % of the {} designs where both lift off (grid), {:.1} % (fit; R² {a} {:.6}, {b} {:.6}); {} crossover line(s); {}",
            100.0 * sl.grid.share_a,
            d.both,
            100.0 * sl.fit.share_a,
            sl.fit.gof_a.r2,
            sl.fit.gof_b.r2,
            sl.grid.polylines.len(),
            undecided_text(d, &r.compare.a, &r.compare.b),
            a = r.compare.a,
            b = r.compare.b,
        );
        if let Some(e) = &sl.exact {
            s += &format!(
                "; exact: {} points on {} edges (largest |Δ| {:.1e}{unit}), the grid's crossover {:.3} cells off on average",
                e.points.len(),
                e.edges,
                e.max_abs_delta,
                e.grid_distance.0,
                unit = unit_of(&r.z),
            );
        }
        s.push('\n');
    }
    s
}

/// ` UNIT` of outcome `z` as a text prints it after a number (nothing for a dimensionless one or
/// a column that is not an outcome).
fn unit_of(z: &str) -> String {
    let unit = csea_dynamics::outcome_column(z).map_or("", |c| c.unit);
    match unit {
        "" | "–" | "-" => String::new(),
        u => format!(" {u}"),
    }
}

/// The designs of a slice that are no win and no loss, in words.
/// `a` and `b` name the two variants.
pub fn undecided_text(d: &csea_fit::crossover::LiftCounts, a: &str, b: &str) -> String {
    if d.undecided() == 0 {
        return "every design lifts off both ways".to_string();
    }
    format!(
        "{} designs without a verdict (a stroke did not lift off within the horizon: only {a} \
         lifts off {}, only {b} {}, neither {}; {} grid edges of a lift-off boundary)",
        d.undecided(),
        d.only_a,
        d.only_b,
        d.neither,
        d.boundary_edges
    )
}

fn fit_of(f: &Fit) -> Gof {
    f.gof
}

/// Runs the analysis of every slice of `cube` (its `v_max` column).
pub fn report(cube: &Cube, req: &Request) -> Result<Report, Error> {
    let file = cube.path.display().to_string();
    let r = resolve(&file, &cube.axes, req)?;
    let v_max = cube
        .column(&req.z)
        .ok_or_else(|| Error::input(format!("z = {}", req.z), "a column these results hold"))?
        .view();
    let xs = cube.axes[r.x].numbers();
    let ys = cube.axes[r.y].numbers();
    let (log_x, log_y) = (cube.axes[r.x].log, cube.axes[r.y].log);
    let mut slices = Vec::new();
    for (at, a, b) in planes(v_max, &cube.axes, &r) {
        let plane = Plane { x: &xs, y: &ys, a, b, log_x, log_y };
        let analysis = analyse(&plane, req.model, req.y_var, r.fig5)?;
        let at_map: Map<String, Value> = r
            .slices
            .iter()
            .zip(&at)
            .map(|(&k, &i)| {
                let v = &cube.axes[k].values[i];
                // JSON has no infinity: a non-finite number (no force limit) as its text, "inf".
                let json = match v {
                    ParamValue::Number(x) if x.is_finite() => Value::from(*x),
                    other => Value::from(other.to_string()),
                };
                (cube.axes[k].name.to_string(), json)
            })
            .collect();
        let exact = if req.exact {
            Some(exact(cube, &r, &at, &plane, &analysis, req.y_var, &req.z)?)
        } else {
            None
        };
        slices.push(Slice {
            at: at_map,
            designs: analysis.counts,
            grid: GridCrossover {
                share_a: analysis.from_grid.csea_wins_share,
                polylines: analysis.from_grid.polylines.clone(),
            },
            fit: FitCrossover {
                gof_a: fit_of(&analysis.fit_cvt),
                gof_b: fit_of(&analysis.fit_sea),
                share_a: analysis.from_fit.csea_wins_share,
                polylines: analysis.from_fit.polylines.clone(),
            },
            exact,
            analysis,
        });
    }
    Ok(Report {
        results: file,
        x: req.x.clone(),
        y: req.y.clone(),
        y_predictor: if req.y_var == YVar::M2 { req.y.clone() } else { format!("log10_{}", req.y) },
        z: req.z.clone(),
        model: req.model.name(),
        compare: req.compare.clone(),
        slices,
    })
}

/// The parameters of the design at (x, y) of a slice, with the compare axis at `value`, by the
/// adaptive integrator.
fn params_at(cube: &Cube, r: &Resolved, at: &[usize], value: usize, x: f64, y: f64) -> Params {
    let mut values: Vec<(csea_grid::Name, ParamValue)> = r
        .slices
        .iter()
        .zip(at)
        .map(|(&k, &i)| (cube.axes[k].name, cube.axes[k].values[i]))
        .collect();
    values.push((cube.axes[r.compare].name, cube.axes[r.compare].values[value]));
    values.push((cube.axes[r.x].name, ParamValue::Number(x)));
    values.push((cube.axes[r.y].name, ParamValue::Number(y)));
    // The derived parameters follow the point's axes (e.g. a spring chosen for each stroke).
    let mut p = cube.spec.grid().params_with(&values);
    p.set(ParamName::Integrator, ParamValue::Integrator(Integrator::Adaptive)).expect("a choice");
    p
}

/// Outcome `z` by the adaptive integrator; 0 without lift-off or where it is null (as the grid's
/// crossover counts it).
fn outcome_adaptive(p: &Params, z: &str) -> f64 {
    let column = csea_dynamics::outcome_column(z).expect("checked against OUTCOMES");
    p.validate()
        .ok()
        .and_then(|d| csea_dynamics::integrate(&d).outcome.lift_off)
        .and_then(|l| (column.get)(&l))
        .unwrap_or(0.0)
}

/// Δ along one edge, as a function of the moving coordinate.
struct EdgeDelta<'a> {
    f: &'a (dyn Fn(f64) -> f64 + Sync),
}

impl CostFunction for EdgeDelta<'_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, u: &f64) -> Result<f64, ArgminError> {
        Ok((self.f)(*u))
    }
}

/// The root of `f` on [lo, hi] to 1e-9 relative in the coordinate (Brent), if f changes sign.
fn root(f: &(dyn Fn(f64) -> f64 + Sync), lo: f64, hi: f64) -> Option<f64> {
    let (flo, fhi) = (f(lo), f(hi));
    if flo == 0.0 {
        return Some(lo);
    }
    if fhi == 0.0 {
        return Some(hi);
    }
    if (flo > 0.0) == (fhi > 0.0) {
        return None;
    }
    let tol = 2e-9 * lo.abs().max(hi.abs()).max(1e-300);
    let res = Executor::new(EdgeDelta { f }, BrentRoot::new(lo, hi, tol))
        .configure(|s| s.param((lo + hi) / 2.0).max_iters(200))
        .run()
        .ok()?;
    res.state().best_param
}

/// The crossover of one slice refined on the simulator: each grid edge where Δ changes sign,
/// solved with Brent's method on the converged Δ along it, in parallel over edges.
fn exact(
    cube: &Cube,
    r: &Resolved,
    at: &[usize],
    plane: &Plane,
    analysis: &Analysis,
    y_var: YVar,
    z: &str,
) -> Result<Exact, Error> {
    let or0 = |v: f64| if v.is_nan() { 0.0 } else { v };
    let delta = |j: usize, i: usize| or0(plane.a[[j, i]]) - or0(plane.b[[j, i]]);
    let (nx, ny) = (plane.x.len(), plane.y.len());
    // Edges: (j, i) to (j, i + 1) along x, and (j, i) to (j + 1, i) along y.
    let mut edges = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            for (dj, di) in [(0, 1), (1, 0)] {
                let (j1, i1) = (j + dj, i + di);
                if j1 < ny && i1 < nx && (delta(j, i) > 0.0) != (delta(j1, i1) > 0.0) {
                    edges.push(((j, i), (j1, i1)));
                }
            }
        }
    }
    let fit_delta = |x: f64, y: f64| {
        analysis.fit_cvt.eval(x, y_var.of(y)) - analysis.fit_sea.eval(x, y_var.of(y))
    };
    type Found = Option<((f64, f64), f64, f64, Option<f64>)>;
    let found: Vec<Found> = edges
        .par_iter()
        .map(|&((j, i), (j1, i1))| {
            let along_x = j1 == j;
            let (lo, hi) =
                if along_x { (plane.x[i], plane.x[i1]) } else { (plane.y[j], plane.y[j1]) };
            let point = |u: f64| if along_x { (u, plane.y[j]) } else { (plane.x[i], u) };
            let f = |u: f64| {
                let (x, y) = point(u);
                outcome_adaptive(&params_at(cube, r, at, r.a, x, y), z)
                    - outcome_adaptive(&params_at(cube, r, at, r.b, x, y), z)
            };
            let u = root(&f, lo, hi)?;
            let cell = |v: f64| (v - lo) / (hi - lo);
            // The grid's crossover on this edge: Δ interpolated linearly in index space.
            let (d0, d1) = (delta(j, i), delta(j1, i1));
            let t_grid = d0 / (d0 - d1);
            let fit = |v: f64| {
                let (x, y) = point(v);
                fit_delta(x, y)
            };
            let t_fit = root(&fit, lo, hi).map(|v| (cell(v) - cell(u)).abs());
            Some((point(u), f(u).abs(), (t_grid - cell(u)).abs(), t_fit))
        })
        .collect();
    let all: Vec<_> = found.iter().flatten().collect();
    let ok: Vec<_> = all.iter().filter(|f| f.1 <= 1e-6).copied().collect();
    let jumps = all.iter().filter(|f| f.1 > 1e-6).map(|f| f.0).collect();
    let stats = |v: Vec<f64>| -> Option<(f64, f64)> {
        (!v.is_empty()).then(|| {
            (v.iter().sum::<f64>() / v.len() as f64, v.iter().fold(0.0f64, |a, &b| a.max(b)))
        })
    };
    Ok(Exact {
        points: ok.iter().map(|f| f.0).collect(),
        jumps,
        edges: edges.len(),
        unbracketed: edges.len() - all.len(),
        max_abs_delta: ok.iter().map(|f| f.1).fold(0.0, f64::max),
        grid_distance: stats(ok.iter().map(|f| f.2).collect()).unwrap_or((f64::NAN, f64::NAN)),
        fit_distance: stats(ok.iter().filter_map(|f| f.3).collect()),
    })
}
