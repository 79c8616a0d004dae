//! Drawing on any plotters backend; `lib.rs` runs each figure on a PNG and an SVG backend.

use contour::ContourBuilder;
use csea_dynamics::{KinematicPoint, Sample};
use csea_fit::Polyline;
use csea_fit::crossover::{Analysis, Plane};
use plotters::coord::Shift;
use plotters::prelude::*;

pub(crate) type R = Result<(), Box<dyn std::error::Error>>;

const CVT: RGBColor = RGBColor(31, 119, 180);
const SEA: RGBColor = RGBColor(214, 39, 40);
pub(crate) const FONT: &str = "sans-serif";

/// One stroke of each transmission, for Figs. 3 and 4.
pub struct TracePair {
    pub cvt: Vec<Sample>,
    pub sea: Vec<Sample>,
    /// Lift-off times \[s\] (None without lift-off).
    pub t_liftoff_cvt: Option<f64>,
    pub t_liftoff_sea: Option<f64>,
}

/// One panel of a trace figure: what to plot against time.
pub struct Panel {
    pub label: &'static str,
    pub unit: &'static str,
    pub value: fn(&Sample) -> f64,
}

/// The data behind Fig. 5.
pub struct Fig5Maps<'a> {
    /// The simulated plane: x = km, y = m2, A = C-SEA, B = SEA.
    pub grid: &'a Plane<'a>,
    pub analysis: &'a Analysis,
}

struct Series<'a> {
    name: String,
    color: RGBColor,
    dashed: bool,
    points: &'a [(f64, f64)],
}

fn bounds(series: &[Series]) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for s in series {
        for &(x, y) in s.points.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
    }
    if x0 > x1 {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = ((y1 - y0) * 0.06).max(1e-9);
    ((x0, x1.max(x0 + 1e-12)), (y0 - pad, y1 + pad))
}

/// One entry of a legend: its text, colour, line width and whether the line is dashed.
type LegendEntry = (String, RGBColor, u32, bool);

/// A legend drawn in an area of its own beside the data (never over it): one row per entry, a
/// short line in the entry's style and its text.
fn legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    font: u32,
    top: i32,
) -> R
where
    DB::ErrorType: 'static,
{
    let row = font as i32 + 9;
    for (i, (text, color, width, dashed)) in entries.iter().enumerate() {
        let y = top + i as i32 * row;
        let style = color.stroke_width(*width);
        if *dashed {
            area.draw(&PathElement::new(vec![(6, y), (15, y)], style))?;
            area.draw(&PathElement::new(vec![(21, y), (30, y)], style))?;
        } else {
            area.draw(&PathElement::new(vec![(6, y), (30, y)], style))?;
        }
        area.draw(&Text::new(text.clone(), (38, y - font as i32 / 2 - 1), (FONT, font)))?;
    }
    Ok(())
}

/// A line chart of several series, with a legend beside the data and optional vertical markers.
fn line_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    markers: &[(f64, RGBColor, String)],
) -> R
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = bounds(series);
    let width = area.dim_in_pixel().0 as i32;
    let (area, side) = area.split_horizontally(width * 70 / 100);
    let area = &area;
    let mut entries: Vec<LegendEntry> = Vec::new();
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 22))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(75)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for s in series {
        let pts: Vec<(f64, f64)> =
            s.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
        let color = s.color;
        let style = color.stroke_width(if s.dashed { 2 } else { 3 });
        if s.dashed {
            chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))?;
        } else {
            chart.draw_series(LineSeries::new(pts, style))?;
        }
        entries.push((s.name.clone(), color, 3, s.dashed));
    }
    for (t, color, label) in markers {
        let c = *color;
        chart.draw_series(DashedLineSeries::new(
            vec![(*t, y0), (*t, y1)],
            4,
            4,
            c.mix(0.7).stroke_width(1),
        ))?;
        entries.push((label.clone(), c, 1, true));
    }
    legend_strip(&side, &entries, 14, 50)
}

