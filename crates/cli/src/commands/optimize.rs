//! `csea optimize`: the best CVT for one design, for every design of a grid, or as a Pareto front.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use csea_dynamics::{Integrator, ParamValue, Params, Transmission, integrate};
use csea_optimize::{
    Objective, OptimizeError, Optimum, PAPER_G0, PAPER_R, Problem, SearchBox, optimize_all,
};
use csea_sweep::table::{ColumnData, write_columns};
use csea_sweep::{Grid, Spec};
use serde_json::{Value, json};

use super::params_from_design_args;
use crate::args::{ObjectiveArg, OptimizeArgs};
use crate::output::{InputError, check_overwrite, write_atomic};

/// The problem the flags describe, for the base design they give (its G0 and R are searched).
fn problem_from(args: &OptimizeArgs, mut base: Params) -> Result<Problem> {
    if matches!(args.design.transmission, Some(crate::args::TransmissionArg::Sea)) {
        return Err(InputError(
            "--transmission sea: optimize searches the CVT's (G0, R); the SEA has none (its v_max \
             is reported beside the optimum)"
                .into(),
        )
        .into());
    }
    for a in &args.design.set {
        let name = a.split('=').next().unwrap_or("").trim();
        if name == "g0" || name == "r" || name == "transmission" {
            return Err(InputError(format!(
                "--set {a}: optimize chooses {name} itself; bound the search with --g0-min, \
                 --g0-max, --r-min, --r-max instead"
            ))
            .into());
        }
    }
    base.transmission = Transmission::Cvt;
    // The adaptive integrator (smooth v_max) unless the user chose one.
    if !args.design.set.iter().any(|a| a.trim_start().starts_with("integrator")) {
        base.integrator = Integrator::Adaptive;
    }
    let mut min_v = None;
    let mut equal_stroke = false;
    for c in &args.constraints {
        let text: String = c.chars().filter(|ch| !ch.is_whitespace()).collect();
        if text == "equal-stroke" {
            equal_stroke = true;
        } else if let Some(v) = text.strip_prefix("v_max>=") {
            let v: f64 = v.parse().map_err(|_| {
                InputError(format!("--constraint {c}: expected v_max>=V with V a number in m/s"))
            })?;
            min_v = Some(v);
        } else {
            return Err(InputError(format!(
                "--constraint {c}: unknown; allowed are `v_max>=V` (m/s) and `equal-stroke`"
            ))
            .into());
        }
    }
    let objective = match (args.objective, min_v) {
        (ObjectiveArg::MaxV, None) => Objective::MaxV,
        (ObjectiveArg::MaxV, Some(_)) => {
            return Err(InputError(
                "--constraint v_max>=V goes with --objective min-peak-force (max-v maximises v_max)"
                    .into(),
            )
            .into());
        }
        (ObjectiveArg::MinPeakForce, Some(v)) => Objective::MinPeakForce { min_v: v },
        (ObjectiveArg::MinPeakForce, None) => {
            return Err(InputError(
                "--objective min-peak-force needs --constraint v_max>=V: the velocity to keep \
                 (without one, the least force is a CVT that barely lifts off)"
                    .into(),
            )
            .into());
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

fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    if threads == Some(0) {
        return Err(InputError("--threads 0: give at least 1".into()).into());
    }
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        b = b.num_threads(t);
    }
    Ok(b.build()?)
}

pub fn optimize(args: &OptimizeArgs) -> Result<()> {
    if let Some(path) = &args.sweep {
        let spec = Spec::read(path)?;
        use csea_dynamics::ParamName;
        if let Some(a) =
            spec.grid().axes().iter().find(|a| matches!(a.name, ParamName::G0 | ParamName::R))
        {
            return Err(InputError(format!(
                "{}: axis {}: optimize chooses g0 and r itself, so they cannot be axes of the \
                 grid; bound the search with --g0-min, --g0-max, --r-min, --r-max",
                path.display(),
                a.name.as_str()
            ))
            .into());
        }
        let problem = problem_from(args, spec.grid().base().to_owned())?;
        return sweep(&spec, &problem, args);
    }
    let problem = problem_from(args, params_from_design_args(&args.design)?)?;
    if let Some(n) = args.pareto {
        if n < 2 {
            return Err(InputError(format!("--pareto {n}: give at least 2 points")).into());
        }
        return pareto(&problem, n, args);
    }
    let opt = csea_optimize::optimize(&problem)?;
    let paper = at(&problem.base, Some((PAPER_G0, PAPER_R)));
    let sea = at(&problem.base, None);
    if args.json {
        println!("{}", optimum_json(&problem, &opt, paper, sea));
        return Ok(());
    }
    let (what, unit) = match problem.objective {
        Objective::MaxV => ("largest v_max", "m/s"),
        Objective::MinPeakForce { .. } => ("least peak output force", "N"),
    };
    println!("best CVT ({what}): {}", describe(&problem));
    println!("  g0                     {:.6}", opt.g0);
    println!("  r                      {:.6} 1/m", opt.r);
    println!("  v_max                  {:.6} m/s", opt.v_max);
    println!("  peak_output_force      {:.6} N", opt.peak_output_force);
    println!("  objective              {:.6} {unit}", opt.objective);
    println!(
        "  search                 {} iterations from the best start, {} strokes, converged: {}",
        opt.iterations, opt.evaluations, opt.converged
    );
    if opt.g0_at_bound || opt.r_at_bound {
        println!(
            "  at a bound of the box: {}{}",
            if opt.g0_at_bound { "g0 " } else { "" },
            if opt.r_at_bound {
                "r (its lower bound, or the gear-ratio limit / --r-max)"
            } else {
                ""
            }
        );
    }
    let show = |label: &str, l: Option<(f64, f64)>| match l {
        Some((v, f)) => println!("  {label:<22} v_max {v:.6} m/s, peak force {f:.6} N"),
        None => println!("  {label:<22} no lift-off"),
    };
    show("paper's CVT (2, 9.9)", paper);
    show("SEA", sea);
    Ok(())
}

/// (v_max, peak force) of the base design with the CVT (g0, r), or as an SEA (`None`).
fn at(base: &Params, cvt: Option<(f64, f64)>) -> Option<(f64, f64)> {
    let p = match cvt {
        Some((g0, r)) => Params { transmission: Transmission::Cvt, g0, r, ..*base },
        None => Params { transmission: Transmission::Sea, ..*base },
    };
    let l = integrate(&p.validate().ok()?).outcome.lift_off?;
    Some((l.v_max, l.peak_output_force))
}

fn describe(p: &Problem) -> String {
    let s = &p.search;
    let r_hi = match s.r_max {
        Some(m) => format!("min({m}, {} g0²/(2·stroke))", s.r_limit_fraction),
        None => format!("{} g0²/(2·stroke)", s.r_limit_fraction),
    };
    let mut text = match p.objective {
        Objective::MaxV => "max-v".to_string(),
        Objective::MinPeakForce { min_v } => format!("min-peak-force with v_max >= {min_v} m/s"),
    };
    text.push_str(&format!("; g0 in [{}, {}], r in [{}, {r_hi}]", s.g0.0, s.g0.1, s.r_min));
    if p.equal_stroke {
        text.push_str(", equal stroke");
    }
    text.push_str(&format!(", integrator {}", p.base.integrator.name()));
    text
}

fn optimum_json(
    problem: &Problem,
    o: &Optimum,
    paper: Option<(f64, f64)>,
    sea: Option<(f64, f64)>,
) -> Value {
    let pair = |x: Option<(f64, f64)>| {
        x.map_or(Value::Null, |(v, f)| json!({ "v_max": v, "peak_output_force": f }))
    };
    json!({
        "g0": o.g0,
        "r": o.r,
        "v_max": o.v_max,
        "peak_output_force": o.peak_output_force,
        "converged": o.converged,
        "objective": match problem.objective {
            Objective::MaxV => "max-v",
            Objective::MinPeakForce { .. } => "min-peak-force",
        },
        "objective_value": o.objective,
        "iterations": o.iterations,
        "evaluations": o.evaluations,
        "g0_at_bound": o.g0_at_bound,
        "r_at_bound": o.r_at_bound,
        "min_v": match problem.objective {
            Objective::MinPeakForce { min_v } => json!(min_v),
            Objective::MaxV => Value::Null,
        },
        "equal_stroke": problem.equal_stroke,
        "search": {
            "g0_min": problem.search.g0.0,
            "g0_max": problem.search.g0.1,
            "r_min": problem.search.r_min,
            "r_max": problem.search.r_max,
            "r_limit_fraction": problem.search.r_limit_fraction,
        },
        "paper_cvt": pair(paper),
        "sea": pair(sea),
        "params": super::single::params_json(&Params { g0: o.g0, r: o.r, ..problem.base }),
    })
}

fn pareto(problem: &Problem, n: usize, args: &OptimizeArgs) -> Result<()> {
    let stem = args.out.clone().unwrap_or_else(|| PathBuf::from("results").join("pareto"));
    let csv_path = stem.with_extension("csv");
    for p in [csv_path.clone(), stem.with_extension("png"), stem.with_extension("svg")] {
        check_overwrite(&p, args.force)?;
    }
    let paper = at(&problem.base, Some((PAPER_G0, PAPER_R)));
    let extra: Vec<f64> = paper.map(|p| p.0).into_iter().collect();
    let front = pool(args.threads)?.install(|| csea_optimize::pareto(problem, n, &extra))?;
    let sea = at(&problem.base, None);
    write_pareto(&stem, problem, &front, paper, sea)?;
    if args.json {
        let pts: Vec<Value> = front
            .iter()
            .map(|p| {
                json!({"min_v": p.min_v, "g0": p.optimum.g0, "r": p.optimum.r,
                       "v_max": p.optimum.v_max, "peak_output_force": p.optimum.peak_output_force,
                       "converged": p.optimum.converged})
            })
            .collect();
        println!("{}", Value::Array(pts));
    } else {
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
        eprintln!("wrote {}, {}.png, {}.svg", csv_path.display(), stem.display(), stem.display());
    }
    Ok(())
}

/// STEM.csv (one row per front point) and the figure STEM.png / STEM.svg.
pub(crate) fn write_pareto(
    stem: &Path,
    problem: &Problem,
    front: &[csea_optimize::ParetoPoint],
    paper: Option<(f64, f64)>,
    sea: Option<(f64, f64)>,
) -> Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["min_v", "g0", "r", "v_max", "peak_output_force", "converged"])?;
    for p in front {
        let o = &p.optimum;
        w.write_record([
            p.min_v.to_string(),
            o.g0.to_string(),
            o.r.to_string(),
            o.v_max.to_string(),
            o.peak_output_force.to_string(),
            o.converged.to_string(),
        ])?;
    }
    write_atomic(&stem.with_extension("csv"), &w.into_inner()?)?;
    let pts: Vec<(f64, f64)> =
        front.iter().map(|p| (p.optimum.v_max, p.optimum.peak_output_force)).collect();
    let title = format!(
        "Best CVT: v_max against peak output force (m2 = {} kg, km = {} N·s/m)",
        problem.base.m2, problem.base.km
    );
    csea_figures::pareto(
        stem,
        &csea_figures::ParetoFront { title: &title, front: &pts, paper_cvt: paper, sea },
    )?;
    Ok(())
}

