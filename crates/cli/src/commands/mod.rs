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

use csea_dynamics::{Assignment, Design, ParamName, ParamValue, Params, Transmission};
use csea_study::analysis::Request;
use csea_study::map::{MapRequest, Scale};

use crate::args::{Cli, Command, DesignArgs, ScaleArg, TransmissionArg};
use crate::output::Result;

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Stroke { design, json } => single::stroke(&design_from(&design)?, json),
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
        Command::Merge { dir, out, force } => sweep::merge(&dir, &out, force),
        Command::Info { results, spec } => sweep::info(&results, spec),
        Command::Fit { results, x, y, z, compare, model, exact, json, out, force } => {
            let req = Request::new(&x, &y, compare, model, exact).with_z(&z);
            fit::fit(&results, &req, json, out.as_deref(), force)
        }
        Command::Map { results, x, y, z, compare, by, scale, out, force } => {
            let scale = match scale {
                ScaleArg::Shared => Scale::Shared,
                ScaleArg::PerPanel => Scale::PerPanel,
            };
            map::map(&results, &MapRequest { x, y, z, compare, by, scale }, &out, force)
        }
        Command::Reproduce { out, spec, optimize_spec, families } => {
            reproduce::reproduce(&out, &spec, &optimize_spec, &families)
        }
        Command::Bench { designs, repeat, accuracy, analysis, euler_stride, json } => {
            match (accuracy, analysis) {
                (Some(target), _) => bench::equal_accuracy(target, euler_stride),
                (None, true) => bench::analysis(designs.unwrap_or(10_000_000)),
                (None, false) => bench::bench(designs.unwrap_or(1_000_000), repeat, json),
            }
        }
    }
}

/// The model defaults, changed by the explicit flags, then by each `--set` in order.
pub fn params_from_design_args(args: &DesignArgs) -> Result<Params> {
    let mut p = Params::default();
    if let Some(t) = args.transmission {
        p.transmission = match t {
            TransmissionArg::Cvt => Transmission::Cvt,
            TransmissionArg::Sea => Transmission::Sea,
        };
    }
    for (name, value) in [(ParamName::M2, args.m2), (ParamName::Km, args.km)] {
        if let Some(x) = value {
            p.set(name, ParamValue::Number(x))?;
        }
    }
    apply(&args.set, p)
}

fn apply(assignments: &[Assignment], mut p: Params) -> Result<Params> {
    for a in assignments {
        p.set(a.name, a.value)?;
    }
    Ok(p)
}

fn design_from(args: &DesignArgs) -> Result<Design> {
    Ok(params_from_design_args(args)?.validate()?)
}
