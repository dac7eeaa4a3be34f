//! `spacearm frf SCENARIO --input IN --output OUT`: the frequency response of the linear model.

use std::io::Write;

use anyhow::{Context, anyhow};
use serde::Serialize;
use spacearm::linearize::{Attached, FrfInput, linearize};
use spacearm::modes::{ModalAnalysis, analyze};

use crate::cli::FrfArgs;
use crate::error::{CliError, CliResult, ResultExt};
use crate::staging::Staging;

/// The command's name in the output manifest.
const COMMAND: &str = "frf";

/// The CSV written by `--out`.
pub const FRF_CSV: &str = "frf.csv";

/// `--json`, and the columns of `frf.csv`.
#[derive(Serialize)]
struct FrfJson<'a> {
    input: &'a str,
    output: &'a str,
    linearization: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    amplitude: Option<f64>,
    frequency_hz: Vec<f64>,
    magnitude: Vec<f64>,
    phase_deg: Vec<f64>,
    real: Vec<f64>,
    imag: Vec<f64>,
}

/// Compute, print and optionally write the frequency response.
pub fn frf(args: &FrfArgs) -> CliResult<()> {
    let model = super::load_scenario(&args.scenario)?;
    let rule = super::modes::rule(&args.linearization)?;
    let attached = if args.captured {
        Attached::Captured
    } else {
        Attached::Bare
    };
    let lin = linearize(&model, rule, attached).bad_input()?;
    // the inputs of this model's kind of base (a free base takes forces and a torque)
    let input = lin.frf_input(&args.input).ok_or_else(|| {
        let names: Vec<&str> = lin.frf_inputs().iter().map(|i| i.name()).collect();
        let why = match (FrfInput::from_name(&args.input), model.is_free()) {
            (None, _) => format!("unknown input `{}`", args.input),
            (Some(_), true) => format!(
                "`{}` is an input of a prescribed base, and this scenario's base is free",
                args.input
            ),
            (Some(_), false) => format!(
                "`{}` is an input of a free base (`[base] free = true`), and this scenario's base is prescribed",
                args.input
            ),
        };
        CliError::bad_input(anyhow!("--input: {why}; expected one of {}", names.join(", ")))
    })?;
    let row = lin.output_index(&args.output).ok_or_else(|| {
        CliError::bad_input(anyhow!(
            "--output: unknown output `{}`; expected one of {}",
            args.output,
            lin.outputs.join(", ")
        ))
    })?;
    let analysis = analyze(&lin);
    let freqs = frequencies(args, &analysis)?;
    let h = lin.frequency_response(input, row, &freqs);
    if h.iter().all(|z| z.re == 0.0 && z.im == 0.0) {
        super::note(&format!(
            "note: H = 0 at every frequency: {} does not reach {} in the linear model \
             (phase written as 0)",
            input.name(),
            args.output
        ));
    }
    let phase = unwrapped_phase_deg(&h);
    let json = FrfJson {
        input: input.name(),
        output: &args.output,
        linearization: rule.name(),
        amplitude: rule.amplitude(),
        magnitude: h.iter().map(|z| z.norm()).collect(),
        phase_deg: phase,
        real: h.iter().map(|z| z.re).collect(),
        imag: h.iter().map(|z| z.im).collect(),
        frequency_hz: freqs,
    };
    if let Some(out) = &args.out {
        write_out(out, &json, &analysis, input, &model.name)?;
    }
    let text = if args.json {
        let mut t = serde_json::to_string_pretty(&json).failure()?;
        t.push('\n');
        t
    } else {
        table(&json, input)
    };
    std::io::stdout().write_all(text.as_bytes()).failure()
}

