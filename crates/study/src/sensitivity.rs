//! Sobol' indices of one outcome of a Saltelli sweep, in design order: one series per
//! combination of the grid axes and, with a comparison, Δ = z(A) − z(B) per sample point; the
//! designs that did not lift off refused, counted as 0 or left out with their base points.
//! `csea sensitivity` and REPORT.md's section both compute their indices here.

use csea_grid::Spec;
use csea_sample::{Bootstrap, Indices, Layout, sobol_indices};
use serde::Serialize;

use crate::Error;
use crate::analysis::Compare;

/// What to do with designs that did not lift off (their outcome is null).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NoLiftOff {
    /// Refuse, naming how many (the default).
    Refuse,
    /// Count their outcome as 0.
    Zero,
    /// Leave out every base point (its whole block of rows) with one.
    Drop,
}

impl NoLiftOff {
    pub fn parse(text: &str) -> Result<NoLiftOff, Error> {
        match text {
            "refuse" => Ok(NoLiftOff::Refuse),
            "zero" => Ok(NoLiftOff::Zero),
            "drop" => Ok(NoLiftOff::Drop),
            _ => Err(Error::input(
                format!("no_lift_off = {text:?}"),
                "\"refuse\", \"zero\" or \"drop\"",
            )),
        }
    }
}

/// The indices of one series of outputs.
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    /// `transmission = cvt`, or `Δ cvt − sea` (with the other axes' values).
    pub series: String,
    pub indices: Indices,
}

/// What [`analyse`] found.
#[derive(Debug, Clone)]
pub struct Analysed {
    pub analyses: Vec<Analysis>,
    /// The layout the indices were computed on (fewer base points where some were dropped).
    pub used: Layout,
    /// Designs that did not lift off, and the base points whose block holds one.
    pub designs_missing: usize,
    pub bad_blocks: usize,
    /// Whether each base point was kept.
    pub keep: Vec<bool>,
}

/// The indices of outcome `z` (named `z_name`, one value per design of `spec`, NaN without
/// lift-off) over the Saltelli `layout` of `spec`'s sample rows; `what` names the results.
#[allow(clippy::too_many_arguments)]
pub fn analyse(
    what: &str,
    spec: &Spec,
    layout: Layout,
    z_name: &str,
    z: &[f64],
    compare: Option<&Compare>,
    boot: Bootstrap,
    policy: NoLiftOff,
) -> Result<Analysed, Error> {
    let per = spec.grid().axes_len() as usize;
    let series = series(spec, z, per, compare)?;
    // Base points whose block holds a design that did not lift off, in any series used.
    let step = layout.step();
    let mut bad_blocks: Vec<usize> = series
        .iter()
        .flat_map(|(_, ys)| ys.iter().enumerate())
        .filter(|(_, y)| y.is_nan())
        .map(|(i, _)| i / step)
        .collect();
    let designs_missing = z.iter().filter(|y| y.is_nan()).count();
    bad_blocks.sort_unstable();
    bad_blocks.dedup();
    if designs_missing > 0 && policy == NoLiftOff::Refuse {
        return Err(Error::input(
            format!(
                "{what}: {designs_missing} of {} designs did not lift off (no `{z_name}`), in {} \
                 of {} base points",
                z.len(),
                bad_blocks.len(),
                layout.base
            ),
            "expected every design to lift off; or choose no_lift_off = \"zero\" (count them as \
             0) or \"drop\" (leave out the base points with one)",
        ));
    }
    let keep: Vec<bool> = (0..layout.base).map(|b| bad_blocks.binary_search(&b).is_err()).collect();
    let kept = keep.iter().filter(|k| **k).count();
    if kept < 2 {
        return Err(Error::input(
            format!("{what}: {kept} base points left after dropping those that did not lift off"),
            "at least 2",
        ));
    }
    let used =
        Layout { base: if policy == NoLiftOff::Drop { kept } else { layout.base }, ..layout };
    let mut analyses = Vec::new();
    for (label, ys) in &series {
        let ys: Vec<f64> = match policy {
            NoLiftOff::Drop => ys
                .chunks(step)
                .zip(&keep)
                .filter(|(_, k)| **k)
                .flat_map(|(c, _)| c.iter().copied())
                .collect(),
            _ => ys.iter().map(|y| if y.is_nan() { 0.0 } else { *y }).collect(),
        };
        let indices = sobol_indices(&ys, used, boot)
            .map_err(|e| Error::input(format!("{what}: `{z_name}`"), e.to_string()))?;
        analyses.push(Analysis { series: label.clone(), indices });
    }
    Ok(Analysed { analyses, used, designs_missing, bad_blocks: bad_blocks.len(), keep })
}

/// The series analysed: one per combination of the grid axes, then with `compare` one Δ per
/// combination of the other axes; each a value per sample row, in row order.
fn series(
    spec: &Spec,
    z: &[f64],
    per: usize,
    compare: Option<&Compare>,
) -> Result<Vec<(String, Vec<f64>)>, Error> {
    let grid = spec.grid();
    let axes = grid.axes();
    let mut idx = Vec::new();
    let label = |g: usize, skip: Option<usize>, idx: &mut Vec<usize>| -> String {
        grid.indices(g as u64, idx);
        let parts: Vec<String> = axes
            .iter()
            .enumerate()
            .filter(|(k, a)| Some(*k) != skip && a.values.len() > 1)
            .map(|(k, a)| format!("{} = {}", a.name, a.values[idx[k]]))
            .collect();
        parts.join(", ")
    };
    let rows = z.len() / per;
    let column = |g: usize| -> Vec<f64> { (0..rows).map(|r| z[r * per + g]).collect() };
    let mut out: Vec<(String, Vec<f64>)> = (0..per)
        .map(|g| {
            let l = label(g, None, &mut idx);
            (if l.is_empty() { "all".to_string() } else { l }, column(g))
        })
        .collect();
    let Some(c) = compare else {
        return Ok(out);
    };
    let k = axes.iter().position(|a| a.name.as_str() == c.axis).ok_or_else(|| {
        Error::input(
            format!("compare = {}={},{}", c.axis, c.a, c.b),
            format!(
                "an axis of the sweep: {}",
                axes.iter().map(|a| a.name.as_str()).collect::<Vec<_>>().join(", ")
            ),
        )
    })?;
    let find = |v: &str| {
        axes[k].values.iter().position(|x| x.to_string().trim_matches('"') == v).ok_or_else(|| {
            Error::input(
                format!("compare = {}={},{}: {v}", c.axis, c.a, c.b),
                format!(
                    "values of the axis: {}",
                    axes[k].values.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", ")
                ),
            )
        })
    };
    let (ia, ib) = (find(&c.a)?, find(&c.b)?);
    for g in 0..per {
        grid.indices(g as u64, &mut idx);
        if idx[k] != ia {
            continue;
        }
        // The same combination of the other axes, with B on the compared one.
        let mut other = idx.clone();
        other[k] = ib;
        let gb = other.iter().zip(axes).fold(0usize, |acc, (&i, a)| acc * a.values.len() + i);
        let (za, zb) = (column(g), column(gb));
        let rest = label(g, Some(k), &mut idx);
        let name = format!(
            "Δ {} − {}{}",
            c.a,
            c.b,
            if rest.is_empty() { String::new() } else { format!(" ({rest})") }
        );
        out.push((name, za.iter().zip(&zb).map(|(a, b)| a - b).collect()));
    }
    Ok(out)
}
