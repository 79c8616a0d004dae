//! Piecewise-linear gear-ratio profiles (`profile = "knots"`): K = 2 is the paper's linear CVT,
//! an independent implementation (x_in found by bisection on x_out(x_in) = ∫ Gr, the gear ratio
//! read off its line) agrees with the engine's closed-form inverse, the adaptive integrator
//! converges across knots, and every invalid profile is refused naming the knot parameter.

use csea_dynamics::{
    GEAR_RATIOS, Integrator, Outcome, ParamError, ParamName, ParamValue, Params, Profile, Status,
    Transmission, integrate, simulate, simulate_batch,
};
use proptest::prelude::*;

/// The design `base` with a `knots` profile of gear ratios `gr`.
fn with_knots(base: Params, gr: &[f64]) -> Params {
    let mut p = base;
    p.profile = Profile::Knots;
    p.knots = gr.len() as f64;
    for (name, &g) in GEAR_RATIOS.iter().zip(gr) {
        p.set(*name, ParamValue::Number(g)).unwrap();
    }
    p
}

fn v_max(o: &Outcome) -> f64 {
    o.lift_off.expect("lifted off").v_max
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// K = 2 with gr_0 = G0 and gr_1 = G0 − R·stroke is eq. 2 everywhere along the stroke: the
    /// same steps and v_max to 1e-12 relative, for random G0, R (either sign, up to the limit)
    /// and motors; and the same verdict of validity.
    #[test]
    fn two_knots_are_the_linear_cvt(
        g0 in 0.5f64..4.0,
        r_frac in -1.0f64..0.98,
        m2 in 2e-3f64..0.1,
        km in 0.0f64..4.0,
    ) {
        let base = Params { m2, km, ..Params::default() };
        let limit = base.stroke.recip() * g0 * g0 / 2.0;
        let r = if r_frac < 0.0 { r_frac * 20.0 } else { r_frac * limit };
        let linear = Params { g0, r, ..base }.validate().unwrap();
        let knots = with_knots(base, &[g0, g0 - r * base.stroke]).validate().unwrap();
        let (a, b) = (simulate(&linear), simulate(&knots));
        prop_assert_eq!(a.status, b.status);
        prop_assert_eq!(a.steps, b.steps);
        if a.status == Status::LiftOff {
            let (x, y) = (v_max(&a), v_max(&b));
            prop_assert!((x - y).abs() <= 1e-12 * x.abs(), "{} vs {}", x, y);
        }
    }

    /// The validity rule of two knots is today's R < G0²/(2·stroke) (away from the boundary,
    /// where rounding decides).
    #[test]
    fn two_knots_are_valid_exactly_where_the_linear_cvt_is(g0 in 0.5f64..4.0, r_frac in 0.0f64..2.0) {
        prop_assume!((r_frac - 1.0).abs() > 1e-9);
        let base = Params::default();
        let r = r_frac * g0 * g0 / (2.0 * base.stroke);
        let linear = Params { g0, r, ..base }.validate().is_ok();
        let knots = with_knots(base, &[g0, g0 - r * base.stroke]).validate().is_ok();
        prop_assert_eq!(linear, knots);
    }
}

/// Output displacement of the profile at input `x_in`: Gr integrated segment by segment (the
/// trapezoid of each whole segment, then the part of the one holding x_in; the last segment
/// continued).
fn x_out_at(gr: &[f64], stroke: f64, x_in: f64) -> f64 {
    let h = stroke / (gr.len() - 1) as f64;
    let mut x_out = 0.0;
    for j in 0..gr.len() - 1 {
        let start = j as f64 * h;
        let last = j == gr.len() - 2;
        let end = if last { f64::INFINITY } else { start + h };
        let u = x_in.min(end) - start;
        let slope = (gr[j + 1] - gr[j]) / h;
        x_out += gr[j] * u + 0.5 * slope * u * u;
        if x_in <= end {
            break;
        }
    }
    x_out
}

/// Gear ratio at input `x_in`: the line through the two knots around it.
fn gr_at(gr: &[f64], stroke: f64, x_in: f64) -> f64 {
    let h = stroke / (gr.len() - 1) as f64;
    let j = ((x_in / h).floor() as usize).min(gr.len() - 2);
    gr[j] + (gr[j + 1] - gr[j]) / h * (x_in - j as f64 * h)
}

