//! `spacearm.Result`: the sampled output of one simulation, as NumPy arrays.
//!
//! Each column moves from the core's `Vec<f64>` into a NumPy array without a copy, once, when
//! the result is made; the arrays are read-only and shared by `r[name]`, `r.t` and
//! `r.to_dict()` (take `.copy()` to change one).

use numpy::PyArray1;
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use spacearm::simulate::CaptureRecord;
use spacearm::{Output, Simulation, SolverStats};

/// The sampled output of `Scenario.simulate()`: one float64 array per column, all of
/// `len(result)` samples at t = k/output_rate. Column names and units are those of
/// `timeseries.csv` (docs/scenario.md).
#[pyclass(name = "Result", module = "spacearm", frozen)]
pub struct SimResult {
    name: String,
    output: &'static str,
    names: Vec<String>,
    arrays: Vec<Py<PyArray1<f64>>>,
    samples: usize,
    stats: SolverStats,
    captures: Vec<CaptureRecord>,
}

impl SimResult {
    /// Move the simulation's columns into read-only NumPy arrays.
    pub fn new(py: Python<'_>, name: &str, output: Output, sim: Simulation) -> PyResult<Self> {
        let samples = sim.trajectory.len();
        let names = sim.trajectory.names;
        let mut arrays = Vec::with_capacity(names.len());
        for column in sim.trajectory.columns {
            let a = PyArray1::from_vec(py, column);
            a.getattr("flags")?.setattr("writeable", false)?;
            arrays.push(a.unbind());
        }
        Ok(SimResult {
            name: name.into(),
            output: match output {
                Output::Full => "full",
                Output::Ender => "ender",
            },
            names,
            arrays,
            samples,
            stats: sim.stats,
            captures: sim.captures,
        })
    }
}

#[pymethods]
impl SimResult {
    /// The sample times t (s), a float64 array (the column `t`).
    #[getter]
    fn t(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.arrays[0].clone_ref(py)
    }

    /// The column names, in order (`t` first).
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.names.clone()
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The output it was simulated with: "full" or "ender".
    #[getter]
    fn output(&self) -> &'static str {
        self.output
    }

    /// Solver statistics summed over the event-free segments: a dict with `accepted_steps`,
    /// `rejected_steps`, `function_evaluations` and `segments`.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("accepted_steps", self.stats.accepted_steps)?;
        d.set_item("rejected_steps", self.stats.rejected_steps)?;
        d.set_item("function_evaluations", self.stats.function_evaluations)?;
        d.set_item("segments", self.stats.segments)?;
        Ok(d)
    }

    /// One dict per capture, in time order: `time` (s), `rates_before`, `rates_after` (rad/s,
    /// lists of N), `kinetic_before`, `kinetic_after` (J, relative to the base) and
    /// `target_impulse` (N·s, [x, y], world frame; zero for a rate-continuous capture).
    #[getter]
    fn captures<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for c in &self.captures {
            let d = PyDict::new(py);
            d.set_item("time", c.time)?;
            d.set_item("rates_before", &c.rates_before)?;
            d.set_item("rates_after", &c.rates_after)?;
            d.set_item("kinetic_before", c.kinetic_before)?;
            d.set_item("kinetic_after", c.kinetic_after)?;
            d.set_item("target_impulse", c.target_impulse.to_vec())?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// Every column by name: {name: float64 array}, in column order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (n, a) in self.names.iter().zip(&self.arrays) {
            d.set_item(n, a.bind(py))?;
        }
        Ok(d)
    }

    /// The column `name` as a read-only float64 array; `KeyError` if there is none.
    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyArray1<f64>>> {
        match self.names.iter().position(|n| n == name) {
            Some(i) => Ok(self.arrays[i].clone_ref(py)),
            None => Err(PyKeyError::new_err(format!(
                "no column {name:?} in this {} output (see Result.columns)",
                self.output
            ))),
        }
    }

    fn __contains__(&self, name: &str) -> bool {
        self.names.iter().any(|n| n == name)
    }

    /// The number of samples.
    fn __len__(&self) -> usize {
        self.samples
    }

    fn __repr__(&self) -> String {
        format!(
            "<spacearm.Result {:?}: {} samples × {} columns ({})>",
            self.name,
            self.samples,
            self.names.len(),
            self.output
        )
    }
}
