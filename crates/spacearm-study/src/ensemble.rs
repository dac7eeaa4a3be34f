//! Monte Carlo ensembles over a scenario's random base disturbances (`spacearm ensemble`,
//! Python's `spacearm.ensemble`).
//!
//! Run k (0-based) replaces the seed of every `[[base.disturbance]]` j of the scenario by the
//! j-th 64-bit draw (shifted right by one bit, since a scenario's seed is a TOML integer) of
//! ChaCha8 seeded with S on stream k ([`run_seeds`]), so each run is independent of the
//! others, of the thread or machine that runs it and of the number of runs. Each run is kept
//! ([`EnsembleRun`]) and the runs are reduced in run order ([`band`], [`mean_psd`]), so the
//! result is the same for any number of threads or workers.
//!
//! | output          | columns                                                              |
//! |-----------------|----------------------------------------------------------------------|
//! | band (`ensemble.csv`) | [`band_columns`]: `t`, then per signal mean, std (n−1), p05, p50, p95 |
//! | runs (`runs.csv`)     | [`runs_columns`]: `run`, `seed0…`, the five metrics of each signal |
//! | PSD (`psd.csv`)       | [`PSD_COLUMNS`]: the run-averaged one-sided Welch PSD of `ender_dy` |
//!
//! Percentiles: linear interpolation between order statistics (NumPy's default, "linear").
//! Welch: Hann, 2 s segments (or the whole record if shorter), 50 % overlap, mean removed.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use spacearm::scenario::Scenario;
use spacearm::{Model, ModelError, SimError};

use crate::StudyError;
use crate::summary::signal_metrics;

/// Largest number of stored samples (runs × samples × 2 signals), about 2 GB of f64.
pub const MAX_STORED: usize = 250_000_000;

/// The seed rule, as `ensemble.json` states it.
pub const SEED_DERIVATION: &str =
    "run k, disturbance j: the j-th next_u64() >> 1 of ChaCha8Rng::seed_from_u64(seed) on stream k";

/// The columns of the PSD table (`psd.csv`).
pub const PSD_COLUMNS: [&str; 2] = ["frequency_hz", "ender_dy_psd"];

/// The signals an ensemble keeps, in column order.
pub const SIGNALS: [&str; 2] = ["ender_dx", "ender_dy"];

/// The statistics of the band table per signal, in column order.
pub const STATISTICS: [&str; 5] = ["mean", "std", "p05", "p50", "p95"];

/// The metric columns of one run (`runs.csv` after the seeds; the first ten of the sweep's).
pub const METRICS: [&str; 10] = [
    "ender_dx.peak_abs",
    "ender_dx.final_offset",
    "ender_dx.final_amplitude",
    "ender_dx.settling_time",
    "ender_dx.dominant_frequency_hz",
    "ender_dy.peak_abs",
    "ender_dy.final_offset",
    "ender_dy.final_amplitude",
    "ender_dy.settling_time",
    "ender_dy.dominant_frequency_hz",
];

/// The seeds of the disturbances of run `k`, derived from the ensemble seed.
pub fn run_seeds(seed: u64, k: u64, count: usize) -> Vec<u64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(k);
    // 63 bits: a scenario seed is a TOML integer (i64)
    (0..count).map(|_| rng.next_u64() >> 1).collect()
}

/// The warning for an ensemble whose scenario has no `[[base.disturbance]]`: it is made (a
/// scenario file can be checked with the same command as its disturbed variants), but its runs
/// are all the same realization, so the band has zero width and the PSD is one run's.
pub const IDENTICAL_RUNS: &str =
    "the scenario has no [[base.disturbance]]: every run is the same (the band has zero width)";

/// Why one run gave no result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The progress callback asked to stop.
    #[error("cancelled")]
    Cancelled,
    /// The run's model is invalid (a bug: the base model was valid).
    #[error("{0}")]
    Model(ModelError),
    /// The simulation failed.
    #[error("simulation failed: {0}")]
    Simulation(SimError),
    /// Its metrics or spectrum failed.
    #[error("{0}")]
    Study(StudyError),
}

/// An ensemble over a base scenario: run k's model is the base with its disturbance seeds
/// replaced by [`run_seeds`]`(seed, k, …)`.
#[derive(Debug, Clone)]
pub struct Ensemble {
    /// The base scenario's name (run k is called `{name}-run{k}`).
    pub name: String,
    /// The ensemble seed S.
    pub seed: u64,
    /// The number of `[[base.disturbance]]` tables.
    pub disturbances: usize,
    /// The number of output samples of every run.
    pub samples: usize,
    spec: Scenario,
}

