//! `csea optimize`: the best CVT for one design, for every design of a grid, or as a Pareto front
//! (`csea_study::optimum`).

use std::path::PathBuf;

use csea_dynamics::Params;
use csea_grid::Spec;
use csea_optimize::{Optimum, PAPER_G0, PAPER_R, Problem, SearchBox, ShapeProblem};
use csea_study::optimize_report;
use csea_study::optimum::{
    at, cvt_grid, describe, map_bytes, optimum_map, pareto_files, shape_map, shape_map_bytes,
};
use serde_json::{Value, json};

use super::params_from_design_args;
use crate::args::{Constraint, ObjectiveArg, OptimizeArgs, ProfileArg, TransmissionArg};
use crate::output::{Result, check_overwrite, engine, write, write_all};
use csea_sweep::progress::progress;

/// The request the flags describe, for the base design they give (its G0 and R are searched).
fn request(args: &OptimizeArgs, base: Params) -> optimize_report::Request {
    optimize_report::Request {
        base,
        set: args.design.set.iter().map(|a| (a.name, a.value)).collect(),
        sea: matches!(args.design.transmission, Some(TransmissionArg::Sea)),
        objective: match args.objective {
            ObjectiveArg::MaxHeight => optimize_report::ObjectiveKind::MaxHeight,
            ObjectiveArg::MaxV => optimize_report::ObjectiveKind::MaxV,
            ObjectiveArg::MinPeakForce => optimize_report::ObjectiveKind::MinPeakForce,
        },
        min_v: args.constraints.iter().find_map(|c| match c {
            Constraint::MinV(v) => Some(*v),
            _ => None,
        }),
        max_force: args.constraints.iter().find_map(|c| match c {
            Constraint::MaxForce(f) => Some(*f),
            _ => None,
        }),
        equal_stroke: args.constraints.contains(&Constraint::EqualStroke),
        full_travel: args.constraints.contains(&Constraint::FullTravel),
        knots: (args.profile == ProfileArg::Knots).then_some(args.knots as usize),
        gr: (args.gr_min, args.gr_max),
        search: SearchBox {
            g0: (args.g0_min, args.g0_max),
            r_min: args.r_min,
            r_max: args.r_max,
            ..SearchBox::default()
        },
    }
}

pub fn optimize(args: &OptimizeArgs) -> Result<()> {
    if let Some(path) = &args.sweep {
        let spec = Spec::read(path)?;
        let grid = cvt_grid(&spec, &path.display().to_string())?;
        let req = request(args, *spec.grid().base());
        let problem = req.problem()?;
        return sweep(&spec, &grid, &problem, req.shape(problem).as_ref(), args);
    }
    let req = request(args, params_from_design_args(&args.design)?);
    let problem = req.problem()?;
    if let Some(n) = args.pareto {
        return pareto(&problem, n, args);
    }
    let (json, text) = req.run()?;
    match args.json {
        true => println!("{json}"),
        false => print!("{text}"),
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
    let extra: Vec<f64> = paper.map(|p| p.v_liftoff).into_iter().collect();
    let front = csea_sweep::execute::pool(args.threads)?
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
                json!({"min_v_liftoff": p.min_v, "g0": o.g0, "r": o.r,
                       "v_liftoff": o.v_liftoff, "v_max": o.v_max, "x_liftoff": o.x_liftoff,
                       "peak_output_force": o.peak_output_force, "converged": o.converged})
            })
            .collect();
        println!("{}", Value::Array(pts));
        return Ok(());
    }
    println!("Pareto front of take-off velocity against peak output force ({})", describe(problem));
    println!(
        "  {:>10} {:>10} {:>16} {:>12} {:>12} {:>10}",
        "g0", "r [1/m]", "v_liftoff [m/s]", "v_max [m/s]", "F_peak [N]", "converged"
    );
    for p in &front {
        let o = &p.optimum;
        println!(
            "  {:>10.5} {:>10.5} {:>16.6} {:>12.6} {:>12.6} {:>10}",
            o.g0, o.r, o.v_liftoff, o.v_max, o.peak_output_force, o.converged
        );
    }
    eprintln!("wrote {}.csv, {}.png, {}.svg", stem.display(), stem.display(), stem.display());
    Ok(())
}

fn sweep(
    spec: &Spec,
    grid: &csea_grid::Grid,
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
        .filter(|r| {
            matches!((&r.optimum, r.v_sea),
                (Ok(o), Some(s)) if s > problem.objective.velocity_of_line(o))
        })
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
