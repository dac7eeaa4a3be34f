//! One-line checks of a value with its key path, each giving a [`ModelError`] that names the key:
//! the building blocks of [`crate::Model::validate`], the scenario reader and
//! [`crate::Disturbance::new`]. They depend on nothing but the error type, so every module may use
//! them without importing upward.

use crate::error::{ModelError, ModelErrorKind};

/// `x` if it is finite.
pub(crate) fn finite(key: &str, x: f64) -> Result<f64, ModelError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(ModelError::new(key, ModelErrorKind::NonFinite { value: x }))
    }
}

/// `x` if it is finite and > 0.
pub(crate) fn positive(key: &str, x: f64) -> Result<f64, ModelError> {
    finite(key, x)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(ModelError::new(
            key,
            ModelErrorKind::NonPositive { value: x },
        ))
    }
}

/// `x` if it is finite and ≥ 0.
pub(crate) fn non_negative(key: &str, x: f64) -> Result<f64, ModelError> {
    finite(key, x)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(ModelError::new(key, ModelErrorKind::Negative { value: x }))
    }
}

/// `t` if it is finite and in the simulated interval [0, `duration`] (s).
pub(crate) fn in_interval(key: &str, t: f64, duration: f64) -> Result<f64, ModelError> {
    finite(key, t)?;
    if (0.0..=duration).contains(&t) {
        Ok(t)
    } else {
        Err(ModelError::new(
            key,
            ModelErrorKind::OutsideInterval { value: t, duration },
        ))
    }
}

/// `v` if it has one finite element per link (`len`); element keys are `key[i]`.
pub(crate) fn per_link(key: &str, v: &[f64], len: usize) -> Result<(), ModelError> {
    if v.len() != len {
        return Err(ModelError::new(
            key,
            ModelErrorKind::WrongLength {
                expected: len,
                got: v.len(),
            },
        ));
    }
    for (i, &x) in v.iter().enumerate() {
        finite(&format!("{key}[{i}]"), x)?;
    }
    Ok(())
}

/// Both components of `v` if they are finite; component keys are `key[0]`, `key[1]`.
pub(crate) fn finite_pair(key: &str, v: [f64; 2]) -> Result<[f64; 2], ModelError> {
    finite(&format!("{key}[0]"), v[0])?;
    finite(&format!("{key}[1]"), v[1])?;
    Ok(v)
}

/// `n` if it is at least 1 (a count such as `solver.max_steps`).
pub(crate) fn positive_count(key: &str, n: u64) -> Result<u64, ModelError> {
    if n == 0 {
        Err(ModelError::new(
            key,
            ModelErrorKind::NonPositive { value: 0.0 },
        ))
    } else {
        Ok(n)
    }
}

/// `"a", "b", "c"`: the names of an "expected one of" message.
pub(crate) fn quoted<const N: usize>(names: [&str; N]) -> String {
    names.map(|n| format!("\"{n}\"")).join(", ")
}

/// `t` if its values are finite and strictly increasing; element keys are `key[i]`.
pub(crate) fn increasing(key: &str, t: &[f64]) -> Result<(), ModelError> {
    for (i, &x) in t.iter().enumerate() {
        finite(&format!("{key}[{i}]"), x)?;
        if i > 0 && x <= t[i - 1] {
            return Err(ModelError::invalid(
                format!("{key}[{i}]"),
                format!("times must increase strictly, got {x} after {}", t[i - 1]),
            ));
        }
    }
    Ok(())
}
