//! `csea optimize`: the best CVT for one design, for every design of a grid, or as a Pareto front
//! (`csea_study::optimum`).

use std::path::PathBuf;

use csea_dynamics::{Integrator, ParamName, Params, Transmission};
use csea_optimize::{
    Objective, Optimum, PAPER_G0, PAPER_R, Problem, SearchBox, ShapeProblem, optimize_shape,
};
use csea_study::Error;
use csea_study::optimize_report;
use csea_study::optimum::{
    at, cvt_grid, describe, map_bytes, optimum_map, pareto_files, shape_map, shape_map_bytes,
};
use csea_sweep::Spec;
use serde_json::{Value, json};

use super::params_from_design_args;
use crate::args::{Constraint, ObjectiveArg, OptimizeArgs, ProfileArg, TransmissionArg};
use crate::output::{Result, check_overwrite, engine, write, write_all};
use crate::progress::progress;

/// The problem the flags describe, for the base design they give (its G0 and R are searched).
fn problem_from(args: &OptimizeArgs, mut base: Params) -> Result<Problem> {
    if matches!(args.design.transmission, Some(TransmissionArg::Sea)) {
        return Err(Error::input(
            "--transmission sea",
            "optimize searches the CVT's (G0, R); the SEA has none (its v_max is reported beside \
             the optimum)",
        ));
    }
    let chosen = [ParamName::G0, ParamName::R, ParamName::Transmission];
    if let Some(a) = args.design.set.iter().find(|a| chosen.contains(&a.name)) {
        return Err(Error::input(
            format!("--set {}={}", a.name, a.value),
            format!(
                "optimize chooses {} itself; bound the search with --g0-min, --g0-max, --r-min, \
                 --r-max instead",
                a.name
            ),
        ));
    }
    base.transmission = Transmission::Cvt;
    // The adaptive integrator (smooth v_max) unless the user chose one.
    if !args.design.set.iter().any(|a| a.name == ParamName::Integrator) {
        base.integrator = Integrator::Adaptive;
    }
    let min_v = args.constraints.iter().find_map(|c| match c {
        Constraint::MinV(v) => Some(*v),
        _ => None,
    });
    if args.constraints.contains(&Constraint::FullTravel) && args.profile != ProfileArg::Knots {
        return Err(Error::input(
            "--constraint full-travel",
            "goes with --profile knots (for a line, x_out(stroke) = stroke is equal-stroke)",
        ));
    }
    let equal_stroke = args.constraints.contains(&Constraint::EqualStroke);
    let objective = match (args.objective, min_v) {
        (ObjectiveArg::MaxV, None) => Objective::MaxV,
        (ObjectiveArg::MinPeakForce, Some(v)) => Objective::MinPeakForce { min_v: v },
        (ObjectiveArg::MaxV, Some(v)) => {
            return Err(Error::input(
                format!("--constraint v_max>={v}"),
                "goes with --objective min-peak-force (max-v maximises v_max)",
            ));
        }
        (ObjectiveArg::MinPeakForce, None) => {
            return Err(Error::input(
                "--objective min-peak-force",
                "needs --constraint v_max>=V: the velocity to keep (without one, the least force \
                 is a CVT that barely lifts off)",
            ));
        }
    };
    let search = SearchBox {
        g0: (args.g0_min, args.g0_max),
        r_min: args.r_min,
        r_max: args.r_max,
        ..SearchBox::default()
    };
    Ok(Problem { base, objective, search, equal_stroke })
}

pub fn optimize(args: &OptimizeArgs) -> Result<()> {
    let shape = |line: Problem| {
        let knots = args.knots as usize;
        let full_travel = args.constraints.contains(&Constraint::FullTravel);
        let gr = (args.gr_min, args.gr_max);
        (args.profile == ProfileArg::Knots).then_some(ShapeProblem { line, knots, gr, full_travel })
    };
    if let Some(path) = &args.sweep {
        let spec = Spec::read(path)?;
        let grid = cvt_grid(&spec, &path.display().to_string())?;
        let problem = problem_from(args, *spec.grid().base())?;
        return sweep(&spec, &grid, &problem, shape(problem).as_ref(), args);
    }
    let problem = problem_from(args, params_from_design_args(&args.design)?)?;
    if let Some(n) = args.pareto {
        return pareto(&problem, n, args);
    }
    if let Some(shape) = shape(problem) {
        let o = optimize_shape(&shape)?;
        match args.json {
            true => println!("{}", optimize_report::shape_json(&shape, &o)),
            false => print!("{}", optimize_report::shape_text(&shape, &o)),
        }
        return Ok(());
    }
    let opt = csea_optimize::optimize(&problem)?;
    match args.json {
        true => println!("{}", optimize_report::line_json(&problem, &opt)),
        false => print!("{}", optimize_report::line_text(&problem, &opt)),
    }
    Ok(())
}

