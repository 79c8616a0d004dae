//! The gearbox between the spring and the end-effector (paper eqs. 1–4).
//!
//! The integrator's state holds the body (= end-effector) position x_out; the gearbox input x_in
//! follows from inverting eq. 4. For the SEA, x_in = x_out and Gr = 1.

use crate::params::Transmission;

/// The gearbox at one output position: input displacement and gear ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gearing {
    /// Gearbox input displacement x_in \[m\].
    pub x_in: f64,
    /// Gear ratio Gr = dx_out/dx_in \[-\] (eq. 2); the mechanical advantage is 1/Gr (eq. 3).
    pub gr: f64,
}

/// Input displacement and gear ratio at output displacement `x_out` \[m\].
///
/// CVT: eq. 4, x_out = G0·x_in − ½·R·x_in², inverted on its smaller root in the cancellation-free
/// form x_in = 2·x_out / (G0 + s) with s = sqrt(G0² − 2·R·x_out). This covers R = 0 (a constant
/// ratio G0, no division by R) and R < 0 (a ratio rising along the stroke). The gear ratio of
/// eq. 2 at that x_in, G0 − R·x_in, equals s exactly in real arithmetic; s is used because it has
/// no cancellation as Gr approaches zero near the critical slope.
///
/// Past the CVT's range (G0² < 2·R·x_out) the result is NaN: the caller keeps x_out inside it.
#[inline(always)]
pub fn gearing(transmission: Transmission, g0: f64, r: f64, x_out: f64) -> Gearing {
    match transmission {
        Transmission::Sea => Gearing { x_in: x_out, gr: 1.0 },
        Transmission::Cvt => {
            let s = (g0 * g0 - 2.0 * r * x_out).sqrt();
            Gearing { x_in: 2.0 * x_out / (g0 + s), gr: s }
        }
    }
}

/// Spring force F_in = k·(x_u − x_in) \[N\] (eq. 1).
#[inline(always)]
pub fn input_force(spring_k: f64, x_u: f64, x_in: f64) -> f64 {
    spring_k * (x_u - x_in)
}

/// Output displacement of the CVT, x_out = G0·x_in − ½·R·x_in² \[m\] (eq. 4).
#[inline]
pub fn cvt_output_displacement(g0: f64, r: f64, x_in: f64) -> f64 {
    g0 * x_in - 0.5 * r * x_in * x_in
}

/// Gear ratio of the CVT as a function of its input, Gr = G0 − R·x_in (eq. 2).
#[inline]
pub fn cvt_ratio(g0: f64, r: f64, x_in: f64) -> f64 {
    g0 - r * x_in
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
