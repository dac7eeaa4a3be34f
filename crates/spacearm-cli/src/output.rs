//! The files of one case's output directory.
//!
//! | file             | content                                                          |
//! |------------------|------------------------------------------------------------------|
//! | `timeseries.csv` | header = the trajectory's column names; one row per output sample (`.parquet`, `.npz` in the other formats: [`crate::timeseries`]) |
//! | `summary.json`   | [`spacearm_study::summary::Summary`], pretty-printed; written last |
//! | `scenario.toml`  | the resolved scenario ([`Model::to_toml`]), every default filled in |
//! | figures          | with `--figures` (always for `paper`): see [`crate::figures`]      |
//! | `view.html`      | with `--view` (always for `paper`): see [`crate::view`]            |
//!
//! The time series and the summary hold the columns of `[output] columns` only; the figures and
//! the viewer are drawn from a simulation of every column when they are asked for.
//!
//! Numbers in the CSV are the shortest decimal that reads back to the same bits (positional for
//! 1e-4 ≤ |x| < 1e15, scientific otherwise; see [`crate::timeseries::write_number`]), so the file
//! is exact and the same on every machine.

use std::borrow::Cow;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use serde::Serialize;
use spacearm::Model;
use spacearm::columns::Selection;
use spacearm::{Output, Simulation, Trajectory};

use crate::error::{CliResult, ResultExt};
use spacearm_study::summary::{Summary, Timing, summarize};

/// Name of the time series file in CSV, the default format (the others:
/// [`crate::timeseries::file_name`]).
pub const TIMESERIES: &str = "timeseries.csv";
/// Name of the summary file; its presence marks a directory as a spacearm case output.
pub const SUMMARY: &str = "summary.json";
/// Name of the resolved scenario file.
pub const SCENARIO: &str = "scenario.toml";

/// Fewest output samples for which a case's figures are drawn (a spectrum needs a few
/// samples; with fewer the figures are skipped with a note).
pub const MIN_FIGURE_SAMPLES: usize = 4;

/// The clock of one case: how long building and integrating took (s), and when the case's
/// work after building began (`run`: the model is built; `paper`, whose cases are built first
/// and then wait for a thread: the case's integration starts).
#[derive(Debug, Clone, Copy)]
pub struct Clock {
    pub building_s: f64,
    pub resumed: Instant,
    pub integrating_s: f64,
}

/// What [`write_case`] draws besides the data files.
#[derive(Debug, Clone, Copy)]
pub struct Extras {
    /// The figures of the case.
    pub figures: bool,
    /// The viewer page, with its navigation.
    pub view: Option<crate::view::Nav>,
}

impl Extras {
    /// True when the simulation needs every column (the figures and the viewer read them).
    pub fn need_every_column(self) -> bool {
        self.figures || self.view.is_some()
    }
}

/// The output a case is simulated with: every column when figures or the viewer are drawn,
/// else the columns of `[output] columns` (only those are computed per sample).
pub fn simulation_output(model: &Model, extras: Extras) -> CliResult<Output> {
    if extras.need_every_column() {
        return Ok(Output::Full);
    }
    Output::of_model(model).map_err(crate::error::CliError::bad_input)
}

/// The columns of `traj` that `[output] columns` asks for (all when it names none), in order.
pub fn written_columns<'a>(model: &Model, traj: &'a Trajectory) -> CliResult<Cow<'a, Trajectory>> {
    let Some(names) = &model.output.columns else {
        return Ok(Cow::Borrowed(traj));
    };
    let selection = Selection::parse(model.n(), names)
        .map_err(|e| crate::error::CliError::bad_input(anyhow::anyhow!("output.columns: {e}")))?;
    let keep = selection.names();
    if keep == traj.names {
        return Ok(Cow::Borrowed(traj));
    }
    let mut out = Trajectory::default();
    for name in keep {
        let column = traj
            .column(&name)
            .with_context(|| format!("internal: the simulation has no column `{name}`"))
            .failure()?;
        out.columns.push(column.to_vec());
        out.names.push(name);
    }
    Ok(Cow::Owned(out))
}

/// Write the files of one case into the existing directory `dir` and return the summary.
///
/// `input` is the scenario file as given by the user (for the comment in `scenario.toml`);
/// `clock` the case's start and measured phases. The time series is written in
/// `[output] format` with the columns of `[output] columns`; `summary.json` comes last, with
/// the time of every phase. Errors are output failures (exit 1).
pub fn write_case(
    dir: &Path,
    model: &Model,
    input: &Path,
    sim: &Simulation,
    clock: Clock,
    extras: Extras,
    phase: &mut dyn FnMut(&str),
) -> CliResult<Summary> {
    // metrics: the summary of the columns written
    phase("metrics");
    let metrics_start = Instant::now();
    let written = written_columns(model, &sim.trajectory)?;
    let written_sim = Simulation {
        trajectory: written.into_owned(),
        stats: sim.stats,
        captures: sim.captures.clone(),
    };
    let mut summary = summarize(model, &written_sim, clock.integrating_s).failure()?;
    let metrics_s = metrics_start.elapsed().as_secs_f64();

    // writing: the time series, the resolved scenario, figures and viewer
    let format = model.output.format;
    phase(&format!("writing {}", crate::timeseries::file_name(format)));
    let writing_start = Instant::now();
    crate::interrupt::phase("writing");
    crate::timeseries::write(dir, &written_sim.trajectory, format)
        .failure()
        .map_err(crate::interrupt::or_interrupted)?;
    crate::interrupt::check()?;
    write_resolved_scenario(&dir.join(SCENARIO), model, input).failure()?;
    crate::interrupt::check()?;
    if extras.figures && sim.trajectory.len() < MIN_FIGURE_SAMPLES {
        crate::progress::note(&format!(
            "note: {}: {} output sample{}; figures need at least {MIN_FIGURE_SAMPLES}, so none were drawn (raise output_rate or duration)",
            crate::input::escape(&model.name),
            sim.trajectory.len(),
            if sim.trajectory.len() == 1 { "" } else { "s" }
        ));
    } else if extras.figures {
        phase("writing figures");
        let modes = spacearm::modes::modes(model).failure()?;
        let captured = spacearm::modes::modes_captured(model).failure()?;
        crate::figures::case_figures(dir, model, sim, &modes, captured.as_deref()).failure()?;
        crate::figures::disturbance_figures(dir, model).failure()?;
    }
    if let Some(nav) = extras.view {
        phase("writing view.html");
        crate::view::write(dir, model, &sim.trajectory, nav).failure()?;
    }
    crate::interrupt::check()?;
    summary.timing = Timing {
        building_s: Some(clock.building_s),
        integrating_s: clock.integrating_s,
        metrics_s: Some(metrics_s),
        writing_s: Some(writing_start.elapsed().as_secs_f64()),
        total_s: Some(clock.building_s + clock.resumed.elapsed().as_secs_f64()),
    };
    write_json(&dir.join(SUMMARY), &summary).failure()?;
    Ok(summary)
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
