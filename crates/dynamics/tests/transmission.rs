//! The gearbox of eqs. 2 and 4 (the inverse of eq. 4 against the forward form) and Fig. 2's
//! kinematic profile against the paper's numbers and closed forms.

use csea_dynamics::transmission::{cvt_output_displacement, cvt_ratio, gearing};
use csea_dynamics::{Params, Transmission, kinematic_profile};

#[test]
fn inverse_of_eq4_round_trips() {
    // x_in → x_out by eq. 4, back by the inverse: identity to rounding.
    for &(g0, r) in &[(2.0, 9.9), (2.0, 0.0), (1.0, -3.0), (3.5, 20.0)] {
        for i in 0..=100 {
            let x_in = 0.18 * i as f64 / 100.0;
            let x_out = cvt_output_displacement(g0, r, x_in);
            if cvt_ratio(g0, r, x_in) < 1e-3 {
                continue; // past (or at) the apex of eq. 4, where the smaller root is another x_in
            }
            let back = gearing(Transmission::Cvt, g0, r, x_out);
            assert!((back.x_in - x_in).abs() < 1e-12, "g0 {g0} r {r} x_in {x_in}");
            // Gr = s = sqrt(G0² − 2·R·x_out) equals eq. 2; compared squared, since near Gr = 0
            // the square root amplifies the rounding of its argument.
            let gr = cvt_ratio(g0, r, x_in);
            assert!((back.gr * back.gr - gr * gr).abs() < 1e-12, "{} vs {gr}", back.gr);
        }
    }
}

#[test]
fn zero_slope_is_a_constant_ratio() {
    let g = gearing(Transmission::Cvt, 2.0, 0.0, 0.1);
    assert_eq!(g.gr, 2.0);
    assert_eq!(g.x_in, 0.05);
}

/// Paper Sec. IV-A: "peak value of 4.91 N, half of the peak input force of 9.81 N".
#[test]
fn fig2_peaks_match_the_paper() {
    let profile = kinematic_profile(&Params::default(), 2001).unwrap();
    let peak_out = profile.iter().map(|p| p.f_out).fold(f64::MIN, f64::max);
    let peak_in = profile.iter().map(|p| p.f_in).fold(f64::MIN, f64::max);
    // Closed form: F_out(0) = k·x_max/G0 = 49.05·0.2/2 = 4.905 N; F_in(0) = k·x_max = 9.81 N.
    assert!((peak_out - 4.905).abs() < 1e-12, "{peak_out}");
    assert_eq!(profile[0].f_out, peak_out, "the peak sits at x_in = 0");
    assert!((peak_in - 9.81).abs() < 1e-12);
    // It drops at the end of the stroke: F_in = 0 at x_in = x_max.
    assert_eq!(profile.last().unwrap().f_out, 0.0);
}

/// At R = R_crit = k·G0/F0 = 10 (eq. 7) the output force is constant: k·x_max/G0.
#[test]
fn critical_slope_gives_constant_output_force() {
    // R_crit = k·G0/F0 = 49.05·2/9.81 = 10 (docs/model.md); computed it rounds to 10 − 2e-15.
    assert!((Params::default().r_critical() - 10.0).abs() < 1e-12);
    let p = Params { r: 10.0, ..Params::default() };
    let profile = kinematic_profile(&p, 10_001).unwrap();
    for pt in profile.iter().filter(|pt| pt.x_in <= 0.999 * p.stroke) {
        assert!((pt.f_out - 4.905).abs() < 1e-9, "x_in {} F_out {}", pt.x_in, pt.f_out);
    }
    assert!(profile.last().unwrap().f_out.is_nan(), "0/0 at the very end");
}

#[test]
fn slope_past_zero_ratio_is_rejected() {
    let p = Params { r: 10.5, ..Params::default() };
    let err = kinematic_profile(&p, 11).unwrap_err();
    assert!(err.to_string().contains("`r`"), "{err}");
}
