//! `spacearm.Scenario`: a validated scenario ([`spacearm::Model`]), immutable.

use std::sync::Arc;

use numpy::{Complex64, PyArray1, PyArray2};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use spacearm::linearize::{Attached, Linearization, LinearizeError};
use spacearm::modes::Mode;
use spacearm::{Model, Output, SimOptions};

use crate::convert::{serialize_to_py, table_to_py, to_toml};
use crate::errors::{scenario_error, simulation_error, value_error};
use crate::key_path::{PathError, append_table, set_path};
use crate::result::SimResult;

/// A validated scenario: the arm, its joints, the base motion, loads, captures and solver
/// settings, every default filled in. Immutable: `with_value` and `with_table` return new ones.
///
/// Make one with `spacearm.load(path)`, `spacearm.loads(text)`, `Scenario.from_dict(d)` or
/// `spacearm.paper_scenarios()`. Scenarios pickle (as their resolved TOML, exactly).
#[pyclass(name = "Scenario", module = "spacearm", frozen)]
pub struct PyScenario {
    pub model: Arc<Model>,
}

impl PyScenario {
    pub fn new(model: Model) -> PyScenario {
        PyScenario {
            model: Arc::new(model),
        }
    }

    /// The resolved scenario as a TOML table (what key paths address).
    fn resolved(&self, py: Python<'_>) -> PyResult<toml::Table> {
        toml::Table::try_from(self.model.to_scenario())
            .map_err(|e| value_error(py, &self.model.name, "", format!("cannot resolve: {e}")))
    }
}

/// Validate an edited resolved table as a scenario named `name`; errors name the key, with
/// line and column 0 (they would point into a text the user never saw).
pub fn model_of_table(
    py: Python<'_>,
    table: &toml::Table,
    name: &str,
    key: &str,
) -> PyResult<Model> {
    let text = toml::to_string(table)
        .map_err(|e| value_error(py, name, key, format!("cannot serialize: {e}")))?;
    spacearm::scenario::load_str(&text, name).map_err(|mut e| {
        e.line = 0;
        e.column = 0;
        scenario_error(py, &e)
    })
}

/// The friction rule of `linearization` and `amplitude`, as in `spacearm modes`.
pub fn rule(linearization: &str, amplitude: Option<f64>) -> PyResult<Linearization> {
    Linearization::from_name(linearization, amplitude)
        .map_err(|e| PyValueError::new_err(python_words(&e)))
}

/// A linearization error with the keyword names of the Python API.
fn python_words(e: &LinearizeError) -> String {
    e.to_string()
        .replace("--amplitude RAD_PER_S", "amplitude=")
        .replace("--amplitude", "amplitude=")
        .replace(
            "`--linearization equivalent`",
            "linearization=\"equivalent\"",
        )
}

fn linearize_error(e: LinearizeError) -> PyErr {
    PyValueError::new_err(python_words(&e))
}

impl PyScenario {
    /// The `Output` of `simulate(output=…)`: None → the scenario's `[output] columns`.
    fn output_of(&self, output: Option<&Bound<'_, PyAny>>) -> PyResult<Output> {
        let n = self.model.n();
        let columns = |names: &[String]| {
            spacearm::columns::Selection::parse(n, names)
                .map(Output::Columns)
                .map_err(|e| PyValueError::new_err(format!("{}: output: {e}", self.model.name)))
        };
        let Some(output) = output else {
            return match &self.model.output.columns {
                None => Ok(Output::Full),
                Some(names) => columns(names),
            };
        };
        if let Ok(name) = output.extract::<String>() {
            return match name.as_str() {
                "full" => Ok(Output::Full),
                "ender" => Ok(Output::Ender),
                other => Err(PyValueError::new_err(format!(
                    "output must be None, \"full\", \"ender\" or a list of column names, got {other:?}"
                ))),
            };
        }
        let names: Vec<String> = output.extract().map_err(|_| {
            PyValueError::new_err(
                "output must be None, \"full\", \"ender\" or a list of column names",
            )
        })?;
        columns(&names)
    }
}

#[pymethods]
impl PyScenario {
    /// The case name (the `name` key, or the file stem).
    #[getter]
    fn name(&self) -> &str {
        &self.model.name
    }

    /// The number of links (and joints) N.
    #[getter]
    fn n_links(&self) -> usize {
        self.model.n()
    }

