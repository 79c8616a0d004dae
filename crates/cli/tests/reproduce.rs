//! `csea reproduce`: every file is written, the figures decode and are not blank, and REPORT.md's
//! numbers are the ones the library computes.

mod layout;

use std::path::Path;

use assert_cmd::Command;
use csea_study::table1::table1_comparison;
use serde_json::Value;

const FILES: &[&str] = &[
    "REPORT.md",
    "table1.json",
    "fig2.png",
    "fig2.svg",
    "fig2_kinematic_r9.9.parquet",
    "fig2_kinematic_rcrit.parquet",
    "fig3.png",
    "fig3.svg",
    "fig3_trace_cvt.parquet",
    "fig3_trace_sea.parquet",
    "fig4.png",
    "fig4.svg",
    "fig4_trace_cvt.parquet",
    "fig4_trace_sea.parquet",
    "fig5.parquet",
    "fit.json",
    "fig5.png",
    "fig5.svg",
    "optimum.parquet",
    "optimum_equal_stroke.parquet",
    "optimum_maps.png",
    "optimum_maps.svg",
    "optimum_shape.parquet",
    "best_shapes.png",
    "best_shapes.svg",
    "pareto_sim2.csv",
    "pareto_sim2.png",
    "pareto_sim2.svg",
    "crossover_spring_map.png",
    "crossover_spring_family.png",
    "crossover_body_mass_map.png",
    "crossover_body_mass_family.svg",
    "crossover_stroke_map.png",
    "crossover_stroke_family.svg",
    "crossover_efficiency_map.png",
    "crossover_efficiency_family.png",
    "crossover_force_limit_map.png",
    "crossover_force_limit_family.svg",
    "sensitivity.parquet",
    "sensitivity.json",
    "sensitivity.png",
    "sensitivity.svg",
    "breakeven_efficiency.png",
];

