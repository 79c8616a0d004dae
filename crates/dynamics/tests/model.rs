//! Properties of the model that hold in closed form, and the rejection of every invalid input.

use csea_dynamics::{
    Outcome, ParamError, ParamName, ParamValue, Params, Status, Transmission, simulate,
    simulate_traced,
};
use proptest::prelude::*;

fn outcome(p: Params) -> Outcome {
    simulate(&p.validate().unwrap())
}

/// docs/model.md: "R = 0 (a constant ratio G0)". With G0 = 1 that is no gearbox at all: the SEA.
#[test]
fn cvt_with_zero_slope_and_unit_ratio_is_the_sea() {
    for km in [0.0, 2.0, 4.5] {
        for m2 in [0.001, 0.01, 0.1] {
            let base = Params { km, m2, g0: 1.0, r: 0.0, ..Params::default() };
            let cvt = outcome(Params { transmission: Transmission::Cvt, ..base });
            let sea = outcome(Params { transmission: Transmission::Sea, ..base });
            assert_eq!(cvt.status, sea.status);
            assert_eq!(cvt.steps, sea.steps);
            let (c, s) = (cvt.lift_off.unwrap(), sea.lift_off.unwrap());
            for (a, b) in [
                (c.v_max, s.v_max),
                (c.t_liftoff, s.t_liftoff),
                (c.height, s.height),
                (c.peak_output_force, s.peak_output_force),
                (c.peak_actuator_velocity, s.peak_actuator_velocity),
            ] {
                assert!((a - b).abs() <= 1e-12, "km {km} m2 {m2}: {a} vs {b}");
            }
        }
    }
}

/// A constant ratio G0 = 2 (R = 0): x_in = x_out/G0 and F_out = F_in/2.
#[test]
fn zero_slope_is_a_constant_ratio_in_the_trace() {
    let (_, trace) =
        simulate_traced(&Params { g0: 2.0, r: 0.0, ..Params::default() }.validate().unwrap());
    for s in &trace {
        assert_eq!(s.gr, 2.0);
        assert!((s.x_in - s.x_out / 2.0).abs() < 1e-15);
        assert!((s.f_out - s.f_in / 2.0).abs() < 1e-12);
    }
}

/// Negative R: the gear ratio rises along the stroke, Gr = G0 − R·x_in > G0.
#[test]
fn negative_slope_raises_the_ratio_along_the_stroke() {
    let p = Params { r: -5.0, ..Params::default() };
    let (out, trace) = simulate_traced(&p.validate().unwrap());
    assert_eq!(out.status, Status::LiftOff);
    let grs: Vec<f64> = trace.iter().map(|s| s.gr).collect();
    assert!(grs.windows(2).all(|w| w[1] >= w[0]), "Gr never falls");
    assert!(*grs.last().unwrap() > 2.0);
    assert!(out.lift_off.unwrap().v_max > 0.0);
}

#[test]
fn trace_agrees_with_the_untraced_stroke() {
    for t in [Transmission::Cvt, Transmission::Sea] {
        let d = Params { transmission: t, km: 2.0, ..Params::default() }.validate().unwrap();
        let (traced, trace) = simulate_traced(&d);
        assert_eq!(traced, simulate(&d));
        // One sample per state: the initial state, then one per step.
        assert_eq!(trace.len() as u64, traced.steps + 1);
        let lo = traced.lift_off.unwrap();
        let last = trace.last().unwrap();
        assert!(last.x_out >= 0.2 && (last.time - lo.t_liftoff).abs() < 1e-15);
        let v_max = trace.iter().map(|s| s.v_body).fold(0.0, f64::max);
        assert_eq!(v_max, lo.v_max);
        let contact = &trace[..trace.len() - 1];
        assert_eq!(contact.iter().map(|s| s.f_out).fold(0.0, f64::max), lo.peak_output_force);
    }
}

/// docs/model.md: "The paper reports that strokes fail for km > 5; a 0.2 s horizon reproduces that
/// boundary." Beyond it the outcome is no lift-off, with no numbers. (Measured here: with m2 = 10 g
/// the C-SEA lifts off within 0.2 s up to km = 5.70 N·s/m.)
#[test]
fn a_stroke_that_does_not_finish_has_no_numbers() {
    let p = Params { km: 6.0, m2: 0.01, horizon: 0.2, ..Params::default() };
    let out = outcome(p);
    assert_eq!(out.status, Status::NoLiftOff);
    assert_eq!(out.lift_off, None);
    assert_eq!(out.steps, 2000);
    // And inside the boundary the same design lifts off.
    assert_eq!(outcome(Params { km: 5.0, ..p }).status, Status::LiftOff);
}

/// A lift-off on step N = round(horizon/dt) counts.
#[test]
fn lift_off_on_the_last_step_counts() {
    let steps = outcome(Params::default()).steps; // 1174 (docs/model.md: t_liftoff 0.1174 s)
    let exact = Params { horizon: steps as f64 * 1e-4, ..Params::default() };
    assert_eq!(outcome(exact).status, Status::LiftOff);
    let short = Params { horizon: (steps - 1) as f64 * 1e-4, ..Params::default() };
    assert_eq!(outcome(short).status, Status::NoLiftOff);
}

