//! Errors of the binary and their exit codes.
//!
//! | code | meaning                                                                   |
//! |------|---------------------------------------------------------------------------|
//! | 0    | success                                                                   |
//! | 1    | the simulation failed ([`spacearm::SimError`]) or writing the output failed |
//! | 2    | bad input: unreadable or invalid scenario, bad arguments, an output directory that is not ours, locked by another spacearm process, or that cannot be created |
//! | 129, 130, 143 | interrupted by SIGHUP, SIGINT or SIGTERM (128 + the signal number): nothing was written |
//!
//! clap's own usage errors exit with 2 as well.

use std::fmt;

/// Which class of failure an error belongs to; decides the exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The user's input is wrong (exit code 2).
    BadInput,
    /// The simulation or the output failed (exit code 1).
    Failure,
    /// Stopped by a signal (exit code 128 + the signal number).
    Interrupted(i32),
}

impl Kind {
    /// The process exit code of this class.
    pub fn exit_code(self) -> u8 {
        match self {
            Kind::BadInput => 2,
            Kind::Failure => 1,
            Kind::Interrupted(s) => u8::try_from(128 + s).unwrap_or(130),
        }
    }
}

/// An error with its class; `error` carries the message and its context chain.
#[derive(Debug)]
pub struct CliError {
    pub kind: Kind,
    pub error: anyhow::Error,
}

impl CliError {
    /// A bad-input error (exit code 2).
    pub fn bad_input(error: impl Into<anyhow::Error>) -> CliError {
        CliError {
            kind: Kind::BadInput,
            error: error.into(),
        }
    }

    /// A simulation or output failure (exit code 1).
    pub fn failure(error: impl Into<anyhow::Error>) -> CliError {
        CliError {
            kind: Kind::Failure,
            error: error.into(),
        }
    }

    /// Stopped by signal `s` (exit code 128 + s).
    pub fn interrupted(s: i32) -> CliError {
        CliError {
            kind: Kind::Interrupted(s),
            error: anyhow::anyhow!("interrupted by {}", signal_name(s)),
        }
    }

    /// The same error with one more line of context in front of its message.
    pub fn context(self, context: impl fmt::Display + Send + Sync + 'static) -> CliError {
        CliError {
            kind: self.kind,
            error: self.error.context(context),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // the whole chain on one line: "context: cause"
        write!(f, "{:#}", self.error)
    }
}

/// Result of the binary's functions.
pub type CliResult<T> = Result<T, CliError>;

/// Classify the error of any result.
pub trait ResultExt<T> {
    /// The error is the user's (exit code 2).
    fn bad_input(self) -> CliResult<T>;
    /// The error is a simulation or output failure (exit code 1).
    fn failure(self) -> CliResult<T>;
}

impl<T, E: Into<anyhow::Error>> ResultExt<T> for Result<T, E> {
    fn bad_input(self) -> CliResult<T> {
        self.map_err(CliError::bad_input)
    }

    fn failure(self) -> CliResult<T> {
        self.map_err(CliError::failure)
    }
}

/// The name of a signal number, for messages.
pub fn signal_name(s: i32) -> &'static str {
    match s {
        1 => "SIGHUP",
        2 => "SIGINT",
        15 => "SIGTERM",
        _ => "a signal",
    }
}
