//! The figures of one case, and the overview grid of several.
//!
//! | file                      | content                                                         |
//! |---------------------------|-----------------------------------------------------------------|
//! | `displacement.{png,svg}`  | ender displacement x and y in the base frame (mm) against time  |
//! | `spectrogram_dy.{png,svg}`| STFT amplitude of the y displacement (mm), like the paper's Figs. 3b, d, f |
//! | `spectrum_dy.{png,svg}`   | amplitude spectrum of the y displacement, modal frequencies marked |
//! | `angles.{png,svg}`        | joint angles θᵢ (°) against time                                 |
//! | `torques.{png,svg}`       | generalized forces by source (spring, friction, load, base, Coriolis) of each joint (N·m), one panel per joint |
//!
//! Every time plot marks each load pulse's start and end and each capture by a dashed grey
//! vertical line ([`events`]).
//!
//! Every spectrum, spectrogram and PSD stops at [`max_frequency`] (`[analysis] max_frequency`,
//! by default the smaller of 2× the highest undamped mode and the Nyquist frequency).
//! Spectrogram: Hann window of four periods of the lowest damped mode (at most a quarter of the
//! record), 93.75 % overlap, zero-padded to 8× the window, each segment's mean removed (so a
//! static offset does not swamp the vibration), power scaling (a sine of amplitude A reads
//! A²/2 mm², SciPy's `scaling='spectrum'`) shown in dB re 1 mm² over a 60 dB range. Spectrum:
//! Hann window over the whole record, mean removed, zero-padded to 4× the record, with each
//! mode's damped (f_d) and undamped (f_n) frequency marked.

use std::path::Path;

use anyhow::{Context, Result};
use spacearm::Model;
use spacearm::Simulation;
use spacearm::modes::Mode;
use spacearm_plot::{ColourScale, Event, GridStyle, Marker, Panel, Series};
use spacearm_signal::{
    Detrend, SpectrogramScaling, SpectrumOptions, StftOptions, Window, amplitude_spectrum,
    spectrogram,
};

/// Highest frequency of every spectrum, spectrogram and PSD figure (Hz): `[analysis]
/// max_frequency`, or by default the smaller of 2× the highest undamped mode (bare or with the
/// targets attached) and the output's Nyquist frequency.
pub fn max_frequency(model: &Model) -> f64 {
    let nyquist = 0.5 * model.output_rate;
    if let Some(f) = model.analysis.max_frequency {
        return f;
    }
    let top = |m: Option<Vec<Mode>>| {
        m.and_then(|m| m.last().map(|x| x.frequency_hz))
            .unwrap_or(0.0)
    };
    let highest = top(spacearm::modes::modes(model).ok())
        .max(top(spacearm::modes::modes_captured(model).ok().flatten()));
    if highest > 0.0 {
        (2.0 * highest).min(nyquist)
    } else {
        nyquist
    }
}

/// Spectrogram window (s): four periods of the lowest mode with a damped frequency (its Hann
/// main lobe, 4/T wide, then clears 0 Hz), at most a quarter of the record and at least 16
/// samples.
fn spectrogram_window_s(model: &Model, modes: &[Mode]) -> f64 {
    let lowest = modes
        .iter()
        .map(|m| m.damped_frequency_hz)
        .find(|f| *f > 0.0)
        .or_else(|| modes.iter().map(|m| m.frequency_hz).find(|f| *f > 0.0));
    let quarter = 0.25 * model.duration;
    let shortest = 16.0 / model.output_rate;
    lowest
        .map_or(quarter, |f| 4.0 / f)
        .min(quarter)
        .max(shortest)
}

/// The instants every time plot marks: each load pulse's start and end (a load table's first
/// and last time), each capture.
pub fn events(model: &Model) -> Vec<Event> {
    let mut e: Vec<Event> = Vec::new();
    for l in &model.loads {
        let (start, end) = match l {
            spacearm::Load::Pulse(p) => (p.start, p.end()),
            spacearm::Load::Table(t) => t.table.span(),
        };
        e.push(Event::new(start, "pulse"));
        e.push(Event::new(end, "end"));
    }
    for c in &model.captures {
        e.push(Event::new(c.time, "capture"));
    }
    e.sort_by(|a, b| a.x.total_cmp(&b.x));
    e
}

/// A column of the trajectory, or an error naming it.
fn column<'a>(sim: &'a Simulation, name: &str) -> Result<&'a [f64]> {
    sim.trajectory
        .column(name)
        .with_context(|| format!("the trajectory has no column `{name}`"))
}