pub fn fig2<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    used: &[KinematicPoint],
    crit: &[KinematicPoint],
    labels: (&str, &str),
) -> R
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled("Fig. 2: kinematic CVT, x_u held at x_max", (FONT, 26))?;
    let panels = root.split_evenly((2, 2));
    type Quantity = (&'static str, &'static str, fn(&KinematicPoint) -> f64);
    let quantities: [Quantity; 4] = [
        ("input force F_in", "F_in [N]", |p| p.f_in),
        ("mechanical advantage MA = 1/Gr", "MA [-]", |p| p.ma),
        ("end-effector position x_out", "x_out [m]", |p| p.x_out),
        ("output force F_out", "F_out [N]", |p| p.f_out),
    ];
    for (area, (title, unit, f)) in panels.iter().zip(quantities) {
        let a: Vec<(f64, f64)> = used.iter().map(|p| (p.x_in, f(p))).collect();
        let b: Vec<(f64, f64)> = crit.iter().map(|p| (p.x_in, f(p))).collect();
        // MA grows without bound at the critical slope: show both on the used slope's scale.
        let b = if title.starts_with("mechanical") {
            let top = a.iter().map(|p| p.1).filter(|v| v.is_finite()).fold(0.0, f64::max);
            b.into_iter().filter(|p| p.1 <= top).collect()
        } else {
            b
        };
        let series = [
            Series { name: labels.0.to_string(), color: CVT, dashed: false, points: &a },
            Series { name: labels.1.to_string(), color: BLACK, dashed: true, points: &b },
        ];
        line_panel(area, title, "x_in [m]", unit, &series, &[])?;
    }
    Ok(())
}

pub fn traces<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    data: &TracePair,
    panels: &[Panel; 4],
) -> R
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(title, (FONT, 26))?;
    let areas = root.split_evenly((2, 2));
    for (area, panel) in areas.iter().zip(panels) {
        let c: Vec<(f64, f64)> = data.cvt.iter().map(|s| (s.time, (panel.value)(s))).collect();
        let s: Vec<(f64, f64)> = data.sea.iter().map(|s| (s.time, (panel.value)(s))).collect();
        let series = [
            Series { name: "C-SEA".into(), color: CVT, dashed: false, points: &c },
            Series { name: "SEA".into(), color: SEA, dashed: false, points: &s },
        ];
        let mut markers = Vec::new();
        if let Some(t) = data.t_liftoff_cvt {
            markers.push((t, CVT, format!("lift-off C-SEA {t:.4} s")));
        }
        if let Some(t) = data.t_liftoff_sea {
            markers.push((t, SEA, format!("lift-off SEA {t:.4} s")));
        }
        let y = format!("{} [{}]", panel.label, panel.unit);
        line_panel(area, panel.label, "time [s]", &y, &series, &markers)?;
    }
    Ok(())
}

/// Linear interpolation between colour stops, t in [0, 1].
pub(crate) fn ramp(stops: &[(f64, (u8, u8, u8))], t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let k = stops.windows(2).position(|w| t <= w[1].0).unwrap_or(stops.len() - 2);
    let (a, b) = (stops[k], stops[k + 1]);
    let u = if b.0 > a.0 { (t - a.0) / (b.0 - a.0) } else { 0.0 };
    let mix = |x: u8, y: u8| (x as f64 + u * (y as f64 - x as f64)).round() as u8;
    RGBColor(mix(a.1.0, b.1.0), mix(a.1.1, b.1.1), mix(a.1.2, b.1.2))
}

/// A viridis-like sequential map.
pub(crate) fn sequential(t: f64) -> RGBColor {
    ramp(
        &[
            (0.0, (68, 1, 84)),
            (0.25, (59, 82, 139)),
            (0.5, (33, 145, 140)),
            (0.75, (94, 201, 98)),
            (1.0, (253, 231, 37)),
        ],
        t,
    )
}

/// Blue below zero, white at zero, red above (symmetric about 0).
pub(crate) fn diverging(t: f64) -> RGBColor {
    ramp(&[(0.0, (33, 102, 172)), (0.5, (247, 247, 247)), (1.0, (178, 24, 43))], t)
}

/// A field on a grid uniform in km and in log10 m2, with its axes.
struct Field {
    km: Vec<f64>,
    lm: Vec<f64>,
    values: Vec<f64>,
}

const FINE: usize = 121;

fn field(grid: &Plane, f: impl Fn(f64, f64) -> f64) -> Field {
    let (k0, k1) = (grid.x[0], *grid.x.last().expect("a grid"));
    let (l0, l1) = (grid.y[0].log10(), grid.y.last().expect("a grid").log10());
    let km: Vec<f64> = (0..FINE).map(|i| k0 + (k1 - k0) * i as f64 / (FINE - 1) as f64).collect();
    let lm: Vec<f64> = (0..FINE).map(|j| l0 + (l1 - l0) * j as f64 / (FINE - 1) as f64).collect();
    let mut values = Vec::with_capacity(FINE * FINE);
    for &l in &lm {
        for &k in &km {
            values.push(f(k, 10f64.powf(l)));
        }
    }
    Field { km, lm, values }
}

