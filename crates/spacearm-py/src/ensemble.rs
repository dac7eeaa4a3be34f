//! `spacearm.ensemble`'s native part: [`spacearm_study::ensemble`] (the code of
//! `spacearm ensemble`) run on Rust threads or in chunks on Dask workers.
//!
//! `EnsemblePlan(scenario, runs, seed)` checks the ensemble; `plan.run(start, stop, jobs)`
//! simulates runs start..stop and returns an `EnsembleChunk` (picklable: its runs as raw
//! little-endian bytes, exact); `plan.finish(chunks)` puts the chunks in run order and reduces
//! them — band statistics and the averaged PSD — in Rust, as the CLI does.

use std::sync::Arc;

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};

use spacearm::Model;
use spacearm_study::ensemble::{self, Ensemble, EnsembleRun, RunError};
use spacearm_study::runner::TaskError;

use crate::errors::run_failed;
use crate::pool::{self, PoolStop};
use crate::scenario::PyScenario;

/// The plan of an ensemble (see `spacearm.ensemble`). Pickles as (scenario, runs, seed).
#[pyclass(name = "EnsemblePlan", module = "spacearm", frozen)]
pub struct EnsemblePlan {
    scenario: Py<PyScenario>,
    model: Arc<Model>,
    ensemble: Ensemble,
    runs: usize,
}

/// Runs `start..start + runs.len()` of an ensemble, finished.
#[pyclass(name = "EnsembleChunk", module = "spacearm", frozen)]
pub struct EnsembleChunk {
    start: usize,
    runs: Vec<EnsembleRun>,
}

#[pymethods]
impl EnsemblePlan {
    /// Check an ensemble of `runs` runs of `scenario` with seed `seed` (as `spacearm
    /// ensemble --runs --seed`): its statistics hold at most 2.5e8 values (a bound on the
    /// samples per run, whatever the runs). Raises `ScenarioError`.
    #[new]
    fn new(py: Python<'_>, scenario: Py<PyScenario>, runs: usize, seed: u64) -> PyResult<Self> {
        let model = scenario.get().model.clone();
        let err = |m: String| crate::errors::value_error(py, &model.name, "", m);
        let ensemble = Ensemble::new(&model, seed);
        if runs == 0 {
            return Err(err("runs must be at least 1".into()));
        }
        if !ensemble.fits(runs) {
            return Err(err(format!(
                "{} samples per run are too many for an ensemble's statistics ({} values to hold, at most {}); use a lower output_rate or a shorter duration",
                ensemble.samples,
                ensemble::held_values(ensemble.samples, runs),
                ensemble::MAX_STORED
            )));
        }
        ensemble.model(0).map_err(|e| err(format!("run 0: {e}")))?;
        Ok(EnsemblePlan {
            scenario,
            model,
            ensemble,
            runs,
        })
    }

    /// The number of runs.
    /// Whether the runs differ (the scenario has a `[[base.disturbance]]`).
    #[getter]
    fn varies(&self) -> bool {
        self.ensemble.varies()
    }

    /// The warning for an ensemble of identical runs.
    #[classattr]
    const IDENTICAL_RUNS: &'static str = ensemble::IDENTICAL_RUNS;

    #[getter]
    fn runs(&self) -> usize {
        self.runs
    }

