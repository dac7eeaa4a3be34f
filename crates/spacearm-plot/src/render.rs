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
            // draw into memory first, so a failed drawing leaves no half-drawn file behind; the
            // buffer starts white, which is what `draw_on`'s fill would paint
            let mut rgb = vec![255u8; size.0 as usize * size.1 as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
                figure.draw(&root, Surface::Raster).map_err(failed)?;
                root.present().map_err(|e| failed(e.into()))?;
            }
            let png = encode_png(&rgb, size).map_err(|e| failed(DrawFailure(e.to_string())))?;
            write(path, &png)?;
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
            write(path, svg.as_bytes())?;
        }
    }
    Ok(())
}

/// Writes `bytes` to `path`.
fn write(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    std::fs::write(path, bytes).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The PNG file of an RGB buffer: 8-bit RGB, fdeflate's fast compression, each row's filter
/// chosen adaptively (png's heuristic) — the settings plotters' `present` used through
/// `image` 0.24, so the files are the same bytes as when plotters wrote them, without its
/// second buffer and copy.
fn encode_png(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::with_capacity(rgb.len() / 8);
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::FilterType::Sub);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(bytes)
}

fn draw_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &impl Figure,
    surface: Surface,
) -> Result<(), DrawFailure> {
    root.fill(&WHITE)?;
    figure.draw(root, surface)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A few lines, a filled rectangle and text: rows that repeat, rows that change.
    struct Sample;

    impl Figure for Sample {
        fn size(&self) -> (u32, u32) {
            (320, 200)
        }

        fn draw<DB: DrawingBackend>(
            &self,
            root: &DrawingArea<DB, Shift>,
            _surface: Surface,
        ) -> Result<(), DrawFailure> {
            root.draw(&Rectangle::new([(20, 20), (120, 90)], BLUE.filled()))?;
            let wave: Vec<(i32, i32)> = (0..300)
                .map(|x| (10 + x, 140 + (40.0 * (f64::from(x) / 17.0).sin()) as i32))
                .collect();
            root.draw(&PathElement::new(wave, RED.stroke_width(1)))?;
            let font = ("sans-serif", 16).into_font();
            root.draw(&Text::new("spacearm", (180, 30), font))?;
            Ok(())
        }
    }

    // `render` encodes the PNG itself (skipping plotters' second buffer); the file must be the
    // one plotters' own `present` writes through `image`, byte for byte
    #[test]
    fn png_files_are_the_bytes_plotters_writes() {
        font::ensure_registered().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let ours = dir.path().join("ours.png");
        render(&ours, &Sample).unwrap();
        let theirs = dir.path().join("theirs.png");
        {
            let root = BitMapBackend::new(&theirs, Sample.size()).into_drawing_area();
            draw_on(&root, &Sample, Surface::Raster).unwrap();
            root.present().unwrap();
        }
        let (a, b) = (std::fs::read(ours).unwrap(), std::fs::read(theirs).unwrap());
        assert!(a.len() > 100);
        assert!(a == b, "{} bytes against plotters' {}", a.len(), b.len());
    }
}
