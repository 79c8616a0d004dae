//! Beyond the paper: what a real build changes. The energy budget of the paper's four strokes
//! (Euler at the paper's dt, as docs/model.md defines it); a fair comparison on Simulation 2's
//! motor, where the SEA gets its best spring too and the C-SEA's spring and line are tuned
//! together under the best SEA's peak output force; and the CVT efficiency and driver force limit
//! at which the C-SEA's advantage is gone (`csea breakeven`). Every number a stroke of this run.

use csea_dynamics::{Integrator, LiftOff, ParamName, ParamValue, Params, Transmission, integrate};
use csea_optimize::breakeven::{Breakeven, Tie, breakeven};
use csea_optimize::codesign::{Bound, CoDesign, Sense, Side, Vary, codesign};
use serde::Serialize;

use csea_study::Error;

/// The section.
#[derive(Debug, Serialize)]
pub struct RealBuildSection {
    pub budgets: Vec<Budget>,
    pub fair: Vec<FairDesign>,
    /// The force bound of the co-designed C-SEA: the best SEA's peak output force \[N\].
    pub force_bound: f64,
    pub ties: Vec<TieRow>,
    /// The height–electrical-energy front of Simulation 2's C-SEA and SEA, and the C-SEA of the
    /// highest jump efficiency.
    pub energy_front: Vec<EnergyPoint>,
    pub max_efficiency: EnergyPoint,
}

/// A design of the height–electrical-energy front: the least electrical energy for an apex height
/// of at least `at_least` (or, for the max-efficiency design, none), spring and CVT tuned under the
/// fair comparison's force bound.
#[derive(Debug, Serialize)]
pub struct EnergyPoint {
    pub transmission: &'static str,
    /// The apex height asked for \[m\] (None: the max-efficiency optimum).
    pub at_least: Option<f64>,
    pub spring_k: f64,
    pub line: Option<(f64, f64)>,
    pub lift_off: LiftOff,
    pub limited: Vec<String>,
}

/// One paper stroke's energy budget at lift-off \[J\] (Euler, dt = 1e-4 s).
#[derive(Debug, Serialize)]
pub struct Budget {
    pub name: &'static str,
    pub motor_work: f64,
    /// ½·M·v_liftoff² and M·g·x_liftoff.
    pub body_kinetic: f64,
    pub body_potential: f64,
    pub spring: f64,
    /// The actuator's own kinetic and potential energy (½·m2·v_u² + m2·g·x_u), from the balance.
    pub actuator: f64,
    pub hard_stop_loss: f64,
    pub cvt_loss: Option<f64>,
    pub joule_heat: Option<f64>,
    pub residual: f64,
    pub electrical_energy: Option<f64>,
    pub jump_efficiency: Option<f64>,
}

/// A design of the fair comparison (adaptive strokes) and what set it.
#[derive(Debug, Serialize)]
pub struct FairDesign {
    pub name: &'static str,
    pub spring_k: f64,
    /// The CVT's line, for a C-SEA.
    pub line: Option<(f64, f64)>,
    pub lift_off: LiftOff,
    /// Whether the spring (and line) were tuned here; the paper's designs are given.
    pub tuned: bool,
    /// What limits a tuned parameter (`spring_k: the upper end of its box`), if anything.
    pub limited: Vec<String>,
}

/// Where the C-SEA and the SEA of Simulation 2's motor tie on apex height.
#[derive(Debug, Serialize)]
pub struct TieRow {
    pub param: &'static str,
    pub unit: &'static str,
    pub range: (f64, f64),
    /// The tie, or why there is none in the range.
    pub tie: Result<f64, String>,
    /// Whether the C-SEA jumps higher at the range's upper end (so above the tie).
    pub cvt_above: bool,
}

fn budget(name: &'static str, p: &Params) -> Result<Budget, Error> {
    let l = integrate(&p.validate()?)
        .outcome
        .lift_off
        .ok_or_else(|| Error::input(name, "a paper stroke that lifts off (it did not)"))?;
    let body_kinetic = 0.5 * p.body_mass * l.v_liftoff * l.v_liftoff;
    let body_potential = p.body_mass * p.gravity * l.x_liftoff;
    let losses = l.hard_stop_loss + l.cvt_loss.unwrap_or(0.0) + l.energy_residual;
    let actuator = l.motor_work - body_kinetic - body_potential - l.spring_energy_liftoff - losses;
    Ok(Budget {
        name,
        motor_work: l.motor_work,
        body_kinetic,
        body_potential,
        spring: l.spring_energy_liftoff,
        actuator,
        hard_stop_loss: l.hard_stop_loss,
        cvt_loss: l.cvt_loss,
        joule_heat: l.joule_heat,
        residual: l.energy_residual,
        electrical_energy: l.electrical_energy,
        jump_efficiency: l.jump_efficiency,
    })
}

