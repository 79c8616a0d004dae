//! Sweep files: the shipped ones parse to the paper's grids, and every kind of bad file is refused
//! with the file, the line, the key, the value and what is allowed.

use csea_dynamics::{ParamName, ParamValue, Transmission};
use csea_grid::{DesignsColumn, DesignsTable, Spec, SpecError};

fn shipped(name: &str) -> Spec {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps").join(name);
    Spec::read(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn fig5_is_the_papers_grid() {
    let spec = shipped("fig5.toml");
    let grid = spec.grid();
    assert_eq!(grid.len(), 2 * 50 * 50);
    let names: Vec<_> = grid.axes().iter().map(|a| a.name).collect();
    assert_eq!(names, [ParamName::Transmission, ParamName::M2, ParamName::Km]);
    let km = &grid.axes()[2].values;
    assert_eq!(km.len(), 50);
    assert_eq!(
        (km[0], km[1], km[49]),
        (ParamValue::Number(0.0), ParamValue::Number(0.01), ParamValue::Number(5.0))
    );
    let m2 = &grid.axes()[1].values;
    assert_eq!((m2[0], m2[49]), (ParamValue::Number(0.001), ParamValue::Number(0.1)));
    assert_eq!(grid.base().horizon, 0.2);
    // Design 2500 is the first SEA design: transmission is the slowest axis.
    assert_eq!(grid.params(2500).transmission, Transmission::Sea);
    assert_eq!(spec.sha256.len(), 64);
}

#[test]
fn table1_and_the_three_axis_example_parse() {
    let t = shipped("table1.toml");
    assert_eq!(t.grid().len(), 4);
    assert_eq!(t.grid().params(3).km, 2.0);
    let c = shipped("cvt_slope.toml");
    assert_eq!(c.grid().axes().len(), 3);
    assert_eq!(c.grid().axes()[0].name, ParamName::R);
}

fn err(text: &str) -> SpecError {
    Spec::parse("bad.toml", text).expect_err("should be refused")
}

const HEAD: &str = "name = \"t\"\n[axes]\n";

/// Each bad file: (text, line, words the message must contain).
#[test]
fn bad_files_are_refused_with_file_line_key_value_and_what_is_allowed() {
    let cases: &[(&str, usize, &[&str])] = &[
        // unknown keys
        ("name = \"t\"\ncolour = 1\n", 2, &["colour"]),
        ("name = \"t\"\n[base]\nmass = 1\n", 3, &["base.mass", "unknown parameter", "m2"]),
        ("name = \"t\"\n[axes]\nmass = { values = [1] }\n", 3, &["axes.mass", "unknown parameter"]),
        (
            "name = \"t\"\n[axes]\nm2 = { spcing = \"linear\", from = 1, to = 2, points = 3 }\n",
            3,
            &["spcing"],
        ),
        // wrong types
        (
            "name = \"t\"\n[axes]\nm2 = { spacing = \"linear\", from = 0.1, to = 0.2, points = \"fifty\" }\n",
            3,
            &["fifty"],
        ),
        ("name = \"t\"\n[base]\nm2 = \"heavy\"\n", 3, &["base.m2", "heavy", "a number in kg"]),
        (
            "name = \"t\"\n[base]\ntransmission = 1\n",
            3,
            &["base.transmission", "\"cvt\" or \"sea\""],
        ),
        (
            "name = \"t\"\n[axes]\ntransmission = { values = [\"cvt\", \"belt\"] }\n",
            3,
            &["belt", "\"cvt\" or \"sea\""],
        ),
        (
            "name = \"t\"\n[base]\nintegrator = \"rk4\"\n",
            3,
            &["base.integrator", "rk4", "\"euler\" or \"adaptive\""],
        ),
        ("name = \"t\"\n[base]\nrtol = 0\n", 3, &["base.rtol", "> 0"]),
        // missing keys
        ("[axes]\nm2 = { values = [0.01] }\n", 1, &["name"]),
        (
            "name = \"t\"\n[axes]\nm2 = { spacing = \"linear\", from = 0.01, to = 0.1 }\n",
            3,
            &["axes.m2.points", "missing"],
        ),
        // bad ranges
        (
            "name = \"t\"\n[axes]\nm2 = { spacing = \"linear\", from = 0.01, to = 0.1, points = 0 }\n",
            3,
            &["axes.m2.points", "0 is not allowed", "from 1"],
        ),
        (
            "name = \"t\"\n[axes]\nm2 = { spacing = \"linear\", from = 0.1, to = 0.01, points = 5 }\n",
            3,
            &["axes.m2.from", "0.1", "<= `to`"],
        ),
        (
            "name = \"t\"\n[axes]\nkm = { spacing = \"geometric\", from = 0.0, to = 5.0, points = 5 }\n",
            3,
            &["axes.km.from", "bounds > 0", "include_zero"],
        ),
        (
            "name = \"t\"\n[axes]\nkm = { spacing = \"geometric\", from = -1.0, to = 5.0, points = 5 }\n",
            3,
            &["axes.km.from", "-1"],
        ),
        (
            "name = \"t\"\n[axes]\nkm = { spacing = \"cubic\", from = 1.0, to = 5.0, points = 5 }\n",
            3,
            &["axes.km.spacing", "cubic", "\"linear\" or \"geometric\""],
        ),
        ("name = \"t\"\n[axes]\nkm = { values = [] }\n", 3, &["axes.km.values"]),
        // values the model rejects
        ("name = \"t\"\n[base]\nr = 10.0\n", 3, &["base.r", "10", "g0²/(2·stroke)"]),
        (
            "name = \"t\"\n[axes]\nr = { spacing = \"linear\", from = 9.0, to = 10.5, points = 4 }\n",
            3,
            &["axes.r", "= 10 is not", "< g0²/(2·stroke) = 10", "design 2"],
        ),
        (
            "name = \"t\"\n[axes]\nm2 = { values = [0.01, -0.01] }\n",
            3,
            &["axes.m2", "-0.01", "> 0 kg", "design 1"],
        ),
        (
            "name = \"t\"\n[axes]\nstroke = { values = [0.2, 0.25] }\n",
            3,
            &["axes.stroke", "r", "design 1"],
        ),
        // both in base and axes; a bad name
        (
            "name = \"t\"\n[base]\nkm = 1\n[axes]\nkm = { values = [1, 2] }\n",
            5,
            &["axes.km", "[base]"],
        ),
        ("name = \"../evil\"\n", 1, &["name", "../evil"]),
    ];
    for (text, line, words) in cases {
        let e = err(text);
        let msg = e.to_string();
        assert!(msg.starts_with("bad.toml"), "names the file: {msg}");
        assert_eq!(e.line, Some(*line), "line of {text:?}: {msg}");
        assert!(msg.contains(&format!("bad.toml:{line}:")), "{msg}");
        for w in *words {
            assert!(msg.contains(w), "{text:?}: `{w}` missing from: {msg}");
        }
    }
}

/// A stroke axis that makes the default r = 9.9 invalid points at the default, not a line.
#[test]
fn a_default_made_invalid_by_an_axis_is_explained() {
    let e = err(&format!("{HEAD}stroke = {{ values = [0.2, 0.21] }}\n"));
    assert_eq!(e.line, Some(3), "the axis that made it invalid: {e}");
    assert!(e.to_string().contains("`r` = 9.9") && e.to_string().contains("model default"), "{e}");
    let e = Spec::parse("x.toml", "name = \"t\"\n[base]\ng0 = 1.0\n").unwrap_err();
    assert_eq!(e.line, Some(3), "{e}");
}

#[test]
fn spacing_and_zero_are_exact() {
    let s = Spec::parse("x.toml", &format!("{HEAD}km = {{ spacing = \"linear\", from = 1.0, to = 2.0, points = 11, include_zero = true }}\n")).unwrap();
    let km: Vec<f64> = s.grid().axes()[0]
        .values
        .iter()
        .map(|v| match v {
            ParamValue::Number(x) => *x,
            _ => f64::NAN,
        })
        .collect();
    assert_eq!(km.len(), 12);
    assert_eq!((km[0], km[1], km[11]), (0.0, 1.0, 2.0));
    // From the index, not accumulated: 1 + 0.1·i to rounding of one multiply-add.
    for (i, x) in km[1..].iter().enumerate() {
        assert!((x - (1.0 + i as f64 / 10.0)).abs() <= 2.3e-16, "{i}: {x}");
    }
}

mod validation_without_visiting_every_design {
    use csea_dynamics::Params;
    use csea_grid::Spec;
    use proptest::prelude::*;

    /// An axis line of `values` (some of them invalid on purpose).
    fn axis(name: &str, values: &[f64]) -> String {
        let v: Vec<String> = values.iter().map(|x| format!("{x:?}")).collect();
        format!("{name} = {{ values = [{}] }}\n", v.join(", "))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// The grouped check refuses a grid exactly when some design of it is invalid, as an
        /// exhaustive pass over the designs finds.
        #[test]
        fn refuses_exactly_the_grids_with_an_invalid_design(
            g0 in prop::collection::vec(prop::sample::select(vec![-1.0, 0.5, 1.0, 2.0, 3.0]), 1..3),
            r in prop::collection::vec(prop::sample::select(vec![-5.0, 0.0, 2.0, 9.9, 12.0, 30.0]), 1..3),
            stroke in prop::collection::vec(prop::sample::select(vec![0.1, 0.2, 0.4]), 1..3),
            dt in prop::collection::vec(prop::sample::select(vec![1e-4, 0.05, 0.3]), 1..3),
            horizon in prop::collection::vec(prop::sample::select(vec![0.2, 0.25, 1.0]), 1..3),
            km in prop::collection::vec(prop::sample::select(vec![-0.5, 0.0, 1.0]), 1..3),
            sea in any::<bool>(),
        ) {
            let t = if sea { "[\"cvt\", \"sea\"]" } else { "[\"cvt\"]" };
            let text = format!(
                "name = \"p\"\n[axes]\ntransmission = {{ values = {t} }}\n{}{}{}{}{}{}",
                axis("g0", &g0), axis("km", &km), axis("r", &r), axis("stroke", &stroke),
                axis("dt", &dt), axis("horizon", &horizon)
            );
            let exhaustive_ok = {
                let mut ok = true;
                for &t in if sea { &["cvt", "sea"][..] } else { &["cvt"][..] } {
                    for (&a, &k) in g0.iter().flat_map(|a| km.iter().map(move |k| (a, k))) {
                        for (&b, &s) in r.iter().flat_map(|b| stroke.iter().map(move |s| (b, s))) {
                            for (&d, &h) in dt.iter().flat_map(|d| horizon.iter().map(move |h| (d, h))) {
                                let mut p = Params { g0: a, km: k, r: b, stroke: s, dt: d, horizon: h, ..Params::default() };
                                p.set_assignment(&format!("transmission={t}")).unwrap();
                                ok &= p.validate().is_ok();
                            }
                        }
                    }
                }
                ok
            };
            let parsed = Spec::parse("p.toml", &text);
            prop_assert_eq!(parsed.is_ok(), exhaustive_ok, "{}: {:?}", text, parsed.err());
        }
    }

    #[test]
    fn a_huge_grid_parses_at_once_and_a_tiny_step_is_refused_with_its_count() {
        // Parsed at once: an O(designs) pass over 10^12 designs would not end in the test's life.
        let big = "name = \"big\"\n[axes]\ntransmission = { values = [\"cvt\", \"sea\"] }\n\
                   m2 = { spacing = \"geometric\", from = 0.001, to = 0.1, points = 1000000 }\n\
                   km = { spacing = \"linear\", from = 0.0, to = 5.0, points = 500000 }\n";
        let spec = Spec::parse("big.toml", big).unwrap();
        assert_eq!(spec.grid().len(), 1_000_000_000_000);
        let e = Spec::parse("tiny.toml", "name = \"t\"\n[base]\ndt = 1e-12\n").unwrap_err();
        assert!(e.to_string().contains("1.000e12"), "{e}");
    }
}

#[test]
fn the_shipped_knots_sweep_has_a_knot_axis_and_a_profile_base() {
    let spec = shipped("cvt_knots.toml");
    let grid = spec.grid();
    assert_eq!(grid.len(), 3 * 20 * 20);
    assert_eq!(grid.axes()[0].name, ParamName::Gr2);
    let p = grid.params(0);
    assert_eq!((p.profile, p.knots), (csea_dynamics::Profile::Knots, 4.0));
    assert_eq!(p.gear_ratios()[..4], [2.0, 1.34, 0.6, 0.3]);
    assert!(p.gr_4.is_nan() && p.validate().is_ok());
    // A knot past K in a sweep file is refused naming the file and the key.
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps/cvt_knots.toml"),
    )
    .unwrap()
    .replace("gr_3 = 0.3\n", "gr_3 = 0.3\ngr_5 = 1.0\n");
    let e = Spec::parse("k.toml", &text).unwrap_err().to_string();
    assert!(e.contains("k.toml") && e.contains("gr_5") && e.contains("knots = 4 uses"), "{e}");
}

/// The shipped sweep files: the copies compiled into the binary are the files, each parses, and
/// the README lists them all with what each is for.
#[test]
fn the_shipped_sweep_files_are_the_files_and_the_readme_lists_them() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let on_disk: Vec<String> = std::fs::read_dir(root.join("sweeps"))
        .unwrap()
        .map(|e| format!("sweeps/{}", e.unwrap().file_name().to_string_lossy()))
        .filter(|p| p.ends_with(".toml"))
        .collect();
    assert_eq!(on_disk.len(), csea_grid::shipped::SWEEPS.len(), "{on_disk:?}");
    for s in csea_grid::shipped::SWEEPS {
        assert_eq!(std::fs::read_to_string(root.join(s.path)).unwrap(), s.text, "{}", s.path);
        let table = Spec::designs_file(s.text).map(|file| {
            // A shipped table is a plain CSV: a header, then cells without quotes or commas.
            let csv = std::fs::read_to_string(root.join("sweeps").join(&file)).unwrap();
            let mut lines = csv.lines();
            let names: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
            let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
            let columns = (0..names.len())
                .map(|k| DesignsColumn::Texts(rows.iter().map(|r| Some(r[k].into())).collect()))
                .collect();
            DesignsTable::new(&file, "sha", &names, columns, None).unwrap()
        });
        csea_grid::Spec::parse_with(s.path, s.text, table).unwrap();
    }
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let list = csea_grid::shipped::markdown_list();
    assert!(readme.contains(&list), "README.md should list:\n{list}");
}

