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
