//! `spacearm ensemble SCENARIO.toml --runs N --seed S --out DIR`: Monte Carlo over the random
//! base disturbances.
//!
//! The runs, their seeds and the reduction are [`spacearm_study::ensemble`]'s (the same code
//! as Python's `spacearm.ensemble`): run k replaces the seed of every `[[base.disturbance]]` j
//! by a draw of ChaCha8 seeded with S on stream k, so each run is independent of the others,
//! of the thread that runs it and of the number of runs. Results are kept per run and reduced
//! in run order, so the output is byte-identical for any number of threads. This module
//! stages, runs them in parallel, draws and writes.
//!
//! | file           | content                                                                  |
//! |----------------|--------------------------------------------------------------------------|
//! | `ensemble.csv` | per output time: mean, standard deviation (n−1), 5/50/95 % percentiles of `ender_dx`, `ender_dy` (m) |
//! | `runs.csv`     | one row per run: `run`, the disturbance seeds, the response metrics        |
//! | `psd.csv`      | the ensemble-averaged one-sided Welch PSD of `ender_dy` (m²/Hz)            |
//! | `band.{png,svg}`, `psd.{png,svg}` | the percentile band of `ender_dy` over time; the averaged PSD |
//! | `ensemble.json`| the settings, counts and wall time                                       |
//!
//! Percentiles: linear interpolation between order statistics (NumPy's default, "linear").
//! Welch: Hann, 2 s segments (or the whole record if shorter), 50 % overlap, mean removed.

use std::io::Write;

/// The command's name in the output manifest.
const COMMAND: &str = "ensemble";

use anyhow::{Context, anyhow};
use serde::Serialize;
use spacearm_study::ensemble::{
    Ensemble, EnsembleRun, MAX_STORED, RunError, SEED_DERIVATION, band_columns, mean_psd,
    percentile, psd_frequencies, runs_columns,
};

use crate::cli::EnsembleArgs;
use crate::error::{CliError, CliResult, ResultExt};
use crate::input::escape;
use crate::interrupt;
use crate::runner::{self, TaskError};
use crate::staging::Staging;

#[derive(Serialize)]
struct EnsembleJson<'a> {
    name: &'a str,
    spacearm_version: &'a str,
    runs: usize,
    seed: u64,
    disturbances: usize,
    samples: usize,
    seed_derivation: &'a str,
    wall_time_s: f64,
}

/// Run the ensemble into `args.out`, atomically.
pub fn ensemble(args: &EnsembleArgs) -> CliResult<()> {
    let model = super::load_scenario(&args.scenario)?;
    let ens = Ensemble::new(&model, args.seed);
    if !ens.varies() {
        eprintln!(
            "warning: {}: {}",
            args.scenario.display(),
            spacearm_study::ensemble::IDENTICAL_RUNS
        );
    }
    let runs = args.runs as usize;
    check_size(&ens, runs, model.sample_count())?;
    // every run's model is built when it runs (run 0 now: a bad derived model is a bug)
    ens.model(0)
        .map_err(|e| CliError::failure(anyhow!("run 0: {e}")))?;
    interrupt::phase("building");
    interrupt::check()?;
    let staging = Staging::begin(&args.out, COMMAND)?;
    let start = std::time::Instant::now();

    let results = run_all(&ens, args, runs)?;
    interrupt::check()?;
    // reduce in run order
    let out = staging.path();
    let mean_psd = write_tables(out, &model, ens.disturbances, &results)?;
    draw_figures(out, &model, &results, &mean_psd)?;
    interrupt::check()?;
    crate::output::write_json(
        &out.join("ensemble.json"),
        &EnsembleJson {
            name: &model.name,
            spacearm_version: spacearm_study::SPACEARM_VERSION,
            runs,
            seed: args.seed,
            disturbances: ens.disturbances,
            samples: model.sample_count(),
            seed_derivation: SEED_DERIVATION,
            wall_time_s: start.elapsed().as_secs_f64(),
        },
    )
    .failure()?;
    let shown = staging.target().display().to_string();
    staging.commit()?;
    // the test hook after everything (tests/memory.rs reads the peak memory there)
    interrupt::phase("done");
    if !args.quiet {
        super::note(&format!(
            "ensemble: {runs} runs of {} in {:.2} s -> {}",
            escape(&model.name),
            start.elapsed().as_secs_f64(),
            escape(&shown)
        ));
    }
    Ok(())
}

/// Refuse an ensemble whose stored runs would not fit in memory (bad input).
fn check_size(ens: &Ensemble, runs: usize, samples: usize) -> CliResult<()> {
    if ens.fits(runs) {
        return Ok(());
    }
    Err(CliError::bad_input(anyhow!(
        "--runs {runs} × {samples} samples is too much to hold (at most {MAX_STORED} stored values); use fewer runs or a lower output_rate"
    )))
}

