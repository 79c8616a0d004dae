//! What a results file's columns say beyond their values: each column's unit in its field
//! metadata, and the CVT-only parameters null on SEA rows (unless they are axes of the sweep),
//! read back by the engine and by an independent reader (arrow-rs `parquet`).

use std::collections::BTreeMap;
use std::fs;

use csea_dynamics::{COUNTS, OUTCOMES, ParamName};
use csea_grid::Spec;
use csea_results::Engine;
use csea_results::table;
use csea_sweep::{NoProgress, RunOptions, run};
use parquet::basic::Encoding;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;

/// Transmission as the last axis, so that CVT and SEA rows alternate inside every row group; a
/// CVT slope derived per design; 2 × 3 × 2 = 12 designs.
const ALTERNATING: &str = r#"
name = "alternating"
[base]
horizon = 0.3
g0 = 2.5
[derived]
r = "0.99 * spring_k * g0 / stall_force"
[axes]
km = { values = [0.5, 1.0, 2.0] }
m2 = { values = [0.005, 0.01] }
transmission = { values = ["cvt", "sea"] }
"#;

/// The same with `g0` an axis: an axis keeps its grid values on every row, SEA rows included.
const G0_AXIS: &str = r#"
name = "g0_axis"
[base]
horizon = 0.3
[axes]
g0 = { values = [2.0, 2.5] }
transmission = { values = ["cvt", "sea"] }
"#;

/// An SEA-only sweep: the CVT-only parameters are null on every row.
const SEA_ONLY: &str = r#"
name = "sea_only"
[base]
horizon = 0.3
transmission = "sea"
[axes]
km = { values = [0.5, 1.0] }
"#;

fn engine() -> Engine {
    Engine { version: "test".into(), git_commit: Some("abc".into()) }
}

/// Runs `text` and returns the file's rows as read by arrow-rs, column by column.
fn run_rows(
    text: &str,
    dir: &std::path::Path,
) -> (std::path::PathBuf, Vec<BTreeMap<String, Field>>) {
    let spec = Spec::parse("t.toml", text).unwrap();
    let path = dir.join("t.parquet");
    let o = RunOptions { threads: Some(2), ..RunOptions::default() };
    run(&spec, &path, &o, &engine(), &NoProgress).unwrap();
    let reader = SerializedFileReader::new(fs::File::open(&path).unwrap()).unwrap();
    let rows = reader
        .get_row_iter(None)
        .unwrap()
        .map(|r| r.unwrap().get_column_iter().map(|(n, f)| (n.clone(), f.clone())).collect())
        .collect();
    (path, rows)
}

fn cvt_only() -> Vec<&'static str> {
    ParamName::ALL.into_iter().filter(|p| p.cvt_only()).map(|p| p.as_str()).collect()
}

