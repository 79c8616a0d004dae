//! Maps of any outcome over any two axes of a sweep: filled contours of the simulated values, one
//! panel per slice of the other axes on a shared colour scale, grey where a stroke did not lift
//! off, crossover lines over them; and the crossover family, every slice's crossover on one plane
//! coloured by the slice's value. An axis spaced evenly in log is drawn on a log scale (plotted in
//! log10 units, labelled with the values themselves).

use contour::ContourBuilder;
use csea_fit::Polyline;
use ndarray::Array2;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::draw::{FONT, R, colour_bar, diverging, sequential};

/// One axis of a map.
pub struct MapAxis<'a> {
    /// The axis title, with its unit.
    pub label: String,
    pub values: &'a [f64],
    /// Spaced evenly in log: drawn on a log scale.
    pub log: bool,
}

impl MapAxis<'_> {
    fn t(&self, v: f64) -> f64 {
        if self.log { v.log10() } else { v }
    }
    fn range(&self) -> std::ops::Range<f64> {
        let v = self.values;
        self.t(v[0])..self.t(v[v.len() - 1])
    }
    /// A fractional sample index in [0, n − 1] to the plotted coordinate.
    fn at(&self, u: f64) -> f64 {
        let n = self.values.len();
        let u = u.clamp(0.0, (n - 1) as f64);
        let i = (u.floor() as usize).min(n.saturating_sub(2));
        let (a, b) = (self.t(self.values[i]), self.t(self.values[(i + 1).min(n - 1)]));
        a + (u - i as f64) * (b - a)
    }
}

/// One panel: a slice's values over (y, x) (NaN: no lift-off) and the lines drawn over it.
pub struct MapPanel {
    pub title: String,
    pub values: Array2<f64>,
    pub lines: Vec<Polyline>,
}

/// How the panels of a map are coloured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// One colour scale for every panel (values compare across panels), its bar at the right.
    #[default]
    Shared,
    /// Each panel on a scale of its own range, with its own bar (detail within each panel).
    PerPanel,
}

/// A figure of panels sharing axes and a colour scale (or one scale per panel).
pub struct Maps<'a> {
    pub title: String,
    pub x: MapAxis<'a>,
    pub y: MapAxis<'a>,
    /// The colour bar's title (the outcome and its unit, or Δ).
    pub z_label: String,
    /// Blue below zero, red above, symmetric (for Δ); otherwise sequential.
    pub signed: bool,
    pub scale: Scale,
    pub panels: Vec<MapPanel>,
}

/// The level whose colour fills the band from `levels[k]` up to the next level: its lower
/// level, or on a signed (diverging) scale the one farther from 0, so the bands next to 0 are
/// coloured as the leads they hold and no band is the scale's white.
fn band_level(levels: &[f64], k: usize, signed: bool) -> f64 {
    let upper = levels.get(k + 1).copied().unwrap_or(levels[levels.len() - 1]);
    if signed && levels[k] >= 0.0 { upper } else { levels[k] }
}

/// The title's font size: at most `max`, smaller where the title would not fit `width` pixels.
pub(crate) fn title_font(title: &str, width: u32, max: u32) -> u32 {
    let per_char = 0.56;
    let fits = (width as f64 * 0.96 / (title.chars().count() as f64 * per_char)) as u32;
    fits.clamp(10, max)
}

