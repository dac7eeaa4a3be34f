//! # spacearm-py
//!
//! The native part `spacearm._native` of the Python package `spacearm` (built by maturin,
//! `pip install ./crates/spacearm-py`); `python/spacearm/__init__.py` re-exports it and adds the
//! thin layer that only arranges results (pandas DataFrames, Dask submission). Every number
//! comes from the core crate `spacearm` and from `spacearm-study`, the same code as the CLI's,
//! so Python and `spacearm run/ensemble/sweep` agree bit for bit.
//!
//! ```text
//! load(path) / loads(text) / Scenario.from_dict(d)  ->  Scenario (a validated spacearm::Model)
//! Scenario.with_value / with_table                  ->  Scenario (resolved TOML, edited, re-validated)
//! Scenario.simulate(output)                         ->  Result   (GIL released during the run)
//! Result.metrics() / summary()                      ->  dicts of summary.json (spacearm_study::summary)
//! Scenario.modes() / linearize() / frf()            ->  dicts and arrays (spacearm::linearize, modes)
//! Scenario.fit(data, parameters, targets)           ->  the dict of fit.json (spacearm_study::fit)
//! EnsemblePlan / SweepPlan                          ->  runs in Rust threads or on Dask workers (spacearm_study)
//! ```
//!
//! The Python API is documented in `docs/python.md` and typed in `spacearm.pyi`; the tests are
//! in Python (`tests/`, run by `run-tests.sh`).
//!
//! ## Conventions
//! - Units, column names and key paths are those of the scenario format (docs/scenario.md):
//!   SI, angles in rad, key paths indexed from 0.
//! - Errors: a bad scenario raises `ScenarioError` (a `ValueError`) with the core's
//!   `file:line:col: key: message`; a failed run raises `SimulationError` (a `RuntimeError`); a
//!   missing key path or column raises `KeyError` (the table is in `errors.rs`).
//! - Pickling: every class reduces to a function of the Python package (`spacearm._restore_*`)
//!   and plain data (TOML text, NumPy arrays, floats), so a pickle is exact and needs no Rust
//!   state.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

mod convert;
mod ensemble;
mod errors;
mod fit;
mod free_base;
mod key_path;
mod pool;
mod result;
mod scenario;
mod sweep;

use errors::{ScenarioError, SimulationError, scenario_error, value_error};
use result::SimResult;
use scenario::PyScenario;

/// Parse and validate a scenario file (TOML, docs/scenario.md).
///
/// Raises `ScenarioError` naming the file, line, column and key of the first mistake, and
/// `FileNotFoundError`/`OSError` when the file cannot be read.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyScenario> {
    let model = load_file(py, &path)?;
    Ok(PyScenario::new(model))
}

/// Parse and validate a scenario from TOML text. `name` stands for the file in error
/// messages, and its stem becomes the scenario's name when the text has no `name` key.
#[pyfunction]
#[pyo3(signature = (toml_text, name = "scenario"))]
fn loads(py: Python<'_>, toml_text: &str, name: &str) -> PyResult<PyScenario> {
    let model =
        spacearm::scenario::load_str(toml_text, name).map_err(|e| scenario_error(py, &e))?;
    Ok(PyScenario::new(model))
}

/// {name: Scenario} from every `*.toml` in `directory`, sorted by file name.
#[pyfunction]
fn scenarios_in(py: Python<'_>, directory: PathBuf) -> PyResult<Py<PyDict>> {
    let entries = std::fs::read_dir(&directory).map_err(|e| {
        os_error(
            &e,
            format!("{}: {e} (pass directory=)", directory.display()),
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
        out.set_item(model.name.clone(), PyScenario::new(model))?;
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
    // table files ([[load]] file, [base.motion] file) are found relative to the scenario
    spacearm::scenario::load_str_with(&text, &file, &mut |name| {
        let table = spacearm::scenario::table_path(&file, name);
        let text = std::fs::read_to_string(&table)
            .map_err(|e| format!("cannot read table file `{}`: {e}", table.display()))?;
        Ok(spacearm::scenario::TableFile {
            path: table.to_string_lossy().into_owned(),
            text,
        })
    })
    .map_err(|e| scenario_error(py, &e))
}

/// The `OSError` subclass Python would raise for `e`.
fn os_error(e: &std::io::Error, message: String) -> PyErr {
    match e.kind() {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

/// The native part of the `spacearm` package (see `spacearm/__init__.py` and docs/python.md).
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", spacearm::VERSION)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(loads, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios_in, m)?)?;
    m.add_class::<PyScenario>()?;
    m.add_class::<SimResult>()?;
    m.add_class::<ensemble::EnsemblePlan>()?;
    m.add_class::<ensemble::EnsembleChunk>()?;
    m.add_class::<sweep::SweepPlan>()?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    Ok(())
}
