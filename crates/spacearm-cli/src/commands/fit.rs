//! `spacearm fit SCENARIO --data MEASURED.csv --parameter KEY ...`: the parameters that
//! reproduce a measured response or published numbers, with their uncertainties.
//!
//! The fit itself is `spacearm_study::fit` (the same as Python's `Scenario.fit`); this command
//! reads the inputs, prints the document and writes `--out DIR`: `scenario.toml` (fitted),
//! `fit.json` and `fit.png`/`fit.svg` (measured vs fitted signals and their residuals).

use std::io::Write;
use std::path::Path;

use anyhow::{Context, anyhow};
use spacearm_plot::{Panel, Series};
use spacearm_study::fit::{
    self, Fit, FitError, FitOptions, FitParameter, FitSpec, Measured, Target,
};

use crate::cli::FitArgs;
use crate::error::{CliError, CliResult, ResultExt};
use crate::input::escape;
use crate::staging::Staging;
use crate::{interrupt, output};

/// The command's name in the output manifest.
const COMMAND: &str = "fit";

/// The document written by `--out`.
pub const FIT_JSON: &str = "fit.json";

/// Read the inputs, fit, print, write.
pub fn fit(args: &FitArgs) -> CliResult<()> {
    let model = super::load_scenario(&args.scenario)?;
    let spec = spec(args)?;
    let problem = fit::Problem::new(&model, &spec).map_err(|e| fit_error(e, args))?;
    interrupt::phase("building");
    interrupt::check()?;
    // the output folder is checked and locked before any work (and dropped unwritten if the
    // fit fails)
    let staging = match &args.out {
        Some(out) => Some(Staging::begin(out, COMMAND)?),
        None => None,
    };
    if !args.quiet {
        super::note(&format!(
            "{}: fitting {} parameter{} to {} residual{}",
            escape(&model.name),
            spec.parameters.len(),
            if spec.parameters.len() == 1 { "" } else { "s" },
            problem.residual_count(),
            if problem.residual_count() == 1 {
                ""
            } else {
                "s"
            }
        ));
    }
    // the simulations ask for a signal as they go
    let interrupted = || {
        interrupt::phase("integrating");
        interrupt::requested()
    };
    let result = fit::fit(&problem, &interrupted).map_err(|e| fit_error(e, args))?;

    // a fit that did not converge: its last state on stdout, exit 1, nothing written
    let converged = result.document.converged;
    if converged && let Some(staging) = staging {
        interrupt::phase("writing");
        interrupt::check()?;
        write_out(staging, &result, &args.scenario)?;
    }
    let text = if args.json {
        let mut t = serde_json::to_string_pretty(&result.document).failure()?;
        t.push('\n');
        t
    } else {
        table(&model.name, &result)
    };
    std::io::stdout().write_all(text.as_bytes()).failure()?;
    if !converged {
        return Err(CliError::failure(anyhow!(
            "{}: the fit did not converge: {} (its last state is printed above{})",
            escape(&model.name),
            result.termination,
            if args.out.is_some() {
                "; --out was not written"
            } else {
                ""
            }
        )));
    }
    if !args.quiet
        && let Some(out) = &args.out
    {
        super::note(&format!(
            "{}: {} -> {}",
            escape(&model.name),
            result.termination,
            escape(&out.display().to_string())
        ));
    }
    Ok(())
}

/// The fit's specification from the arguments (each mistake bad input, naming its flag).
fn spec(args: &FitArgs) -> CliResult<FitSpec> {
    let data = match &args.data {
        Some(path) => {
            let text = crate::input::read_text(path, "measured data file")?;
            let measured = Measured::parse_csv(&text).map_err(|e| {
                CliError::bad_input(anyhow!("{}: {e}", escape(&path.display().to_string())))
            })?;
            Some(measured)
        }
        None => None,
    };
    let parameters = args
        .parameter
        .iter()
        .map(|p| FitParameter::parse(p).map_err(|e| fit_error(e, args)))
        .collect::<CliResult<Vec<_>>>()?;
    let targets = args
        .target
        .iter()
        .map(|t| Target::parse(t).map_err(|e| fit_error(e, args)))
        .collect::<CliResult<Vec<_>>>()?;
    let weights = args
        .weights
        .iter()
        .map(|w| parse_weight(w))
        .collect::<CliResult<Vec<_>>>()?;
    let p = parameters.len();
    let mut options = FitOptions {
        // the Jacobian's columns run in parallel: at most one thread per parameter
        jobs: crate::runner::threads(args.jobs, p),
        ..FitOptions::default()
    };
    options.lm.max_iterations = args.max_iterations as usize;
    Ok(FitSpec {
        parameters,
        data,
        signals: args.signals.clone(),
        targets,
        weights,
        options,
    })
}

/// `NAME=W`: the weight of a signal or a target's residuals.
fn parse_weight(text: &str) -> CliResult<(String, f64)> {
    let bad = |m: String| CliError::bad_input(anyhow!("--weights {m}"));
    let (name, w) = text
        .rsplit_once('=')
        .ok_or_else(|| bad(format!("{text}: expected NAME=WEIGHT, e.g. ender_dy=1000")))?;
    let w: f64 = w.trim().parse().map_err(|_| {
        bad(format!(
            "{}: the weight must be a number, got {w:?}",
            name.trim()
        ))
    })?;
    Ok((name.trim().to_string(), w))
}

