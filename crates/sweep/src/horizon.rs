//! Whether a grid's verdicts depend on its horizon: its `no_lift_off` designs simulated again
//! with a longer one.

use csea_dynamics::Design;
use csea_grid::Grid;
use rayon::prelude::*;

use crate::execute::{Kernel, compute_block};

/// How many times the horizon a [`horizon_check`] gives the strokes that did not lift off.
pub const HORIZON_FACTOR: f64 = 5.0;

/// Most designs a [`horizon_check`] simulates again (spread evenly over those given).
pub const HORIZON_SAMPLE: usize = 2000;

/// Whether a grid's verdicts depend on its horizon: the designs `ids` (those that did not lift
/// off) simulated again with [`HORIZON_FACTOR`] times their horizon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct HorizonCheck {
    /// Designs that did not lift off.
    pub no_lift_off: usize,
    /// Of them, the ones simulated again (all, or an even sample of [`HORIZON_SAMPLE`]).
    pub checked: usize,
    /// Of those, the ones that lift off with the longer horizon: their verdict is the horizon's.
    pub lift_off_later: usize,
}

impl HorizonCheck {
    /// Whether some answer of the grid was decided by its horizon.
    pub fn depends(&self) -> bool {
        self.lift_off_later > 0
    }
}

/// Simulates the designs `ids` of `grid` (those that did not lift off) again with
/// [`HORIZON_FACTOR`] times their horizon, on the batched kernel (at most [`HORIZON_SAMPLE`] of
/// them, evenly spread).
pub fn horizon_check(grid: &Grid, ids: &[u64]) -> HorizonCheck {
    let step = ids.len().div_ceil(HORIZON_SAMPLE).max(1);
    let longer: Vec<Design> = ids
        .iter()
        .step_by(step)
        .filter_map(|&id| {
            let p = grid.params(id);
            csea_dynamics::Params { horizon: p.horizon * HORIZON_FACTOR, ..p }.validate().ok()
        })
        .collect();
    let lifted = longer
        .par_chunks(256)
        .map(|c| {
            compute_block(c, Kernel::Batched)
                .iter()
                .filter(|o| o.outcome.lift_off.is_some())
                .count()
        })
        .sum();
    HorizonCheck { no_lift_off: ids.len(), checked: longer.len(), lift_off_later: lifted }
}
