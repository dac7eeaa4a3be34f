//! Identification: the parameters of a scenario that reproduce a measured response or published
//! numbers, with their uncertainties (`spacearm fit`, Python's `Scenario.fit`).
//!
//! ```text
//! Model + FitSpec ──Problem::new──▶ Problem ──fit──▶ Fit { document (fit.json), model, signals }
//! ```
//!
//! # The residual
//! For a parameter vector x (each a key path of the resolved scenario, set as `sweep` sets it):
//!
//! ```text
//! r = ( w_s · (y_s(t_k; x) − ŷ_s,k)   for every selected signal s and measured sample k (NaN skipped),
//!       w_j · (m_j(x) − v_j)          for every target j )
//! ```
//!
//! y_s(t_k; x) is the simulation at the measured instants t_k themselves (the integrator's
//! dense output, `spacearm::simulate_at`), not a resampled grid. The weights default to
//! w_s = 1/std(ŷ_s) (the sample standard deviation of the measured signal, so signals of
//! different units weigh alike) and w_j = 1/|v_j| (1 if v_j = 0: targets are relative); `weights`
//! replaces either by name. m_j is a scalar of `summary.json` or of `modes --json`
//! ([`target`]).
//!
//! # The method
//! Levenberg–Marquardt ([`lm`]) on the internal coordinates u of [`parameter`] (bounds by a
//! smooth transformation), the Jacobian by forward differences h_j = `step`·max(|u_j|, s_j)
//! (s_j = |x_j(0)| for an unbounded parameter, 1 otherwise), its columns evaluated in parallel
//! on `jobs` threads of [`crate::runner`] — each column is a function of u alone, so the result
//! is the same on any number of threads. A column whose forward point cannot be evaluated
//! (an invalid model, a failed simulation) is taken backwards.
//!
//! # Uncertainties
//! At the solution, with m residuals and p parameters, s² = ‖r‖²/(m − p) and
//!
//! ```text
//! Cov(x) = s² (J_xᵀ J_x)⁻¹,   J_x = J_u · diag(du/dx)
//! ```
//!
//! computed from the SVD of J_u with its columns scaled to unit norm (so the conditioning
//! reflects collinearity, not units). `stderr` = sqrt(Cov_ii), `ci95` = x ± t_{0.975, m−p} ·
//! `stderr` (Student's t, [`student_t`]), `correlation` = Cov_ij/(stderr_i stderr_j). These are
//! the linearized (Wald) intervals: they cover the truth at the nominal rate when the model is
//! right, the noise Gaussian and independent, and the residual nearly linear in x over the
//! interval (the tests check the rate on synthetic data). `warnings` name: parameters
//! correlated with |ρ| ≥ 0.95; combinations the residual does not depend on (singular values
//! below 1e-8 of the largest, whose parameters get no `stderr`); parameters whose `stderr`
//! exceeds their |value|; parameters at a bound; m = p (no degrees of freedom for s²); and a fit
//! that did not converge.

pub mod lm;
pub mod measured;
pub mod parameter;
pub mod student_t;
pub mod target;

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::DMatrix;
use serde::Serialize;
use serde::ser::SerializeMap;
use spacearm::Model;
use spacearm::Trajectory;
use spacearm::linearize::Linearization;
use spacearm::scenario::Scenario;

pub use measured::Measured;
pub use parameter::{Bounds, FitParameter};
pub use target::{ReadError, Source, Target};

use crate::runner::{self, Interrupted, Stopped, TaskError};

/// |ρ| at and above which two parameters are named as strongly correlated.
pub const CORRELATION_WARNING: f64 = 0.95;
/// Singular values of the column-scaled Jacobian below this fraction of the largest are zero:
/// the residual does not depend on that combination of parameters.
pub const RANK_TOLERANCE: f64 = 1e-8;

/// Why a fit could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// The measured table: `line` of the file (0: not from a file), the column, what is wrong.
    #[error("{}{}{message}", if *line > 0 { format!("line {line}: ") } else { String::new() }, column.as_ref().map_or(String::new(), |c| format!("column `{c}`: ")))]
    Data {
        line: usize,
        column: Option<String>,
        message: String,
    },
    /// A `--parameter`.
    #[error("parameter `{key}`: {message}")]
    Parameter { key: String, message: String },
    /// A `--target`.
    #[error("target `{metric}`: {message}")]
    Target { metric: String, message: String },
    /// A `--signals` entry.
    #[error("signal `{name}`: {message}")]
    Signal { name: String, message: String },
    /// A `--weights` entry.
    #[error("weight `{name}`: {message}")]
    Weight { name: String, message: String },
    /// Fewer residuals than parameters, or nothing to fit.
    #[error("{0}")]
    Setup(String),
    /// The model cannot be evaluated at the initial parameters, or near a point where the
    /// Jacobian is needed (exit 1: a simulation failure).
    #[error("{0}")]
    Evaluation(String),
    /// Stopped by a signal.
    #[error("interrupted")]
    Interrupted(i32),
}

