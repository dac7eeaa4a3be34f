//! Progress over simulated time, shown only to a person watching.
//!
//! A bar is drawn on stderr when stderr is a terminal and `--quiet` is not given; otherwise
//! nothing is shown and the commands print one final line instead (unless `--quiet`), with
//! [`note`], which every message to stderr goes through.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

/// A bar over `total_s` seconds of simulated time, or `None` when it should not be shown.
/// Its position is in milliseconds of simulated time.
pub fn bar(total_s: f64, quiet: bool, prefix: &str) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let style = ProgressStyle::with_template(
        "{prefix} [{elapsed_precise}] {wide_bar} {msg} simulated, ETA {eta}",
    )
    .ok()?
    .progress_chars("=> ");
    let bar = ProgressBar::new(to_ms(total_s))
        .with_style(style)
        .with_prefix(prefix.to_string());
    bar.enable_steady_tick(Duration::from_millis(200));
    Some(bar)
}

/// The bar's message for `done_s` of `total_s` simulated seconds.
pub fn message(done_s: f64, total_s: f64) -> String {
    format!("{done_s:.2}/{total_s:.2} s")
}

/// Simulated seconds to bar units (ms).
pub fn to_ms(t: f64) -> u64 {
    (t * 1e3).round().max(0.0) as u64
}

/// A bar over a number of runs (ensembles, sweeps), shown only on a terminal and unless `quiet`.
pub fn count_bar(total: u64, quiet: bool, prefix: &str) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let style = ProgressStyle::with_template(
        "{prefix} [{elapsed_precise}] {wide_bar} {pos}/{len} runs, ETA {eta}",
    )
    .ok()?
    .progress_chars("=> ");
    let bar = ProgressBar::new(total)
        .with_style(style)
        .with_prefix(prefix.to_string());
    bar.enable_steady_tick(Duration::from_millis(200));
    Some(bar)
}

/// Write a line to stderr; a closed stderr is not worth failing for.
pub fn note(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// The bar of a whole `run`: a spinner while building (reading the scenario, the disturbances'
/// tables), a bar over simulated time while integrating, then a spinner naming each phase of
/// the rest (metrics, each file written). `None` inside when nobody is watching.
pub struct Command {
    bar: Option<ProgressBar>,
}

impl Command {
    /// Start the bar of a command on the case called `prefix` (the building phase).
    pub fn start(quiet: bool, prefix: &str) -> Command {
        let bar = if quiet || !std::io::stderr().is_terminal() {
            None
        } else {
            let bar = ProgressBar::new_spinner().with_prefix(prefix.to_string());
            if let Ok(style) =
                ProgressStyle::with_template("{prefix} [{elapsed_precise}] {spinner} {msg}")
            {
                bar.set_style(style);
            }
            bar.set_message("building the model");
            bar.enable_steady_tick(Duration::from_millis(200));
            Some(bar)
        };
        Command { bar }
    }

    /// Name the case (once the scenario is read).
    pub fn set_prefix(&self, prefix: &str) {
        if let Some(bar) = &self.bar {
            bar.set_prefix(prefix.to_string());
        }
    }

    /// Switch to the integration: a bar over `total_s` of simulated time.
    pub fn integrating(&self, total_s: f64) {
        if let Some(bar) = &self.bar {
            if let Ok(style) = ProgressStyle::with_template(
                "{prefix} [{elapsed_precise}] integrating {wide_bar} {msg} simulated, ETA {eta}",
            ) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar.set_length(to_ms(total_s));
            bar.set_position(0);
            bar.reset_eta();
            bar.set_message(message(0.0, total_s));
        }
    }

    /// The integration reached `t` of `total_s`.
    pub fn at(&self, t: f64, total_s: f64) {
        if let Some(bar) = &self.bar {
            bar.set_position(to_ms(t));
            bar.set_message(message(t, total_s));
        }
    }

    /// Switch to a phase without a measure of its progress (metrics, writing a file).
    pub fn phase(&self, name: &str) {
        if let Some(bar) = &self.bar {
            if let Ok(style) =
                ProgressStyle::with_template("{prefix} [{elapsed_precise}] {spinner} {msg}")
            {
                bar.set_style(style);
            }
            bar.set_message(name.to_string());
        }
    }

    /// Run `f` (printing a line) with the bar hidden.
    pub fn suspend(&self, f: impl FnOnce()) {
        match &self.bar {
            Some(bar) => bar.suspend(f),
            None => f(),
        }
    }

    /// Remove the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