fn adaptive(t: Transmission) -> Params {
    Params { integrator: Integrator::Adaptive, ..csea_dynamics::paper::simulation2(t) }
}

fn apex() -> &'static csea_dynamics::OutcomeColumn {
    csea_dynamics::outcome_column("apex_height").expect("an outcome")
}

fn limits(vary: &[Vary], limited: &[Option<Side>]) -> Vec<String> {
    (vary.iter().zip(limited))
        .filter_map(|(v, side)| {
            side.as_ref().map(|s| match s {
                Side::Lower => format!("{}: the lower end of its box ({})", v.name, v.lo),
                Side::Upper => format!("{}: the upper end of its box ({})", v.name, v.hi),
                Side::Model(_) => format!("{}: the model's limit", v.name),
            })
        })
        .collect()
}

/// The spring's box of the co-designs: a quarter to four times the paper's.
fn spring_vary(sea: &Params) -> Vary {
    Vary { name: ParamName::SpringK, lo: sea.spring_k / 4.0, hi: sea.spring_k * 4.0 }
}

/// The C-SEA's co-designed variables: the spring, G0 in [0.5, 4] and R in [−10, 20].
fn line_vary(sea: &Params) -> Vec<Vary> {
    vec![
        spring_vary(sea),
        Vary { name: ParamName::G0, lo: 0.5, hi: 4.0 },
        Vary { name: ParamName::R, lo: -10.0, hi: 20.0 },
    ]
}

/// The fair comparison on Simulation 2's motor, and the force bound of its co-designed C-SEA.
fn fair() -> Result<(Vec<FairDesign>, f64), Error> {
    let stroke = |p: &Params| {
        integrate(&p.validate()?)
            .outcome
            .lift_off
            .ok_or_else(|| Error::input("Simulation 2", "a stroke that lifts off"))
    };
    let (sea, cvt) = (adaptive(Transmission::Sea), adaptive(Transmission::Cvt));
    let (spring, line) = (spring_vary(&sea), line_vary(&sea));
    let one = |base: Params, vary: Vec<Vary>, bounds: Vec<Bound>| {
        let problem = CoDesign { base, vary, objective: apex(), sense: Sense::Maximize, bounds };
        codesign(&problem).map(|o| (problem, o))
    };
    let (sp, best_sea) = one(sea, vec![spring], vec![])?;
    let force_bound = best_sea.lift.peak_output_force;
    let force = csea_dynamics::outcome_column("peak_output_force").expect("an outcome");
    let bound = Bound { outcome: force, at_most: true, value: force_bound };
    let (cp, best_cvt) = one(cvt, line, vec![bound])?;
    let designs = vec![
        FairDesign {
            name: "SEA, the paper's spring",
            spring_k: sea.spring_k,
            line: None,
            lift_off: stroke(&sea)?,
            tuned: false,
            limited: vec![],
        },
        FairDesign {
            name: "SEA, its best spring",
            spring_k: best_sea.params.spring_k,
            line: None,
            lift_off: best_sea.lift,
            tuned: true,
            limited: limits(&sp.vary, &best_sea.limited),
        },
        FairDesign {
            name: "C-SEA, the paper's spring and CVT",
            spring_k: cvt.spring_k,
            line: Some((cvt.g0, cvt.r)),
            lift_off: stroke(&cvt)?,
            tuned: false,
            limited: vec![],
        },
        FairDesign {
            name: "C-SEA, spring and line together, peak force at most the best SEA's",
            spring_k: best_cvt.params.spring_k,
            line: Some((best_cvt.params.g0, best_cvt.params.r)),
            lift_off: best_cvt.lift,
            tuned: true,
            limited: limits(&cp.vary, &best_cvt.limited),
        },
    ];
    Ok((designs, force_bound))
}

