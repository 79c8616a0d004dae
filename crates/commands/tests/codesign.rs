//! `CoDesignRequest`, the request behind `csea optimize --vary` and `csea.codesign`: the default
//! box is 1/4 to 4 times the base value and is said to be the default, a given box is kept, and
//! each refusal names the request's field and value, never a flag; a map's designs are its sweep
//! file's, so a design assignment beside one is refused.

use std::sync::atomic::AtomicUsize;

use csea_commands::DesignRequest;
use csea_commands::codesign::{CoDesignRequest, VaryRequest};
use csea_commands::optimize::MapJob;
use csea_dynamics::{Assignment, ParamName};
use csea_optimize::codesign::Sense;

fn request(
    set: &[&str],
    vary: &[(ParamName, Option<(f64, f64)>)],
    objective: &str,
) -> CoDesignRequest {
    CoDesignRequest {
        design: DesignRequest {
            set: set.iter().map(|a| a.parse::<Assignment>().unwrap()).collect(),
        },
        vary: vary.iter().map(|&(name, range)| VaryRequest { name, range }).collect(),
        objective: objective.into(),
        sense: Sense::Maximize,
        bounds: Vec::new(),
    }
}

#[test]
fn the_default_box_is_a_quarter_to_four_times_the_base_and_is_named() {
    let vary = [(ParamName::SpringK, None), (ParamName::R, Some((0.0, 12.0)))];
    let (problem, defaults) = request(&["km=2"], &vary, "apex_height").problem().unwrap();
    assert_eq!(defaults, [true, false]);
    // docs/model.md's spring, 49.05 N/m.
    assert_eq!((problem.vary[0].lo, problem.vary[0].hi), (49.05 / 4.0, 49.05 * 4.0));
    assert_eq!((problem.vary[1].lo, problem.vary[1].hi), (0.0, 12.0));
    assert_eq!(problem.objective.name, "apex_height");
    // The adaptive integrator unless the request names one.
    assert_eq!(problem.base.integrator, csea_dynamics::Integrator::Adaptive);
    let (p, _) = request(&["integrator=euler"], &vary, "v_max").problem().unwrap();
    assert_eq!(p.base.integrator, csea_dynamics::Integrator::Euler);
}

#[test]
fn refusals_name_the_field_and_value_never_a_flag() {
    let cases = [
        (
            request(&["transmission=sea"], &[(ParamName::G0, Some((1.0, 3.0)))], "apex_height"),
            "vary g0",
        ),
        (request(&[], &[(ParamName::Km, None)], "apex_height"), "vary km (base value 0)"),
        (request(&[], &[(ParamName::SpringK, None)], "apex"), "objective \"apex\""),
    ];
    for (req, says) in cases {
        let e = req.problem().map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(says) && !e.contains("--"), "{e}");
    }
    // A map's designs are its sweep file's: an assignment beside it would not be used.
    let spec =
        csea_grid::Spec::parse("motors.toml", "name = \"m\"\n[axes]\nkm = { values = [1.0] }\n")
            .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let stop = AtomicUsize::new(0);
    let out = dir.path().join("m.parquet");
    let job = MapJob { out: &out, resume: false, force: false, stop: &stop };
    let engine = csea_results::Engine { version: "0.1.0".into(), git_commit: None };
    let req = request(&["stroke=0.15"], &[(ParamName::SpringK, None)], "apex_height");
    let e = req
        .map(&spec, "motors.toml", None, &csea_sweep::NoProgress, &engine, &job)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("stroke = 0.15") && e.contains("sweep file motors.toml"), "{e}");
    assert!(!out.exists() && std::fs::read_dir(dir.path()).unwrap().next().is_none());
}
