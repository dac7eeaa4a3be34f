//! The sweep file: parsed with the position of every key, and checked before any planning.
//!
//! Every error names the file, line, column and key (`sweep.toml:7:9: parameter[1].count:
//! …`), like a scenario error.

use std::path::Path;

use anyhow::anyhow;
use serde::Deserialize;
use toml::Spanned;

use crate::error::{CliError, CliResult};
use crate::input::escape;

use spacearm_study::sweep::overlaps;
pub use spacearm_study::sweep::{Domain, MAX_RUNS, Mode, Parameter, SweepSpec};

/// The sweep file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    scenario: Spanned<String>,
    #[serde(default)]
    mode: Option<Spanned<String>>,
    samples: Option<Spanned<i64>>,
    seed: Option<Spanned<i64>>,
    #[serde(rename = "parameter", default)]
    parameters: Vec<Spanned<ParamFile>>,
}

/// `[[parameter]]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParamFile {
    key: Spanned<String>,
    values: Option<Spanned<Vec<toml::Value>>>,
    range: Option<Spanned<[f64; 2]>>,
    count: Option<Spanned<i64>>,
}

/// A checked sweep file.
#[derive(Debug)]
pub struct Sweep {
    /// The sweep file as given (for messages).
    pub file: String,
    /// The scenario file, relative to the sweep file's folder resolved.
    pub scenario: std::path::PathBuf,
    /// 1-based line of `scenario`.
    pub scenario_line: usize,
    /// The mode and the parameters.
    pub spec: SweepSpec,
}

/// An error at byte `at` of the sweep file, about `key`.
pub fn located(
    file: &str,
    text: &str,
    at: usize,
    key: &str,
    msg: impl std::fmt::Display,
) -> CliError {
    let (line, column) = line_col(text, at);
    let key = if key.is_empty() { "(document)" } else { key };
    CliError::bad_input(anyhow!(
        "{}:{line}:{column}: {}: {msg}",
        escape(file),
        escape(key)
    ))
}

/// 1-based line and column of byte `at`.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Read and check the sweep file `path` (bad input, exit code 2, on any mistake).
pub fn load(path: &Path) -> CliResult<Sweep> {
    let text = crate::input::read_text(path, "sweep file")?;
    let file = path.to_string_lossy().into_owned();
    let err = |at: usize, key: &str, msg: String| located(&file, &text, at, key, msg);
    let raw: SweepFile = toml::from_str(&text).map_err(|e| {
        let at = e.span().map_or(0, |s| s.start);
        err(at, "", e.message().trim().to_string())
    })?;
    let mode = mode(&raw, &err)?;
    let parameters = parameters(&raw, &text, mode, &err)?;
    if mode == Mode::Grid {
        check_grid_size(&parameters, &err)?;
    }
    let base_dir = path.parent().unwrap_or(Path::new("."));
    Ok(Sweep {
        scenario: base_dir.join(raw.scenario.get_ref()),
        scenario_line: line_col(&text, raw.scenario.span().start).0,
        file,
        spec: SweepSpec { mode, parameters },
    })
}

/// An error at a byte offset of the sweep file, about a key (see [`located`]).
type Located<'a> = dyn Fn(usize, &str, String) -> CliError + 'a;

/// `mode` with what it needs: grid (no `samples`, `seed`) or random (`samples`, optional `seed`).
fn mode(raw: &SweepFile, err: &Located<'_>) -> CliResult<Mode> {
    match raw.mode.as_ref().map(|m| (m.get_ref().as_str(), m.span())) {
        None | Some(("grid", _)) => {
            for (name, given) in [
                ("samples", raw.samples.as_ref().map(|s| s.span())),
                ("seed", raw.seed.as_ref().map(|s| s.span())),
            ] {
                if let Some(span) = given {
                    return Err(err(
                        span.start,
                        name,
                        format!("`{name}` is for random mode (mode = \"random\")"),
                    ));
                }
            }
            Ok(Mode::Grid)
        }
        Some(("random", span)) => {
            let samples = raw.samples.as_ref().ok_or_else(|| {
                err(
                    span.start,
                    "samples",
                    "random mode needs `samples` (the number of runs)".into(),
                )
            })?;
            let n = *samples.get_ref();
            if n < 1 || n as u64 > MAX_RUNS {
                return Err(err(
                    samples.span().start,
                    "samples",
                    format!("must be 1 to {MAX_RUNS} runs, got {n}"),
                ));
            }
            let seed = match &raw.seed {
                None => 0,
                Some(s) if *s.get_ref() >= 0 => *s.get_ref() as u64,
                Some(s) => {
                    return Err(err(
                        s.span().start,
                        "seed",
                        format!("must not be negative, got {}", s.get_ref()),
                    ));
                }
            };
            Ok(Mode::Random {
                samples: n as u64,
                seed,
            })
        }
        Some((other, span)) => Err(err(
            span.start,
            "mode",
            format!(
                "unknown mode {:?}; expected \"grid\" or \"random\"",
                escape(other)
            ),
        )),
    }
}

