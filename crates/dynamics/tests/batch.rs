//! The batched Euler kernel against the scalar reference: every output field of every design equal
//! bit for bit (`to_bits`, so even the sign of a zero and the payload of a NaN would count), on
//! every SIMD level this CPU runs, and with the lane configurations of the other levels compiled for
//! the baseline.

use csea_dynamics::{
    Contact, Design, GEAR_RATIOS, OUTCOMES, Outcome, ParamValue, Params, Profile, SimdLevel,
    Transmission, simulate, simulate_batch, simulate_batch_configurations, simulate_batch_on,
};
use proptest::prelude::*;

/// Every outcome of a stroke ([`OUTCOMES`]), as bits (None where null).
fn bits(o: &Outcome) -> (String, u64, Option<Vec<Option<u64>>>) {
    (
        o.status.as_str().to_string(),
        o.steps,
        o.lift_off.map(|l| OUTCOMES.iter().map(|c| (c.get)(&l).map(f64::to_bits)).collect()),
    )
}

/// A real actuator or the paper's: a driver's force limit (none, or 0.2 to 2 stall forces) and a
/// CVT efficiency (1, or 0.5 to 1).
fn actuator() -> impl Strategy<Value = (f64, f64)> {
    (prop_oneof![Just(f64::INFINITY), 0.2f64..2.0], prop_oneof![Just(1.0), 0.5f64..1.0])
}

/// Either take-off rule.
fn contact() -> impl Strategy<Value = Contact> {
    prop_oneof![Just(Contact::Unilateral), Just(Contact::Bilateral)]
}

fn levels() -> Vec<SimdLevel> {
    [SimdLevel::Baseline, SimdLevel::Avx2, SimdLevel::Avx512]
        .into_iter()
        .filter(|l| l.supported())
        .collect()
}

fn check(designs: &[Design]) -> Result<(), TestCaseError> {
    let reference: Vec<_> = designs.iter().map(simulate).map(|o| bits(&o)).collect();
    for level in levels() {
        let batched = simulate_batch_on(level, designs);
        prop_assert_eq!(batched.len(), designs.len());
        for (i, (b, r)) in batched.iter().zip(&reference).enumerate() {
            prop_assert_eq!(&bits(b), r, "design {} on {}: {:?}", i, level.as_str(), designs[i]);
        }
    }
    for (name, batched) in simulate_batch_configurations(designs) {
        prop_assert_eq!(batched.len(), designs.len());
        for (i, (b, r)) in batched.iter().zip(&reference).enumerate() {
            prop_assert_eq!(&bits(b), r, "design {} with {}: {:?}", i, name, designs[i]);
        }
    }
    Ok(())
}

/// Random designs over wide ranges: both transmissions, r of either sign up to the limit, dt from
/// fine to unstable, horizons that cut strokes short (no lift-off) as well as complete ones.
fn design() -> impl Strategy<Value = Design> {
    (
        (1e-3f64..0.2, 0.0f64..10.0, any::<bool>(), 0.3f64..4.0, -1.0f64..0.999),
        (10.0f64..5000.0, 0.05f64..0.3, 5.0f64..200.0, 0.2f64..3.0),
        (prop_oneof![Just(1e-4), 1e-5f64..2e-3], prop_oneof![Just(1.0), 0.01f64..0.3], contact()),
        actuator(),
    )
        .prop_filter_map(
            "valid",
            |(
                (m2, km, sea, g0, r_frac),
                (k, stroke, f0, body),
                (dt, horizon, contact),
                (lim, eta),
            )| {
                let limit = g0 * g0 / (2.0 * stroke);
                let r = if r_frac < 0.0 { r_frac * 20.0 } else { r_frac * limit };
                Params {
                    m2,
                    km,
                    transmission: if sea { Transmission::Sea } else { Transmission::Cvt },
                    g0,
                    r,
                    spring_k: k,
                    stroke,
                    stall_force: f0,
                    body_mass: body,
                    dt,
                    horizon,
                    contact,
                    force_limit: lim * f0,
                    cvt_efficiency: eta,
                    ..Params::default()
                }
                .validate()
                .ok()
            },
        )
}

/// Random CVTs of `knots` profiles: K from 2 to 8, gear ratios rising and falling, motors and
/// steps as in [`design`]; only valid profiles (gear ratio > 0 until the stroke's end).
fn knots_design() -> impl Strategy<Value = Design> {
    (
        (2usize..=8, proptest::collection::vec(0.05f64..5.0, 8)),
        (1e-3f64..0.2, 0.0f64..10.0, 0.1f64..0.3),
        (prop_oneof![Just(1e-4), 1e-5f64..2e-3], prop_oneof![Just(1.0), 0.01f64..0.3], contact()),
        actuator(),
    )
        .prop_filter_map(
            "valid",
            |((k, gr), (m2, km, stroke), (dt, horizon, contact), (lim, eta))| {
                let mut p = Params { m2, km, stroke, dt, horizon, contact, ..Params::default() };
                p.force_limit = lim * p.stall_force;
                p.cvt_efficiency = eta;
                p.profile = Profile::Knots;
                p.knots = k as f64;
                for (j, name) in GEAR_RATIOS.into_iter().enumerate().take(k) {
                    p.set(name, ParamValue::Number(gr[j])).unwrap();
                }
                p.validate().ok()
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Blocks of random designs, of random sizes (so lanes are refilled and left idle at the end):
    /// SEA, linear CVTs and `knots` CVTs mixed.
    #[test]
    fn batched_equals_scalar_bit_for_bit(
        designs in proptest::collection::vec(prop_oneof![design(), knots_design()], 0..80)
    ) {
        check(&designs)?;
    }
}

#[test]
fn paper_designs_and_a_short_horizon_match() {
    // The paper's designs and a stroke cut short by its horizon.
    let base = Params::default();
    let designs: Vec<Design> = [
        base,
        Params { transmission: Transmission::Sea, ..base },
        Params { horizon: 0.01, ..base },
    ]
    .iter()
    .map(|p| p.validate().unwrap())
    .collect();
    let out = simulate_batch(&designs);
    let statuses: Vec<_> = out.iter().map(|o| o.status.as_str()).collect();
    assert_eq!(statuses, ["lift_off", "lift_off", "no_lift_off"]);
    check(&designs).unwrap();
}

#[test]
fn the_detected_level_is_supported() {
    let level = SimdLevel::detect();
    assert!(level.supported());
    assert!(level.lanes() >= 8);
}