#[test]
fn cvt_only_parameters_are_null_on_sea_rows_and_kept_on_cvt_rows() {
    let dir = tempfile::tempdir().unwrap();
    let (path, rows) = run_rows(ALTERNATING, dir.path());
    assert_eq!(rows.len(), 12);
    assert_eq!(
        cvt_only(),
        [
            "g0",
            "r",
            "cvt_efficiency",
            "profile",
            "knots",
            "gr_0",
            "gr_1",
            "gr_2",
            "gr_3",
            "gr_4",
            "gr_5",
            "gr_6",
            "gr_7"
        ]
    );
    for row in &rows {
        let sea = row["transmission"] == Field::Str("sea".into());
        let (k, f0) = match (&row["spring_k"], &row["stall_force"]) {
            (Field::Double(k), Field::Double(f0)) => (*k, *f0),
            other => panic!("{other:?}"),
        };
        if sea {
            for name in cvt_only() {
                assert_eq!(row[name], Field::Null, "{name} on an SEA row");
            }
        } else {
            // The base's g0, the derived r (evaluated per design), the linear profile.
            assert_eq!(row["g0"], Field::Double(2.5));
            assert_eq!(row["r"], Field::Double(0.99 * k * 2.5 / f0));
            assert_eq!(row["profile"], Field::Str("linear".into()));
            assert_eq!(row["knots"], Field::Null, "a linear profile has no knots");
        }
        // Parameters that apply to both keep their value on every row.
        assert!(matches!(row["body_mass"], Field::Double(m) if m == 0.1));
        assert!(matches!(row["km"], Field::Double(_)) && matches!(row["v_max"], Field::Double(_)));
    }
    // Mixed CVT/SEA rows of one row group are still dictionary-encoded, nulls as levels.
    let reader = SerializedFileReader::new(fs::File::open(&path).unwrap()).unwrap();
    for c in reader.metadata().row_group(0).columns() {
        let name = c.column_path().string();
        if ["g0", "profile"].contains(&name.as_str()) {
            assert!(c.encodings().any(|e| e == Encoding::RLE_DICTIONARY), "{name}");
            let nulls = c.statistics().and_then(|s| s.null_count_opt());
            assert_eq!(nulls, Some(6), "{name}: the six SEA rows");
        }
    }
    // A filter on a CVT parameter selects CVT designs only.
    let df = table::read(&path).unwrap();
    let g0 = df.column("g0").unwrap().f64().unwrap().clone();
    let t = df.column("transmission").unwrap().str().unwrap().clone();
    let picked: Vec<_> = g0.iter().zip(t.iter()).filter(|(g, _)| *g == Some(2.5)).collect();
    assert_eq!(picked.len(), 6);
    assert!(picked.iter().all(|(_, t)| *t == Some("cvt")));
}

#[test]
fn an_axis_keeps_its_values_on_sea_rows_and_an_sea_only_sweep_is_null_throughout() {
    let dir = tempfile::tempdir().unwrap();
    let (_, rows) = run_rows(G0_AXIS, dir.path());
    let g0: Vec<&Field> = rows.iter().map(|r| &r["g0"]).collect();
    let expect = [2.0, 2.0, 2.5, 2.5].map(Field::Double);
    assert_eq!(g0, expect.iter().collect::<Vec<_>>(), "the axis on every row");
    for row in rows.iter().filter(|r| r["transmission"] == Field::Str("sea".into())) {
        assert_eq!(row["r"], Field::Null);
        assert_eq!(row["profile"], Field::Null);
    }
    let dir = tempfile::tempdir().unwrap();
    let (path, rows) = run_rows(SEA_ONLY, dir.path());
    for row in &rows {
        for name in cvt_only() {
            assert_eq!(row[name], Field::Null, "{name}");
        }
    }
    // polars reads the null profile column as text, as on any other file.
    let df = table::read(&path).unwrap();
    assert_eq!(df.column("profile").unwrap().dtype(), &polars::prelude::DataType::String);
    assert_eq!(df.column("profile").unwrap().null_count(), 2);
}

#[test]
fn every_column_carries_its_unit_from_the_one_declaration() {
    let dir = tempfile::tempdir().unwrap();
    let (path, _) = run_rows(ALTERNATING, dir.path());
    let units = table::read_units(&path).unwrap();
    for p in ParamName::ALL {
        let want = (!p.unit().is_empty()).then(|| p.unit().to_string());
        assert_eq!(units.get(p.as_str()), want.as_ref(), "{p}");
    }
    for c in &OUTCOMES {
        assert_eq!(units.get(c.name).map(String::as_str), Some(c.unit), "{}", c.name);
    }
    for (name, unit, _) in COUNTS {
        let want = (!unit.is_empty()).then_some(unit);
        assert_eq!(units.get(name).map(String::as_str), want, "{name}");
    }
    assert_eq!(units.get("design"), None, "an id has no unit");
    // Spot checks against the README's tables, independent of the declaration.
    assert_eq!(units["km"], "N·s/m");
    assert_eq!(units["v_liftoff"], "m/s");
    assert_eq!(units["spring_k"], "N/m");
    assert_eq!(units["gravity"], "m/s²");
    // The arrow schema with the units replaces polars' own: one such key in the footer.
    let reader = SerializedFileReader::new(fs::File::open(&path).unwrap()).unwrap();
    let kv = reader.metadata().file_metadata().key_value_metadata().unwrap().clone();
    assert_eq!(kv.iter().filter(|e| e.key == "ARROW:schema").count(), 1);
}
