//! Single strokes: `stroke`, `table1`, `converge`, `trace`, `kinematic`.

use std::fmt::Write as _;
use std::path::Path;

use csea_dynamics::paper::table1_comparison;
use csea_dynamics::{Design, Integrator, Outcome, Params, integrate};
use csea_study::Error;
use csea_study::paper::{kinematic_bytes, trace_bytes};
use csea_study::table::{comparison_table, convergence_table};
use serde_json::{Map, Value, json};

use crate::output::{Result, check_overwrite, csv_bytes, is_parquet, write};

/// The parameters of a design as JSON values, keyed by their names.
pub(crate) fn params_json(p: &Params) -> Map<String, Value> {
    match serde_json::to_value(p) {
        Ok(Value::Object(m)) => m,
        _ => unreachable!("parameters serialise to an object"),
    }
}

/// The outputs of a stroke with their units; absent values (no lift-off) are `None`.
fn outputs(o: &Outcome) -> [(&'static str, Option<f64>, &'static str); 5] {
    let lo = o.lift_off;
    [
        ("v_max", lo.map(|l| l.v_max), "m/s"),
        ("t_liftoff", lo.map(|l| l.t_liftoff), "s"),
        ("height", lo.map(|l| l.height), "m"),
        ("peak_output_force", lo.map(|l| l.peak_output_force), "N"),
        ("peak_actuator_velocity", lo.map(|l| l.peak_actuator_velocity), "m/s"),
    ]
}

/// `csea stroke`'s table: every parameter and every output, with units.
pub(crate) fn stroke_text(design: &Design) -> String {
    let run = integrate(design);
    let p = design.params();
    let mut s = String::from("parameters\n");
    for n in p.set_names() {
        let _ = writeln!(s, "  {:<24} {} {}", n.as_str(), p.get(n), n.unit());
    }
    s.push_str("outcome\n");
    let _ = writeln!(s, "  {:<24} {}", "status", run.outcome.status.as_str());
    let _ = writeln!(s, "  {:<24} {}", "steps", run.outcome.steps);
    let _ = writeln!(s, "  {:<24} {}", "rhs_evals", run.rhs_evals);
    for (name, value, unit) in outputs(&run.outcome) {
        let _ = match value {
            Some(x) => writeln!(s, "  {name:<24} {x:.6} {unit}"),
            None => writeln!(s, "  {name:<24} - (no lift-off)"),
        };
    }
    s
}

pub fn stroke(design: &Design, as_json: bool) -> Result<()> {
    if !as_json {
        print!("{}", stroke_text(design));
        return Ok(());
    }
    let run = integrate(design);
    let mut m = params_json(design.params());
    m.insert("status".into(), json!(run.outcome.status.as_str()));
    m.insert("steps".into(), json!(run.outcome.steps));
    for (name, value, _) in outputs(&run.outcome) {
        m.insert(name.into(), json!(value));
    }
    m.insert("rhs_evals".into(), json!(run.rhs_evals));
    println!("{}", Value::Object(m));
    Ok(())
}

pub fn table1(dt: f64, as_json: bool) -> Result<()> {
    let rows = table1_comparison(dt)?;
    if as_json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!(
        "Table I and Simulation 2 of Sun & Zhou (TAROS 2024) against this engine (dt = {dt} s)"
    );
    print!("{}", comparison_table(&rows).text(0));
    println!("agrees: within one unit in the paper's last printed place.");
    Ok(())
}

pub fn trace(design: &Design, out: &Path, force: bool) -> Result<()> {
    if design.params().integrator != Integrator::Euler {
        return Err(Error::input(
            "trace with integrator=adaptive",
            "trace records the states of the Euler scheme; use integrator=euler (the default)",
        ));
    }
    check_overwrite(out, force)?;
    let (outcome, samples) = csea_dynamics::simulate_traced(design);
    let bytes = if is_parquet(out) { trace_bytes(&samples)? } else { csv_bytes(&samples)? };
    write(out, &bytes)?;
    eprintln!("wrote {} states ({}) to {}", samples.len(), outcome.status.as_str(), out.display());
    Ok(())
}

pub fn kinematic(params: &Params, points: usize, out: &Path, force: bool) -> Result<()> {
    check_overwrite(out, force)?;
    let profile = csea_dynamics::kinematic_profile(params, points)?;
    let bytes = if is_parquet(out) { kinematic_bytes(&profile)? } else { csv_bytes(&profile)? };
    write(out, &bytes)?;
    eprintln!("wrote {} points to {}", profile.len(), out.display());
    Ok(())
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
        print!("{}", convergence_table(&[("", &rows)]).text(0));
    }
    Ok(())
}