impl FitError {
    /// Whether the error is the user's input (exit 2) rather than a failure (exit 1).
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, FitError::Evaluation(_) | FitError::Interrupted(_))
    }
}

/// What to fit, to what, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct FitSpec {
    pub parameters: Vec<FitParameter>,
    /// The measured response (none: targets only).
    pub data: Option<Measured>,
    /// Which measured columns enter the residual (None: every output column present).
    pub signals: Option<Vec<String>>,
    pub targets: Vec<Target>,
    /// (signal or target metric, weight) replacing the default weight.
    pub weights: Vec<(String, f64)>,
    pub options: FitOptions,
}

/// Numerical settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Relative forward-difference step of the Jacobian (in the internal coordinates).
    pub step: f64,
    /// Tolerances and budget of the minimizer.
    pub lm: lm::LmOptions,
    /// Threads for the Jacobian's columns.
    pub jobs: usize,
}

impl Default for FitOptions {
    fn default() -> FitOptions {
        FitOptions {
            // √(1e-9 rtol of the simulations) ≈ 3e-5: the step that balances the truncation
            // error of a forward difference against the simulation's own noise
            step: 1e-5,
            lm: lm::LmOptions {
                ftol: 1e-8,
                xtol: 1e-8,
                gtol: 1e-10,
                max_iterations: 50,
                max_evaluations: 1000,
                initial_step: 100.0,
            },
            jobs: 1,
        }
    }
}

/// One parameter as resolved against the scenario.
#[derive(Debug, Clone)]
struct Resolved {
    spec: FitParameter,
    /// The key paths it sets (several for `[*]`).
    keys: Vec<String>,
    initial: f64,
    /// Scale of the finite-difference step in u.
    step_scale: f64,
}

/// One signal of the residual.
#[derive(Debug, Clone)]
struct Signal {
    name: String,
    weight: f64,
    /// Indices into the measured samples that are not missing.
    samples: Vec<usize>,
    values: Vec<f64>,
}

/// A fit, ready to run: the checked spec against its scenario.
pub struct Problem {
    base: toml::Table,
    name: String,
    parameters: Vec<Resolved>,
    times: Vec<f64>,
    signals: Vec<Signal>,
    targets: Vec<(Target, f64)>,
    output: spacearm::Output,
    /// The simulation's output instants: the measured times, and the grid if a target reads
    /// the metrics or the summary (then `grid_rows` are the grid's rows and `data_rows` the
    /// measured times' rows); empty when nothing is simulated.
    sim_times: Vec<f64>,
    data_rows: Vec<usize>,
    grid_rows: Vec<usize>,
    options: FitOptions,
    evaluations: AtomicUsize,
}

/// The result: the document of `--json` and `fit.json`, the fitted model, and the signals at
/// the solution for the figures.
#[derive(Debug, Clone)]
pub struct Fit {
    pub document: FitDocument,
    /// The scenario with the fitted values.
    pub model: Model,
    /// Per signal: (name, measured times, measured values (NaN missing), simulated at the
    /// fitted values).
    pub signals: Vec<SignalFit>,
    /// Per target: (metric, target value, fitted value).
    pub targets: Vec<(String, f64, f64)>,
    /// Why the minimizer stopped, in words.
    pub termination: String,
}

/// One measured signal beside its fitted simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalFit {
    pub name: String,
    pub t: Vec<f64>,
    pub measured: Vec<f64>,
    pub fitted: Vec<f64>,
    /// The weight w_s of its residuals.
    pub weight: f64,
}

/// `fit.json` (and `--json`): exactly these fields.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitDocument {
    pub converged: bool,
    /// Outer iterations of Levenberg–Marquardt (Jacobians).
    pub iterations: usize,
    /// Model evaluations (simulations or linearizations), the Jacobians' included.
    pub evaluations: usize,
    /// ½‖r‖² of the weighted residuals at the solution.
    pub cost: f64,
    /// sqrt(‖r‖²/m).
    pub rms_residual: f64,
    pub parameters: Parameters,
    /// Correlation matrix in parameter order (null where a standard error is undefined).
    pub correlation: Vec<Vec<Option<f64>>>,
    pub warnings: Vec<String>,
}

/// The `parameters` table, in the order given.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameters(pub Vec<(String, ParameterResult)>);

