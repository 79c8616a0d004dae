//! The Sobol' indices of the Ishigami function, f = sin x1 + a sin² x2 + b x3⁴ sin x1 on
//! [−π, π]³, against their closed forms (Ishigami & Homma 1990; Sobol' & Levitan 1999):
//! V = a²/8 + bπ⁴/5 + b²π⁸/18 + 1/2, V1 = (1 + bπ⁴/5)²/2, V2 = a²/8, V3 = 0,
//! V13 = b²π⁸(1/18 − 1/50), every other interaction 0.

use csea_sample::{Bootstrap, Method, Plan, sobol_indices};
use std::f64::consts::PI;

const A: f64 = 7.0;
const B: f64 = 0.1;

fn ishigami(x: &[f64]) -> f64 {
    let x: Vec<f64> = x.iter().map(|u| -PI + 2.0 * PI * u).collect();
    x[0].sin() + A * x[1].sin().powi(2) + B * x[2].powi(4) * x[0].sin()
}

#[test]
fn ishigami_indices_match_their_closed_forms() {
    let v1 = 0.5 * (1.0 + B * PI.powi(4) / 5.0).powi(2);
    let v2 = A * A / 8.0;
    let v13 = B * B * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
    let v = v1 + v2 + v13;
    let (s1, st) = ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v]);
    let s13 = v13 / v;

    let plan = Plan {
        method: Method::Saltelli,
        dims: 3,
        points: 1 << 14,
        seed: 0,
        scramble: false,
        second_order: true,
    };
    let sample = plan.draw().unwrap();
    let y: Vec<f64> = (0..sample.rows()).map(|i| ishigami(sample.row(i))).collect();
    let layout = csea_sample::Layout { params: 3, base: plan.points, second_order: true };
    let got = sobol_indices(&y, layout, Bootstrap::default()).unwrap();
    for j in 0..3 {
        // Within 0.01 at N = 2^14 (Saltelli et al. 2010 report errors of this size), and the
        // closed form inside twice the bootstrap interval.
        assert!((got.s1[j] - s1[j]).abs() < 0.01, "S1[{j}] = {} vs {}", got.s1[j], s1[j]);
        assert!((got.st[j] - st[j]).abs() < 0.01, "ST[{j}] = {} vs {}", got.st[j], st[j]);
        assert!((got.s1[j] - s1[j]).abs() < 2.0 * got.s1_conf[j] + 1e-3);
        assert!(got.s1_conf[j] > 0.0 && got.st_conf[j] > 0.0);
    }
    let s2 = got.s2.unwrap();
    assert!((s2[0][2] - s13).abs() < 0.02, "S13 = {} vs {s13}", s2[0][2]);
    assert!(s2[0][1].abs() < 0.02 && s2[1][2].abs() < 0.02, "{s2:?}");
    assert!(s2[1][0].is_nan());
}

#[test]
fn a_constant_output_has_zero_indices_and_bad_outputs_are_refused() {
    let layout = csea_sample::Layout { params: 2, base: 8, second_order: false };
    let got = sobol_indices(&[3.0; 32], layout, Bootstrap::default()).unwrap();
    assert_eq!(got.s1, vec![0.0, 0.0]);
    assert_eq!(got.st_conf, vec![0.0, 0.0]);
    assert!(sobol_indices(&[3.0; 31], layout, Bootstrap::default()).is_err());
    let mut y = vec![1.0; 32];
    y[5] = f64::NAN;
    let e = sobol_indices(&y, layout, Bootstrap::default()).unwrap_err();
    assert_eq!(e.to_string(), "output 5 is NaN: every output must be a finite number");
}