/// One design of an optimised grid.
pub(crate) struct MapRow {
    pub params: Params,
    pub optimum: Result<Optimum, OptimizeError>,
    /// v_max with the paper's CVT and as an SEA (None: no lift-off).
    pub v_paper: Option<f64>,
    pub v_sea: Option<f64>,
}

/// The grid of `spec` without its transmission axis (the CVT is what is optimised).
pub(crate) fn cvt_grid(spec: &Spec) -> Grid {
    let axes = spec
        .grid()
        .axes()
        .iter()
        .filter(|a| a.name != csea_dynamics::ParamName::Transmission)
        .cloned()
        .collect();
    Grid::new(*spec.grid().base(), axes).expect("a sub-grid of a valid grid")
}

/// The optimum of every design of `grid`, in parallel (on the current rayon pool).
pub(crate) fn optimum_map(grid: &Grid, template: &Problem) -> Vec<MapRow> {
    let problems: Vec<Problem> = (0..grid.len())
        .map(|id| {
            let mut base = grid.params(id);
            base.transmission = Transmission::Cvt;
            base.integrator = template.base.integrator;
            Problem { base, ..*template }
        })
        .collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let total = problems.len();
    let report = |n: usize| {
        let d = done.fetch_add(n, std::sync::atomic::Ordering::Relaxed) + n;
        if d % (total / 4).max(1) == 0 || d == total {
            eprintln!("optimize: {d}/{total} designs");
        }
    };
    let optima = optimize_all(&problems, &report);
    use rayon::prelude::*;
    problems
        .par_iter()
        .zip(optima)
        .map(|(p, optimum)| MapRow {
            params: p.base,
            optimum,
            v_paper: at(&p.base, Some((PAPER_G0, PAPER_R))).map(|x| x.0),
            v_sea: at(&p.base, None).map(|x| x.0),
        })
        .collect()
}

