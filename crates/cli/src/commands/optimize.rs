//! `csea optimize`: the flags as a [`csea_commands::optimize::OptimizeRequest`], then one design,
//! a Pareto front, or every design of a grid.

use std::path::PathBuf;

use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

use csea_commands::Error;
use csea_commands::optimize::{MapJob, ObjectiveKind, OptimizeRequest, Pareto, Shape};
use csea_grid::Spec;
use csea_optimize::SearchBox;
use csea_sweep::SweepError;

use super::design_request;
use crate::args::{BreakevenArgs, Constraint, ObjectiveArg, OptimizeArgs, ProfileArg};
use crate::output::{
    Result, check_overwrite, engine, interrupted, stop_on_signals, write, write_all,
};
use csea_sweep::progress::progress;

/// The request the flags describe.
fn request(args: &OptimizeArgs) -> OptimizeRequest {
    OptimizeRequest {
        design: design_request(&args.design),
        objective: match args.objective {
            ObjectiveArg::MaxHeight => ObjectiveKind::MaxHeight,
            ObjectiveArg::MaxTakeoffVelocity => ObjectiveKind::MaxTakeoffVelocity,
            ObjectiveArg::MaxV => ObjectiveKind::MaxV,
            ObjectiveArg::MinPeakForce => ObjectiveKind::MinPeakForce,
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
        profile: match args.profile {
            ProfileArg::Linear => Shape::Linear,
            ProfileArg::Knots => Shape::Knots,
        },
        knots: args.knots,
        gr: (Some(args.gr_min), Some(args.gr_max)),
        search: SearchBox {
            g0: (args.g0_min, args.g0_max),
            r_min: args.r_min,
            r_max: args.r_max,
            ..SearchBox::default()
        },
    }
}

pub fn optimize(args: &OptimizeArgs) -> Result<()> {
    if !args.vary.is_empty() {
        return codesign(args);
    }
    if let Some(Constraint::Outcome { name, .. }) =
        args.constraints.iter().find(|c| matches!(c, Constraint::Outcome { .. }))
    {
        return Err(Error::input(
            format!("--constraint on {name}"),
            "a bound on any outcome goes with --vary; the CVT searches keep the take-off \
             velocity (write v_liftoff>=V) and bound the force (peak_output_force<=F)",
        ));
    }
    let req = request(args);
    if let Some(path) = &args.sweep {
        let spec = csea_commands::designs::read_spec(path)?;
        return sweep(MapRequest::Cvt(&req), &spec, &path.display().to_string(), args);
    }
    if let Some(n) = args.pareto {
        return pareto(&req, n, args);
    }
    let report = req.run()?;
    match args.json {
        true => println!("{}", report.value),
        false => print!("{}", report.text),
    }
    Ok(())
}

fn pareto(req: &OptimizeRequest, n: usize, args: &OptimizeArgs) -> Result<()> {
    let stem = args.out.clone().unwrap_or_else(|| PathBuf::from("results").join("pareto"));
    let name = stem.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let dir = stem.parent().map(PathBuf::from).unwrap_or_default();
    for file in Pareto::file_names(&name) {
        check_overwrite(&dir.join(file), args.force)?;
    }
    let front = req.pareto(n, args.threads, &name)?;
    write_all(&dir, &front.files)?;
    match args.json {
        true => println!("{}", front.report.value),
        false => {
            print!("{}", front.report.text);
            eprintln!(
                "wrote {}.csv, {}.png, {}.svg",
                stem.display(),
                stem.display(),
                stem.display()
            );
        }
    }
    Ok(())
}

/// The map's request: the best CVT of every design, or the co-design of every design.
enum MapRequest<'a> {
    Cvt(&'a OptimizeRequest),
    CoDesign(&'a csea_commands::codesign::CoDesignRequest),
}

fn sweep(req: MapRequest, spec: &Spec, label: &str, args: &OptimizeArgs) -> Result<()> {
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("results").join(format!("{}.optimize.parquet", spec.name))
    });
    // SIGTERM and SIGINT stop the map at its next chunk, the finished ones kept.
    let stop = Arc::new(AtomicUsize::new(0));
    let job =
        MapJob { out: &out, resume: args.resume, force: args.force && !args.resume, stop: &stop };
    let threads = args.threads;
    if args.dry_run {
        let plan = match req {
            MapRequest::Cvt(r) => r.map_plan(spec, label, threads, &engine(), &job)?,
            MapRequest::CoDesign(r) => r.map_plan(spec, label, threads, &engine(), &job)?,
        };
        print!("{plan}");
        return Ok(());
    }
    check_overwrite(&out, args.force || args.resume)?;
    stop_on_signals(&stop, &out)?;
    let started = std::time::Instant::now();
    let bar = progress("optimize", args.quiet);
    let map = match req {
        MapRequest::Cvt(r) => r.map(spec, label, threads, bar.as_ref(), &engine(), &job),
        MapRequest::CoDesign(r) => r.map(spec, label, threads, bar.as_ref(), &engine(), &job),
    };
    let map = match map {
        Err(Error::Sweep(SweepError::Stopped { done, total })) => {
            return Err(interrupted("motors", done, total, &stop));
        }
        m => m?,
    };
    drop(bar);
    write(&out, &map.bytes)?;
    let (t, n) = (started.elapsed().as_secs_f64(), map.designs);
    eprintln!("wrote {n} designs to {} in {t:.1} s: {}", out.display(), map.summary);
    map.written()?;
    Ok(())
}

