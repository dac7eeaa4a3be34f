//! # spacearm-py
//!
//! The Python module `spacearm` (built by maturin, `pip install crates/spacearm-py`): scenario
//! files in, NumPy arrays out, over the public API of the core crate `spacearm` only.
//!
//! ```text
//! load(path) / loads(text) / paper_scenarios()  ->  Scenario (a validated spacearm::Model)
//! Scenario.with_value(key_path, value)          ->  Scenario (resolved TOML, set, re-validated)
//! Scenario.simulate(output)                     ->  Result   (GIL released during the run)
//! Scenario.modes() / modes_captured()           ->  list of dicts
//! ```
//!
//! The Python API is documented in `docs/python.md` and typed in `spacearm.pyi`; the tests are
//! in Python (`tests/test_spacearm.py`, run by `run-tests.sh`).
//!
//! ## Conventions
//! - Units, column names and key paths are those of the scenario format (docs/scenario.md):
//!   SI, angles in rad, key paths indexed from 0.
//! - Errors: a bad scenario raises `ScenarioError` (a `ValueError`) with the core's
//!   `file:line:col: key: message`; a failed run raises `SimulationError` (a `RuntimeError`); a
//!   missing key path or column raises `KeyError` (the table is in `errors.rs`).

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

mod errors;
mod key_path;
mod result;
mod scenario;

use errors::{ScenarioError, SimulationError, scenario_error, value_error};
use result::SimResult;
use scenario::PyScenario;

/// Where `paper_scenarios()` looks by default: `scenarios/paper/` of the source tree this
/// module was built from.
const PAPER_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper");

/// Parse and validate a scenario file (TOML, docs/scenario.md).
///
/// Raises `ScenarioError` naming the file, line, column and key of the first mistake, and
/// `FileNotFoundError`/`OSError` when the file cannot be read.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyScenario> {
    let model = load_file(py, &path)?;
    Ok(PyScenario { model })
}

/// Parse and validate a scenario from TOML text. `name` stands for the file in error
/// messages, and its stem becomes the scenario's name when the text has no `name` key.
#[pyfunction]
#[pyo3(signature = (toml_text, name = "scenario"))]
fn loads(py: Python<'_>, toml_text: &str, name: &str) -> PyResult<PyScenario> {
    let model =
        spacearm::scenario::load_str(toml_text, name).map_err(|e| scenario_error(py, &e))?;
    Ok(PyScenario { model })
}

/// The paper's 15 cases (Table 2: Excitations 1–5 × Impacts 1–3) as {name: Scenario}, in file
/// order (E1-I1, E1-I2, ...), from every `*.toml` in `directory` (default: `scenarios/paper/`
/// of the source tree this module was built from, `spacearm.PAPER_SCENARIOS_DIR`).
#[pyfunction]
#[pyo3(signature = (directory = None))]
fn paper_scenarios(py: Python<'_>, directory: Option<PathBuf>) -> PyResult<Py<PyDict>> {
    let dir = directory.unwrap_or_else(|| {
        std::fs::canonicalize(PAPER_DIR).unwrap_or_else(|_| PathBuf::from(PAPER_DIR))
    });
    let entries = std::fs::read_dir(&dir).map_err(|e| {
        os_error(
            &e,
            format!(
                "{}: {e} (the paper's scenarios are in scenarios/paper/ of the spacearm \
                 source tree; pass directory=)",
                dir.display()
            ),
        )
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let out = PyDict::new(py);
    for f in files {
        let model = load_file(py, &f)?;
        out.set_item(model.name.clone(), PyScenario { model })?;
    }
    Ok(out.unbind())
}

/// Read and validate one scenario file; the path as given names it in error messages.
fn load_file(py: Python<'_>, path: &Path) -> PyResult<spacearm::Model> {
    let file = path.to_string_lossy();
    let bytes =
        std::fs::read(path).map_err(|e| os_error(&e, format!("{}: {e}", path.display())))?;
    let text = String::from_utf8(bytes)
        .map_err(|e| value_error(py, &file, "", format!("not UTF-8 text: {e}")))?;
    spacearm::scenario::load_str(&text, &file).map_err(|e| scenario_error(py, &e))
}

/// The `OSError` subclass Python would raise for `e`.
fn os_error(e: &std::io::Error, message: String) -> PyErr {
    match e.kind() {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

/// spacearm: dynamics of a planar N-link space manipulator with flexible, frictional joints on
/// a moving spacecraft base. Load a scenario (`load`, `loads`, `paper_scenarios`), change it
/// (`Scenario.with_value`), simulate it (`Scenario.simulate` -> `Result` of NumPy arrays) or
/// get its modes (`Scenario.modes`). See docs/python.md.
#[pymodule(name = "spacearm")]
fn spacearm_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", spacearm::VERSION)?;
    // without the `..` when the directory exists
    let paper_dir = std::fs::canonicalize(PAPER_DIR).unwrap_or_else(|_| PAPER_DIR.into());
    m.add("PAPER_SCENARIOS_DIR", paper_dir.to_string_lossy())?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(loads, m)?)?;
    m.add_function(wrap_pyfunction!(paper_scenarios, m)?)?;
    m.add_class::<PyScenario>()?;
    m.add_class::<SimResult>()?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    Ok(())
}
