//! REPORT.md's section on how the crossover moves: one table per family of Fig. 5's grid.

use csea_paper::families::FamilySection;

use crate::horizon_sentence;
use crate::table::{Align, Table};

/// The section over every family.
pub fn section(families: &[FamilySection]) -> String {
    let mut s = String::from(
        "## Beyond the paper: how the crossover moves\n\nFig. 5's grid again, one more axis at a \
         time, paper defaults otherwise (`csea fit` and `csea map --compare transmission=cvt,sea` \
         on the same sweep files give these numbers and figures).\n\n",
    );
    for f in families {
        s.push_str(&family(f));
    }
    s
}

/// One family: its table and figure.
fn family(f: &FamilySection) -> String {
    let mut t = Table::new(&[
        (&format!("{} [{}]", f.axis, f.unit), Align::Right),
        ("both lift off", Align::Right),
        ("C-SEA wins (grid)", Align::Right),
        ("no verdict", Align::Right),
        ("crossover km at m2 = 1 g", Align::Left),
        ("at 10 g", Align::Left),
        ("at 100 g", Align::Left),
    ]);
    for r in &f.rows {
        let at = |k: &Vec<f64>| {
            if k.is_empty() {
                "-".to_string()
            } else {
                k.iter().map(|k| format!("{k:.3}")).collect::<Vec<_>>().join(", ")
            }
        };
        let share = r.share.map_or("-".to_string(), |s| format!("{:.1} %", 100.0 * s));
        t.row(vec![
            r.value.clone(),
            r.both.to_string(),
            share,
            r.undecided.to_string(),
            at(&r.crossings[0]),
            at(&r.crossings[1]),
            at(&r.crossings[2]),
        ]);
    }
    let mut s = format!(
        "### {} (`{}`, {} designs, horizon {} s)\n\n{}\n\nShare: of the (km, m2) points of \
         the slice where both strokes lift off (\"both lift off\"), those where C-SEA's v_max is \
         larger. \"No verdict\": points where a stroke did not lift off within the horizon, \
         neither a win nor a loss. Crossover: the grid's zero line of Δ = v_max(C-SEA) − v_max(SEA) \
         inside cells where both lift off, where it crosses the m2 given; `-` where it does not. \
         {}\n\n",
        f.name,
        f.label,
        f.designs,
        f.horizon,
        f.description,
        horizon_sentence(&f.horizon_check),
    );
    s.push_str(&t.markdown());
    s.push_str(&format!("\n![{} family]({}_family.png)\n\n", f.name, f.name));
    s
}
