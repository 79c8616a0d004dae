//! The optimiser against brute force: a fine grid over (G0, R) computed here, and the paper's CVT.

use csea_dynamics::{Integrator, Params, Transmission, integrate};
use csea_optimize::{
    Objective, OptimizeError, PAPER_G0, PAPER_R, Problem, SearchBox, optimize, pareto,
};

/// Sim. 2's motor (km = 2 N·s/m, m2 = 10 g), adaptive integrator for a smooth v_max.
fn base() -> Params {
    Params {
        km: 2.0,
        integrator: Integrator::Adaptive,
        rtol: 1e-9,
        atol: 1e-11,
        ..Params::default()
    }
}

fn v_at(p: &Params, g0: f64, r: f64) -> Option<f64> {
    let d = Params { transmission: Transmission::Cvt, g0, r, ..*p }.validate().ok()?;
    integrate(&d).outcome.lift_off.map(|l| l.v_max)
}

/// The best v_max on an n × n grid of the default box (normalised like the optimiser's: the r
/// range depends on g0), computed independently of the optimiser.
fn brute_force(p: &Params, n: usize) -> (f64, f64, f64) {
    let s = SearchBox::default();
    let mut best = (f64::MIN, 0.0, 0.0);
    for i in 0..n {
        let g0 = s.g0.0 + (s.g0.1 - s.g0.0) * i as f64 / (n - 1) as f64;
        let r_hi = 0.999 * g0 * g0 / (2.0 * p.stroke);
        for j in 0..n {
            let r = s.r_min + (r_hi - s.r_min) * j as f64 / (n - 1) as f64;
            if let Some(v) = v_at(p, g0, r)
                && v > best.0
            {
                best = (v, g0, r);
            }
        }
    }
    best
}

#[test]
fn max_v_is_within_1e_4_of_a_fine_brute_force_grid() {
    for km in [2.0, 0.5] {
        let p = Params { km, ..base() };
        let opt = optimize(&Problem {
            base: p,
            objective: Objective::MaxV,
            search: SearchBox::default(),
            equal_stroke: false,
            max_force: None,
        })
        .unwrap();
        let (v, g0, r) = brute_force(&p, 61);
        assert!(
            opt.v_max >= v - 1e-4,
            "km {km}: optimiser {} at ({}, {}), grid {v} at ({g0}, {r})",
            opt.v_max,
            opt.g0,
            opt.r
        );
        // Its reported v_max is the v_max of its reported CVT.
        assert_eq!(Some(opt.v_max), v_at(&p, opt.g0, opt.r));
        assert!(opt.v_max >= v_at(&p, PAPER_G0, PAPER_R).unwrap(), "not worse than the paper's");
        println!("km {km}: {opt:?}; grid best {v} at ({g0}, {r})");
    }
}

#[test]
fn equal_stroke_is_a_curve_and_brent_finds_its_best() {
    let p = base();
    let opt = optimize(&Problem {
        base: p,
        objective: Objective::MaxV,
        search: SearchBox::default(),
        equal_stroke: true,
        max_force: None,
    })
    .unwrap();
    // On the curve x_out(x_max) = x_max.
    assert!((opt.r - 2.0 * (opt.g0 - 1.0) / p.stroke).abs() < 1e-9);
    // Brute force along the curve, away from g0 = 2 where the curve meets the gear-ratio limit.
    let mut best = f64::MIN;
    for i in 0..=700 {
        let g0 = 0.5 + 3.5 * i as f64 / 700.0;
        let r = 2.0 * (g0 - 1.0) / p.stroke;
        if r <= 0.999 * g0 * g0 / (2.0 * p.stroke)
            && let Some(v) = v_at(&p, g0, r)
        {
            best = best.max(v);
        }
    }
    assert!(opt.v_max >= best - 1e-4, "{} vs {best}", opt.v_max);
}

#[test]
fn min_peak_force_meets_its_velocity_and_beats_the_paper_cvt() {
    let p = base();
    let paper = Params { transmission: Transmission::Cvt, g0: PAPER_G0, r: PAPER_R, ..p };
    let l = integrate(&paper.validate().unwrap()).outcome.lift_off.unwrap();
    let opt = optimize(&Problem {
        base: p,
        objective: Objective::MinPeakForce { min_v: l.v_liftoff },
        search: SearchBox::default(),
        equal_stroke: false,
        max_force: None,
    })
    .unwrap();
    assert!(opt.v_liftoff >= l.v_liftoff * (1.0 - 1e-9));
    assert!(opt.peak_output_force <= l.peak_output_force, "{opt:?} vs {l:?}");
}