    /// The ensemble seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.ensemble.seed
    }

    /// The scenario.
    #[getter]
    fn scenario(&self, py: Python<'_>) -> Py<PyScenario> {
        self.scenario.clone_ref(py)
    }

    /// Simulate runs `start..stop` on `jobs` threads (default: the available cores), the GIL
    /// released. Raises `SimulationError` naming the first run that failed, and
    /// `KeyboardInterrupt` on Ctrl-C (the runs under way stop).
    #[pyo3(signature = (start, stop, jobs = None))]
    fn run(
        &self,
        py: Python<'_>,
        start: usize,
        stop: usize,
        jobs: Option<usize>,
    ) -> PyResult<EnsembleChunk> {
        let stop = stop.min(self.runs);
        let n = stop.saturating_sub(start);
        let ens = &self.ensemble;
        let runs = pool::run(py, n, jobs, n, |i, progress| {
            ens.run(start + i, progress).map_err(|e| match e {
                RunError::Cancelled => TaskError::Cancelled,
                e => TaskError::Failed(e),
            })
        });
        match runs {
            Ok(runs) => Ok(EnsembleChunk { start, runs }),
            Err(PoolStop::Interrupted(e)) => Err(e),
            Err(PoolStop::Failed { index, error }) => Err(match error {
                RunError::Simulation(e) => run_failed(py, &e, &self.model.name, start + index),
                other => PyValueError::new_err(format!(
                    "{}: run {}: {other}",
                    self.model.name,
                    start + index
                )),
            }),
            Err(PoolStop::Panicked { index, message }) => {
                Err(pool::panicked(&format!("run {}", start + index), &message))
            }
        }
    }

    /// Put `chunks` in run order (they must cover 0..runs once) and reduce them as `spacearm
    /// ensemble` does: `(runs, band, psd)`, each a pair (column names, {name: array}) of the
    /// columns of `runs.csv`, `ensemble.csv` and `psd.csv`.
    fn finish<'py>(
        &self,
        py: Python<'py>,
        chunks: Vec<PyRef<'py, EnsembleChunk>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let mut order: Vec<&EnsembleChunk> = chunks.iter().map(|c| &**c).collect();
        order.sort_by_key(|c| c.start);
        let mut runs: Vec<EnsembleRun> = Vec::with_capacity(self.runs);
        for c in order {
            if c.start != runs.len() {
                return Err(PyValueError::new_err(format!(
                    "the chunks do not cover the runs: one starts at {} after {} runs",
                    c.start,
                    runs.len()
                )));
            }
            runs.extend(c.runs.iter().cloned());
        }
        if runs.len() != self.runs {
            return Err(PyValueError::new_err(format!(
                "the chunks hold {} runs of {}",
                runs.len(),
                self.runs
            )));
        }
        let samples = self.ensemble.samples;
        // the reduction of the CLI: band statistics per sample and the mean PSD, in run order
        let (band, mean_psd) = py.detach(|| {
            let mut red = ensemble::Reduction::new(samples, runs.len());
            runs.iter().for_each(|r| red.push(r));
            (red.band(), red.mean_psd())
        });
        let array = |v: Vec<f64>| PyArray1::from_vec(py, v).into_any();

        // runs.csv: run, seed0…, the metrics
        let run_cols = ensemble::runs_columns(self.ensemble.disturbances);
        let runs_d = PyDict::new(py);
        runs_d.set_item(
            &run_cols[0],
            PyArray1::from_vec(py, (0..runs.len() as i64).collect()),
        )?;
        for j in 0..self.ensemble.disturbances {
            let seeds: Vec<i64> = runs.iter().map(|r| r.seeds[j] as i64).collect();
            runs_d.set_item(&run_cols[1 + j], PyArray1::from_vec(py, seeds))?;
        }
        for (m, name) in run_cols[1 + self.ensemble.disturbances..]
            .iter()
            .enumerate()
        {
            runs_d.set_item(name, array(runs.iter().map(|r| r.metrics[m]).collect()))?;
        }

        // ensemble.csv: t, then the statistics
        let band_cols = ensemble::band_columns();
        let band_d = PyDict::new(py);
        band_d.set_item(&band_cols[0], array(self.model.sample_times()))?;
        for (q, name) in band_cols[1..].iter().enumerate() {
            band_d.set_item(name, array(band.iter().map(|row| row[q]).collect()))?;
        }

        // psd.csv
        let psd_d = PyDict::new(py);
        psd_d.set_item(
            ensemble::PSD_COLUMNS[0],
            array(ensemble::psd_frequencies(&self.model, samples)),
        )?;
        psd_d.set_item(ensemble::PSD_COLUMNS[1], array(mean_psd))?;

        let pair = |cols: Vec<String>, d: Bound<'py, PyDict>| -> PyResult<Bound<'py, PyTuple>> {
            PyTuple::new(py, [cols.into_pyobject(py)?.into_any(), d.into_any()])
        };
        PyTuple::new(
            py,
            [
                pair(run_cols, runs_d)?,
                pair(band_cols, band_d)?,
                pair(ensemble::PSD_COLUMNS.map(String::from).to_vec(), psd_d)?,
            ],
        )
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("spacearm")?.getattr("_restore_ensemble_plan")?;
        let args =
            (self.scenario.clone_ref(py), self.runs, self.ensemble.seed).into_pyobject(py)?;
        PyTuple::new(py, [restore, args.into_any()])
    }
}

/// Little-endian words of a chunk: start, count, seeds per run, samples, PSD bins, then per
/// run its seeds, its 10 metrics, dx, dy and its PSD.
fn encode(c: &EnsembleChunk) -> Vec<u8> {
    let first = c.runs.first();
    let (ns, samples, bins) = first.map_or((0, 0, 0), |r| (r.seeds.len(), r.dx.len(), r.psd.len()));
    let mut out = Vec::with_capacity(8 * (5 + c.runs.len() * (ns + 10 + 2 * samples + bins)));
    for w in [c.start, c.runs.len(), ns, samples, bins] {
        out.extend_from_slice(&(w as u64).to_le_bytes());
    }
    for r in &c.runs {
        r.seeds
            .iter()
            .for_each(|s| out.extend_from_slice(&s.to_le_bytes()));
        for x in r.metrics.iter().chain(&r.dx).chain(&r.dy).chain(&r.psd) {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    out
}

fn decode(bytes: &[u8]) -> Option<EnsembleChunk> {
    let mut words = bytes.chunks_exact(8).map(|w| {
        let mut b = [0u8; 8];
        b.copy_from_slice(w);
        b
    });
    let mut word = || words.next().map(u64::from_le_bytes);
    let (start, count, ns, samples, bins) = (word()?, word()?, word()?, word()?, word()?);
    let mut runs = Vec::with_capacity(count as usize);
    for _ in 0..count {
        let seeds = (0..ns).map(|_| word()).collect::<Option<Vec<u64>>>()?;
        let mut floats = |n: u64| {
            (0..n)
                .map(|_| word().map(f64::from_bits))
                .collect::<Option<Vec<f64>>>()
        };
        let m = floats(10)?;
        let (dx, dy, psd) = (floats(samples)?, floats(samples)?, floats(bins)?);
        let mut metrics = [0.0; 10];
        metrics.copy_from_slice(&m);
        runs.push(EnsembleRun {
            seeds,
            dx,
            dy,
            metrics,
            psd,
        });
    }
    Some(EnsembleChunk {
        start: start as usize,
        runs,
    })
}

#[pymethods]
impl EnsembleChunk {
    /// The first run index.
    #[getter]
    fn start(&self) -> usize {
        self.start
    }

    fn __len__(&self) -> usize {
        self.runs.len()
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("spacearm")?.getattr("_restore_ensemble_chunk")?;
        let bytes = PyBytes::new(py, &encode(self));
        PyTuple::new(py, [restore, PyTuple::new(py, [bytes])?.into_any()])
    }

    /// The inverse of `__reduce__`.
    #[staticmethod]
    fn _restore(bytes: &[u8]) -> PyResult<EnsembleChunk> {
        decode(bytes).ok_or_else(|| PyValueError::new_err("a truncated EnsembleChunk pickle"))
    }
}
