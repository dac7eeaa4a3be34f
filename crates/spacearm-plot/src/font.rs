//! The bundled font, registered once with plotters' `ab_glyph` text renderer.
//!
//! DejaVu Sans (Bitstream Vera licence, see `fonts/DejaVuSans-LICENSE.txt`) is compiled into
//! the library, so figures render the same on a machine without fontconfig or any font
//! installed.

use std::sync::OnceLock;

use plotters::style::{FontStyle, register_font};

use crate::PlotError;

/// DejaVu Sans 2.37, the TrueType file as shipped by Debian's `fonts-dejavu-core`.
const DEJAVU_SANS: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// The family name every text style of this crate uses. It is also what an SVG file names
/// (`font-family="sans-serif"`), so a viewer without DejaVu Sans falls back to its own sans.
pub(crate) const FAMILY: &str = "sans-serif";

/// Registers [`DEJAVU_SANS`] as [`FAMILY`] the first time it is called.
pub(crate) fn ensure_registered() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok =
        *REGISTERED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok());
    if ok { Ok(()) } else { Err(PlotError::Font) }
}
