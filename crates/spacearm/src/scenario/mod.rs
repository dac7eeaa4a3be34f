//! The scenario file: a TOML description of one simulation, documented key by key in
//! `docs/scenario.md`. Parsing never panics: every mistake becomes a [`ScenarioError`] naming the
//! file, line, column and key, and what was expected.
//!
//! | file | concern |
//! |---|---|
//! | `spec.rs` | [`Scenario`]: the serde types that mirror the file (every key optional where the file may omit it) |
//! | `locate.rs` | [`ScenarioError`] and [`parse`]: finding the line, column and key path of a mistake |
//! | `build.rs` | [`Model::new`]: each table read into the model with its defaults, in small functions; then [`Model::validate`] |
//! | `friction.rs`, `drive.rs`, `disturbance.rs` | the tables whose `model`/`spectrum` name selects which keys are allowed |
//! | `files.rs` | the table files a scenario names: read by the caller, written out as tables |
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
mod drive;
mod files;
mod friction;
mod locate;
mod resolve;
mod spec;

pub use builder::ModelBuilder;
pub use files::{LOAD_COLUMNS, MOTION_COLUMNS, TableFile, table_path};
pub use locate::{ScenarioError, parse};
pub use spec::{
    AnalysisSpec, BaseSpec, CaptureSpec, DisturbanceSpec, DriveSpec, FrictionSpec, InitialSpec,
    JointSpec, LinkSpec, LoadSpec, LoadTableSpec, MotionSpec, MotionTableSpec, ProfileSpec,
    RotationSpec, Scenario, SolverSpec,
};

use crate::model::Model;

/// Largest scenario file [`load`] reads (64 MiB, far above any real one).
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Read, parse and validate the scenario file at `path`; its stem is the name when it has none.
/// The table files it names (`[[load]] file`, `[base.motion] file`) are read beside it
/// ([`table_path`]).
///
/// # Errors
/// A [`ScenarioError`] naming the file: it cannot be read or is larger than
/// [`MAX_FILE_BYTES`] (line 0), is not UTF-8 (the line and column of the first bad byte), or any
/// error of [`load_str_with`].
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
    let text = utf8(&bytes, &file)?;
    load_str_with(text, &file, &mut |name| {
        let table = table_path(&file, name);
        let size = std::fs::metadata(&table)
            .map_err(|e| format!("cannot read table file `{}`: {e}", table.display()))?
            .len();
        if size > MAX_FILE_BYTES {
            return Err(format!(
                "table file `{}`: {size} bytes; at most {MAX_FILE_BYTES} (64 MiB) are read",
                table.display()
            ));
        }
        let text = std::fs::read_to_string(&table)
            .map_err(|e| format!("cannot read table file `{}`: {e}", table.display()))?;
        Ok(TableFile {
            path: table.to_string_lossy().into_owned(),
            text,
        })
    })
}

/// [`load_str`] of bytes that must be UTF-8; invalid UTF-8 is reported at its line and column.
pub fn load_bytes(bytes: &[u8], file: &str) -> Result<Model, ScenarioError> {
    load_str(utf8(bytes, file)?, file)
}

/// `bytes` as text, or the line and column of the first byte that is not UTF-8.
fn utf8<'a>(bytes: &'a [u8], file: &str) -> Result<&'a str, ScenarioError> {
    std::str::from_utf8(bytes).map_err(|e| {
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
    })
}

/// Parse and validate a scenario. `file` is used in error messages and, when the scenario has no
/// `name`, its stem becomes the name. A table given by `file` (`[[load]]`, `[base.motion]`) is
/// refused: this reads no file (see [`load_str_with`]).
pub fn load_str(source: &str, file: &str) -> Result<Model, ScenarioError> {
    load_str_with(source, file, &mut |name| {
        Err(format!(
            "the table file \"{name}\" cannot be read here: load the scenario from its file (spacearm run FILE, spacearm.load(path)) so that its tables are found beside it"
        ))
    })
}

/// [`load_str`] for a scenario whose tables may name files: `read(name)` returns the file the
/// scenario calls `name` (the CLI and Python read [`table_path`]`(file, name)`), or why it cannot
/// be read. A table file's mistakes are located in it (`force.csv:5:9: load[0].file: column
/// "fy": not a number: "abc"`); the resolved scenario ([`Model::to_scenario`]) has every table
/// written out, so it reads no file.
pub fn load_str_with(
    source: &str,
    file: &str,
    read: &mut dyn FnMut(&str) -> Result<TableFile, String>,
) -> Result<Model, ScenarioError> {
    let mut spec = parse(source, file)?;
    let from_files = files::read_tables(&mut spec, source, file, read)?;
    let mut model = Model::new(&spec).map_err(|mut e| {
        if let Some(k) = files::file_key(&e.key, &from_files) {
            e.key = k;
        }
        locate::locate(source, file, e)
    })?;
    if spec.name.is_none() {
        model.name = std::path::Path::new(file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".into());
    }
    Ok(model)
}
