//! A real actuator (docs/model.md, "A real actuator"): the driver's force limit, the CVT's
//! efficiency and the energy budget of every stroke, checked against the reference values of
//! docs/model.md and against an independent implementation of the Euler scheme written here from
//! the model's equations (no code of the crate), by Euler, the batched kernel and the adaptive
//! integrator.

mod common;
use common::Rng;

use csea_dynamics::{
    Contact, GEAR_RATIOS, Integrator, LiftOff, OUTCOMES, ParamValue, Params, Profile, Status,
    Tolerances, Transmission, paper, simulate, simulate_adaptive, simulate_batch,
};

/// A stroke by the independent implementation: every output of docs/model.md's tables, by name,
/// None where null, and the energy balance's residual ε.
#[derive(Debug, Clone, Default)]
struct Reference {
    lifted: bool,
    steps: u64,
    values: Vec<(&'static str, Option<f64>)>,
    residual: f64,
}

/// Input displacement and gear ratio at output `x` of a CVT whose ratio is piecewise linear
/// through `gr` at evenly spaced inputs over `stroke` (the last segment continued): on the
/// segment holding x, u = x_in − x_j solves d = g·u − ½·R·u², written cancellation-free.
fn gear(gr: &[f64], stroke: f64, x: f64) -> (f64, f64) {
    let h = stroke / (gr.len() - 1) as f64;
    let (mut seg, mut start, mut at) = (0, 0.0, 0.0);
    for j in 0..gr.len() - 1 {
        if x >= at {
            seg = j;
            start = at;
        }
        at += 0.5 * (gr[j] + gr[j + 1]) * h;
    }
    let g = gr[seg];
    let slope = (gr[seg] - gr[seg + 1]) / h;
    let d = x - start;
    let root = (g * g - 2.0 * slope * d).sqrt();
    (seg as f64 * h + 2.0 * d / (g + root), root)
}

/// The Euler scheme of docs/model.md for `p`, with the driver's clamp, the CVT's efficiency and
/// the budget's sums exactly as the model states them.
fn reference(p: &Params) -> Reference {
    let sea = p.transmission == Transmission::Sea;
    let knots: Vec<f64> = match (p.transmission, p.profile) {
        (Transmission::Sea, _) => vec![],
        (Transmission::Cvt, Profile::Linear) => vec![p.g0, p.g0 - p.r * p.stroke],
        (Transmission::Cvt, Profile::Knots) => p.gear_ratios()[..p.knots as usize].to_vec(),
    };
    let eta = if sea { 1.0 } else { p.cvt_efficiency };
    // (x_in, F_in, F_out, F_act) at a state.
    let forces = |x_u: f64, v_u: f64, x_b: f64| {
        let (x_in, gr) = if sea { (x_b, 1.0) } else { gear(&knots, p.stroke, x_b) };
        let f_in = p.spring_k * (x_u - x_in);
        let f_act = (p.stall_force - p.km * v_u).max(-p.force_limit).min(p.force_limit);
        (x_in, f_in, eta * f_in / gr, f_act)
    };
    let n = (p.horizon / p.dt).round() as u64;
    let (mut x_u, mut v_u, mut x_b, mut v_b) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut v_max, mut peak_force, mut peak_vu) = (0.0f64, 0.0f64, 0.0f64);
    let (mut work, mut joule, mut cvt, mut stop) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let g = p.gravity;
    for i in 0..=n {
        let (x_in, f_in, f_out, f_act) = forces(x_u, v_u, x_b);
        let taken_off = p.contact == Contact::Unilateral && x_b > 0.0 && f_out <= 0.0 && i < n;
        if taken_off || x_b >= p.stroke || i == n {
            let lifted = taken_off || x_b >= p.stroke;
            let spring = 0.5 * f_in * f_in / p.spring_k;
            let electrical = (p.km > 0.0).then_some(work + joule);
            let kinetic = 0.5 * p.body_mass * v_b * v_b;
            let values = vec![
                ("v_max", Some(v_max)),
                ("t_liftoff", Some(i as f64 * p.dt)),
                ("height", Some(v_max * v_max / (2.0 * g))),
                ("peak_output_force", Some(peak_force)),
                ("peak_actuator_velocity", Some(peak_vu)),
                ("v_liftoff", Some(v_b)),
                ("height_liftoff", Some(v_b * v_b / (2.0 * g))),
                ("x_liftoff", Some(x_b)),
                ("apex_height", Some(x_b + v_b * v_b / (2.0 * g))),
                ("motor_work", Some(work)),
                ("joule_heat", (p.km > 0.0).then_some(joule)),
                ("electrical_energy", electrical),
                ("cvt_loss", (!sea).then_some(cvt)),
                ("hard_stop_loss", Some(stop)),
                ("spring_energy_liftoff", Some(spring)),
                ("jump_efficiency", electrical.map(|e| kinetic / e)),
            ];
            let stored =
                spring + 0.5 * p.m2 * v_u * v_u + p.m2 * g * x_u + kinetic + p.body_mass * g * x_b;
            let residual = work - stored - cvt - stop;
            return Reference { lifted, steps: i, values, residual };
        }
        let a_u = (f_act - f_in - p.m2 * g) / p.m2;
        let mut a_b = f_out / p.body_mass - g;
        if x_b <= 0.0 && v_b <= 0.0 && a_b < 0.0 {
            a_b = 0.0;
            v_b = 0.0;
        }
        peak_force = peak_force.max(f_out);
        let x_u_before = x_u;
        v_u += a_u * p.dt;
        x_u += v_u * p.dt;
        v_b += a_b * p.dt;
        x_b += v_b * p.dt;
        if x_u >= p.stroke {
            if v_u > 0.0 {
                stop += 0.5 * p.m2 * v_u * v_u;
            }
            x_u = p.stroke;
            v_u = v_u.min(0.0);
        }
        x_b = x_b.max(0.0);
        v_max = v_max.max(v_b);
        peak_vu = peak_vu.max(v_u);
        work += f_act * (x_u - x_u_before);
        joule += f_act * f_act / p.km * p.dt;
        let (x_in_after, _, _, _) = forces(x_u, v_u, x_b);
        cvt += (1.0 - eta) * f_in * (x_in_after - x_in);
    }
    unreachable!("the loop returns at i = n")
}

