//! The maps' Euler checks in lanes are the scalar strokes' numbers, bit for bit, and None where
//! there is no optimum.

use csea_dynamics::{Params, Transmission};
use csea_study::optimum::{EULER_CHECK_DTS, euler_velocities, euler_velocities_batched};

#[test]
fn batched_euler_checks_equal_the_scalar_ones() {
    let base = Params { transmission: Transmission::Cvt, horizon: 1.0, ..Params::default() };
    let designs: Vec<Option<Params>> = (0..70)
        .map(|i| match i % 7 {
            3 => None,
            _ => Some(Params { km: 0.07 * i as f64, g0: 2.0 + 0.01 * i as f64, ..base }),
        })
        .collect();
    let batched = euler_velocities_batched(&designs, Some(2)).unwrap();
    for (d, b) in designs.iter().zip(&batched) {
        let scalar = d.map_or(vec![None; EULER_CHECK_DTS.len()], |p| euler_velocities(&p));
        assert_eq!(&scalar, b, "{d:?}");
    }
    assert!(batched.iter().flatten().filter(|v| v.is_some()).count() >= 100);
}
