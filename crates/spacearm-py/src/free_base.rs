//! The free-floating base's quantities at a state: `Scenario.generalized_jacobian` and
//! `Scenario.momentum` (docs/python.md), over `spacearm::free_base` and `spacearm::momentum`.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use spacearm::Model;
use spacearm::momentum::{StateError, SystemState};

fn value_error(e: StateError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// J* (3×N float64: rows v_x, v_y of the ender in the world, and the last link's rate) at
/// `angles` and `base_angle`.
pub fn generalized_jacobian<'py>(
    py: Python<'py>,
    model: &Model,
    state: &SystemState,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let j = spacearm::momentum::generalized_jacobian_at(model, state).map_err(value_error)?;
    PyArray1::from_vec(py, j).reshape([3, model.n()])
}

/// `{"linear": (P_x, P_y), "angular": L_z}` at `state` (N·s, N·m·s about the world origin).
pub fn momentum<'py>(
    py: Python<'py>,
    model: &Model,
    state: &SystemState,
) -> PyResult<Bound<'py, PyDict>> {
    let p = spacearm::momentum::at_state(model, state).map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("linear", (p.linear[0], p.linear[1]))?;
    d.set_item("angular", p.angular)?;
    Ok(d)
}

/// The base's state from the dict `base` (`position`, `angle`, `velocity`, `rate`; missing
/// keys stay zero) into `state`.
pub fn read_base(base: Option<&Bound<'_, PyDict>>, state: &mut SystemState) -> PyResult<()> {
    let Some(base) = base else {
        return Ok(());
    };
    for (key, value) in base.iter() {
        let key: String = key.extract()?;
        match key.as_str() {
            "position" => state.base_position = pair(&value)?,
            "velocity" => state.base_velocity = pair(&value)?,
            "angle" => state.base_angle = value.extract()?,
            "rate" => state.base_rate = value.extract()?,
            other => {
                return Err(PyKeyError::new_err(format!(
                    "base: unknown key {other:?}; expected position, angle, velocity, rate"
                )));
            }
        }
    }
    Ok(())
}

/// An (x, y) pair.
fn pair(value: &Bound<'_, PyAny>) -> PyResult<[f64; 2]> {
    let (x, y): (f64, f64) = value.extract()?;
    Ok([x, y])
}