/// A filled contour map on (km, log m2) with lines drawn over it, and a colour bar beside it.
#[allow(clippy::too_many_arguments)]
fn contour_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    field: &Field,
    levels: &[f64],
    colors: fn(f64) -> RGBColor,
    bar_desc: &str,
    lines: &[(String, RGBColor, bool, &[Polyline])],
) -> R
where
    DB::ErrorType: 'static,
{
    let (w, h) = area.dim_in_pixel();
    // The colour bar and the legend in strips of their own, never over the map.
    let (map_area, bar_area) = area.split_horizontally(w as i32 - 150);
    let (map_area, legend_area) = match lines.is_empty() {
        true => (map_area.clone(), None),
        false => {
            let (m, l) = map_area.split_vertically(h as i32 - 16 - 20 * lines.len() as i32);
            (m, Some(l))
        }
    };
    let (k0, k1) = (field.km[0], *field.km.last().expect("a field"));
    let (l0, l1) = (field.lm[0], *field.lm.last().expect("a field"));
    let mut chart = ChartBuilder::on(&map_area)
        .caption(title, (FONT, 20))
        .margin(10)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(k0..k1, (10f64.powf(l0)..10f64.powf(l1)).log_scale())?;
    let (lo, hi) = (levels[0], *levels.last().expect("levels"));
    let t = |v: f64| if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
    // A diverging scale (symmetric about 0) colours each band by its level farther from 0, so
    // the bands next to 0 show the lead they hold and none is the scale's white.
    let signed = lo < 0.0 && (lo + hi).abs() <= 1e-12 * hi.abs();
    let band = |k: usize| -> f64 {
        let upper = levels.get(k + 1).copied().unwrap_or(hi);
        if signed && levels[k] >= 0.0 { upper } else { levels[k] }
    };
    // Filled regions value >= level, in ascending order: each covers the one below.
    let (nx, ny) = (field.km.len(), field.lm.len());
    let to_data = |x: f64, y: f64| {
        let u = (x - 0.5).clamp(0.0, (nx - 1) as f64);
        let v = (y - 0.5).clamp(0.0, (ny - 1) as f64);
        (k0 + (k1 - k0) * u / (nx - 1) as f64, 10f64.powf(l0 + (l1 - l0) * v / (ny - 1) as f64))
    };
    chart.draw_series(std::iter::once(Rectangle::new(
        [(k0, 10f64.powf(l0)), (k1, 10f64.powf(l1))],
        colors(t(band(0))).filled(),
    )))?;
    let builder = ContourBuilder::new(nx, ny, true);
    let bands = builder.contours(&field.values, &levels[1..]).map_err(|e| format!("{e:?}"))?;
    for (k, b) in bands.iter().enumerate() {
        let color = colors(t(band(k + 1)));
        for poly in b.geometry().0.iter() {
            let pts: Vec<(f64, f64)> =
                poly.exterior().0.iter().map(|c| to_data(c.x, c.y)).collect();
            chart.draw_series(std::iter::once(Polygon::new(pts, color.filled())))?;
        }
    }
    km_m2_mesh(&mut chart)?;
    let mut entries: Vec<LegendEntry> = Vec::new();
    for (name, color, dashed, polylines) in lines {
        let c = *color;
        for pl in polylines.iter() {
            let style = c.stroke_width(3);
            if *dashed {
                chart.draw_series(DashedLineSeries::new(pl.clone(), 10, 6, style))?;
            } else {
                chart.draw_series(LineSeries::new(pl.clone(), style))?;
            }
        }
        // A white line shows in the legend on a grey field.
        let shown = if c == WHITE { RGBColor(150, 150, 150) } else { c };
        let name = if c == WHITE { format!("{name} (white)") } else { name.clone() };
        entries.push((name, shown, 3, *dashed));
    }
    if let Some(legend) = legend_area {
        legend_strip(&legend, &entries, 13, 12)?;
    }
    let bands: Vec<(f64, f64, RGBColor)> =
        (0..levels.len() - 1).map(|k| (levels[k], levels[k + 1], colors(t(band(k))))).collect();
    colour_bar(&bar_area, (lo, hi), bar_desc, &bands)
}

/// The axes of a map over (km, m2 on a log scale): titles, labels, faint grid.
fn km_m2_mesh<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, LogCoord<f64>>,
    >,
) -> R
where
    DB::ErrorType: 'static,
{
    chart
        .configure_mesh()
        .x_desc("km [N·s/m]")
        .y_desc("m2 [kg] (log scale)")
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .y_label_formatter(&|v| format!("{v:.3}"))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.15))
        .draw()?;
    Ok(())
}

