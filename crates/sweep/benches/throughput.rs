//! Throughput of single strokes and of the Fig. 5 grid (divan). Run with
//! `cargo bench -p csea-sweep --bench throughput`; see benches/README.md.

use csea_dynamics::{Params, Transmission, simulate};
use csea_sweep::bench::compute_only;
use csea_sweep::{Kernel, Spec};

fn main() {
    divan::main();
}

/// One stroke of Simulation 2 (km = 2, m2 = 10 g): 1437 (C-SEA) or 1146 (SEA) Euler steps.
#[divan::bench(args = [Transmission::Cvt, Transmission::Sea])]
fn stroke_sim2(transmission: Transmission) -> u64 {
    let design = Params { transmission, km: 2.0, ..Params::default() }.validate().unwrap();
    simulate(divan::black_box(&design)).steps
}

const FIG5: &str = include_str!("../../../sweeps/fig5.toml");

/// The 5,000 designs of the Fig. 5 grid, compute only, scalar kernel, on 1 and 2 threads.
#[divan::bench(args = [1, 2], sample_count = 10, sample_size = 1)]
fn fig5_grid_scalar(threads: usize) -> u64 {
    let spec = Spec::parse("fig5.toml", FIG5).unwrap();
    compute_only(&spec, Some(threads), Kernel::Scalar, 1).unwrap().steps
}

/// The same with the batched SIMD kernel (the sweep's default).
#[divan::bench(args = [1, 2], sample_count = 10, sample_size = 1)]
fn fig5_grid_batched(threads: usize) -> u64 {
    let spec = Spec::parse("fig5.toml", FIG5).unwrap();
    compute_only(&spec, Some(threads), Kernel::Batched, 1).unwrap().steps
}
