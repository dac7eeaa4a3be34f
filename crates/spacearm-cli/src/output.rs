//! The files of one case's output directory.
//!
//! | file             | content                                                          |
//! |------------------|------------------------------------------------------------------|
//! | `timeseries.csv` | header = the trajectory's column names; one row per output sample |
//! | `summary.json`   | [`spacearm_study::summary::Summary`], pretty-printed          |
//! | `scenario.toml`  | the resolved scenario ([`Model::to_toml`]), every default filled in |
//! | figures          | with `--figures` (always for `paper`): see [`crate::figures`]      |
//!
//! Numbers in the CSV are the shortest decimal that reads back to the same bits (positional for
//! 1e-4 ≤ |x| < 1e15, scientific otherwise; see [`write_number`]), so the file is exact and the
//! same on every machine.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;
use spacearm::Model;
use spacearm::{Simulation, Trajectory};

use crate::error::{CliResult, ResultExt};
use spacearm_study::summary::{Summary, summarize};

/// Name of the time series file.
pub const TIMESERIES: &str = "timeseries.csv";
/// Name of the summary file; its presence marks a directory as a spacearm case output.
pub const SUMMARY: &str = "summary.json";
/// Name of the resolved scenario file.
pub const SCENARIO: &str = "scenario.toml";

/// Fewest output samples for which a case's figures are drawn (a spectrum needs a few
/// samples; with fewer the figures are skipped with a note).
pub const MIN_FIGURE_SAMPLES: usize = 4;

/// Write the three files of one case into the existing directory `dir` and return the summary.
///
/// `input` is the scenario file as given by the user (for the comment in `scenario.toml`);
/// `wall_time_s` the measured duration of the simulation. Errors are output failures (exit 1).
pub fn write_case(
    dir: &Path,
    model: &Model,
    input: &Path,
    sim: &Simulation,
    wall_time_s: f64,
    figures: bool,
) -> CliResult<Summary> {
    let summary = summarize(model, sim, wall_time_s).failure()?;
    write_timeseries(&dir.join(TIMESERIES), &sim.trajectory)
        .failure()
        .map_err(crate::interrupt::or_interrupted)?;
    crate::interrupt::phase("writing");
    crate::interrupt::check()?;
    write_json(&dir.join(SUMMARY), &summary).failure()?;
    write_resolved_scenario(&dir.join(SCENARIO), model, input).failure()?;
    crate::interrupt::check()?;
    if figures && sim.trajectory.len() < MIN_FIGURE_SAMPLES {
        crate::progress::note(&format!(
            "note: {}: {} output sample{}; figures need at least {MIN_FIGURE_SAMPLES}, so none were drawn (raise output_rate or duration)",
            crate::input::escape(&model.name),
            sim.trajectory.len(),
            if sim.trajectory.len() == 1 { "" } else { "s" }
        ));
    } else if figures {
        let modes = spacearm::modes::modes(model).failure()?;
        let captured = spacearm::modes::modes_captured(model).failure()?;
        crate::figures::case_figures(dir, model, sim, &modes, captured.as_deref()).failure()?;
        crate::figures::disturbance_figures(dir, model).failure()?;
    }
    Ok(summary)
}

/// Write `traj` as CSV: the header, then one row per sample.
pub fn write_timeseries(path: &Path, traj: &Trajectory) -> Result<()> {
    let write = || -> std::io::Result<()> {
        let mut w = BufWriter::with_capacity(1 << 16, File::create(path)?);
        w.write_all(traj.names.join(",").as_bytes())?;
        w.write_all(b"\n")?;
        for k in 0..traj.len() {
            if k % 4096 == 0 && crate::interrupt::requested().is_some() {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::Interrupted,
                    "interrupted",
                ));
            }
            for (i, col) in traj.columns.iter().enumerate() {
                if i > 0 {
                    w.write_all(b",")?;
                }
                write_number(&mut w, col[k])?;
            }
            w.write_all(b"\n")?;
        }
        w.flush()
    };
    write().with_context(|| format!("cannot write `{}`", path.display()))
}

/// Write `x` exactly (the shortest decimal that reads back to the same bits): positional for
/// 1e-4 ≤ |x| < 1e15 and zero, scientific otherwise (`1.4617991701357344e-30` rather than 46
/// digits of zeros). Both forms are Rust's shortest round-trip formatting.
pub fn write_number(w: &mut impl Write, x: f64) -> std::io::Result<()> {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&a) {
        write!(w, "{x}")
    } else {
        write!(w, "{x:e}")
    }
}

/// Write `value` as pretty JSON followed by a newline.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value)
        .with_context(|| format!("cannot serialize `{}`", path.display()))?;
    text.push('\n');
    std::fs::write(path, text).with_context(|| format!("cannot write `{}`", path.display()))
}

/// Write the resolved scenario, preceded by a comment naming where it came from.
pub fn write_resolved_scenario(path: &Path, model: &Model, input: &Path) -> Result<()> {
    let text = format!(
        "# Resolved by spacearm {} from {}: every default is filled in (but solver.step and analysis.tail, which follow the method and duration).\n{}",
        spacearm_study::summary::SPACEARM_VERSION,
        // a path with a line break must not end the comment
        input.display().to_string().replace(['\n', '\r'], " "),
        model.to_toml()
    );
    std::fs::write(path, text).with_context(|| format!("cannot write `{}`", path.display()))
}

#[cfg(test)]
mod tests {
    use super::write_number;

    #[test]
    fn numbers_round_trip_exactly_in_both_forms() {
        for x in [
            0.0,
            -0.0,
            1.0,
            0.1,
            1e-4,
            9.99e-5,
            1.4617991701357344e-30,
            -3.5e244,
            123456.789,
            1e15,
            f64::MIN_POSITIVE,
        ] {
            let mut b = Vec::new();
            write_number(&mut b, x).unwrap();
            let s = String::from_utf8(b).unwrap();
            assert_eq!(
                s.parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{x} -> {s}"
            );
            assert!(s.len() <= 24, "{s}");
        }
    }
}