/// A colour bar's tick label: plotters' own text of the value, but a zero that rounding made
/// negative (a tick at −1e-17 of a scale through zero) without its sign.
pub(crate) fn bar_tick(v: &f64) -> String {
    use plotters::coord::ranged1d::ValueFormatter;
    use plotters::coord::types::RangedCoordf64;
    let text = <RangedCoordf64 as ValueFormatter<f64>>::format(v);
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

/// A colour bar: a small chart of coloured bands from `lo` to `hi`, titled `label`.
pub(crate) fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (lo, hi): (f64, f64),
    label: &str,
    bands: &[(f64, f64, RGBColor)],
) -> R
where
    DB::ErrorType: 'static,
{
    // Room for the tick labels and, apart from them, the axis label; the left margin (where the
    // strip has room for it beside a bar at least 20 px wide) keeps the label clear of the last
    // tick label of a panel beside the strip, which may reach into it.
    let spare = area.dim_in_pixel().0 as i32 - 95 - 8 - 20;
    let mut bar = ChartBuilder::on(area)
        .margin_left(spare.clamp(0, 24))
        .margin_top(40)
        .margin_bottom(55)
        .margin_right(8)
        .y_label_area_size(95)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    bar.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_label_formatter(&bar_tick)
        .y_desc(label)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    bar.draw_series(
        bands.iter().map(|&(a, b, c)| Rectangle::new([(0.0, a), (1.0, b)], c.filled())),
    )?;
    Ok(())
}

fn levels(values: &[f64], n: usize) -> Vec<f64> {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    (0..=n).map(|i| lo + (hi - lo) * i as f64 / n as f64).collect()
}

/// A fitted surface in 3-D over (km, log10 m2) with the simulated points.
fn surface<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    f: &dyn Fn(f64, f64) -> f64,
    points: &[(f64, f64, f64)],
    (k0, k1, l0, l1): (f64, f64, f64, f64),
    color: RGBColor,
) -> R
where
    DB::ErrorType: 'static,
{
    let n = 24;
    let ks: Vec<f64> = (0..=n).map(|i| k0 + (k1 - k0) * i as f64 / n as f64).collect();
    let ls: Vec<f64> = (0..=n).map(|j| l0 + (l1 - l0) * j as f64 / n as f64).collect();
    // The box holds the simulated points and the whole fitted surface.
    let on_surface = ks.iter().flat_map(|&k| ls.iter().map(move |&l| (k, l)));
    let zs = points.iter().map(|p| p.2).chain(on_surface.map(|(k, l)| f(k, 10f64.powf(l))));
    let (z0, z1) =
        zs.filter(|z| z.is_finite()).fold((f64::MAX, f64::MIN), |(a, b), z| (a.min(z), b.max(z)));
    let pad = 0.02 * (z1 - z0).max(1e-9);
    let (z0, z1) = (z0 - pad, z1 + pad);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 20))
        .margin(12)
        .build_cartesian_3d(k0..k1, z0..z1, l0..l1)?;
    chart.with_projection(|mut pb| {
        pb.yaw = 0.65;
        pb.pitch = 0.35;
        pb.scale = 0.8;
        pb.into_matrix()
    });
    // The km axis leaves its last tick out: at the box's front corner it would print over the
    // depth axis's first.
    let km_tick = |v: &f64| {
        if (*v - k1).abs() < 1e-9 * k1.abs().max(1.0) { String::new() } else { format!("{v:.1}") }
    };
    chart
        .configure_axes()
        .label_style((FONT, 12))
        .light_grid_style(BLACK.mix(0.1))
        .max_light_lines(3)
        .x_formatter(&km_tick)
        .draw()?;
    // Axis titles, placed in the box's coordinates just outside its edges.
    let style = (FONT, 15).into_font().color(&BLACK);
    let (dk, dl, dz) = (k1 - k0, l1 - l0, z1 - z0);
    chart.draw_series([
        Text::new("km [N·s/m]", (k0 + 0.3 * dk, z0, l1 + 0.32 * dl), style.clone()),
        Text::new("log10 m2 [kg]", (k1 + 0.12 * dk, z0, l0 + 0.45 * dl), style.clone()),
        Text::new("v_max [m/s]", (k0, z1 + 0.12 * dz, l1), style),
    ])?;
    chart.draw_series(
        SurfaceSeries::xoz(ks.iter().copied(), ls.iter().copied(), |k, l| {
            f(k, 10f64.powf(l)).clamp(z0, z1)
        })
        .style(color.mix(0.35).filled()),
    )?;
    chart.draw_series(
        points.iter().map(|&(k, l, v)| Circle::new((k, v, l), 1, BLACK.mix(0.6).filled())),
    )?;
    Ok(())
}

