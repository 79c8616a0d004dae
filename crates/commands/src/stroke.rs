//! `stroke`: one stroke, every parameter and every outcome with its unit ([`stroke_text`]), or
//! one object of the same names ([`stroke_json`]).

use std::fmt::Write as _;

use csea_dynamics::{Design, OUTCOMES, Outcome, ParamName, Params, integrate};
use serde_json::{Map, Value, json};

use crate::{DesignRequest, Error, Report};

/// One stroke of a design.
#[derive(Debug, Clone, Default)]
pub struct StrokeRequest {
    pub design: DesignRequest,
}

impl StrokeRequest {
    /// Simulates the stroke: its parameters and outcomes as a value and as text.
    pub fn run(&self) -> Result<Report, Error> {
        let d = self.design.design()?;
        Ok(Report { value: stroke_json(&d), text: stroke_text(&d) })
    }
}

/// The parameters of a design as JSON values, keyed by their names.
pub fn params_json(p: &Params) -> Map<String, Value> {
    let mut m = match serde_json::to_value(p) {
        Ok(Value::Object(m)) => m,
        _ => unreachable!("parameters serialise to an object"),
    };
    // As a results file nulls them: the CVT's parameters of an SEA.
    for n in ParamName::ALL.into_iter().filter(|&n| !p.applies(n)) {
        m.insert(n.as_str().into(), Value::Null);
    }
    m
}

/// The outputs of a stroke ([`OUTCOMES`]) with their units; absent values (no lift-off) are
/// `None`.
fn outputs(o: &Outcome) -> impl Iterator<Item = (&'static str, Option<f64>, &'static str)> + '_ {
    OUTCOMES.iter().map(|c| (c.name, o.lift_off.and_then(|l| (c.get)(&l)), c.unit))
}

/// `csea stroke`'s table: every parameter and every output, with units.
pub fn stroke_text(design: &Design) -> String {
    let run = integrate(design);
    let p = design.params();
    let mut s = String::from("parameters\n");
    for n in p.set_names() {
        let _ = match p.applies(n) {
            true => writeln!(s, "  {:<24} {} {}", n.as_str(), p.get(n), n.unit()),
            // As a results file nulls it: an SEA has no CVT.
            false => writeln!(s, "  {:<24} - (the CVT's: not used by the SEA)", n.as_str()),
        };
    }
    s.push_str("outcome\n");
    let _ = writeln!(s, "  {:<24} {}", "status", run.outcome.status.as_str());
    let _ = writeln!(s, "  {:<24} {}", "steps", run.outcome.steps);
    let _ = writeln!(s, "  {:<24} {}", "rhs_evals", run.rhs_evals);
    let lifted = run.outcome.lift_off.is_some();
    for (name, value, unit) in outputs(&run.outcome) {
        let _ = match value {
            Some(x) => writeln!(s, "  {name:<24} {x:.6} {unit}"),
            None if lifted => writeln!(s, "  {name:<24} - (not defined for this design)"),
            None => writeln!(s, "  {name:<24} - (no lift-off)"),
        };
    }
    s
}

/// `csea stroke --json`: the parameters (the CVT's of an SEA null, as in a results file; an
/// infinite `force_limit`, no limit, is null: JSON has
/// no infinity), then `status`, `steps`, the outcomes (null without lift-off, and where an outcome
/// is not defined: the Joule heat where km = 0, the CVT's loss of an SEA) and `rhs_evals`.
pub fn stroke_json(design: &Design) -> Value {
    let run = integrate(design);
    let mut m = params_json(design.params());
    m.insert("status".into(), json!(run.outcome.status.as_str()));
    m.insert("steps".into(), json!(run.outcome.steps));
    for (name, value, _) in outputs(&run.outcome) {
        m.insert(name.into(), json!(value));
    }
    m.insert("rhs_evals".into(), json!(run.rhs_evals));
    Value::Object(m)
}
