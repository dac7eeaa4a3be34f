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

/// Why a value could not be set.
#[derive(Debug, Clone, PartialEq)]
pub enum PathError {
    /// The path names no existing key or element (raised as `KeyError`).
    Missing(String),
    /// The key exists but the value has another type (raised as `ScenarioError`).
    Type(String),
}

/// Set the value at `path` in the resolved scenario `table`; returns the value as applied.
pub fn set_path(
    table: &mut toml::Table,
    path: &str,
    value: toml::Value,
) -> Result<toml::Value, PathError> {
    let parts: Vec<&str> = path.split('.').collect();
    let mut table = table;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        // `name` or `name[index]`
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => {
                let idx = rest
                    .strip_suffix(']')
                    .and_then(|x| x.parse::<usize>().ok())
                    .ok_or_else(|| PathError::Missing(format!("bad index in `{part}`")))?;
                (n, Some(idx))
            }
            None => (*part, None),
        };
        if !table.contains_key(name) {
            let here = parts[..i].join(".");
            let known: Vec<&str> = table.keys().map(String::as_str).collect();
            return Err(PathError::Missing(format!(
                "the resolved scenario has no key `{name}` {}(keys here: {})",
                if here.is_empty() {
                    String::new()
                } else {
                    format!("in `{here}` ")
                },
                known.join(", ")
            )));
        }
        let entry = table.get_mut(name).expect("checked above");
        let entry = match index {
            Some(idx) => {
                let arr = entry
                    .as_array_mut()
                    .ok_or_else(|| PathError::Missing(format!("`{name}` is not an array")))?;
                let len = arr.len();
                arr.get_mut(idx).ok_or_else(|| {
                    PathError::Missing(format!("`{name}` has {len} elements, no index {idx}"))
                })?
            }
            None => entry,
        };
        if last {
            let v = coerce(entry, value)?;
            *entry = v.clone();
            return Ok(v);
        }
        table = entry.as_table_mut().ok_or_else(|| {
            PathError::Missing(format!(
                "`{part}` is not a table, so `{path}` does not exist"
            ))
        })?;
    }
    Err(PathError::Missing("empty key path".into()))
}

/// `value` converted to the type of `old`, where that loses nothing.
fn coerce(old: &toml::Value, value: toml::Value) -> Result<toml::Value, PathError> {
    use toml::Value::{Array, Float, Integer};
    match (old, value) {
        (Float(_), Integer(x)) => Ok(Float(x as f64)),
        // 9e15 < 2⁵³: every such float is an exact integer
        (Integer(_), Float(x)) if x.fract() == 0.0 && x.abs() < 9e15 => Ok(Integer(x as i64)),
        (Array(olds), Array(new)) => {
            // the element type of the old array (a resolved array is never mixed)
            match olds.first() {
                Some(first) => new
                    .into_iter()
                    .map(|x| coerce(first, x))
                    .collect::<Result<Vec<_>, _>>()
                    .map(Array),
                None => Ok(Array(new)),
            }
        }
        (old, v) if old.same_type(&v) => Ok(v),
        (old, v) => Err(PathError::Type(format!(
            "expected {} {}, got {v}",
            article(old.type_str()),
            old.type_str()
        ))),
    }
}

fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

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
