//! Take-off as physics has it (`contact = "unilateral"`): the stroke ends where the ground force
//! reaches zero, or at full extension. Checked against the reference values of docs/model.md,
//! against an independent implementation of the Euler scheme written here from the model's
//! equations (no code of the crate), against the batched kernel, and against the adaptive
//! integrator.

mod common;
use common::Rng;

use csea_dynamics::{
    Contact, GEAR_RATIOS, Integrator, LiftOff, OUTCOMES, Outcome, ParamValue, Params, Profile,
    Status, Tolerances, Transmission, paper, simulate, simulate_adaptive, simulate_batch,
};

/// A stroke by the independent implementation: (status, steps, v_max, v_liftoff, x_liftoff,
/// t_liftoff, peak output force, peak actuator velocity).
#[derive(Debug, Clone, Copy)]
struct Reference {
    lifted: bool,
    steps: u64,
    v_max: f64,
    v_liftoff: f64,
    x_liftoff: f64,
    t_liftoff: f64,
    peak_force: f64,
    peak_vu: f64,
}

/// Input displacement and gear ratio at output `x` for a CVT whose ratio is piecewise linear
/// through `gr` at evenly spaced inputs over `stroke` (the last segment continued); the linear
/// CVT is the case of two knots. Each segment's x_out(x_in) is the integral of its ratio, a
/// quadratic in u = x_in − x_j solved here by the textbook root (−b + sqrt(b² − 4ac))/(2a) form
/// rearranged as u = 2·d / (g + sqrt(g² − 2·R·d)) for a falling or rising ratio alike.
fn gear(gr: &[f64], stroke: f64, x: f64) -> (f64, f64) {
    let h = stroke / (gr.len() - 1) as f64;
    let mut start_out = 0.0;
    let mut seg = 0;
    let mut starts = vec![0.0];
    for j in 0..gr.len() - 1 {
        start_out += 0.5 * (gr[j] + gr[j + 1]) * h;
        starts.push(start_out);
    }
    for (j, &s) in starts.iter().enumerate().take(gr.len() - 1) {
        if x >= s {
            seg = j;
        }
    }
    let g = gr[seg];
    let slope = -(gr[seg + 1] - gr[seg]) / h;
    let d = x - starts[seg];
    let root = (g * g - 2.0 * slope * d).sqrt();
    (seg as f64 * h + 2.0 * d / (g + root), root)
}

/// The Euler scheme of docs/model.md for `p`, step by step, with the take-off rule of `p.contact`.
fn reference(p: &Params) -> Reference {
    let knots: Vec<f64> = match (p.transmission, p.profile) {
        (Transmission::Sea, _) => vec![],
        (Transmission::Cvt, Profile::Linear) => vec![p.g0, p.g0 - p.r * p.stroke],
        (Transmission::Cvt, Profile::Knots) => p.gear_ratios()[..p.knots as usize].to_vec(),
    };
    let forces = |x_u: f64, x_b: f64| {
        let (x_in, gr) = if knots.is_empty() { (x_b, 1.0) } else { gear(&knots, p.stroke, x_b) };
        let f_in = p.spring_k * (x_u - x_in);
        (f_in, f_in / gr)
    };
    let n = (p.horizon / p.dt).round() as u64;
    let (mut x_u, mut v_u, mut x_b, mut v_b) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut v_max, mut peak_force, mut peak_vu) = (0.0f64, 0.0f64, 0.0f64);
    let done = |lifted, steps, x_b, v_b, v_max, peak_force, peak_vu| Reference {
        lifted,
        steps,
        v_max,
        v_liftoff: v_b,
        x_liftoff: x_b,
        t_liftoff: steps as f64 * p.dt,
        peak_force,
        peak_vu,
    };
    for i in 0..n {
        let (f_in, f_out) = forces(x_u, x_b);
        if p.contact == Contact::Unilateral && x_b > 0.0 && f_out <= 0.0 {
            return done(true, i, x_b, v_b, v_max, peak_force, peak_vu);
        }
        let a_u = (p.stall_force - p.km * v_u - f_in - p.m2 * p.gravity) * (1.0 / p.m2);
        let mut a_b = f_out * (1.0 / p.body_mass) - p.gravity;
        if x_b <= 0.0 && v_b <= 0.0 && a_b < 0.0 {
            a_b = 0.0;
            v_b = 0.0;
        }
        peak_force = peak_force.max(f_out);
        v_u += a_u * p.dt;
        x_u += v_u * p.dt;
        v_b += a_b * p.dt;
        x_b += v_b * p.dt;
        if x_u >= p.stroke {
            x_u = p.stroke;
            v_u = v_u.min(0.0);
        }
        x_b = x_b.max(0.0);
        v_max = v_max.max(v_b);
        peak_vu = peak_vu.max(v_u);
        if x_b >= p.stroke {
            return done(true, i + 1, x_b, v_b, v_max, peak_force, peak_vu);
        }
    }
    done(false, n, x_b, v_b, v_max, peak_force, peak_vu)
}

