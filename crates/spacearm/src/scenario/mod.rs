//! The scenario file: a TOML description of one simulation, documented key by key in
//! `docs/scenario.md`. Parsing never panics: every mistake becomes a [`ScenarioError`] naming the
//! file, line, column and key, and what was expected.
//!
//! | file | concern |
//! |---|---|
//! | `spec.rs` | [`Scenario`]: the serde types that mirror the file (every key optional where the file may omit it) |
//! | `locate.rs` | [`ScenarioError`] and [`parse`]: finding the line, column and key path of a mistake |
//! | `build.rs` | [`Model::new`]: each table read into the model with its defaults, in small functions; then [`Model::validate`] |
//! | `friction.rs`, `disturbance.rs` | the two tables whose `model`/`spectrum` name selects which keys are allowed |
//! | `resolve.rs` | [`Model::to_scenario`]: every default written back out, so a resolved file reproduces the same model |
//! | `builder.rs` | [`ModelBuilder`]: a model from Rust values through the same defaults and checks |
//!
//! The numbers are checked in one place, [`Model::validate`] (`validation.rs`), with the same
//! key paths as the file, so its errors are located like the reader's.
//!
//! [`Model::new`]: crate::Model::new
//! [`Model::validate`]: crate::Model::validate
//! [`Model::to_scenario`]: crate::Model::to_scenario

mod build;
mod builder;
mod disturbance;
mod friction;
mod locate;
mod resolve;
mod spec;

pub use builder::ModelBuilder;
pub use locate::{ScenarioError, parse};
pub use spec::{
    AnalysisSpec, BaseSpec, CaptureSpec, DisturbanceSpec, FrictionSpec, InitialSpec, JointSpec,
    LinkSpec, LoadSpec, RotationSpec, Scenario, SolverSpec,
};

use crate::model::Model;

/// Largest scenario file [`load`] reads (64 MiB, far above any real one).
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Read, parse and validate the scenario file at `path`; its stem is the name when it has none.
///
/// # Errors
/// A [`ScenarioError`] naming the file: it cannot be read or is larger than
/// [`MAX_FILE_BYTES`] (line 0), is not UTF-8 (the line and column of the first bad byte), or any
/// error of [`load_str`].
pub fn load(path: impl AsRef<std::path::Path>) -> Result<Model, ScenarioError> {
    let path = path.as_ref();
    let file = path.to_string_lossy().into_owned();
    let fail = |message: String| ScenarioError {
        file: file.clone(),
        line: 0,
        column: 0,
        key: String::new(),
        message,
    };
    let size = std::fs::metadata(path)
        .map_err(|e| fail(format!("cannot read: {e}")))?
        .len();
    if size > MAX_FILE_BYTES {
        return Err(fail(format!(
            "{size} bytes; at most {MAX_FILE_BYTES} (64 MiB) are read"
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    load_bytes(&bytes, &file)
}

/// [`load_str`] of bytes that must be UTF-8; invalid UTF-8 is reported at its line and column.
pub fn load_bytes(bytes: &[u8], file: &str) -> Result<Model, ScenarioError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        // the text before the bad byte is valid, so its lines and characters can be counted
        let before = std::str::from_utf8(&bytes[..at]).unwrap_or_default();
        let (line, column) = locate::line_col(before, at);
        ScenarioError {
            file: file.into(),
            line,
            column,
            key: String::new(),
            message: format!(
                "invalid UTF-8 (byte 0x{:02x} at offset {at}); scenario files must be UTF-8 text",
                bytes[at]
            ),
        }
    })?;
    load_str(text, file)
}

/// Parse and validate a scenario. `file` is used in error messages and, when the scenario has no
/// `name`, its stem becomes the name.
pub fn load_str(source: &str, file: &str) -> Result<Model, ScenarioError> {
    let spec = parse(source, file)?;
    let mut model = Model::new(&spec).map_err(|e| locate::locate(source, file, e))?;
    if spec.name.is_none() {
        model.name = std::path::Path::new(file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".into());
    }
    Ok(model)
}