pub fn fig5<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, maps: &Fig5Maps) -> R
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let a = maps.analysis;
    let g = maps.grid;
    let title = format!(
        "Fig. 5: v_max of C-SEA and SEA over km × m2, {} fits (y = {})",
        a.model,
        a.y.name()
    );
    let root = root.titled(&title, (FONT, 24))?;
    let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 * 45 / 100);
    let tops = top.split_evenly((1, 2));
    let bottoms = bottom.split_evenly((1, 3));
    let y = a.y;
    let f_cvt = |k: f64, m: f64| a.fit_cvt.eval(k, y.of(m));
    let f_sea = |k: f64, m: f64| a.fit_sea.eval(k, y.of(m));
    let pts = |v: &ndarray::ArrayView2<f64>| -> Vec<(f64, f64, f64)> {
        v.indexed_iter()
            .filter(|(_, z)| !z.is_nan())
            .map(|((j, i), &z)| (g.x[i], g.y[j].log10(), z))
            .collect()
    };
    let dom =
        (g.x[0], *g.x.last().expect("grid"), g.y[0].log10(), g.y.last().expect("grid").log10());
    surface(
        &tops[0],
        "C-SEA: fitted v_max [m/s] and simulated points (x: km, depth: log10 m2)",
        &f_cvt,
        &pts(&g.a),
        dom,
        CVT,
    )?;
    surface(
        &tops[1],
        "SEA: fitted v_max [m/s] and simulated points (x: km, depth: log10 m2)",
        &f_sea,
        &pts(&g.b),
        dom,
        SEA,
    )?;

    let fc = field(g, f_cvt);
    let fs = field(g, f_sea);
    let mut both = fc.values.clone();
    both.extend(&fs.values);
    let lv = levels(&both, 12);
    let mut lines: Vec<(String, RGBColor, bool, &[Polyline])> = vec![
        (format!("crossover, {} fits", a.model), BLACK, false, &a.from_fit.polylines),
        (
            "crossover, simulated grid".into(),
            RGBColor(255, 255, 255),
            false,
            &a.from_grid.polylines,
        ),
    ];
    if let Some(p) = &a.paper {
        lines.push(("paper's red line".into(), RGBColor(255, 0, 0), true, &p.polylines));
    }
    contour_map(&bottoms[0], "C-SEA fitted v_max", &fc, &lv, sequential, "v_max [m/s]", &lines)?;
    contour_map(&bottoms[1], "SEA fitted v_max", &fs, &lv, sequential, "v_max [m/s]", &lines)?;
    let fd = field(g, |k, m| f_cvt(k, m) - f_sea(k, m));
    let span = fd.values.iter().filter(|v| v.is_finite()).fold(0.0f64, |a, v| a.max(v.abs()));
    let dl: Vec<f64> = (0..=12).map(|i| -span + 2.0 * span * i as f64 / 12.0).collect();
    contour_map(
        &bottoms[2],
        "Δ = C-SEA − SEA (fits); red: C-SEA wins",
        &fd,
        &dl,
        diverging,
        "Δ v_max [m/s]",
        &lines,
    )?;
    Ok(())
}

/// Cell edges around increasing sample positions: midpoints, extended by half a cell at the ends
/// (geometric midpoints when `log`).
fn edges(v: &[f64], log: bool) -> Vec<f64> {
    let mid = |a: f64, b: f64| if log { (a * b).sqrt() } else { 0.5 * (a + b) };
    let n = v.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(if n > 1 {
        if log { v[0] * (v[0] / v[1]).sqrt() } else { (v[0] - 0.5 * (v[1] - v[0])).max(0.0) }
    } else {
        v[0]
    });
    for w in v.windows(2) {
        e.push(mid(w[0], w[1]));
    }
    e.push(if n > 1 {
        if log {
            v[n - 1] * (v[n - 1] / v[n - 2]).sqrt()
        } else {
            v[n - 1] + 0.5 * (v[n - 1] - v[n - 2])
        }
    } else {
        v[0]
    });
    e
}

/// How a cell map colours its values.
#[derive(Clone, Copy)]
enum CellScale {
    /// log10 |value|, sequential colours, over `range` (in log10 units).
    LogAbs,
    /// The value itself, sequential colours.
    Linear,
    /// The value itself, blue below zero and red above (give a range symmetric about 0).
    Signed,
}