/// One finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleRun {
    /// The disturbance seeds of this run.
    pub seeds: Vec<u64>,
    /// `ender_dx`, `ender_dy` at every output sample (m).
    pub dx: Vec<f64>,
    pub dy: Vec<f64>,
    /// The [`METRICS`] of this run.
    pub metrics: [f64; 10],
    /// One-sided Welch PSD of `ender_dy` (m²/Hz) at [`psd_frequencies`].
    pub psd: Vec<f64>,
}

impl Ensemble {
    /// The ensemble of `model` with seed `seed`. A scenario without disturbances gives an
    /// ensemble of identical runs ([`Ensemble::varies`] is false; warn with [`IDENTICAL_RUNS`]).
    pub fn new(model: &Model, seed: u64) -> Ensemble {
        let spec = model.to_scenario();
        let disturbances = spec.base.as_ref().map_or(0, |b| b.disturbances.len());
        Ensemble {
            name: model.name.clone(),
            seed,
            disturbances,
            samples: model.sample_count(),
            spec,
        }
    }

    /// Whether the runs differ: the scenario has at least one `[[base.disturbance]]`.
    pub fn varies(&self) -> bool {
        self.disturbances > 0
    }

    /// Whether `runs` runs fit in [`MAX_STORED`] stored values.
    pub fn fits(&self, runs: usize) -> bool {
        runs.saturating_mul(self.samples).saturating_mul(2) <= MAX_STORED
    }

    /// The seeds and model of run `k`.
    pub fn model(&self, k: usize) -> Result<(Vec<u64>, Model), ModelError> {
        let seeds = run_seeds(self.seed, k as u64, self.disturbances);
        let mut s = self.spec.clone();
        if let Some(b) = &mut s.base {
            for (d, &sd) in b.disturbances.iter_mut().zip(&seeds) {
                d.seed = sd;
            }
        }
        let mut m = Model::new(&s)?;
        m.name = format!("{}-run{k}", self.name);
        Ok((seeds, m))
    }

