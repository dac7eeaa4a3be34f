//! Monte Carlo ensembles over a scenario's random base disturbances (`spacearm ensemble`,
//! Python's `spacearm.ensemble`).
//!
//! Run k (0-based) replaces the seed of every `[[base.disturbance]]` j of the scenario by the
//! j-th 64-bit draw (shifted right by one bit, since a scenario's seed is a TOML integer) of
//! ChaCha8 seeded with S on stream k ([`run_seeds`]), so each run is independent of the
//! others, of the thread or machine that runs it and of the number of runs. The runs
//! ([`EnsembleRun`]) are reduced as they come, in run order ([`Reduction`]), so the result is
//! the same for any number of threads or workers, and the memory does not grow with the
//! number of runs.
//!
//! | output          | columns                                                              |
//! |-----------------|----------------------------------------------------------------------|
//! | band (`ensemble.csv`) | [`band_columns`]: `t`, then per signal mean, std (n−1), p05, p50, p95 |
//! | runs (`runs.csv`)     | [`runs_columns`]: `run`, `seed0…`, the five metrics of each signal |
//! | PSD (`psd.csv`)       | [`PSD_COLUMNS`]: the run-averaged one-sided Welch PSD of `ender_dy` |
//!
//! Mean: the sum in run order over n. Standard deviation: two-pass over the held values while
//! the percentiles are exact, Welford's update in run order beyond. Percentiles: exact — linear
//! interpolation between order statistics (NumPy's default, "linear") — while runs × samples ≤
//! [`EXACT_VALUES`] (or at most 9 runs); beyond, the P² estimates of [`crate::quantile`]
//! started from the first [`exact_limit`] runs (their accuracy: docs/ensembles-and-sweeps.md).
//! Welch: Hann, 2 s segments (or the whole record if shorter), 50 % overlap, mean removed.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use spacearm::scenario::Scenario;
use spacearm::{Model, ModelError, SimError};

use crate::StudyError;
use crate::quantile::P2Bank;
use crate::summary::signal_metrics;

