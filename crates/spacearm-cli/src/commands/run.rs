//! `spacearm run SCENARIO.toml --out DIR`: simulate one scenario.

use std::time::Instant;

use crate::cli::RunArgs;
use crate::error::{CliError, CliResult};
use crate::input::escape;
use crate::output::{Clock, Extras, simulation_output, write_case};
use crate::staging::Staging;
use crate::{interrupt, progress};

/// The command's name in the output manifest.
const COMMAND: &str = "run";

/// Load, simulate and write one case into `args.out`, atomically; one bar covers every phase.
pub fn run(args: &RunArgs) -> CliResult<()> {
    let start = Instant::now();
    let bar = progress::Command::start(args.quiet, &escape(&args.scenario.display().to_string()));
    let result = run_phases(args, start, &bar);
    bar.finish();
    let (summary, shown) = result?;
    if !args.quiet {
        super::note(&format!(
            "{}: {} samples, {} steps, {:.3} s ({:.3} s integrating) -> {}",
            escape(&summary.name),
            summary.samples,
            summary.solver.accepted_steps,
            summary
                .timing
                .total_s
                .unwrap_or(summary.timing.integrating_s),
            summary.timing.integrating_s,
            escape(&shown)
        ));
    }
    Ok(())
}

/// Building, integrating, metrics and writing, each reported to `bar`.
fn run_phases(
    args: &RunArgs,
    start: Instant,
    bar: &progress::Command,
) -> CliResult<(spacearm_study::summary::Summary, String)> {
    // building: the scenario, the command line's [output], the model (disturbance tables)
    let mut model = super::load_scenario(&args.scenario)?;
    apply_output_flags(&mut model, args)?;
    let building_s = start.elapsed().as_secs_f64();
    let resumed = Instant::now();
    bar.set_prefix(&escape(&model.name));
    if !args.quiet {
        for w in super::sampling_warnings(&model) {
            bar.suspend(|| super::note(&w));
        }
    }
    interrupt::phase("building");
    interrupt::check()?;
    let staging = Staging::begin(&args.out, COMMAND)?;
    let extras = Extras {
        figures: args.figures,
        view: args.view.then_some(crate::view::Nav::Alone),
    };

    // integrating: only the columns written (every column with figures or the viewer)
    let output = simulation_output(&model, extras)?;
    bar.integrating(model.duration);
    let result = super::simulate_timed(&model, output, &mut |t| {
        bar.at(t, model.duration);
        true
    });
    let (sim, integrating_s) = result.map_err(|e| super::sim_failed(e, &model.name))?;

    // metrics and writing into the staging folder, then put it in place
    let clock = Clock {
        building_s,
        resumed,
        integrating_s,
    };
    let summary = write_case(
        staging.path(),
        &model,
        &args.scenario,
        &sim,
        clock,
        extras,
        &mut |p| bar.phase(p),
    )?;
    let shown = staging.target().display().to_string();
    staging.commit()?;
    Ok((summary, shown))
}

/// `--columns` and `--format` replace the scenario's `[output]` columns and format; a name
/// that is neither a group nor a column is bad input.
fn apply_output_flags(model: &mut spacearm::Model, args: &RunArgs) -> CliResult<()> {
    if let Some(columns) = &args.columns {
        spacearm::columns::Selection::parse(model.n(), columns)
            .map_err(|e| CliError::bad_input(anyhow::anyhow!("--columns: {e}")))?;
        model.output.columns = Some(columns.clone());
    }
    if let Some(format) = &args.format {
        model.output.format = spacearm::columns::Format::from_name(format).ok_or_else(|| {
            CliError::bad_input(anyhow::anyhow!(
                "--format: unknown format {format:?}; expected one of csv, parquet, npz"
            ))
        })?;
    }
    if !crate::timeseries::available(model.output.format) {
        return Err(CliError::bad_input(anyhow::anyhow!(
            "{}: format \"parquet\" needs a build with the cargo feature `parquet` (on by default): cargo install --path crates/spacearm-cli",
            escape(&model.name)
        )));
    }
    Ok(())
}
