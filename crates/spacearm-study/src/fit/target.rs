//! Targets: a scalar of `summary.json` or of `modes --json` that the fit should reproduce.
//!
//! `METRIC=VALUE`, with METRIC a path into one of the two documents: dotted names, arrays
//! indexed from 0 (`metrics.ender_dy.final_offset`, `modes[0].frequency_hz`,
//! `modes_captured[0].damped_frequency_hz`, `poles[1].real`, `energy.friction_dissipation`).
//! Paths that start with `modes`, `modes_captured`, `poles` or `poles_captured` are read from
//! the `modes --json` document (the `tangent` rule, the same modes as `summary.json`'s), which
//! needs no simulation; `metrics.*` needs a simulation with the ender output; any other path a
//! full simulation and its summary. `timing` (and the `wall_time_s` of earlier versions) is not
//! a target (it is not a function of the parameters).

use super::FitError;

/// Where a target's value comes from (and so what computing it costs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Source {
    /// The `modes --json` document: a linearization, no simulation.
    Modes,
    /// `summary.json`'s `metrics`: a simulation with the ender output.
    Metrics,
    /// Anything else of `summary.json`: a simulation with the full output.
    Summary,
}

/// One target.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// The path as given.
    pub metric: String,
    pub value: f64,
    pub source: Source,
    /// The path, split: (name, index).
    segments: Vec<(String, Option<usize>)>,
}

fn bad(metric: &str, message: impl Into<String>) -> FitError {
    FitError::Target {
        metric: metric.to_string(),
        message: message.into(),
    }
}

impl Target {
    /// Parse `METRIC=VALUE`.
    pub fn parse(text: &str) -> Result<Target, FitError> {
        let Some((metric, value)) = text.rsplit_once('=') else {
            return Err(bad(
                text.trim(),
                "expected METRIC=VALUE, e.g. modes[0].frequency_hz=4.3",
            ));
        };
        let metric = metric.trim();
        let value = match value.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                return Err(bad(
                    metric,
                    format!("the value must be a finite number, got {:?}", value.trim()),
                ));
            }
        };
        Target::new(metric, value)
    }

    /// The target `metric` = `value`.
    pub fn new(metric: &str, value: f64) -> Result<Target, FitError> {
        if !value.is_finite() {
            return Err(bad(
                metric,
                format!("the value must be a finite number, got {value}"),
            ));
        }
        let mut segments = Vec::new();
        for part in metric.split('.') {
            let (name, index) = match part.split_once('[') {
                Some((n, rest)) => {
                    let i = rest
                        .strip_suffix(']')
                        .and_then(|x| x.parse::<usize>().ok())
                        .ok_or_else(|| bad(metric, format!("bad index in `{part}`")))?;
                    (n, Some(i))
                }
                None => (part, None),
            };
            if name.is_empty() {
                return Err(bad(metric, "empty name in the path"));
            }
            segments.push((name.to_string(), index));
        }
        let first = segments[0].0.as_str();
        let source = match first {
            "modes" | "modes_captured" | "poles" | "poles_captured" => Source::Modes,
            "metrics" => Source::Metrics,
            "timing" | "wall_time_s" => {
                return Err(bad(
                    metric,
                    "the wall time is not a function of the parameters",
                ));
            }
            _ => Source::Summary,
        };
        Ok(Target {
            metric: metric.to_string(),
            value,
            source,
            segments,
        })
    }

    /// The target's number in `doc` (the document of its source, as JSON).
    pub fn read(&self, doc: &serde_json::Value) -> Result<f64, ReadError> {
        self.walk(doc)
            .map_err(ReadError::Missing)?
            .ok_or_else(|| ReadError::Null(self.metric.clone()))
    }

    /// The number at the path (`None`: null there), or why the path does not lead to a number.
    fn walk(&self, doc: &serde_json::Value) -> Result<Option<f64>, String> {
        let mut here = doc;
        let mut walked = String::new();
        for (name, index) in &self.segments {
            let obj = here
                .as_object()
                .ok_or_else(|| format!("`{walked}` is not a table"))?;
            here = obj.get(name).ok_or_else(|| {
                let keys: Vec<&str> = obj.keys().map(String::as_str).collect();
                format!(
                    "no `{name}` {}(there: {})",
                    if walked.is_empty() {
                        String::new()
                    } else {
                        format!("in `{walked}` ")
                    },
                    keys.join(", ")
                )
            })?;
            if !walked.is_empty() {
                walked.push('.');
            }
            walked.push_str(name);
            if let Some(i) = index {
                let arr = here
                    .as_array()
                    .ok_or_else(|| format!("`{walked}` is not an array"))?;
                here = arr.get(*i).ok_or_else(|| {
                    format!(
                        "`{walked}` has {} element{}, no index {i}",
                        arr.len(),
                        if arr.len() == 1 { "" } else { "s" }
                    )
                })?;
                walked.push_str(&format!("[{i}]"));
            }
        }
        match here {
            serde_json::Value::Number(n) => n
                .as_f64()
                .map(Some)
                .ok_or_else(|| format!("`{walked}` is not a number")),
            serde_json::Value::Bool(b) => Ok(Some(if *b { 1.0 } else { 0.0 })),
            serde_json::Value::Null => Ok(None),
            other => Err(format!("`{walked}` is not a number but {}", kind(other))),
        }
    }
}

/// Why a target has no number in a document.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ReadError {
    /// The path does not lead to a number (which part, and what is there instead): the same
    /// for every value of the parameters, so a mistake in the path.
    Missing(String),
    /// The path leads to null at these parameters (a settling time of a signal that has not
    /// settled): the target is undefined here.
    Null(String),
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadError::Missing(m) => write!(f, "{m}"),
            ReadError::Null(p) => write!(
                f,
                "`{p}` is null at these parameters (a settling time of a signal that has not settled, for instance)"
            ),
        }
    }
}

fn kind(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Object(_) => "a table",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::String(_) => "a string",
        _ => "another value",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_reads_paths() {
        let t = Target::parse("modes[0].frequency_hz=4.3").unwrap();
        assert_eq!((t.source, t.value), (Source::Modes, 4.3));
        let doc = serde_json::json!({"modes": [{"frequency_hz": 4.1}], "metrics": {"x": null, "ok": true}});
        assert_eq!(t.read(&doc), Ok(4.1));
        let msg = |m: &str| {
            Target::parse(m)
                .unwrap()
                .read(&doc)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            Target::parse("metrics.ender_dy.final_offset = 0.0075")
                .unwrap()
                .source,
            Source::Metrics
        );
        assert_eq!(
            Target::parse("energy.work_load=1").unwrap().source,
            Source::Summary
        );
        assert_eq!(
            msg("modes[3].frequency_hz=1"),
            "`modes` has 1 element, no index 3"
        );
        assert_eq!(
            Target::parse("metrics.x=1").unwrap().read(&doc),
            Err(ReadError::Null("metrics.x".into()))
        );
        assert_eq!(msg("metrics.y=1"), "no `y` in `metrics` (there: ok, x)");
        assert_eq!(msg("metrics=1"), "`metrics` is not a number but a table");
        for bad in [
            "modes[0].frequency_hz",
            "a=nan",
            "a=x",
            "wall_time_s=1",
            "timing.integrating_s=1",
            "a[x]=1",
            "a..b=1",
        ] {
            assert!(Target::parse(bad).is_err(), "{bad}");
        }
    }
}
