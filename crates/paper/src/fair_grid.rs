//! Beyond the paper, fairly: over every motor of the best-CVT grid, the SEA with its best spring
//! (the paper's SEA keeps the spring chosen for the C-SEA), against the C-SEA's best CVT line at
//! the paper's spring and the paper's criteria's CVT at that best SEA spring. The better of the
//! two C-SEAs is a lower bound of the C-SEA whose spring and CVT are tuned together (a full
//! co-design of every motor, `csea optimize --vary spring_k --vary g0 --vary r --sweep`, takes
//! minutes, not seconds: a stiff spring makes every adaptive stroke long).

use csea_dynamics::{Integrator, OUTCOMES, Params, Transmission};
use csea_grid::Grid;
use csea_optimize::Optimum;
use csea_optimize::codesign::{CoDesign, Sense, Vary};
use csea_study::codesign_map::{CoRow, codesign_map, codesign_map_bytes};
use csea_study::optimum::{MapExec, MapRow};
use csea_study::{Artefact, Error};
use serde::Serialize;

use crate::inputs::Inputs;
use crate::stats::Stats;

/// The box of the SEA's spring \[N/m\]: from a tenth of the paper's 49.05 N/m to a spring stiff
/// enough to act as a rigid link at every motor of the grid but the lightest and least damped.
pub const SEA_SPRING_BOX: (f64, f64) = (5.0, 5000.0);

/// The comparison over the grid.
#[derive(Debug, Serialize)]
pub struct FairGrid {
    pub spring_box: (f64, f64),
    /// Motors whose best SEA was found.
    pub optimised: usize,
    /// Best SEA springs at the box's upper end (stiffer is better up to a rigid link: the motor
    /// is best coupled directly there) and at its lower end.
    pub at_upper: usize,
    pub at_lower: usize,
    /// The best SEA's spring \[N/m\].
    pub spring: Option<Stats>,
    /// The best SEA's apex over the paper's SEA's \[m\].
    pub sea_gain: Option<Stats>,
    /// Apex height of the best CVT line at the paper's spring, of the paper's criteria's CVT
    /// (G0 = 2, R = 0.99·G0/x_c) at the best SEA's spring, and of the better of the two, over the
    /// best SEA's \[m\].
    pub paper_spring: Option<Stats>,
    pub sea_spring: Option<Stats>,
    pub better: Option<Stats>,
    /// Motors where the better C-SEA is above the best SEA, of those compared.
    pub cvt_ahead: usize,
    pub compared: usize,
    /// Each motor's best SEA apex \[m\], in the grid's order (None where none was found): in
    /// `best_sea.parquet`, not in the report.
    #[serde(skip)]
    pub apex: Vec<Option<f64>>,
}

/// The best SEA of a motor: its spring varied in [`SEA_SPRING_BOX`] for the highest apex.
fn sea_problem(base: Params) -> CoDesign {
    let sea = Params { transmission: Transmission::Sea, integrator: Integrator::Adaptive, ..base };
    let vary = vec![Vary {
        name: csea_dynamics::ParamName::SpringK,
        lo: SEA_SPRING_BOX.0,
        hi: SEA_SPRING_BOX.1,
    }];
    let apex = OUTCOMES.iter().find(|c| c.name == "apex_height").expect("an outcome");
    CoDesign { base: sea, vary, objective: apex, sense: Sense::Maximize, bounds: Vec::new() }
}

fn apex(row: &CoRow) -> Option<f64> {
    let k = OUTCOMES.iter().position(|c| c.name == "apex_height")?;
    row.optimum.as_ref().ok()?.outcomes[k]
}

/// The comparison and its file (`best_sea.parquet`); `lines` are the best-CVT section's map of
/// the same grid.
pub fn section(
    inp: &Inputs,
    grid: &Grid,
    lines: &[MapRow],
) -> Result<(FairGrid, Vec<Artefact>), Error> {
    let template = sea_problem(*grid.base());
    // The grid's motors as SEAs (each row is its own base design).
    let seas = Grid::new(template.base, grid.axes().to_vec())
        .expect("the grid's axes on another base")
        .with_derived(grid.derived().to_vec())
        .with_variables(grid.variables().to_vec());
    let rows = codesign_map(&seas, &template, None, inp.progress, MapExec::Memory)?;
    let bytes = codesign_map_bytes(&inp.optimize_spec, &seas, &template, &rows, &inp.engine)?;
    let files = vec![Artefact::new("best_sea.parquet", bytes)];
    // The paper's criteria's CVT of each motor at its best SEA's spring.
    let at_spring: Vec<Params> = rows
        .iter()
        .map(|r| {
            let k = r.optimum.as_ref().ok().and_then(|o| o.values[0]);
            let base = Params { transmission: Transmission::Cvt, ..r.params };
            Params { spring_k: k.unwrap_or(f64::NAN), ..base }
        })
        .collect();
    let criteria = csea_sweep::execute::map_designs_blocks(&at_spring, None, inp.progress, |b| {
        b.iter()
            .map(|p| {
                let base = Params {
                    transmission: Transmission::Cvt,
                    integrator: Integrator::Adaptive,
                    ..*p
                };
                let cvt = csea_optimize::paper_criteria(&base);
                csea_study::optimum::at(&base, Some(cvt)).map(|l| l.apex_height)
            })
            .collect::<Vec<Option<f64>>>()
    })?;
    let best: Vec<Option<f64>> = rows.iter().map(apex).collect();
    let line = |o: &Result<Optimum, _>| o.as_ref().ok().map(|o: &Optimum| o.apex_height);
    let (mut paper, mut sea, mut better) = (Vec::new(), Vec::new(), Vec::new());
    for ((b, l), c) in best.iter().zip(lines).zip(&criteria) {
        let (Some(b), Some(p)) = (b, line(&l.optimum)) else { continue };
        paper.push(p - b);
        let s = c.map(|s| s - b);
        sea.extend(s);
        better.push(s.map_or(p - b, |s| s.max(p - b)));
    }
    let ok: Vec<_> = rows.iter().filter_map(|r| r.optimum.as_ref().ok()).collect();
    let limited = |side: &str| ok.iter().filter(|o| o.limited_by[0] == side).count();
    let springs: Vec<f64> = ok.iter().filter_map(|o| o.values[0]).collect();
    let sea_gain: Vec<f64> =
        best.iter().zip(lines).filter_map(|(b, l)| Some((*b)? - l.v_sea?)).collect();
    let fair = FairGrid {
        spring_box: SEA_SPRING_BOX,
        optimised: ok.len(),
        at_upper: limited("upper"),
        at_lower: limited("lower"),
        spring: Stats::of(&springs),
        sea_gain: Stats::of(&sea_gain),
        paper_spring: Stats::of(&paper),
        sea_spring: Stats::of(&sea),
        cvt_ahead: better.iter().filter(|&&d| d > 0.0).count(),
        compared: better.len(),
        better: Stats::of(&better),
        apex: best,
    };
    Ok((fair, files))
}