/// A declared variable sampled as a parameter is: each design's derived parameter reads the
/// row's own value, and the variable's value is the row's.
#[test]
fn a_sampled_variable_feeds_the_derived_parameters() {
    let text = "name = \"v\"\n[variables]\nvoltage = { unit = \"V\", about = \"supply\" }\n\
                [sample]\nmethod = \"sobol\"\npoints = 16\nvoltage = { from = 6.0, to = 24.0 }\n\
                [derived]\nstall_force = \"2 * voltage\"\n";
    let spec = Spec::parse("v.toml", text).unwrap();
    let grid = spec.grid();
    let rows = grid.sample().unwrap();
    assert_eq!(rows.names()[0].as_str(), "voltage");
    for id in 0..grid.len() {
        let voltage = rows.number(id, 0);
        assert!((6.0..24.0).contains(&voltage));
        assert_eq!(grid.variable_values(id), vec![voltage]);
        assert_eq!(grid.params(id).stall_force, 2.0 * voltage, "design {id}");
    }
}

/// Of two bad rows of a designs table, the first in the file is reported, whichever is a cell that
/// is not a number and which a value the model refuses.
#[test]
fn the_first_bad_row_of_a_designs_table_is_the_one_reported() {
    let text = "name = \"d\"\n[designs]\nfile = \"d.csv\"\n";
    let names = vec!["m2".to_string(), "km".to_string()];
    let parse = |m2: [&str; 3]| {
        let cells =
            |xs: [&str; 3]| DesignsColumn::Texts(xs.iter().map(|x| Some(x.to_string())).collect());
        let columns = vec![cells(m2), cells(["1", "2", "3"])];
        let table =
            DesignsTable::new("d.csv", "sha", &names, columns, Some(vec![2, 3, 4])).unwrap();
        Spec::parse_with("d.toml", text, Some(table)).unwrap_err().to_string()
    };
    // A range error (row 1) before a parse error (row 2), and the other way round.
    let e = parse(["0.01", "-1", "abc"]);
    assert!(e.contains("row 1 (line 3)") && e.contains("must be > 0"), "{e}");
    let e = parse(["0.01", "abc", "-1"]);
    assert!(e.contains("row 1 (line 3)") && e.contains("\"abc\" is not allowed"), "{e}");
    // Only a parse error, on the last row.
    let e = parse(["0.01", "0.02", "abc"]);
    assert!(e.contains("row 2 (line 4)") && e.contains("\"abc\""), "{e}");
}
