//! The search in lanes against the searches it replaced, and against its own answers: on ten motors
//! of `sweeps/fig5_optimize.toml` (`tests/data/nelder_mead_optima.csv`, computed by the previous
//! Nelder–Mead searches, which maximised the take-off velocity: `max-takeoff-velocity` here) no
//! best line and no best shape is lower by more than 1e-4 m/s; every
//! reported optimum is an adaptive stroke of the reported design (it re-simulates to its value);
//! Euler at dt = 1e-5 s agrees with it within 1e-3 m/s; and the search used the kernel's lanes.
//! Searches screened in lockstep (a map's block of motors) give each the answer it gets alone.

use csea_dynamics::{Integrator, Params, Transmission, integrate};
use csea_optimize::{
    GR_BOX, Objective, Problem, SearchBox, ShapeProblem, optimize, optimize_many,
    optimize_shape_from, optimize_shapes_from, with_shape,
};

/// (design id, m2, km, v_liftoff of the previous best line, of the previous best 5-knot shape).
fn previous() -> Vec<(u64, f64, f64, f64, f64)> {
    let text = include_str!("data/nelder_mead_optima.csv");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("design"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let x = |i: usize| f[i].parse::<f64>().unwrap();
            (f[0].parse().unwrap(), x(1), x(2), x(3), x(4))
        })
        .collect()
}

/// The motor as `csea optimize --sweep sweeps/fig5_optimize.toml` sees it: the defaults with a
/// horizon of 1 s, a CVT, adaptive strokes.
fn problem(m2: f64, km: f64) -> Problem {
    Problem {
        base: Params {
            m2,
            km,
            horizon: 1.0,
            transmission: Transmission::Cvt,
            integrator: Integrator::Adaptive,
            ..Params::default()
        },
        objective: Objective::MaxTakeoffVelocity,
        search: SearchBox::default(),
        equal_stroke: false,
        max_force: None,
    }
}

fn adaptive(p: &Params) -> f64 {
    integrate(&p.validate().unwrap()).outcome.lift_off.unwrap().v_liftoff
}

fn euler(p: &Params, dt: f64) -> Option<f64> {
    let q = Params { integrator: Integrator::Euler, dt, ..*p };
    integrate(&q.validate().unwrap()).outcome.lift_off.map(|l| l.v_liftoff)
}

#[test]
fn no_optimum_is_below_the_previous_searches_and_each_re_simulates_to_its_value() {
    let motors = previous();
    assert_eq!(motors.len(), 10);
    for (id, m2, km, v_line, v_shape) in motors {
        let line = problem(m2, km);
        let best = optimize(&line).unwrap();
        assert!(best.v_liftoff >= v_line - 1e-4, "design {id}: line {} < {v_line}", best.v_liftoff);
        let p = Params { g0: best.g0, r: best.r, ..line.base };
        assert!((adaptive(&p) - best.v_liftoff).abs() <= 1e-9, "design {id}: line re-simulated");
        assert!(best.search.lane_strokes >= 81 && best.search.batches >= 2, "{:?}", best.search);

        let shape = ShapeProblem { line, knots: 5, gr: GR_BOX, full_travel: false };
        let found = optimize_shape_from(&shape, Some(best)).unwrap();
        assert!(
            found.v_liftoff >= v_shape - 1e-4,
            "design {id}: shape {} < {v_shape}",
            found.v_liftoff
        );
        assert!(found.v_liftoff >= best.v_liftoff - 1e-12, "design {id}: shape below its line");
        let q = with_shape(&line.base, &found.gr);
        assert!((adaptive(&q) - found.v_liftoff).abs() <= 1e-9, "design {id}: shape re-simulated");
        assert!(found.search.lane_strokes > 0 && found.search.batches > 0, "{:?}", found.search);
        // The paper's integrator agrees with the shape at a tenth of its step.
        if let Some(e) = euler(&q, 1e-5) {
            assert!(
                (e - found.v_liftoff).abs() < 1e-3,
                "design {id}: Euler {e} vs {}",
                found.v_liftoff
            );
        }
    }
}

#[test]
fn searches_in_lockstep_give_each_the_answer_it_gets_alone() {
    let mut lines: Vec<Problem> = previous().iter().map(|m| problem(m.1, m.2)).collect();
    // One along the equal-stroke curve (single strokes, beside the others) and one whose box is
    // refused: each keeps its own answer in place.
    lines.push(Problem { equal_stroke: true, ..problem(0.01, 2.0) });
    lines
        .push(Problem { search: SearchBox { g0: (3.0, 1.0), ..SearchBox::default() }, ..lines[0] });
    let together = optimize_many(&lines);
    assert_eq!(together.len(), lines.len());
    for (p, t) in lines.iter().zip(&together) {
        // Debug prints every f64 in its shortest round-trip form: equal text, equal bits.
        assert_eq!(format!("{t:?}"), format!("{:?}", optimize(p)), "{p:?}");
    }
    assert!(together.last().unwrap().is_err(), "the refused box");
    // Shapes, half of them from a known best line, half searching their own.
    let shapes: Vec<ShapeProblem> = (lines[..10].iter())
        .map(|&line| ShapeProblem { line, knots: 5, gr: GR_BOX, full_travel: false })
        .collect();
    let known: Vec<_> = (together.iter().take(10).enumerate())
        .map(|(i, o)| o.as_ref().ok().copied().filter(|_| i % 2 == 0))
        .collect();
    let together = optimize_shapes_from(&shapes, &known);
    for ((s, k), t) in shapes.iter().zip(&known).zip(&together) {
        let alone = optimize_shape_from(s, *k);
        assert_eq!(format!("{t:?}"), format!("{alone:?}"), "{s:?}");
        assert!(t.as_ref().is_ok_and(|o| o.search.batches > 0));
    }
}