/// Random valid designs: both transmissions and contact rules, linear and knots profiles, km
/// 0–5 (a fifth at 0), force limits from 0.3 to 1.5 F0 or none, η from 0.7 to 1.
fn random_designs(n: usize, seed: u64) -> Vec<Params> {
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    while out.len() < n {
        let mut p = Params {
            m2: 10f64.powf(rng.range(-3.0, -1.0)),
            km: if rng.next() < 0.2 { 0.0 } else { rng.range(0.0, 5.0) },
            spring_k: rng.range(20.0, 100.0),
            body_mass: rng.range(0.05, 0.3),
            transmission: if rng.next() < 0.3 { Transmission::Sea } else { Transmission::Cvt },
            contact: if rng.next() < 0.5 { Contact::Unilateral } else { Contact::Bilateral },
            horizon: 0.5,
            ..Params::default()
        };
        if rng.next() < 0.5 {
            p.force_limit = rng.range(0.3, 1.5) * p.stall_force;
        }
        if p.transmission == Transmission::Cvt {
            p.cvt_efficiency = if rng.next() < 0.2 { 1.0 } else { rng.range(0.7, 1.0) };
        }
        if rng.next() < 0.5 {
            p.g0 = rng.range(1.2, 3.0);
            p.r = rng.range(-10.0, 0.999 * p.r_limit());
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

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs() || (a - b).abs() < 1e-12
}

fn value(l: &LiftOff, name: &str) -> Option<f64> {
    let c = OUTCOMES.iter().find(|c| c.name == name).unwrap_or_else(|| panic!("{name}"));
    (c.get)(l)
}

fn lift(p: Params) -> LiftOff {
    simulate(&p.validate().unwrap()).lift_off.expect("lifts off")
}

/// docs/model.md's reference values to their printed digits (Euler at 1e-4 s, unilateral).
#[test]
fn the_reference_energy_budgets() {
    let round = |x: f64, digits: i32| (x * 10f64.powi(digits)).round() / 10f64.powi(digits);
    // (design, W, joule, electrical, cvt_loss, hard_stop_loss, spring left, efficiency)
    type Row = (Params, f64, Option<f64>, Option<f64>, Option<f64>, f64, f64, Option<f64>);
    let rows: [Row; 4] = [
        (
            paper::simulation1(Transmission::Cvt),
            1.962,
            None,
            None,
            Some(0.0),
            0.966855,
            0.007585,
            None,
        ),
        (paper::simulation1(Transmission::Sea), 1.962, None, None, None, 0.977323, 0.000003, None),
        (
            paper::simulation2(Transmission::Cvt),
            0.955153,
            Some(3.998494),
            Some(4.953647),
            Some(0.0),
            0.008940,
            0.006969,
            Some(0.146721),
        ),
        (
            paper::simulation2(Transmission::Sea),
            0.861805,
            Some(2.693139),
            Some(3.554944),
            None,
            0.027136,
            0.000002,
            Some(0.176342),
        ),
    ];
    for (p, w, joule, electrical, cvt, stop, spring, efficiency) in rows {
        let l = lift(p);
        let r6 = |x: Option<f64>| x.map(|x| round(x, 6));
        assert_eq!(round(l.motor_work, 6), w, "{p:?}");
        assert_eq!(r6(l.joule_heat), joule, "{p:?}");
        assert_eq!(r6(l.electrical_energy), electrical, "{p:?}");
        assert_eq!(r6(l.cvt_loss), cvt, "{p:?}");
        assert_eq!(round(l.hard_stop_loss, 6), stop, "{p:?}");
        assert_eq!(round(l.spring_energy_liftoff, 6), spring, "{p:?}");
        assert_eq!(r6(l.jump_efficiency), efficiency, "{p:?}");
        assert_eq!(l.apex_height, l.x_liftoff + l.height_liftoff);
    }
    // Sim. 2 C-SEA at η = 0.9.
    let l = lift(Params { cvt_efficiency: 0.9, ..paper::simulation2(Transmission::Cvt) });
    assert_eq!(round(l.v_liftoff, 6), 3.578729);
    assert_eq!(round(l.t_liftoff, 4), 0.1520);
    assert_eq!(l.cvt_loss.map(|x| round(x, 6)), Some(0.093209));
    assert_eq!(l.electrical_energy.map(|x| round(x, 6)), Some(5.353465));
    // Sim. 2 with a 6 N driver limit: the SEA now takes off faster.
    for (t, v, e) in
        [(Transmission::Cvt, 3.363412, 3.087787), (Transmission::Sea, 3.516730, 2.474097)]
    {
        let l = lift(Params { force_limit: 6.0, ..paper::simulation2(t) });
        assert_eq!(round(l.v_liftoff, 6), v, "{t:?}");
        assert_eq!(l.electrical_energy.map(|x| round(x, 6)), Some(e), "{t:?}");
    }
    // Euler's residual of the balance, Sim. 1 C-SEA: −0.0037 J (docs/model.md).
    let r = reference(&paper::simulation1(Transmission::Cvt));
    assert_eq!(round(r.residual, 4), -0.0037);
}

/// Random designs with finite and infinite force limits and η from 0.7 to 1: the engine's Euler
/// stroke, and the batched kernel's, equal the independent implementation (every output to 1e-9
/// relative, 1e-12 absolute near 0; the same status, steps and nulls).
#[test]
fn euler_and_the_kernel_equal_an_independent_implementation() {
    let designs = random_designs(400, 23);
    let validated: Vec<_> = designs.iter().map(|p| p.validate().unwrap()).collect();
    let batched = simulate_batch(&validated);
    let (mut limited, mut lossy, mut lifted) = (0, 0, 0);
    for (i, p) in designs.iter().enumerate() {
        let o = simulate(&validated[i]);
        assert_eq!(batched[i], o, "the batched kernel differs: {p:?}");
        let r = reference(p);
        assert_eq!((o.status == Status::LiftOff, o.steps), (r.lifted, r.steps), "{p:?}");
        let Some(l) = o.lift_off else { continue };
        lifted += 1;
        for (name, expected) in &r.values {
            let got = value(&l, name);
            match (got, expected) {
                (Some(a), Some(b)) => assert!(close(a, *b), "{name}: {a} vs {b}: {p:?}"),
                (a, b) => assert_eq!(a, *b, "{name}: {p:?}"),
            }
        }
        limited += usize::from(p.force_limit.is_finite());
        lossy += usize::from(p.transmission == Transmission::Cvt && p.cvt_efficiency < 1.0);
    }
    assert!(lifted >= 200 && limited >= 80 && lossy >= 80, "{lifted} {limited} {lossy}");
}

/// The adaptive integrator closes the energy balance to 1e-9 of the motor's work, and agrees with
/// Euler as dt → 0: the take-off velocity with Euler at dt = 1e-6 s to 2e-5 m/s, and every term of
/// the budget with Euler's first-order limit (Richardson: E(1e-6) + (E(1e-6) − E(1e-5))/9) to 2e-5
/// of the stroke's energy (its electrical energy, or the motor's work where km = 0; at least 1 J).
/// Euler's stroke ends on a multiple of dt, up to a step past the located lift-off, which no
/// extrapolation removes: on these designs that leaves up to 1.2e-5 of the energy.
/// Euler's budget itself is first order: its hard-stop loss at dt = 1e-6 s is 1e-4 J from its
/// limit on some of these designs (the actuator's velocity at the stop is a step's acceleration off).
#[test]
fn the_adaptive_budget_balances_and_converges() {
    let mut compared = 0;
    for p in random_designs(40, 29) {
        let d = Params { integrator: Integrator::Adaptive, ..p }.validate().unwrap();
        let a = simulate_adaptive(&d, Tolerances::default()).outcome;
        let Some(la) = a.lift_off else { continue };
        let residual = la.energy_residual;
        assert!(residual.abs() <= 1e-9 * la.motor_work.abs().max(1e-3), "ε {residual}: {p:?}");
        let euler = |dt: f64| simulate(&Params { dt, ..p }.validate().unwrap()).lift_off;
        let (Some(fine), Some(coarse)) = (euler(1e-6), euler(1e-5)) else { continue };
        assert!((fine.v_liftoff - la.v_liftoff).abs() < 2e-5, "{fine:?} {la:?}: {p:?}");
        let terms = |l: &LiftOff| {
            [
                ("motor_work", l.motor_work),
                ("hard_stop_loss", l.hard_stop_loss),
                ("spring_energy_liftoff", l.spring_energy_liftoff),
                ("joule_heat", l.joule_heat.unwrap_or(0.0)),
                ("cvt_loss", l.cvt_loss.unwrap_or(0.0)),
            ]
        };
        let scale = la.electrical_energy.unwrap_or(la.motor_work).max(1.0);
        for ((name, f), ((_, c), (_, a))) in
            terms(&fine).into_iter().zip(terms(&coarse).into_iter().zip(terms(&la)))
        {
            let limit = f + (f - c) / 9.0;
            let tolerance = 2e-5 * scale;
            assert!((limit - a).abs() < tolerance, "{name}: euler → {limit} adaptive {a}: {p:?}");
        }
        compared += 1;
    }
    assert!(compared >= 15, "{compared} designs lifted off both ways");
}
