//! `csea bench` as a library (the measurements of the README's performance table, and the only
//! place that writes temporary files, its own sweeps'): designs/s of the Fig. 5 grid at 1 thread and all threads, and the cost of
//! writing, progress and bookkeeping in a whole sweep of many designs.

use serde_json::{Map, Value, json};

use csea_study::Error;

type Result<T> = std::result::Result<T, Error>;

/// Prints one line of the benchmark's report (the caller decides where).
macro_rules! say {
    ($out:expr, $($t:tt)*) => { $out(&format!($($t)*)) };
}
mod shards;
use csea_grid::Spec;
use csea_sweep::Kernel;
use csea_sweep::bench::{Accuracy, Timing, accuracy, compute_only, divider_floor_ns, full_run};

/// The shipped Fig. 5 sweep file.
const FIG5: &str = include_str!("../../../sweeps/fig5.toml");

/// A grid over the Fig. 5 ranges with `2 · m · k` designs.
fn large_spec(m: u64, k: u64) -> String {
    format!(
        "name = \"bench\"\n[base]\nhorizon = 0.2\n[axes]\ntransmission = {{ values = [\"cvt\", \"sea\"] }}\n\
         m2 = {{ spacing = \"geometric\", from = 0.001, to = 0.1, points = {m} }}\n\
         km = {{ spacing = \"geometric\", from = 0.01, to = 5.0, points = {}, include_zero = true }}\n",
        k - 1
    )
}

/// The CPU (name, family and model) and the number of cores.
pub fn machine() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |key: &str| {
        info.lines()
            .find(|l| l.split(':').next().is_some_and(|k| k.trim() == key))
            .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
    };
    let cpu = field("model name").unwrap_or_else(|| "unknown CPU".into());
    // Family and model tell CPU generations apart where the name does not (e.g. "AMD EPYC").
    let generation = match (field("cpu family"), field("model")) {
        (Some(f), Some(m)) => format!(" (family {f}, model {m})"),
        _ => String::new(),
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}{generation}, {cores} cores")
}

fn line(out: &dyn Fn(&str), label: &str, t: &Timing) {
    say!(
        out,
        "  {label:<34} {:>9} designs  {:>8.3} s  {:>10.0} designs/s  {:>6.1} ns/step",
        t.designs,
        t.seconds,
        t.designs_per_second(),
        t.ns_per_step()
    );
}

/// Designs/s of the Fig. 5 grid at |error in v_max| ≤ `target` against a tight adaptive reference,
/// for the adaptive integrator (whole grid) and Euler (a sample of every `stride`-th design).
pub fn equal_accuracy(target: f64, stride: usize, out: &dyn Fn(&str)) -> Result<()> {
    use csea_dynamics::{Integrator, ParamName as N, ParamValue as V};
    let fig5 = Spec::parse("sweeps/fig5.toml", FIG5)?;
    let all: Vec<u64> = (0..fig5.grid().len()).collect();
    let adaptive = |rtol: f64, atol: f64| {
        vec![
            (N::Integrator, V::Integrator(Integrator::Adaptive)),
            (N::Rtol, V::Number(rtol)),
            (N::Atol, V::Number(atol)),
        ]
    };
    // The reference: the tightest adaptive setting.
    let ref_runs =
        csea_sweep::execute::compute_all(&fig5.with_base(&adaptive(1e-13, 1e-15))?, None)?;
    let reference: Vec<Option<f64>> =
        ref_runs.iter().map(|r| r.outcome.lift_off.map(|l| l.v_max)).collect();
    say!(
        out,
        "Fig. 5 grid ({} designs) at |error in v_max| <= {target:e} m/s against adaptive rtol 1e-13, atol 1e-15:",
        all.len()
    );
    let show = |a: &Accuracy| {
        say!(
            out,
            "  {:<28} {:>5} designs {:>9.3} s {:>10.1} designs/s  max error {:.2e} m/s  {:>8.0} evals/design",
            a.label,
            a.designs,
            a.seconds,
            a.designs_per_second(),
            a.max_error,
            a.rhs_evals as f64 / a.designs as f64
        )
    };
    let mut best_adaptive: Option<Accuracy> = None;
    for rtol in [1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10] {
        let a = accuracy(
            &fig5,
            &adaptive(rtol, rtol * 1e-2),
            &all,
            &reference,
            format!("adaptive rtol {rtol:e}"),
            None,
        )?;
        show(&a);
        if a.max_error <= target {
            best_adaptive = Some(a);
            break;
        }
    }
    let sample: Vec<u64> = all.iter().copied().step_by(stride.max(1)).collect();
    let mut best_euler: Option<Accuracy> = None;
    for dt in [1e-6, 3e-7, 1e-7, 5e-8, 2e-8] {
        let base = vec![(N::Dt, V::Number(dt))];
        let a = accuracy(
            &fig5,
            &base,
            &sample,
            &reference,
            format!("euler dt {dt:e} (1 in {stride})"),
            None,
        )?;
        show(&a);
        if a.max_error <= target {
            best_euler = Some(a);
            break;
        }
    }
    match (best_adaptive, best_euler) {
        (Some(a), Some(e)) => say!(
            out,
            "  adaptive is {:.0}x faster than Euler at equal accuracy (designs/s ratio)",
            a.designs_per_second() / e.designs_per_second()
        ),
        _ => say!(out, "  one of the integrators did not reach the target in the settings tried"),
    }
    Ok(())
}

/// A timing as JSON: designs, seconds, designs/s, ns/step.
fn timing(t: &Timing) -> Value {
    json!({
        "designs": t.designs, "seconds": t.seconds,
        "designs_per_second": t.designs_per_second(), "ns_per_step": t.ns_per_step(),
    })
}