/// x_in with x_out_at(x_in) = x_out, by bisection to the last bit.
fn x_in_at(gr: &[f64], stroke: f64, x_out: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 2.0 * stroke);
    while x_out_at(gr, stroke, hi) < x_out {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if x_out_at(gr, stroke, mid) < x_out { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// docs/model.md's stroke (semi-implicit Euler, velocity first; contact, hard stop, ground, maxima,
/// lift-off), written out again with the independent gearbox above: (status, steps, v_max).
fn independent(p: &Params, gr: &[f64]) -> (Status, u64, f64) {
    let (dt, x_max, g) = (p.dt, p.stroke, p.gravity);
    let n = (p.horizon / dt).round() as u64;
    let (mut x_u, mut v_u, mut x_b, mut v_b, mut v_max) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        let x_in = x_in_at(gr, x_max, x_b);
        let f_in = p.spring_k * (x_u - x_in);
        let f_out = f_in / gr_at(gr, x_max, x_in);
        let a_u = (p.stall_force - p.km * v_u - f_in - p.m2 * g) / p.m2;
        let mut a_b = f_out / p.body_mass - g;
        if x_b <= 0.0 && v_b <= 0.0 && a_b < 0.0 {
            a_b = 0.0;
            v_b = 0.0;
        }
        v_u += a_u * dt;
        x_u += v_u * dt;
        v_b += a_b * dt;
        x_b += v_b * dt;
        if x_u >= x_max {
            x_u = x_max;
            v_u = v_u.min(0.0);
        }
        x_b = x_b.max(0.0);
        v_max = v_max.max(v_b);
        if x_b >= x_max {
            return (Status::LiftOff, i + 1, v_max);
        }
    }
    (Status::NoLiftOff, n, f64::NAN)
}

/// 4- and 6-knot profiles over a grid of motors: the engine (scalar and batched, as a sweep runs
/// it) and the independent implementation give the same status and steps, and v_max to 1e-9.
#[test]
fn an_independent_implementation_agrees_on_four_and_six_knots() {
    let profiles: [&[f64]; 2] = [&[2.0, 1.4, 1.0, 0.7], &[1.5, 1.8, 1.2, 0.9, 0.8, 0.6]];
    let mut lifted = 0;
    for gr in profiles {
        let mut designs = Vec::new();
        for m2 in [0.002, 0.01, 0.03, 0.08] {
            for km in [0.0, 0.7, 2.0, 4.0] {
                designs.push(with_knots(Params { m2, km, ..Params::default() }, gr));
            }
        }
        let valid: Vec<_> = designs.iter().map(|p| p.validate().unwrap()).collect();
        let batched = simulate_batch(&valid);
        for (p, (d, b)) in designs.iter().zip(valid.iter().zip(&batched)) {
            let o = simulate(d);
            assert_eq!(&o, b, "batched = scalar");
            let (status, steps, v) = independent(p, gr);
            assert_eq!((o.status, o.steps), (status, steps), "{gr:?} m2 {} km {}", p.m2, p.km);
            if status == Status::LiftOff {
                lifted += 1;
                let rel = (v_max(&o) - v).abs() / v;
                assert!(
                    rel <= 1e-9,
                    "{gr:?} m2 {} km {}: {} vs {v} ({rel:e})",
                    p.m2,
                    p.km,
                    v_max(&o)
                );
            }
        }
    }
    assert!(lifted >= 24, "most of the grid lifts off ({lifted} of 32)");
}

/// The adaptive integrator steps to every knot (an event: Gr's slope jumps there), so it
/// converges as its tolerance tightens and agrees with fine-step Euler.
#[test]
fn the_adaptive_integrator_converges_across_knots() {
    let p = with_knots(Params { km: 1.0, ..Params::default() }, &[2.2, 1.6, 0.9, 1.1, 0.5]);
    let at = |rtol: f64| {
        let d = Params { integrator: Integrator::Adaptive, rtol, ..p }.validate().unwrap();
        v_max(&integrate(&d).outcome)
    };
    let (loose, tight) = (at(1e-8), at(1e-11));
    assert!((loose - tight).abs() < 1e-7, "{loose} vs {tight}");
    let fine = v_max(&simulate(&Params { dt: 1e-6, ..p }.validate().unwrap()));
    assert!((fine - tight).abs() < 1e-4, "Euler at dt = 1e-6: {fine} vs adaptive {tight}");
}

fn refused(p: Params) -> (String, String) {
    match p.validate() {
        Err(e @ ParamError::Invalid { .. }) => (e.parameter().unwrap().to_string(), e.to_string()),
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn invalid_profiles_are_refused_naming_the_parameter() {
    let base = Params::default();
    // The gear ratio reaches zero on the segment after knot 1, well before the stroke's end.
    let (name, msg) = refused(with_knots(base, &[2.0, 0.4, -0.5, 1.0]));
    assert_eq!(name, "gr_2", "{msg}");
    assert!(msg.contains("Gr reaches 0 at x_in = 0.0")); // 0.0667 + 0.4/1.35·0.0667 ≈ 0.086 m
    // A falling last segment continued past its knot: the last knot is named.
    let (name, _) = refused(with_knots(base, &[2.0, -0.5]));
    assert_eq!(name, "gr_1");
    let (name, _) = refused(with_knots(base, &[-1.0, 2.0, 2.0]));
    assert_eq!(name, "gr_0");
    // Structure: a knot past K, knots or gr_j without the profile, g0 or r with it, K out of range.
    let mut p = with_knots(base, &[2.0, 1.5, 1.0]);
    p.gr_3 = 0.8;
    let (name, msg) = refused(p);
    assert_eq!(name, "gr_3");
    assert!(msg.contains("knots = 3 uses gr_0 … gr_2"), "{msg}");
    let (name, _) = refused(Params { knots: 3.0, ..base });
    assert_eq!(name, "knots");
    let (name, _) = refused(Params { gr_0: 1.0, ..base });
    assert_eq!(name, "gr_0");
    let (name, msg) = refused(Params { g0: 3.0, ..with_knots(base, &[2.0, 1.0]) });
    assert_eq!(name, "g0");
    assert!(msg.contains("profile = linear"), "{msg}");
    for k in [1.0, 9.0, 2.5] {
        let (name, _) = refused(Params { knots: k, ..with_knots(base, &[2.0, 1.0]) });
        assert_eq!(name, "knots");
    }
    // gr_j below K unset.
    let (name, _) = refused(Params { gr_1: f64::NAN, ..with_knots(base, &[2.0, 1.0]) });
    assert_eq!(name, "gr_1");
    // The SEA keeps the structure rules but has no gear ratio to keep positive.
    assert!(
        with_knots(Params { transmission: Transmission::Sea, ..base }, &[2.0, 0.001])
            .validate()
            .is_ok()
    );
    assert!(ParamName::parse("gr_7").is_ok() && ParamName::parse("gr_8").is_err());
}
