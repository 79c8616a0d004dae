//! Single strokes: `stroke`, `table1`, `trace`, `kinematic`.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use csea_dynamics::paper::table1_comparison;
use csea_dynamics::{
    Design, Integrator, Outcome, ParamName, ParamValue, Params, integrate, kinematic_profile,
};
use serde_json::{Map, Value, json};

use csea_sweep::table;

use crate::output::{InputError, check_overwrite, write_atomic};

/// The parameters of a design as JSON values, keyed by their names.
pub(crate) fn params_json(p: &Params) -> Map<String, Value> {
    ParamName::ALL
        .into_iter()
        .map(|n| {
            let v = match p.get(n) {
                ParamValue::Number(x) => json!(x),
                other => json!(other.text()),
            };
            (n.as_str().to_string(), v)
        })
        .collect()
}

/// The outputs of a stroke, keyed by their names; absent values are `null`.
fn outcome_json(o: &Outcome) -> Map<String, Value> {
    let lo = o.lift_off.as_ref();
    let mut m = Map::new();
    m.insert("status".into(), json!(o.status.as_str()));
    m.insert("steps".into(), json!(o.steps));
    m.insert("v_max".into(), json!(lo.map(|l| l.v_max)));
    m.insert("t_liftoff".into(), json!(lo.map(|l| l.t_liftoff)));
    m.insert("height".into(), json!(lo.map(|l| l.height)));
    m.insert("peak_output_force".into(), json!(lo.map(|l| l.peak_output_force)));
    m.insert("peak_actuator_velocity".into(), json!(lo.map(|l| l.peak_actuator_velocity)));
    m
}

pub fn stroke(design: &Design, as_json: bool) -> Result<()> {
    let run = integrate(design);
    let outcome = run.outcome;
    let p = design.params();
    if as_json {
        let mut m = params_json(p);
        m.extend(outcome_json(&outcome));
        m.insert("rhs_evals".into(), json!(run.rhs_evals));
        println!("{}", Value::Object(m));
        return Ok(());
    }
    let mut s = String::new();
    writeln!(s, "parameters")?;
    for n in ParamName::ALL {
        writeln!(s, "  {:<24} {} {}", n.as_str(), p.get(n), n.unit())?;
    }
    writeln!(s, "outcome")?;
    writeln!(s, "  {:<24} {}", "status", outcome.status.as_str())?;
    writeln!(s, "  {:<24} {}", "steps", outcome.steps)?;
    writeln!(s, "  {:<24} {}", "rhs_evals", run.rhs_evals)?;
    let rows: [(&str, Option<f64>, &str); 5] = {
        let lo = outcome.lift_off;
        [
            ("v_max", lo.map(|l| l.v_max), "m/s"),
            ("t_liftoff", lo.map(|l| l.t_liftoff), "s"),
            ("height", lo.map(|l| l.height), "m"),
            ("peak_output_force", lo.map(|l| l.peak_output_force), "N"),
            ("peak_actuator_velocity", lo.map(|l| l.peak_actuator_velocity), "m/s"),
        ]
    };
    for (name, value, unit) in rows {
        match value {
            Some(x) => writeln!(s, "  {name:<24} {x:.6} {unit}")?,
            None => writeln!(s, "  {name:<24} - (no lift-off)")?,
        }
    }
    print!("{s}");
    Ok(())
}

pub fn table1(dt: f64, as_json: bool) -> Result<()> {
    let rows = table1_comparison(dt)?;
    if as_json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    let mut s = String::new();
    writeln!(
        s,
        "Table I and Simulation 2 of Sun & Zhou (TAROS 2024) against this engine (dt = {dt} s)"
    )?;
    writeln!(
        s,
        "{:<13} {:<24} {:>9} {:>10} {:>10} {:<4} {:<6} note",
        "case", "quantity", "paper", "engine", "diff", "unit", "agrees"
    )?;
    for r in &rows {
        let d = r.paper_decimals as usize;
        writeln!(
            s,
            "{:<13} {:<24} {:>9.d$} {:>10.4} {:>+10.4} {:<4} {:<6} {}",
            r.case,
            r.quantity,
            r.paper,
            r.engine,
            r.difference,
            r.unit,
            if r.agrees { "yes" } else { "no" },
            r.note,
        )?;
    }
    writeln!(s, "agrees: within one unit in the paper's last printed place.")?;
    print!("{s}");
    Ok(())
}

/// Whether `path` asks for parquet (by its extension); anything else is CSV.
fn is_parquet(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("parquet"))
}

/// Rows as CSV, a header of their field names first.
fn csv_bytes<T: serde::Serialize>(rows: &[T]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).context("encoding CSV")?;
    }
    w.into_inner().context("encoding CSV")
}

pub fn trace(design: &Design, out: &Path, force: bool) -> Result<()> {
    if design.params().integrator != Integrator::Euler {
        return Err(InputError(
            "trace records the states of the Euler scheme; use integrator=euler (the default)"
                .into(),
        )
        .into());
    }
    check_overwrite(out, force)?;
    let (outcome, samples) = csea_dynamics::simulate_traced(design);
    if is_parquet(out) {
        let df = table::trace_frame(&samples)?;
        table::write_frame_atomic(out, &df, Vec::new())?;
    } else {
        write_atomic(out, &csv_bytes(&samples)?)?;
    }
    eprintln!("wrote {} states ({}) to {}", samples.len(), outcome.status.as_str(), out.display());
    Ok(())
}

pub fn kinematic(params: &Params, points: usize, out: &Path, force: bool) -> Result<()> {
    check_overwrite(out, force)?;
    let profile = kinematic_profile(params, points)?;
    if is_parquet(out) {
        table::write_frame_atomic(out, &table::kinematic_frame(&profile)?, Vec::new())?;
    } else {
        write_atomic(out, &csv_bytes(&profile)?)?;
    }
    eprintln!("wrote {} points to {}", profile.len(), out.display());
    Ok(())
}

/// The convergence table of one design, as text.
pub fn convergence_text(rows: &[csea_dynamics::ConvergenceRow]) -> String {
    let f = |x: Option<f64>, d: usize| x.map_or("-".to_string(), |x| format!("{x:.d$}"));
    let mut s = format!(
        "{:<9} {:>8} {:>14} {:>14} {:>14} {:>12} {:>10}\n",
        "integrator",
        "dt [s]",
        "v_max [m/s]",
        "t_liftoff [s]",
        "peak F_out [N]",
        "v_max error",
        "rhs evals"
    );
    for r in rows {
        s.push_str(&format!(
            "{:<9} {:>8} {:>14} {:>14} {:>14} {:>12} {:>10}\n",
            r.integrator,
            r.dt.map_or("-".to_string(), |d| format!("{d:e}")),
            f(r.v_max, 9),
            f(r.t_liftoff, 9),
            f(r.peak_output_force, 6),
            r.v_max_error.map_or("-".to_string(), |e| format!("{e:+.2e}")),
            r.rhs_evals
        ));
    }
    s
}

pub fn converge(design: &Design, dts: &[f64], as_json: bool) -> Result<()> {
    let p = design.params();
    let tol = csea_dynamics::Tolerances { rtol: p.rtol, atol: p.atol };
    let rows = csea_dynamics::convergence(design, dts, tol)?;
    if as_json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        println!(
            "{} stroke, m2 = {} kg, km = {} N·s/m; reference: adaptive, rtol {:e}, atol {:e}",
            p.transmission, p.m2, p.km, p.rtol, p.atol
        );
        print!("{}", convergence_text(&rows));
    }
    Ok(())
}
