//! `spacearm.Result`: the sampled output of one simulation, as NumPy arrays.
//!
//! Each column moves from the core's `Vec<f64>` into a NumPy array without a copy, once, when
//! the result is made; the arrays are read-only and shared by `r[name]`, `r.t`, `r.to_dict()`
//! and `r.to_pandas()` (take `.copy()` to change one). `metrics()` and `summary()` are
//! `spacearm_study::summary`'s, the code that writes `summary.json`.

use std::sync::Arc;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use spacearm::CaptureRecord;
use spacearm::{Model, Output, Simulation, SolverStats, Trajectory};

use crate::convert::serialize_to_py;

/// The sampled output of `Scenario.simulate()`: one float64 array per column, all of
/// `len(result)` samples at t = k/output_rate. Column names and units are those of
/// `timeseries.csv` (docs/scenario.md). A read-only mapping {column: array}; pickles.
/// Users see it inside `spacearm.Result`, a `dict` subclass made in Python (an abi3 module
/// cannot subclass `dict`), so that `pd.DataFrame(r)` works.
#[pyclass(name = "NativeResult", module = "spacearm._native", frozen, mapping)]
pub struct SimResult {
    model: Arc<Model>,
    output: Output,
    names: Vec<String>,
    arrays: Vec<Py<PyArray1<f64>>>,
    samples: usize,
    stats: SolverStats,
    captures: Vec<CaptureRecord>,
    wall_time_s: f64,
}

fn output_name(output: &Output) -> &'static str {
    match output {
        Output::Full => "full",
        Output::Ender => "ender",
        Output::Columns(_) => "columns",
    }
}

/// A read-only NumPy array owning `column`.
fn frozen_array(py: Python<'_>, column: Vec<f64>) -> PyResult<Py<PyArray1<f64>>> {
    let a = PyArray1::from_vec(py, column);
    a.getattr("flags")?.setattr("writeable", false)?;
    Ok(a.unbind())
}

impl SimResult {
    /// Move the simulation's columns into read-only NumPy arrays.
    pub fn new(
        py: Python<'_>,
        model: Arc<Model>,
        output: Output,
        sim: Simulation,
        wall_time_s: f64,
    ) -> PyResult<Self> {
        let samples = sim.trajectory.len();
        let names = sim.trajectory.names;
        let arrays = sim
            .trajectory
            .columns
            .into_iter()
            .map(|c| frozen_array(py, c))
            .collect::<PyResult<Vec<_>>>()?;
        Ok(SimResult {
            model,
            output,
            names,
            arrays,
            samples,
            stats: sim.stats,
            captures: sim.captures,
            wall_time_s,
        })
    }