/// `optimize --vary`: the co-design the flags describe, run and printed.
fn codesign(args: &OptimizeArgs) -> Result<()> {
    use csea_commands::codesign::{BoundRequest, CoDesignRequest, VaryRequest};
    use csea_optimize::codesign::Sense;
    if args.profile == ProfileArg::Knots {
        return Err(Error::input(
            "--profile knots with --vary",
            "co-design varies parameters of the linear CVT (g0, r) or of the knots (gr_0 …) \
             named by --vary; set profile and knots with --set",
        ));
    }
    let (objective, sense) = match (&args.maximize, &args.minimize) {
        (Some(o), _) => (o.clone(), Sense::Maximize),
        (None, Some(o)) => (o.clone(), Sense::Minimize),
        (None, None) => match args.objective {
            ObjectiveArg::MaxHeight => ("apex_height".into(), Sense::Maximize),
            ObjectiveArg::MaxTakeoffVelocity => ("v_liftoff".into(), Sense::Maximize),
            ObjectiveArg::MaxV => ("v_max".into(), Sense::Maximize),
            ObjectiveArg::MinPeakForce => ("peak_output_force".into(), Sense::Minimize),
        },
    };
    let mut bounds = Vec::new();
    for c in &args.constraints {
        let (outcome, at_most, value) = match *c {
            Constraint::MinV(v) => ("v_liftoff", false, v),
            Constraint::MaxForce(f) => ("peak_output_force", true, f),
            Constraint::Outcome { name, at_most, value } => (name, at_most, value),
            Constraint::EqualStroke | Constraint::FullTravel => {
                return Err(Error::input(
                    "--constraint equal-stroke/full-travel with --vary",
                    "those shape the CVT searches; bound outcomes instead (e.g. x_liftoff>=0.2)",
                ));
            }
        };
        bounds.push(BoundRequest { outcome: outcome.into(), at_most, value });
    }
    let req = CoDesignRequest {
        design: design_request(&args.design),
        vary: args.vary.iter().map(|v| VaryRequest { name: v.name, range: v.range }).collect(),
        objective,
        sense,
        bounds,
    };
    if let Some(path) = &args.sweep {
        let spec = csea_commands::designs::read_spec(path)?;
        return sweep(MapRequest::CoDesign(&req), &spec, &path.display().to_string(), args);
    }
    let report = req.run()?;
    match args.json {
        true => println!("{}", report.value),
        false => print!("{}", report.text),
    }
    Ok(())
}

/// `csea breakeven`: the tie the flags describe, found and printed.
pub fn breakeven(args: &BreakevenArgs) -> Result<()> {
    let req = csea_commands::breakeven::BreakevenRequest {
        design: design_request(&args.design),
        param: args.param.clone(),
        range: (args.range.0, args.range.1),
        compare: (args.compare.axis.clone(), args.compare.a.clone(), args.compare.b.clone()),
        z: args.z.clone(),
        tol: args.tol,
    };
    let report = req.run()?;
    match args.json {
        true => println!("{}", report.value),
        false => print!("{}", report.text),
    }
    Ok(())
}
