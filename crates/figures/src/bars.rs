//! Sobol' indices as bars: per parameter the first-order index S1 and the total index ST, each with
//! its confidence interval as a whisker, one panel per series (e.g. C-SEA, SEA and their Δ).

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::draw::{FONT, R};

const S1: RGBColor = RGBColor(31, 119, 180);
const ST: RGBColor = RGBColor(255, 127, 14);

/// One panel: a series' indices, in the order of `names`.
pub struct IndicesPanel {
    pub title: String,
    pub s1: Vec<f64>,
    pub s1_conf: Vec<f64>,
    pub st: Vec<f64>,
    pub st_conf: Vec<f64>,
}

/// The bar chart's data: the parameters and a panel per series.
pub struct IndicesBars {
    pub title: String,
    pub names: Vec<String>,
    pub panels: Vec<IndicesPanel>,
}

pub fn indices<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, b: &IndicesBars) -> R
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(&b.title, (FONT, 24))?;
    let areas = root.split_evenly((1, b.panels.len().max(1)));
    let d = b.names.len();
    let (lo, hi) = b.panels.iter().fold((0.0f64, 1.0f64), |(lo, hi), p| {
        let ends = |v: &[f64], c: &[f64]| -> (f64, f64) {
            v.iter().zip(c).fold((lo, hi), |(l, h), (x, e)| (l.min(x - e), h.max(x + e)))
        };
        let (l1, h1) = ends(&p.s1, &p.s1_conf);
        let (l2, h2) = ends(&p.st, &p.st_conf);
        (l1.min(l2), h1.max(h2))
    });
    let (lo, hi) = (lo - 0.05, hi + 0.05);
    for (area, p) in areas.iter().zip(&b.panels) {
        let mut chart = ChartBuilder::on(area)
            .caption(&p.title, (FONT, 20))
            .margin(12)
            .x_label_area_size(70)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5f64..d as f64 - 0.5, lo..hi)?;
        let names = b.names.clone();
        chart
            .configure_mesh()
            .x_labels(d)
            .x_label_formatter(&move |x| {
                let i = x.round();
                match (x - i).abs() < 1e-6 && i >= 0.0 {
                    true => names.get(i as usize).cloned().unwrap_or_default(),
                    false => String::new(),
                }
            })
            .y_desc("Sobol' index [–]")
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 16))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(-0.5, 0.0), (d as f64 - 0.5, 0.0)],
            BLACK.stroke_width(1),
        )))?;
        for (k, (values, conf, color, name)) in
            [(&p.s1, &p.s1_conf, S1, "S1 (first order)"), (&p.st, &p.st_conf, ST, "ST (total)")]
                .into_iter()
                .enumerate()
        {
            let offset = if k == 0 { -0.2 } else { 0.2 };
            let bars = values.iter().enumerate().map(|(i, &v)| {
                let x = i as f64 + offset;
                Rectangle::new([(x - 0.18, 0.0), (x + 0.18, v)], color.filled())
            });
            chart.draw_series(bars)?.label(name).legend(move |(x, y)| {
                Rectangle::new([(x, y - 6), (x + 14, y + 6)], color.filled())
            });
            let whiskers = values.iter().zip(conf.iter()).enumerate().map(|(i, (&v, &c))| {
                let x = i as f64 + offset;
                PathElement::new(vec![(x, v - c), (x, v + c)], BLACK.stroke_width(2))
            });
            chart.draw_series(whiskers)?;
        }
        chart
            .configure_series_labels()
            .label_font((FONT, 15))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    Ok(())
}
