//! Every figure function writes a valid PNG of the documented size and an SVG with its title.

mod common;

use common::{FIGURES, png_size, svg_text};

#[test]
fn every_figure_writes_a_png_of_its_documented_size() {
    let dir = tempfile::tempdir().unwrap();
    for (stem, _, size, draw) in FIGURES {
        let path = dir.path().join(format!("{stem}.png"));
        draw(&path).unwrap_or_else(|e| panic!("{stem}: {e}"));
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(png_size(&bytes), size, "{stem}");
        assert!(
            bytes.len() > 10_000,
            "{stem}: {} bytes is too small for a drawn figure",
            bytes.len()
        );
    }
}

#[test]
fn every_figure_writes_an_svg_with_its_title() {
    let dir = tempfile::tempdir().unwrap();
    for (stem, title, (w, h), draw) in FIGURES {
        let path = dir.path().join(format!("{stem}.svg"));
        draw(&path).unwrap_or_else(|e| panic!("{stem}: {e}"));
        let text = svg_text(&path, title);
        assert!(
            text.contains(&format!("width=\"{w}\"")) && text.contains(&format!("height=\"{h}\"")),
            "{stem}"
        );
    }
}

#[test]
fn the_extension_is_read_in_any_letter_case() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("upper.PNG");
    common::draw_time_series(&path).unwrap();
    assert_eq!(png_size(&std::fs::read(&path).unwrap()), (1000, 600));
}

#[test]
fn a_spectrogram_svg_embeds_its_heat_map_as_one_png_image() {
    // regression: without plotters-svg's bitmap encoder each pixel became a <rect> (35 MB),
    // and plotters writes the data URI with an invalid media type
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.svg");
    common::draw_spectrogram(&path).unwrap();
    let text = svg_text(&path, common::SG_TITLE);
    assert_eq!(
        text.matches("href=\"data:image/png;base64,").count(),
        2,
        "heat map and colour bar"
    );
    assert!(!text.contains("data:png;"));
    assert!(text.len() < 500_000, "{} bytes", text.len());
}

#[test]
fn the_gallery_example_runs() {
    let dir = tempfile::tempdir().unwrap();
    gallery::write_gallery(dir.path()).unwrap();
    for stem in [
        "time_series",
        "spectrogram",
        "spectrum",
        "spectrum_log",
        "grid",
        "band",
    ] {
        for ext in ["png", "svg"] {
            assert!(
                dir.path().join(format!("{stem}.{ext}")).is_file(),
                "{stem}.{ext}"
            );
        }
    }
}

#[allow(dead_code)] // its main is for `cargo run --example gallery`
#[path = "../examples/gallery.rs"]
mod gallery;