/// Random valid designs beyond the paper's (the ranges of docs/model.md's example: m2 1–100 g, km
/// 0–5, k 20–100 N/m, M 50–300 g, G0 1.2–3, any valid R; knots profiles of 2–8 knots), both
/// transmissions and both contact rules.
fn random_designs(n: usize, seed: u64) -> Vec<Params> {
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    while out.len() < n {
        let mut p = Params {
            m2: rng.range(1e-3, 0.1),
            km: rng.range(0.0, 5.0),
            spring_k: rng.range(20.0, 100.0),
            body_mass: rng.range(0.05, 0.3),
            transmission: if rng.next() < 0.3 { Transmission::Sea } else { Transmission::Cvt },
            contact: if rng.next() < 0.5 { Contact::Unilateral } else { Contact::Bilateral },
            horizon: 0.5,
            ..Params::default()
        };
        if rng.next() < 0.5 {
            p.g0 = rng.range(1.2, 3.0);
            let limit = p.r_limit();
            p.r = rng.range(-10.0, 0.999 * limit);
        } else if p.transmission == Transmission::Cvt {
            let k = 2 + (rng.next() * 7.0) as usize;
            p.profile = Profile::Knots;
            p.knots = k as f64;
            for name in GEAR_RATIOS.into_iter().take(k) {
                p.set(name, ParamValue::Number(rng.range(0.05, 4.0))).unwrap();
            }
        }
        if p.validate().is_ok() {
            out.push(p);
        }
    }
    out
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn lift(p: &Params) -> LiftOff {
    simulate(&p.validate().unwrap()).lift_off.expect("lifts off")
}

/// docs/model.md's reference values, under either contact rule.
#[test]
fn the_reference_take_off_velocities() {
    for contact in [Contact::Unilateral, Contact::Bilateral] {
        let at = |sim: fn(Transmission) -> Params, t| lift(&Params { contact, ..sim(t) });
        let cases = [
            (at(paper::simulation1, Transmission::Cvt), 3.9377, 3.9377),
            (at(paper::simulation1, Transmission::Sea), 3.9420, 3.9673),
            (at(paper::simulation2, Transmission::Cvt), 3.8126, 3.8126),
            (at(paper::simulation2, Transmission::Sea), 3.5409, 3.5688),
        ];
        for (l, v_liftoff, v_max) in cases {
            assert!((l.v_liftoff - v_liftoff).abs() < 5e-5, "{contact:?}: {l:?}");
            assert!((l.v_max - v_max).abs() < 5e-5, "{contact:?}: {l:?}");
            assert_eq!(l.height_liftoff, l.v_liftoff * l.v_liftoff / (2.0 * 9.81));
            assert!(l.x_liftoff >= 0.2 && l.x_liftoff < 0.2 + 0.001, "{l:?}");
        }
    }
}

/// The 5-knot shape of the reference specification, gr = (2.976, 0.05, 0.05, 0.05,
/// 0.261) with m2 = 10 g, km = 2: unilateral takes off at 0.125 s at x_b = 0.0884 m with
/// v_liftoff 4.1715, 4.1717 and 4.1713 m/s at dt = 1e-4, 1e-5 and 1e-6 s (the specification's
/// figures; these three-decimal knots give 4.1714, 4.1716 and 4.1714, within 2e-4); under the
/// bilateral rule the foot is held down and the stretched spring pulls the body back: with the
/// optimiser's unrounded knots (2.975841, …, 0.261358) it does not lift off within 1 s, with the
/// rounded ones it crawls to full extension at a fraction of the speed.
#[test]
fn a_shape_that_empties_its_spring_takes_off_early() {
    let shape = |g0: f64, g4: f64| {
        let mut p = Params { km: 2.0, profile: Profile::Knots, knots: 5.0, ..Params::default() };
        for (name, g) in GEAR_RATIOS.iter().zip([g0, 0.05, 0.05, 0.05, g4]) {
            p.set(*name, ParamValue::Number(g)).unwrap();
        }
        p
    };
    let p = shape(2.976, 0.261);
    let o = simulate(&p.validate().unwrap());
    let l = o.lift_off.expect("takes off");
    assert_eq!(o.status, Status::LiftOff);
    assert!((l.t_liftoff - 0.125).abs() < 1e-3, "{l:?}");
    assert!((l.x_liftoff - 0.0884).abs() < 1e-4, "{l:?}");
    for (dt, v) in [(1e-4, 4.1715), (1e-5, 4.1717), (1e-6, 4.1713)] {
        let at = lift(&Params { dt, ..p });
        assert!((at.v_liftoff - v).abs() < 2e-4, "dt {dt}: {at:?}");
    }
    let unrounded = Params { contact: Contact::Bilateral, ..shape(2.975841, 0.261358) };
    assert_eq!(simulate(&unrounded.validate().unwrap()).status, Status::NoLiftOff);
    let held = simulate(&Params { contact: Contact::Bilateral, ..p }.validate().unwrap());
    assert!(held.lift_off.is_none_or(|h| h.v_liftoff < 1.0 && h.t_liftoff > 0.5), "{held:?}");
    // The batched kernel takes off at the same state.
    let d = p.validate().unwrap();
    assert_eq!(simulate_batch(&[d, d])[1], o);
}

fn outcome_values(o: &Outcome) -> Vec<Option<f64>> {
    let l = o.lift_off.expect("lifted");
    OUTCOMES.iter().map(|c| (c.get)(&l)).collect()
}

/// Random designs, both transmissions, linear and knots profiles, both contact rules: the
/// engine's Euler stroke equals the independent implementation (every outcome to 1e-9 relative,
/// the same status and steps), and some of them take off by ground force.
#[test]
fn euler_equals_an_independent_implementation() {
    let designs = random_designs(400, 7);
    let mut early = [0usize; 2];
    for p in &designs {
        let o = simulate(&p.validate().unwrap());
        let r = reference(p);
        assert_eq!((o.status == Status::LiftOff, o.steps), (r.lifted, r.steps), "{p:?}");
        let Some(l) = o.lift_off else { continue };
        let pairs = [
            (l.v_max, r.v_max),
            (l.v_liftoff, r.v_liftoff),
            (l.x_liftoff, r.x_liftoff),
            (l.t_liftoff, r.t_liftoff),
            (l.peak_output_force, r.peak_force),
            (l.peak_actuator_velocity, r.peak_vu),
        ];
        for (a, b) in pairs {
            assert!(relative(a, b) < 1e-9 || (a - b).abs() < 1e-12, "{a} vs {b}: {p:?}");
        }
        if l.x_liftoff < p.stroke {
            early[usize::from(p.contact == Contact::Bilateral)] += 1;
        }
    }
    assert!(early[0] >= 10, "strokes that took off by ground force: {early:?}");
    assert_eq!(early[1], 0, "the bilateral rule ends strokes at full extension only");
}

/// The adaptive integrator's take-off velocity converges to Euler's as dt → 0: within 2e-5 m/s
/// of Euler at dt = 1e-6 s, both contact rules.
#[test]
fn adaptive_take_off_agrees_with_fine_euler() {
    let mut compared = 0;
    for p in random_designs(24, 11) {
        let euler = simulate(&Params { dt: 1e-6, ..p }.validate().unwrap());
        let d = Params { integrator: Integrator::Adaptive, ..p }.validate().unwrap();
        let adaptive = simulate_adaptive(&d, Tolerances::default()).outcome;
        let (Some(e), Some(a)) = (euler.lift_off, adaptive.lift_off) else { continue };
        assert!(
            (e.v_liftoff - a.v_liftoff).abs() < 2e-5,
            "euler {} adaptive {}: {p:?}",
            e.v_liftoff,
            a.v_liftoff
        );
        compared += 1;
    }
    assert!(compared >= 12, "{compared} designs lifted off both ways");
}

/// Every outcome is declared once; the struct's fields and the declaration agree.
#[test]
fn the_outcome_declaration_reads_every_field() {
    let o = simulate(&paper::simulation2(Transmission::Sea).validate().unwrap());
    let l = o.lift_off.unwrap();
    let v = outcome_values(&o);
    let expected = [
        Some(l.v_max),
        Some(l.t_liftoff),
        Some(l.height),
        Some(l.peak_output_force),
        Some(l.peak_actuator_velocity),
        Some(l.v_liftoff),
        Some(l.height_liftoff),
        Some(l.x_liftoff),
        Some(l.apex_height),
        Some(l.motor_work),
        l.joule_heat,
        l.electrical_energy,
        None, // cvt_loss: an SEA has no CVT
        Some(l.hard_stop_loss),
        Some(l.spring_energy_liftoff),
        l.jump_efficiency,
        Some(l.energy_residual),
    ];
    assert_eq!(v, expected);
    assert!(l.joule_heat.is_some() && l.jump_efficiency.is_some(), "km = 2: {l:?}");
    let names: Vec<&str> = OUTCOMES.iter().map(|c| c.name).collect();
    let fields = serde_json::to_value(l).unwrap();
    let fields: Vec<&str> = fields.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    assert_eq!(names, fields, "every field of LiftOff is declared, in order");
}
