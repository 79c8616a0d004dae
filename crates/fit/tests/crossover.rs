//! Where a crossover crosses the stated motor masses (`LineSummary::km_at`).

/// The crossover's km at a stated m2, interpolated in log m2: on the paper's red line (straight in
/// (km, log10 m2) from (0, 0.1 kg) to (3, 0.001 kg)), km = (log10 m2 + 1)·(−3/2) exactly; a line
/// that does not reach an m2 has no km there; one crossing it twice has both.
#[test]
fn km_at_a_stated_m2_is_where_the_crossover_crosses_it() {
    use csea_fit::crossover::{LineSummary, crossings};
    let paper = vec![vec![(0.0, 0.1), (1.5, 0.01), (3.0, 0.001)]];
    for (m2, km) in [
        (0.001, 3.0),
        (0.003, -1.5 * (0.003f64.log10() + 1.0)),
        (0.01, 1.5),
        (0.03, -1.5 * (0.03f64.log10() + 1.0)),
    ] {
        let got = crossings(&paper, m2);
        assert_eq!(got.len(), 1, "{m2}");
        assert!((got[0] - km).abs() < 1e-12, "{m2}: {} against {km}", got[0]);
    }
    assert!(crossings(&paper, 0.5).is_empty());
    let bent = vec![vec![(0.0, 0.001), (1.0, 0.01), (2.0, 0.001)]];
    assert_eq!(crossings(&bent, 0.003).len(), 2);
    let s = LineSummary::of(&paper);
    assert_eq!(s.km_at.iter().map(|a| a.m2).collect::<Vec<_>>(), csea_fit::crossover::KM_AT_M2);
}
