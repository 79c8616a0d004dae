//! `csea map`: any outcome column (or, comparing two values of an axis, its Δ) over any two axes,
//! one panel per slice of the other axes, the crossover over Δ, and the crossover family.

use csea_cube::{Cube, CubeAxis};
pub use csea_figures::Scale;
use csea_figures::{Family, MapAxis, MapPanel, Maps};
use csea_fit::{GridField, isolines};

use crate::analysis::{AxisNames, Compare, slice_planes};
use crate::{Artefact, Error};

/// Most panels drawn in one figure; more slices get one file each.
pub const MAX_PANELS: usize = 12;

/// What `csea map` is asked for.
#[derive(Debug, Clone)]
pub struct MapRequest {
    pub x: String,
    pub y: String,
    /// The outcome column.
    pub z: String,
    pub compare: Option<Compare>,
    /// The slice axis that colours the crossover family (default: the only slice axis).
    pub by: Option<String>,
    /// `AXIS=VALUE`: draw only the slices where that slice axis has that value.
    pub at: Vec<String>,
    /// One colour scale for all panels, or one per panel.
    pub scale: Scale,
}

/// The array axes of x, y, the compare axis (and A, B) and the slices, checked before any work.
struct Layout {
    x: usize,
    y: usize,
    compare: Option<(usize, usize, usize)>,
    slices: Vec<usize>,
    by: Option<usize>,
    /// The slices drawn: for each `--at`, the position among `slices` and the value's index.
    at: Vec<(usize, usize)>,
}

fn layout(file: &str, axes: &[CubeAxis], req: &MapRequest) -> Result<Layout, Error> {
    let names = AxisNames { file, axes };
    let (x, y) = names.plane(&req.x, &req.y, 2)?;
    let compare = req.compare.as_ref().map(|c| names.compare(c, x, y)).transpose()?;
    let slices: Vec<usize> =
        (0..axes.len()).filter(|&i| i != x && i != y && Some(i) != compare.map(|c| c.0)).collect();
    let by = match &req.by {
        Some(b) if req.compare.is_none() => {
            return Err(Error::input(
                format!("by = {b}"),
                "draws the crossover family, which needs a comparison (compare = AXIS=A,B; \
                 without it each slice is a panel of its own already)",
            ));
        }
        Some(b) => {
            let k = names.find("by", b)?;
            if !slices.contains(&k) || !axes[k].is_numeric() {
                return Err(Error::input(
                    format!("by = {b}"),
                    "give a numeric axis that is neither x, y nor compared",
                ));
            }
            Some(k)
        }
        None => (slices.len() == 1 && axes[slices[0]].is_numeric()).then(|| slices[0]),
    };
    let at = req.at.iter().map(|a| at_slice(&names, axes, &slices, a)).collect::<Result<_, _>>()?;
    Ok(Layout { x, y, compare, slices, by, at })
}

/// `AXIS=VALUE` of `--at`: the axis's position among the slice axes and the value's index (a
/// number matches a value within a relative 1e-9).
fn at_slice(
    names: &AxisNames,
    axes: &[CubeAxis],
    slices: &[usize],
    text: &str,
) -> Result<(usize, usize), Error> {
    let bad = |allowed: String| Error::input(format!("at = {text}"), allowed);
    let (name, value) = text.split_once('=').ok_or_else(|| bad("AXIS=VALUE".into()))?;
    let k = names.find("at", name.trim())?;
    let pos = slices.iter().position(|&s| s == k).ok_or_else(|| {
        let list: Vec<String> = slices.iter().map(|&s| axes[s].name.to_string()).collect();
        bad(format!("a slice axis (not x, y or compared): {}", list.join(", ")))
    })?;
    let value = value.trim();
    let number = value.parse::<f64>().ok();
    let matches = |v: &csea_dynamics::ParamValue| match (v, number) {
        (csea_dynamics::ParamValue::Number(x), Some(n)) => {
            (x - n).abs() <= 1e-9 * x.abs().max(n.abs())
        }
        (v, _) => v.to_string() == value,
    };
    let i = axes[k].values.iter().position(matches).ok_or_else(|| {
        let list: Vec<String> = axes[k].values.iter().map(shown).collect();
        bad(format!("one of the values of {name}: {}", list.join(", ")))
    })?;
    Ok((pos, i))
}

/// A value as a file name or a list shows it: a number to 12 significant digits (0.1075, not the
/// grid's 0.10750000000000001), a choice as it is.
fn shown(v: &csea_dynamics::ParamValue) -> String {
    match v {
        csea_dynamics::ParamValue::Number(x) => {
            format!("{:.11e}", x).parse::<f64>().map_or_else(|_| x.to_string(), |r| r.to_string())
        }
        v => v.to_string(),
    }
}

/// A file name's part for a slice: each slice axis and its value (`stroke-0.15_spring_k-30`).
fn slice_name(axes: &[CubeAxis], slices: &[usize], at: &[usize]) -> String {
    let parts: Vec<String> = slices
        .iter()
        .zip(at)
        .map(|(&k, &i)| format!("{}-{}", axes[k].name, shown(&axes[k].values[i])))
        .collect();
    parts.join("_").replace(['/', ' '], "-")
}

/// Checks a request against a file's axes (no rows decoded).
pub fn check(file: &str, axes: &[CubeAxis], req: &MapRequest) -> Result<(), Error> {
    layout(file, axes, req).map(|_| ())
}

