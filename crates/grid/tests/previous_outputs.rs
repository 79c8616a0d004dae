//! With the parameters at their defaults (the paper's ideal actuator: no force limit, a lossless
//! CVT), every output the engine had before the real actuator (`force_limit`, `cvt_efficiency`)
//! and the energy budget were added keeps its bits. `data/previous_outputs.txt` was written by
//! this test (`CSEA_WRITE_PREVIOUS=1`) at the commit before them, from the same designs: the four
//! strokes of `sweeps/table1.toml`, 400 seeded random designs (both transmissions and contact
//! rules, linear and knots profiles) by Euler, scalar and batched, 40 of them by the adaptive
//! integrator, and a SHA-256 over every Fig. 5 design's line (`sweeps/fig5.toml`, 5,000 designs).

use std::fmt::Write as _;
use std::path::PathBuf;

use csea_dynamics::{
    Contact, GEAR_RATIOS, Integrator, Outcome, ParamValue, Params, Profile, Transmission,
    integrate, simulate, simulate_batch,
};
use csea_grid::Spec;
use csea_grid::spec::sha256_hex;

/// The outcomes that existed before, in their order (the fixture's columns).
const PREVIOUS: [&str; 8] = [
    "v_max",
    "t_liftoff",
    "height",
    "peak_output_force",
    "peak_actuator_velocity",
    "v_liftoff",
    "height_liftoff",
    "x_liftoff",
];

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// SplitMix64 (Steele, Lea & Flood 2014): a seeded stream of u64, here as uniforms in [0, 1).
struct SplitMix(u64);

impl SplitMix {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

/// `n` valid random designs around the paper's, every parameter that is new left at its default.
fn random_params(n: usize) -> Vec<Params> {
    let mut rng = SplitMix(0x5EA_C5EA);
    let mut out = Vec::new();
    while out.len() < n {
        let mut p = Params {
            m2: 10f64.powf(rng.range(-3.0, -1.0)),
            km: rng.range(0.0, 5.0),
            body_mass: rng.range(0.05, 0.3),
            spring_k: rng.range(20.0, 200.0),
            stroke: rng.range(0.1, 0.3),
            stall_force: rng.range(5.0, 20.0),
            ..Params::default()
        };
        if rng.uniform() < 0.3 {
            p.transmission = Transmission::Sea;
        }
        if rng.uniform() < 0.3 {
            p.contact = Contact::Bilateral;
        }
        if rng.uniform() < 0.3 {
            p.profile = Profile::Knots;
            let k = 2 + (rng.uniform() * 7.0) as usize;
            p.set(csea_dynamics::ParamName::Knots, ParamValue::Number(k as f64)).unwrap();
            for name in GEAR_RATIOS.iter().take(k) {
                p.set(*name, ParamValue::Number(rng.range(0.5, 3.0))).unwrap();
            }
        } else {
            p.g0 = rng.range(1.0, 3.0);
            p.r = rng.range(-10.0, 0.95 * p.r_limit());
        }
        if p.validate().is_ok() {
            out.push(p);
        }
    }
    out
}

/// One fixture line: status, steps and each previous outcome's bits (or `-`).
fn line(o: &Outcome) -> String {
    let mut s = format!("{:?} {}", o.status, o.steps);
    let l = o.lift_off.map(|l| serde_json::to_value(l).unwrap());
    for name in PREVIOUS {
        match &l {
            Some(v) => write!(s, " {:016x}", v[name].as_f64().unwrap().to_bits()).unwrap(),
            None => s.push_str(" -"),
        }
    }
    s
}

fn current() -> String {
    let mut text = String::new();
    let table1 = Spec::read(&repo().join("sweeps/table1.toml")).unwrap();
    for p in table1.grid().params_range(0, table1.grid().len()) {
        writeln!(text, "table1 {}", line(&simulate(&p.validate().unwrap()))).unwrap();
    }
    let designs: Vec<_> = random_params(400).iter().map(|p| p.validate().unwrap()).collect();
    let batched = simulate_batch(&designs);
    for (i, d) in designs.iter().enumerate() {
        let scalar = line(&simulate(d));
        assert_eq!(scalar, line(&batched[i]), "random design {i}: scalar and batched differ");
        writeln!(text, "random {i} {scalar}").unwrap();
    }
    for (i, d) in designs.iter().take(40).enumerate() {
        let p = Params { integrator: Integrator::Adaptive, ..*d.params() };
        let a = integrate(&p.validate().unwrap());
        writeln!(text, "adaptive {i} {} rhs_evals {}", line(&a.outcome), a.rhs_evals).unwrap();
    }
    let fig5 = Spec::read(&repo().join("sweeps/fig5.toml")).unwrap();
    let grid: Vec<_> =
        fig5.grid().params_range(0, fig5.grid().len()).map(|p| p.validate().unwrap()).collect();
    let all: String = simulate_batch(&grid).iter().map(|o| line(o) + "\n").collect();
    writeln!(text, "fig5 {} designs sha256 {}", grid.len(), sha256_hex(all.as_bytes())).unwrap();
    text
}

#[test]
fn the_defaults_keep_every_previous_output_bit_for_bit() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/previous_outputs.txt");
    let now = current();
    if std::env::var_os("CSEA_WRITE_PREVIOUS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &now).unwrap();
        return;
    }
    let before = std::fs::read_to_string(&path).unwrap();
    for (a, b) in before.lines().zip(now.lines()) {
        assert_eq!(a, b, "an output changed with the defaults (left: before, right: now)");
    }
    assert_eq!(before.lines().count(), now.lines().count());
}