fn sweep(spec: &Spec, problem: &Problem, args: &OptimizeArgs) -> Result<()> {
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("results").join(format!("{}.optimize.parquet", spec.name))
    });
    check_overwrite(&out, args.force)?;
    let grid = cvt_grid(spec);
    let started = std::time::Instant::now();
    let rows = pool(args.threads)?.install(|| optimum_map(&grid, problem));
    write_map(&out, spec, &grid, problem, &rows)?;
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

/// The parquet table of an optimised grid (columns in the README, "Optimising the CVT").
pub(crate) fn write_map(
    out: &Path,
    spec: &Spec,
    grid: &Grid,
    problem: &Problem,
    rows: &[MapRow],
) -> Result<()> {
    let mut cols: Vec<(String, ColumnData)> = Vec::new();
    cols.push(("design".into(), ColumnData::U64((0..rows.len() as u64).collect())));
    for axis in grid.axes() {
        let vals: Vec<ParamValue> = rows.iter().map(|r| r.params.get(axis.name)).collect();
        let data = if axis.name.is_numeric() {
            ColumnData::F64(
                vals.iter()
                    .map(|v| if let ParamValue::Number(x) = v { *x } else { f64::NAN })
                    .collect(),
            )
        } else {
            ColumnData::Str(vals.iter().map(|v| v.text().unwrap_or("").to_string()).collect())
        };
        cols.push((axis.name.as_str().into(), data));
    }
    let opt = |f: fn(&Optimum) -> f64| -> ColumnData {
        ColumnData::OptF64(rows.iter().map(|r| r.optimum.as_ref().ok().map(f)).collect())
    };
    let flag = |f: fn(&Optimum) -> bool| -> ColumnData {
        ColumnData::Bool(rows.iter().map(|r| r.optimum.as_ref().is_ok_and(f)).collect())
    };
    cols.push(("g0".into(), opt(|o| o.g0)));
    cols.push(("r".into(), opt(|o| o.r)));
    cols.push(("v_max".into(), opt(|o| o.v_max)));
    cols.push(("peak_output_force".into(), opt(|o| o.peak_output_force)));
    cols.push(("objective".into(), opt(|o| o.objective)));
    cols.push((
        "iterations".into(),
        ColumnData::U64(
            rows.iter().map(|r| r.optimum.as_ref().map_or(0, |o| o.iterations)).collect(),
        ),
    ));
    cols.push((
        "evaluations".into(),
        ColumnData::U64(
            rows.iter().map(|r| r.optimum.as_ref().map_or(0, |o| o.evaluations)).collect(),
        ),
    ));
    cols.push(("converged".into(), flag(|o| o.converged)));
    cols.push(("g0_at_bound".into(), flag(|o| o.g0_at_bound)));
    cols.push(("r_at_bound".into(), flag(|o| o.r_at_bound)));
    cols.push((
        "v_max_paper_cvt".into(),
        ColumnData::OptF64(rows.iter().map(|r| r.v_paper).collect()),
    ));
    cols.push(("v_max_sea".into(), ColumnData::OptF64(rows.iter().map(|r| r.v_sea).collect())));
    let gain = |other: fn(&MapRow) -> Option<f64>| -> ColumnData {
        ColumnData::OptF64(
            rows.iter()
                .map(|r| match (&r.optimum, other(r)) {
                    (Ok(o), Some(v)) => Some(o.v_max - v),
                    _ => None,
                })
                .collect(),
        )
    };
    cols.push(("gain_over_paper_cvt".into(), gain(|r| r.v_paper)));
    cols.push(("gain_over_sea".into(), gain(|r| r.v_sea)));
    cols.push((
        "status".into(),
        ColumnData::Str(
            rows.iter()
                .map(|r| match &r.optimum {
                    Ok(_) => "ok".to_string(),
                    Err(e) => e.to_string(),
                })
                .collect(),
        ),
    ));
    let engine = super::sweep::engine();
    let mut kv = csea_sweep::table::provenance(&spec.text, &spec.sha256, grid, &engine, 0);
    kv.push((csea_sweep::table::keys::OPTIMIZE.into(), describe(problem)));
    write_columns(out, cols, kv).with_context(|| format!("writing {}", out.display()))?;
    Ok(())
}
