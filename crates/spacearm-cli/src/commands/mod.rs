//! The subcommands.

pub mod check;
pub mod ensemble;
pub mod fit;
pub mod frf;
pub mod linearize;
pub mod modes;
pub mod paper;
#[cfg(feature = "parquet")]
pub mod parquet_out;
pub mod run;
pub mod sweep;
pub mod view;

use std::path::Path;

use spacearm::Model;

use crate::error::{CliError, CliResult};
pub use crate::progress::note;

/// Read and validate a scenario file; every error is bad input (exit code 2). A scenario error
/// is reported exactly as the core formats it: `file:line:column: key: message`.
/// The file, and every table file it names (relative to it), is read with the limits of
/// [`crate::input::read_text`].
pub fn load_scenario(path: &Path) -> CliResult<Model> {
    let text = crate::input::read_text(path, "scenario file")?;
    let file = path.to_string_lossy();
    spacearm::scenario::load_str_with(&text, &file, &mut |name| {
        let table = spacearm::scenario::table_path(&file, name);
        let text = crate::input::read_text(&table, "table file").map_err(|e| e.to_string())?;
        Ok(spacearm::scenario::TableFile {
            path: table.to_string_lossy().into_owned(),
            text,
        })
    })
    .map_err(CliError::bad_input)
}

/// A runner's stop as the command's error: a failure of item `index` gets `what(index)` as
/// context; an interrupt is reported as such.
pub fn stopped(stop: crate::runner::Stopped<CliError>, what: impl Fn(usize) -> String) -> CliError {
    use crate::runner::Stopped;
    match stop {
        Stopped::Failed { index, error } => error.context(what(index)),
        Stopped::Interrupted(s) => CliError::interrupted(s),
        Stopped::Panicked { index, message } => CliError::failure(anyhow::anyhow!(
            "{}: internal error (a bug, please report it): {message}",
            what(index)
        )),
    }
}

/// Simulate `model` with `output`, measuring the wall-clock time (s) it takes.
pub fn simulate_timed(
    model: &Model,
    output: spacearm::Output,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<(spacearm::Simulation, f64), spacearm::SimError> {
    let start = std::time::Instant::now();
    let options = spacearm::SimOptions { output };
    let sim = spacearm::simulate_with(model, &options, &mut |t| {
        crate::interrupt::phase("integrating");
        progress(t) && crate::interrupt::requested().is_none()
    })?;
    Ok((sim, start.elapsed().as_secs_f64()))
}

/// A simulation's error as the command's: a cancellation by a signal is the interrupt.
pub fn sim_failed(e: spacearm::SimError, name: &str) -> CliError {
    match (&e, crate::interrupt::requested()) {
        (spacearm::SimError::Cancelled { .. }, Some(s)) => CliError::interrupted(s),
        _ => CliError::failure(e)
            .context(format!("{}: simulation failed", crate::input::escape(name))),
    }
}

/// Warnings about the output grid: fewer than two samples, or a rate below the Nyquist rate of
/// the highest mode (the output would alias it).
pub fn sampling_warnings(model: &Model) -> Vec<String> {
    let name = crate::input::escape(&model.name);
    let mut out = Vec::new();
    let samples = model.sample_count();
    if samples < 2 {
        out.push(format!(
            "warning: {name}: duration × output_rate gives {samples} output sample; metrics, spectra and figures need at least two (raise output_rate)"
        ));
    }
    let highest = spacearm::modes::modes(model)
        .unwrap_or_default()
        .into_iter()
        .chain(
            spacearm::modes::modes_captured(model)
                .ok()
                .flatten()
                .unwrap_or_default(),
        )
        .map(|m| m.frequency_hz)
        .filter(|f| f.is_finite())
        .fold(0.0, f64::max);
    if highest > 0.0 && model.output_rate < 2.0 * highest {
        out.push(format!(
            "warning: {name}: output_rate = {} Hz is below the Nyquist rate of the highest mode ({:.4} Hz × 2 = {:.4} Hz): the output aliases it (raise output_rate to at least {:.4})",
            model.output_rate,
            highest,
            2.0 * highest,
            2.0 * highest
        ));
    }
    out
}
