//! Energy bookkeeping of a stroke: at lift-off, kinetic + gravitational + spring energy of both
//! masses equals the actuator's work minus the kinetic energy the constraints remove (the hard stop
//! of the actuator, and the ground holding the body). The semi-implicit Euler scheme conserves this
//! only to O(dt): the residual must be small and shrink about linearly with dt.

use csea_dynamics::{Params, Recorder, Sample, Status, Stop, Transmission, simulate_with};
use proptest::prelude::*;

/// Accumulates the actuator's work and the energy removed by constraints.
struct Ledger {
    m2: f64,
    body_mass: f64,
    work: f64,
    removed: f64,
    last: Option<Sample>,
}

impl Recorder for Ledger {
    fn state(&mut self, s: &Sample) {
        if let Some(prev) = self.last {
            // F_act is held over the step; the actuator moved from prev.x_u to s.x_u.
            self.work += prev.f_act * (s.x_u - prev.x_u);
        }
        self.last = Some(*s);
    }
    fn stop(&mut self, which: Stop, v_before: f64) {
        self.removed += match which {
            Stop::HardStop => 0.5 * self.m2 * (v_before * v_before - v_before.min(0.0).powi(2)),
            Stop::Ground => 0.5 * self.body_mass * v_before * v_before,
        };
    }
}

/// Relative energy residual |E − (W − L)| / W at lift-off, or None without lift-off.
fn residual(p: &Params) -> Option<f64> {
    let design = p.validate().unwrap();
    let mut ledger =
        Ledger { m2: p.m2, body_mass: p.body_mass, work: 0.0, removed: 0.0, last: None };
    let outcome = simulate_with(&design, &mut ledger);
    if outcome.status != Status::LiftOff {
        return None;
    }
    let s = ledger.last.unwrap();
    let g = p.gravity;
    let spring = s.x_u - s.x_in;
    let energy = 0.5 * p.m2 * s.v_u * s.v_u
        + p.m2 * g * s.x_u
        + 0.5 * p.body_mass * s.v_body * s.v_body
        + p.body_mass * g * s.x_out
        + 0.5 * p.spring_k * spring * spring;
    Some((energy - (ledger.work - ledger.removed)).abs() / ledger.work)
}

fn design() -> impl Strategy<Value = Params> {
    (
        prop_oneof![Just(Transmission::Cvt), Just(Transmission::Sea)],
        0.002f64..0.1,
        0.0f64..4.0,
        1.0f64..3.0,
        -10.0f64..0.9,
        0.05f64..0.2,
    )
        .prop_map(|(transmission, m2, km, g0, r_frac, body_mass)| {
            let mut p =
                Params { transmission, m2, km, g0, body_mass, horizon: 0.5, ..Params::default() };
            // r as a fraction of the limit g0²/(2·stroke) when positive, absolute when negative.
            p.r = if r_frac > 0.0 { r_frac * p.r_limit() } else { r_frac };
            p
        })
}

/// Simulations 1 and 2 (m2 = 10 g): the residual is first order, ×10 smaller per ×10 smaller dt.
#[test]
fn residual_is_first_order_on_the_papers_cases() {
    for km in [0.0, 2.0] {
        for transmission in [Transmission::Cvt, Transmission::Sea] {
            let at = |dt| residual(&Params { km, transmission, dt, ..Params::default() }).unwrap();
            let (coarse, fine, finest) = (at(1e-4), at(1e-5), at(1e-6));
            assert!(fine < 0.01, "km {km} {transmission}: {fine}");
            for ratio in [coarse / fine, fine / finest] {
                assert!((8.0..12.0).contains(&ratio), "km {km} {transmission}: ratio {ratio}");
            }
        }
    }
}

/// Near the explicit-damping limit (m2 = 1 g, km = 2, SEA) the residual at dt = 1e-5 is just over
/// 1 % (10.5 %, 1.05 %, 0.105 % at dt = 1e-4, 1e-5, 1e-6: still exactly first order), which is why
/// the property test below draws m2 from 2 g upwards.
#[test]
fn residual_near_the_damping_limit_is_still_first_order() {
    let p = Params { m2: 0.001, km: 2.0, transmission: Transmission::Sea, ..Params::default() };
    let at = |dt| residual(&Params { dt, ..p }).unwrap();
    let (coarse, fine, finest) = (at(1e-4), at(1e-5), at(1e-6));
    assert!(fine < 0.011, "{fine}");
    assert!((9.0..11.0).contains(&(coarse / fine)) && (9.0..11.0).contains(&(fine / finest)));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn energy_balances_at_lift_off(p in design()) {
        let coarse = residual(&Params { dt: 1e-4, ..p });
        let fine = residual(&Params { dt: 1e-5, ..p });
        let finest = residual(&Params { dt: 1e-6, ..p });
        let (Some(coarse), Some(fine), Some(finest)) = (coarse, fine, finest) else {
            return Err(TestCaseError::reject("no lift-off within the horizon"));
        };
        prop_assert!(fine < 0.01, "residual {fine} at dt = 1e-5");
        // Shrinking with dt: the residual at dt = 1e-6 is at least ×4 below the larger of those at
        // 1e-4 and 1e-5 (first order gives ×10-×100). The residual's O(dt) and O(dt²) parts can
        // cancel at one dt, so one coarse residual alone may be small by accident; the deterministic
        // tests above check the ×10 ratio itself.
        prop_assert!(finest <= 0.25 * coarse.max(fine) + 2e-6, "{coarse:e} {fine:e} {finest:e}");
    }
}
