//! `csea fit` on a 4-axis sweep (spring_k × transmission × m2 × km): one analysis per spring, the
//! grid's shares against an independent count straight from the parquet rows (arrow-rs), and the
//! `--exact` crossover points checked as roots of Δ with an independent integrator (the Euler
//! scheme at a fine step, within that step's own error).

mod layout;

use std::collections::BTreeMap;
use std::path::Path;

use assert_cmd::Command;
use csea_dynamics::{Params, Transmission, simulate};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use serde_json::Value;

const SPEC: &str = r#"name = "springs"
[base]
horizon = 0.2
[axes]
spring_k = { values = [35.0, 49.05, 65.0] }
transmission = { values = ["cvt", "sea"] }
m2 = { spacing = "geometric", from = 0.002, to = 0.1, points = 8 }
km = { spacing = "linear", from = 0.0, to = 3.0, points = 9 }
"#;

/// The sweep's km cell [N·s/m].
const KM_CELL: f64 = 3.0 / 8.0;

fn csea() -> Command {
    Command::cargo_bin("csea").unwrap()
}

fn sweep(dir: &Path) -> std::path::PathBuf {
    let spec = dir.join("springs.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let out = dir.join("springs.parquet");
    csea().arg("sweep").arg(&spec).arg("--out").arg(&out).arg("--quiet").assert().success();
    out
}

/// `csea fit --json` of v_max (Fig. 5's outcome), or of the `--z` that `extra` names.
fn fit_json(path: &Path, extra: &[&str]) -> Value {
    let z: &[&str] = if extra.contains(&"--z") { &[] } else { &["--z", "v_max"] };
    let o = csea().arg("fit").arg(path).arg("--json").args(z).args(extra).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// (spring_k, m2, km) → (v_max of cvt, of sea), None without lift-off, read row by row.
type Rows = BTreeMap<(u64, u64, u64), [Option<f64>; 2]>;

fn rows(path: &Path) -> Rows {
    let reader = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut out: Rows = BTreeMap::new();
    for row in reader.get_row_iter(None).unwrap() {
        let row = row.unwrap();
        let mut get = BTreeMap::new();
        for (name, field) in row.get_column_iter() {
            get.insert(name.clone(), field.clone());
        }
        let num = |k: &str| match &get[k] {
            Field::Double(x) => Some(*x),
            Field::Null => None,
            other => panic!("{k}: {other:?}"),
        };
        let key = (
            num("spring_k").unwrap().to_bits(),
            num("m2").unwrap().to_bits(),
            num("km").unwrap().to_bits(),
        );
        let t = match &get["transmission"] {
            Field::Str(s) => usize::from(s == "sea"),
            other => panic!("{other:?}"),
        };
        out.entry(key).or_default()[t] = num("v_max");
    }
    out
}

#[test]
fn every_spring_is_a_slice_and_its_share_is_the_rows_own() {
    let dir = tempfile::tempdir().unwrap();
    let results = sweep(dir.path());
    let r = fit_json(&results, &[]);
    assert_eq!((r["x"].as_str(), r["y"].as_str()), (Some("km"), Some("m2")));
    assert_eq!(r["compare"]["axis"], "transmission");
    let slices = r["slices"].as_array().unwrap();
    assert_eq!(slices.len(), 3);
    assert!(r.get("primary").is_none(), "not Fig. 5-shaped: no paper comparison");
    let rows = rows(&results);
    for (s, k) in slices.iter().zip([35.0f64, 49.05, 65.0]) {
        assert_eq!(s["at"]["spring_k"].as_f64(), Some(k));
        let (mut points, mut both, mut wins) = (0, 0, 0);
        for ((sk, _, _), [a, b]) in &rows {
            if f64::from_bits(*sk) == k {
                points += 1;
                both += usize::from(a.is_some() && b.is_some());
                wins += usize::from(matches!((a, b), (Some(a), Some(b)) if a - b > 0.0));
            }
        }
        assert_eq!(points, 72);
        // The share is over the designs where both strokes lift off; the rest are counted apart.
        let d = &s["designs"];
        assert_eq!(d["both"].as_u64(), Some(both as u64), "spring {k}");
        let apart =
            ["only_a", "only_b", "neither"].map(|c| d[c].as_u64().unwrap()).iter().sum::<u64>();
        assert_eq!(apart as usize, points - both, "spring {k}");
        let share = s["grid"]["share_a"].as_f64().unwrap();
        assert!(
            (share - wins as f64 / both as f64).abs() < 1e-12,
            "spring {k}: {share} vs {wins}/{both}"
        );
        assert!(!s["grid"]["polylines"].as_array().unwrap().is_empty(), "spring {k}: a crossover");
        for g in ["gof_a", "gof_b"] {
            let r2 = s["fit"][g]["r2"].as_f64().unwrap();
            assert!(r2 > 0.0 && r2 <= 1.0, "spring {k}: {g} R² {r2}");
        }
    }
    // A stiffer spring stores more energy at the same stroke: the shares differ between slices.
    let shares: Vec<f64> = slices.iter().map(|s| s["grid"]["share_a"].as_f64().unwrap()).collect();
    assert!(shares[0] != shares[2], "{shares:?}");
}

#[test]
fn exact_crossover_points_are_roots_of_delta_for_the_euler_scheme() {
    let dir = tempfile::tempdir().unwrap();
    let results = sweep(dir.path());
    let r = fit_json(&results, &["--exact"]);
    let v = |p: Params| simulate(&p.validate().unwrap()).lift_off.map(|l| l.v_max);
    let m2_ratio = 50f64.powf(1.0 / 7.0);
    let m2_points: Vec<f64> = (0..8).map(|i| 0.002 * 50f64.powf(i as f64 / 7.0)).collect();
    let mut checked = 0;
    for (s, k) in r["slices"].as_array().unwrap().iter().zip([35.0, 49.05, 65.0]) {
        let e = &s["exact"];
        let points = e["points"].as_array().unwrap();
        assert!(!points.is_empty(), "spring {k}");
        assert!(e["max_abs_delta"].as_f64().unwrap() < 1e-6, "{e}");
        for p in points.iter().take(6) {
            let (km, m2) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
            let delta = |km: f64, m2: f64| {
                let at = |transmission| Params {
                    transmission,
                    km,
                    m2,
                    spring_k: k,
                    horizon: 0.2,
                    dt: 1e-6,
                    ..Params::default()
                };
                Some(v(at(Transmission::Cvt))? - v(at(Transmission::Sea))?)
            };
            // The edge the point lies on: along km where m2 is a grid value, else along m2. A
            // step of 2 % of that cell each way must bracket a root of the Euler Δ (its step
            // error at dt = 1e-6 is about 1e-5 m/s, far below Δ's change over the step).
            let on_m2_node = m2_points.iter().any(|g| (g / m2 - 1.0).abs() < 1e-12);
            let (lo, hi) = if on_m2_node {
                (
                    delta((km - 0.02 * KM_CELL).max(0.0), m2),
                    delta((km + 0.02 * KM_CELL).min(3.0), m2),
                )
            } else {
                (delta(km, m2 / m2_ratio.powf(0.02)), delta(km, m2 * m2_ratio.powf(0.02)))
            };
            let (Some(lo), Some(hi), Some(at)) = (lo, hi, delta(km, m2)) else { continue };
            assert!(lo * hi <= 0.0, "({km}, {m2}) at k = {k}: Δ {lo:e} .. {hi:e} brackets no root");
            assert!(at.abs() < 1e-4, "({km}, {m2}) at k = {k}: Euler Δ {at:e}");
            checked += 1;
        }
    }
    assert!(checked >= 6, "{checked} points checked");
}

#[test]
fn bad_requests_exit_2_naming_what_there_is() {
    let dir = tempfile::tempdir().unwrap();
    let results = sweep(dir.path());
    for (args, words) in [
        (&["--x", "stroke"][..], &["no axis `stroke`", "spring_k, transmission, m2, km"][..]),
        (&["--x", "m2"][..], &["two different axes"][..]),
        (&["--x", "transmission"][..], &["categorical"][..]),
        (&["--compare", "transmission=cvt,gearbox"][..], &["`gearbox`", "cvt, sea"][..]),
        (&["--compare", "transmission"][..], &["AXIS=A,B"][..]),
    ] {
        let o = csea().arg("fit").arg(&results).args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let msg = String::from_utf8_lossy(&o.stderr);
        for w in words {
            assert!(msg.contains(w), "{args:?}: `{w}` not in {msg}");
        }
    }
    let tiny = dir.path().join("tiny.toml");
    std::fs::write(&tiny, "name = \"tiny\"\n[axes]\ntransmission = { values = [\"cvt\", \"sea\"] }\nm2 = { values = [0.01, 0.02, 0.03] }\nkm = { values = [0.0, 1.0, 2.0] }\n").unwrap();
    let tiny_out = dir.path().join("tiny.parquet");
    csea().arg("sweep").arg(&tiny).arg("--out").arg(&tiny_out).arg("--quiet").assert().success();
    let o = csea().arg("fit").arg(&tiny_out).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(msg.contains("9 terms") && msg.contains("9 points"), "{msg}");
    // Another axis compared: two springs, C-SEA and SEA each a slice.
    let r = fit_json(&results, &["--compare", "spring_k=35,65"]);
    let slices = r["slices"].as_array().unwrap();
    assert_eq!(slices.len(), 2);
    assert_eq!(slices[1]["at"]["transmission"], "sea");
}

/// (width, height, distinct colours, share of non-white pixels) of a PNG.
fn png_stats(path: &Path) -> (u32, u32, usize, f64) {
    let mut reader = png::Decoder::new(std::fs::File::open(path).unwrap()).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let px: Vec<&[u8]> = buf[..info.buffer_size()].chunks(info.color_type.samples()).collect();
    let colours: std::collections::HashSet<&[u8]> = px.iter().copied().collect();
    let ink = px.iter().filter(|p| p.iter().take(3).any(|&c| c < 250)).count();
    (info.width, info.height, colours.len(), ink as f64 / px.len() as f64)
}

#[test]
fn map_draws_any_outcome_and_the_crossover_family() {
    let dir = tempfile::tempdir().unwrap();
    let results = sweep(dir.path());
    for (z, compare) in [("v_max", true), ("t_liftoff", false), ("peak_output_force", false)] {
        let out = dir.path().join(z);
        let mut cmd = csea();
        cmd.arg("map").arg(&results).args(["--z", z, "--out"]).arg(&out);
        if compare {
            cmd.args(["--compare", "transmission=cvt,sea"]);
        }
        let o = cmd.output().unwrap();
        assert!(o.status.success(), "{z}: {}", String::from_utf8_lossy(&o.stderr));
        let mut figures = vec!["map.png"];
        if compare {
            figures.push("family.png");
        }
        for f in figures {
            let (w, h, colours, ink) = png_stats(&out.join(f));
            assert!(w >= 1000 && h >= 800, "{z} {f}: {w}×{h}");
            assert!(
                colours > 20 && ink > 0.05,
                "{z} {f}: {colours} colours, {:.0}% ink",
                100.0 * ink
            );
            let svg = std::fs::read_to_string(out.join(f).with_extension("svg")).unwrap();
            assert!(svg.starts_with("<svg") && svg.contains("<text"), "{z} {f}");
        }
        assert_eq!(out.join("family.png").exists(), compare);
    }
    for (args, words) in [
        (&["--z", "speed"][..], &["no numeric column `speed`", "v_max, t_liftoff"][..]),
        (&["--x", "gravity"][..], &["no axis `gravity`", "spring_k, transmission, m2, km"][..]),
        (&["--by", "m2"][..], &["--by m2"][..]),
    ] {
        let o = csea()
            .arg("map")
            .arg(&results)
            .args(args)
            .arg("--out")
            .arg(dir.path().join("bad"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let msg = String::from_utf8_lossy(&o.stderr);
        for w in words {
            assert!(msg.contains(w), "{args:?}: `{w}` not in {msg}");
        }
        assert!(!dir.path().join("bad").exists(), "nothing written");
    }
}

/// `csea map`'s figures read: slice titles with units, one colour bar (`--scale shared`) or one
/// per panel (`--scale per-panel`) and the figure sized for it, a single-panel map whose title and
/// colour bar fit, and the layout checks (no text over another or off the canvas) on each.
#[test]
fn maps_read_with_a_shared_scale_a_scale_per_panel_and_a_single_panel() {
    let dir = tempfile::tempdir().unwrap();
    let results = sweep(dir.path());
    let label = "Δ v_max = v_max(transmission=cvt) − v_max(transmission=sea) [m/s]";
    let slices = ["spring_k = 35 N/m", "spring_k = 49.05 N/m", "spring_k = 65 N/m"];
    let texts = [&slices[..], &["km [N·s/m]", "m2 [kg] (log scale)", label]].concat();
    for (scale, bars) in [("shared", 1), ("per-panel", 3)] {
        let out = dir.path().join(scale);
        csea()
            .arg("map")
            .arg(&results)
            .args(["--z", "v_max", "--compare", "transmission=cvt,sea", "--scale", scale, "--out"])
            .arg(&out)
            .assert()
            .success();
        let svg = layout::check(&out, "map", (1000, 800), &texts);
        assert_eq!(svg.texts.iter().filter(|t| t.content == label).count(), bars, "{scale}");
        // Three panels in a 2 × 2 grid of 620 × 520 pixels, with one colour bar strip of 190
        // pixels or one beside each panel of a row.
        let strips = if bars == 1 { 1.0 } else { 2.0 };
        assert_eq!(
            (svg.width, svg.height),
            (40.0 + 2.0 * 620.0 + strips * 190.0, 80.0 + 2.0 * 520.0)
        );
        layout::check(&out, "family", (1000, 800), &["spring_k [N/m]", "km [N·s/m]"]);
    }
    // One slice: a single panel, its title and colour bar inside the figure.
    let spec = dir.path().join("one.toml");
    std::fs::write(&spec, SPEC.replace("values = [35.0, 49.05, 65.0]", "values = [49.05]"))
        .unwrap();
    let one = dir.path().join("one.parquet");
    csea().arg("sweep").arg(&spec).arg("--out").arg(&one).arg("--quiet").assert().success();
    let out = dir.path().join("one");
    csea()
        .arg("map")
        .arg(&one)
        .args(["--z", "v_max", "--compare", "transmission=cvt,sea", "--out"])
        .arg(&out)
        .assert()
        .success();
    let svg = layout::check(&out, "map", (800, 500), &["spring_k = 49.05 N/m", label, "Δ v_max"]);
    assert_eq!((svg.width, svg.height), (40.0 + 620.0 + 190.0, 80.0 + 520.0));
    let bad = csea()
        .arg("map")
        .arg(&one)
        .args(["--scale", "both", "--out"])
        .arg(dir.path().join("bad"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("per-panel"));
}

/// Beyond 12 slices, each slice's file is named by its slice axes' values; `--at` draws only the
/// slice it names, and refuses an axis that is not a slice axis or a value it does not have,
/// listing what there is.
#[test]
fn many_slices_are_named_by_their_values_and_at_draws_one() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("slices.toml");
    let text = "name = \"slices\"\n[base]\nhorizon = 0.3\n[axes]\n\
                m2 = { values = [0.005, 0.01, 0.02] }\nkm = { values = [1.0, 2.0, 3.0] }\n\
                stroke = { spacing = \"linear\", from = 0.1, to = 0.19, points = 13 }\n";
    std::fs::write(&spec, text).unwrap();
    let results = dir.path().join("slices.parquet");
    csea().arg("sweep").arg(&spec).arg("--out").arg(&results).arg("--quiet").assert().success();
    let out = dir.path().join("all");
    csea().arg("map").arg(&results).arg("--out").arg(&out).assert().success();
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".png"))
        .collect();
    names.sort();
    assert_eq!(names.len(), 13);
    // The grid's 0.1 + 0.0075 shown as 0.1075 (not 0.10750000000000001).
    assert_eq!(&names[..2], ["map-000_stroke-0.1.png", "map-001_stroke-0.1075.png"]);
    assert_eq!(names[12], "map-012_stroke-0.19.png");
    let one = dir.path().join("one");
    csea()
        .arg("map")
        .arg(&results)
        .args(["--at", "stroke=0.1075", "--out"])
        .arg(&one)
        .assert()
        .success();
    let drawn: Vec<_> = std::fs::read_dir(&one).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(drawn.len(), 2, "map.png and map.svg: {drawn:?}");
    assert!(one.join("map.png").exists());
    for (at, says) in
        [("stroke=0.15", "one of the values of stroke: 0.1, 0.1075"), ("km=2", "a slice axis")]
    {
        let o = csea()
            .arg("map")
            .arg(&results)
            .args(["--at", at, "--out"])
            .arg(dir.path().join("x"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{at}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(&format!("--at {at}")) && err.contains(says), "{err}");
    }
}