fn rejected(p: Params, name: &str) -> String {
    match p.validate() {
        Err(e @ ParamError::Invalid { .. }) => {
            assert_eq!(e.parameter(), Some(name), "{e}");
            e.to_string()
        }
        other => panic!("{name}: expected an invalid-parameter error, got {other:?}"),
    }
}

#[test]
fn every_invalid_input_is_named() {
    let d = Params::default();
    for name in ParamName::ALL.into_iter().filter(|n| n.is_numeric()) {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            if bad.is_nan() && matches!(d.get(name), ParamValue::Number(x) if x.is_nan()) {
                continue; // NaN is what an unset knot parameter holds (profile rules: profiles.rs)
            }
            if name == ParamName::ForceLimit && bad == f64::INFINITY {
                continue; // no limit: the default (docs/model.md, "A real actuator")
            }
            let mut p = d;
            p.set(name, ParamValue::Number(bad)).unwrap();
            let msg = rejected(p, name.as_str());
            assert!(msg.contains("finite"), "{msg}");
        }
    }
    for (name, zero_ok) in [
        ("m2", false),
        ("body_mass", false),
        ("spring_k", false),
        ("stroke", false),
        ("stall_force", false),
        ("dt", false),
        ("horizon", false),
        ("gravity", false),
        ("force_limit", false),
        ("cvt_efficiency", false),
        ("km", true),
    ] {
        let n = ParamName::parse(name).unwrap();
        let mut p = d;
        p.set(n, ParamValue::Number(-1.0)).unwrap();
        let msg = rejected(p, name);
        assert!(msg.contains("-1"), "the message names the value: {msg}");
        p.set(n, ParamValue::Number(0.0)).unwrap();
        assert_eq!(p.validate().is_ok(), zero_ok, "{name} = 0");
    }
    let msg = rejected(Params { dt: 2.0, horizon: 1.0, ..d }, "dt");
    assert!(msg.contains("horizon"), "{msg}");
    rejected(Params { g0: 0.0, ..d }, "g0");
    // R ≥ G0²/(2·stroke) = 10: the gear ratio would reach zero inside the stroke.
    for r in [10.0, 10.5, 1e9] {
        let msg = rejected(Params { r, ..d }, "r");
        assert!(msg.contains("10"), "the message says the limit: {msg}");
    }
    assert!(Params { r: 9.999, ..d }.validate().is_ok());
    // η is a share of the power: at most 1.
    let msg = rejected(Params { cvt_efficiency: 1.01, ..d }, "cvt_efficiency");
    assert!(msg.contains("1.01") && msg.contains("≤ 1"), "{msg}");
    assert!(Params { cvt_efficiency: 1.0, force_limit: 0.5, ..d }.validate().is_ok());
    // The SEA has no gear ratio to keep positive.
    assert!(Params { r: 12.0, transmission: Transmission::Sea, ..d }.validate().is_ok());
}

#[test]
fn assignments_parse_and_reject_clearly() {
    let mut p = Params::default();
    p.set_assignment("m2=0.05").unwrap();
    p.set_assignment("transmission=sea").unwrap();
    assert_eq!((p.m2, p.transmission), (0.05, Transmission::Sea));
    let e = p.set_assignment("mass=1").unwrap_err();
    assert!(e.to_string().contains("unknown parameter `mass`") && e.to_string().contains("m2"));
    let e = p.set_assignment("m2=heavy").unwrap_err();
    assert!(e.to_string().contains("heavy"), "{e}");
    let e = p.set_assignment("transmission=gearbox").unwrap_err();
    assert!(e.to_string().contains("`cvt` or `sea`"), "{e}");
    assert!(p.set_assignment("m2").is_err());
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(0.0),
        Just(-1.0),
        Just(1e300),
        -1e3f64..1e3,
        1e-6f64..1.0,
    ]
}

proptest! {
    /// No input panics: validation either rejects it, or the stroke runs to an outcome.
    #[test]
    fn no_input_panics(
        vals in proptest::collection::vec(any_f64(), 11),
        sea in any::<bool>(),
    ) {
        let mut p = Params::default();
        let numeric: Vec<_> = ParamName::ALL.into_iter().filter(|n| n.is_numeric()).collect();
        for (name, v) in numeric.iter().zip(&vals) {
            p.set(*name, ParamValue::Number(*v)).unwrap();
        }
        p.transmission = if sea { Transmission::Sea } else { Transmission::Cvt };
        // Keep the stroke short enough to run here; everything else is arbitrary.
        let short = Params { horizon: p.horizon.min(0.05), dt: p.dt.max(1e-5), ..p };
        if let Ok(d) = short.validate() {
            let out = simulate(&d);
            prop_assert_eq!(out.lift_off.is_some(), out.status == Status::LiftOff);
        }
    }
}