/// Levels of a shared colour scale.
fn scale(panels: &[MapPanel], signed: bool) -> Vec<f64> {
    let finite = panels.iter().flat_map(|p| p.values.iter()).filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo > hi { (0.0, 1.0) } else { (lo, hi) };
    let (lo, hi) = if signed {
        let m = lo.abs().max(hi.abs()).max(1e-12);
        (-m, m)
    } else if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, lo + 0.5)
    };
    (0..=12).map(|k| lo + (hi - lo) * k as f64 / 12.0).collect()
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    m: &Maps,
    p: &MapPanel,
    levels: &[f64],
) -> R
where
    DB::ErrorType: 'static,
{
    let colors = if m.signed { diverging } else { sequential };
    let (lo, hi) = (levels[0], levels[levels.len() - 1]);
    let t = |v: f64| (v - lo) / (hi - lo);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FONT, 18))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(m.x.range(), m.y.range())?;
    let label = |log: bool| {
        move |v: &f64| if log { format!("{:.3}", 10f64.powf(*v)) } else { format!("{v:.3}") }
    };
    let (fx, fy) = (label(m.x.log), label(m.y.log));
    let log_note =
        |a: &MapAxis| if a.log { format!("{} (log scale)", a.label) } else { a.label.clone() };
    chart
        .configure_mesh()
        .x_desc(log_note(&m.x))
        .y_desc(log_note(&m.y))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 14))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.15))
        .draw()?;
    let (ny, nx) = p.values.dim();
    // Filled bands value >= level in ascending order. A sample without a value takes its row's
    // nearest value (so no band runs towards a made-up one) and is greyed over afterwards.
    let mut filled = p.values.clone();
    for mut row in filled.rows_mut() {
        let known: Vec<(usize, f64)> =
            row.iter().enumerate().filter(|(_, v)| !v.is_nan()).map(|(i, v)| (i, *v)).collect();
        for (i, v) in row.iter_mut().enumerate() {
            if v.is_nan() {
                *v = known.iter().min_by_key(|(k, _)| k.abs_diff(i)).map_or(lo, |(_, x)| *x);
            }
        }
    }
    let field: Vec<f64> = filled.iter().copied().collect();
    let (x0, x1) = (m.x.range().start, m.x.range().end);
    let (y0, y1) = (m.y.range().start, m.y.range().end);
    chart
        .draw_series(std::iter::once(Rectangle::new([(x0, y0), (x1, y1)], colors(0.0).filled())))?;
    let to_data = |x: f64, y: f64| (m.x.at(x - 0.5), m.y.at(y - 0.5));
    let bands = ContourBuilder::new(nx, ny, true)
        .contours(&field, &levels[1..levels.len() - 1])
        .map_err(|e| format!("{e:?}"))?;
    for (k, band) in bands.iter().enumerate() {
        let c = colors(t(band_level(levels, k + 1, m.signed)));
        for poly in band.geometry().0.iter() {
            let pts: Vec<(f64, f64)> =
                poly.exterior().0.iter().map(|c| to_data(c.x, c.y)).collect();
            chart.draw_series(std::iter::once(Polygon::new(pts, c.filled())))?;
        }
    }
    let grey = RGBColor(190, 190, 190);
    chart.draw_series(p.values.indexed_iter().filter(|(_, v)| v.is_nan()).map(|((j, i), _)| {
        let (xa, xb) = (m.x.at(i as f64 - 0.5), m.x.at(i as f64 + 0.5));
        let (ya, yb) = (m.y.at(j as f64 - 0.5), m.y.at(j as f64 + 0.5));
        Rectangle::new([(xa, ya), (xb, yb)], grey.filled())
    }))?;
    for line in &p.lines {
        let pts: Vec<(f64, f64)> = line.iter().map(|&(x, y)| (m.x.t(x), m.y.t(y))).collect();
        chart.draw_series(LineSeries::new(pts, BLACK.stroke_width(3)))?;
    }
    Ok(())
}

/// Width in pixels of a colour bar's strip: its bar, ticks and label, whatever the panels.
pub(crate) const BAR_STRIP: u32 = 190;

/// The panels in a grid, with a shared colour bar at the right ([`Scale::Shared`]) or one beside
/// each panel ([`Scale::PerPanel`]).
pub fn maps<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, m: &Maps) -> R
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let font = title_font(&m.title, root.dim_in_pixel().0, 22);
    let root = root.titled(&m.title, (FONT, font))?;
    let (w, _) = root.dim_in_pixel();
    let n = m.panels.len().max(1);
    let cols = (n as f64).sqrt().ceil() as usize;
    let rows = n.div_ceil(cols);
    match m.scale {
        Scale::Shared => {
            let (grid, bar) = root.split_horizontally(w as i32 - BAR_STRIP as i32);
            let levels = scale(&m.panels, m.signed);
            for (area, p) in grid.split_evenly((rows, cols)).iter().zip(&m.panels) {
                panel(area, m, p, &levels)?;
            }
            bar_of(&bar, m, &levels)
        }
        Scale::PerPanel => {
            for (area, p) in root.split_evenly((rows, cols)).iter().zip(&m.panels) {
                let (aw, _) = area.dim_in_pixel();
                let (plot, bar) = area.split_horizontally(aw as i32 - BAR_STRIP as i32);
                let levels = scale(std::slice::from_ref(p), m.signed);
                panel(&plot, m, p, &levels)?;
                bar_of(&bar, m, &levels)?;
            }
            Ok(())
        }
    }
}

/// The colour bar of `levels`, in `area`.
fn bar_of<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, m: &Maps, levels: &[f64]) -> R
where
    DB::ErrorType: 'static,
{
    let colors = if m.signed { diverging } else { sequential };
    let (lo, hi) = (levels[0], levels[levels.len() - 1]);
    let bands: Vec<(f64, f64, RGBColor)> = (0..levels.len() - 1)
        .map(|k| {
            let c = colors((band_level(levels, k, m.signed) - lo) / (hi - lo));
            (levels[k], levels[k + 1], c)
        })
        .collect();
    colour_bar(area, (lo, hi), &m.z_label, &bands)
}

