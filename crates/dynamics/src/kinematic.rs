//! The kinematic CVT check of the paper's Fig. 2 (Sec. IV-A).
//!
//! Masses are ignored and the actuator is held at x_u = x_max; the gearbox input x_in is swept over
//! [0, x_max] and the gearbox's analytic outputs are evaluated: F_in = k·(x_max − x_in) (eq. 1),
//! Gr = G0 − R·x_in (eq. 2), MA = 1/Gr (eq. 3), x_out and F_out = F_in·MA (eq. 4).

use serde::Serialize;

use crate::ParamError;
use crate::params::Params;
use crate::transmission::{cvt_output_displacement, cvt_ratio, input_force};

/// One point of the kinematic profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KinematicPoint {
    /// Gearbox input displacement \[m\].
    pub x_in: f64,
    /// Spring force F_in \[N\] (eq. 1).
    #[serde(rename = "F_in")]
    pub f_in: f64,
    /// Gear ratio Gr \[-\] (eq. 2).
    #[serde(rename = "Gr")]
    pub gr: f64,
    /// Mechanical advantage MA = 1/Gr \[-\] (eq. 3).
    #[serde(rename = "MA")]
    pub ma: f64,
    /// End-effector displacement x_out \[m\] (eq. 4).
    pub x_out: f64,
    /// Output force F_out = F_in/Gr \[N\] (eq. 4). NaN where both are zero (0/0 at x_in = x_max
    /// when R = G0/x_max, the critical slope of the paper's numbers).
    #[serde(rename = "F_out")]
    pub f_out: f64,
}

impl KinematicPoint {
    /// The columns of a kinematic-profile table (CSV and parquet), in order.
    pub const COLUMNS: &'static [crate::Column<KinematicPoint>] = &[
        ("x_in", |p| p.x_in),
        ("F_in", |p| p.f_in),
        ("Gr", |p| p.gr),
        ("MA", |p| p.ma),
        ("x_out", |p| p.x_out),
        ("F_out", |p| p.f_out),
    ];
}

/// The Fig. 2 profile at `points` evenly spaced x_in in [0, stroke] (endpoints exact).
///
/// Uses `spring_k`, `stroke`, `g0` and `r` of `params`. Unlike a dynamic stroke (which only reaches
/// x_in < x_max), the whole input range is swept here, so `r` may be at most `g0/stroke`, where the
/// gear ratio reaches zero exactly at the end; R = R_crit = k·G0/F0 is allowed. With
/// `profile = "knots"` the profile's gear ratios are used instead (of a design that validates).
pub fn kinematic_profile(
    params: &Params,
    points: usize,
) -> Result<Vec<KinematicPoint>, ParamError> {
    let invalid = |name: &'static str, value: f64, allowed: String| ParamError::Invalid {
        name,
        value: value.to_string(),
        allowed,
    };
    for (name, x) in [("spring_k", params.spring_k), ("stroke", params.stroke), ("g0", params.g0)] {
        if !(x.is_finite() && x > 0.0) {
            return Err(invalid(name, x, "a finite number > 0".to_string()));
        }
    }
    let knots = match params.profile {
        crate::Profile::Linear => None,
        crate::Profile::Knots => {
            params.validate()?;
            params.knots_profile()
        }
    };
    let r_max = params.g0 / params.stroke;
    if knots.is_none() && !(params.r.is_finite() && params.r <= r_max) {
        return Err(invalid(
            "r",
            params.r,
            format!(
                "a finite number <= g0/stroke = {r_max} 1/m (gear ratio >= 0 over [0, stroke])"
            ),
        ));
    }
    if points < 2 {
        return Err(invalid("points", points as f64, "at least 2".to_string()));
    }
    let x_max = params.stroke;
    let last = (points - 1) as f64;
    Ok((0..points)
        .map(|i| {
            let x_in = if i + 1 == points { x_max } else { x_max * (i as f64 / last) };
            let f_in = input_force(params.spring_k, x_max, x_in);
            let (gr, x_out) = match &knots {
                Some(k) => k.at_input(x_in),
                None => (
                    cvt_ratio(params.g0, params.r, x_in),
                    cvt_output_displacement(params.g0, params.r, x_in),
                ),
            };
            KinematicPoint { x_in, f_in, gr, ma: 1.0 / gr, x_out, f_out: f_in / gr }
        })
        .collect())
}
