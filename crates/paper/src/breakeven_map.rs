//! Beyond the paper: the break-even CVT efficiency of every motor of a grid (`csea breakeven
//! --param cvt_efficiency` at each): the η below which the SEA jumps higher, by apex height, with
//! the adaptive integrator; where there is none in [0.5, 1], on which side the C-SEA stays. Its
//! distribution and its map over km × m2.

use csea_dynamics::{Integrator, ParamName, ParamValue, Params, Transmission, integrate};
use csea_grid::Grid;
use csea_optimize::breakeven::{Breakeven, breakeven};
use serde::Serialize;

use crate::best_cvt::{Stats, axis_values};
use csea_study::{Artefact, Error};

/// The range of η searched.
pub const RANGE: (f64, f64) = (0.5, 1.0);

/// The break-even efficiency over a grid's motors.
#[derive(Debug, Serialize)]
pub struct BreakevenMap {
    pub label: String,
    pub motors: usize,
    pub range: (f64, f64),
    /// The break-even η of each motor (design order), None where there is none in the range.
    pub eta: Vec<Option<f64>>,
    /// Motors whose C-SEA is below the SEA even at η = 1, and those above it even at η = 0.5.
    pub cvt_below_at_one: usize,
    pub cvt_above_at_low: usize,
    /// The break-even η where there is one, and its quartiles.
    pub stats: Option<Stats>,
    pub quartiles: Option<(f64, f64)>,
}

/// The design `p` with transmission `t`, by the adaptive integrator.
fn design(p: &Params, t: Transmission) -> Params {
    Params { transmission: t, integrator: Integrator::Adaptive, ..*p }
}

/// The apex of a design at efficiency `eta` (None without lift-off).
fn apex(p: &Params, eta: f64) -> Option<f64> {
    let d = Params { cvt_efficiency: eta, ..*p }.validate().ok()?;
    integrate(&d).outcome.lift_off.map(|l| l.apex_height)
}

/// The break-even η of motor `p`, or on which side the C-SEA stays (Err(true): above the SEA at
/// the range's lower end; Err(false): below it at η = 1 or no answer).
fn motor(p: &Params) -> Result<f64, bool> {
    let base = design(p, Transmission::Cvt);
    let problem = Breakeven {
        base,
        param: ParamName::CvtEfficiency,
        range: RANGE,
        variants: (
            ParamName::Transmission,
            [
                ParamValue::Transmission(Transmission::Cvt),
                ParamValue::Transmission(Transmission::Sea),
            ],
        ),
        outcome: csea_dynamics::outcome_column("apex_height").expect("an outcome"),
        tol: 1e-9 * (RANGE.1 - RANGE.0),
    };
    match breakeven(&problem) {
        Ok(t) => Ok(t.value),
        Err(_) => {
            let sea = apex(&design(p, Transmission::Sea), 1.0);
            let low = apex(&base, RANGE.0);
            Err(matches!((low, sea), (Some(c), Some(s)) if c > s))
        }
    }
}

/// The map of `grid` (its km × m2 motors), labelled `label`, and its figure.
pub fn section(grid: &Grid, label: &str) -> Result<(BreakevenMap, Vec<Artefact>), Error> {
    let none = csea_sweep::NoProgress;
    let answers: Vec<Result<f64, bool>> =
        csea_sweep::execute::map_grid_blocks(grid, None, &none, |ps| {
            ps.iter().map(motor).collect()
        })?;
    let eta: Vec<Option<f64>> = answers.iter().map(|a| a.ok()).collect();
    let found: Vec<f64> = eta.iter().flatten().copied().collect();
    let quartile = |q: f64, v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v[((v.len() - 1) as f64 * q).round() as usize]
    };
    let map = BreakevenMap {
        label: label.to_string(),
        motors: eta.len(),
        range: RANGE,
        cvt_below_at_one: answers.iter().filter(|a| matches!(a, Err(false))).count(),
        cvt_above_at_low: answers.iter().filter(|a| matches!(a, Err(true))).count(),
        stats: Stats::of(&found),
        quartiles: (!found.is_empty()).then(|| (quartile(0.25, &found), quartile(0.75, &found))),
        eta,
    };
    let files = figure(grid, &map)?;
    Ok((map, files))
}

/// The map of the break-even η over km × m2 (grey where there is none in the range).
fn figure(grid: &Grid, map: &BreakevenMap) -> Result<Vec<Artefact>, Error> {
    let (km, m2) = (axis_values(grid, ParamName::Km), axis_values(grid, ParamName::M2));
    if km.len() * m2.len() != map.eta.len() || km.is_empty() {
        return Ok(Vec::new());
    }
    // Motors in design order: m2 the slower axis, km the faster.
    let values = ndarray::Array2::from_shape_fn((m2.len(), km.len()), |(j, i)| {
        map.eta[j * km.len() + i].unwrap_or(f64::NAN)
    });
    let log = |v: &[f64]| v.len() >= 3 && v[0] > 0.0 && (v[2] / v[1] - v[1] / v[0]).abs() < 1e-9;
    let figure = csea_figures::maps(&csea_figures::Maps {
        title: format!(
            "Break-even CVT efficiency: below it the SEA jumps higher (apex height; {})",
            map.label
        ),
        x: csea_figures::MapAxis { label: "km [N·s/m]".into(), values: &km, log: log(&km) },
        y: csea_figures::MapAxis { label: "m2 [kg]".into(), values: &m2, log: log(&m2) },
        z_label: "break-even η [–]".into(),
        signed: false,
        scale: csea_figures::Scale::Shared,
        panels: vec![csea_figures::MapPanel {
            title: format!("grey: no tie for η in [{}, {}]", RANGE.0, RANGE.1),
            values,
            lines: Vec::new(),
        }],
    })?;
    Ok(Artefact::figure("breakeven_efficiency", figure).into())
}
