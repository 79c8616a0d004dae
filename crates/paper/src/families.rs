//! Beyond the paper: how the crossover moves. Fig. 5's grid swept again along one more axis (the
//! spring, the body mass, the stroke, the CVT's efficiency, the force limit): per slice the share of designs where C-SEA wins and where the
//! crossover crosses m2 = 1 g, 10 g, 100 g (REPORT.md's values), and the crossover family figure.

use csea_cube::Cube;
use csea_fit::PolyModel;
use csea_fit::crossover::YVar;
use csea_grid::Spec;

use csea_sweep::horizon::HorizonCheck;
use serde::Serialize;

use csea_study::analysis::{Compare, Request, report};
use csea_study::map::{MapRequest, maps};
use csea_study::{Artefact, Error};

/// One family: the sweep, its horizon's verdict, and a row per slice.
#[derive(Debug, Serialize)]
pub struct FamilySection {
    pub name: String,
    pub label: String,
    pub description: String,
    pub designs: u64,
    pub horizon: f64,
    pub horizon_check: HorizonCheck,
    /// The slice axis and its unit.
    pub axis: String,
    pub unit: String,
    pub rows: Vec<FamilyRow>,
}

/// One slice of a family.
#[derive(Debug, Serialize)]
pub struct FamilyRow {
    /// The slice axis's value.
    pub value: String,
    /// Points where both strokes lift off, and C-SEA's share of wins among them.
    pub both: usize,
    pub share: Option<f64>,
    /// Points where a stroke did not lift off.
    pub undecided: usize,
    /// The crossover's km \[N·s/m\] at each m2 of [`AT_M2`].
    pub crossings: [Vec<f64>; 3],
}

/// The m2 values \[kg\] at which the crossover's km is tabulated.
pub const AT_M2: [f64; 3] = [0.001, 0.01, 0.1];

pub use csea_fit::crossover::crossings;

/// One family: its values and its figures (`NAME_map`, `NAME_family`), computed in memory.
pub fn family(spec: &Spec, label: &str) -> Result<(FamilySection, Vec<Artefact>), Error> {
    let outcomes = csea_sweep::execute::compute_all(spec, None)?;
    let cube = Cube::from_outcomes(spec, &outcomes, &["v_max"])?;
    let req = Request::fig5(PolyModel::parse("poly23")?, YVar::M2);
    let r = report(&cube, &req)?;
    let by: Vec<&String> = r.slices.first().map(|s| s.at.keys().collect()).unwrap_or_default();
    let by = by.first().map_or("slice".to_string(), |s| s.to_string());
    let unit = csea_dynamics::ParamName::parse(&by).map(|n| n.unit()).unwrap_or("");
    let rows =
        r.slices
            .iter()
            .map(|s| FamilyRow {
                value: s.at.values().next().map_or("-".into(), |v| {
                    v.as_str().map_or_else(|| v.to_string(), str::to_string)
                }),
                both: s.designs.both,
                share: (s.designs.both > 0).then_some(s.grid.share_a),
                undecided: s.designs.undecided(),
                crossings: AT_M2.map(|m2| crossings(&s.grid.polylines, m2)),
            })
            .collect();
    let figures = maps(
        &cube,
        &MapRequest {
            x: "km".into(),
            y: "m2".into(),
            z: "v_max".into(),
            compare: Some(Compare::default()),
            by: None,
            at: Vec::new(),
            scale: csea_figures::Scale::Shared,
        },
    )?;
    let files: Vec<Artefact> = figures
        .into_iter()
        .map(|a| Artefact { path: format!("{}_{}", spec.name, a.path), ..a })
        .collect();
    let ids = cube.not_lifted();
    let section = FamilySection {
        name: spec.name.clone(),
        label: label.to_string(),
        description: spec.description.clone(),
        designs: spec.grid().len(),
        horizon: spec.grid().base().horizon,
        horizon_check: csea_sweep::horizon::horizon_check(spec.grid(), &ids),
        axis: by,
        unit: unit.to_string(),
        rows,
    };
    Ok((section, files))
}

/// Every family, and their files.
pub fn section(families: &[(Spec, String)]) -> Result<(Vec<FamilySection>, Vec<Artefact>), Error> {
    let mut sections = Vec::new();
    let mut files = Vec::new();
    for (spec, label) in families {
        let (section, f) = family(spec, label)?;
        sections.push(section);
        files.extend(f);
    }
    Ok((sections, files))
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