    /// Simulate run `k` (ender output) and compute its metrics and PSD; `progress` is the
    /// simulation's progress callback (false stops it: [`RunError::Cancelled`]).
    pub fn run(
        &self,
        k: usize,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<EnsembleRun, RunError> {
        let (seeds, m) = self.model(k).map_err(RunError::Model)?;
        let sim = spacearm::simulate_with(
            &m,
            &spacearm::SimOptions {
                output: spacearm::Output::Ender,
            },
            progress,
        );
        let sim = match sim {
            Ok(sim) => sim,
            Err(SimError::Cancelled { .. }) => return Err(RunError::Cancelled),
            Err(e) => return Err(RunError::Simulation(e)),
        };
        let column = |name: &str| -> Result<Vec<f64>, RunError> {
            crate::summary::column(&sim.trajectory, name)
                .map(<[f64]>::to_vec)
                .map_err(RunError::Study)
        };
        let (dx, dy) = (column("ender_dx")?, column("ender_dy")?);
        let mut metrics = [0.0; 10];
        for (cells, x) in metrics.chunks_mut(5).zip([&dx, &dy]) {
            let s = signal_metrics(x, m.output_rate, &m.analysis).map_err(RunError::Study)?;
            cells.copy_from_slice(&s.csv_cells());
        }
        let psd = spacearm_signal::welch(&dy, m.output_rate, &welch_options(&m, dy.len()))
            .map_err(|error| {
                RunError::Study(StudyError::Psd {
                    signal: "ender_dy".into(),
                    error,
                })
            })?
            .psd;
        Ok(EnsembleRun {
            seeds,
            dx,
            dy,
            metrics,
            psd,
        })
    }
}

/// The Welch settings of an ensemble's PSD for a record of `samples` samples.
pub fn welch_options(model: &Model, samples: usize) -> spacearm_signal::WelchOptions {
    let seg = ((2.0 * model.output_rate).round() as usize).clamp(2, samples.max(2));
    spacearm_signal::WelchOptions::new(seg)
}

/// The frequencies (Hz) of the ensemble's PSD.
pub fn psd_frequencies(model: &Model, samples: usize) -> Vec<f64> {
    let o = welch_options(model, samples);
    spacearm_signal::one_sided_frequencies(o.nfft.unwrap_or(o.segment_len), model.output_rate)
}

/// The mean over runs of each run's PSD, bin by bin (summed in run order).
pub fn mean_psd(runs: &[EnsembleRun]) -> Vec<f64> {
    let bins = runs.first().map_or(0, |r| r.psd.len());
    (0..bins)
        .map(|k| runs.iter().map(|r| r.psd[k]).sum::<f64>() / runs.len() as f64)
        .collect()
}

/// The column names of the band table: `t`, then `{signal}_{statistic}`.
pub fn band_columns() -> Vec<String> {
    let mut c = vec!["t".to_string()];
    for s in SIGNALS {
        for q in STATISTICS {
            c.push(format!("{s}_{q}"));
        }
    }
    c
}

/// The column names of the runs table for `disturbances` seeds.
pub fn runs_columns(disturbances: usize) -> Vec<String> {
    let mut c = vec!["run".to_string()];
    c.extend((0..disturbances).map(|j| format!("seed{j}")));
    c.extend(METRICS.iter().map(|m| m.to_string()));
    c
}

/// The statistics of sample `k` over the runs: for `ender_dx` then `ender_dy`, the mean, the
/// sample standard deviation (n−1; 0 for one run) and the 5, 50 and 95 % percentiles.
/// `scratch` holds one value per run.
pub fn band_row(runs: &[EnsembleRun], k: usize, scratch: &mut Vec<f64>) -> [f64; 10] {
    let n = runs.len() as f64;
    let mut out = [0.0; 10];
    scratch.resize(runs.len(), 0.0);
    for (pick, cells) in out.chunks_mut(5).enumerate() {
        for (c, r) in scratch.iter_mut().zip(runs) {
            *c = if pick == 0 { r.dx[k] } else { r.dy[k] };
        }
        let mean = scratch.iter().sum::<f64>() / n;
        let var = if runs.len() > 1 {
            scratch.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        scratch.sort_by(f64::total_cmp);
        cells.copy_from_slice(&[
            mean,
            var.sqrt(),
            percentile(scratch, 5.0),
            percentile(scratch, 50.0),
            percentile(scratch, 95.0),
        ]);
    }
    out
}

/// [`band_row`] at every sample.
pub fn band(runs: &[EnsembleRun], samples: usize) -> Vec<[f64; 10]> {
    let mut scratch = Vec::with_capacity(runs.len());
    (0..samples)
        .map(|k| band_row(runs, k, &mut scratch))
        .collect()
}

/// The p-th percentile of sorted data, linear between order statistics.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * p / 100.0;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + frac * (sorted[hi] - sorted[lo])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_linearly_like_numpy() {
        // numpy.percentile([1, 2, 3, 4], [0, 5, 50, 95, 100]) = [1, 1.15, 2.5, 3.85, 4]
        let x = [1.0, 2.0, 3.0, 4.0];
        for (p, want) in [
            (0.0, 1.0),
            (5.0, 1.15),
            (50.0, 2.5),
            (95.0, 3.85),
            (100.0, 4.0),
        ] {
            assert!((percentile(&x, p) - want).abs() < 1e-12, "p{p}");
        }
        assert!(percentile(&[], 50.0).is_nan());
    }

    #[test]
    fn run_seeds_are_distinct_and_fit_a_toml_integer() {
        let a = run_seeds(1, 0, 3);
        let b = run_seeds(1, 1, 3);
        assert_eq!(a, run_seeds(1, 0, 3));
        assert_ne!(a, b);
        assert!(a.iter().chain(&b).all(|&s| s <= i64::MAX as u64));
    }

    fn run_of(dx: Vec<f64>, dy: Vec<f64>) -> EnsembleRun {
        EnsembleRun {
            seeds: vec![],
            dx,
            dy,
            metrics: [0.0; 10],
            psd: vec![],
        }
    }

    #[test]
    fn band_rows_are_the_sample_statistics_over_runs() {
        // dy at one sample over four runs: 1, 2, 3, 4 → mean 2.5, std sqrt(5/3)
        let runs: Vec<EnsembleRun> = (1..=4)
            .map(|i| run_of(vec![0.0], vec![f64::from(i)]))
            .collect();
        let row = band_row(&runs, 0, &mut Vec::new());
        assert_eq!(&row[..5], &[0.0; 5]);
        assert_eq!(row[5], 2.5);
        assert!((row[6] - (5.0_f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((row[7] - 1.15).abs() < 1e-12 && row[8] == 2.5 && (row[9] - 3.85).abs() < 1e-12);
        // one run: no spread
        assert_eq!(band_row(&runs[..1], 0, &mut Vec::new())[6], 0.0);
        assert_eq!(band_columns().len(), 11);
        assert_eq!(runs_columns(2)[..3], ["run", "seed0", "seed1"]);
    }
}