/// The joint angles (°) and the generalized forces by source of each joint (N·m).
fn joint_figures(dir: &Path, model: &Model, sim: &Simulation, events: &[Event]) -> Result<()> {
    let t = column(sim, "t")?.to_vec();
    let name = &model.name;
    let mut angles: Vec<Series> = (1..=model.n())
        .map(|i| {
            let y = column(sim, &format!("theta{i}"))?
                .iter()
                .map(|x| x.to_degrees())
                .collect();
            Ok(Series::new(format!("θ{i}"), t.clone(), y))
        })
        .collect::<Result<_>>()?;
    // the base angle θ₀ too when it is a result (a free base) or a measurement (a replayed
    // motion); the paper's figures stay as they were
    if model.free_base.is_some() || model.base.motion.is_some() {
        let y = column(sim, "base_angle")?
            .iter()
            .map(|x| x.to_degrees())
            .collect();
        angles.push(Series::new("θ₀ (base)", t.clone(), y));
    }
    for ext in ["png", "svg"] {
        let path = dir.join(format!("angles.{ext}"));
        spacearm_plot::time_series_with_events(
            &path,
            &format!("{name}: joint angles"),
            "Time (s)",
            "Joint angle (°)",
            &angles,
            events,
        )
        .with_context(|| format!("cannot draw `{}`", path.display()))?;
    }
    let mut sources = vec![
        ("spring", "tau_spring"),
        ("friction", "tau_friction"),
        ("load", "tau_load"),
        ("base", "tau_base"),
        ("Coriolis", "tau_coriolis"),
    ];
    // the drives' torques when there are drives (the paper's figures stay as they were)
    if model.joints.iter().any(|j| j.drive.is_some()) {
        sources.push(("drive", "tau_drive"));
    }
    let panels: Vec<Panel> = (1..=model.n())
        .map(|i| {
            let series = sources
                .iter()
                .map(|(label, col)| {
                    Ok(Series::new(
                        *label,
                        t.clone(),
                        column(sim, &format!("{col}{i}"))?.to_vec(),
                    ))
                })
                .collect::<Result<_>>()?;
            Ok(Panel {
                title: format!("joint {i}"),
                x_label: "Time (s)".into(),
                y_label: "Torque (N·m)".into(),
                series,
                events: events.to_vec(),
            })
        })
        .collect::<Result<_>>()?;
    for ext in ["png", "svg"] {
        let path = dir.join(format!("torques.{ext}"));
        spacearm_plot::grid_with_style(
            &path,
            &format!("{name}: generalized forces by source"),
            &panels,
            2,
            GridStyle {
                share_y_per_row: true,
            },
        )
        .with_context(|| format!("cannot draw `{}`", path.display()))?;
    }
    Ok(())
}

/// t (s), ender dx and dy (mm) of a simulation.
pub fn displacement_mm(sim: &Simulation) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let col = |n: &str| {
        sim.trajectory
            .column(n)
            .with_context(|| format!("the trajectory has no column `{n}`"))
    };
    let t = col("t")?.to_vec();
    let dx = col("ender_dx")?.iter().map(|x| x * 1e3).collect();
    let dy = col("ender_dy")?.iter().map(|x| x * 1e3).collect();
    Ok((t, dx, dy))
}

/// Write the figures of one case into `dir` (PNG and SVG each).
pub fn case_figures(
    dir: &Path,
    model: &Model,
    sim: &Simulation,
    modes: &[Mode],
    modes_captured: Option<&[Mode]>,
) -> Result<()> {
    let (t, dx, dy) = displacement_mm(sim)?;
    let name = &model.name;
    let events = events(model);
    for ext in ["png", "svg"] {
        let path = dir.join(format!("displacement.{ext}"));
        spacearm_plot::time_series_with_events(
            &path,
            &format!("{name}: ender displacement from its rest position (base frame)"),
            "Time (s)",
            "Displacement (mm)",
            &[
                Series::new("ender x", t.clone(), dx.clone()),
                Series::new("ender y", t.clone(), dy.clone()),
            ],
            &events,
        )
        .with_context(|| format!("cannot draw `{}`", path.display()))?;
    }

    joint_figures(dir, model, sim, &events)?;
    spectrogram_figure(dir, model, modes, &dy)?;
    spectrum_figure(dir, model, &dy, &mode_markers(modes, modes_captured))?;
    Ok(())
}