/// A map of one value per (km, m2) cell, grey where there is none, with a colour bar.
#[allow(clippy::too_many_arguments)]
fn cell_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    km: &[f64],
    m2: &[f64],
    values: &[Option<f64>],
    (lo, hi): (f64, f64),
    scale: CellScale,
    bar_label: &str,
) -> R
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    let (map_area, bar_area) = area.split_horizontally(w * 82 / 100);
    let (ek, em) = (edges(km, false), edges(m2, true));
    let mut chart = ChartBuilder::on(&map_area)
        .caption(title, (FONT, 20))
        .margin(10)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(ek[0]..ek[km.len()], (em[0]..em[m2.len()]).log_scale())?;
    let span = if hi > lo { hi - lo } else { 1.0 };
    let color = |t: f64| match scale {
        CellScale::Signed => diverging(t),
        _ => sequential(t),
    };
    let t = |e: f64| match scale {
        CellScale::LogAbs => (e.abs().max(1e-300).log10() - lo) / span,
        _ => (e - lo) / span,
    };
    let nx = km.len();
    chart.draw_series(values.iter().enumerate().map(|(idx, e)| {
        let (i, j) = (idx % nx, idx / nx);
        let c = e.map_or(RGBColor(200, 200, 200), |e| color(t(e)));
        Rectangle::new([(ek[i], em[j]), (ek[i + 1], em[j + 1])], c.filled())
    }))?;
    km_m2_mesh(&mut chart)?;
    let (bar_lo, bar_hi) = if hi > lo { (lo, hi) } else { (lo - 0.5, lo + 0.5) };
    let n = 48;
    let bands: Vec<(f64, f64, RGBColor)> = (0..n)
        .map(|k| {
            let at = |k: usize| bar_lo + (bar_hi - bar_lo) * k as f64 / n as f64;
            (at(k), at(k + 1), color(k as f64 / (n - 1) as f64))
        })
        .collect();
    colour_bar(&bar_area, (bar_lo, bar_hi), bar_label, &bands)
}

/// The range of the present values, or (0, 1) if there are none.
fn value_range(values: &[Option<f64>]) -> (f64, f64) {
    let present: Vec<f64> = values.iter().flatten().copied().filter(|v| v.is_finite()).collect();
    let lo = present.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = present.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) }
}

/// The best CVT for every (km, m2) of a grid: four maps.
pub struct OptimumMaps<'a> {
    pub km: &'a [f64],
    pub m2: &'a [f64],
    /// Per cell, index j·km.len() + i (None: no optimum).
    pub g0: &'a [Option<f64>],
    pub r: &'a [Option<f64>],
    /// v_liftoff of the best CVT minus that of the paper's CVT (G0 = 2, R = 9.9) \[m/s\].
    pub gain_over_paper: &'a [Option<f64>],
    /// v_liftoff of the best CVT minus that of the SEA \[m/s\]; negative where the SEA still wins.
    pub gain_over_sea: &'a [Option<f64>],
}

pub fn optimum_maps<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, m: &OptimumMaps) -> R
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root =
        root.titled("The best CVT for every motor (highest jump: maximum v_liftoff)", (FONT, 24))?;
    let panels = root.split_evenly((2, 2));
    cell_map(
        &panels[0],
        "optimal G0",
        m.km,
        m.m2,
        m.g0,
        value_range(m.g0),
        CellScale::Linear,
        "G0 [-]",
    )?;
    cell_map(
        &panels[1],
        "optimal R",
        m.km,
        m.m2,
        m.r,
        value_range(m.r),
        CellScale::Linear,
        "R [1/m]",
    )?;
    cell_map(
        &panels[2],
        "gain in apex height over the paper's CVT (G0 = 2, R = 9.9)",
        m.km,
        m.m2,
        m.gain_over_paper,
        value_range(m.gain_over_paper),
        CellScale::Linear,
        "Δapex_height [m]",
    )?;
    let (lo, hi) = value_range(m.gain_over_sea);
    let a = lo.abs().max(hi.abs()).max(1e-9);
    cell_map(
        &panels[3],
        "gain in apex height over the SEA (blue: the SEA still wins)",
        m.km,
        m.m2,
        m.gain_over_sea,
        (-a, a),
        CellScale::Signed,
        "Δapex_height [m]",
    )?;
    Ok(())
}

/// The Pareto front of one design: least peak output force for each required take-off velocity.
pub struct ParetoFront<'a> {
    pub title: &'a str,
    /// (v_liftoff \[m/s\], peak output force \[N\]) along the front, v_liftoff increasing.
    pub front: &'a [(f64, f64)],
    /// The paper's CVT and the SEA for comparison, if they lift off.
    pub paper_cvt: Option<(f64, f64)>,
    pub sea: Option<(f64, f64)>,
}