    /// Wrap in `spacearm.Result` (the `dict` users see).
    pub fn into_user<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let native = Bound::new(py, self)?;
        py.import("spacearm")?.getattr("Result")?.call1((native,))
    }

    /// The simulation back as the core's type (the columns copied out of the arrays).
    fn simulation(&self, py: Python<'_>) -> PyResult<Simulation> {
        let columns = self
            .arrays
            .iter()
            .map(|a| Ok(a.bind(py).readonly().as_slice()?.to_vec()))
            .collect::<PyResult<Vec<_>>>()?;
        Ok(Simulation {
            trajectory: Trajectory {
                names: self.names.clone(),
                columns,
            },
            stats: self.stats,
            captures: self.captures.clone(),
        })
    }

    fn column(&self, name: &str) -> PyResult<&Py<PyArray1<f64>>> {
        match self.names.iter().position(|n| n == name) {
            Some(i) => Ok(&self.arrays[i]),
            None => Err(PyKeyError::new_err(format!(
                "no column {name:?} in this {} output (see Result.columns)",
                output_name(&self.output)
            ))),
        }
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

    /// The unit of every column, {name: unit} in column order (from the core's column table,
    /// `spacearm::columns`, the same as docs/scenario.md).
    #[getter]
    fn units(&self, py: Python<'_>) -> PyResult<Py<PyDict>> {
        let d = PyDict::new(py);
        for n in &self.names {
            d.set_item(n, spacearm::columns::unit_of(n).unwrap_or(""))?;
        }
        Ok(d.unbind())
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.model.name
    }

    /// The output it was simulated with: "full", "ender" or "columns" (the scenario's
    /// `[output] columns` or a list given to `simulate`).
    #[getter]
    fn output(&self) -> &'static str {
        output_name(&self.output)
    }

    /// The scenario's `[output] format` ("csv", "parquet" or "npz"): the file `spacearm run`
    /// writes these columns to (`timeseries.csv`, `.parquet`, `.npz`).
    #[getter]
    fn format(&self) -> &'static str {
        self.model.output.format.name()
    }

    /// The wall-clock time of the simulation (s).
    #[getter]
    fn wall_time_s(&self) -> f64 {
        self.wall_time_s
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
    /// lists of N), `kinetic_before`, `kinetic_after` (J, relative to the base; a free base:
    /// inertial), `target_impulse` (N·s, [x, y], world frame; zero for a rate-continuous
    /// capture), `base_velocity_before`, `base_velocity_after` ([v_Ox, v_Oy, ω]) and
    /// `momentum_before`, `momentum_after` ([P_x, P_y, L_z about the world origin]).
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
            d.set_item("base_velocity_before", c.base_velocity_before.to_vec())?;
            d.set_item("base_velocity_after", c.base_velocity_after.to_vec())?;
            let m = |p: &spacearm::Momentum| vec![p.linear[0], p.linear[1], p.angular];
            d.set_item("momentum_before", m(&c.momentum_before))?;
            d.set_item("momentum_after", m(&c.momentum_after))?;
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

    /// The columns as a pandas DataFrame: one column per output column but `t`, which is the
    /// index (named "t"). Needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas")?;
        let data = PyDict::new(py);
        for (n, a) in self.names.iter().zip(&self.arrays).skip(1) {
            data.set_item(n, a.bind(py))?;
        }
        let kw = PyDict::new(py);
        kw.set_item("name", "t")?;
        let index = pd
            .getattr("Index")?
            .call((self.arrays[0].bind(py),), Some(&kw))?;
        let kw = PyDict::new(py);
        kw.set_item("index", index)?;
        kw.set_item("columns", self.names[1..].to_vec())?;
        pd.getattr("DataFrame")?.call((data,), Some(&kw))
    }

    /// The response metrics of `ender_dx` and `ender_dy`: the dict `metrics` of `summary.json`
    /// (`tail_s`, `band_fraction`, and per signal `peak_abs`, `final_offset`,
    /// `final_amplitude`, `settling_time`, `band`, `dominant_frequencies`). Works for both
    /// outputs.
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let sim = self.simulation(py)?;
        let m = spacearm_study::summary::metrics(&self.model, &sim.trajectory)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        serialize_to_py(py, &m)
    }

    /// The whole `summary.json` of this run as a dict, as `spacearm run` writes it (`null`
    /// there is `None` here). Needs the full output (`simulate(output="full")`).
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        if self.output != Output::Full {
            return Err(PyValueError::new_err(
                "summary() needs the energy columns of the full output: simulate(output=\"full\") (metrics() works for both)",
            ));
        }
        let sim = self.simulation(py)?;
        let s = spacearm_study::summary::summarize(&self.model, &sim, self.wall_time_s)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        serialize_to_py(py, &s)
    }

    /// The column names (a `Result` is a mapping, so `pd.DataFrame(r)` and `dict(r)` work).
    fn keys(&self) -> Vec<String> {
        self.names.clone()
    }

    /// The arrays, in column order.
    fn values(&self, py: Python<'_>) -> Vec<Py<PyArray1<f64>>> {
        self.arrays.iter().map(|a| a.clone_ref(py)).collect()
    }

    /// (name, array) pairs, in column order.
    fn items(&self, py: Python<'_>) -> Vec<(String, Py<PyArray1<f64>>)> {
        self.names
            .iter()
            .cloned()
            .zip(self.arrays.iter().map(|a| a.clone_ref(py)))
            .collect()
    }

    /// The column `name` as a read-only float64 array; `KeyError` if there is none.
    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyArray1<f64>>> {
        Ok(self.column(name)?.clone_ref(py))
    }

    fn __contains__(&self, name: &str) -> bool {
        self.names.iter().any(|n| n == name)
    }

    /// Iterate over the column names.
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        PyList::new(py, &self.names)?
            .try_iter()
            .map(Bound::into_any)
    }

    /// The number of samples.
    fn __len__(&self) -> usize {
        self.samples
    }

    /// Pickle as the scenario's TOML, the arrays and the records (exact).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("spacearm")?.getattr("_restore_result")?;
        let s = self.stats;
        let captures = self.captures(py)?;
        let state = (
            self.model.to_toml(),
            output_name(&self.output),
            self.names.clone(),
            self.values(py),
            (
                s.accepted_steps,
                s.rejected_steps,
                s.function_evaluations,
                s.segments,
            ),
            captures,
            self.wall_time_s,
        );
        PyTuple::new(
            py,
            [
                restore,
                PyTuple::new(py, [state.into_pyobject(py)?])?.into_any(),
            ],
        )
    }

    /// The inverse of `__reduce__` (called by `spacearm._restore_result`).
    #[staticmethod]
    #[allow(clippy::type_complexity)]
    fn _restore(
        py: Python<'_>,
        state: (
            String,
            String,
            Vec<String>,
            Vec<Vec<f64>>,
            (usize, usize, usize, usize),
            Vec<Bound<'_, PyDict>>,
            f64,
        ),
    ) -> PyResult<SimResult> {
        let (text, output, names, columns, stats, captures, wall_time_s) = state;
        let model = spacearm::scenario::load_str(&text, "pickle")
            .map_err(|e| crate::errors::scenario_error(py, &e))?;
        let output = match output.as_str() {
            "ender" => Output::Ender,
            "columns" => Output::Columns(
                spacearm::columns::Selection::parse(model.n(), &names)
                    .map_err(|e| PyValueError::new_err(format!("a Result pickle: {e}")))?,
            ),
            _ => Output::Full,
        };
        let captures = captures
            .iter()
            .map(|d| {
                let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
                    d.get_item(k)?
                        .ok_or_else(|| PyKeyError::new_err(k.to_string()))
                };
                let impulse: Vec<f64> = get("target_impulse")?.extract()?;
                let three = |k: &str| -> PyResult<[f64; 3]> {
                    let v: Vec<f64> = get(k)?.extract()?;
                    Ok(std::array::from_fn(|i| v.get(i).copied().unwrap_or(0.0)))
                };
                let momentum = |k: &str| -> PyResult<spacearm::Momentum> {
                    let [x, y, l] = three(k)?;
                    Ok(spacearm::Momentum {
                        linear: [x, y],
                        angular: l,
                    })
                };
                Ok(CaptureRecord {
                    base_velocity_before: three("base_velocity_before")?,
                    base_velocity_after: three("base_velocity_after")?,
                    momentum_before: momentum("momentum_before")?,
                    momentum_after: momentum("momentum_after")?,
                    time: get("time")?.extract()?,
                    rates_before: get("rates_before")?.extract()?,
                    rates_after: get("rates_after")?.extract()?,
                    kinetic_before: get("kinetic_before")?.extract()?,
                    kinetic_after: get("kinetic_after")?.extract()?,
                    target_impulse: [
                        impulse.first().copied().unwrap_or(0.0),
                        impulse.get(1).copied().unwrap_or(0.0),
                    ],
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let sim = Simulation {
            trajectory: Trajectory { names, columns },
            stats: SolverStats {
                accepted_steps: stats.0,
                rejected_steps: stats.1,
                function_evaluations: stats.2,
                segments: stats.3,
            },
            captures,
        };
        SimResult::new(py, Arc::new(model), output, sim, wall_time_s)
    }

    fn __repr__(&self) -> String {
        format!(
            "<spacearm.Result {:?}: {} samples × {} columns ({})>",
            self.model.name,
            self.samples,
            self.names.len(),
            output_name(&self.output)
        )
    }
}