/// `csea bench`: prints its report through `out` and returns every figure it printed as JSON
/// (`csea bench --json`), so that a script can compare runs; with `reproduce`, also the time of
/// each stage of the paper's study.
pub fn bench(large: u64, repeat: usize, reproduce: bool, out: &dyn Fn(&str)) -> Result<Value> {
    let level = csea_dynamics::SimdLevel::detect();
    let mut report = Map::new();
    report.insert(
        "machine".into(),
        json!({
            "cpu": machine(), "csea": env!("CARGO_PKG_VERSION"),
            "simd": level.as_str(), "lanes": level.lanes(), "threads": rayon_threads(),
        }),
    );
    say!(
        out,
        "csea bench on {} (csea {}; batched kernel: {}, {} lanes)",
        machine(),
        env!("CARGO_PKG_VERSION"),
        level.as_str(),
        level.lanes()
    );
    report.insert("fig5".into(), fig5_figures(repeat, level, out)?);
    report.insert("optimizers".into(), optimizers(out)?);
    if reproduce {
        report.insert("maps".into(), maps(out)?);
        report.insert("reproduce".into(), reproduce_stages(out)?);
    }
    if large > 0 {
        large_grid(large, repeat, out, &mut report)?;
    }
    Ok(Value::Object(report))
}

/// The optimisers on one core: the best line (G0, R) of Simulation 2's motor and, from it, its
/// best shape of 5 knots (objective `max-height`, adaptive strokes, as REPORT.md's maps run
/// them), each timed once: seconds, strokes of the adaptive integrator, strokes/s, Euler strokes in
/// lanes and their batches, and lines or shapes per second.
fn optimizers(out: &dyn Fn(&str)) -> Result<Value> {
    use csea_dynamics::{Transmission, paper::simulation2};
    let shape = csea_paper::best_shape::template(simulation2(Transmission::Cvt));
    let pool = csea_sweep::execute::pool(Some(1))?;
    let start = std::time::Instant::now();
    let line = pool.install(|| csea_optimize::optimize(&shape.line))?;
    let line_s = start.elapsed().as_secs_f64();
    let start = std::time::Instant::now();
    let best = pool.install(|| csea_optimize::optimize_shape_from(&shape, Some(line)))?;
    let shape_s = start.elapsed().as_secs_f64();
    let one = |what: &str, seconds: f64, strokes: u64, work: csea_optimize::Work| {
        say!(
            out,
            "  best {what:<5} (Sim. 2's motor), 1 thread {seconds:>8.3} s  {strokes:>6} strokes  \
             {:>8.0} strokes/s  ({} Euler strokes in lanes, {} batches)",
            strokes as f64 / seconds,
            work.lane_strokes,
            work.batches
        );
        json!({"seconds": seconds, "strokes": strokes, "strokes_per_second": strokes as f64 / seconds,
               "per_second": 1.0 / seconds, "lane_strokes": work.lane_strokes,
               "batches": work.batches})
    };
    say!(out, "optimisers (max-height, adaptive strokes, one search each):");
    Ok(json!({
        "line_1_thread": one("line", line_s, line.evaluations, line.search),
        "shape_5_knots_1_thread": one("shape", shape_s, best.evaluations, best.search),
    }))
}

/// The optima the search found before its polish was replaced, for every motor of
/// `sweeps/fig5_optimize.toml` (the file's header says how they were computed).
const PREVIOUS: &str = include_str!("../data/fig5_optimize_previous.csv");

/// The maps of `csea optimize --sweep sweeps/fig5_optimize.toml`, on every core, in memory (by
/// `max-takeoff-velocity`, the objective of the previous search): the best line of each of the
/// 625 motors, and the best 5-knot shape (its lines searched first, as that command does), each
/// timed once; then every optimum against the previous search's
/// ([`PREVIOUS`]): the least difference (new − previous) \[m/s\] and how many are below it by more
/// than 1e-4 m/s.
fn maps(out: &dyn Fn(&str)) -> Result<Value> {
    use csea_study::optimum::{MapExec, optimum_map, shape_map};
    let s = csea_grid::shipped::find("sweeps/fig5_optimize.toml").expect("a shipped sweep file");
    let grid = Spec::parse(s.path, s.text)?.grid().clone();
    // The previous search maximised the take-off velocity in the default box of the gear
    // ratios: the same objective and box, to compare.
    let mut template = csea_paper::best_shape::template(*grid.base());
    template.line.objective = csea_optimize::Objective::MaxTakeoffVelocity;
    template.gr = csea_optimize::GR_BOX;
    let none = &csea_sweep::NoProgress;
    let start = std::time::Instant::now();
    let lines = optimum_map(&grid, &template.line, None, none, MapExec::Memory)?;
    let line_s = start.elapsed().as_secs_f64();
    let start = std::time::Instant::now();
    let shapes = shape_map(&grid, &template, None, none, MapExec::Memory)?;
    let shape_s = start.elapsed().as_secs_f64();
    let previous: Vec<Vec<f64>> = (PREVIOUS.lines())
        .filter(|l| !l.starts_with('#') && !l.starts_with("design"))
        .map(|l| l.split(',').map(|x| x.parse().expect("a number")).collect())
        .collect();
    assert_eq!(previous.len(), grid.len() as usize, "one previous optimum per motor");
    let mut worst = [f64::INFINITY; 2];
    let mut below = [0u64; 2];
    for ((l, s), prev) in lines.iter().zip(&shapes).zip(&previous) {
        assert!(l.params.m2 == prev[1] && l.params.km == prev[2], "the motors in grid order");
        let new = [
            l.optimum.as_ref().map_or(f64::NAN, |o| o.v_liftoff),
            s.optimum.as_ref().map_or(f64::NAN, |o| o.v_liftoff),
        ];
        for k in 0..2 {
            let d = new[k] - prev[3 + k];
            worst[k] = if d.is_nan() { f64::NEG_INFINITY } else { worst[k].min(d) };
            below[k] += u64::from(d.is_nan() || d < -1e-4);
        }
    }
    say!(out, "optimiser maps (sweeps/fig5_optimize.toml, {} motors, every core):", grid.len());
    let one = |what: &str, seconds: f64, k: usize| {
        say!(
            out,
            "  best {what:<5} map {seconds:>8.3} s  least v_liftoff − previous search's {:+.1e} m/s, \
             {} below it by more than 1e-4",
            worst[k],
            below[k]
        );
        json!({"seconds": seconds, "least_over_previous": worst[k], "below_previous_by_1e-4": below[k]})
    };
    Ok(json!({
        "motors": grid.len(),
        "line": one("line", line_s, 0),
        "shape_5_knots": one("shape", shape_s, 1),
    }))
}

