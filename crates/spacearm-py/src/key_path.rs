//! Setting one value of a resolved scenario by its key path (`Scenario.with_value`).
//!
//! Key paths are those of `docs/ensembles-and-sweeps.md` (sweeps): dotted names into the
//! resolved scenario (the one `Scenario.to_toml()` prints, every default written out), arrays of
//! tables and arrays of numbers indexed from 0: `link[1].mass`, `joint[0].friction.viscous`,
//! `base.disturbance[0].seed`, `initial.rates[1]`, `solver.rtol`. The key must exist and the
//! value must have its type, except that an integer is accepted for a float and a float with no
//! fractional part for an integer.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyString, PyTuple};

pub use spacearm::key_path::{KeyPathError as PathError, set_key_path as set_path};

/// A Python scalar (bool, int, float, str) or a list or tuple of them as a TOML value.
pub fn to_toml(value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    // bool before int: Python's bool is a subclass of int
    if value.is_instance_of::<PyBool>() {
        Ok(toml::Value::Boolean(value.extract()?))
    } else if value.is_instance_of::<PyInt>() {
        Ok(toml::Value::Integer(value.extract()?))
    } else if value.is_instance_of::<PyFloat>() {
        Ok(toml::Value::Float(value.extract()?))
    } else if value.is_instance_of::<PyString>() {
        Ok(toml::Value::String(value.extract()?))
    } else if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value
            .try_iter()?
            .map(|x| to_toml(&x?))
            .collect::<PyResult<Vec<_>>>()?;
        Ok(toml::Value::Array(items))
    } else if let Ok(x) = value.extract::<f64>() {
        // NumPy scalars and other numbers with __float__
        Ok(toml::Value::Float(x))
    } else {
        Err(PyTypeError::new_err(format!(
            "a scenario value must be a bool, int, float, str or a list of them, got {}",
            value.get_type().name()?
        )))
    }
}