impl Serialize for Parameters {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParameterResult {
    pub value: f64,
    pub initial: f64,
    /// Standard error (null: undefined, see the warnings).
    pub stderr: Option<f64>,
    /// value ± t_{0.975, m−p}·stderr (null with stderr).
    pub ci95: Option<[f64; 2]>,
}

/// The residuals and what they were made of, at one point.
struct Evaluation {
    residuals: Vec<f64>,
    /// Per signal, the simulated values at its samples.
    simulated: Vec<Vec<f64>>,
    /// Per target, its value.
    targets: Vec<f64>,
}

/// Why one point could not be evaluated.
enum PointError {
    /// Not defined there (invalid model, failed simulation, a target that is null): a message.
    Undefined(String),
    /// A target's path leads to no number (a mistake in the path): the target, the message.
    BadTarget(String, String),
    /// Cancelled by a signal or a stopping pool.
    Cancelled,
}

impl Problem {
    /// Check `spec` against `model`: every key path exists and is a number (its value the
    /// initial guess, strictly inside the bounds), every signal is an output column with
    /// measurements and a spread, every time lies in [0, duration], every target exists, and
    /// there are at least as many residuals as parameters.
    pub fn new(model: &Model, spec: &FitSpec) -> Result<Problem, FitError> {
        let base = toml::Table::try_from(model.to_scenario())
            .map_err(|e| FitError::Setup(format!("resolving the scenario: {e}")))?;
        if spec.parameters.is_empty() {
            return Err(FitError::Setup(
                "no parameter to fit: give at least one --parameter KEY".into(),
            ));
        }
        let parameters = resolve_parameters(&base, &spec.parameters)?;
        for w in &spec.weights {
            if !(w.1.is_finite() && w.1 > 0.0) {
                return Err(FitError::Weight {
                    name: w.0.clone(),
                    message: format!("must be a positive, finite number, got {}", w.1),
                });
            }
        }
        let weight_of = |name: &str| spec.weights.iter().find(|(n, _)| n == name).map(|w| w.1);

        // the signals
        let n = model.n();
        let all = spacearm::Output::Full.selection(model).names();
        let ender = spacearm::Output::Ender.selection(model).names();
        let (times, signals) = match &spec.data {
            None => {
                if let Some(s) = spec.signals.as_ref().and_then(|s| s.first()) {
                    return Err(FitError::Signal {
                        name: s.clone(),
                        message: "--signals needs --data".into(),
                    });
                }
                (Vec::new(), Vec::new())
            }
            Some(data) => {
                let names: Vec<String> = match &spec.signals {
                    Some(s) => s.clone(),
                    None => data
                        .columns
                        .iter()
                        .map(|(n, _)| n.clone())
                        .filter(|n| all.contains(n))
                        .collect(),
                };
                for (name, _) in &data.columns {
                    if !all.contains(name) {
                        return Err(FitError::Data {
                            line: 1,
                            column: Some(name.clone()),
                            message: format!(
                                "is not an output column of this scenario (timeseries.csv of a {n}-link arm has {})",
                                all[1..].join(", ")
                            ),
                        });
                    }
                }
                for (k, &t) in data.t.iter().enumerate() {
                    if !(0.0..=model.duration).contains(&t) {
                        return Err(FitError::Data {
                            line: data.lines[k],
                            column: Some("t".into()),
                            message: format!(
                                "row {k}: t = {t} s lies outside the run [0, {}] s",
                                model.duration
                            ),
                        });
                    }
                }
                let mut signals = Vec::new();
                for name in &names {
                    if signals.iter().any(|s: &Signal| &s.name == name) {
                        return Err(FitError::Signal {
                            name: name.clone(),
                            message: "given twice".into(),
                        });
                    }
                    let Some(col) = data.column(name) else {
                        return Err(FitError::Signal {
                            name: name.clone(),
                            message: format!(
                                "is not a column of the measured data (it has {})",
                                data.columns
                                    .iter()
                                    .map(|(n, _)| format!("`{n}`"))
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        });
                    };
                    let samples: Vec<usize> =
                        (0..col.len()).filter(|&k| !col[k].is_nan()).collect();
                    let values: Vec<f64> = samples.iter().map(|&k| col[k]).collect();
                    if values.is_empty() {
                        return Err(FitError::Signal {
                            name: name.clone(),
                            message: "has no measured sample (every cell is NaN)".into(),
                        });
                    }
                    let weight = match weight_of(name) {
                        Some(w) => w,
                        None => {
                            let sd = std_dev(&values);
                            if sd.is_nan() || sd <= 0.0 {
                                return Err(FitError::Signal {
                                    name: name.clone(),
                                    message: format!(
                                        "is constant in the measured data ({} samples), so it cannot be scaled by its standard deviation: give --weights {name}=W",
                                        values.len()
                                    ),
                                });
                            }
                            1.0 / sd
                        }
                    };
                    signals.push(Signal {
                        name: name.clone(),
                        weight,
                        samples,
                        values,
                    });
                }
                (data.t.clone(), signals)
            }
        };

        // the targets and their weights
        let mut targets = Vec::new();
        for t in &spec.targets {
            if targets
                .iter()
                .any(|(o, _): &(Target, f64)| o.metric == t.metric)
            {
                return Err(FitError::Target {
                    metric: t.metric.clone(),
                    message: "given twice".into(),
                });
            }
            let w = weight_of(&t.metric).unwrap_or(if t.value != 0.0 {
                1.0 / t.value.abs()
            } else {
                1.0
            });
            targets.push((t.clone(), w));
        }
        for (name, _) in &spec.weights {
            let known = signals.iter().any(|s| &s.name == name)
                || targets.iter().any(|(t, _)| &t.metric == name);
            if !known {
                return Err(FitError::Weight {
                    name: name.clone(),
                    message: "is neither a fitted signal nor a target".into(),
                });
            }
        }
        let residuals: usize =
            signals.iter().map(|s| s.values.len()).sum::<usize>() + targets.len();
        if residuals == 0 {
            return Err(FitError::Setup(
                "nothing to fit to: give --data with output columns, or --target METRIC=VALUE"
                    .into(),
            ));
        }
        if residuals < parameters.len() {
            return Err(FitError::Setup(format!(
                "{residuals} residual{} (measured samples and targets) for {} parameters: a fit needs at least as many residuals as parameters",
                if residuals == 1 { "" } else { "s" },
                parameters.len()
            )));
        }

        // what a point's evaluation simulates
        let needs_grid = targets.iter().any(|(t, _)| t.source != Source::Modes);
        let full = targets.iter().any(|(t, _)| t.source == Source::Summary)
            || signals.iter().any(|s| !ender.contains(&s.name));
        let output = if full {
            spacearm::Output::Full
        } else {
            spacearm::Output::Ender
        };
        let (sim_times, data_rows, grid_rows) = sample_plan(
            &times,
            needs_grid.then(|| model.sample_times()),
            !signals.is_empty(),
        );

        let problem = Problem {
            base,
            name: model.name.clone(),
            parameters,
            times,
            signals,
            targets,
            output,
            sim_times,
            data_rows,
            grid_rows,
            options: spec.options,
            evaluations: AtomicUsize::new(0),
        };
        // every modes target exists (cheap: a linearization); the summary's are checked at the
        // first evaluation
        let doc = problem
            .modes_document(model)
            .map_err(FitError::Evaluation)?;
        for (t, _) in &problem.targets {
            if t.source == Source::Modes
                && let Err(ReadError::Missing(e)) = t.read(&doc)
            {
                return Err(FitError::Target {
                    metric: t.metric.clone(),
                    message: e,
                });
            }
        }
        Ok(problem)
    }

    /// The number of residuals m.
    pub fn residual_count(&self) -> usize {
        self.signals.iter().map(|s| s.values.len()).sum::<usize>() + self.targets.len()
    }

    /// The external values x of internal u.
    fn external(&self, u: &[f64]) -> Vec<f64> {
        self.parameters
            .iter()
            .zip(u)
            .map(|(p, &u)| p.spec.to_external(u))
            .collect()
    }

    /// The model with the parameters at x.
    fn model_at(&self, x: &[f64]) -> Result<Model, String> {
        let mut t = self.base.clone();
        for (p, &v) in self.parameters.iter().zip(x) {
            for key in &p.keys {
                spacearm::key_path::set_key_path(&mut t, key, toml::Value::Float(v))
                    .map_err(|e| format!("{key}: {e}"))?;
            }
        }
        let scenario: Scenario = toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| e.message().trim().to_string())?;
        let mut model = Model::new(&scenario).map_err(|e| e.to_string())?;
        model.name = self.name.clone();
        Ok(model)
    }