/// The crossover of every slice on one plane, coloured by the slice's value.
pub struct Family<'a> {
    pub title: String,
    pub x: MapAxis<'a>,
    pub y: MapAxis<'a>,
    /// The slice axis (title with unit) and, per slice, its value and crossover lines.
    pub by_label: String,
    pub slices: Vec<(f64, Vec<Polyline>)>,
}

pub fn family<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &Family) -> R
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (w, _) = root.dim_in_pixel();
    let (plot, bar) = root.split_horizontally(w as i32 - BAR_STRIP as i32);
    let font = title_font(&f.title, plot.dim_in_pixel().0, 20);
    let mut chart = ChartBuilder::on(&plot)
        .caption(&f.title, (FONT, font))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(f.x.range(), f.y.range())?;
    let label = |log: bool| {
        move |v: &f64| if log { format!("{:.3}", 10f64.powf(*v)) } else { format!("{v:.3}") }
    };
    let (fx, fy) = (label(f.x.log), label(f.y.log));
    chart
        .configure_mesh()
        .x_desc(&f.x.label)
        .y_desc(if f.y.log { format!("{} (log scale)", f.y.label) } else { f.y.label.clone() })
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .bold_line_style(BLACK.mix(0.15))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    // A slice of no finite value (no force limit: +∞) has no place on a colour scale: left out
    // (its map panel shows it).
    let values: Vec<f64> = f.slices.iter().map(|s| s.0).filter(|v| v.is_finite()).collect();
    let (lo, hi) = values.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else if lo.is_finite() {
        (lo - 0.5, lo + 0.5)
    } else {
        (0.0, 1.0)
    };
    for (v, lines) in f.slices.iter().filter(|s| s.0.is_finite()) {
        let c = sequential(((v - lo) / (hi - lo)).clamp(0.0, 1.0) * 0.9);
        for l in lines {
            let pts: Vec<(f64, f64)> = l.iter().map(|&(x, y)| (f.x.t(x), f.y.t(y))).collect();
            chart.draw_series(LineSeries::new(pts, c.stroke_width(3)))?;
        }
    }
    let n = 48;
    let bands: Vec<(f64, f64, RGBColor)> = (0..n)
        .map(|k| {
            let at = |k: usize| lo + (hi - lo) * k as f64 / n as f64;
            (at(k), at(k + 1), sequential(k as f64 / (n - 1) as f64 * 0.9))
        })
        .collect();
    colour_bar(&bar, (lo, hi), &f.by_label, &bands)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a signed (Δ) scale no band takes the scale's white (its colour at 0): a band next to 0
    /// is coloured as the level farther from 0, so a lead of a tenth of the range shows as one.
    #[test]
    fn no_band_of_a_signed_scale_is_white() {
        let values = Array2::from_shape_vec((1, 3), vec![-0.2, 0.02, 0.25]).unwrap();
        let panel = MapPanel { title: String::new(), values, lines: Vec::new() };
        let levels = scale(std::slice::from_ref(&panel), true);
        let (lo, hi) = (levels[0], levels[levels.len() - 1]);
        assert_eq!((lo, hi), (-0.25, 0.25), "a symmetric scale over the values");
        let white = diverging(0.5);
        for k in 0..levels.len() - 1 {
            let at = band_level(&levels, k, true);
            assert_ne!(diverging((at - lo) / (hi - lo)), white, "band {k} from {}", levels[k]);
        }
        // The band holding +0.02 (a lead of 0.02 m/s in a ±0.25 range) is red, not white.
        let k = levels.windows(2).position(|w| w[0] <= 0.02 && 0.02 < w[1]).unwrap();
        let c = diverging((band_level(&levels, k, true) - lo) / (hi - lo));
        assert!(c.0 > c.2, "{c:?} is not red");
    }

    /// A colour bar's ticks read as plotters writes them, but no zero carries a sign.
    #[test]
    fn a_colour_bar_tick_at_zero_has_no_sign() {
        use crate::draw::bar_tick;
        assert_eq!(bar_tick(&-1e-17), bar_tick(&0.0));
        assert!(!bar_tick(&-1e-17).starts_with('-'), "{}", bar_tick(&-1e-17));
        assert_eq!(bar_tick(&-0.25), "-0.25");
        assert_eq!(bar_tick(&0.1), "0.1");
    }
}