/// The `[[parameter]]` tables: at least one, each key non-empty and swept by one parameter only,
/// each with a domain that fits the mode.
fn parameters(
    raw: &SweepFile,
    text: &str,
    mode: Mode,
    err: &Located<'_>,
) -> CliResult<Vec<Parameter>> {
    if raw.parameters.is_empty() {
        return Err(err(
            0,
            "parameter",
            "the sweep has no [[parameter]] table".into(),
        ));
    }
    let mut parameters: Vec<Parameter> = Vec::new();
    for (i, p) in raw.parameters.iter().enumerate() {
        let line = line_col(text, p.span().start).0;
        let p = p.get_ref();
        let name = |field: &str| format!("parameter[{i}].{field}");
        let key = p.key.get_ref().trim().to_string();
        if key.is_empty() {
            return Err(err(
                p.key.span().start,
                &name("key"),
                "is empty; give a key path such as \"joint[0].stiffness\"".into(),
            ));
        }
        // the same key twice would label rows with values that were overwritten
        if let Some(other) = parameters.iter().position(|q| overlaps(&q.key, &key)) {
            let q = &parameters[other];
            return Err(err(
                p.key.span().start,
                &name("key"),
                format!(
                    "`{}` is also set by parameter[{other}] (`{}`, line {}); each value may be swept by one parameter only",
                    escape(&key),
                    escape(&q.key),
                    q.line
                ),
            ));
        }
        let domain = domain(p, mode, &name)
            .map_err(|(span, field, msg)| err(span.start, &name(field), msg))?;
        parameters.push(Parameter { key, domain, line });
    }
    Ok(parameters)
}

/// A grid of at most [`MAX_RUNS`] runs.
fn check_grid_size(parameters: &[Parameter], err: &Located<'_>) -> CliResult<()> {
    let mut total: u64 = 1;
    for p in parameters {
        total = total.saturating_mul(p.domain.len());
    }
    if total <= MAX_RUNS {
        return Ok(());
    }
    let counts: Vec<String> = parameters
        .iter()
        .map(|p| p.domain.len().to_string())
        .collect();
    Err(err(
        0,
        "parameter",
        format!(
            "the grid has {} runs ({}); at most {MAX_RUNS}: use fewer values or mode = \"random\"",
            if total == u64::MAX {
                "more than 1.8e19".to_string()
            } else {
                total.to_string()
            },
            counts.join(" × ")
        ),
    ))
}

type FieldError = (std::ops::Range<usize>, &'static str, String);

/// The domain of one parameter, or the field that is wrong.
fn domain(p: &ParamFile, mode: Mode, name: &dyn Fn(&str) -> String) -> Result<Domain, FieldError> {
    let _ = name;
    match (&p.values, &p.range, &p.count) {
        (Some(v), None, None) => {
            if v.get_ref().is_empty() {
                return Err((v.span(), "values", "is empty".into()));
            }
            Ok(Domain::List(v.get_ref().clone()))
        }
        (None, Some(r), count) => {
            let [low, high] = *r.get_ref();
            if !(low.is_finite() && high.is_finite() && low <= high) {
                return Err((
                    r.span(),
                    "range",
                    format!("must be [low, high] with finite low ≤ high, got [{low}, {high}]"),
                ));
            }
            match (mode, count) {
                (Mode::Grid, Some(c)) => {
                    let n = *c.get_ref();
                    if n < 1 || n as u64 > MAX_RUNS {
                        return Err((
                            c.span(),
                            "count",
                            format!("must be 1 to {MAX_RUNS}, got {n}"),
                        ));
                    }
                    Ok(Domain::Grid {
                        low,
                        high,
                        count: n as u64,
                    })
                }
                (Mode::Grid, None) => Err((
                    r.span(),
                    "count",
                    "a `range` in grid mode needs `count` (the number of evenly spaced values)"
                        .into(),
                )),
                (Mode::Random { .. }, None) => Ok(Domain::Range { low, high }),
                (Mode::Random { .. }, Some(c)) => Err((
                    c.span(),
                    "count",
                    "`count` is for grid mode; random mode draws `samples` values".into(),
                )),
            }
        }
        _ => {
            let span = p.key.span();
            Err((
                span,
                "values",
                "give either `values = [...]` or `range = [low, high]` (with `count` in grid mode)"
                    .into(),
            ))
        }
    }
}
