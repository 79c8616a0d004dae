//! REPORT.md's section on what matters for the jump: the Sobol' indices of the take-off speed for
//! C-SEA, SEA and their difference, C-SEA's wins by half-range, and what they say of the paper's
//! claim.

use csea_paper::sensitivity::{SensitivitySection, Z};

use crate::table::{Align, Table};

/// An index and the half-width of its interval, to 3 decimals (an estimate that rounds to zero
/// prints as 0.000, whatever its sign).
fn pm(v: f64, c: f64) -> String {
    let v = format!("{v:.3}");
    let v = if v == "-0.000" { "0.000".to_string() } else { v };
    format!("{v} ± {c:.3}")
}

/// The parameters in decreasing order of a series' total index, with it.
fn ranked(names: &[String], st: &[f64]) -> Vec<(String, f64)> {
    let mut r: Vec<(String, f64)> = names.iter().cloned().zip(st.iter().copied()).collect();
    r.sort_by(|a, b| b.1.total_cmp(&a.1));
    r
}

fn list(items: &[(String, f64)]) -> String {
    let parts: Vec<String> = items.iter().map(|(n, v)| format!("{n} ({v:.2})")).collect();
    match parts.len() {
        0 => String::new(),
        1 => parts[0].clone(),
        n => format!("{} and {}", parts[..n - 1].join(", "), parts[n - 1]),
    }
}

pub fn section(s: &SensitivitySection) -> String {
    let names: Vec<String> = s.sample.axes.iter().map(|a| a.name.as_str().to_string()).collect();
    let mut r = format!(
        "## Beyond the paper: what matters for the jump\n\nThe Sobol' indices of the take-off speed \
         `{Z}` over {} design parameters at once, in ranges around the paper's design. Sweep `{}` \
         ({} designs): {}, each point with C-SEA and SEA, paper defaults otherwise \
         (`csea sweep {}` then `csea sensitivity RESULTS --z {Z} --compare transmission=cvt,sea` \
         gives the same numbers). Estimators: SALib's (docs/sensitivity.md); intervals: {} % \
         confidence from {} bootstrap resamples (seed {}). ",
        names.len(),
        s.label,
        s.designs,
        s.sample.describe(),
        s.label,
        s.bootstrap.level * 100.0,
        s.bootstrap.resamples,
        s.bootstrap.seed
    );
    r += &match s.no_lift_off {
        0 => "Every design lifted off.\n\n".to_string(),
        n => format!(
            "{n} designs did not lift off; the base points holding one are left out ({} of {} \
             kept).\n\n",
            s.base_points_used, s.sample.points
        ),
    };
    let mut t = Table::new(&[
        ("parameter", Align::Left),
        ("C-SEA S1", Align::Right),
        ("C-SEA ST", Align::Right),
        ("SEA S1", Align::Right),
        ("SEA ST", Align::Right),
        ("Δ S1", Align::Right),
        ("Δ ST", Align::Right),
    ]);
    for (j, n) in names.iter().enumerate() {
        let mut row = vec![format!("`{n}`")];
        for series in &s.series {
            let i = &series.indices;
            row.push(pm(i.s1[j], i.s1_conf[j]));
            row.push(pm(i.st[j], i.st_conf[j]));
        }
        t.row(row);
    }
    r += &t.markdown();
    r += "\nS1: the share of the variance of the outcome due to the parameter alone; ST: with all \
          its interactions. Δ = v_liftoff(C-SEA) − v_liftoff(SEA) per sample point.\n\n\
          ![Sobol' indices](sensitivity.png)\n\n";
    if let Some(delta) = s.series.get(2)
        && let (Some(s2), Some(c2)) = (&delta.indices.s2, &delta.indices.s2_conf)
    {
        let mut pairs: Vec<(String, f64, f64)> = Vec::new();
        for j in 0..names.len() {
            for k in j + 1..names.len() {
                if s2[j][k] > c2[j][k] {
                    pairs.push((format!("{} × {}", names[j], names[k]), s2[j][k], c2[j][k]));
                }
            }
        }
        pairs.sort_by(|a, b| b.1.total_cmp(&a.1));
        let listed: Vec<String> =
            pairs.iter().map(|(p, v, c)| format!("{p} ({})", pm(*v, *c))).collect();
        r += &format!(
            "Second-order indices of Δ above their interval: {}.\n\n",
            if listed.is_empty() { "none".to_string() } else { listed.join(", ") }
        );
    }
    let w = &s.wins;
    let mut t = Table::new(&[
        ("parameter", Align::Left),
        ("midpoint", Align::Right),
        ("C-SEA wins, lower half", Align::Right),
        ("upper half", Align::Right),
    ]);
    for h in &w.halves {
        t.row(vec![
            format!("`{}`", h.param),
            format!("{:.4}", h.split),
            format!("{:.1} %", 100.0 * h.lower),
            format!("{:.1} %", 100.0 * h.upper),
        ]);
    }
    r += &format!(
        "Where C-SEA takes off faster: {:.1} % of the {} sample points (the A rows, a Sobol' \
         sample of the ranges), and by half of each range (the midpoint in the range's spacing):\n\n",
        100.0 * w.share,
        w.points
    );
    r += &t.markdown();
    r += &format!("\n{}\n\n", verdict(s, &names));
    r
}

/// What the indices say, in words computed from them.
fn verdict(s: &SensitivitySection, names: &[String]) -> String {
    let (cvt, sea, delta) = (&s.series[0].indices, &s.series[1].indices, &s.series[2].indices);
    let top = |st: &[f64]| ranked(names, st).into_iter().take(3).collect::<Vec<_>>();
    let main: f64 = delta.s1.iter().sum();
    let first = ranked(names, &delta.s1);
    let half = |p: &str| s.wins.halves.iter().find(|h| h.param == p);
    let claim = |p: &str| match half(p) {
        Some(h) if h.upper > h.lower => format!(
            "C-SEA wins more often in the upper half of {p} ({:.1} % against {:.1} %)",
            100.0 * h.upper,
            100.0 * h.lower
        ),
        Some(h) => format!(
            "C-SEA does not win more often in the upper half of {p} ({:.1} % against {:.1} % in \
             the lower)",
            100.0 * h.upper,
            100.0 * h.lower
        ),
        None => format!("{p} is not sampled"),
    };
    const MOTOR: [&str; 4] = ["m2", "km", "stall_force", "force_share"];
    let (top_cvt, top_sea) = (top(&cvt.st), top(&sea.st));
    let motor_leads = top_cvt.iter().chain(&top_sea).any(|(n, _)| MOTOR.contains(&n.as_str()));
    let jump = match motor_leads {
        false => "none of them a parameter of the motor (m2, km, stall_force, force_share)",
        true => "the motor's parameters among them",
    };
    let interactions = 1.0 - main;
    let shared = match interactions > 0.5 {
        true => "most of it lies in interactions: no single parameter decides when a CVT pays",
        false => "single parameters carry most of it, interactions the rest",
    };
    format!(
        "**What the indices say.** How fast either actuator throws the body is decided by {} for \
         C-SEA and by {} for SEA (their largest total indices), {jump}. Whether the CVT pays is \
         another question: the difference Δ is led at first order by {} (S1 {:.2}), and Δ's \
         first-order indices sum to {:.2}: {shared} ({:.0} % of its variance in interactions). On the paper's \
         claim that C-SEA is better \"in most cases with higher m2 and km\": {}; {}.",
        list(&top_cvt),
        list(&top_sea),
        first[0].0,
        first[0].1,
        main,
        100.0 * interactions.max(0.0),
        claim("km"),
        claim("m2"),
    )
}
