//! `csea bench --json`: every figure the report prints, as one JSON object a script can compare.

use assert_cmd::Command;
use serde_json::Value;

#[test]
fn bench_json_holds_the_figures_the_report_prints() {
    let out = Command::cargo_bin("csea")
        .unwrap()
        .args(["bench", "--json", "--designs", "20000", "--repeat", "1", "--reproduce"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = String::from_utf8(out.stderr).unwrap();
    let j: Value = serde_json::from_slice(&out.stdout).expect("stdout is one JSON object");
    let num = |v: &Value| v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"));
    assert!(report.contains(j["machine"]["cpu"].as_str().unwrap()), "the CPU is printed");
    // The 20,000-design grid (2 × 10 × 1000 of the Fig. 5 ranges): both headline figures (timed
    // apart, so on a loaded machine either may come out longer; no wall-clock order asserted).
    assert_eq!(j["designs"], 20_000);
    let (compute, whole) = (num(&j["compute_seconds"]), num(&j["whole_sweep_seconds"]));
    assert!(compute > 0.0 && whole > 0.0, "compute {compute} s, whole {whole} s");
    assert_eq!(j["grid_batched"]["compute_seconds"], j["compute_seconds"]);
    // The whole sweep's overhead over its compute: the median of the pairs' ratios (at least 11
    // pairs of the batched kernel), as the report prints it.
    let g = &j["grid_batched"];
    let mut pairs: Vec<f64> = g["pair_ratios"].as_array().unwrap().iter().map(num).collect();
    assert_eq!(pairs.len() as u64, g["pairs"].as_u64().unwrap());
    assert!(pairs.len() >= 11 && pairs.iter().all(|&r| r > 0.0), "{pairs:?}");
    pairs.sort_by(f64::total_cmp);
    let median = pairs[pairs.len() / 2];
    assert!((num(&g["whole_over_compute"]) - median).abs() < 1e-12);
    // And in seconds: the median of the pairs' differences, whole less compute.
    let seconds: Vec<[f64; 2]> =
        g["pair_seconds"].as_array().unwrap().iter().map(|p| [num(&p[0]), num(&p[1])]).collect();
    assert_eq!(seconds.len(), pairs.len());
    for (r, [c, f]) in g["pair_ratios"].as_array().unwrap().iter().zip(&seconds) {
        assert!((num(r) - f / c).abs() < 1e-12, "a pair's ratio is its seconds' ratio");
    }
    let mut extra: Vec<f64> = seconds.iter().map(|[c, f]| f - c).collect();
    extra.sort_by(f64::total_cmp);
    let extra = extra[extra.len() / 2];
    assert!((num(&g["whole_minus_compute_seconds"]) - extra).abs() < 1e-12);
    let printed = format!(
        "{:+.1}% of the compute, median of {} pairs; {:+.0} ms)",
        100.0 * (median - 1.0),
        pairs.len(),
        1e3 * extra
    );
    assert!(report.contains(&printed), "{printed}");
    // Storing apex_height alone writes a smaller file than storing every outcome.
    let apex = &j["apex_only"];
    assert!(num(&apex["parquet_bytes"]) < num(&g["parquet_bytes"]), "{apex}");
    assert!(num(&apex["whole_over_compute"]) > 0.0, "{apex}");
    // Two shards and their merge, and a run asked to stop (None if it finished first).
    let sh = &j["shards"];
    let share = num(&sh["merge_seconds"]) / num(&sh["shards_seconds"]);
    assert!((num(&sh["merge_over_shards"]) - share).abs() < 1e-12);
    assert!(report.contains(&format!("({:.1}% of the shards' time)", 100.0 * share)));
    assert!(sh["stop_latency_seconds"].is_null() || num(&sh["stop_latency_seconds"]) >= 0.0);
    // A sampled sweep beside the grid of the same size: its ratios are those of the timings.
    let sampled = &j["sampled"];
    let per_step = num(&sampled["sample"]["ns_per_step"]) / num(&sampled["grid"]["ns_per_step"]);
    assert!((num(&sampled["sample_over_grid_time_per_step"]) - per_step).abs() < 1e-12);
    assert_eq!(sampled["sample"]["designs"], sampled["grid"]["designs"]);
    assert!(report.contains(&format!("sampled / grid                     {per_step:.3}x")));
    // What the page checks add to `csea info` and to a cube (the median over pairs of checked
    // over unchecked, less one), as the report prints it, beside the best of each.
    let r = &j["reading"];
    for (share, with, without) in [
        ("check_share_of_info", "info_seconds", "info_unchecked_seconds"),
        ("check_share_of_cube_open", "cube_open_seconds", "cube_open_unchecked_seconds"),
    ] {
        let x = num(&r[share]);
        assert!(x > -1.0 && num(&r[with]) > 0.0 && num(&r[without]) > 0.0, "{share}");
        assert!(report.contains(&format!("{:+.1}%, median of pairs)", 100.0 * x)), "{share}");
    }
    // Ratios are the ratios of the timings they name, and the report prints them as it rounds.
    let fig5 = &j["fig5"];
    let rate = |k: &str| num(&fig5[k]["designs_per_second"]);
    let ratio = rate("batched_1_thread") / rate("scalar_1_thread");
    assert!((num(&fig5["batched_over_scalar_1_thread"]) - ratio).abs() < 1e-12);
    assert!(report.contains(&format!("batched / scalar, 1 thread         {ratio:.2}x")));
    let over = num(&fig5["cvt_only"]["batched_over_divider_floor"]);
    let floor = num(&fig5["divider_floor_ns_per_step"]);
    let step = num(&fig5["cvt_only"]["batched_1_thread"]["ns_per_step"]);
    assert!((over - step / floor).abs() < 1e-12 && floor > 0.0);
    assert!(report.contains(&format!("C-SEA batched step / divider floor {over:.2}x")));
    let real = num(&fig5["cvt_real_actuator_batched_1_thread"]["ns_per_step"]);
    assert!(real > 0.0 && num(&fig5["real_over_ideal_per_step"]) > 0.0);
    for k in ["thread_scaling_batched", "thread_scaling_scalar", "knots_8_over_linear"] {
        assert!(num(&fig5[k]) > 0.0, "{k}");
    }
    // `csea reproduce`'s stages: all thirteen, in order, their seconds summing to the total.
    let stages = j["reproduce"]["stages"].as_array().unwrap();
    let n: Vec<u64> = stages.iter().map(|s| s["stage"].as_u64().unwrap()).collect();
    assert_eq!(n, (1..=13).collect::<Vec<u64>>());
    let sum: f64 = stages.iter().map(|s| num(&s["seconds"])).sum();
    assert!((sum - num(&j["reproduce"]["seconds"])).abs() < 0.01 * sum.max(1.0), "{sum}");
    assert!(stages.iter().all(|s| num(&s["seconds"]) >= 0.0));
    // The maps of every motor of `sweeps/fig5_optimize.toml`: no best line or shape below the
    // previous search's (the bench crate's `data/fig5_optimize_previous.csv`) by more than
    // 1e-4 m/s, as the report prints it.
    let maps = &j["maps"];
    assert_eq!(maps["motors"], 625);
    for (k, what) in [("line", "line "), ("shape_5_knots", "shape")] {
        let m = &maps[k];
        assert!(num(&m["seconds"]) > 0.0, "{k}: {m}");
        assert_eq!(m["below_previous_by_1e-4"], 0, "{k}: {m}");
        let least = num(&m["least_over_previous"]);
        assert!(least >= -1e-4, "{k}: {m}");
        assert!(report.contains(&format!("best {what} map")), "{k}: {report}");
        assert!(report.contains(&format!("previous search's {least:+.1e} m/s, 0 below")), "{k}");
    }
    // The optimisers: strokes/s is strokes over seconds, and the report prints the strokes.
    for k in ["line_1_thread", "shape_5_knots_1_thread"] {
        let o = &j["optimizers"][k];
        let (s, n) = (num(&o["seconds"]), num(&o["strokes"]));
        assert!(s > 0.0 && n >= 2.0, "{k}: {o}");
        assert!((num(&o["strokes_per_second"]) - n / s).abs() < 1e-6 * n / s, "{k}");
        assert!(report.contains(&format!("{n:>6} strokes")), "{k}: {report}");
    }
}

/// benches/README's table of figures is `csea bench --table` of the committed run's JSON
/// (`crates/sweep/benches/bench.json`, written by `csea bench --reproduce --json`): made from one
/// run, never copied by hand; every row of the table holds a figure of that run.
#[test]
fn the_benches_readme_table_is_the_committed_runs() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let json = root.join("crates/sweep/benches/bench.json");
    let out = Command::cargo_bin("csea").unwrap().args(["bench", "--table"]).arg(&json).output();
    let out = out.unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8(out.stdout).unwrap();
    let run: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(table.starts_with(run["machine"]["cpu"].as_str().unwrap()), "{table}");
    assert!(!table.contains("| – |"), "a figure the committed run lacks:\n{table}");
    let readme = std::fs::read_to_string(root.join("crates/sweep/benches/README.md")).unwrap();
    assert!(readme.contains(&table), "crates/sweep/benches/README.md should hold:\n{table}");
}