/// `spectrogram_dy`: the STFT power of dy (mm), window adapted to the lowest mode.
fn spectrogram_figure(dir: &Path, model: &Model, modes: &[Mode], dy: &[f64]) -> Result<()> {
    let (fs, name) = (model.output_rate, &model.name);
    // spectrogram of dy: each segment's mean removed (the static offset is no vibration),
    // window adapted to the lowest mode
    let fmax = max_frequency(model);
    let seg = ((spectrogram_window_s(model, modes) * fs).round() as usize).clamp(2, dy.len());
    let opts = StftOptions {
        window: Window::Hann,
        segment_len: seg,
        overlap: seg - (seg / 16).max(1),
        nfft: Some(8 * seg),
        detrend: Detrend::Constant,
        scaling: SpectrogramScaling::Power,
    };
    let sg = spectrogram(dy, fs, &opts).context("spectrogram of ender_dy")?;
    // a signal that is identically zero (an arm at rest, a load along the arm) has no dB scale
    let any_power = sg.values.iter().any(|v| *v > 0.0);
    let (scale, label) = if any_power {
        (
            ColourScale::Decibel { floor_db: -60.0 },
            "Power (dB re 1 mm²)",
        )
    } else {
        (ColourScale::Linear, "Power (mm²)")
    };
    for ext in ["png", "svg"] {
        let path = dir.join(format!("spectrogram_dy.{ext}"));
        spacearm_plot::spectrogram(
            &path,
            &format!("{name}: spectrogram of the y displacement"),
            &sg.times_s,
            &sg.frequencies_hz,
            &sg.values,
            &spacearm_plot::SpectrogramStyle {
                max_freq_hz: Some(fmax),
                colour_scale: scale,
                colourbar_label: label,
            },
        )
        .with_context(|| format!("cannot draw `{}`", path.display()))?;
    }

    Ok(())
}

/// `spectrum_dy`: the amplitude spectrum of dy (mm) with the modes marked.
fn spectrum_figure(dir: &Path, model: &Model, dy: &[f64], markers: &[Marker]) -> Result<()> {
    let (fs, name, fmax) = (model.output_rate, &model.name, max_frequency(model));
    // amplitude spectrum of dy with the modal frequencies
    let sp = amplitude_spectrum(
        dy,
        fs,
        &SpectrumOptions {
            window: Window::Hann,
            detrend: Detrend::Constant,
            nfft: Some(4 * dy.len().next_power_of_two()),
        },
    )
    .context("spectrum of ender_dy")?;
    for ext in ["png", "svg"] {
        let path = dir.join(format!("spectrum_dy.{ext}"));
        spacearm_plot::spectrum(
            &path,
            &format!("{name}: amplitude spectrum of the y displacement (modes marked)"),
            &sp.frequencies_hz,
            &sp.amplitudes,
            "Amplitude (mm)",
            &spacearm_plot::SpectrumStyle {
                markers,
                max_freq_hz: Some(fmax),
                log_y: sp.amplitudes.iter().any(|a| *a > 0.0),
            },
        )
        .with_context(|| format!("cannot draw `{}`", path.display()))?;
    }
    Ok(())
}

/// Markers of the modes: the damped frequency f_d of each (when it has one) and its undamped
/// frequency f_n, for the bare arm and with the targets attached (′).
pub fn mode_markers(modes: &[Mode], modes_captured: Option<&[Mode]>) -> Vec<Marker> {
    let mut markers = Vec::new();
    let mut add = |list: &[Mode], prime: &str| {
        for (i, m) in list.iter().enumerate() {
            let k = i + 1;
            if m.damped_frequency_hz > 0.0 {
                markers.push(Marker::new(
                    m.damped_frequency_hz,
                    format!("f_d{k}{prime} = {:.2} Hz", m.damped_frequency_hz),
                ));
            }
            markers.push(Marker::new(
                m.frequency_hz,
                format!("f_n{k}{prime} = {:.2} Hz", m.frequency_hz),
            ));
        }
    };
    add(modes, "");
    if let Some(mc) = modes_captured {
        add(mc, "′");
    }
    markers
}

