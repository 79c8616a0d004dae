//! The shipped sweep files that are not the paper's own grid use a horizon long enough that no
//! design of theirs is cut by it: every design that does not lift off still does not with 5× the
//! horizon (checked on the batched kernel, every such design), so no share or crossover of theirs
//! is the horizon's verdict. The paper's Fig. 5 keeps 0.2 s, and its check says so.

use csea_grid::Spec;
use csea_sweep::compute_all;
use csea_sweep::horizon::{HORIZON_SAMPLE, horizon_check};

fn check(file: &str) -> csea_sweep::horizon::HorizonCheck {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps").join(file);
    let spec = Spec::read(&path).unwrap();
    let out = compute_all(&spec, None).unwrap();
    let ids: Vec<u64> = out
        .iter()
        .enumerate()
        .filter(|(_, o)| o.outcome.lift_off.is_none())
        .map(|(i, _)| i as u64)
        .collect();
    assert!(ids.len() <= HORIZON_SAMPLE, "{file}: every design that did not lift off is checked");
    horizon_check(spec.grid(), &ids)
}

#[test]
fn no_shipped_study_is_decided_by_its_horizon() {
    for file in [
        "crossover_body_mass.toml",
        "crossover_spring.toml",
        "crossover_stroke.toml",
        "cvt_knots.toml",
        "cvt_slope.toml",
        "fig5_optimize.toml",
    ] {
        let h = check(file);
        assert!(!h.depends(), "{file}: {h:?}");
        assert_eq!(h.checked, h.no_lift_off, "{file}");
    }
}

#[test]
fn the_papers_fig5_grid_keeps_its_horizon_and_the_check_sees_it() {
    let h = check("fig5.toml");
    assert!(h.no_lift_off > 0 && h.depends(), "{h:?}");
}
