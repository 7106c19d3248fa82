//! Rendering a figure once, generically over the plotters backend, to SVG and PNG,
//! with atomic file replacement.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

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

/// A fresh temporary path in `dir` whose name ends in `.ext` (the PNG encoder picks
/// the format from the extension).
pub(crate) fn temp_path(dir: &Path, stem: &str, ext: &str) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    dir.join(format!(".{stem}.tmp-{}-{n}.{ext}", std::process::id()))
}

/// Moves `tmp` onto `dest`, removing `tmp` on failure.
pub(crate) fn commit(tmp: &Path, dest: &Path) -> Result<(), PlotError> {
    fs::rename(tmp, dest).map_err(|e| {
        let _ = fs::remove_file(tmp);
        PlotError::Io(e)
    })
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
    let tmp = temp_path(dir, stem, "svg");
    if let Err(e) = fs::write(&tmp, svg.as_bytes()) {
        let _ = fs::remove_file(&tmp);
        return Err(PlotError::Io(e));
    }
    commit(&tmp, &svg_path)?;

    let png_path = dir.join(format!("{stem}.png"));
    let tmp = temp_path(dir, stem, "png");
    let drawn = {
        let root = BitMapBackend::new(&tmp, SIZE).into_drawing_area();
        paint(fig, &root).map_err(draw_err)
        // The backend is dropped here; it would save an unpresented image on drop.
    };
    match drawn {
        Ok(()) if tmp.is_file() => commit(&tmp, &png_path)?,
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