/// Figures of each random base disturbance (the paper's Figs. 6 and 8): its time history
/// `disturbance{j}.{png,svg}` and its PSD `disturbance{j}_psd.{png,svg}` — the Welch estimate
/// of the realization beside the target S(f_k) = A_k²/(2Δf). Returns the file stems written.
pub fn disturbance_figures(dir: &Path, model: &Model) -> Result<Vec<String>> {
    let t = model.sample_times();
    let fs = model.output_rate;
    let mut stems = Vec::new();
    for (j, d) in model.base.disturbances.iter().enumerate() {
        let (label, unit) = match d.channel() {
            spacearm::Channel::RotationRate => ("rotation rate δω_z", "rad/s"),
            spacearm::Channel::AccelerationX => ("acceleration δa_x", "m/s²"),
            spacearm::Channel::AccelerationY => ("acceleration δa_y", "m/s²"),
            spacearm::Channel::ForceX => ("base force δF_x", "N"),
            spacearm::Channel::ForceY => ("base force δF_y", "N"),
            spacearm::Channel::Torque => ("base torque δM_z", "N·m"),
        };
        let x: Vec<f64> = t.iter().map(|&tk| d.sample(tk).value).collect();
        let stem = format!("disturbance{j}");
        for ext in ["png", "svg"] {
            let path = dir.join(format!("{stem}.{ext}"));
            spacearm_plot::time_series_with_events(
                &path,
                &format!(
                    "{}: base disturbance {j} ({}, seed {})",
                    model.name,
                    d.spectrum().name(),
                    d.seed()
                ),
                "Time (s)",
                &format!("{label} ({unit})"),
                &[Series::new(label, t.clone(), x.clone())],
                &events(model),
            )
            .with_context(|| format!("cannot draw `{}`", path.display()))?;
        }
        // PSD: Welch of the realization (4 s segments or the record) and the target
        let seg = ((4.0 * fs).round() as usize).clamp(2, x.len());
        let w = spacearm_signal::welch(&x, fs, &spacearm_signal::WelchOptions::new(seg))
            .context("Welch PSD of the disturbance")?;
        let df = d.frequency_step();
        let (tf, tp): (Vec<f64>, Vec<f64>) = d
            .components()
            .map(|(f, a, _)| (f, a * a / (2.0 * df)))
            .unzip();
        let fmax = (tf.last().copied().unwrap_or(0.0) * 1.5).max(max_frequency(model));
        let keep = |f: &f64| *f <= fmax;
        let (wf, wp): (Vec<f64>, Vec<f64>) = w
            .frequencies_hz
            .iter()
            .zip(&w.psd)
            .filter(|(f, _)| keep(f))
            .map(|(f, p)| (*f, *p))
            .unzip();
        for ext in ["png", "svg"] {
            let path = dir.join(format!("{stem}_psd.{ext}"));
            spacearm_plot::time_series(
                &path,
                &format!("{}: PSD of base disturbance {j}", model.name),
                "Frequency (Hz)",
                &format!("PSD (({unit})²/Hz)"),
                &[
                    Series::new("realization (Welch)", wf.clone(), wp.clone()),
                    Series::new("target", tf.clone(), tp.clone()),
                ],
            )
            .with_context(|| format!("cannot draw `{}`", path.display()))?;
        }
        stems.push(stem.clone());
        stems.push(format!("{stem}_psd"));
    }
    Ok(stems)
}

/// One case of the overview: name, t (s), dx (mm), dy (mm), its events.
pub type OverviewCase = (String, Vec<f64>, Vec<f64>, Vec<f64>, Vec<Event>);

/// The overview grid: one panel per case (x and y displacement, mm), three columns, the y axes
/// shared along each row (the paper's cases: one excitation per row), events marked.
pub fn overview(dir: &Path, title: &str, cases: &[OverviewCase]) -> Result<()> {
    let panels: Vec<Panel> = cases
        .iter()
        .map(|(name, t, dx, dy, events)| Panel {
            title: name.clone(),
            x_label: "Time (s)".into(),
            y_label: "Displacement (mm)".into(),
            series: vec![
                Series::new("ender x", t.clone(), dx.clone()),
                Series::new("ender y", t.clone(), dy.clone()),
            ],
            events: events.clone(),
        })
        .collect();
    for ext in ["png", "svg"] {
        let path = dir.join(format!("overview.{ext}"));
        spacearm_plot::grid_with_style(
            &path,
            title,
            &panels,
            3,
            GridStyle {
                share_y_per_row: true,
            },
        )
        .with_context(|| format!("cannot draw `{}`", path.display()))?;
    }
    Ok(())
}

/// One case of the free-vs-prescribed figure: name, then t (s) and dy (mm) on the prescribed
/// base, t (s) and dy (mm) on the free base, and the case's events.
pub type FreeCase = (String, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<Event>);

/// `free_vs_prescribed.png` (and `.svg`): one panel per case, the ender's y displacement (base
/// frame, mm) on the prescribed base and on the free-floating base, three columns, the y axes
/// shared along each row, events marked.
pub fn free_vs_prescribed(dir: &Path, cases: &[FreeCase]) -> Result<()> {
    let panels: Vec<Panel> = cases
        .iter()
        .map(|(name, tp, dyp, tf, dyf, events)| Panel {
            title: name.clone(),
            x_label: "Time (s)".into(),
            y_label: "Ender y (mm)".into(),
            series: vec![
                Series::new("prescribed base", tp.clone(), dyp.clone()),
                Series::new("free-floating base", tf.clone(), dyf.clone()),
            ],
            events: events.clone(),
        })
        .collect();
    for ext in ["png", "svg"] {
        let path = dir.join(format!("free_vs_prescribed.{ext}"));
        spacearm_plot::grid_with_style(
            &path,
            "Ender y displacement: the paper's prescribed base and a free-floating spacecraft",
            &panels,
            3,
            GridStyle {
                share_y_per_row: true,
            },
        )
        .with_context(|| format!("cannot draw `{}`", path.display()))?;
    }
    Ok(())
}