fn axis_label(a: &CubeAxis) -> String {
    let unit = a.name.unit();
    if unit.is_empty() || unit == "–" {
        a.name.to_string()
    } else {
        format!("{} [{unit}]", a.name)
    }
}

/// A panel's title: each slice axis with its value and unit (`spring_k = 30 N/m`), or "all
/// designs" without slices.
fn slice_title(axes: &[CubeAxis], slices: &[usize], at: &[usize]) -> String {
    let parts: Vec<String> = slices
        .iter()
        .zip(at)
        .map(|(&k, &i)| {
            let unit = axes[k].name.unit();
            let unit =
                if unit.is_empty() || unit == "–" { String::new() } else { format!(" {unit}") };
            format!("{} = {}{unit}", axes[k].name, axes[k].values[i])
        })
        .collect();
    if parts.is_empty() { "all designs".to_string() } else { parts.join(", ") }
}

/// The figures of a request: `map.{png,svg}` (or, beyond [`MAX_PANELS`] slices, one
/// `map-NNN_AXIS-VALUE….{png,svg}` per slice, named by its slice axes' values) and, comparing with
/// slices, `family.{png,svg}`. `--at` keeps only the slices it names.
pub fn maps(cube: &Cube, req: &MapRequest) -> Result<Vec<Artefact>, Error> {
    let axes = &cube.axes;
    let l = layout(&cube.path.display().to_string(), axes, req)?;
    let z = cube.column(&req.z).expect("the cube holds the column").view();
    let (xs, ys) = (axes[l.x].numbers(), axes[l.y].numbers());
    let (log_x, log_y) = (axes[l.x].log, axes[l.y].log);
    let z_unit =
        csea_dynamics::outcome_column(&req.z).map_or(String::new(), |c| format!(" [{}]", c.unit));
    let mut panels = Vec::new();
    let mut family = Vec::new();
    let compare = l.compare.map(|(k, a, b)| (k, [a, b]));
    let compare = compare.as_ref().map(|(k, ab)| (*k, &ab[..]));
    let mut names = Vec::new();
    for (at, planes) in slice_planes(z, axes, &l.slices, compare, l.y, l.x) {
        if l.at.iter().any(|&(pos, i)| at[pos] != i) {
            continue;
        }
        let title = slice_title(axes, &l.slices, &at);
        names.push(slice_name(axes, &l.slices, &at));
        let (values, lines) = match planes.as_slice() {
            [a, b] => {
                let delta = ndarray::Zip::from(a).and(b).map_collect(|&a, &b| a - b);
                let or0 = ndarray::Zip::from(a).and(b).map_collect(|&a, &b| {
                    (if a.is_nan() { 0.0 } else { a }) - (if b.is_nan() { 0.0 } else { b })
                });
                let field = GridField { xs: &xs, ys: &ys, values: or0.view(), log_x, log_y };
                // A crossover is where both strokes lift off: never drawn through a region
                // where one of them does not.
                let both =
                    ndarray::Zip::from(a).and(b).map_collect(|a, b| !a.is_nan() && !b.is_nan());
                (delta, csea_fit::isoline::restrict(isolines(&field, 0.0), &xs, &ys, &both.view()))
            }
            [v] => (v.to_owned(), Vec::new()),
            _ => unreachable!("one or two planes"),
        };
        if let Some(k) = l.by {
            let i = l.slices.iter().position(|&s| s == k).expect("a slice axis");
            family.push((axes[k].numbers()[at[i]], lines.clone()));
        }
        panels.push(MapPanel { title, values, lines });
    }
    fn map_axis<'v>(a: &CubeAxis, v: &'v [f64]) -> MapAxis<'v> {
        MapAxis { label: axis_label(a), values: v, log: a.log }
    }
    let what = match &req.compare {
        Some(c) => {
            format!("Δ {} = {}({}={}) − {}({}={})", req.z, req.z, c.axis, c.a, req.z, c.axis, c.b)
        }
        None => req.z.clone(),
    };
    let title = format!("{what} over {} × {} ({})", req.x, req.y, cube.path.display());
    let figure = |panels: Vec<MapPanel>, title: String| {
        csea_figures::maps(&Maps {
            title,
            x: map_axis(&axes[l.x], &xs),
            y: map_axis(&axes[l.y], &ys),
            z_label: format!("{what}{z_unit}"),
            signed: req.compare.is_some(),
            scale: req.scale,
            panels,
        })
    };
    let mut files = Vec::new();
    if panels.len() <= MAX_PANELS {
        files.extend(Artefact::figure("map", figure(panels, title)?));
    } else {
        for (k, p) in panels.into_iter().enumerate() {
            let t = format!("{title}: {}", p.title);
            let name = format!("map-{k:03}_{}", names[k]);
            files.extend(Artefact::figure(&name, figure(vec![p], t)?));
        }
    }
    if let (Some(k), Some(c)) = (l.by, &req.compare)
        && family.len() >= 2
    {
        let f = csea_figures::family(&Family {
            title: format!(
                "Where {}={} and {}={} cross, by {} ({})",
                c.axis,
                c.a,
                c.axis,
                c.b,
                axes[k].name,
                cube.path.display()
            ),
            x: map_axis(&axes[l.x], &xs),
            y: map_axis(&axes[l.y], &ys),
            by_label: axis_label(&axes[k]),
            slices: family,
        })?;
        files.extend(Artefact::figure("family", f));
    }
    Ok(files)
}