pub fn pareto<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, p: &ParetoFront) -> R
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let pts: Vec<(f64, f64)> = p.front.iter().copied().chain(p.paper_cvt).chain(p.sea).collect();
    let (x0, x1) = pts.iter().fold((f64::MAX, f64::MIN), |a, q| (a.0.min(q.0), a.1.max(q.0)));
    let (y0, y1) = pts.iter().fold((f64::MAX, f64::MIN), |a, q| (a.0.min(q.1), a.1.max(q.1)));
    let pad = |a: f64, b: f64| {
        let d = (b - a).abs().max(1e-6) * 0.08;
        (a - d, b + d)
    };
    let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
    let mut chart = ChartBuilder::on(root)
        .caption(p.title, (FONT, 22))
        .margin(16)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("v_liftoff [m/s] (jump height v_liftoff²/2g)")
        .y_desc("peak output force [N] (structural load)")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    chart
        .draw_series(LineSeries::new(p.front.to_vec(), CVT.stroke_width(3)))?
        .label("best CVT (Pareto front)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], CVT.stroke_width(3)));
    chart.draw_series(p.front.iter().map(|&q| Circle::new(q, 4, CVT.filled())))?;
    if let Some(q) = p.paper_cvt {
        chart
            .draw_series(std::iter::once(TriangleMarker::new(q, 8, BLACK.filled())))?
            .label("paper's CVT (G0 = 2, R = 9.9)")
            .legend(|(x, y)| TriangleMarker::new((x + 12, y), 6, BLACK.filled()));
    }
    if let Some(q) = p.sea {
        chart
            .draw_series(std::iter::once(Cross::new(q, 8, SEA.stroke_width(3))))?
            .label("SEA")
            .legend(|(x, y)| Cross::new((x + 12, y), 6, SEA.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font((FONT, 15))
        .draw()?;
    Ok(())
}

/// The Euler error at the paper's dt of every Fig. 5 design, against the adaptive integrator.
pub struct ErrorMap<'a> {
    pub km: &'a [f64],
    pub m2: &'a [f64],
    /// Euler v_max − adaptive v_max per design \[m/s\], index j·km.len() + i; None without lift-off.
    pub cvt: &'a [Option<f64>],
    pub sea: &'a [Option<f64>],
    pub dt: f64,
}

pub fn error_map<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, m: &ErrorMap) -> R
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let title = format!(
        "Euler (dt = {:e} s) against the adaptive integrator: |error in v_max| per design",
        m.dt
    );
    let root = root.titled(&title, (FONT, 24))?;
    let panels = root.split_evenly((1, 2));
    let all: Vec<f64> =
        m.cvt.iter().chain(m.sea).flatten().map(|e| e.abs().max(1e-300).log10()).collect();
    let lo = all.iter().copied().fold(f64::MAX, f64::min).max(-12.0);
    let hi = all.iter().copied().fold(f64::MIN, f64::max);
    let range = if hi > lo { (lo.floor(), hi.ceil()) } else { (lo - 1.0, lo + 1.0) };
    let label = "log10 |v_max error| [m/s]";
    cell_map(
        &panels[0],
        "C-SEA (grey: no lift-off)",
        m.km,
        m.m2,
        m.cvt,
        range,
        CellScale::LogAbs,
        label,
    )?;
    cell_map(
        &panels[1],
        "SEA (grey: no lift-off)",
        m.km,
        m.m2,
        m.sea,
        range,
        CellScale::LogAbs,
        label,
    )?;
    Ok(())
}

/// The best CVT shape of a few motors beside the best line and the paper's line, and the gain of
/// the best shape over the best line for every motor of a grid.
pub struct BestShapes<'a> {
    /// Per motor: its label, and the best shape's and best line's (x_in, Gr) and (x_in, x_out).
    pub motors: &'a [ShapeCurves],
    /// The paper's line (G0 = 2, R = 9.9): (x_in, Gr) and (x_in, x_out).
    pub paper: &'a ShapeCurve,
    pub km: &'a [f64],
    pub m2: &'a [f64],
    /// The apex height of the best shape minus that of the best line \[m\], index j·km.len() + i.
    pub gain_over_line: &'a [Option<f64>],
    /// The stroke x_max \[m\]: marked, and the curves past it (the last segment continued) drawn
    /// apart.
    pub stroke: f64,
}

/// One gear-ratio profile as curves over its input travel.
pub struct ShapeCurve {
    /// (x_in \[m\], Gr \[-\]).
    pub ratio: Vec<(f64, f64)>,
    /// (x_in \[m\], x_out \[m\]).
    pub output: Vec<(f64, f64)>,
}

