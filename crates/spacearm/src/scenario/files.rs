//! The tables a scenario names by file (`[[load]] file`, `[base.motion] file`): the caller reads
//! each file (the core touches no file system), [`crate::tables::parse_csv`] reads its text into
//! the table written out (`[load.table]`, `[base.motion.table]`), and errors about a table point
//! at the `file` key the user wrote.

use std::path::{Path, PathBuf};

use crate::base::MotionTable;
use crate::tables::{TableError, parse_csv};

use super::locate::ScenarioError;
use super::spec::{LoadTableSpec, MotionTableSpec, Scenario};

/// A table file as the caller read it.
#[derive(Debug, Clone, PartialEq)]
pub struct TableFile {
    /// The file as errors should name it (the path the caller opened).
    pub path: String,
    /// Its text.
    pub text: String,
}

/// Where the table file `name` of the scenario file `scenario` is: relative to the scenario's
/// folder (an absolute `name` as it is). Path arithmetic only; nothing is read.
pub fn table_path(scenario: &str, name: &str) -> PathBuf {
    let folder = Path::new(scenario).parent().unwrap_or(Path::new(""));
    folder.join(name)
}

/// The columns of the two kinds of table file.
pub const LOAD_COLUMNS: [&str; 4] = ["t", "fx", "fy", "mz"];
pub const MOTION_COLUMNS: [&str; 4] = ["t", "x", "y", "angle"];

/// Read every table file of `spec` with `read` into its written-out table (and forget the
/// name); returns the key paths of the tables read (`load[1]`, `base.motion`), whose errors
/// should name their `file` key. `source` and `file` locate a file that cannot be read.
pub(super) fn read_tables(
    spec: &mut Scenario,
    source: &str,
    file: &str,
    read: &mut dyn FnMut(&str) -> Result<TableFile, String>,
) -> Result<Vec<String>, ScenarioError> {
    let mut from_files = Vec::new();
    for (i, l) in spec.loads.iter_mut().enumerate() {
        let key = format!("load[{i}]");
        if let (Some(name), None) = (&l.file, &l.table) {
            let cols = table(source, file, &key, name, &LOAD_COLUMNS, 2, read)?;
            let [t, fx, fy, mz] = cols;
            l.table = Some(LoadTableSpec { t, fx, fy, mz });
            l.file = None;
            from_files.push(key);
        }
    }
    if let Some(m) = spec.base.as_mut().and_then(|b| b.motion.as_mut())
        && let (Some(name), None) = (&m.file, &m.table)
    {
        let key = "base.motion".to_string();
        let cols = table(
            source,
            file,
            &key,
            name,
            &MOTION_COLUMNS,
            MotionTable::MIN_ROWS,
            read,
        )?;
        let [t, x, y, angle] = cols;
        m.table = Some(MotionTableSpec { t, x, y, angle });
        m.file = None;
        from_files.push(key);
    }
    Ok(from_files)
}

/// Read the table file `name` of the table at `key` with the given columns.
fn table(
    source: &str,
    file: &str,
    key: &str,
    name: &str,
    columns: &[&str; 4],
    min_rows: usize,
    read: &mut dyn FnMut(&str) -> Result<TableFile, String>,
) -> Result<[Vec<f64>; 4], ScenarioError> {
    let file_key = format!("{key}.file");
    let located = |message: String| {
        super::locate::locate(
            source,
            file,
            crate::error::ModelError::invalid(file_key.clone(), message),
        )
    };
    let f = read(name).map_err(located)?;
    let cols = parse_csv(&f.text, &f.path, columns, min_rows).map_err(
        |TableError {
             file,
             line,
             column,
             message,
         }| ScenarioError {
            file,
            line,
            column,
            key: file_key.clone(),
            message,
        },
    )?;
    let mut it = cols.into_iter();
    Ok(std::array::from_fn(|_| it.next().unwrap_or_default()))
}

/// A validation error about a table read from a file names the `file` key the user wrote
/// (`load[0].table.t` → `load[0].file`).
pub(super) fn file_key(key: &str, from_files: &[String]) -> Option<String> {
    from_files
        .iter()
        .find(|k| key.starts_with(&format!("{k}.table")))
        .map(|k| format!("{k}.file"))
}
