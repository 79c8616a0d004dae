//! The paper's figures, drawn with plotters into memory: each figure comes back as PNG bytes (for
//! viewing) and SVG text (for papers); the caller decides where they are written.
//!
//! Text uses DejaVu Sans, committed in `assets/fonts` and registered with plotters' `ab_glyph`
//! backend, so no system font library is needed. Each function takes the data behind the figure
//! (computed elsewhere) and returns a [`Figure`]. No path is opened here.

mod bars;
mod draw;
mod map;

pub use bars::{IndicesBars, IndicesPanel};
pub use draw::{
    BestShapes, ErrorMap, Fig5Maps, OptimumMaps, ParetoFront, ShapeCurve, ShapeCurves, TracePair,
};
pub use map::{Family, MapAxis, MapPanel, Maps, Scale};

/// Why a figure could not be drawn or encoded.
#[derive(Debug, thiserror::Error)]
#[error("drawing {figure} ({format}): {reason}")]
pub struct FigureError {
    /// Which figure (`fig2`, `pareto`, ...).
    pub figure: &'static str,
    /// `png` or `svg`.
    pub format: &'static str,
    pub reason: String,
}

impl FigureError {
    /// A figure that cannot be drawn is the engine's failure, not the user's input.
    pub fn is_input(&self) -> bool {
        false
    }
}

/// One figure, rendered: the PNG file's bytes and the SVG document.
#[derive(Debug, Clone)]
pub struct Figure {
    pub png: Vec<u8>,
    pub svg: String,
}

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Registers the committed font as plotters' `sans-serif` (idempotent).
fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is committed and valid; a failure here would only lose the text.
        let _ =
            plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, FONT);
    });
}

/// Size of Figs. 2-4 in pixels (PNG) and user units (SVG).
pub const SIZE: (u32, u32) = (1200, 900);
/// Size of Fig. 5 (five panels).
pub const FIG5_SIZE: (u32, u32) = (1800, 1250);
/// Pixels of the 2 × 2 line-chart figures (Figs. 2–4), whose legends stand beside each chart.
pub const LEGEND_SIZE: (u32, u32) = (1600, 950);

/// Draws `draw` on an RGB buffer (PNG-encoded) and on an SVG string.
fn render(
    figure: &'static str,
    size: (u32, u32),
    draw: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> draw::R,
    draw_svg: impl Fn(&DrawingArea<SVGBackend, Shift>) -> draw::R,
) -> Result<Figure, FigureError> {
    register_font();
    let err = |format| {
        move |e: Box<dyn std::error::Error>| FigureError { figure, format, reason: e.to_string() }
    };
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw(&root).map_err(err("png"))?;
        root.present().map_err(|e| err("png")(Box::new(e)))?;
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw_svg(&root).map_err(err("svg"))?;
        root.present().map_err(|e| err("svg")(Box::new(e)))?;
    }
    let mut png = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png, size.0, size.1);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| err("png")(Box::new(e)))?;
        writer.write_image_data(&rgb).map_err(|e| err("png")(Box::new(e)))?;
    }
    Ok(Figure { png, svg })
}

/// Renders one figure with the same drawing function on both backends.
macro_rules! both {
    ($name:expr, $size:expr, $draw:expr) => {
        render($name, $size, |root| $draw(root), |root| $draw(root))
    };
}

use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, IntoDrawingArea, SVGBackend};

/// Fig. 2: the kinematic CVT — F_in, MA, x_out, F_out against x_in, for R = 9.9 and R = R_crit.
pub fn fig2(
    r_used: &[csea_dynamics::KinematicPoint],
    r_crit: &[csea_dynamics::KinematicPoint],
    labels: (&str, &str),
) -> Result<Figure, FigureError> {
    both!("fig2", LEGEND_SIZE, |root| draw::fig2(root, r_used, r_crit, labels))
}

/// Figs. 3 and 4: four time series of one stroke, C-SEA against SEA, lift-off marked.
pub fn traces(
    title: &str,
    data: &TracePair,
    panels: &[draw::Panel; 4],
) -> Result<Figure, FigureError> {
    both!("traces", LEGEND_SIZE, |root| draw::traces(root, title, data, panels))
}

/// Fig. 5: fitted surfaces in 3-D with the simulated points, their contour maps with the
/// crossover lines and the paper's line, and the map of Δ with its zero contour.
pub fn fig5(maps: &Fig5Maps) -> Result<Figure, FigureError> {
    both!("fig5", FIG5_SIZE, |root| draw::fig5(root, maps))
}

pub use draw::Panel;

/// Sobol' indices S1 and ST with their intervals, one panel per series, each panel 80 pixels per
/// parameter (at least 500), so that the parameters' names stay apart.
pub fn indices(b: &IndicesBars) -> Result<Figure, FigureError> {
    let panel = (80 * b.names.len() as u32).max(500);
    let width = 150 + panel * b.panels.len().max(1) as u32;
    both!("indices", (width, 650), |root| bars::indices(root, b))
}

/// The Euler error of every Fig. 5 design (two panels, C-SEA and SEA).
pub fn error_map(map: &ErrorMap) -> Result<Figure, FigureError> {
    both!("error_map", (1600, 700), |root| draw::error_map(root, map))
}

/// The best CVT over a (km, m2) grid: optimal G0 and R, and the gains over the paper's CVT and
/// over the SEA (four panels).
pub fn optimum_maps(maps: &OptimumMaps) -> Result<Figure, FigureError> {
    both!("optimum_maps", (1600, 1200), |root| draw::optimum_maps(root, maps))
}

/// The best CVT shape of a few motors against their best lines and the paper's line (Gr and x_out
/// over x_in), and the map of its gain over the best line (three panels).
pub fn best_shapes(b: &BestShapes) -> Result<Figure, FigureError> {
    both!("best_shapes", (2100, 700), |root| draw::best_shapes(root, b))
}

/// The Pareto front of take-off velocity v_liftoff against peak output force for one design.
pub fn pareto(front: &ParetoFront) -> Result<Figure, FigureError> {
    both!("pareto", SIZE, |root| draw::pareto(root, front))
}

/// Maps of one outcome (or Δ) over two axes, one panel per slice, on a shared colour scale or
/// one per panel ([`Scale`]). The figure grows with the number of panels (620 × 520 pixels each,
/// beside its colour bar's strip per panel or once).
pub fn maps(m: &Maps) -> Result<Figure, FigureError> {
    let n = m.panels.len().max(1);
    let cols = (n as f64).sqrt().ceil() as u32;
    let rows = (n as u32).div_ceil(cols);
    let bars = match m.scale {
        Scale::Shared => map::BAR_STRIP,
        Scale::PerPanel => map::BAR_STRIP * cols,
    };
    let size = (40 + bars + 620 * cols, 80 + 520 * rows);
    both!("map", size, |root| map::maps(root, m))
}

/// The crossover lines of every slice on one plane, coloured by the slice axis's value.
pub fn family(f: &Family) -> Result<Figure, FigureError> {
    both!("family", SIZE, |root| map::family(root, f))
}