/// The library's error as the command's: the user's mistakes exit 2 (naming the flag or the
/// file), failures 1.
fn fit_error(e: FitError, args: &FitArgs) -> CliError {
    match e {
        FitError::Interrupted(s) => CliError::interrupted(s),
        FitError::Data { .. } => {
            let file = args
                .data
                .as_deref()
                .map_or_else(|| "the data".to_string(), |p| p.display().to_string());
            CliError::bad_input(anyhow!("{}: {e}", escape(&file)))
        }
        FitError::Parameter { key, message } => {
            CliError::bad_input(anyhow!("--parameter {key}: {message}"))
        }
        FitError::Target { metric, message } => {
            CliError::bad_input(anyhow!("--target {metric}: {message}"))
        }
        FitError::Weight { name, message } => {
            CliError::bad_input(anyhow!("--weights {name}: {message}"))
        }
        e if e.is_bad_input() => CliError::bad_input(e),
        e => CliError::failure(e),
    }
}

/// The text table: the parameters with their intervals, the targets, the warnings.
fn table(name: &str, f: &Fit) -> String {
    let d = &f.document;
    let mut t = format!(
        "{}: fit {} after {} iterations ({} evaluations): {}\n  cost ½‖r‖² = {:.6e}, rms residual = {:.6e}\n",
        escape(name),
        if d.converged {
            "converged"
        } else {
            "DID NOT CONVERGE"
        },
        d.iterations,
        d.evaluations,
        f.termination,
        d.cost,
        d.rms_residual
    );
    let width = d
        .parameters
        .0
        .iter()
        .map(|(k, _)| k.len())
        .max()
        .unwrap_or(9)
        .max(9);
    t.push_str(&format!(
        "  {:<width$}  {:>14}  {:>14}  {:>11}  95 % interval\n",
        "parameter", "value", "initial", "stderr"
    ));
    for (key, p) in &d.parameters.0 {
        t.push_str(&format!(
            "  {:<width$}  {:>14}  {:>14}  {:>11}  {}\n",
            escape(key),
            significant(p.value, 8),
            significant(p.initial, 8),
            p.stderr.map_or("—".to_string(), |s| significant(s, 3)),
            p.ci95.map_or("—".to_string(), |[a, b]| format!(
                "[{}, {}]",
                significant(a, 6),
                significant(b, 6)
            ))
        ));
    }
    if !f.targets.is_empty() {
        let width = f
            .targets
            .iter()
            .map(|t| t.0.len())
            .max()
            .unwrap_or(6)
            .max(6);
        t.push_str(&format!(
            "  {:<width$}  {:>14}  {:>14}\n",
            "target", "wanted", "fitted"
        ));
        for (metric, wanted, got) in &f.targets {
            t.push_str(&format!(
                "  {:<width$}  {:>14}  {:>14}\n",
                escape(metric),
                significant(*wanted, 8),
                significant(*got, 8)
            ));
        }
    }
    for w in &d.warnings {
        t.push_str(&format!("  warning: {}\n", escape(w)));
    }
    t
}

/// `x` to `digits` significant digits: positional for 1e-3 ≤ |x| < 1e6, scientific otherwise.
fn significant(x: f64, digits: usize) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() {
        format!("{x}")
    } else if (1e-3..1e6).contains(&a) {
        let decimals = (digits as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.*e}", digits - 1)
    }
}

/// `--out DIR`: the fitted scenario, `fit.json` and the figures, atomically.
fn write_out(staging: Staging, f: &Fit, input: &Path) -> CliResult<()> {
    output::write_resolved_scenario(&staging.path().join("scenario.toml"), &f.model, input)
        .failure()?;
    output::write_json(&staging.path().join(FIT_JSON), &f.document).failure()?;
    if !f.signals.is_empty() {
        for ext in ["png", "svg"] {
            let path = staging.path().join(format!("fit.{ext}"));
            figure(&path, f, &f.model.name)
                .with_context(|| format!("cannot draw `{}`", path.display()))
                .failure()?;
        }
    }
    staging.commit()
}

/// One row per fitted signal: measured and fitted on the left, the residual on the right.
fn figure(path: &Path, f: &Fit, name: &str) -> anyhow::Result<()> {
    let mut panels = Vec::new();
    for s in &f.signals {
        let unit = if s.name.starts_with("theta") {
            "rad"
        } else if s.name.starts_with("ender_") {
            "m"
        } else {
            "SI"
        };
        // the measured samples only (NaN cells are not drawn)
        let rows: Vec<usize> = (0..s.t.len())
            .filter(|&k| !s.measured[k].is_nan())
            .collect();
        let t: Vec<f64> = rows.iter().map(|&k| s.t[k]).collect();
        let pick = |v: &[f64]| rows.iter().map(|&k| v[k]).collect::<Vec<f64>>();
        let (measured, fitted) = (pick(&s.measured), pick(&s.fitted));
        let residual: Vec<f64> = fitted.iter().zip(&measured).map(|(a, b)| a - b).collect();
        panels.push(Panel {
            title: format!("{}: measured and fitted", s.name),
            x_label: "t (s)".into(),
            y_label: format!("{} ({unit})", s.name),
            series: vec![
                Series::new("measured", t.clone(), measured),
                Series::new("fitted", t.clone(), fitted),
            ],
            events: vec![],
        });
        panels.push(Panel {
            title: format!("{}: residual (fitted − measured)", s.name),
            x_label: "t (s)".into(),
            y_label: format!("residual ({unit})"),
            series: vec![Series::new("residual", t, residual)],
            events: vec![],
        });
    }
    spacearm_plot::grid(path, &format!("{name}: measured vs fitted"), &panels, 2)?;
    Ok(())
}
