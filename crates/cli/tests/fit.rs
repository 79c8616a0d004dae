//! `csea fit` on the shipped Fig. 5 sweep, and its refusals.

use std::fs;
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use serde_json::Value;

fn csea() -> Command {
    Command::cargo_bin("csea").unwrap()
}

fn sweep(dir: &Path, name: &str, text: &str) -> PathBuf {
    let spec = dir.join(format!("{name}.toml"));
    fs::write(&spec, text).unwrap();
    let out = dir.join(format!("{name}.parquet"));
    csea().arg("sweep").arg(&spec).arg("--out").arg(&out).arg("--quiet").assert().success();
    out
}

#[test]
fn the_fig5_crossover_exists_by_both_methods_and_is_compared_with_the_paper() {
    let dir = tempfile::tempdir().unwrap();
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps/fig5.toml");
    let results = dir.path().join("fig5.parquet");
    csea().arg("sweep").arg(&spec).arg("--out").arg(&results).arg("--quiet").assert().success();
    let json_path = dir.path().join("fit.json");
    let o = csea()
        .args(["fit", "--z", "v_max"])
        .arg(&results)
        .arg("--out")
        .arg(&json_path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.starts_with(&format!("fit of {}: poly23,", results.display())), "{text}");

    let r: Value = serde_json::from_slice(&fs::read(&json_path).unwrap()).unwrap();
    let p = &r["primary"];
    // The crossover table: a row per method, each ending in its share of C-SEA wins, the JSON's.
    for (row, method) in [("grid", "from_grid"), ("poly23", "from_fit"), ("paper", "paper")] {
        let share = 100.0 * p[method]["csea_wins_share"].as_f64().unwrap();
        let line = text.lines().find(|l| l.trim_start().starts_with(&format!("{row} "))).unwrap();
        assert!(line.trim_end().ends_with(&format!("{share:.1} %")), "{row}: {line}");
    }
    // The verdict is printed, and it follows its rule (the crossover within 0.1 decades of m2 of
    // the paper's line and the win shares within 5 points), recomputed from the JSON's numbers.
    let verdict = r["verdict"].as_str().unwrap();
    assert!(text.contains(verdict), "the verdict is printed: {text}");
    let d = p["paper_vs_grid_log10_distance"].as_f64().unwrap();
    let share = |c: &str| p[c]["csea_wins_share"].as_f64().unwrap();
    let reproduced = d < 0.1 && (share("from_grid") - share("paper")).abs() < 0.05;
    let said = if reproduced { "This model reproduces" } else { "This model does not reproduce" };
    assert!(verdict.starts_with(said), "{verdict} (distance {d}, shares)");
    assert_eq!(p["fit_cvt"]["coefficients"].as_array().unwrap().len(), 9);
    assert_eq!(p["fit_cvt"]["coefficients"][8]["name"], "p03");
    // 5,000 designs; docs/model.md's horizon of 0.2 s leaves some C-SEA strokes without lift-off.
    let n = p["fit_cvt"]["n"].as_u64().unwrap() + p["left_out_cvt"].as_u64().unwrap();
    assert_eq!(n, 2500);
    assert!(p["fit_cvt"]["gof"]["r2"].as_f64().unwrap() > 0.9);
    for method in ["from_grid", "from_fit"] {
        let lines = p[method]["polylines"].as_array().unwrap();
        assert!(!lines.is_empty(), "{method}: the crossover exists");
        assert!(p[method]["summary"]["log10_m2"]["slope"].is_f64(), "{method}");
        let share = p[method]["csea_wins_share"].as_f64().unwrap();
        assert!(share > 0.0 && share < 1.0, "{method}: both transmissions win somewhere");
    }
    // The paper's line, as given in its Fig. 5 caption, summarised exactly.
    let paper = &p["paper"]["summary"]["log10_m2"];
    assert!((paper["intercept"].as_f64().unwrap() + 1.0).abs() < 1e-12);
    assert!((paper["slope"].as_f64().unwrap() + 2.0 / 3.0).abs() < 1e-12);
    assert_eq!(r["sim2_top_right_log_axis"], true);
    assert_eq!(r["sim2_top_right_linear_axis"], false);
    assert!(r["primary"]["paper_vs_grid_log10_distance"].is_f64());
    // Sensitivity covers the fit models, both y variables and four resolutions.
    let rows = r["sensitivity"].as_array().unwrap();
    for grid in ["10×10", "25×25", "50×50", "100×100"] {
        assert!(rows.iter().any(|row| row["grid"] == grid && row["method"] == "grid"), "{grid}");
    }
    assert!(rows.iter().any(|row| row["method"] == "poly33"));
    assert!(rows.iter().any(|row| row["y"] == "log10_m2"));
}

#[test]
fn results_the_fit_cannot_use_exit_2_saying_what_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let only_cvt = sweep(
        dir.path(),
        "cvt",
        "name = \"cvt\"\n[axes]\nm2 = { values = [0.01, 0.02, 0.03] }\nkm = { values = [0.0, 1.0, 2.0, 3.0] }\n",
    );
    let tiny = sweep(
        dir.path(),
        "tiny",
        "name = \"tiny\"\n[axes]\ntransmission = { values = [\"cvt\", \"sea\"] }\nm2 = { values = [0.01, 0.02] }\nkm = { values = [0.0, 1.0] }\n",
    );
    let flat = sweep(
        dir.path(),
        "flat",
        "name = \"flat\"\n[axes]\ntransmission = { values = [\"cvt\", \"sea\"] }\nkm = { values = [0.0, 1.0, 2.0] }\n",
    );
    for (path, words) in [
        (&only_cvt, &["no axis `transmission`", "its axes are: m2, km"][..]),
        (&tiny, &["km (2 points)", "at least 3 points"][..]),
        (&flat, &["no axis `m2`", "its axes are: transmission, km"][..]),
    ] {
        let o = csea().arg("fit").arg(path).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{path:?}");
        let msg = String::from_utf8_lossy(&o.stderr);
        for w in words {
            assert!(msg.contains(w), "{path:?}: `{w}` missing in {msg}");
        }
    }
    let o = csea().arg("fit").arg(&tiny).args(["--model", "poly9"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = csea().arg("fit").arg(&tiny).args(["--y", "ln_m2"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}
