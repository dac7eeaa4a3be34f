//! Output: the format chosen by the file extension, one drawing routine for both backends.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{PlotError, font};

/// A figure that can draw itself on any plotters backend.
pub(crate) trait Figure {
    /// Width and height in pixels (SVG user units).
    fn size(&self) -> (u32, u32);

    /// Draws everything on `root`, which is already filled with the background colour.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        surface: Surface,
    ) -> Result<(), DrawFailure>;
}

/// What a figure is drawn on; lines wider than a pixel are drawn differently on each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Surface {
    /// A pixel buffer (PNG): plotters fills a wide polyline as one self-overlapping polygon,
    /// which leaves holes where a dense line turns back, so wide lines are drawn as several
    /// one-pixel lines side by side.
    Raster,
    /// SVG: strokes keep their width and the viewer joins them.
    Vector,
}

/// A plotters error, as text (plotters' error types are generic in the backend).
#[derive(Debug)]
pub(crate) struct DrawFailure(pub(crate) String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawFailure {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        Self(e.to_string())
    }
}

/// The output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Png,
    Svg,
}

impl Format {
    /// `.png` or `.svg`, in any letter case.
    fn of(path: &Path) -> Result<Self, PlotError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Self::Png),
            Some("svg") => Ok(Self::Svg),
            _ => Err(PlotError::UnsupportedExtension {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Checks the extension of `path` before any work is done.
pub(crate) fn check_path(path: &Path) -> Result<(), PlotError> {
    Format::of(path).map(|_| ())
}

/// Draws `figure` and writes it to `path` (and nowhere else) as PNG or SVG.
pub(crate) fn render(path: &Path, figure: &impl Figure) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    font::ensure_registered()?;
    let size = figure.size();
    let failed = |e: DrawFailure| PlotError::Render {
        path: path.to_path_buf(),
        message: e.0,
    };
    match format {
        Format::Png => {
            // draw into memory first, so a failed drawing leaves no half-drawn file behind
            let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
                draw_on(&root, figure, Surface::Raster).map_err(failed)?;
                root.present().map_err(|e| failed(e.into()))?;
            }
            // plotters encodes the buffer as PNG and writes the file in `present`
            let mut file = BitMapBackend::new(path, size);
            file.blit_bitmap((0, 0), size, &rgb)
                .map_err(|e| failed(DrawFailure(e.to_string())))?;
            file.present()
                .map_err(|e| failed(DrawFailure(e.to_string())))?;
        }
        Format::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                draw_on(&root, figure, Surface::Vector).map_err(failed)?;
                root.present().map_err(|e| failed(e.into()))?;
            }
            // plotters-svg 0.3.7 writes embedded bitmaps as `data:png;base64,…`, which
            // browsers reject; the media type is `image/png`.
            let svg = svg.replace("href=\"data:png;base64,", "href=\"data:image/png;base64,");
            std::fs::write(path, svg).map_err(|source| PlotError::Io {
                path: path.to_path_buf(),
                source,
            })?;
        }
    }
    Ok(())
}

fn draw_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &impl Figure,
    surface: Surface,
) -> Result<(), DrawFailure> {
    root.fill(&WHITE)?;
    figure.draw(root, surface)
}
