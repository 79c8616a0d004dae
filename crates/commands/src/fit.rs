//! `fit`: the analysis of a results file (or a whole frame) over its slices, with the Fig. 5
//! report where the request is the paper's own, and the horizon check of the designs that did
//! not lift off; as a value and as text.

use csea_cube::Cube;
use csea_dynamics::{ParamName, Params};
use csea_fit::PolyModel;
use csea_study::analysis::{self, Compare, Request, report, resolve};
use csea_study::fig5;
use serde_json::Value;

use crate::{Error, Report};

/// `fit`: surfaces of outcome `z` over the axes `x` and `y` (`y = "log10_AXIS"` fits against
/// log10 of the axis), and where `compare`'s A beats B.
#[derive(Debug, Clone)]
pub struct FitRequest {
    pub x: String,
    pub y: String,
    pub z: String,
    pub compare: Compare,
    pub model: PolyModel,
    /// Refine the crossover on the simulator (adaptive integrator, a root per grid edge).
    pub exact: bool,
}

impl FitRequest {
    /// The analysis the request asks for.
    pub fn analysis(&self) -> Request {
        Request::new(&self.x, &self.y, self.compare.clone(), self.model, self.exact).with_z(&self.z)
    }

    /// The fit of a results file or shard directory.
    pub fn run(&self, results: &std::path::Path) -> Result<Report, Error> {
        fit_file(results, &self.analysis())
    }

    /// The fit of a whole results table already in memory.
    pub fn run_cube(&self, cube: &Cube) -> Result<Report, Error> {
        fit_cube(cube, &self.analysis())
    }
}

/// The comparison `AXIS=A,B` (e.g. `transmission=cvt,sea`).
pub fn compare(text: &str) -> Result<Compare, Error> {
    text.parse().map_err(|e: String| Error::input(format!("compare = {text:?}"), e))
}

/// The surface model `polyIJ`.
pub fn model(text: &str) -> Result<PolyModel, Error> {
    Ok(PolyModel::parse(text)?)
}

/// The fit of a results file or shard directory: the request checked against the file's axes
/// (its metadata) and every page against its CRC-32 before any row is decoded, then
/// [`fit_cube`].
pub fn fit_file(results: &std::path::Path, req: &Request) -> Result<Report, Error> {
    let spec = csea_results::spec_of(results)?;
    crate::sensitivity::grid_only(results, &spec)?;
    resolve(&results.display().to_string(), &csea_cube::axes_of(&spec), req)?;
    csea_cube::check_every_page(results)?;
    fit_cube(&Cube::open(results, &[&req.z])?, req)
}

/// Whether `base` is the paper's design (Sec. III-B) apart from the motor (m2, km), the
/// transmission, the contact rule and the integrator's settings: where the paper's red line
/// applies.
pub fn paper_base(base: &Params) -> bool {
    let free = [
        ParamName::M2,
        ParamName::Km,
        ParamName::Transmission,
        ParamName::Contact,
        ParamName::Horizon,
        ParamName::Dt,
        ParamName::Integrator,
        ParamName::Rtol,
        ParamName::Atol,
    ];
    let paper = Params::default();
    let mut p = *base;
    for n in free {
        p.set(n, paper.get(n)).expect("a value of the parameter's own kind");
    }
    p == paper
}

/// Whether the designs without lift-off are the horizon's verdict, in one line.
pub fn horizon_text(h: &csea_sweep::horizon::HorizonCheck) -> String {
    let f = csea_sweep::horizon::HORIZON_FACTOR;
    match (h.no_lift_off, h.depends()) {
        (0, _) => String::new(),
        (_, true) => format!(
            "warning: {} of the {} designs checked that did not lift off (of {}) lift off with \
             {f}× the horizon: the answers at them are the horizon's, not the designs'\n",
            h.lift_off_later, h.checked, h.no_lift_off
        ),
        (_, false) => format!(
            "horizon: none of the {} designs checked that did not lift off (of {}) lifts off with \
             {f}× the horizon\n",
            h.checked, h.no_lift_off
        ),
    }
}

/// The fit of a cube (its `v_max` column): the slices' analysis and, where the request is the
/// paper's on an unsliced grid, the Fig. 5 report.
pub fn fit_cube(cube: &Cube, req: &Request) -> Result<Report, Error> {
    let resolved = resolve(&cube.path.display().to_string(), &cube.axes, req)?;
    let r = report(cube, req)?;
    // The paper's verdict (its red line) belongs to the paper's design only.
    let paper = paper_base(cube.spec.grid().base());
    let fig5 = if resolved.fig5 && resolved.slices.is_empty() && paper && req.z == "v_max" {
        Some(fig5::fit_report(fig5::FitInput::of(cube)?, req.model, req.y_var)?)
    } else {
        None
    };
    let encode = |e: serde_json::Error| Error::Encode { what: "JSON", reason: e.to_string() };
    let mut json = match &fig5 {
        Some(f) => serde_json::to_value(f).map_err(encode)?,
        None => serde_json::json!({ "results": r.results }),
    };
    if let (Value::Object(m), Value::Object(extra)) =
        (&mut json, serde_json::to_value(&r).map_err(encode)?)
    {
        for (k, v) in extra {
            m.entry(k).or_insert(v);
        }
        // The paper's verdict only of the paper's Fig. 5 grid by v_max: null for any other, so
        // every report has the key.
        m.entry("verdict").or_insert(Value::Null);
    }
    let ids = cube.not_lifted();
    let horizon = csea_sweep::horizon::horizon_check(cube.spec.grid(), &ids);
    if let Value::Object(m) = &mut json {
        m.insert("horizon".into(), serde_json::to_value(horizon).map_err(encode)?);
    }
    let mut text = fig5.as_ref().map(csea_report::fig5::text).unwrap_or_default();
    text += &analysis::text(&r);
    text += &horizon_text(&horizon);
    Ok(Report { value: json, text })
}
