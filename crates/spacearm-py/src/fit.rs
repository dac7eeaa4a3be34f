//! `Scenario.fit`: identification from Python, the same fit as `spacearm fit`
//! ([`spacearm_study::fit`]).
//!
//! The fit runs on a scoped thread with the GIL released; the calling thread looks for Ctrl-C
//! every [`POLL`] and, on a signal, stops the fit (the Jacobian's running simulations see it)
//! and raises Python's `KeyboardInterrupt`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use spacearm::Model;
use spacearm_study::fit::{
    self, Bounds, Fit, FitError, FitOptions, FitParameter, FitSpec, Measured, Target,
};

use crate::errors::SimulationError;

/// How often the waiting thread looks for Ctrl-C.
const POLL: Duration = Duration::from_millis(20);

/// The measured table from a DataFrame or a mapping {column: array-like} (`t` among them); a
/// DataFrame indexed by `t` (as `Result.to_pandas()` gives) has its index as `t`.
pub fn measured(py: Python<'_>, data: &Bound<'_, PyAny>) -> PyResult<Measured> {
    let numpy = py.import("numpy")?;
    let floats = |v: Bound<'_, PyAny>| -> PyResult<Vec<f64>> {
        numpy
            .call_method1("asarray", (v, "float64"))?
            .call_method0("ravel")?
            .call_method0("tolist")?
            .extract::<Vec<f64>>()
    };
    let mut columns = Vec::new();
    for name in data.try_iter()? {
        let name = name?;
        let key: String = name.str()?.extract()?;
        columns.push((key, floats(data.get_item(&name)?)?));
    }
    if !columns.iter().any(|(n, _)| n == "t")
        && let Ok(index) = data.getattr("index")
        && index
            .getattr("name")
            .and_then(|n| n.extract::<String>())
            .ok()
            .as_deref()
            == Some("t")
    {
        columns.insert(0, ("t".to_string(), floats(index)?));
    }
    Measured::new(columns).map_err(|e| fit_error(py, e))
}

/// `parameters`: a list of `KEY` or `KEY=LOW:HIGH`, or a dict {KEY: None | (LOW, HIGH)}
/// (either bound None).
pub fn parameters(py: Python<'_>, parameters: &Bound<'_, PyAny>) -> PyResult<Vec<FitParameter>> {
    if let Ok(d) = parameters.cast::<PyDict>() {
        let mut out = Vec::new();
        for (k, v) in d.iter() {
            let key: String = k.extract()?;
            let bounds = if v.is_none() {
                Bounds::None
            } else {
                let (lo, hi): (Option<f64>, Option<f64>) = v.extract().map_err(|_| {
                    PyValueError::new_err(format!(
                        "parameter `{key}`: bounds must be None or (low, high), either None"
                    ))
                })?;
                match (lo, hi) {
                    (None, None) => Bounds::None,
                    (Some(a), None) => Bounds::Lower(a),
                    (None, Some(b)) => Bounds::Upper(b),
                    (Some(a), Some(b)) => Bounds::Both(a, b),
                }
            };
            out.push(FitParameter::new(&key, bounds).map_err(|e| fit_error(py, e))?);
        }
        return Ok(out);
    }
    if parameters.is_instance_of::<pyo3::types::PyString>() {
        return Err(PyValueError::new_err(
            "parameters must be a list of key paths (or a dict {key: (low, high)}), not one string",
        ));
    }
    parameters
        .try_iter()?
        .map(|p| {
            let text: String = p?.extract()?;
            FitParameter::parse(&text).map_err(|e| fit_error(py, e))
        })
        .collect()
}

/// `targets` {METRIC: VALUE}.
pub fn targets(py: Python<'_>, targets: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<Target>> {
    let Some(t) = targets else {
        return Ok(vec![]);
    };
    t.iter()
        .map(|(k, v)| {
            let metric: String = k.extract()?;
            let value: f64 = v.extract()?;
            Target::new(&metric, value).map_err(|e| fit_error(py, e))
        })
        .collect()
}

