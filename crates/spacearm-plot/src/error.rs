//! The error type of every figure function.
//!
//! Every figure can fail with the output errors [`PlotError::UnsupportedExtension`] (checked
//! first), [`PlotError::Render`] and [`PlotError::Io`] (no file is left behind).

use std::path::PathBuf;

/// What went wrong while checking the data of a figure or writing it.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The output path has no `.png` or `.svg` extension.
    #[error("cannot tell the figure format of {path}: expected a .png or .svg extension")]
    UnsupportedExtension {
        /// The path that was given.
        path: PathBuf,
    },

    /// Two slices that must have the same length do not.
    #[error("{what}: expected {expected} values, found {found}")]
    LengthMismatch {
        /// Which data, e.g. `series "x" y`.
        what: String,
        /// The length implied by the other slice.
        expected: usize,
        /// The length given.
        found: usize,
    },

    /// A figure was asked for with no series, panels or cells at all.
    #[error("nothing to draw: {what} is empty")]
    Empty {
        /// Which input is empty, e.g. `series`.
        what: String,
    },

    /// Every data point of the figure is non-finite (NaN or ±∞), or outside the axis range.
    #[error("nothing to draw in {what}: no finite data point")]
    NoFiniteData {
        /// Which input, e.g. `spectrum "Ender x"`.
        what: String,
    },

    /// An axis of cells (spectrogram times or frequencies) is not finite and strictly increasing.
    #[error("{what} must be finite and strictly increasing (first bad index {index})")]
    NotIncreasing {
        /// Which axis, e.g. `times_s`.
        what: String,
        /// The first index i where `v[i]` is non-finite or `v[i] ≤ v[i−1]`.
        index: usize,
    },

    /// A scalar argument is out of its range.
    #[error("{name} = {value} is invalid: expected {expected}")]
    InvalidArgument {
        /// The argument, e.g. `max_freq_hz`.
        name: &'static str,
        /// Its value, as given.
        value: String,
        /// What is accepted.
        expected: &'static str,
    },

    /// The bundled font could not be parsed (a build problem, not a user mistake).
    #[error("the bundled font could not be loaded")]
    Font,

    /// plotters failed while drawing or encoding the figure.
    #[error("could not render {path}: {message}")]
    Render {
        /// The output path.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },

    /// The figure file could not be written.
    #[error("could not write {path}: {source}")]
    Io {
        /// The output path.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
}