/// The height–electrical-energy front of Simulation 2's motor (`points` apex heights from the
/// paper's SEA's to just below `top`, each the least electrical energy, spring and line tuned under
/// `force_bound`), and the C-SEA of the highest jump efficiency under the same bound.
fn energy_front(
    top: f64,
    force_bound: f64,
    points: usize,
) -> Result<(Vec<EnergyPoint>, EnergyPoint), Error> {
    let outcome = |n: &str| csea_dynamics::outcome_column(n).expect("an outcome");
    let (sea, cvt) = (adaptive(Transmission::Sea), adaptive(Transmission::Cvt));
    let (spring, line) = (spring_vary(&sea), line_vary(&sea));
    let force = Bound { outcome: outcome("peak_output_force"), at_most: true, value: force_bound };
    let floor = integrate(&sea.validate()?).outcome.lift_off.map_or(0.0, |l| l.apex_height);
    let point = |base: Params, vary: Vec<Vary>, objective: &str, sense, at_least: Option<f64>| {
        let mut bounds = vec![force];
        bounds.extend(at_least.map(|h| Bound { outcome: apex(), at_most: false, value: h }));
        let problem = CoDesign { base, vary, objective: outcome(objective), sense, bounds };
        codesign(&problem).map(|o| EnergyPoint {
            transmission: match base.transmission {
                Transmission::Cvt => "C-SEA",
                Transmission::Sea => "SEA",
            },
            at_least,
            spring_k: o.params.spring_k,
            line: (base.transmission == Transmission::Cvt).then_some((o.params.g0, o.params.r)),
            lift_off: o.lift,
            limited: limits(&problem.vary, &o.limited),
        })
    };
    let mut front = Vec::new();
    for k in 0..points {
        let h = floor + (top - floor) * 0.98 * k as f64 / (points - 1) as f64;
        for (base, vary) in [(cvt, line.clone()), (sea, vec![spring])] {
            // A height the SEA cannot reach under the bound has no SEA point.
            if let Ok(p) = point(base, vary, "electrical_energy", Sense::Minimize, Some(h)) {
                front.push(p);
            }
        }
    }
    let best = point(cvt, line, "jump_efficiency", Sense::Maximize, None)?;
    Ok((front, best))
}

/// The tie of the C-SEA and the SEA of Simulation 2's motor on apex height in `param` over
/// `range`.
fn tie(param: ParamName, range: (f64, f64)) -> TieRow {
    let variants = (
        ParamName::Transmission,
        [ParamValue::Transmission(Transmission::Cvt), ParamValue::Transmission(Transmission::Sea)],
    );
    let problem = Breakeven {
        base: adaptive(Transmission::Cvt),
        param,
        range,
        variants,
        outcome: apex(),
        tol: 1e-9 * (range.1 - range.0),
    };
    let tie: Result<Tie, _> = breakeven(&problem);
    let apex_at = |k: usize| {
        let p = problem.params(k, range.1).validate().ok();
        p.and_then(|d| integrate(&d).outcome.lift_off).map(|l| l.apex_height)
    };
    let cvt_above = matches!((apex_at(0), apex_at(1)), (Some(a), Some(b)) if a > b);
    TieRow {
        param: param.as_str(),
        unit: param.unit(),
        range,
        tie: tie.map(|t| t.value).map_err(|e| e.to_string()),
        cvt_above,
    }
}

/// The section, computed.
pub fn section() -> Result<RealBuildSection, Error> {
    use csea_dynamics::paper::{simulation1, simulation2};
    let budgets = vec![
        budget("Sim. 1 C-SEA", &simulation1(Transmission::Cvt))?,
        budget("Sim. 1 SEA", &simulation1(Transmission::Sea))?,
        budget("Sim. 2 C-SEA", &simulation2(Transmission::Cvt))?,
        budget("Sim. 2 SEA", &simulation2(Transmission::Sea))?,
    ];
    let (fair, force_bound) = fair()?;
    let f0 = simulation2(Transmission::Cvt).stall_force;
    let ties = vec![
        tie(ParamName::CvtEfficiency, (0.5, 1.0)),
        tie(ParamName::ForceLimit, (0.25 * f0, f0)),
    ];
    let top = fair.iter().map(|d| d.lift_off.apex_height).fold(0.0, f64::max);
    let (energy_front, max_efficiency) = energy_front(top, force_bound, 5)?;
    Ok(RealBuildSection { budgets, fair, force_bound, ties, energy_front, max_efficiency })
}
