//! Beyond the paper: how the crossover moves. Fig. 5's grid swept again along one more axis (the
//! spring, the body mass): per slice the share of designs where C-SEA wins and where the
//! crossover crosses m2 = 1 g, 10 g, 100 g, and the crossover family figure.

use csea_cube::Cube;
use csea_fit::PolyModel;
use csea_fit::Polyline;
use csea_fit::crossover::YVar;
use csea_grid::Spec;

use crate::analysis::{Compare, Request, report};
use crate::map::{MapRequest, maps};
use crate::table::{Align, Table};
use crate::{Artefact, Error};

/// The m2 values \[kg\] at which the crossover's km is tabulated.
pub const AT_M2: [f64; 3] = [0.001, 0.01, 0.1];

/// The km \[N·s/m\] where the polylines cross m2 (interpolated in log m2), in increasing order.
pub fn crossings(lines: &[Polyline], m2: f64) -> Vec<f64> {
    let l = m2.log10();
    let mut out = Vec::new();
    for line in lines {
        for w in line.windows(2) {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            let (a, b) = (y0.log10(), y1.log10());
            if a == b || (l - a) * (l - b) > 0.0 {
                continue;
            }
            let t = (l - a) / (b - a);
            out.push(x0 + t * (x1 - x0));
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    out
}

/// One family: its table, its figures (`NAME_map`, `NAME_family`), computed in memory.
pub fn family(spec: &Spec, label: &str) -> Result<(String, Vec<Artefact>), Error> {
    let outcomes = csea_sweep::execute::compute_all(spec, None)?;
    let cube = Cube::from_outcomes(spec, &outcomes, &["v_max"])?;
    let req = Request::fig5(PolyModel::parse("poly23")?, YVar::M2);
    let r = report(&cube, &req)?;
    let by: Vec<&String> = r.slices.first().map(|s| s.at.keys().collect()).unwrap_or_default();
    let by = by.first().map_or("slice".to_string(), |s| s.to_string());
    let unit = csea_dynamics::ParamName::parse(&by).map(|n| n.unit()).unwrap_or("");
    let mut t = Table::new(&[
        (&format!("{by} [{unit}]"), Align::Right),
        ("both lift off", Align::Right),
        ("C-SEA wins (grid)", Align::Right),
        ("no verdict", Align::Right),
        ("crossover km at m2 = 1 g", Align::Left),
        ("at 10 g", Align::Left),
        ("at 100 g", Align::Left),
    ]);
    for s in &r.slices {
        let value = s.at.values().next().map_or("-".into(), |v| v.to_string());
        let at = |m2| {
            let k = crossings(&s.grid.polylines, m2);
            if k.is_empty() {
                "-".to_string()
            } else {
                k.iter().map(|k| format!("{k:.3}")).collect::<Vec<_>>().join(", ")
            }
        };
        let share = match s.designs.both {
            0 => "-".to_string(),
            _ => format!("{:.1} %", 100.0 * s.grid.share_a),
        };
        t.row(vec![
            value,
            s.designs.both.to_string(),
            share,
            s.designs.undecided().to_string(),
            at(AT_M2[0]),
            at(AT_M2[1]),
            at(AT_M2[2]),
        ]);
    }
    let figures = maps(
        &cube,
        &MapRequest {
            x: "km".into(),
            y: "m2".into(),
            z: "v_max".into(),
            compare: Some(Compare::default()),
            by: None,
            scale: csea_figures::Scale::Shared,
        },
    )?;
    let files: Vec<Artefact> = figures
        .into_iter()
        .map(|a| Artefact { path: format!("{}_{}", spec.name, a.path), ..a })
        .collect();
    let ids = cube.not_lifted();
    let horizon = csea_sweep::horizon::horizon_check(spec.grid(), &ids);
    let mut s = format!(
        "### {} (`{label}`, {} designs, horizon {} s)\n\n{}\n\nShare: of the (km, m2) points of \
         the slice where both strokes lift off (\"both lift off\"), those where C-SEA's v_max is \
         larger. \"No verdict\": points where a stroke did not lift off within the horizon, \
         neither a win nor a loss. Crossover: the grid's zero line of Δ = v_max(C-SEA) − v_max(SEA) \
         inside cells where both lift off, where it crosses the m2 given; `-` where it does not. \
         {}\n\n",
        spec.name,
        spec.grid().len(),
        spec.grid().base().horizon,
        spec.description,
        horizon_sentence(&horizon),
    );
    s.push_str(&t.markdown());
    s.push_str(&format!("\n![{} family]({}_family.png)\n\n", spec.name, spec.name));
    Ok((s, files))
}

/// Whether the strokes that did not lift off are the horizon's verdict, as a sentence of REPORT.md.
pub fn horizon_sentence(h: &csea_sweep::horizon::HorizonCheck) -> String {
    let f = csea_sweep::horizon::HORIZON_FACTOR;
    match (h.no_lift_off, h.depends()) {
        (0, _) => "Every stroke lifts off within the horizon.".to_string(),
        (n, false) => format!(
            "{n} strokes do not lift off within the horizon, and none of the {} checked does with \
             {f}× the horizon: the horizon decides nothing here.",
            h.checked
        ),
        (n, true) => format!(
            "**Warning:** {n} strokes do not lift off within the horizon, and {} of the {} checked \
             do with {f}× the horizon: those points are the horizon's verdict, counted apart.",
            h.lift_off_later, h.checked
        ),
    }
}

/// REPORT.md's section over every family, and their files.
pub fn section(families: &[(Spec, String)]) -> Result<(String, Vec<Artefact>), Error> {
    let mut s = String::from(
        "## Beyond the paper: how the crossover moves\n\nFig. 5's grid again, one more axis at a \
         time, paper defaults otherwise (`csea fit` and `csea map --compare transmission=cvt,sea` \
         on the same sweep files give these numbers and figures).\n\n",
    );
    let mut files = Vec::new();
    for (spec, label) in families {
        let (text, f) = family(spec, label)?;
        s.push_str(&text);
        files.extend(f);
    }
    Ok((s, files))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_crosses_each_m2_once_where_log_interpolation_puts_it() {
        // From (0, 1 g) to (2, 100 g): log10 m2 rises by 1 per km.
        let line = vec![vec![(0.0, 0.001), (1.0, 0.01), (2.0, 0.1)]];
        assert_eq!(crossings(&line, 0.001), vec![0.0]);
        assert_eq!(crossings(&line, 0.01), vec![1.0]);
        let k = crossings(&line, 10f64.powf(-1.5));
        assert_eq!(k.len(), 1);
        assert!((k[0] - 1.5).abs() < 1e-12);
        assert!(crossings(&line, 0.5).is_empty());
    }
}