/// A motor's best shape and best line.
pub struct ShapeCurves {
    pub label: String,
    pub shape: ShapeCurve,
    pub line: ShapeCurve,
}

const PALETTE: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
];

pub fn best_shapes<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, b: &BestShapes) -> R
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root =
        root.titled("The best CVT shape (5 knots) against the best straight line", (FONT, 24))?;
    // The legend of both curve panels in a strip of its own below them, never over the data.
    let height = root.dim_in_pixel().1 as i32;
    let (top, strip) = root.split_vertically(height - 130);
    let panels = top.split_evenly((1, 3));
    let mut entries: Vec<LegendEntry> = vec![("paper's line".into(), BLACK, 2, false)];
    for (m, c) in b.motors.iter().zip(PALETTE.iter().cycle()) {
        entries.push((format!("{}: best shape", m.label), *c, 3, false));
        entries.push((format!("{}: best line", m.label), *c, 2, true));
    }
    entries.push((
        "x_in = x_max (the stroke); fainter beyond: the last segment continued".into(),
        BLACK,
        1,
        true,
    ));
    let (left, right) = strip.split_horizontally(strip.dim_in_pixel().0 as i32 / 3);
    let half = entries.len().div_ceil(2);
    legend_strip(&left, &entries[..half], 13, 12)?;
    legend_strip(&right, &entries[half..], 13, 12)?;
    shape_curves(&panels[0], b, "gear ratio Gr(x_in)", "Gr [-]", &|c| &c.ratio)?;
    shape_curves(&panels[1], b, "output travel x_out(x_in)", "x_out [m]", &|c| &c.output)?;
    cell_map(
        &panels[2],
        "gain in apex height of the best shape over the best line",
        b.km,
        b.m2,
        b.gain_over_line,
        value_range(b.gain_over_line),
        CellScale::Linear,
        "Δapex_height [m]",
    )?;
    Ok(())
}

/// One curve panel of [`best_shapes`]: curve `f` of the paper's line and of each motor's best
/// shape and best line, each drawn up to the stroke and faintly past it (the last segment
/// extrapolated), with the stroke marked.
fn shape_curves<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    b: &BestShapes,
    title: &str,
    y_desc: &str,
    f: &dyn Fn(&ShapeCurve) -> &Vec<(f64, f64)>,
) -> R
where
    DB::ErrorType: 'static,
{
    let mut pts: Vec<(f64, f64)> = f(b.paper).clone();
    for m in b.motors {
        pts.extend(f(&m.shape));
        pts.extend(f(&m.line));
    }
    let stroke = b.stroke;
    let split = |pts: &[(f64, f64)]| -> [Vec<(f64, f64)>; 2] {
        let inside: Vec<(f64, f64)> = pts.iter().copied().filter(|p| p.0 <= stroke).collect();
        let mut past: Vec<(f64, f64)> = inside.last().copied().into_iter().collect();
        past.extend(pts.iter().copied().filter(|p| p.0 > stroke));
        [inside, if past.len() >= 2 { past } else { Vec::new() }]
    };
    let x1 = pts.iter().map(|p| p.0).fold(0.0, f64::max);
    let y1 = pts.iter().map(|p| p.1).fold(0.0, f64::max) * 1.05;
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..x1.max(1e-9), 0.0..y1.max(1e-9))?;
    chart
        .configure_mesh()
        .x_desc("x_in [m]")
        .y_desc(y_desc)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .draw()?;
    let mut draw = |pts: &[(f64, f64)], c: RGBColor, width: u32, dashed: bool| -> R {
        let [inside, past] = split(pts);
        let faint = c.mix(0.35).stroke_width(width.max(2) - 1);
        if dashed {
            chart.draw_series(DashedLineSeries::new(inside, 8, 5, c.stroke_width(width)))?;
            chart.draw_series(DashedLineSeries::new(past, 8, 5, faint))?;
        } else {
            chart.draw_series(LineSeries::new(inside, c.stroke_width(width)))?;
            chart.draw_series(DashedLineSeries::new(past, 3, 3, faint))?;
        }
        Ok(())
    };
    draw(f(b.paper), BLACK, 2, false)?;
    for (m, c) in b.motors.iter().zip(PALETTE.iter().cycle()) {
        draw(f(&m.shape), *c, 3, false)?;
        draw(f(&m.line), *c, 2, true)?;
    }
    if stroke <= x1 {
        chart.draw_series(DashedLineSeries::new(
            vec![(stroke, 0.0), (stroke, y1)],
            6,
            4,
            BLACK.mix(0.6).stroke_width(1),
        ))?;
    }
    Ok(())
}