fn pareto(problem: &Problem, n: usize, args: &OptimizeArgs) -> Result<()> {
    let stem = args.out.clone().unwrap_or_else(|| PathBuf::from("results").join("pareto"));
    let name = stem.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let dir = stem.parent().map(PathBuf::from).unwrap_or_default();
    for ext in ["csv", "png", "svg"] {
        check_overwrite(&stem.with_extension(ext), args.force)?;
    }
    let paper = at(&problem.base, Some((PAPER_G0, PAPER_R)));
    let extra: Vec<f64> = paper.map(|p| p.0).into_iter().collect();
    let front = csea_sweep::run::pool(args.threads)?
        .install(|| csea_optimize::pareto(problem, n, &extra))?;
    let sea = at(&problem.base, None);
    let (csv, figure) = pareto_files(problem, &front, paper, sea)?;
    write(&stem.with_extension("csv"), &csv)?;
    write_all(&dir, &csea_study::Artefact::figure(&name, figure))?;
    if args.json {
        let pts: Vec<Value> = front
            .iter()
            .map(|p| {
                let o = &p.optimum;
                json!({"min_v": p.min_v, "g0": o.g0, "r": o.r, "v_max": o.v_max,
                       "peak_output_force": o.peak_output_force, "converged": o.converged})
            })
            .collect();
        println!("{}", Value::Array(pts));
        return Ok(());
    }
    println!("Pareto front of v_max against peak output force ({})", describe(problem));
    println!(
        "  {:>10} {:>10} {:>12} {:>12} {:>10}",
        "g0", "r [1/m]", "v_max [m/s]", "F_peak [N]", "converged"
    );
    for p in &front {
        let o = &p.optimum;
        println!(
            "  {:>10.5} {:>10.5} {:>12.6} {:>12.6} {:>10}",
            o.g0, o.r, o.v_max, o.peak_output_force, o.converged
        );
    }
    eprintln!("wrote {}.csv, {}.png, {}.svg", stem.display(), stem.display(), stem.display());
    Ok(())
}

fn sweep(
    spec: &Spec,
    grid: &csea_sweep::Grid,
    problem: &Problem,
    shape: Option<&ShapeProblem>,
    args: &OptimizeArgs,
) -> Result<()> {
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("results").join(format!("{}.optimize.parquet", spec.name))
    });
    check_overwrite(&out, args.force)?;
    let started = std::time::Instant::now();
    if let Some(shape) = shape {
        let bar = progress("optimize", false);
        let rows = shape_map(grid, shape, args.threads, bar.as_ref())?;
        drop(bar);
        write(&out, &shape_map_bytes(spec, grid, shape, &rows, &engine())?)?;
        let ok = rows.iter().filter(|r| r.optimum.is_ok()).count();
        let (t, n) = (started.elapsed().as_secs_f64(), rows.len());
        eprintln!("wrote {n} designs to {} in {t:.1} s: {ok} shapes optimised", out.display());
        return Ok(());
    }
    let rows = {
        let bar = progress("optimize", false);
        optimum_map(grid, problem, args.threads, bar.as_ref())?
    };
    write(&out, &map_bytes(spec, grid, problem, &rows, &engine())?)?;
    let ok: Vec<&Optimum> = rows.iter().filter_map(|r| r.optimum.as_ref().ok()).collect();
    let sea_wins = rows
        .iter()
        .filter(|r| matches!((&r.optimum, r.v_sea), (Ok(o), Some(s)) if s > o.v_max))
        .count();
    eprintln!(
        "wrote {} designs to {} in {:.1} s: {} optimised ({} converged), {} without an optimum; \
         the SEA beats the best CVT at {sea_wins}",
        rows.len(),
        out.display(),
        started.elapsed().as_secs_f64(),
        ok.len(),
        ok.iter().filter(|o| o.converged).count(),
        rows.len() - ok.len(),
    );
    Ok(())
}