    /// The simulated time T (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.model.duration
    }

    /// The output sample rate (Hz): samples at t = k/output_rate, k = 0..=round(T·output_rate).
    #[getter]
    fn output_rate(&self) -> f64 {
        self.model.output_rate
    }

    /// The number of output samples, round(T·output_rate) + 1.
    #[getter]
    fn n_samples(&self) -> usize {
        self.model.sample_count()
    }

    /// The number of `[[capture]]` tables.
    #[getter]
    fn n_captures(&self) -> usize {
        self.model.captures.len()
    }

    /// The number of `[[base.disturbance]]` tables (an ensemble needs at least one).
    #[getter]
    fn n_disturbances(&self) -> usize {
        self.model
            .to_scenario()
            .base
            .as_ref()
            .map_or(0, |b| b.disturbances.len())
    }

    /// The resolved scenario as TOML text (every default written out), as `spacearm run`
    /// writes it to `scenario.toml`; `spacearm.loads(s.to_toml())` gives the same scenario.
    fn to_toml(&self) -> String {
        self.model.to_toml()
    }

    /// The resolved scenario as nested dicts and lists (the tables of `to_toml()`);
    /// `Scenario.from_dict(s.to_dict())` gives the same scenario.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        table_to_py(py, &self.resolved(py)?)
    }

    /// A scenario from nested dicts and lists with the keys of a scenario file
    /// (docs/scenario.md), validated; `name` names it in errors and, when `d` has no `name`,
    /// is its name. NumPy scalars and arrays are accepted as values.
    ///
    /// Raises `ScenarioError` (line and column 0) naming the key of the first mistake and
    /// `TypeError` for a value that has no TOML type.
    #[staticmethod]
    #[pyo3(signature = (d, name = "scenario"))]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyDict>, name: &str) -> PyResult<PyScenario> {
        let toml::Value::Table(table) = to_toml(d.as_any())? else {
            unreachable!("a dict converts to a table")
        };
        Ok(PyScenario::new(model_of_table(py, &table, name, "")?))
    }

    /// A copy with one value changed, addressed by its key path into the resolved scenario
    /// (`to_toml()`), as in sweeps: `link[1].mass`, `joint[0].stiffness`,
    /// `joint[1].friction.viscous`, `base.rotation.frequency`, `base.disturbance[0].seed`,
    /// `initial.rates[0]`, `solver.rtol`, `duration`, ... (indices from 0).
    ///
    /// The value must have the key's type (an int is accepted for a float, an integral float
    /// for an int); NumPy scalars and arrays are accepted; a dict replaces a table (a friction
    /// law). The new scenario is validated as a whole. Raises `KeyError` for a path that does
    /// not exist, `ScenarioError` (line and column 0) for a value of the wrong type or one that
    /// fails validation, `TypeError` for a value that has no TOML type.
    fn with_value(
        &self,
        py: Python<'_>,
        key_path: &str,
        value: &Bound<'_, PyAny>,
    ) -> PyResult<PyScenario> {
        let value = to_toml(value)?;
        let name = &self.model.name;
        let mut table = self.resolved(py)?;
        match set_path(&mut table, key_path, value) {
            Ok(_) => {}
            Err(PathError::Missing(m)) => {
                return Err(PyKeyError::new_err(format!("{name}: {key_path}: {m}")));
            }
            Err(PathError::Type(m)) => return Err(value_error(py, name, key_path, m)),
        }
        Ok(PyScenario::new(model_of_table(py, &table, name, key_path)?))
    }

    /// A copy with one more table appended to the array of tables at `key_path` (`"load"`,
    /// `"capture"`, `"base.disturbance"`), created if the scenario has none; the table's keys
    /// are those of docs/scenario.md, and the new scenario is validated as a whole:
    /// `s.with_table("load", {"start": 0.5, "duration": 0.1, "force": [0.0, 50.0]})`.
    ///
    /// Raises `KeyError` for a path that does not exist, `ScenarioError` for a path that is not
    /// an array of tables or a table that fails validation (its key is `key_path[i]`).
    fn with_table(
        &self,
        py: Python<'_>,
        key_path: &str,
        table: &Bound<'_, PyDict>,
    ) -> PyResult<PyScenario> {
        let toml::Value::Table(new) = to_toml(table.as_any())? else {
            unreachable!("a dict converts to a table")
        };
        let name = &self.model.name;
        let mut resolved = self.resolved(py)?;
        match append_table(&mut resolved, key_path, new) {
            Ok(_) => {}
            Err(PathError::Missing(m)) => {
                return Err(PyKeyError::new_err(format!("{name}: {key_path}: {m}")));
            }
            Err(PathError::Type(m)) => return Err(value_error(py, name, key_path, m)),
        }
        Ok(PyScenario::new(model_of_table(
            py, &resolved, name, key_path,
        )?))
    }

    /// Simulate over [0, duration] and return the sampled `Result`.
    ///
    /// `output=None` (the default) gives the columns of the scenario's `[output] columns` —
    /// the columns `spacearm run` writes, computed alone — or every column when it names none;
    /// `"full"` every column of docs/scenario.md (angles, rates, ender motion, base motion,
    /// loads, torques by source, energies); `"ender"` only `t`, the joint angles and rates and
    /// `ender_dx`, `ender_dy` (faster, for ensembles and sweeps); a list of groups and column
    /// names (as `[output] columns`) those columns.
    ///
    /// The GIL is released while the simulation runs, so threads can simulate in parallel.
    /// Raises `ValueError` for an unknown output or column, `SimulationError` when the
    /// integration fails and `KeyboardInterrupt` on Ctrl-C.
    #[pyo3(signature = (output = None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        output: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let output = self.output_of(output)?;
        let model = &self.model;
        let mut interrupt: Option<PyErr> = None;
        let start = std::time::Instant::now();
        let run = py.detach(|| {
            // about 200 progress calls per run: look for Ctrl-C (a no-op off the main thread)
            let mut progress = |_t: f64| match Python::attach(|py| py.check_signals()) {
                Ok(()) => true,
                Err(e) => {
                    interrupt = Some(e);
                    false
                }
            };
            spacearm::simulate_with(
                model,
                &SimOptions {
                    output: output.clone(),
                },
                &mut progress,
            )
        });
        let wall_time_s = start.elapsed().as_secs_f64();
        if let Some(e) = interrupt {
            return Err(e);
        }
        let sim = run.map_err(|e| simulation_error(py, &e))?;
        SimResult::new(py, self.model.clone(), output, sim, wall_time_s)?.into_user(py)
    }

    /// The modal analysis about rest, as `spacearm modes --json` prints it: a dict with
    /// `linearization`, `poles` (`[{real, imag}]`, rad/s), `modes`
    /// (`[{frequency_hz, damped_frequency_hz, damping_ratio, shape}]`, by frequency) and, for
    /// a scenario with captures, `poles_captured` and `modes_captured`; `amplitude` with the
    /// `equivalent` rule.
    ///
    /// `linearization`: how friction enters, `"tangent"` (each law's slope at zero rate),
    /// `"viscous"` (its viscous coefficient) or `"equivalent"` (its describing function at the
    /// joint-rate `amplitude`, rad/s). Raises `ValueError` for a bad rule or amplitude.
    #[pyo3(signature = (linearization = "tangent", amplitude = None))]
    fn modes<'py>(
        &self,
        py: Python<'py>,
        linearization: &str,
        amplitude: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let rule = rule(linearization, amplitude)?;
        let (bare, captured) =
            spacearm_study::modes::analyses(&self.model, rule).map_err(linearize_error)?;
        serialize_to_py(
            py,
            &spacearm_study::modes::document(rule, &bare, captured.as_ref()),
        )
    }

    /// The modes (`tangent` rule) with every captured target attached to the last link: a
    /// list as `modes()["modes"]`; the same as `modes()["modes"]` without a capture.
    fn modes_captured<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        match spacearm::modes::modes_captured(&self.model).map_err(linearize_error)? {
            Some(m) => modes_list(py, &m),
            None => modes_list(
                py,
                &spacearm::modes::modes(&self.model).map_err(linearize_error)?,
            ),
        }
    }

    /// The linear model about rest, ẋ = A x + B u, y = C x + D u (docs/model.md): a dict with
    /// `A` (2N×2N), `B` (2N×6), `C` (N+2×2N), `D` (N+2×6) as float64 arrays, and the names
    /// `state` (`theta{i}`, `theta{i}_dot`), `inputs` (`base.angular_acceleration`,
    /// `base.acceleration_x`, `base.acceleration_y`, `load.force_x`, `load.force_y`,
    /// `load.moment`), `outputs` (`theta{i}`, `ender_dx`, `ender_dy`), `input_units`,
    /// `linearization` (and `amplitude` with `equivalent`): the document of `spacearm
    /// linearize --json`, with arrays for its nested lists. `captured=True` linearizes the arm
    /// with every target attached.
    #[pyo3(signature = (linearization = "tangent", amplitude = None, captured = false))]
    fn linearize<'py>(
        &self,
        py: Python<'py>,
        linearization: &str,
        amplitude: Option<f64>,
        captured: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let rule = rule(linearization, amplitude)?;
        let attached = if captured {
            Attached::Captured
        } else {
            Attached::Bare
        };
        let lin =
            spacearm::linearize::linearize(&self.model, rule, attached).map_err(linearize_error)?;
        let d = PyDict::new(py);
        for (key, m) in [("A", &lin.a), ("B", &lin.b), ("C", &lin.c), ("D", &lin.d)] {
            let rows: Vec<Vec<f64>> = (0..m.nrows())
                .map(|i| m.row(i).iter().copied().collect())
                .collect();
            let a = if rows.is_empty() {
                PyArray2::<f64>::zeros(py, [0, m.ncols()], false)
            } else {
                PyArray2::from_vec2(py, &rows)?
            };
            d.set_item(key, a)?;
        }
        d.set_item("state", &lin.state)?;
        let inputs: Vec<&str> = lin.inputs.iter().map(|i| i.name()).collect();
        let units: Vec<&str> = lin.inputs.iter().map(|i| i.unit()).collect();
        d.set_item("inputs", inputs)?;
        d.set_item("input_units", units)?;
        d.set_item("outputs", &lin.outputs)?;
        d.set_item("linearization", rule.name())?;
        if let Some(a) = rule.amplitude() {
            d.set_item("amplitude", a)?;
        }
        Ok(d)
    }

    /// The frequency response H(j2πf) from `input` to `output` of the linear model about rest
    /// at each frequency of `frequencies` (Hz): a complex128 array of the same length.
    ///
    /// `input`: `base.rotation_rate` (rad/s), `base.angular_acceleration`,
    /// `base.acceleration_x`, `base.acceleration_y` (m/s²), `load.force_x`, `load.force_y` (N),
    /// `load.moment` (N·m); `output`: `theta{i}` (rad), `ender_dx`, `ender_dy` (m). The other
    /// keywords are those of `linearize()`. Raises `ValueError` for an unknown name.
    #[pyo3(signature = (input, output, frequencies, linearization = "tangent", amplitude = None, captured = false))]
    #[allow(clippy::too_many_arguments)]
    fn frf<'py>(
        &self,
        py: Python<'py>,
        input: &str,
        output: &str,
        frequencies: Vec<f64>,
        linearization: &str,
        amplitude: Option<f64>,
        captured: bool,
    ) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
        let rule = rule(linearization, amplitude)?;
        let attached = if captured {
            Attached::Captured
        } else {
            Attached::Bare
        };
        let lin =
            spacearm::linearize::linearize(&self.model, rule, attached).map_err(linearize_error)?;
        // the inputs of this scenario's kind of base (a free base: base.force_x, … base.torque)
        let input_ = lin.frf_input(input).ok_or_else(|| {
            let names: Vec<&str> = lin.frf_inputs().iter().map(|i| i.name()).collect();
            PyValueError::new_err(format!(
                "unknown input {input:?} for this scenario's base; expected one of {}",
                names.join(", ")
            ))
        })?;
        let row = lin.output_index(output).ok_or_else(|| {
            PyValueError::new_err(format!(
                "unknown output {output:?}; expected one of {}",
                lin.outputs.join(", ")
            ))
        })?;
        let h = py.detach(|| lin.frequency_response(input_, row, &frequencies));
        let h: Vec<Complex64> = h.iter().map(|c| Complex64::new(c.re, c.im)).collect();
        Ok(PyArray1::from_vec(py, h))
    }

    /// Pickle as the resolved TOML text (exact: every float is written to round-trip).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("spacearm")?.getattr("_restore_scenario")?;
        PyTuple::new(
            py,
            [
                restore,
                PyTuple::new(py, [self.model.to_toml()])?.into_any(),
            ],
        )
    }

    /// True when the base is free-floating (`[base] free = true`).
    #[getter]
    fn is_free(&self) -> bool {
        self.model.is_free()
    }

    /// The generalized Jacobian J* of a free base (Umetani & Yoshida): the 3×N matrix that
    /// maps joint rates to the ender's velocity (rows v_x, v_y, world frame, m/s per rad/s) and
    /// the last link's angular rate (row 3) when the base moves so that the total momentum is
    /// zero, at joint angles `angles` (N, rad) and base angle `base_angle` (rad); with
    /// `captured`, every target attached. Raises `ValueError` for a prescribed base or a wrong
    /// number of angles.
    #[pyo3(signature = (angles, base_angle = 0.0, captured = false))]
    fn generalized_jacobian<'py>(
        &self,
        py: Python<'py>,
        angles: Vec<f64>,
        base_angle: f64,
        captured: bool,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let n = angles.len();
        let state = spacearm::momentum::SystemState {
            base_angle,
            angles,
            rates: vec![0.0; n],
            captured,
            ..Default::default()
        };
        crate::free_base::generalized_jacobian(py, &self.model, &state)
    }

    /// The system's momentum at a state: `{"linear": (P_x, P_y), "angular": L}` (N·s, world
    /// frame; N·m·s about the world origin) of base, arm and (with `captured`) targets, for
    /// joint angles and rates (N each) and the base's state `base`, a dict with any of
    /// `position` (O, world, m), `angle` (rad), `velocity` (O's, world, m/s) and `rate` (rad/s),
    /// all zero by default. For a prescribed base: the arm's momentum on a base moving so (the
    /// base's own mass is not part of that model). Raises `ValueError` for a wrong number of
    /// values and `KeyError` for an unknown key of `base`.
    #[pyo3(signature = (angles, rates, base = None, captured = false))]
    fn momentum<'py>(
        &self,
        py: Python<'py>,
        angles: Vec<f64>,
        rates: Vec<f64>,
        base: Option<&Bound<'py, PyDict>>,
        captured: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut state = spacearm::momentum::SystemState {
            angles,
            rates,
            captured,
            ..Default::default()
        };
        crate::free_base::read_base(base, &mut state)?;
        crate::free_base::momentum(py, &self.model, &state)
    }

    /// Fit `parameters` of this scenario to a measured response and/or published numbers,
    /// as `spacearm fit` does (docs/identification.md); this scenario's values are the initial
    /// guess.
    ///
    /// - `data`: a DataFrame (or a mapping {column: array}) with a column `t` (s, increasing,
    ///   any spacing, inside [0, duration]) and output columns of `simulate()` (`ender_dy`,
    ///   `theta1`, ...), NaN for a missing sample; None with targets alone.
    /// - `parameters`: key paths (`"joint[*].stiffness"`, `"capture[0].mass=0.01:"` with bounds
    ///   LOW:HIGH), or a dict {key: None | (low, high)}.
    /// - `targets`: {metric: value}, a scalar of `summary()` or `modes()` each
    ///   (`"modes[0].frequency_hz": 4.3`, `"metrics.ender_dy.final_offset": 0.0075`).
    /// - `signals`: the columns that enter the residual (default: every output column of
    ///   `data`); `weights`: {signal or metric: weight} replacing the defaults (1/std of the
    ///   measured signal, 1/|value| of a target); `jobs`: threads for the Jacobian;
    ///   `max_iterations`: the budget of Levenberg–Marquardt.
    ///
    /// Returns a dict with the fields of `fit.json` — `converged`, `iterations`,
    /// `evaluations`, `cost`, `rms_residual`, `parameters` ({key: {value, initial, stderr,
    /// ci95}}), `correlation`, `warnings` — equal to `spacearm fit --json`'s, and `scenario`,
    /// the fitted Scenario. A fit that does not converge is returned with `converged` False
    /// (its last state). Raises `ValueError` for bad input (a key that does not exist or is not
    /// a number, an unknown column, times outside the run, fewer residuals than parameters),
    /// `SimulationError` when the model cannot be evaluated, and `KeyboardInterrupt` on Ctrl-C
    /// (the GIL is released while fitting).
    #[pyo3(signature = (data, parameters, targets = None, *, signals = None, weights = None, jobs = None, max_iterations = 50))]
    #[allow(clippy::too_many_arguments)]
    fn fit<'py>(
        &self,
        py: Python<'py>,
        data: Option<&Bound<'py, PyAny>>,
        parameters: &Bound<'py, PyAny>,
        targets: Option<&Bound<'py, PyDict>>,
        signals: Option<Vec<String>>,
        weights: Option<&Bound<'py, PyDict>>,
        jobs: Option<usize>,
        max_iterations: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let spec = crate::fit::spec(
            py,
            data,
            parameters,
            targets,
            signals,
            weights,
            jobs,
            max_iterations,
        )?;
        let f = crate::fit::run(py, &self.model, &spec)?;
        let d = crate::fit::document(py, &f)?;
        d.set_item("scenario", PyScenario::new(f.model))?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "<spacearm.Scenario {:?}: {} links, {} s at {} Hz>",
            self.model.name,
            self.model.n(),
            self.model.duration,
            self.model.output_rate
        )
    }
}

fn modes_list<'py>(py: Python<'py>, modes: &[Mode]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for m in modes {
        let d = PyDict::new(py);
        d.set_item("frequency_hz", m.frequency_hz)?;
        d.set_item("damped_frequency_hz", m.damped_frequency_hz)?;
        d.set_item("damping_ratio", m.damping_ratio)?;
        d.set_item("shape", &m.shape)?;
        list.append(d)?;
    }
    Ok(list)
}