    /// The `modes --json` document of `model` as JSON.
    fn modes_document(&self, model: &Model) -> Result<serde_json::Value, String> {
        let (bare, captured) =
            crate::modes::analyses(model, Linearization::Tangent).map_err(|e| e.to_string())?;
        serde_json::to_value(crate::modes::document(
            Linearization::Tangent,
            &bare,
            captured.as_ref(),
        ))
        .map_err(|e| e.to_string())
    }

    /// The residuals at external x.
    fn evaluate(&self, x: &[f64], stop: &dyn Fn() -> bool) -> Result<Evaluation, PointError> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let model = self.model_at(x).map_err(PointError::Undefined)?;
        // simulate at the measured instants (and the grid), when anything needs it
        let sim = if self.sim_times.is_empty() {
            None
        } else {
            let r = spacearm::simulate_at(
                &model,
                &spacearm::SimOptions {
                    output: self.output.clone(),
                },
                &self.sim_times,
                &mut |_| !stop(),
            );
            match r {
                Ok(s) => Some(s),
                Err(spacearm::SimError::Cancelled { .. }) if stop() => {
                    return Err(PointError::Cancelled);
                }
                Err(e) => return Err(PointError::Undefined(format!("the simulation failed: {e}"))),
            }
        };
        let mut residuals = Vec::with_capacity(self.residual_count());
        let mut simulated = Vec::with_capacity(self.signals.len());
        if let Some(sim) = &sim {
            for s in &self.signals {
                let col = sim
                    .trajectory
                    .column(&s.name)
                    .ok_or_else(|| PointError::Undefined(format!("no column {}", s.name)))?;
                let ys: Vec<f64> = s.samples.iter().map(|&k| col[self.data_rows[k]]).collect();
                residuals.extend(ys.iter().zip(&s.values).map(|(y, v)| s.weight * (y - v)));
                simulated.push(ys);
            }
        }
        // the targets' documents, each made once
        let mut modes_doc = None;
        let mut summary_doc = None;
        let mut targets = Vec::with_capacity(self.targets.len());
        for (t, w) in &self.targets {
            let doc = match t.source {
                Source::Modes => {
                    if modes_doc.is_none() {
                        modes_doc =
                            Some(self.modes_document(&model).map_err(PointError::Undefined)?);
                    }
                    modes_doc.as_ref()
                }
                Source::Metrics | Source::Summary => {
                    if summary_doc.is_none() {
                        let sim = sim.as_ref().expect("a target of the summary simulates");
                        summary_doc = Some(
                            self.summary_document(&model, sim, t.source)
                                .map_err(PointError::Undefined)?,
                        );
                    }
                    summary_doc.as_ref()
                }
            }
            .expect("made above");
            let v = t.read(doc).map_err(|e| match e {
                ReadError::Missing(m) => PointError::BadTarget(
                    t.metric.clone(),
                    format!("{m} (a path of summary.json or of modes --json)"),
                ),
                ReadError::Null(_) => PointError::Undefined(format!("target `{}`: {e}", t.metric)),
            })?;
            residuals.push(w * (v - t.value));
            targets.push(v);
        }
        if let Some(bad) = residuals.iter().position(|r| !r.is_finite()) {
            return Err(PointError::Undefined(format!(
                "residual {bad} is not finite"
            )));
        }
        Ok(Evaluation {
            residuals,
            simulated,
            targets,
        })
    }