/// Each figure of `csea reproduce`: its smallest size, the texts it must show (titles, axis titles
/// with units, legend entries, slice titles with units), and how many legend entries the layout
/// check must find (and keep clear of the data lines).
/// A figure's name, smallest size, texts and legend entries.
type FigureCheck = (&'static str, (u32, u32), &'static [&'static str], usize);

const FIGURES: &[FigureCheck] = &[
    (
        "fig2",
        (1600, 950),
        &[
            "Fig. 2",
            "R = 9.9",
            "R = R_crit",
            "x_in [m]",
            "F_in [N]",
            "MA [-]",
            "x_out [m]",
            "F_out [N]",
        ],
        4,
    ),
    (
        "fig3",
        (1600, 950),
        &[
            "Fig. 3",
            "C-SEA",
            "lift-off SEA",
            "time [s]",
            "output force F_out [N]",
            "body velocity [m/s]",
        ],
        8,
    ),
    (
        "fig4",
        (1600, 950),
        &[
            "Fig. 4",
            "C-SEA",
            "lift-off C-SEA",
            "input (spring) force F_in [N]",
            "end-effector velocity [m/s]",
        ],
        8,
    ),
    (
        "fig5",
        (1600, 1000),
        &[
            "km [N·s/m]",
            "log10 m2 [kg]",
            "v_max [m/s]",
            "m2 [kg] (log scale)",
            "paper's red line",
            "crossover, poly23 fits",
            "Δ v_max [m/s]",
        ],
        3,
    ),
    (
        "fig5_euler_error",
        (1200, 600),
        &["km [N·s/m]", "m2 [kg] (log scale)", "log10 |v_max error| [m/s]", "no lift-off"],
        0,
    ),
    (
        "optimum_maps",
        (1200, 900),
        &["optimal G0", "optimal R", "R [1/m]", "G0 [-]", "Δapex_height [m]", "over the SEA"],
        0,
    ),
    (
        "best_shapes",
        (1600, 600),
        &[
            "x_in = x_max",
            "Gr [-]",
            "x_in [m]",
            "x_out [m]",
            "best shape",
            "best line",
            "paper's line",
            "Δapex_height [m]",
        ],
        6,
    ),
    (
        "pareto_sim2",
        (1000, 800),
        &["v_liftoff [m/s]", "peak output force [N]", "Pareto front", "paper's CVT", "SEA"],
        0,
    ),
    (
        "crossover_spring_map",
        (1600, 1000),
        &["spring_k = 30 N/m", "spring_k = 75 N/m", "km [N·s/m]", "m2 [kg] (log scale)", "[m/s]"],
        0,
    ),
    (
        "crossover_body_mass_map",
        (1600, 1000),
        &["body_mass = 0.05 kg", "body_mass = 0.2 kg", "km [N·s/m]"],
        0,
    ),
    ("crossover_stroke_map", (1200, 1000), &["stroke = 0.1 m", "stroke = 0.3 m", "km [N·s/m]"], 0),
    ("crossover_spring_family", (1000, 800), &["spring_k [N/m]", "km [N·s/m]"], 0),
    ("crossover_body_mass_family", (1000, 800), &["body_mass [kg]", "m2 [kg] (log scale)"], 0),
    ("crossover_stroke_family", (1000, 800), &["stroke [m]"], 0),
    (
        "crossover_efficiency_map",
        (1600, 1000),
        &["cvt_efficiency = 0.85", "cvt_efficiency = 1", "km [N·s/m]"],
        0,
    ),
    ("crossover_efficiency_family", (1000, 800), &["cvt_efficiency"], 0),
    (
        "crossover_force_limit_map",
        (1400, 1000),
        &["force_limit = inf N", "force_limit = 5.886 N"],
        0,
    ),
    ("crossover_force_limit_family", (1000, 800), &["force_limit [N]"], 0),
    ("breakeven_efficiency", (800, 500), &["break-even η [–]", "km [N·s/m]", "m2 [kg]"], 0),
    (
        "sensitivity",
        (1600, 600),
        &["C-SEA", "SEA", "Δ = C-SEA − SEA", "stall_force", "Sobol' index [–]", "ST (total)"],
        0,
    ),
];

/// Decodes a PNG and returns (width, height, distinct colours, share of non-white pixels).
fn png_stats(path: &Path) -> (u32, u32, usize, f64) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let bytes = &buf[..info.buffer_size()];
    let channels = info.color_type.samples();
    let mut colours = std::collections::HashSet::new();
    let mut ink = 0usize;
    let pixels = bytes.chunks(channels);
    let n = pixels.len();
    for p in pixels {
        colours.insert(p.to_vec());
        if p.iter().take(3).any(|&c| c < 250) {
            ink += 1;
        }
    }
    (info.width, info.height, colours.len(), ink as f64 / n as f64)
}

#[test]
fn reproduce_writes_every_file_with_the_librarys_numbers() {
    // Run from a directory without the repository's sweep files: the defaults are the shipped
    // files compiled into the binary, so the main command runs from anywhere.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let o = Command::cargo_bin("csea")
        .unwrap()
        .current_dir(dir.path())
        .arg("reproduce")
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stages = String::from_utf8_lossy(&o.stderr);
    assert!(stages.contains("[13/13"), "progress per stage: {stages}");

    for f in FILES {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    for f in [
        "fig2.png",
        "fig3.png",
        "fig4.png",
        "fig5.png",
        "fig5_euler_error.png",
        "optimum_maps.png",
        "best_shapes.png",
        "pareto_sim2.png",
        "crossover_spring_family.png",
        "crossover_body_mass_family.png",
        "sensitivity.png",
    ] {
        let (w, h, colours, ink) = png_stats(&out.join(f));
        assert!(w >= 1000 && h >= 600, "{f}: {w}×{h}");
        assert!(colours > 20, "{f}: only {colours} colours");
        assert!(ink > 0.02, "{f}: {:.1}% drawn", 100.0 * ink);
    }
    // Every figure reads: its size, its texts, no text over another or off the canvas, and every
    // legend entry clear of the data.
    for &(name, min, texts, legend) in FIGURES {
        let svg = layout::check(&out, name, min, texts);
        assert!(svg.legend().len() >= legend, "{name}: {} legend entries", svg.legend().len());
    }

    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    // Table I, Simulation 2 and the claims are pinned by the report's snapshot
    // (crates/report/tests/paper.rs): here, one row per comparison the library makes.
    let table1 = report.split("## Table I").nth(1).unwrap().split("\n## ").next().unwrap();
    for r in table1_comparison(1e-4).unwrap() {
        let row = format!("| {} | {} | {} |", r.case, r.quantity, r.unit);
        assert_eq!(table1.matches(&row).count(), 1, "{row}");
    }
    for f in ["fig2.png", "fig3.png", "fig4.png", "fig5.png", "optimum_maps.png", "pareto_sim2.png"]
    {
        assert!(report.contains(&format!("]({f})")), "{f} inline");
    }
    // The best-CVT section: never worse than the paper's CVT at any motor of the map.
    assert!(report.contains("worse than the paper's at 0 motors"), "best CVT vs the paper's");
    // The best-shape section: never worse than the best line (up to the search's rounding).
    let shape = report.split("## Beyond the paper: the best CVT shape").nth(1).expect("section");
    let line =
        shape.lines().find(|l| l.starts_with("- Gain in apex height over the best line")).unwrap();
    let min: f64 = line.split("min ").nth(1).unwrap().split(',').next().unwrap().parse().unwrap();
    assert!(min >= -1e-4, "{line}");
    assert!(report.contains("](best_shapes.png)"));
    // What matters for the jump: the indices `csea sensitivity` computes from the section's own
    // results file, to the bit.
    assert!(report.contains("](sensitivity.png)"));
    let o = Command::cargo_bin("csea")
        .unwrap()
        .arg("sensitivity")
        .arg(out.join("sensitivity.parquet"))
        .args(["--z", "v_liftoff", "--compare", "transmission=cvt,sea", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cli: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let section: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sensitivity.json")).unwrap())
            .unwrap();
    for (k, label) in ["transmission = cvt", "transmission = sea", "Δ cvt − sea"].iter().enumerate()
    {
        let a = cli["analyses"].as_array().unwrap().iter().find(|a| a["series"] == *label).unwrap();
        for index in ["s1", "st", "s1_conf", "st_conf", "s2"] {
            assert_eq!(
                a["indices"][index], section["series"][k]["indices"][index],
                "{label} {index}"
            );
        }
    }
    // What a real build changes: the break-even efficiency and the SEA's best spring are what
    // `csea breakeven` and `csea optimize --vary` give, to the printed digits.
    let command = |args: &[&str]| -> serde_json::Value {
        let o = Command::cargo_bin("csea").unwrap().args(args).arg("--json").output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let tie = command(&["breakeven", "--km", "2", "--param", "cvt_efficiency", "--range", "0.5:1"]);
    let printed = format!("`cvt_efficiency` = {:.6} –", tie["value"].as_f64().unwrap());
    assert!(report.contains(&printed), "{printed}");
    let sea = command(&["optimize", "--transmission", "sea", "--km", "2", "--vary", "spring_k"]);
    let row = format!(
        "| SEA, its best spring | {:.2} | - | {:.4} |",
        sea["vary"][0]["value"].as_f64().unwrap(),
        sea["value"].as_f64().unwrap()
    );
    assert!(report.contains(&row), "{row}");
    // Without --z it analyses the apex height, as fit and map do.
    let o = Command::cargo_bin("csea")
        .unwrap()
        .arg("sensitivity")
        .arg(out.join("sensitivity.parquet"))
        .arg("--json")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let default: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(default["z"], "apex_height");
    // The crossover: what `csea fit` computes from the same results.
    let fit = Command::cargo_bin("csea")
        .unwrap()
        .arg("fit")
        .arg(out.join("fig5.parquet"))
        .args(["--z", "v_max", "--json"])
        .output()
        .unwrap();
    let fit: Value = serde_json::from_slice(&fit.stdout).unwrap();
    for method in ["from_grid", "from_fit", "paper"] {
        let share = fit["primary"][method]["csea_wins_share"].as_f64().unwrap();
        assert!(report.contains(&format!("{:.1} % |", 100.0 * share)), "{method} share {share}");
    }
    let verdict = fit["verdict"].as_str().unwrap();
    assert!(report.contains(verdict), "the verdict");
    assert!(
        report.contains("csea 0.1.0")
            || report.contains(&format!("csea {}", env!("CARGO_PKG_VERSION")))
    );
}
