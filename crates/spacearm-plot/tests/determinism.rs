//! The same input gives byte-identical files.

mod common;

use common::FIGURES;

#[test]
fn two_renders_of_every_figure_are_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    for (stem, _, _, draw) in FIGURES {
        for ext in ["png", "svg"] {
            let (a, b) = (
                dir.path().join(format!("{stem}_a.{ext}")),
                dir.path().join(format!("{stem}_b.{ext}")),
            );
            draw(&a).unwrap();
            draw(&b).unwrap();
            let (a, b) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
            assert!(a == b, "{stem}.{ext}: two renders differ");
        }
    }
}