    /// The summary document (or only its `metrics`, by `source`) of the grid rows of `sim`.
    fn summary_document(
        &self,
        model: &Model,
        sim: &spacearm::Simulation,
        source: Source,
    ) -> Result<serde_json::Value, String> {
        let traj = &sim.trajectory;
        let grid = Trajectory {
            names: traj.names.clone(),
            columns: traj
                .columns
                .iter()
                .map(|c| self.grid_rows.iter().map(|&k| c[k]).collect())
                .collect(),
        };
        if source == Source::Metrics && self.output == spacearm::Output::Ender {
            let m = crate::summary::metrics(model, &grid).map_err(|e| e.to_string())?;
            return Ok(
                serde_json::json!({ "metrics": serde_json::to_value(m).map_err(|e| e.to_string())? }),
            );
        }
        let sim = spacearm::Simulation {
            trajectory: grid,
            stats: sim.stats,
            captures: sim.captures.clone(),
        };
        let s = crate::summary::summarize(model, &sim, 0.0).map_err(|e| e.to_string())?;
        serde_json::to_value(s).map_err(|e| e.to_string())
    }

    /// The Jacobian ∂r/∂u at u (r = r(u)), its columns on `jobs` threads in parallel.
    fn jacobian(
        &self,
        u: &[f64],
        r: &[f64],
        interrupted: Interrupted<'_>,
    ) -> Result<DMatrix<f64>, FitError> {
        let p = u.len();
        let mut jac = DMatrix::zeros(r.len(), p);
        let result = runner::run(
            p,
            self.options.jobs.clamp(1, p),
            p,
            interrupted,
            |j, stop| {
                let h = self.options.step * u[j].abs().max(self.parameters[j].step_scale);
                let mut why = String::new();
                // forward, else backward
                for dir in [1.0, -1.0] {
                    let mut v = u.to_vec();
                    v[j] += dir * h;
                    match self.evaluate(&self.external(&v), &|| stop.should_stop()) {
                        Ok(e) => {
                            let col: Vec<f64> = e
                                .residuals
                                .iter()
                                .zip(r)
                                .map(|(a, b)| (a - b) / (v[j] - u[j]))
                                .collect();
                            return Ok(col);
                        }
                        Err(PointError::Cancelled) => return Err(TaskError::Cancelled),
                        Err(PointError::Undefined(e) | PointError::BadTarget(_, e)) => why = e,
                    }
                }
                let x = self.parameters[j].spec.to_external(u[j]);
                Err(TaskError::Failed(FitError::Evaluation(format!(
                    "the model cannot be evaluated on either side of {} = {x} (for the Jacobian): {why}",
                    self.parameters[j].spec.key
                ))))
            },
            |j, col: Vec<f64>| {
                jac.column_mut(j).copy_from_slice(&col);
                Ok(())
            },
        );
        match result {
            Ok(()) => Ok(jac),
            Err(Stopped::Failed { error, .. }) => Err(error),
            Err(Stopped::Interrupted(s)) => Err(FitError::Interrupted(s)),
            Err(Stopped::Panicked { message, .. }) => Err(FitError::Evaluation(format!(
                "internal error (a bug, please report it): {message}"
            ))),
        }
    }
}

