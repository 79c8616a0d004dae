//! One module per subcommand; `run` dispatches. Flags become library inputs here, before any work
//! starts.

mod bench;
mod fit;
mod map;
mod optimize;
mod reproduce;
mod single;
mod slurm;
mod sweep;

use csea_commands::DesignRequest;
use csea_commands::fit::FitRequest;
use csea_commands::map::{MapRequest, Scale};
use csea_dynamics::{Assignment, Design, ParamName, ParamValue, Params, Transmission};

use crate::args::{Cli, Command, DesignArgs, MapArgs, ScaleArg, TransmissionArg};
use crate::output::Result;

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Stroke { design, json } => single::stroke(design_request(&design), json),
        Command::Table1 { dt, json } => single::table1(dt, json),
        Command::Converge { design, dts, json } => {
            single::converge(&design_from(&design)?, &dts, json)
        }
        Command::Trace { design, out, force } => single::trace(&design_from(&design)?, &out, force),
        Command::Kinematic { out, points, set, force } => {
            single::kinematic(&apply(&set, Params::default())?, points, &out, force)
        }
        Command::Sweep(args) => sweep::sweep(&args),
        Command::Slurm(args) => slurm::slurm(&args),
        Command::Optimize(args) => optimize::optimize(&args),
        Command::Breakeven(args) => optimize::breakeven(&args),
        Command::Merge { dir, out, force } => sweep::merge(&dir, &out, force),
        Command::Info { results, spec } => sweep::info(&results, spec),
        Command::Verify { results, resimulate, json } => sweep::verify(&results, &resimulate, json),
        Command::Fit { results, x, y, z, compare, model, exact, json, out, force } => {
            let req = FitRequest { x, y, z, compare, model, exact };
            fit::fit(&results, &req, json, out.as_deref(), force)
        }
        Command::Sensitivity {
            results,
            z,
            compare,
            bootstrap,
            level,
            seed,
            no_lift_off,
            saltelli,
            params,
            second_order,
            json,
            out,
            force,
        } => {
            use csea_commands::sensitivity::{
                Bootstrap, NoLiftOff, SensitivityRequest, StatedLayout,
            };
            let req = SensitivityRequest {
                z,
                compare,
                bootstrap: Bootstrap { resamples: bootstrap, level, seed },
                no_lift_off: NoLiftOff::parse(&no_lift_off)?,
                layout: saltelli.map(|base| StatedLayout { base, params, second_order }),
            };
            if let Some(dir) = &out {
                for f in ["sensitivity.png", "sensitivity.svg"] {
                    crate::output::check_overwrite(&dir.join(f), force)?;
                }
            }
            let report = req.run(&results)?;
            if let Some(dir) = &out {
                crate::output::write_all(dir, &req.chart(&report)?)?;
            }
            match json {
                true => println!("{}", serde_json::to_string_pretty(&report.value)?),
                false => print!("{}", report.text),
            }
            Ok(())
        }
        Command::Map(MapArgs { results, x, y, z, compare, by, at, scale, out, force }) => {
            let scale = match scale {
                ScaleArg::Shared => Scale::Shared,
                ScaleArg::PerPanel => Scale::PerPanel,
            };
            map::map(&results, &MapRequest { x, y, z, compare, by, at, scale }, &out, force)
        }
        Command::Reproduce { out, spec, optimize_spec, families, sensitivity_spec } => {
            reproduce::reproduce(&out, &spec, &optimize_spec, &families, &sensitivity_spec)
        }
        Command::Bench { table: Some(path), .. } => bench::table(&path),
        Command::Bench {
            designs,
            repeat,
            accuracy,
            analysis,
            euler_stride,
            json,
            reproduce,
            ..
        } => match (accuracy, analysis) {
            (Some(target), _) => bench::equal_accuracy(target, euler_stride),
            (None, true) => bench::analysis(designs.unwrap_or(10_000_000)),
            (None, false) => bench::bench(designs.unwrap_or(1_000_000), repeat, reproduce, json),
        },
    }
}

/// The design the flags describe: the model defaults changed by `--transmission`, `--m2`, `--km`
/// and then each `--set`, in order.
pub fn design_request(args: &DesignArgs) -> DesignRequest {
    let transmission = args.transmission.map(|t| match t {
        TransmissionArg::Cvt => Transmission::Cvt,
        TransmissionArg::Sea => Transmission::Sea,
    });
    let flags = [
        transmission.map(|t| (ParamName::Transmission, ParamValue::Transmission(t))),
        args.m2.map(|x| (ParamName::M2, ParamValue::Number(x))),
        args.km.map(|x| (ParamName::Km, ParamValue::Number(x))),
    ];
    let set = flags.into_iter().flatten().map(|(name, value)| Assignment { name, value });
    DesignRequest { set: set.chain(args.set.iter().copied()).collect() }
}

fn apply(assignments: &[Assignment], mut p: Params) -> Result<Params> {
    for a in assignments {
        p.set(a.name, a.value)?;
    }
    Ok(p)
}

fn design_from(args: &DesignArgs) -> Result<Design> {
    design_request(args).design()
}
