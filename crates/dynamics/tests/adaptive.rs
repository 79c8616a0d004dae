//! The adaptive integrator against docs/model.md's converged values, and Euler's first-order
//! convergence to it.

use csea_dynamics::paper::{simulation1, simulation2};
use csea_dynamics::{
    Integrator, LiftOff, Params, Profile, Status, Tolerances, Transmission, simulate,
    simulate_adaptive, simulate_adaptive_lift_off,
};

fn adaptive(p: Params, tol: Tolerances) -> LiftOff {
    let out = simulate_adaptive(&p.validate().unwrap(), tol);
    assert_eq!(out.outcome.status, Status::LiftOff);
    assert!(out.rhs_evals > 0);
    out.outcome.lift_off.unwrap()
}

fn euler(p: Params, dt: f64) -> LiftOff {
    simulate(&Params { dt, ..p }.validate().unwrap()).lift_off.unwrap()
}

fn cases() -> [(&'static str, Params); 4] {
    [
        ("Sim. 1 C-SEA", simulation1(Transmission::Cvt)),
        ("Sim. 1 SEA", simulation1(Transmission::Sea)),
        ("Sim. 2 C-SEA", simulation2(Transmission::Cvt)),
        ("Sim. 2 SEA", simulation2(Transmission::Sea)),
    ]
}

/// docs/model.md, "Reference values", column "converged (dt → 0)": 3.9384, 3.9672, 3.8123, 3.5692
/// (given to 4 decimals; the SEA's 3.96725 is printed there as 3.9672, hence 1e-4).
#[test]
fn adaptive_matches_model_md_converged_values() {
    let expected = [3.9384, 3.9672, 3.8123, 3.5692];
    for ((name, p), v) in cases().into_iter().zip(expected) {
        let got = adaptive(p, Tolerances::default()).v_max;
        assert!((got - v).abs() < 1e-4, "{name}: {got} vs {v}");
    }
}

/// The stroke for the lift-off alone (no maxima located) lifts off where the full stroke does, to
/// its tolerance, in fewer right-hand-side evaluations; its peaks are sampled values, not above
/// the located maxima (to the tolerance). On the paper's cases and on a 5-knot shape, at the polish's rtol 1e-8 and
/// at the default 1e-10.
#[test]
fn a_stroke_for_the_lift_off_alone_lifts_off_where_the_full_stroke_does() {
    let mut shape =
        Params { profile: Profile::Knots, knots: 5.0, ..simulation2(Transmission::Cvt) };
    for (name, g) in csea_dynamics::GEAR_RATIOS.iter().zip([2.3, 1.9, 1.2, 0.8, 0.3]) {
        shape.set(*name, csea_dynamics::ParamValue::Number(g)).unwrap();
    }
    let all: Vec<(&str, Params)> = cases().into_iter().chain([("5 knots", shape)]).collect();
    for (name, p) in all {
        for rtol in [1e-8, 1e-10] {
            let tol = Tolerances { rtol, ..Tolerances::default() };
            let d = p.validate().unwrap();
            let (full, lean) = (simulate_adaptive(&d, tol), simulate_adaptive_lift_off(&d, tol));
            let (a, b) = (full.outcome.lift_off.unwrap(), lean.outcome.lift_off.unwrap());
            assert!(
                (a.v_liftoff - b.v_liftoff).abs() < 100.0 * rtol,
                "{name} {rtol:e}: {a:?} {b:?}"
            );
            assert!((a.t_liftoff - b.t_liftoff).abs() < 100.0 * rtol * a.t_liftoff, "{name}");
            assert!((a.x_liftoff - b.x_liftoff).abs() < 1e-12, "{name}");
            // Sampled, not located: at most the located maxima (to the strokes' tolerance).
            let slack = |x: f64| x * (1.0 + 100.0 * rtol);
            assert!(b.v_max <= slack(a.v_max), "{name}: v_max {} vs {}", b.v_max, a.v_max);
            assert!(b.peak_output_force <= slack(a.peak_output_force), "{name}: peak force");
            assert!(
                lean.rhs_evals < full.rhs_evals,
                "{name}: {} vs {}",
                lean.rhs_evals,
                full.rhs_evals
            );
        }
    }
}

/// Tightening the tolerances by 100× moves v_max by less than 1e-9 m/s.
#[test]
fn adaptive_is_converged_in_its_tolerances() {
    for (name, p) in cases() {
        let a = adaptive(p, Tolerances::default()).v_max;
        let b = adaptive(p, Tolerances { rtol: 1e-12, atol: 1e-14 }).v_max;
        assert!((a - b).abs() < 1e-9, "{name}: {a} vs {b}");
    }
}

/// Euler's v_max converges to the adaptive one at first order: ×10 smaller dt, about ×10
/// smaller error, once in the asymptotic range. (Sim. 1 C-SEA has a plateau between 1e-5 and
/// 1e-6, 1.19e-5 and 1.17e-5 m/s, where two O(dt) parts of its error cancel at the coarser step;
/// from 1e-6 to 1e-7 it falls ×10.)
#[test]
fn euler_converges_to_the_adaptive_result_at_first_order() {
    for (name, p) in cases() {
        let exact = adaptive(p, Tolerances::default());
        let err = |dt: f64| (euler(p, dt).v_max - exact.v_max).abs();
        let (e5, e6, e7) = (err(1e-5), err(1e-6), err(1e-7));
        let ratio = e6 / e7;
        if e6 > 1e-8 {
            assert!((6.0..16.0).contains(&ratio), "{name}: {e6:e} / {e7:e} = {ratio}");
        } else {
            // Sim. 1 SEA: v_max is an interior maximum (a_b = 0) and Euler's error there is
            // below 1e-9 m/s already at dt = 1e-6: nothing left to resolve above the tolerances.
            assert!(e7 < 1e-9, "{name}: {e7:e}");
        }
        assert!(e6 <= e5 * 1.01, "{name}: the error does not grow ({e5:e}, {e6:e})");
        assert!(e7 < 2e-6, "{name}: {e7:e}");
        // The lift-off time, an event located in time, agrees with Euler's to within its step.
        let t7 = euler(p, 1e-7).t_liftoff;
        assert!((t7 - exact.t_liftoff).abs() < 3e-7, "{name}: {t7} vs {}", exact.t_liftoff);
    }
}

/// Over the Fig. 5 ranges the adaptive result agrees with Euler at dt = 1e-5 to Euler's O(dt)
/// error, never beats the energy bound, and stays cheap. Regression: at km = 0.375 N·s/m,
/// m2 = 3.1 g the C-SEA's actuator is released at the stop with a net force of about −5e-4 N;
/// an earlier event test took the boundary itself for a crossing (167,000 events, 4.7 million
/// evaluations), or missed the actuator's return (v_max 5.16 m/s, beyond the bound).
#[test]
fn adaptive_agrees_with_fine_euler_over_the_fig5_ranges() {
    let bound = Params::default().stroke
        * (Params::default().spring_k / Params::default().body_mass).sqrt();
    let mut designs: Vec<(f64, f64)> = Vec::new();
    for i in 0..12 {
        for j in 0..12 {
            let km = if i == 0 { 0.0 } else { 0.01 * 500f64.powf((i - 1) as f64 / 10.0) };
            designs.push((km, 0.001 * 100f64.powf(j as f64 / 11.0)));
        }
    }
    designs.push((0.37502, 0.0031));
    for (km, m2) in designs {
        for transmission in [Transmission::Cvt, Transmission::Sea] {
            let p = Params { km, m2, transmission, horizon: 0.2, ..Params::default() };
            let a = simulate_adaptive(&p.validate().unwrap(), Tolerances::default());
            let e = simulate(&Params { dt: 1e-5, ..p }.validate().unwrap());
            assert_eq!(a.outcome.status, e.status, "km {km} m2 {m2} {transmission}");
            assert!(
                a.rhs_evals < 50_000,
                "km {km} m2 {m2} {transmission}: {} evaluations",
                a.rhs_evals
            );
            if let (Some(a), Some(e)) = (a.outcome.lift_off, e.lift_off) {
                assert!(
                    a.v_max < bound,
                    "km {km} m2 {m2} {transmission}: {} beyond {bound}",
                    a.v_max
                );
                assert!(
                    (a.v_max - e.v_max).abs() < 3e-4,
                    "km {km} m2 {m2} {transmission}: {} vs {}",
                    a.v_max,
                    e.v_max
                );
            }
        }
    }
}

/// The outcomes of strokes as the integrator gave them before it carried the first stage and
/// the event functions from one step to the next (`csea stroke --json` of the engine without
/// that reuse, whose only stroke end was full extension: `contact = "bilateral"`): equal bit
/// for bit, at fewer right-hand-side evaluations (1764, 1477, 3745 and 1302 without it).
#[test]
fn carrying_a_steps_last_stage_changes_no_bit_of_a_stroke() {
    let base = Params {
        km: 2.0,
        integrator: Integrator::Adaptive,
        contact: csea_dynamics::Contact::Bilateral,
        ..Params::default()
    };
    let mut shape = Params { profile: Profile::Knots, knots: 5.0, horizon: 0.2, ..base };
    for (name, g) in csea_dynamics::GEAR_RATIOS.iter().zip([2.975841, 0.05, 0.05, 0.05, 0.261358]) {
        shape.set(*name, csea_dynamics::ParamValue::Number(g)).unwrap();
    }
    let cases: [(Params, [f64; 3], u64, u64); 4] = [
        (base, [3.812268133887644, 0.14370000266961147, 4.891758695415838], 209, 1516),
        (
            Params { transmission: Transmission::Sea, ..base },
            [3.5692334044008716, 0.11459053593824216, 6.213596846217761],
            174,
            1273,
        ),
        (shape, [4.172818666176996, 0.17428905064954106, 147.14999999999566], 354, 3218),
        (
            Params { m2: 0.003, km: 0.5, g0: 3.1, r: -4.0, ..base },
            [2.5200838141123283, 0.1568290176120787, 3.1570359427837693],
            152,
            1121,
        ),
    ];
    for (p, [v, t, f], steps, evals) in cases {
        let out = simulate_adaptive(&p.validate().unwrap(), Tolerances::default());
        let l = out.outcome.lift_off.expect("lifts off");
        assert_eq!(
            [l.v_max.to_bits(), l.t_liftoff.to_bits(), l.peak_output_force.to_bits()],
            [v.to_bits(), t.to_bits(), f.to_bits()],
            "{p:?}"
        );
        assert_eq!((out.outcome.steps, out.rhs_evals), (steps, evals));
    }
}