/// The simulation's instants for `measured` times and an optional `grid`: (the sorted union,
/// the row of each measured time, the row of each grid time).
fn sample_plan(
    measured: &[f64],
    grid: Option<Vec<f64>>,
    series: bool,
) -> (Vec<f64>, Vec<usize>, Vec<usize>) {
    let measured: &[f64] = if series { measured } else { &[] };
    let Some(grid) = grid else {
        return (measured.to_vec(), (0..measured.len()).collect(), Vec::new());
    };
    let mut all: Vec<f64> = measured.iter().chain(&grid).copied().collect();
    all.sort_by(f64::total_cmp);
    all.dedup();
    let row = |t: &f64| {
        all.binary_search_by(|a| a.total_cmp(t))
            .expect("in the union")
    };
    let data_rows = measured.iter().map(row).collect();
    let grid_rows = grid.iter().map(row).collect();
    (all, data_rows, grid_rows)
}

/// The sample standard deviation (n − 1; 0 for one sample).
fn std_dev(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return 0.0;
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// Resolve every parameter against the resolved scenario table.
fn resolve_parameters(
    base: &toml::Table,
    given: &[FitParameter],
) -> Result<Vec<Resolved>, FitError> {
    let mut out: Vec<Resolved> = Vec::new();
    for p in given {
        let bad = |message: String| FitError::Parameter {
            key: p.key.clone(),
            message,
        };
        let keys = p.expand(base)?;
        let mut initial = None;
        for key in &keys {
            let v = parameter::get(base, key).ok_or_else(|| {
                // the message of set_key_path names what exists there
                let mut t = base.clone();
                match spacearm::key_path::set_key_path(&mut t, key, toml::Value::Float(0.0)) {
                    Err(e) => bad(format!("{e}")),
                    Ok(_) => bad(format!("`{key}` is not in the resolved scenario (an optional key that is absent: give it a value in the scenario first)")),
                }
            })?;
            let x = match v {
                toml::Value::Float(x) => *x,
                toml::Value::Integer(_) => {
                    return Err(bad(format!(
                        "`{key}` is an integer; only real-valued keys can be fitted"
                    )));
                }
                other => {
                    return Err(bad(format!(
                        "`{key}` is {} {}, not a number",
                        if other.type_str().starts_with(['a', 'e', 'i', 'o', 'u']) {
                            "an"
                        } else {
                            "a"
                        },
                        other.type_str()
                    )));
                }
            };
            match initial {
                None => initial = Some(x),
                Some(x0) if x0 != x => {
                    return Err(bad(format!(
                        "its elements differ ({x0} and {x} at `{key}`); one parameter for all of them needs one starting value"
                    )));
                }
                _ => {}
            }
        }
        let initial = initial.expect("expand gives at least one key");
        if !p.inside(initial) {
            return Err(bad(format!(
                "the scenario's value {initial} (the initial guess) must lie strictly inside the bounds {}",
                p.bounds_text()
            )));
        }
        for q in &out {
            if let Some(k) = keys
                .iter()
                .find(|k| q.keys.iter().any(|o| crate::sweep::overlaps(o, k)))
            {
                return Err(bad(format!(
                    "`{k}` is also set by the parameter `{}`",
                    q.spec.key
                )));
            }
        }
        let step_scale = match p.bounds {
            Bounds::None if initial != 0.0 => initial.abs(),
            _ => 1.0,
        };
        out.push(Resolved {
            spec: p.clone(),
            keys,
            initial,
            step_scale,
        });
    }
    Ok(out)
}

/// Run the fit. `interrupted` reports a signal (the CLI's handler, Python's Ctrl-C).
///
/// `Ok` also for a fit that did not converge (`document.converged` false): its last state.
pub fn fit(problem: &Problem, interrupted: Interrupted<'_>) -> Result<Fit, FitError> {
    let stopped = || interrupted().is_some();
    let u0: Vec<f64> = problem
        .parameters
        .iter()
        .map(|p| p.spec.to_internal(p.initial))
        .collect();
    let mut fatal: Option<FitError> = None;
    let mut residuals = |u: &[f64]| -> Result<Option<Vec<f64>>, ()> {
        match problem.evaluate(&problem.external(u), &stopped) {
            Ok(e) => Ok(Some(e.residuals)),
            Err(PointError::Undefined(_) | PointError::BadTarget(..)) => Ok(None),
            Err(PointError::Cancelled) => Err(()),
        }
    };
    // the initial point must be defined: say why not
    let initial = match problem.evaluate(&problem.external(&u0), &stopped) {
        Ok(e) => e,
        Err(PointError::Cancelled) => {
            return Err(FitError::Interrupted(interrupted().unwrap_or(2)));
        }
        Err(PointError::Undefined(why)) => {
            return Err(FitError::Evaluation(format!(
                "cannot evaluate the scenario at its own values (the initial guess): {why}"
            )));
        }
        Err(PointError::BadTarget(metric, message)) => {
            return Err(FitError::Target { metric, message });
        }
    };
    drop(initial);
    let mut jacobian = |u: &[f64], r: &[f64]| -> Result<DMatrix<f64>, ()> {
        problem.jacobian(u, r, interrupted).map_err(|e| {
            fatal = Some(e);
        })
    };
    let result = lm::minimize(&u0, &mut residuals, &mut jacobian, &problem.options.lm);
    let result = match result {
        Ok(r) => r,
        Err(_) => {
            return Err(fatal.unwrap_or(FitError::Interrupted(interrupted().unwrap_or(2))));
        }
    };
    // the final Jacobian and the evaluation at the solution
    let jac = problem.jacobian(&result.x, &result.residuals, interrupted)?;
    let x = problem.external(&result.x);
    let at = match problem.evaluate(&x, &stopped) {
        Ok(e) => e,
        Err(PointError::Cancelled) => {
            return Err(FitError::Interrupted(interrupted().unwrap_or(2)));
        }
        Err(PointError::Undefined(why) | PointError::BadTarget(_, why)) => {
            return Err(FitError::Evaluation(format!("at the solution: {why}")));
        }
    };
    let model = problem.model_at(&x).map_err(FitError::Evaluation)?;
    let document = document(problem, &result, &jac, &x, &at);
    let signals = problem
        .signals
        .iter()
        .zip(&at.simulated)
        .map(|(s, sim)| {
            let mut fitted = vec![f64::NAN; problem.times.len()];
            let mut measured = vec![f64::NAN; problem.times.len()];
            for ((&k, &y), &v) in s.samples.iter().zip(sim).zip(&s.values) {
                fitted[k] = y;
                measured[k] = v;
            }
            SignalFit {
                name: s.name.clone(),
                t: problem.times.clone(),
                measured,
                fitted,
                weight: s.weight,
            }
        })
        .collect();
    let targets = problem
        .targets
        .iter()
        .zip(&at.targets)
        .map(|((t, _), &v)| (t.metric.clone(), t.value, v))
        .collect();
    Ok(Fit {
        document,
        model,
        signals,
        targets,
        termination: result.termination.describe(&problem.options.lm),
    })
}

/// The document: parameters, uncertainties, correlations, warnings.
fn document(
    problem: &Problem,
    result: &lm::LmResult,
    jac_u: &DMatrix<f64>,
    x: &[f64],
    at: &Evaluation,
) -> FitDocument {
    let p = x.len();
    let m = at.residuals.len();
    let ss: f64 = at.residuals.iter().map(|r| r * r).sum();
    let mut warnings = Vec::new();
    let keys: Vec<&str> = problem
        .parameters
        .iter()
        .map(|q| q.spec.key.as_str())
        .collect();
    if !result.termination.converged() {
        warnings.push(format!(
            "the fit did not converge ({}); the values are its last state",
            result.termination.describe(&problem.options.lm)
        ));
    }

    // J_x = J_u diag(du/dx); scaled to unit columns: J_x = A S, S = diag(‖J_x,j‖)
    let mut jx = jac_u.clone();
    for j in 0..p {
        let d = problem.parameters[j].spec.derivative(result.x[j]);
        jx.column_mut(j).scale_mut(1.0 / d);
    }
    let norms: Vec<f64> = (0..p).map(|j| jx.column(j).norm()).collect();
    let mut undefined = vec![false; p];
    for j in 0..p {
        if !(norms[j] > 0.0 && norms[j].is_finite()) {
            undefined[j] = true;
            warnings.push(format!(
                "{} is not identifiable from these data: the residuals do not change with it",
                keys[j]
            ));
        }
    }
    let mut a = jx.clone();
    for j in 0..p {
        if !undefined[j] {
            a.column_mut(j).scale_mut(1.0 / norms[j]);
        } else {
            a.column_mut(j).fill(0.0);
        }
    }
    // (AᵀA)⁻¹ by the SVD of A, null directions found and named
    let svd = a.clone().svd(false, true);
    let v = svd.v_t.expect("Vᵀ was requested").transpose();
    let smax = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let mut inv = DMatrix::<f64>::zeros(p, p);
    for (i, &s) in svd.singular_values.iter().enumerate() {
        let col = v.column(i);
        if s > RANK_TOLERANCE * smax {
            inv += col * col.transpose() / (s * s);
        } else {
            let involved: Vec<usize> = (0..p)
                .filter(|&j| !undefined[j] && col[j].abs() > 0.1)
                .collect();
            if involved.is_empty() {
                continue;
            }
            for &j in &involved {
                undefined[j] = true;
            }
            let names: Vec<&str> = involved.iter().map(|&j| keys[j]).collect();
            warnings.push(format!(
                "{} cannot be identified together from these data: the residuals do not change along a combination of them (fix some, or add data that separate them)",
                names.join(", ")
            ));
        }
    }
    let dof = m.saturating_sub(p);
    let s2 = if dof > 0 { ss / dof as f64 } else { f64::NAN };
    if dof == 0 {
        warnings.push(format!(
            "as many residuals as parameters ({m}): no degrees of freedom are left to estimate the residual variance, so there are no standard errors"
        ));
    }
    let tq = if dof > 0 {
        student_t::quantile(0.975, dof as f64)
    } else {
        f64::NAN
    };
    // Cov(x) = s² S⁻¹ (AᵀA)⁻¹ S⁻¹
    let cov = |i: usize, j: usize| s2 * inv[(i, j)] / (norms[i] * norms[j]);
    let stderr: Vec<Option<f64>> = (0..p)
        .map(|j| {
            let se = cov(j, j).sqrt();
            (!undefined[j] && se.is_finite()).then_some(se)
        })
        .collect();
    let correlation: Vec<Vec<Option<f64>>> = (0..p)
        .map(|i| {
            (0..p)
                .map(|j| match (stderr[i], stderr[j]) {
                    (Some(a), Some(b)) if a > 0.0 && b > 0.0 => Some(if i == j {
                        1.0
                    } else {
                        (cov(i, j) / (a * b)).clamp(-1.0, 1.0)
                    }),
                    _ => None,
                })
                .collect()
        })
        .collect();
    for i in 0..p {
        for j in i + 1..p {
            if let Some(r) = correlation[i][j]
                && r.abs() >= CORRELATION_WARNING
            {
                warnings.push(format!(
                    "{} and {} are strongly correlated (ρ = {r:.3}): the data determine a combination of them better than either",
                    keys[i], keys[j]
                ));
            }
        }
    }
    for j in 0..p {
        if let Some(se) = stderr[j]
            && x[j] != 0.0
            && se >= x[j].abs()
        {
            warnings.push(format!(
                "{} is poorly determined: its standard error {se:.3e} is at least its value {:.6e}",
                keys[j], x[j]
            ));
        }
        if let Some(b) = problem.parameters[j].spec.at_bound(x[j]) {
            warnings.push(format!(
                "{} is at its bound {b}: the data push it out of its range, and its interval is not meaningful",
                keys[j]
            ));
        }
    }
    let parameters = Parameters(
        problem
            .parameters
            .iter()
            .enumerate()
            .map(|(j, q)| {
                (
                    q.spec.key.clone(),
                    ParameterResult {
                        value: x[j],
                        initial: q.initial,
                        stderr: stderr[j],
                        ci95: stderr[j].map(|se| [x[j] - tq * se, x[j] + tq * se]),
                    },
                )
            })
            .collect(),
    );
    FitDocument {
        converged: result.termination.converged(),
        iterations: result.iterations,
        evaluations: problem.evaluations.load(Ordering::Relaxed),
        cost: 0.5 * ss,
        rms_residual: (ss / m as f64).sqrt(),
        parameters,
        correlation,
        warnings,
    }
}
