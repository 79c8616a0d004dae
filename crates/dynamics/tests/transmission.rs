//! The gearbox of eqs. 2 and 4: the inverse of eq. 4 against the forward form.

use csea_dynamics::Transmission;
use csea_dynamics::transmission::{cvt_output_displacement, cvt_ratio, gearing};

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
