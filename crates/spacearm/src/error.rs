//! Typed errors of the core library.

use thiserror::Error;

/// A parameter of a scenario is invalid. `key` is the key path in the scenario file
/// (`link[1].mass`, `solver.rtol`, …), indices from 0.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    #[error("`{key}` must be positive, got {value}")]
    NonPositive { key: String, value: f64 },
    #[error("`{key}` must not be negative, got {value}")]
    Negative { key: String, value: f64 },
    #[error("`{key}` must be a finite number, got {value}")]
    NonFinite { key: String, value: f64 },
    #[error("`{key}` must have {expected} elements (one per link), got {got}")]
    WrongLength {
        key: String,
        expected: usize,
        got: usize,
    },
    #[error("`{key}` = {value} s is outside the simulated interval [0, {duration}] s")]
    OutsideInterval {
        key: String,
        value: f64,
        duration: f64,
    },
    #[error("{key}: {message}")]
    Invalid { key: String, message: String },
}

impl ModelError {
    /// What is wrong, without the key (for messages that name the key already).
    pub fn detail(&self) -> String {
        match self {
            ModelError::NonPositive { value, .. } => format!("must be positive, got {value}"),
            ModelError::Negative { value, .. } => format!("must not be negative, got {value}"),
            ModelError::NonFinite { value, .. } => format!("must be a finite number, got {value}"),
            ModelError::WrongLength { expected, got, .. } => {
                format!("must have {expected} elements (one per link), got {got}")
            }
            ModelError::OutsideInterval {
                value, duration, ..
            } => format!("{value} s is outside the simulated interval [0, {duration}] s"),
            ModelError::Invalid { message, .. } => message.clone(),
        }
    }

    /// The same error about `prefix.key` (a key of a sub-table, reported from the whole file).
    pub fn prefixed(mut self, prefix: &str) -> ModelError {
        let key = match &mut self {
            ModelError::NonPositive { key, .. }
            | ModelError::Negative { key, .. }
            | ModelError::NonFinite { key, .. }
            | ModelError::WrongLength { key, .. }
            | ModelError::OutsideInterval { key, .. }
            | ModelError::Invalid { key, .. } => key,
        };
        *key = format!("{prefix}.{key}");
        self
    }

    /// The key path the error is about.
    pub fn key(&self) -> &str {
        match self {
            ModelError::NonPositive { key, .. }
            | ModelError::Negative { key, .. }
            | ModelError::NonFinite { key, .. }
            | ModelError::WrongLength { key, .. }
            | ModelError::OutsideInterval { key, .. }
            | ModelError::Invalid { key, .. } => key,
        }
    }
}

/// A simulation failed. `time` is the simulated time (s) where it failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    #[error("the state became non-finite at t = {time} s ({field})")]
    NonFinite { time: f64, field: &'static str },
    #[error(
        "the step size became too small at t = {time} s (the problem may be stiff or the tolerances too tight)"
    )]
    StepTooSmall { time: f64 },
    #[error(
        "more than {max_steps} steps in one segment, at t = {time} s (raise solver.max_steps or loosen the tolerances)"
    )]
    TooManySteps { time: f64, max_steps: usize },
    #[error("the integrator failed at t = {time} s: {message}")]
    Integrator { time: f64, message: String },
    #[error("the simulation was cancelled at t = {time} s")]
    Cancelled { time: f64 },
}
