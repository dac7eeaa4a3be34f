//! `spacearm`: the command-line tool of the spacearm simulator, and the only part of it that
//! touches the file system.
//!
//! ## Exit codes
//! - 0: success.
//! - 1: the simulation failed ([`spacearm::SimError`]) or the output could not be written.
//! - 2: bad input: an unreadable or invalid scenario, bad arguments (clap's usage errors too), or
//!   an output directory that cannot be used (not a spacearm output of this command, holding a
//!   file spacearm did not write, locked by another spacearm process, not creatable).
//! - 129, 130, 143: interrupted by SIGHUP, SIGINT or SIGTERM (128 + the signal number); the
//!   output is left as it was (a sweep keeps its finished rows).
//!
//! Errors are printed to stderr as `error: MESSAGE`; a scenario error's message is the core's
//! `file:line:column: key: message`, with control characters escaped.

mod cli;
mod commands;
mod decimal;
mod error;
mod figures;
#[cfg(test)]
mod fuzz;
mod input;
mod interrupt;
mod npz;
mod output;
mod progress;
mod report;
mod runner;
mod staging;
mod timeseries;
mod view;

use std::process::ExitCode;

use clap::Parser;

use crate::cli::{Cli, Command};

fn main() -> ExitCode {
    let cli = Cli::parse();
    interrupt::install();
    let result = match &cli.command {
        Command::Run(args) => commands::run::run(args),
        Command::Paper(args) => commands::paper::paper(args),
        Command::Check(args) => commands::check::check(args),
        Command::Modes(args) => commands::modes::modes(args),
        Command::Frf(args) => commands::frf::frf(args),
        Command::Linearize(args) => commands::linearize::linearize(args),
        Command::Sweep(args) => commands::sweep::sweep(args),
        Command::Ensemble(args) => commands::ensemble::ensemble(args),
        Command::View(args) => commands::view::view(args),
        Command::Fit(args) => commands::fit::fit(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            commands::note(&format!("error: {}", input::escape_message(&e.to_string())));
            ExitCode::from(e.kind.exit_code())
        }
    }
}