/// The log-spaced frequencies of `--from`, `--to`, `--points` (bad input if they do not fit).
fn frequencies(args: &FrfArgs, analysis: &ModalAnalysis) -> CliResult<Vec<f64>> {
    let top = analysis
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .fold(0.0, f64::max);
    let from = args.from.unwrap_or(0.1);
    let to = args.to.unwrap_or(if top > 0.0 { 5.0 * top } else { 100.0 });
    if !(from.is_finite() && from > 0.0) {
        return Err(CliError::bad_input(anyhow!(
            "--from must be a positive, finite frequency (Hz), got {from}"
        )));
    }
    if !(to.is_finite() && to > from) {
        return Err(CliError::bad_input(anyhow!(
            "--to must be a finite frequency above --from ({from} Hz), got {to}"
        )));
    }
    let n = args.points as usize;
    // f_k = from·(to/from)^(k/(n−1))
    Ok((0..n)
        .map(|k| {
            if n == 1 {
                from
            } else {
                from * (to / from).powf(k as f64 / (n - 1) as f64)
            }
        })
        .collect())
}

/// arg H in degrees, unwrapped along the frequencies (jumps of more than 180° removed).
fn unwrapped_phase_deg(h: &[nalgebra::Complex<f64>]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(h.len());
    for z in h {
        // arg 0 is taken as 0 (atan2 of signed zeros would give ±180°)
        let mut p = if z.re == 0.0 && z.im == 0.0 {
            0.0
        } else {
            z.im.atan2(z.re).to_degrees()
        };
        if let Some(&prev) = out.last() {
            p += 360.0 * ((prev - p) / 360.0).round();
        }
        out.push(p);
    }
    out
}

/// The unit of an output.
fn output_unit(output: &str) -> &'static str {
    if output.starts_with("theta") {
        "rad"
    } else {
        "m"
    }
}

/// The text table.
fn table(j: &FrfJson<'_>, input: FrfInput) -> String {
    let mut t = format!(
        "frequency response {} -> {} ({} per {}; friction: {})\n  {:>12}  {:>14}  {:>10}\n",
        j.input,
        j.output,
        output_unit(j.output),
        input.unit(),
        j.linearization,
        "f (Hz)",
        "|H|",
        "phase (°)"
    );
    for k in 0..j.frequency_hz.len() {
        t.push_str(&format!(
            "  {:>12.5}  {:>14.6e}  {:>10.3}\n",
            j.frequency_hz[k], j.magnitude[k], j.phase_deg[k]
        ));
    }
    t
}

/// `--out DIR`: `frf.csv` and the Bode diagram, atomically.
fn write_out(
    out: &std::path::Path,
    j: &FrfJson<'_>,
    analysis: &ModalAnalysis,
    input: FrfInput,
    name: &str,
) -> CliResult<()> {
    let staging = Staging::begin(out, COMMAND)?;
    let csv = staging.path().join(FRF_CSV);
    let write = || -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&csv)?);
        w.write_all(b"frequency_hz,magnitude,phase_deg,real,imag\n")?;
        for k in 0..j.frequency_hz.len() {
            for (i, x) in [
                j.frequency_hz[k],
                j.magnitude[k],
                j.phase_deg[k],
                j.real[k],
                j.imag[k],
            ]
            .into_iter()
            .enumerate()
            {
                if i > 0 {
                    w.write_all(b",")?;
                }
                crate::timeseries::write_number(&mut w, x)?;
            }
            w.write_all(b"\n")?;
        }
        w.flush()
    };
    write()
        .with_context(|| format!("cannot write `{}`", csv.display()))
        .failure()?;
    let markers = crate::figures::mode_markers(&analysis.modes, None);
    for ext in ["png", "svg"] {
        let path = staging.path().join(format!("bode.{ext}"));
        spacearm_plot::bode(
            &path,
            &format!(
                "{}: {} → {} (friction: {})",
                name, j.input, j.output, j.linearization
            ),
            &j.frequency_hz,
            &j.magnitude,
            &j.phase_deg,
            &format!("|H| ({} per {})", output_unit(j.output), input.unit()),
            &markers,
        )
        .with_context(|| format!("cannot draw `{}`", path.display()))
        .failure()?;
    }
    staging.commit()
}
