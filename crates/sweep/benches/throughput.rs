//! Throughput of single strokes and of the Fig. 5 grid (divan). Run with
//! `cargo bench -p csea-sweep --bench throughput`; see benches/README.md.

use csea_dynamics::{Params, Transmission, simulate};
use csea_grid::Spec;
use csea_sweep::Kernel;
use csea_sweep::bench::compute_only;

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

/// One chunk (the first 8,192 designs of `csea bench`'s 10^6-design grid over the Fig. 5 ranges:
/// C-SEA designs of 9 masses m2 and every stiffness km) after its compute: what a sweep's worker does
/// per chunk besides computing (`serialize`: the row group's column chunks as the writer appends
/// them; `encode`: its pages), and for
/// comparison the same rows as a data frame (`frame`) and that frame encoded (`frame_encode`).
/// 1 thread.
#[divan::bench(args = ["serialize", "encode", "frame", "frame_encode"], sample_count = 20)]
fn encode_chunk(bencher: divan::Bencher, what: &str) {
    use csea_results::CHUNK_DESIGNS;
    use csea_results::table::TableWriter;
    let spec = Spec::parse(
        "chunk.toml",
        "name = \"chunk\"\n[base]\nhorizon = 0.2\n[axes]\ntransmission = { values = [\"cvt\", \"sea\"] }\n\
         m2 = { spacing = \"geometric\", from = 0.001, to = 0.1, points = 500 }\n\
         km = { spacing = \"geometric\", from = 0.01, to = 5.0, points = 999, include_zero = true }\n",
    )
    .unwrap();
    let designs: Vec<_> =
        spec.grid().params_range(0, CHUNK_DESIGNS).map(|p| p.validate().unwrap()).collect();
    let outcomes = csea_sweep::execute::compute_block(&designs, Kernel::Batched);
    let schema = csea_results::schema::schema(spec.grid());
    let w = TableWriter::new(Vec::new(), std::path::Path::new("x"), &schema, vec![]).unwrap();
    let encoder = w.encoder().clone();
    bencher.bench_local(|| {
        let outcomes = divan::black_box(&outcomes);
        if what == "serialize" {
            return encoder.serialize_chunk(spec.grid(), 0, outcomes).unwrap().rows as usize;
        }
        if what == "encode" {
            return encoder.encode_chunk(spec.grid(), 0, outcomes).unwrap().rows() as usize;
        }
        let df = csea_results::schema::frame(spec.grid(), 0, outcomes).unwrap();
        if what == "frame" {
            return df.height();
        }
        encoder.encode(&df).unwrap().rows() as usize
    });
}