/// `csea reproduce`'s stages, timed: the paper's study on the shipped sweep files, in memory
/// (nothing written), each stage's seconds from its start to the next one's.
fn reproduce_stages(out: &dyn Fn(&str)) -> Result<Value> {
    use csea_paper::paper::{Inputs, reproduce};
    let shipped = |path: &str| -> Result<(Spec, String)> {
        let s = csea_grid::shipped::find(path).expect("a shipped sweep file");
        Ok((Spec::parse(s.path, s.text)?, s.path.to_string()))
    };
    let (spec, spec_label) = shipped("sweeps/fig5.toml")?;
    let (optimize_spec, optimize_label) = shipped("sweeps/fig5_optimize.toml")?;
    let families = ["spring", "body_mass", "stroke"]
        .iter()
        .map(|f| shipped(&format!("sweeps/crossover_{f}.toml")))
        .collect::<Result<Vec<_>>>()?;
    let start = std::time::Instant::now();
    let starts = std::sync::Mutex::new(Vec::new());
    let stage = |n: usize, what: &str| {
        starts.lock().expect("not poisoned").push((n, what.to_string(), start.elapsed()));
    };
    let inputs = Inputs {
        out_label: "results".into(),
        spec,
        spec_label,
        optimize_spec,
        optimize_label,
        families,
        sensitivity: shipped("sweeps/sensitivity.toml")?,
        engine: csea_results::Engine::of_build(None),
        stage: &stage,
        progress: &csea_sweep::NoProgress,
    };
    reproduce(&inputs)?;
    let total = start.elapsed().as_secs_f64();
    let starts = starts.into_inner().expect("not poisoned");
    say!(out, "csea reproduce, in memory: {total:.1} s");
    let stages: Vec<Value> = starts
        .iter()
        .enumerate()
        .map(|(i, (n, what, at))| {
            let end = starts.get(i + 1).map_or(total, |s| s.2.as_secs_f64());
            let seconds = end - at.as_secs_f64();
            say!(out, "  stage {n:>2} {seconds:>7.2} s  {what}");
            json!({"stage": n, "what": what, "seconds": seconds})
        })
        .collect();
    Ok(json!({"seconds": total, "stages": stages}))
}

/// The fastest of `repeat` computations of `spec` on `threads` threads with `kernel`, each
/// repeating the grid until it has run for at least 0.3 s, so that a grid that takes
/// milliseconds is not timed by the clock's and the scheduler's noise.
fn best(threads: Option<usize>, spec: &Spec, kernel: Kernel, repeat: usize) -> Result<Timing> {
    let first = compute_only(spec, threads, kernel, 1)?;
    let passes = (0.3 / first.seconds.max(1e-6)).ceil().clamp(1.0, 1000.0) as u64;
    let mut best: Option<Timing> = None;
    for _ in 0..repeat.max(1) {
        let t = compute_only(spec, threads, kernel, passes)?;
        if best.is_none_or(|b| t.seconds < b.seconds) {
            best = Some(t);
        }
    }
    Ok(best.expect("at least one repeat"))
}

fn ratio(a: &Timing, b: &Timing) -> f64 {
    a.designs_per_second() / b.designs_per_second()
}

/// The Fig. 5 grid: both kernels at one and all threads, the divider floor, the transmissions
/// apart and the cost of a `knots` profile.
fn fig5_figures(
    repeat: usize,
    level: csea_dynamics::SimdLevel,
    out: &dyn Fn(&str),
) -> Result<Value> {
    let fig5 = Spec::parse("sweeps/fig5.toml", FIG5)?;
    let best =
        |threads: Option<usize>, spec: &Spec, kernel: Kernel| best(threads, spec, kernel, repeat);
    let threads = rayon_threads();
    say!(
        out,
        "Fig. 5 grid ({} designs, repeated to >= 0.3 s per measurement), compute only, best of {repeat}:",
        fig5.grid().len()
    );
    let s1 = best(Some(1), &fig5, Kernel::Scalar)?;
    let b1 = best(Some(1), &fig5, Kernel::Batched)?;
    let sa = best(None, &fig5, Kernel::Scalar)?;
    let ba = best(None, &fig5, Kernel::Batched)?;
    line(out, "scalar, 1 thread", &s1);
    line(out, "batched, 1 thread", &b1);
    line(out, &format!("scalar, all threads ({threads})"), &sa);
    line(out, &format!("batched, all threads ({threads})"), &ba);
    say!(out, "  batched / scalar, 1 thread         {:.2}x", ratio(&b1, &s1));
    say!(out, "  batched / scalar, all threads      {:.2}x", ratio(&ba, &sa));
    say!(out, "  thread scaling, scalar             {:.2}x", ratio(&sa, &s1));
    say!(out, "  thread scaling, batched            {:.2}x", ratio(&ba, &b1));
    let mut fig5_json = json!({
        "designs": fig5.grid().len(),
        "scalar_1_thread": timing(&s1), "batched_1_thread": timing(&b1),
        "scalar_all_threads": timing(&sa), "batched_all_threads": timing(&ba),
        "batched_over_scalar_1_thread": ratio(&b1, &s1),
        "batched_over_scalar_all_threads": ratio(&ba, &sa),
        "thread_scaling_scalar": ratio(&sa, &s1), "thread_scaling_batched": ratio(&ba, &b1),
    });
    let floor = divider_floor_ns();
    fig5_json["divider_floor_ns_per_step"] = json!(floor);
    say!(
        out,
        "  divider-bound floor of a C-SEA step {floor:.2} ns/step ({}, 1 thread: one sqrt and two \
         divisions, nothing else; SEA steps need neither)",
        level.as_str()
    );
    transmissions_apart(repeat, floor, &mut fig5_json, out)?;
    knots_cost(repeat, &mut fig5_json, out)?;
    real_actuator_cost(repeat, &mut fig5_json, out)?;
    Ok(fig5_json)
}