/// Largest number of values a [`Reduction`] may hold ([`held_values`]), about 2 GB of f64.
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

    /// Whether the reduction of `runs` runs fits in [`MAX_STORED`] values ([`held_values`]:
    /// bounded by the samples whatever the number of runs).
    pub fn fits(&self, runs: usize) -> bool {
        held_values(self.samples, runs) <= MAX_STORED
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

/// The runs of an ensemble reduced as they come, in run order: per output sample and signal
/// the sum, Welford's mean and M2, and the percentiles — exact (the values held) while at most
/// [`Reduction::exact_limit`] runs have come, then estimated by P² ([`crate::quantile`]),
/// started from the held values, which are then dropped — and the sum of the runs' PSDs. Its
/// memory depends on the number of samples, not on the number of runs; the result depends only
/// on the runs and their order.
#[derive(Debug, Clone)]
pub struct Reduction {
    samples: usize,
    limit: usize,
    /// The runs pushed, n.
    count: usize,
    /// Σ x per stream (stream s < samples: `ender_dx[s]`, then `ender_dy`), in run order.
    sum: Vec<f64>,
    /// Welford's running mean and M2 = Σ (x − mean)² per stream.
    mean: Vec<f64>,
    m2: Vec<f64>,
    /// The values of the first runs (run r's streams at r·2·samples…) until P² starts.
    held: Vec<f64>,
    p2: Option<P2Bank>,
    /// Σ PSD per bin, in run order.
    psd_sum: Vec<f64>,
}

/// The values per signal held exactly for the percentiles: an ensemble of R runs of S samples
/// has exact percentiles when R·S ≤ this (or R ≤ 9), P² estimates beyond.
pub const EXACT_VALUES: usize = 1 << 21;

/// The f64-sized values per sample and signal of the streaming state: sum, mean, M2, and
/// P²'s nine heights and nine 4-byte positions.
const STREAM_VALUES: usize = 3 + crate::quantile::MARKERS * 3 / 2;

/// The percentiles of the band (%).
const BAND_PERCENTILES: [f64; 3] = [5.0, 50.0, 95.0];

impl Reduction {
    /// An empty reduction of runs of `samples` samples, expecting `runs` runs (for the
    /// allocation only), with the default [`EXACT_VALUES`].
    pub fn new(samples: usize, runs: usize) -> Reduction {
        Reduction::with_exact_limit(samples, runs, exact_limit(samples))
    }

    /// As [`Reduction::new`] with exact percentiles up to `limit` runs (at least 9), P² beyond.
    pub fn with_exact_limit(samples: usize, runs: usize, limit: usize) -> Reduction {
        let limit = limit.max(crate::quantile::MARKERS);
        let streams = 2 * samples;
        Reduction {
            samples,
            limit,
            count: 0,
            sum: vec![0.0; streams],
            mean: vec![0.0; streams],
            m2: vec![0.0; streams],
            held: Vec::with_capacity(streams * runs.min(limit)),
            p2: None,
            psd_sum: Vec::new(),
        }
    }

    /// The number of runs whose percentiles are exact.
    pub fn exact_limit(&self) -> usize {
        self.limit
    }

    /// The number of runs pushed.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Whether the percentiles are exact (at most [`Reduction::exact_limit`] runs so far).
    pub fn is_exact(&self) -> bool {
        self.p2.is_none()
    }

    /// Add the next run in run order.
    ///
    /// # Panics
    /// If its signals do not have `samples` samples or its PSD has another length than the
    /// first run's (a bug of the caller).
    pub fn push(&mut self, run: &EnsembleRun) {
        assert!(run.dx.len() == self.samples && run.dy.len() == self.samples);
        self.count += 1;
        let n = self.count as f64;
        let values = run.dx.iter().chain(&run.dy);
        for (((&x, sum), mean), m2) in values
            .zip(&mut self.sum)
            .zip(&mut self.mean)
            .zip(&mut self.m2)
        {
            // Welford: δ = x − mean, mean += δ/n, M2 += δ·(x − mean)
            *sum += x;
            let delta = x - *mean;
            *mean += delta / n;
            *m2 += delta * (x - *mean);
        }
        if self.count == 1 {
            self.psd_sum = run.psd.clone();
        } else {
            assert_eq!(run.psd.len(), self.psd_sum.len());
            for (a, &b) in self.psd_sum.iter_mut().zip(&run.psd) {
                *a += b;
            }
        }
        if self.count <= self.limit {
            self.held.extend(run.dx.iter().chain(&run.dy));
            return;
        }
        if self.p2.is_none() {
            self.start_p2();
        }
        let p2 = self.p2.as_mut().expect("started");
        let mut x = Vec::with_capacity(2 * self.samples);
        x.extend(run.dx.iter().chain(&run.dy));
        p2.push(&x);
    }

    /// Start P² from the held runs and drop them.
    fn start_p2(&mut self) {
        let streams = 2 * self.samples;
        let held = std::mem::take(&mut self.held);
        let runs = held.len() / streams.max(1);
        let p = BAND_PERCENTILES.map(|p| p / 100.0);
        self.p2 = Some(P2Bank::from_values(p, streams, runs, |s, column| {
            for (r, c) in column.iter_mut().enumerate() {
                *c = held[r * streams + s];
            }
        }));
    }

    /// The statistics of sample `k`: for `ender_dx` then `ender_dy`, the mean, the sample
    /// standard deviation (n−1; 0 for one run) and the 5, 50 and 95 % percentiles. `scratch`
    /// holds one value per run (exact percentiles only).
    pub fn row(&self, k: usize, scratch: &mut Vec<f64>) -> [f64; 10] {
        let mut out = [0.0; 10];
        for (signal, cells) in out.chunks_mut(5).enumerate() {
            cells.copy_from_slice(&self.stream_statistics(signal * self.samples + k, scratch));
        }
        out
    }

    /// Mean, std, p05, p50, p95 of one stream.
    fn stream_statistics(&self, s: usize, scratch: &mut Vec<f64>) -> [f64; 5] {
        let n = self.count as f64;
        let mean = self.sum[s] / n;
        if let Some(p2) = &self.p2 {
            let std = (self.m2[s] / (n - 1.0)).sqrt();
            let [a, b, c] = p2.quantiles(s);
            return [mean, std, a, b, c];
        }
        // exact: the held values, two-pass variance
        let streams = 2 * self.samples;
        scratch.clear();
        scratch.extend((0..self.count).map(|r| self.held[r * streams + s]));
        let var = if self.count > 1 {
            scratch.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        scratch.sort_by(f64::total_cmp);
        let [a, b, c] = BAND_PERCENTILES.map(|p| percentile(scratch, p));
        [mean, var.sqrt(), a, b, c]
    }

    /// [`Reduction::row`] at every sample.
    pub fn band(&self) -> Vec<[f64; 10]> {
        let mut scratch = Vec::with_capacity(self.count.min(self.limit));
        (0..self.samples)
            .map(|k| self.row(k, &mut scratch))
            .collect()
    }

    /// The mean over the runs of each run's PSD, bin by bin (summed in run order).
    pub fn mean_psd(&self) -> Vec<f64> {
        let n = self.count as f64;
        self.psd_sum.iter().map(|s| s / n).collect()
    }
}

/// The number of runs whose percentiles are held exactly for `samples` samples per run.
pub fn exact_limit(samples: usize) -> usize {
    (EXACT_VALUES / samples.max(1)).max(crate::quantile::MARKERS)
}

/// The values (8-byte equivalents) a [`Reduction`] of `runs` runs of `samples` samples holds
/// at its peak: the held runs, and the streaming state once P² starts.
pub fn held_values(samples: usize, runs: usize) -> usize {
    let limit = exact_limit(samples);
    let streams = 2 * samples;
    let p2 = if runs > limit { STREAM_VALUES } else { 3 };
    streams.saturating_mul(runs.min(limit) + p2)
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
        let mut red = Reduction::new(1, 4);
        for i in 1..=4 {
            red.push(&run_of(vec![0.0], vec![f64::from(i)]));
        }
        assert!(red.is_exact() && red.count() == 4);
        let row = red.row(0, &mut Vec::new());
        assert_eq!(&row[..5], &[0.0; 5]);
        assert_eq!(row[5], 2.5);
        assert!((row[6] - (5.0_f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((row[7] - 1.15).abs() < 1e-12 && row[8] == 2.5 && (row[9] - 3.85).abs() < 1e-12);
        // one run: no spread
        let mut one = Reduction::new(1, 1);
        one.push(&run_of(vec![0.0], vec![1.0]));
        assert_eq!(one.row(0, &mut Vec::new())[6], 0.0);
        assert_eq!(band_columns().len(), 11);
        assert_eq!(runs_columns(2)[..3], ["run", "seed0", "seed1"]);
    }

    /// `runs` synthetic runs of `samples` samples: sample k of run r is a draw of a
    /// distribution that changes with k (normal, skewed, and their mixture).
    fn synthetic(runs: usize, samples: usize) -> Vec<EnsembleRun> {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut u = move || ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
        (0..runs)
            .map(|_| {
                let mut draw = |k: usize| {
                    let (a, b) = (u(), u());
                    let normal = (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos();
                    match k % 3 {
                        0 => 1e-3 * normal,
                        1 => -2e-4 * a.ln(),
                        _ => 1e-3 * (normal + if b < 0.3 { 4.0 } else { 0.0 }),
                    }
                };
                let dx = (0..samples).map(&mut draw).collect();
                let dy = (0..samples).map(&mut draw).collect();
                let mut r = run_of(dx, dy);
                r.psd = vec![u(), u()];
                r
            })
            .collect()
    }

    #[test]
    fn streaming_band_is_within_a_percent_of_the_exact_ranks_and_the_mean_is_the_same() {
        // 3000 runs of 30 samples: exact (every run held) against P² started from 100 runs
        let runs = synthetic(3000, 30);
        let (mut exact, mut p2) = (
            Reduction::with_exact_limit(30, 3000, 3000),
            Reduction::with_exact_limit(30, 3000, 100),
        );
        for r in &runs {
            exact.push(r);
            p2.push(r);
        }
        assert!(exact.is_exact() && !p2.is_exact());
        assert_eq!(exact.mean_psd(), p2.mean_psd());
        let mut worst = 0.0_f64;
        for (k, (e, s)) in exact.band().iter().zip(p2.band()).enumerate() {
            for signal in 0..2 {
                let mut v: Vec<f64> = runs
                    .iter()
                    .map(|r| if signal == 0 { r.dx[k] } else { r.dy[k] })
                    .collect();
                v.sort_by(f64::total_cmp);
                let c = 5 * signal;
                // the mean is the same sum; Welford's std agrees with the two-pass one
                assert_eq!(e[c], s[c]);
                assert!((e[c + 1] - s[c + 1]).abs() <= 1e-12 * e[c + 1], "{k}");
                for (j, p) in [0.05, 0.5, 0.95].into_iter().enumerate() {
                    let rank = v.partition_point(|&x| x < s[c + 2 + j]) as f64 / v.len() as f64;
                    worst = worst.max((rank - p).abs());
                }
            }
        }
        eprintln!("worst rank error of the P² band: {worst:.4}");
        assert!(worst < 0.01, "{worst}");
    }

    #[test]
    fn the_reduction_holds_at_most_the_exact_runs_whatever_the_count() {
        let samples = 8001;
        let limit = exact_limit(samples);
        assert_eq!(limit, EXACT_VALUES / samples);
        let (a, b) = (
            held_values(samples, limit + 1),
            held_values(samples, 1_000_000),
        );
        assert_eq!(a, b);
        assert!(a < 2 * samples * (limit + 20));
        // P² started: the held runs are dropped
        let runs = synthetic(12, 3);
        let mut red = Reduction::with_exact_limit(3, 12, 9);
        for r in &runs {
            red.push(r);
        }
        assert!(!red.is_exact() && red.held.capacity() == 0);
    }
}