/// The `runs` runs on the parallel runner, in run order (stopped by a failure or a signal).
fn run_all(ens: &Ensemble, args: &EnsembleArgs, runs: usize) -> CliResult<Vec<EnsembleRun>> {
    let bar = crate::progress::count_bar(runs as u64, args.quiet, "ensemble");
    let jobs = runner::threads(args.jobs, runs);
    let mut results = Vec::with_capacity(runs);
    let ran = runner::run(
        runs,
        jobs,
        runs,
        |i, stop| {
            let r = ens.run(i, &mut |_| {
                interrupt::phase("integrating");
                !stop.should_stop()
            });
            if let Some(b) = &bar {
                b.inc(1);
            }
            match r {
                Ok(r) => Ok(r),
                Err(RunError::Cancelled) => Err(TaskError::Cancelled),
                Err(RunError::Model(e)) => Err(CliError::failure(anyhow!("run {i}: {e}")).into()),
                Err(e) => Err(CliError::failure(e).into()),
            }
        },
        |_, r| {
            results.push(r);
            Ok(())
        },
    );
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    ran.map_err(|stop| super::stopped(stop, |i| format!("run {i}")))?;
    Ok(results)
}

/// `ensemble.csv`, `runs.csv` and `psd.csv` into `out`; returns the averaged PSD (m²/Hz).
fn write_tables(
    out: &std::path::Path,
    model: &spacearm::Model,
    disturbances: usize,
    results: &[EnsembleRun],
) -> CliResult<Vec<f64>> {
    write_ensemble_csv(&out.join("ensemble.csv"), &model.sample_times(), results).failure()?;
    interrupt::phase("writing");
    interrupt::check()?;
    write_runs_csv(&out.join("runs.csv"), disturbances, results).failure()?;
    let freqs = psd_frequencies(model, model.sample_count());
    let mean_psd = mean_psd(results);
    let mut s = String::from("frequency_hz,ender_dy_psd\n");
    for (f, p) in freqs.iter().zip(&mean_psd) {
        s.push_str(&format!("{f},{p}\n"));
    }
    std::fs::write(out.join("psd.csv"), s)
        .context("cannot write psd.csv")
        .failure()?;
    Ok(mean_psd)
}

/// `band.{png,svg}` (5/50/95 % of `ender_dy` over time, mm) and `psd.{png,svg}` into `out`.
fn draw_figures(
    out: &std::path::Path,
    model: &spacearm::Model,
    results: &[EnsembleRun],
    mean_psd: &[f64],
) -> CliResult<()> {
    let t = model.sample_times();
    let freqs = psd_frequencies(model, model.sample_count());
    let (mut lo, mut med, mut hi) = (Vec::new(), Vec::new(), Vec::new());
    let mut col = vec![0.0; results.len()];
    for k in 0..model.sample_count() {
        for (c, r) in col.iter_mut().zip(results) {
            *c = r.dy[k] * 1e3;
        }
        col.sort_by(f64::total_cmp);
        lo.push(percentile(&col, 5.0));
        med.push(percentile(&col, 50.0));
        hi.push(percentile(&col, 95.0));
    }
    let runs = results.len();
    for ext in ["png", "svg"] {
        let p = out.join(format!("band.{ext}"));
        spacearm_plot::band(
            &p,
            &format!("{}: ender y displacement over {runs} runs", model.name),
            "Time (s)",
            "Displacement (mm)",
            &spacearm_plot::Band {
                x: &t,
                lower: &lo,
                median: &med,
                upper: &hi,
                label: "5–95 % of runs",
            },
        )
        .with_context(|| format!("cannot draw `{}`", p.display()))
        .failure()?;
        let p = out.join(format!("psd.{ext}"));
        let psd_mm: Vec<f64> = mean_psd.iter().map(|x| x * 1e6).collect();
        spacearm_plot::spectrum(
            &p,
            &format!(
                "{}: ensemble-averaged PSD of the y displacement",
                model.name
            ),
            &freqs,
            &psd_mm,
            "PSD (mm²/Hz)",
            &spacearm_plot::SpectrumStyle {
                markers: &[],
                max_freq_hz: Some(crate::figures::max_frequency(model)),
                log_y: true,
            },
        )
        .with_context(|| format!("cannot draw `{}`", p.display()))
        .failure()?;
    }
    Ok(())
}

fn write_ensemble_csv(
    path: &std::path::Path,
    t: &[f64],
    runs: &[EnsembleRun],
) -> anyhow::Result<()> {
    let mut w = std::io::BufWriter::new(
        std::fs::File::create(path)
            .with_context(|| format!("cannot create `{}`", path.display()))?,
    );
    writeln!(w, "{}", band_columns().join(","))?;
    let mut scratch = Vec::with_capacity(runs.len());
    for (k, tk) in t.iter().enumerate() {
        write!(w, "{tk}")?;
        for v in spacearm_study::ensemble::band_row(runs, k, &mut scratch) {
            write!(w, ",{v}")?;
        }
        writeln!(w)?;
    }
    w.flush()?;
    Ok(())
}

fn write_runs_csv(
    path: &std::path::Path,
    n_dist: usize,
    runs: &[EnsembleRun],
) -> anyhow::Result<()> {
    let mut s = runs_columns(n_dist).join(",");
    s.push('\n');
    for (i, r) in runs.iter().enumerate() {
        debug_assert_eq!(r.seeds.len(), n_dist);
        let mut row = vec![i.to_string()];
        row.extend(r.seeds.iter().map(|s| s.to_string()));
        row.extend(r.metrics.iter().map(|v| v.to_string()));
        s.push_str(&row.join(","));
        s.push('\n');
    }
    std::fs::write(path, s).with_context(|| format!("cannot write `{}`", path.display()))
}