/// The two transmissions apart, one thread: C-SEA steps against the divider floor, SEA steps
/// without it.
fn transmissions_apart(
    repeat: usize,
    floor: f64,
    fig5_json: &mut Value,
    out: &dyn Fn(&str),
) -> Result<()> {
    let best =
        |threads: Option<usize>, spec: &Spec, kernel: Kernel| best(threads, spec, kernel, repeat);
    for (t, label) in [("cvt", "C-SEA"), ("sea", "SEA")] {
        let text = FIG5.replace(
            r#"transmission = { values = ["cvt", "sea"] }"#,
            &format!(r#"transmission = {{ values = ["{t}"] }}"#),
        );
        if text == FIG5 {
            return Err(Error::input("sweeps/fig5.toml", "needs its transmission axis"));
        }
        let only = Spec::parse("sweeps/fig5.toml", &text)?;
        let (s, b) =
            (best(Some(1), &only, Kernel::Scalar)?, best(Some(1), &only, Kernel::Batched)?);
        say!(
            out,
            "  {label} designs only, 1 thread: scalar {:.1} ns/step, batched {:.2} ns/step ({:.2}x)",
            s.ns_per_step(),
            b.ns_per_step(),
            ratio(&b, &s)
        );
        let mut one = json!({
            "scalar_1_thread": timing(&s), "batched_1_thread": timing(&b),
            "batched_over_scalar": ratio(&b, &s),
        });
        if t == "cvt" {
            let over = b.ns_per_step() / floor;
            say!(out, "  C-SEA batched step / divider floor {over:.2}x");
            one["batched_over_divider_floor"] = json!(over);
        }
        fig5_json[format!("{t}_only")] = one;
    }
    Ok(())
}

/// The gear-ratio profile's cost: the C-SEA designs with the paper's line as eq. 2 and as a
/// `knots` profile of 8 knots on that line (the same strokes, the same steps; only the segment
/// search differs).
fn knots_cost(repeat: usize, fig5_json: &mut Value, out: &dyn Fn(&str)) -> Result<()> {
    let best =
        |threads: Option<usize>, spec: &Spec, kernel: Kernel| best(threads, spec, kernel, repeat);
    let cvt_only = FIG5.replace(
        r#"transmission = { values = ["cvt", "sea"] }"#,
        r#"transmission = { values = ["cvt"] }"#,
    );
    let p = csea_dynamics::Params::default();
    let knots: String = (0..8)
        .map(|j| format!("gr_{j} = {:?}\n", p.g0 - p.r * p.stroke * j as f64 / 7.0))
        .collect();
    let knots_text = cvt_only.replace(
        "horizon = 0.2\n",
        &format!("horizon = 0.2\nprofile = \"knots\"\nknots = 8\n{knots}"),
    );
    if knots_text == cvt_only {
        return Err(Error::input("sweeps/fig5.toml", "needs `horizon = 0.2` in its [base]"));
    }
    let linear = best(Some(1), &Spec::parse("sweeps/fig5.toml", &cvt_only)?, Kernel::Batched)?;
    let eight = best(Some(1), &Spec::parse("fig5 with 8 knots", &knots_text)?, Kernel::Batched)?;
    line(out, "C-SEA linear, batched, 1 thread", &linear);
    line(out, "C-SEA 8 knots, batched, 1 thread", &eight);
    say!(out, "  8 knots / linear, batched          {:.2}x", ratio(&eight, &linear));
    fig5_json["cvt_linear_batched_1_thread"] = timing(&linear);
    fig5_json["cvt_8_knots_batched_1_thread"] = timing(&eight);
    fig5_json["knots_8_over_linear"] = json!(ratio(&eight, &linear));
    Ok(())
}

/// The real actuator's cost in the kernel: the C-SEA designs with the paper's ideal actuator and
/// with a driver limit (6 N, below the 9.81 N stall force) and a CVT efficiency of 0.9, per step
/// (the energy budget is computed in both: the kernel always sums it).
fn real_actuator_cost(repeat: usize, fig5_json: &mut Value, out: &dyn Fn(&str)) -> Result<()> {
    let best =
        |threads: Option<usize>, spec: &Spec, kernel: Kernel| best(threads, spec, kernel, repeat);
    let cvt_only = FIG5.replace(
        r#"transmission = { values = ["cvt", "sea"] }"#,
        r#"transmission = { values = ["cvt"] }"#,
    );
    let real = cvt_only
        .replace("horizon = 0.2\n", "horizon = 0.2\nforce_limit = 6.0\ncvt_efficiency = 0.9\n");
    if real == cvt_only {
        return Err(Error::input("sweeps/fig5.toml", "needs `horizon = 0.2` in its [base]"));
    }
    let ideal = best(Some(1), &Spec::parse("sweeps/fig5.toml", &cvt_only)?, Kernel::Batched)?;
    let limited = best(Some(1), &Spec::parse("fig5, a real actuator", &real)?, Kernel::Batched)?;
    line(out, "C-SEA ideal actuator, 1 thread", &ideal);
    line(out, "C-SEA F_lim 6 N, eta 0.9, 1 thread", &limited);
    say!(
        out,
        "  real / ideal actuator, per step     {:.2}x",
        limited.ns_per_step() / ideal.ns_per_step()
    );
    fig5_json["cvt_real_actuator_batched_1_thread"] = timing(&limited);
    fig5_json["real_over_ideal_per_step"] = json!(limited.ns_per_step() / ideal.ns_per_step());
    Ok(())
}

/// Pairs of compute-only and whole runs of the batched kernel, at least, in the large grid.
const PAIRS: usize = 11;

/// `pairs` pairs of a compute-only run and a whole sweep of `spec` (into `file`) with `kernel`,
/// taken in turn, so that a drift of the machine's speed (other tenants, clocks) weighs on both
/// alike, each pair in the other order from the one before, so that a steady drift does not
/// favour one side: the best of each, and each pair's compute and whole-sweep seconds.
fn in_pairs(
    spec: &Spec,
    file: &std::path::Path,
    kernel: Kernel,
    pairs: usize,
) -> Result<(Timing, Timing, Vec<[f64; 2]>)> {
    let (mut compute, mut full): (Option<Timing>, Option<Timing>) = (None, None);
    let mut seconds = Vec::with_capacity(pairs);
    for i in 0..pairs.max(1) {
        let (c, f) = if i % 2 == 0 {
            let c = compute_only(spec, None, kernel, 1)?;
            (c, full_run(spec, file, None, kernel)?)
        } else {
            let f = full_run(spec, file, None, kernel)?;
            (compute_only(spec, None, kernel, 1)?, f)
        };
        seconds.push([c.seconds, f.seconds]);
        compute = Some(compute.map_or(c, |b| if c.seconds < b.seconds { c } else { b }));
        full = Some(full.map_or(f, |b| if f.seconds < b.seconds { f } else { b }));
    }
    Ok((compute.expect("a pair"), full.expect("a pair"), seconds))
}

/// The median of `xs` (the upper one of an even count).
fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// A grid of `large` designs over the Fig. 5 ranges: compute only and whole sweeps of both
/// kernels, alternating, and the batched kernel's thread scaling.
fn large_grid(
    large: u64,
    repeat: usize,
    out: &dyn Fn(&str),
    report: &mut Map<String, Value>,
) -> Result<()> {
    let threads = rayon_threads();
    let k = 1000.min(large.div_ceil(2)).max(1);
    let m = large.div_ceil(2 * k).max(1);
    let spec = Spec::parse("bench", &large_spec(m, k))?;
    say!(
        out,
        "Grid of {} designs (Fig. 5 ranges), best of {repeat} for every kernel and measurement:",
        spec.grid().len()
    );
    let dir = tempfile_dir()?;
    let file = dir.join("bench.parquet");
    let best_of = |f: &dyn Fn() -> Result<Timing>| -> Result<Timing> {
        let mut best: Option<Timing> = None;
        for _ in 0..repeat.max(1) {
            let t = f()?;
            if best.is_none_or(|b| t.seconds < b.seconds) {
                best = Some(t);
            }
        }
        Ok(best.expect("at least one repeat"))
    };
    let mut sweeps = Vec::new();
    for kernel in [Kernel::Scalar, Kernel::Batched] {
        // The batched kernel's pairs are short: at least PAIRS of them.
        let pairs = if kernel == Kernel::Batched { repeat.max(PAIRS) } else { repeat.max(1) };
        let (compute, full, seconds) = in_pairs(&spec, &file, kernel, pairs)?;
        let in_turn: Vec<f64> = seconds.iter().map(|[c, f]| f / c).collect();
        let overhead = median(&mut in_turn.clone()) - 1.0;
        // What the whole sweep takes beyond its compute in seconds, which the machine's speed
        // moves less than the ratio (the compute's time moves with it, the disk's does not).
        let extra = median(&mut seconds.iter().map(|[c, f]| f - c).collect::<Vec<_>>());
        let size = std::fs::metadata(&file).map(|m| m.len()).unwrap_or(0);
        line(out, &format!("{}, compute only, {threads} threads", kernel.as_str()), &compute);
        say!(
            out,
            "  {:<34} {:>9} designs  {:>8.3} s  {:>10.0} designs/s  ({:.1} MB parquet, \
             writing and bookkeeping {:+.1}% of the compute, median of {pairs} pairs; {:+.0} ms)",
            format!("{}, whole csea sweep", kernel.as_str()),
            full.designs,
            full.seconds,
            full.designs_per_second(),
            size as f64 / 1e6,
            100.0 * overhead,
            1e3 * extra
        );
        report.insert(
            format!("grid_{}", kernel.as_str()),
            json!({
                "compute_seconds": compute.seconds, "whole_sweep_seconds": full.seconds,
                "compute": timing(&compute), "whole_sweep": timing(&full),
                "parquet_bytes": size, "whole_over_compute": 1.0 + overhead, "pairs": pairs,
                "pair_ratios": in_turn, "pair_seconds": seconds,
                "whole_minus_compute_seconds": extra,
                "best_whole_over_best_compute": full.seconds / compute.seconds,
            }),
        );
        sweeps.push((compute, full));
    }
    report.insert("apex_only".into(), apex_only(m, k, &file, repeat, out)?);
    report.insert("sampled".into(), sampled_vs_grid(&spec, &file, repeat, out)?);
    // The file of the last whole run (the batched kernel's), read back.
    full_run(&spec, &file, None, Kernel::Batched)?;
    report.insert("reading".into(), reading(&file, repeat, out)?);
    report.insert("shards".into(), shards::shards_and_stop(&spec, &dir, out)?);
    let _ = std::fs::remove_dir_all(&dir);
    say!(
        out,
        "  compute only, batched / scalar     {:.2}x",
        sweeps[0].0.seconds / sweeps[1].0.seconds
    );
    say!(
        out,
        "  whole sweep, batched / scalar      {:.2}x",
        sweeps[0].1.seconds / sweeps[1].1.seconds
    );
    let one = best_of(&|| Ok(compute_only(&spec, Some(1), Kernel::Batched, 1)?))?;
    line(out, "batched, compute only, 1 thread", &one);
    say!(
        out,
        "  thread scaling, batched            {:.2}x (compute only, {threads} threads)",
        one.seconds / sweeps[1].0.seconds
    );
    top_level(report, &spec, &sweeps, &one);
    Ok(())
}

/// The same grid storing only `apex_height` (`outcomes = ["apex_height"]`): the whole sweep
/// over its compute, median of pairs in turn, as for every column stored.
fn apex_only(
    m: u64,
    k: u64,
    file: &std::path::Path,
    repeat: usize,
    out: &dyn Fn(&str),
) -> Result<Value> {
    let text = format!("outcomes = [\"apex_height\"]\n{}", large_spec(m, k));
    let spec = Spec::parse("bench", &text)?;
    let (compute, full, seconds) = in_pairs(&spec, file, Kernel::Batched, repeat.max(PAIRS))?;
    let overhead = median(&mut seconds.iter().map(|[c, f]| f / c).collect::<Vec<_>>()) - 1.0;
    let size = std::fs::metadata(file).map(|m| m.len()).unwrap_or(0);
    say!(
        out,
        "  {:<34} {:>9} designs  {:>8.3} s  ({:.1} MB parquet, writing and bookkeeping {:+.1}% of \
         the compute, median of {} pairs)",
        "batched, whole sweep, apex only",
        full.designs,
        full.seconds,
        size as f64 / 1e6,
        100.0 * overhead,
        seconds.len()
    );
    Ok(json!({
        "compute": timing(&compute), "whole_sweep": timing(&full), "parquet_bytes": size,
        "whole_over_compute": 1.0 + overhead, "pair_seconds": seconds,
    }))
}

/// The batched kernel's figures at the top level of the report, the ones a script compares first.
fn top_level(
    report: &mut Map<String, Value>,
    spec: &Spec,
    sweeps: &[(Timing, Timing)],
    one: &Timing,
) {
    report.insert("designs".into(), json!(spec.grid().len()));
    report.insert("compute_seconds".into(), json!(sweeps[1].0.seconds));
    report.insert("whole_sweep_seconds".into(), json!(sweeps[1].1.seconds));
    report.insert("batched_1_thread_compute".into(), timing(one));
    report.insert("thread_scaling_batched".into(), json!(one.seconds / sweeps[1].0.seconds));
    report.insert(
        "compute_batched_over_scalar".into(),
        json!(sweeps[0].0.seconds / sweeps[1].0.seconds),
    );
    report.insert(
        "whole_sweep_batched_over_scalar".into(),
        json!(sweeps[0].1.seconds / sweeps[1].1.seconds),
    );
}

/// A sampled sweep against the grid `grid` of the same size: a Sobol' sample of half as many
/// points over the same ranges (m2 and km geometric), crossed with both transmissions, each a
/// whole `csea sweep` with the batched kernel, in turn, best of `repeat`. Designs differ in their
/// steps, so the time per Euler step (each sweep's steps counted by a compute-only pass) compares
/// the engines' work; designs/s is given beside it.
fn sampled_vs_grid(
    grid: &Spec,
    file: &std::path::Path,
    repeat: usize,
    out: &dyn Fn(&str),
) -> Result<Value> {
    let points = grid.grid().len().div_ceil(2);
    let text = format!(
        "name = \"bench_sample\"\n[base]\nhorizon = 0.2\n[sample]\nmethod = \"sobol\"\n\
         points = {points}\nm2 = {{ from = 0.001, to = 0.1, spacing = \"geometric\" }}\n\
         km = {{ from = 0.01, to = 5.0, spacing = \"geometric\" }}\n[axes]\n\
         transmission = {{ values = [\"cvt\", \"sea\"] }}\n"
    );
    let sample = Spec::parse("bench_sample", &text)?;
    let steps =
        |spec: &Spec| -> Result<u64> { Ok(compute_only(spec, None, Kernel::Batched, 1)?.steps) };
    let (grid_steps, sample_steps) = (steps(grid)?, steps(&sample)?);
    let (mut g, mut s): (Option<Timing>, Option<Timing>) = (None, None);
    for _ in 0..repeat.max(1) {
        let a = full_run(grid, file, None, Kernel::Batched)?;
        let b = full_run(&sample, file, None, Kernel::Batched)?;
        g = Some(g.map_or(a, |x| if a.seconds < x.seconds { a } else { x }));
        s = Some(s.map_or(b, |x| if b.seconds < x.seconds { b } else { x }));
    }
    let (g, s) = (g.expect("a repeat"), s.expect("a repeat"));
    let (g, s) = (Timing { steps: grid_steps, ..g }, Timing { steps: sample_steps, ..s });
    line(out, "batched, whole sweep of the grid", &g);
    line(out, "batched, whole sweep of a Sobol' sample", &s);
    let per_step = s.ns_per_step() / g.ns_per_step();
    say!(
        out,
        "  sampled / grid                     {per_step:.3}x time per step, {:.3}x designs/s",
        s.designs_per_second() / g.designs_per_second()
    );
    Ok(json!({
        "grid": timing(&g), "sample": timing(&s),
        "sample_over_grid_time_per_step": per_step,
        "sample_over_grid_designs_per_second": s.designs_per_second() / g.designs_per_second(),
    }))
}

/// Reading a results file back, best of `repeat` each: every page checked against its CRC-32
/// alone (on the footer read), `csea info` and a cube of `v_max` with their checks and without
/// ([`PageCheck::Skip`], the same work less the check), and `csea verify` of 1,000 designs; what
/// the checks add to info and to the cube (the median over pairs of checked over unchecked, less
/// one).
fn reading(file: &std::path::Path, repeat: usize, out: &dyn Fn(&str)) -> Result<Value> {
    use csea_cube::PageCheck::{Crc, Skip};
    use csea_results::checked;
    // Milliseconds each: 20 times the repeats, every measurement of a pair taken in turn, so that
    // a drift of the machine's speed weighs on both alike; the best of each is kept.
    let runs = 20 * repeat.max(1);
    let time = |f: &dyn Fn() -> Result<()>| -> Result<f64> {
        let t0 = std::time::Instant::now();
        f()?;
        Ok(t0.elapsed().as_secs_f64())
    };
    let best = |fs: &[&dyn Fn() -> Result<()>]| -> Result<Vec<f64>> {
        let mut best = vec![f64::INFINITY; fs.len()];
        for _ in 0..runs {
            for (b, f) in best.iter_mut().zip(fs) {
                *b = b.min(time(*f)?);
            }
        }
        Ok(best)
    };
    let footer = &checked::read_footer(file)?;
    let pages = checked::pages(file, None)?;
    let check = best(&[&|| Ok(checked::pages_of(file, footer, None).map(|_| ())?)])?[0];
    // Checked against unchecked, in pairs taken back to back: the median of the pairs' ratios
    // (a drift of the machine's speed weighs on both of a pair alike), and the best of each.
    let paired = |checked: &dyn Fn() -> Result<()>, unchecked: &dyn Fn() -> Result<()>| {
        let (mut ratios, mut best) = (Vec::with_capacity(runs), [f64::INFINITY; 2]);
        for _ in 0..runs {
            let (c, u) = (time(checked)?, time(unchecked)?);
            (best[0], best[1]) = (best[0].min(c), best[1].min(u));
            ratios.push(c / u);
        }
        Ok::<_, Error>((best, median(&mut ratios) - 1.0))
    };
    let info_of = |c| move || Ok(csea_cube::info::info_with(file, c).map(|_| ())?);
    let ([info, info_unchecked], info_share) = paired(&info_of(Crc), &info_of(Skip))?;
    let cube_of = |c| move || Ok(csea_cube::Cube::open_with(file, &["v_max"], c).map(|_| ())?);
    let ([cube, cube_unchecked], cube_share) = paired(&cube_of(Crc), &cube_of(Skip))?;
    let verify = csea_commands::verify::VerifyRequest {
        path: file.to_path_buf(),
        resimulate: csea_commands::verify::Resimulate::Count(1000),
    };
    let engine = csea_results::Engine::of_build(None);
    let verify = best(&[&|| verify.run(&engine).map(|_| ())])?[0];
    say!(
        out,
        "  every page's CRC-32 checked         {:>9} pages    {:>8.4} s  ({:.2} GB/s of file)",
        pages.checked,
        check,
        std::fs::metadata(file).map_or(0.0, |m| m.len() as f64) / check / 1e9
    );
    say!(
        out,
        "  csea info                          {info:>8.4} s  ({info_unchecked:.4} s unchecked; \
         the checks add {:+.1}%, median of pairs)",
        100.0 * info_share
    );
    say!(
        out,
        "  cube of v_max                      {cube:>8.4} s  ({cube_unchecked:.4} s unchecked; \
         the check adds {:+.1}%, median of pairs)",
        100.0 * cube_share
    );
    say!(out, "  csea verify --resimulate 1000      {verify:>8.4} s");
    Ok(json!({
        "pages": pages.checked, "check_seconds": check,
        "info_seconds": info, "info_unchecked_seconds": info_unchecked,
        "cube_open_seconds": cube, "cube_open_unchecked_seconds": cube_unchecked,
        "verify_1000_seconds": verify,
        "check_share_of_info": info_share, "check_share_of_cube_open": cube_share,
    }))
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

fn tempfile_dir() -> Result<std::path::PathBuf> {
    let dir = std::env::temp_dir().join(format!("csea-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(Error::io("creating", &dir))?;
    Ok(dir)
}

/// A field of /proc/self/status in KiB (`VmRSS`, `VmHWM`), where there is one.
fn status_kib(field: &str) -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with(field))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The analysis of a sweep: `csea fit --exact` on the Fig. 5 grid, and opening a results file of
/// `designs` designs as a cube of one outcome (time, and the peak memory beyond the array).
pub fn analysis(designs: u64, out: &dyn Fn(&str)) -> Result<()> {
    use csea_study::analysis::{Request, report};
    say!(out, "csea bench --analysis on {} (csea {})", machine(), env!("CARGO_PKG_VERSION"));
    let fig5 = Spec::parse("sweeps/fig5.toml", FIG5)?;
    let outcomes = csea_sweep::execute::compute_all(&fig5, None)?;
    let cube = csea_cube::Cube::from_outcomes(&fig5, &outcomes, &["v_max"])?;
    let model = csea_fit::PolyModel::parse("poly23")?;
    let req = Request::fig5(model, csea_fit::crossover::YVar::M2);
    let t0 = std::time::Instant::now();
    let plain = report(&cube, &req)?;
    let fit_s = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let exact = report(&cube, &Request { exact: true, ..req })?;
    let exact_s = t0.elapsed().as_secs_f64();
    let e = exact.slices[0].exact.as_ref().expect("asked for");
    say!(
        out,
        "  Fig. 5 grid ({} designs): fits and grid crossover {:.3} s; --exact {:.3} s ({} edges: {} crossing points, {} jumps; largest |Δ| {:.1e} m/s)",
        fig5.grid().len(),
        fit_s,
        exact_s,
        e.edges,
        e.points.len(),
        e.jumps.len(),
        e.max_abs_delta
    );
    let _ = plain;
    if designs == 0 {
        return Ok(());
    }
    let k = 5000.min(designs.div_ceil(2)).max(1);
    let m = designs.div_ceil(2 * k).max(1);
    let spec = Spec::parse("bench", &large_spec(m, k))?;
    let dir = tempfile_dir()?;
    let file = dir.join("cube.parquet");
    let t0 = std::time::Instant::now();
    full_run(&spec, &file, None, Kernel::Batched)?;
    let sweep_s = t0.elapsed().as_secs_f64();
    drop(outcomes);
    // Reset the peak (Linux: writing 5 to clear_refs), so VmHWM is the cube's own.
    let _ = std::fs::write("/proc/self/clear_refs", "5");
    let before = status_kib("VmRSS:");
    let t0 = std::time::Instant::now();
    let cube = csea_cube::Cube::open(&file, &["v_max"])?;
    let open_s = t0.elapsed().as_secs_f64();
    let peak = status_kib("VmHWM:");
    let array_mib =
        (cube.column("v_max").map_or(0, |a| a.len() * 8) + cube.lifted.len()) as f64 / 1048576.0;
    let beyond = match (before, peak) {
        (Some(b), Some(p)) => format!("{:.0} MiB", (p - b) / 1024.0 - array_mib),
        _ => "unknown (no /proc/self/status)".into(),
    };
    say!(
        out,
        "  cube of {} designs (v_max and the lift-off mask, {:.0} MiB): opened in {:.2} s (sweep written in {:.1} s); peak resident beyond the arrays {beyond}",
        spec.grid().len(),
        array_mib,
        open_s,
        sweep_s
    );
    // What `csea fit` computes for that file: the slice analysis and the Fig. 5 report.
    let t0 = std::time::Instant::now();
    let r = report(&cube, &Request::fig5(model, csea_fit::crossover::YVar::M2))?;
    let input = csea_study::fig5::FitInput::of(&cube)?;
    let f = csea_study::fig5::fit_report(input, model, csea_fit::crossover::YVar::M2)?;
    let fit_s = t0.elapsed().as_secs_f64();
    let peak =
        status_kib("VmHWM:").map_or("unknown".to_string(), |p| format!("{:.0} MiB", p / 1024.0));
    say!(
        out,
        "  csea fit of that cube (slice analysis and the Fig. 5 report: {} fits of {} points): {:.2} s; peak resident of the process {peak}; C-SEA R² {:.6}",
        2 * (1 + 3),
        f.primary.fit_cvt.n,
        fit_s,
        r.slices[0].fit.gof_a.r2
    );
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

/// The table of a `csea bench --reproduce --json` run's main figures (markdown), as
/// `crates/sweep/benches/README.md` shows them: made from the JSON, never copied by hand
/// (`csea bench --table FILE.json`). A figure the run did not measure shows as `–`.
pub fn table(run: &Value) -> String {
    let at = |path: &str| path.split('.').try_fold(run, |v, k| v.get(k));
    let num = |path: &str| at(path).and_then(Value::as_f64);
    let show = |x: Option<f64>, f: &dyn Fn(f64) -> String| x.map_or("–".to_string(), f);
    let m = |path: &str| {
        at(path).map_or("?".to_string(), |v| v.to_string().trim_matches('"').to_string())
    };
    let stage9 = at("reproduce.stages")
        .and_then(Value::as_array)
        .and_then(|s| s.iter().find(|s| s["stage"] == 9))
        .and_then(|s| s["seconds"].as_f64());
    let rows: Vec<(&str, String)> = vec![
        (
            "Fig. 5 grid, batched, 1 thread",
            show(num("fig5.batched_1_thread.ns_per_step"), &|x| format!("{x:.2} ns/step")),
        ),
        (
            "Fig. 5 grid, batched / scalar, 1 thread",
            show(num("fig5.batched_over_scalar_1_thread"), &|x| format!("{x:.2}×")),
        ),
        (
            "divider-bound floor of a C-SEA step",
            show(num("fig5.divider_floor_ns_per_step"), &|x| format!("{x:.2} ns/step")),
        ),
        (
            "C-SEA batched step / its divider floor",
            show(num("fig5.cvt_only.batched_over_divider_floor"), &|x| format!("{x:.2}×")),
        ),
        (
            "8-knot profile / straight line, batched, in designs/s",
            show(num("fig5.knots_8_over_linear"), &|x| format!("{x:.2}×")),
        ),
        (
            "real actuator (F_lim 6 N, η 0.9) / ideal, per C-SEA step",
            show(num("fig5.real_over_ideal_per_step"), &|x| format!("{x:.2}×")),
        ),
        (
            "10^6-design sweep, batched compute, all threads",
            show(num("grid_batched.compute_seconds"), &|x| format!("{x:.3} s")),
        ),
        (
            "the whole sweep beyond its compute (median of pairs)",
            show(num("grid_batched.whole_over_compute"), &|x| {
                format!("{:+.1} %", 100.0 * (x - 1.0))
            }),
        ),
        (
            "its results file",
            show(num("grid_batched.parquet_bytes"), &|x| format!("{:.1} MB", x / 1e6)),
        ),
        (
            "the best-line map of 625 motors (max-takeoff-velocity)",
            show(num("maps.line.seconds"), &|x| format!("{x:.2} s")),
        ),
        (
            "the best-shape map of 625 motors (max-takeoff-velocity)",
            show(num("maps.shape_5_knots.seconds"), &|x| format!("{x:.2} s")),
        ),
        ("`csea reproduce`, in memory", show(num("reproduce.seconds"), &|x| format!("{x:.1} s"))),
        (
            "of it, the best-shape section by max-height (stage 9)",
            show(stage9, &|x| format!("{x:.2} s")),
        ),
    ];
    let mut s = format!(
        "{}, {} threads (csea {}; batched kernel: {}, {} lanes)\n\n| measurement | figure |\n|---|---|\n",
        m("machine.cpu"),
        m("machine.threads"),
        m("machine.csea"),
        m("machine.simd"),
        m("machine.lanes")
    );
    for (label, figure) in rows {
        s += &format!("| {label} | {figure} |\n");
    }
    s
}
