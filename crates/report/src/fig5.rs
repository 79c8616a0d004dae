//! `csea fit`'s Fig. 5 report as REPORT.md's section body ([`markdown`]) and as the terminal's
//! summary ([`text`]).

use csea_fit::crossover::{Analysis, YVar};
use csea_study::fig5::FitReport;

use crate::table::{Align, Table};

/// The header of a column of the crossover's km at one stated m2.
pub(crate) fn km_header(m2: f64) -> String {
    format!("km* at m2 = {} g [N·s/m]", 1000.0 * m2)
}

/// Where a crossover crosses one m2: its km (several where it crosses more than once; `-` where
/// it does not).
pub(crate) fn km_cell(at: &csea_fit::crossover::KmAt) -> String {
    match at.km.as_slice() {
        [] => "-".into(),
        km => km.iter().map(|k| format!("{k:.3}")).collect::<Vec<_>>().join(", "),
    }
}

fn percent(share: f64) -> String {
    format!("{:.1} %", 100.0 * share)
}

/// The goodness of fit of both surfaces.
fn gof_table(a: &Analysis) -> Table {
    let r = Align::Right;
    let mut t = Table::new(&[
        ("surface", Align::Left),
        ("designs fitted", r),
        ("left out", r),
        ("SSE", r),
        ("R²", r),
        ("adj. R²", r),
        ("RMSE [m/s]", r),
    ]);
    for (name, f, left) in
        [("C-SEA", &a.fit_cvt, a.left_out_cvt), ("SEA", &a.fit_sea, a.left_out_sea)]
    {
        t.row(vec![
            format!("{name} ({})", f.model),
            f.n.to_string(),
            left.to_string(),
            format!("{:.4e}", f.gof.sse),
            format!("{:.6}", f.gof.r2),
            format!("{:.6}", f.gof.adj_r2),
            format!("{:.4e}", f.gof.rmse),
        ]);
    }
    t
}

/// The three crossovers: the grid's, the fit's, the paper's line.
fn crossover_table(a: &Analysis) -> Table {
    let headers: Vec<String> =
        csea_fit::crossover::KM_AT_M2.iter().map(|&m| km_header(m)).collect();
    let mut columns: Vec<(&str, Align)> = vec![("crossover", Align::Left)];
    columns.extend(headers.iter().map(|h| (h.as_str(), Align::Right)));
    columns.push(("C-SEA wins (share of designs)", Align::Right));
    let mut t = Table::new(&columns);
    for c in [Some(&a.from_grid), Some(&a.from_fit), a.paper.as_ref()].into_iter().flatten() {
        let mut row = vec![c.method.clone()];
        row.extend(c.summary.km_at.iter().map(km_cell));
        row.push(percent(c.csea_wins_share));
        t.row(row);
    }
    t
}

/// The sensitivity study.
fn sensitivity_table(r: &FitReport) -> Table {
    let headers: Vec<String> =
        csea_fit::crossover::KM_AT_M2.iter().map(|&m| km_header(m)).collect();
    let mut columns: Vec<(&str, Align)> =
        vec![("method", Align::Left), ("y", Align::Left), ("grid (km × m2)", Align::Left)];
    columns.extend(headers.iter().map(|h| (h.as_str(), Align::Right)));
    columns.push(("C-SEA wins", Align::Right));
    let mut t = Table::new(&columns);
    for row in &r.sensitivity {
        let mut cells = vec![row.method.clone(), row.y.clone(), row.grid.clone()];
        cells.extend(row.summary.km_at.iter().map(km_cell));
        cells.push(percent(row.csea_wins_share));
        t.row(cells);
    }
    t
}

/// The comparison of the fit with the grid and of the paper's line with both.
fn comparison(r: &FitReport) -> String {
    let a = &r.primary;
    format!(
        "The fitted and the simulated verdicts differ on {:.1} % of the designs; next to the simulated \
         crossover the fit's Δ is off by {:.4} m/s (RMS). Mean distance of the simulated crossover from \
         the paper's line: {} decades of m2.\nThe paper's line puts Sim. 2's design (km = 2, m2 = 10 g, \
         where C-SEA wins) top-right on a log m2 axis: {}; on a linear m2 axis: {}.\n",
        100.0 * a.disagreement_share,
        a.fit_residual_near_line,
        a.paper_vs_grid_log10_distance.map_or("-".into(), |d| format!("{d:.2}")),
        r.sim2_top_right_log_axis,
        r.sim2_top_right_linear_axis
    )
}

/// The report's Fig. 5 section body (Markdown).
pub fn markdown(r: &FitReport) -> String {
    format!(
        "{}\n{}\n{}\nSensitivity to the fit model, the second predictor and the grid resolution:\n\n{}\n**{}**\n",
        gof_table(&r.primary).markdown(),
        crossover_table(&r.primary).markdown(),
        comparison(r),
        sensitivity_table(r).markdown(),
        r.verdict
    )
}

/// `csea fit`'s summary on the terminal.
pub fn text(r: &FitReport) -> String {
    let a = &r.primary;
    let y = if a.y == YVar::M2 { "m2 [kg]" } else { "log10(m2 / kg)" };
    let mut s = format!("fit of {}: {}, x = km [N·s/m], y = {y}\n", r.results, a.model);
    s.push_str(&gof_table(a).text(2));
    for (name, f) in [("C-SEA", &a.fit_cvt), ("SEA", &a.fit_sea)] {
        let c: Vec<String> = f
            .coefficients
            .iter()
            .map(|c| format!("{} {:.6e} ({:.6e})", c.name, c.original, c.normalized))
            .collect();
        s.push_str(&format!(
            "  {name} coefficients, original units (normalised), dfe {}: {}\n",
            f.gof.dfe,
            c.join(", ")
        ));
    }
    s.push_str("crossover, Δ = v_max(C-SEA) − v_max(SEA) = 0:\n");
    s.push_str(&crossover_table(a).text(2));
    s.push_str(&comparison(r));
    s.push_str("sensitivity:\n");
    s.push_str(&sensitivity_table(r).text(2));
    s.push_str(&r.verdict.to_string());
    s.push('\n');
    s
}