/// A fit error as Python's: the user's mistakes `ValueError`, a failed evaluation
/// `SimulationError` (time NaN: not one simulation's).
pub fn fit_error(py: Python<'_>, e: FitError) -> PyErr {
    if e.is_bad_input() {
        PyValueError::new_err(e.to_string())
    } else {
        let err = SimulationError::new_err(e.to_string());
        let _ = err.value(py).setattr("time", f64::NAN);
        err
    }
}

/// Run the fit with the GIL released, Ctrl-C honoured.
pub fn run(py: Python<'_>, model: &Model, spec: &FitSpec) -> PyResult<Fit> {
    let problem = fit::Problem::new(model, spec).map_err(|e| fit_error(py, e))?;
    let cancel = AtomicBool::new(false);
    let interrupted = || cancel.load(Ordering::Relaxed).then_some(2);
    let mut exception: Option<PyErr> = None;
    let result = py.detach(|| {
        std::thread::scope(|s| {
            let (done, finished) = mpsc::channel();
            let (problem, interrupted) = (&problem, &interrupted);
            s.spawn(move || {
                let _ = done.send(fit::fit(problem, interrupted));
            });
            loop {
                match finished.recv_timeout(POLL) {
                    Ok(r) => return Some(r),
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if exception.is_none()
                            && let Err(e) = Python::attach(|py| py.check_signals())
                        {
                            exception = Some(e);
                            cancel.store(true, Ordering::Relaxed);
                        }
                    }
                    Err(mpsc::RecvTimeoutError::Disconnected) => return None,
                }
            }
        })
    });
    if let Some(e) = exception {
        return Err(e);
    }
    match result {
        Some(r) => r.map_err(|e| fit_error(py, e)),
        None => Err(crate::pool::panicked(
            "the fit",
            "its thread stopped without a result",
        )),
    }
}

/// The fields of `fit.json` as a dict in its order (parameters in the order given, the order
/// of `correlation`); `Scenario.fit` adds `scenario`.
pub fn document<'py>(py: Python<'py>, f: &Fit) -> PyResult<Bound<'py, PyDict>> {
    let doc = &f.document;
    let d = PyDict::new(py);
    d.set_item("converged", doc.converged)?;
    d.set_item("iterations", doc.iterations)?;
    d.set_item("evaluations", doc.evaluations)?;
    d.set_item("cost", doc.cost)?;
    d.set_item("rms_residual", doc.rms_residual)?;
    let parameters = PyDict::new(py);
    for (key, p) in &doc.parameters.0 {
        let one = PyDict::new(py);
        one.set_item("value", p.value)?;
        one.set_item("initial", p.initial)?;
        one.set_item("stderr", p.stderr)?;
        one.set_item("ci95", p.ci95.map(|c| c.to_vec()))?;
        parameters.set_item(key, one)?;
    }
    d.set_item("parameters", parameters)?;
    d.set_item("correlation", &doc.correlation)?;
    d.set_item("warnings", &doc.warnings)?;
    Ok(d)
}

/// The spec from the method's arguments.
#[allow(clippy::too_many_arguments)]
pub fn spec(
    py: Python<'_>,
    data: Option<&Bound<'_, PyAny>>,
    parameters_: &Bound<'_, PyAny>,
    targets_: Option<&Bound<'_, PyDict>>,
    signals: Option<Vec<String>>,
    weights: Option<&Bound<'_, PyDict>>,
    jobs: Option<usize>,
    max_iterations: usize,
) -> PyResult<FitSpec> {
    let data = match data {
        Some(d) if !d.is_none() => Some(measured(py, d)?),
        _ => None,
    };
    let parameters = parameters(py, parameters_)?;
    let weights = match weights {
        Some(w) => w
            .iter()
            .map(|(k, v)| Ok((k.extract::<String>()?, v.extract::<f64>()?)))
            .collect::<PyResult<Vec<_>>>()?,
        None => vec![],
    };
    let mut options = FitOptions {
        jobs: spacearm_study::runner::threads(
            jobs.map(|j| j.min(u16::MAX as usize) as u16),
            parameters.len(),
        ),
        ..FitOptions::default()
    };
    options.lm.max_iterations = max_iterations.max(1);
    Ok(FitSpec {
        parameters,
        data,
        signals,
        targets: targets(py, targets_)?,
        weights,
        options,
    })
}
