//! The paper's figures, drawn with plotters and written as PNG (for viewing) and SVG (for papers).
//!
//! Text uses DejaVu Sans, committed in `assets/fonts` and registered with plotters' `ab_glyph`
//! backend, so no system font library is needed. Each `figN` function takes the data behind the
//! figure (computed elsewhere) and the path stem; it writes `STEM.png` and `STEM.svg`.

mod draw;

use std::path::{Path, PathBuf};

pub use draw::{ErrorMap, Fig5Maps, OptimumMaps, ParetoFront, TracePair};

/// Why a figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("drawing {path}: {reason}")]
pub struct FigureError {
    pub path: PathBuf,
    pub reason: String,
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

/// The files a figure was written to.
pub fn outputs(stem: &Path) -> [PathBuf; 2] {
    [stem.with_extension("png"), stem.with_extension("svg")]
}

macro_rules! both {
    ($stem:expr, $size:expr, $draw:expr) => {{
        register_font();
        let [png, svg] = outputs($stem);
        let err = |path: &Path| {
            let path = path.to_path_buf();
            move |e: Box<dyn std::error::Error>| FigureError {
                path: path.clone(),
                reason: e.to_string(),
            }
        };
        {
            let root = plotters::prelude::BitMapBackend::new(&png, $size).into_drawing_area();
            $draw(&root).map_err(err(&png))?;
            root.present().map_err(|e| FigureError { path: png.clone(), reason: e.to_string() })?;
        }
        {
            let root = plotters::prelude::SVGBackend::new(&svg, $size).into_drawing_area();
            $draw(&root).map_err(err(&svg))?;
            root.present().map_err(|e| FigureError { path: svg.clone(), reason: e.to_string() })?;
        }
        Ok(())
    }};
}

use plotters::prelude::IntoDrawingArea;

/// Fig. 2: the kinematic CVT — F_in, MA, x_out, F_out against x_in, for R = 9.9 and R = R_crit.
pub fn fig2(
    stem: &Path,
    r_used: &[csea_dynamics::KinematicPoint],
    r_crit: &[csea_dynamics::KinematicPoint],
    labels: (&str, &str),
) -> Result<(), FigureError> {
    both!(stem, SIZE, |root| draw::fig2(root, r_used, r_crit, labels))
}

/// Figs. 3 and 4: four time series of one stroke, C-SEA against SEA, lift-off marked.
pub fn traces(
    stem: &Path,
    title: &str,
    data: &TracePair,
    panels: &[draw::Panel; 4],
) -> Result<(), FigureError> {
    both!(stem, SIZE, |root| draw::traces(root, title, data, panels))
}

/// Fig. 5: fitted surfaces in 3-D with the simulated points, their contour maps with the
/// crossover lines and the paper's line, and the map of Δ with its zero contour.
pub fn fig5(stem: &Path, maps: &Fig5Maps) -> Result<(), FigureError> {
    both!(stem, FIG5_SIZE, |root| draw::fig5(root, maps))
}

pub use draw::Panel;

/// The Euler error of every Fig. 5 design (two panels, C-SEA and SEA).
pub fn error_map(stem: &Path, map: &ErrorMap) -> Result<(), FigureError> {
    both!(stem, (1600, 700), |root| draw::error_map(root, map))
}

/// The best CVT over a (km, m2) grid: optimal G0 and R, and the gains over the paper's CVT and
/// over the SEA (four panels).
pub fn optimum_maps(stem: &Path, maps: &OptimumMaps) -> Result<(), FigureError> {
    both!(stem, (1600, 1200), |root| draw::optimum_maps(root, maps))
}

/// The Pareto front of v_max against peak output force for one design.
pub fn pareto(stem: &Path, front: &ParetoFront) -> Result<(), FigureError> {
    both!(stem, SIZE, |root| draw::pareto(root, front))
}
