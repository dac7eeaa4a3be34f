//! `spacearm ensemble SCENARIO.toml --runs N --seed S --out DIR`: Monte Carlo over the random
//! base disturbances.
//!
//! The runs, their seeds and the reduction are [`spacearm_study::ensemble`]'s (the same code
//! as Python's `spacearm.ensemble`): run k replaces the seed of every `[[base.disturbance]]` j
//! by a draw of ChaCha8 seeded with S on stream k, so each run is independent of the others,
//! of the thread that runs it and of the number of runs. Each result is reduced as it comes, in
//! run order ([`Reduction`]: the memory does not grow with the number of runs), and its row of
//! `runs.csv` written, so the output is byte-identical for any number of threads. This module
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
//! Percentiles: exact (linear interpolation between order statistics, NumPy's default) while
//! runs × samples ≤ 2²¹, else P² estimates (spacearm_study::quantile). Welch: Hann, 2 s segments (or the whole record if shorter), 50 % overlap, mean removed.

use std::io::Write;

/// The command's name in the output manifest.
const COMMAND: &str = "ensemble";

use anyhow::{Context, anyhow};
use serde::Serialize;
use spacearm_study::ensemble::{
    Ensemble, EnsembleRun, MAX_STORED, Reduction, RunError, SEED_DERIVATION, band_columns,
    held_values, psd_frequencies, runs_columns,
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

    let out = staging.path();
    let reduction = run_all(&ens, args, runs, &out.join("runs.csv"))?;
    interrupt::check()?;
    let (band, mean_psd) = (reduction.band(), reduction.mean_psd());
    write_tables(out, &model, &band, &mean_psd)?;
    draw_figures(out, &model, runs, &band, &mean_psd)?;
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

/// Refuse an ensemble whose reduction would not fit in memory (bad input).
fn check_size(ens: &Ensemble, runs: usize, samples: usize) -> CliResult<()> {
    if ens.fits(runs) {
        return Ok(());
    }
    Err(CliError::bad_input(anyhow!(
        "{samples} samples per run are too many for an ensemble's statistics ({} values to hold, at most {MAX_STORED}); use a lower output_rate or a shorter duration",
        held_values(samples, runs)
    )))
}

/// The `runs` runs on the parallel runner, reduced in run order, each run's row written to
/// `runs.csv` as it comes (stopped by a failure or a signal).
fn run_all(
    ens: &Ensemble,
    args: &EnsembleArgs,
    runs: usize,
    runs_csv: &std::path::Path,
) -> CliResult<Reduction> {
    let bar = crate::progress::count_bar(runs as u64, args.quiet, "ensemble");
    let jobs = runner::threads(args.jobs, runs);
    let mut reduction = Reduction::new(ens.samples, runs);
    let mut table = RunsCsv::create(runs_csv, ens.disturbances).failure()?;
    let ran = runner::run(
        runs,
        jobs,
        // a few results may wait for a slower earlier one, not all
        4 * jobs,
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
        |i, r: EnsembleRun| {
            reduction.push(&r);
            table.row(i, &r).failure()
        },
    );
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    ran.map_err(|stop| super::stopped(stop, |i| format!("run {i}")))?;
    table.finish().failure()?;
    Ok(reduction)
}

/// `ensemble.csv` and `psd.csv` (the averaged PSD, m²/Hz) into `out` (`runs.csv` is written
/// as the runs come).
fn write_tables(
    out: &std::path::Path,
    model: &spacearm::Model,
    band: &[[f64; 10]],
    mean_psd: &[f64],
) -> CliResult<()> {
    write_ensemble_csv(&out.join("ensemble.csv"), &model.sample_times(), band).failure()?;
    interrupt::phase("writing");
    interrupt::check()?;
    let freqs = psd_frequencies(model, model.sample_count());
    let mut s = String::from("frequency_hz,ender_dy_psd\n");
    for (f, p) in freqs.iter().zip(mean_psd) {
        s.push_str(&format!("{f},{p}\n"));
    }
    std::fs::write(out.join("psd.csv"), s)
        .context("cannot write psd.csv")
        .failure()?;
    Ok(())
}

/// `band.{png,svg}` (5/50/95 % of `ender_dy` over time, mm) and `psd.{png,svg}` into `out`.
fn draw_figures(
    out: &std::path::Path,
    model: &spacearm::Model,
    runs: usize,
    band: &[[f64; 10]],
    mean_psd: &[f64],
) -> CliResult<()> {
    let t = model.sample_times();
    let freqs = psd_frequencies(model, model.sample_count());
    // ender_dy's p05, p50, p95 are the band's columns 7, 8, 9 (after dx's five and dy's mean, std)
    let mm = |c: usize| -> Vec<f64> { band.iter().map(|row| row[c] * 1e3).collect() };
    let (lo, med, hi) = (mm(7), mm(8), mm(9));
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

fn write_ensemble_csv(path: &std::path::Path, t: &[f64], band: &[[f64; 10]]) -> anyhow::Result<()> {
    let mut w = std::io::BufWriter::new(
        std::fs::File::create(path)
            .with_context(|| format!("cannot create `{}`", path.display()))?,
    );
    writeln!(w, "{}", band_columns().join(","))?;
    // `{x}` of every value, by the faster writer of the same bytes
    for (tk, row) in t.iter().zip(band) {
        crate::decimal::write_display(&mut w, *tk)?;
        for &v in row {
            w.write_all(b",")?;
            crate::decimal::write_display(&mut w, v)?;
        }
        w.write_all(b"\n")?;
    }
    w.flush()?;
    Ok(())
}

/// `runs.csv`, one row per run as the runs come in run order.
struct RunsCsv {
    w: std::io::BufWriter<std::fs::File>,
    path: std::path::PathBuf,
    disturbances: usize,
}

impl RunsCsv {
    fn create(path: &std::path::Path, disturbances: usize) -> anyhow::Result<RunsCsv> {
        let f = std::fs::File::create(path)
            .with_context(|| format!("cannot create `{}`", path.display()))?;
        let mut w = std::io::BufWriter::new(f);
        writeln!(w, "{}", runs_columns(disturbances).join(","))
            .with_context(|| format!("cannot write `{}`", path.display()))?;
        Ok(RunsCsv {
            w,
            path: path.to_path_buf(),
            disturbances,
        })
    }

    /// Run `i`'s row: its index, seeds and metrics.
    fn row(&mut self, i: usize, r: &EnsembleRun) -> anyhow::Result<()> {
        debug_assert_eq!(r.seeds.len(), self.disturbances);
        let mut row = vec![i.to_string()];
        row.extend(r.seeds.iter().map(|s| s.to_string()));
        row.extend(r.metrics.iter().map(|v| v.to_string()));
        writeln!(self.w, "{}", row.join(","))
            .with_context(|| format!("cannot write `{}`", self.path.display()))
    }

    fn finish(mut self) -> anyhow::Result<()> {
        self.w
            .flush()
            .with_context(|| format!("cannot write `{}`", self.path.display()))
    }
}
