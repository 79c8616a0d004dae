//! Beyond the paper: what matters for the jump. A Saltelli sample of the parameters around the
//! paper's design (`sweeps/sensitivity.toml`), each point with C-SEA and SEA: the Sobol' indices
//! of the take-off speed v_liftoff for each transmission and for their difference Δ, and where
//! in the sample C-SEA wins.

use csea_dynamics::{ParamValue, Transmission};
use csea_grid::{SampleSpec, Spec};
use csea_sample::{Bootstrap, Indices};
use csea_study::analysis::Compare;
use csea_study::sensitivity::{NoLiftOff, analyse};
use serde::Serialize;

use csea_study::{Artefact, Error};

/// The outcome analysed: the take-off speed (docs/model.md).
pub const Z: &str = "v_liftoff";

/// The section: the sample, the indices per series and C-SEA's wins.
#[derive(Debug, Serialize)]
pub struct SensitivitySection {
    pub label: String,
    pub description: String,
    pub designs: u64,
    pub sample: SampleSpec,
    pub bootstrap: BootstrapUsed,
    /// Designs that did not lift off (their base points are left out).
    pub no_lift_off: usize,
    pub base_points_used: usize,
    /// C-SEA, SEA and Δ = C-SEA − SEA, in that order.
    pub series: Vec<Series>,
    pub wins: Wins,
}

/// The bootstrap behind the intervals.
#[derive(Debug, Serialize)]
pub struct BootstrapUsed {
    pub resamples: usize,
    pub level: f64,
    pub seed: u64,
}

/// One series' indices.
#[derive(Debug, Serialize)]
pub struct Series {
    pub label: String,
    pub indices: Indices,
}

/// Where C-SEA takes off faster, over the sample's A points (a Sobol' sample of the ranges).
#[derive(Debug, Serialize)]
pub struct Wins {
    pub points: usize,
    /// Share of the points where Δ > 0.
    pub share: f64,
    /// Per sampled parameter, the share in the lower and the upper half of its range.
    pub halves: Vec<Half>,
}

#[derive(Debug, Serialize)]
pub struct Half {
    pub param: String,
    /// The range's midpoint (in the sample's spacing: the geometric mean for a geometric range).
    pub split: f64,
    pub lower: f64,
    pub upper: f64,
}

/// The section and its files: the results (`sensitivity.parquet`), the indices
/// (`sensitivity.json`) and the bar chart (`sensitivity.png`, `.svg`).
pub fn section(
    spec: &Spec,
    label: &str,
    engine: &csea_results::Engine,
) -> Result<(SensitivitySection, Vec<Artefact>), Error> {
    let bad = |why: &str| {
        Error::input(
            format!("{label}: the sensitivity sweep"),
            format!(
                "a [sample] of method \"saltelli\" crossed with transmission = [\"cvt\", \"sea\"] alone: {why}"
            ),
        )
    };
    let sample = spec.sample.clone().ok_or_else(|| bad("it has no [sample]"))?;
    let layout = sample.layout().ok_or_else(|| bad("its sample is not a Saltelli sample"))?;
    let grid = spec.grid();
    let axes = grid.axes();
    let cvt = ParamValue::Transmission(Transmission::Cvt);
    let sea = ParamValue::Transmission(Transmission::Sea);
    if axes.len() != 1 || axes[0].values != [cvt, sea] {
        return Err(bad("its axes differ"));
    }
    let outcomes = csea_sweep::execute::compute_all(spec, None)?;
    let get = csea_dynamics::outcome_column(Z).expect("an outcome").get;
    let z: Vec<f64> = outcomes
        .iter()
        .map(|o| o.outcome.lift_off.as_ref().and_then(get).unwrap_or(f64::NAN))
        .collect();
    // The shared analysis (`csea sensitivity`'s): C-SEA, SEA and their Δ, base points with a
    // design that did not lift off left out.
    let boot = Bootstrap::default();
    let compare = Compare::default();
    let a = analyse(label, spec, layout, Z, &z, Some(&compare), boot, NoLiftOff::Drop)?;
    let names = ["C-SEA", "SEA", "Δ = C-SEA − SEA"];
    let series: Vec<Series> = a
        .analyses
        .into_iter()
        .zip(names)
        .map(|(s, name)| Series { label: name.to_string(), indices: s.indices })
        .collect();
    let (no_lift_off, kept, step) = (a.designs_missing, a.used.base, layout.step());
    let wins = wins(&sample, grid, &a.keep, step, &z);
    let section = SensitivitySection {
        label: label.to_string(),
        description: spec.description.clone(),
        designs: grid.len(),
        sample,
        bootstrap: BootstrapUsed { resamples: boot.resamples, level: boot.level, seed: boot.seed },
        no_lift_off,
        base_points_used: kept,
        series,
        wins,
    };
    let names: Vec<String> =
        section.sample.axes.iter().map(|a| a.name.as_str().to_string()).collect();
    let bars = csea_figures::IndicesBars {
        title: format!(
            "Sobol' indices of the take-off speed {Z} ({} base points, ±{}% intervals)",
            kept,
            boot.level * 100.0
        ),
        names,
        panels: section
            .series
            .iter()
            .map(|s| csea_figures::IndicesPanel {
                title: s.label.clone(),
                s1: s.indices.s1.clone(),
                s1_conf: s.indices.s1_conf.clone(),
                st: s.indices.st.clone(),
                st_conf: s.indices.st_conf.clone(),
            })
            .collect(),
    };
    let mut files = vec![
        Artefact::new(
            "sensitivity.parquet",
            csea_sweep::run::results_bytes(spec, engine, &outcomes)?,
        ),
        Artefact::new("sensitivity.json", serde_json::to_string_pretty(&section)?),
    ];
    files.extend(Artefact::figure("sensitivity", csea_figures::indices(&bars)?));
    Ok((section, files))
}

/// C-SEA's wins over the A rows of the kept base points (`z` in design order, C-SEA then SEA per
/// row): overall, and per parameter in each half of its range.
fn wins(
    sample: &SampleSpec,
    grid: &csea_grid::Grid,
    keep: &[bool],
    step: usize,
    z: &[f64],
) -> Wins {
    let rows = grid.sample().expect("a sampled grid");
    let points: Vec<(Vec<f64>, f64)> = (0..keep.len())
        .filter(|&b| keep[b])
        .map(|b| {
            let row = b * step;
            let x = (0..rows.names().len()).map(|j| rows.number(row as u64, j)).collect();
            (x, z[row * 2] - z[row * 2 + 1])
        })
        .collect();
    let share = |p: &[&(Vec<f64>, f64)]| {
        p.iter().filter(|(_, d)| *d > 0.0).count() as f64 / p.len().max(1) as f64
    };
    let all: Vec<&(Vec<f64>, f64)> = points.iter().collect();
    let halves = sample
        .axes
        .iter()
        .enumerate()
        .map(|(j, axis)| {
            let split = axis.at(0.5);
            let (lower, upper): (Vec<_>, Vec<_>) = points.iter().partition(|(x, _)| x[j] < split);
            Half {
                param: axis.name.as_str().to_string(),
                split,
                lower: share(&lower),
                upper: share(&upper),
            }
        })
        .collect();
    Wins { points: points.len(), share: share(&all), halves }
}
