//! Rendering a figure once, generically over the plotters backend, to SVG and PNG,
//! with atomic file replacement ([`crate::atomic`]).

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::atomic;
use crate::PlotError;

/// Size of every figure in pixels (SVG user units and PNG pixels).
pub(crate) const SIZE: (u32, u32) = (1000, 750);

/// Font family used for all text (registered from the embedded DejaVu Sans).
pub(crate) const FONT: &str = "sans-serif";

/// Result of drawing on a backend `DB`.
pub(crate) type DrawResult<DB> =
    Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A figure that can draw itself on any plotters backend.
pub(crate) trait Figure {
    /// Draws the figure on `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// Registers the embedded fonts once (plotters' `ab_glyph` text has no system fonts).
fn ensure_fonts() -> Result<(), PlotError> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        let fonts: [(FontStyle, &'static [u8]); 4] = [
            (FontStyle::Normal, dejavu::sans::regular()),
            (FontStyle::Bold, dejavu::sans::bold()),
            (FontStyle::Italic, dejavu::sans::oblique()),
            (FontStyle::Oblique, dejavu::sans::oblique()),
        ];
        for (style, bytes) in fonts {
            plotters::style::register_font(FONT, style, bytes)
                .map_err(|_| format!("cannot register the embedded font ({})", style.as_str()))?;
        }
        Ok(())
    })
    .clone()
    .map_err(PlotError::Draw)
}

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> PlotError {
    PlotError::Draw(e.to_string())
}

fn paint<DB: DrawingBackend, F: Figure>(fig: &F, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    fig.draw(root)?;
    root.present()
}

/// The test-only environment variable [`PAUSE_VAR`]: when it holds a number of
/// seconds, the process sleeps that long once, right after the temporary of its first
/// figure is written and before it is renamed into place, so that a test can kill a
/// run while it writes figures. Not for users.
pub const PAUSE_VAR: &str = "ASGISM_TEST_PAUSE_IN_FIGURES";

fn pause_for_tests() {
    static DONE: AtomicBool = AtomicBool::new(false);
    let Some(secs) = std::env::var(PAUSE_VAR)
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0)
    else {
        return;
    };
    if !DONE.swap(true, Ordering::Relaxed) {
        std::thread::sleep(std::time::Duration::from_secs_f64(secs.min(3600.0)));
    }
}

pub(crate) fn check_stem(stem: &str) -> Result<(), PlotError> {
    let bad = stem.is_empty() || stem.contains(['/', '\\']) || stem == "." || stem == "..";
    if bad {
        return Err(PlotError::Io(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("invalid figure file stem {stem:?}"),
        )));
    }
    Ok(())
}

/// Draws `fig` once per backend and writes `dir/stem.svg` and `dir/stem.png`
/// (creating `dir` if needed), each through a temporary file renamed into place.
pub(crate) fn write_figure<F: Figure>(
    fig: &F,
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    check_stem(stem)?;
    ensure_fonts()?;
    fs::create_dir_all(dir)?;

    let svg_path = dir.join(format!("{stem}.svg"));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        paint(fig, &root).map_err(draw_err)?;
    }
    let tmp = atomic::temp_path(&svg_path);
    if let Err(e) = fs::write(&tmp, svg.as_bytes()) {
        let _ = fs::remove_file(&tmp);
        return Err(PlotError::Io(e));
    }
    pause_for_tests();
    atomic::commit(&tmp, &svg_path)?;

    let png_path = dir.join(format!("{stem}.png"));
    let tmp = atomic::temp_path(&png_path);
    let drawn = {
        let root = BitMapBackend::new(&tmp, SIZE).into_drawing_area();
        paint(fig, &root).map_err(draw_err)
        // The backend is dropped here; it would save an unpresented image on drop.
    };
    match drawn {
        Ok(()) if tmp.is_file() => atomic::commit(&tmp, &png_path)?,
        Ok(()) => {
            return Err(PlotError::Draw(format!(
                "PNG encoder wrote no file for {stem}"
            )))
        }
        Err(e) => {
            let _ = fs::remove_file(&tmp);
            return Err(e);
        }
    }
    Ok(vec![svg_path, png_path])
}