#[test]
fn infeasible_constraints_say_which() {
    let p = base();
    let too_fast = optimize(&Problem {
        base: p,
        objective: Objective::MinPeakForce { min_v: 10.0 },
        search: SearchBox::default(),
        equal_stroke: false,
        max_force: None,
    })
    .unwrap_err();
    assert!(matches!(too_fast, OptimizeError::Infeasible { .. }));
    assert!(too_fast.to_string().contains("v_liftoff >= 10 m/s"), "{too_fast}");
    // An r range above the gear-ratio limit everywhere.
    let above = optimize(&Problem {
        base: p,
        objective: Objective::MaxV,
        search: SearchBox { r_min: 50.0, ..SearchBox::default() },
        equal_stroke: false,
        max_force: None,
    })
    .unwrap_err();
    assert!(above.to_string().contains("positive gear ratio"), "{above}");
}

#[test]
fn the_pareto_front_trades_force_for_velocity() {
    let paper = Params { transmission: Transmission::Cvt, g0: PAPER_G0, r: PAPER_R, ..base() };
    let l = integrate(&paper.validate().unwrap()).outcome.lift_off.unwrap();
    let front = pareto(
        &Problem {
            base: base(),
            objective: Objective::MaxHeight,
            search: SearchBox::default(),
            equal_stroke: false,
            max_force: None,
        },
        8,
        &[l.v_liftoff],
    )
    .unwrap();
    assert!(front.len() >= 3, "{front:?}");
    // The front reaches the paper's CVT: a point at least as fast and no more loaded (both its
    // claims at once, jump velocity and structural load), and no point of it is dominated by the paper's.
    assert!(
        front.iter().any(|p| p.optimum.v_liftoff >= l.v_liftoff
            && p.optimum.peak_output_force <= l.peak_output_force),
        "paper {l:?} vs {front:?}"
    );
    assert!(
        !front.iter().any(|p| p.optimum.v_liftoff < l.v_liftoff
            && p.optimum.peak_output_force > l.peak_output_force)
    );
    for w in front.windows(2) {
        assert!(w[1].optimum.v_liftoff > w[0].optimum.v_liftoff);
        assert!(w[1].optimum.peak_output_force > w[0].optimum.peak_output_force);
    }
}

/// The take-off velocity of a CVT, by the test's own stroke call.
fn v_liftoff_at(p: &Params, g0: f64, r: f64) -> Option<(f64, f64)> {
    let d = Params { transmission: Transmission::Cvt, g0, r, ..*p }.validate().ok()?;
    integrate(&d).outcome.lift_off.map(|l| (l.v_liftoff, l.peak_output_force))
}

/// `max-height` finds the largest take-off velocity of a fine (G0, R) grid to 1e-4 m/s, and a
/// force limit is kept: the optimum under it is no faster than without and within the limit.
#[test]
fn max_height_beats_a_brute_force_grid_and_keeps_a_force_limit() {
    let p = base();
    let problem = Problem {
        base: p,
        objective: Objective::MaxHeight,
        search: SearchBox::default(),
        equal_stroke: false,
        max_force: None,
    };
    let opt = optimize(&problem).unwrap();
    assert_eq!(Some((opt.v_liftoff, opt.peak_output_force)), v_liftoff_at(&p, opt.g0, opt.r));
    let s = SearchBox::default();
    let n = 41;
    let mut best = f64::MIN;
    for i in 0..n {
        let g0 = s.g0.0 + (s.g0.1 - s.g0.0) * i as f64 / (n - 1) as f64;
        let r_hi = 0.999 * g0 * g0 / (2.0 * p.stroke);
        for j in 0..n {
            let r = s.r_min + (r_hi - s.r_min) * j as f64 / (n - 1) as f64;
            if let Some((v, _)) = v_liftoff_at(&p, g0, r) {
                best = best.max(v);
            }
        }
    }
    assert!(opt.v_liftoff >= best - 1e-4, "{} vs grid {best}", opt.v_liftoff);
    let limit = 0.8 * opt.peak_output_force;
    let held = optimize(&Problem { max_force: Some(limit), ..problem }).unwrap();
    assert!(held.peak_output_force <= limit * (1.0 + 1e-9), "{held:?}");
    assert!(held.v_liftoff <= opt.v_liftoff + 1e-9);
    let none = optimize(&Problem { max_force: Some(0.1), ..problem }).unwrap_err();
    assert!(none.to_string().contains("peak_output_force <= 0.1 N"), "{none}");
}
