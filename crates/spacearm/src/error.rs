//! Typed errors of the core library.

use thiserror::Error;

/// A parameter of a model or scenario is invalid: which key, and what is wrong with it.
///
/// `key` is the key path in the scenario file (`link[1].mass`, `solver.rtol`, …), indices from
/// 0; the message is `kind`'s, written once (its `Display`), so that a located error can print
/// `file:line:column: key: kind`.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{key}: {kind}")]
pub struct ModelError {
    /// The key path the error is about.
    pub key: String,
    /// What is wrong with it, and what is expected.
    pub kind: ModelErrorKind,
}

/// What is wrong with a parameter (the message, without the key).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelErrorKind {
    #[error("must be positive, got {value}")]
    NonPositive { value: f64 },
    #[error("must not be negative, got {value}")]
    Negative { value: f64 },
    #[error("must be a finite number, got {value}")]
    NonFinite { value: f64 },
    #[error("must have {expected} elements (one per link), got {got}")]
    WrongLength { expected: usize, got: usize },
    #[error("{value} s is outside the simulated interval [0, {duration}] s")]
    OutsideInterval { value: f64, duration: f64 },
    /// Anything else, with its message.
    #[error("{0}")]
    Invalid(String),
}

impl ModelError {
    /// An error about `key`.
    pub fn new(key: impl Into<String>, kind: ModelErrorKind) -> ModelError {
        ModelError {
            key: key.into(),
            kind,
        }
    }

    /// An [`ModelErrorKind::Invalid`] error about `key` with `message`.
    pub fn invalid(key: impl Into<String>, message: impl Into<String>) -> ModelError {
        ModelError::new(key, ModelErrorKind::Invalid(message.into()))
    }

    /// The same error about `prefix.key` (a key of a sub-table, reported from the whole file).
    pub fn prefixed(mut self, prefix: &str) -> ModelError {
        self.key = format!("{prefix}.{}", self.key);
        self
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
    /// `advice` says what to change for the method that failed.
    #[error("more than {max_steps} steps in one segment, at t = {time} s ({advice})")]
    TooManySteps {
        time: f64,
        max_steps: usize,
        advice: &'static str,
    },
    #[error("the integrator failed at t = {time} s: {message}")]
    Integrator { time: f64, message: String },
    #[error("the simulation was cancelled at t = {time} s")]
    Cancelled { time: f64 },
    /// The model does not pass [`crate::Model::validate`] (possible only for a model changed
    /// after it was built); nothing was simulated.
    #[error("the model is invalid: {0}")]
    InvalidModel(ModelError),
    /// Output time `index` of `simulate_at` lies outside [0, duration] or before the one before
    /// it; nothing was simulated.
    #[error("output time {index} ({time} s) is outside the run or before the one before it")]
    OutputTimes { index: usize, time: f64 },
}

impl SimError {
    /// The simulated time (s) where the simulation failed (0 for an invalid model).
    pub fn time(&self) -> f64 {
        match *self {
            SimError::NonFinite { time, .. }
            | SimError::StepTooSmall { time }
            | SimError::TooManySteps { time, .. }
            | SimError::Integrator { time, .. }
            | SimError::Cancelled { time } => time,
            SimError::InvalidModel(_) | SimError::OutputTimes { .. } => 0.0,
        }
    }
}
