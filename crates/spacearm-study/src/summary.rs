//! `summary.json`: the scalar results of one simulation.
//!
//! [`summarize`] builds a [`Summary`] from a model and its simulation; the JSON keys are the
//! field names, in declaration order. To add a group of results (such as response metrics), add
//! a field to [`Summary`] and fill it in [`summarize`]. [`metrics`] alone needs only the
//! `ender_dx` and `ender_dy` columns (any output); a group whose columns the output lacks is
//! left out of the summary.

use serde::Serialize;
use spacearm::Model;
use spacearm::{CaptureRecord, Simulation, Trajectory};

pub use crate::SPACEARM_VERSION;
use crate::StudyError;

type Result<T> = std::result::Result<T, StudyError>;

/// Everything `summary.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Case name.
    pub name: String,
    /// Version of spacearm that wrote the file.
    pub spacearm_version: String,
    /// Number of links N.
    pub n_links: usize,
    /// Simulated time (s).
    pub duration: f64,
    /// Output sample rate (Hz).
    pub output_rate: f64,
    /// Number of output samples (rows of `timeseries.csv`).
    pub samples: usize,
    /// Ender displacement along the base x axis (m); left out when the output lacks it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ender_dx: Option<PeakFinal>,
    /// Ender displacement along the base y axis (m); left out when the output lacks it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ender_dy: Option<PeakFinal>,
    /// Integrator settings and statistics.
    pub solver: SolverSummary,
    /// One entry per capture, in time order.
    pub captures: Vec<CaptureSummary>,
    /// Energy bookkeeping (J); left out when the output lacks the energy columns.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergySummary>,
    /// Response metrics of the ender displacement (m, s, Hz); left out when the output lacks
    /// `ender_dx` or `ender_dy`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub metrics: Option<Metrics>,
    /// Modes of the arm as given, linearized about rest.
    pub modes: Vec<ModeSummary>,
    /// Modes with every captured target attached (only for scenarios with a capture).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub modes_captured: Option<Vec<ModeSummary>>,
    /// A free-floating base: the coordinates of the modes, the rigid-body modes, the momentum.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub free_base: Option<FreeBaseSummary>,
    /// Wall-clock time of each phase of the command that wrote the file (s): the only values
    /// that differ between two runs of the same input.
    pub timing: Timing,
}

/// `timing`: the wall-clock seconds of each phase of the command, as measured by its writer.
/// `integrating_s` is always there; a phase the writer does not have is left out (the Python
/// module's summary knows only the integration).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Timing {
    /// Reading the scenario and building the model (the disturbances' tables).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub building_s: Option<f64>,
    /// Integrating the equations of motion and filling the output columns.
    pub integrating_s: f64,
    /// The summary: peaks, energy balance, response metrics (spectra), modes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub metrics_s: Option<f64>,
    /// Writing the time series, the resolved scenario, the figures and the viewer (every file
    /// of the case but `summary.json`, written last).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub writing_s: Option<f64>,
    /// The case's whole time: `building_s` plus the time from the end of building to the end of
    /// writing (for `paper`, whose cases wait for a thread once built: from the start of the
    /// case's integration).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub total_s: Option<f64>,
}

/// Peak magnitude and final value of a signal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PeakFinal {
    /// max_k |x_k|.
    pub peak_abs: f64,
    /// x at the last sample.
    #[serde(rename = "final")]
    pub last: f64,
}

impl PeakFinal {
    /// Peak magnitude and last value of `x` (NaN for an empty signal).
    pub fn of(x: &[f64]) -> PeakFinal {
        PeakFinal {
            peak_abs: peak_abs(x),
            last: x.last().copied().unwrap_or(f64::NAN),
        }
    }
}

/// `solver`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolverSummary {
    pub method: String,
    pub rtol: f64,
    pub atol: f64,
    pub accepted_steps: usize,
    pub rejected_steps: usize,
    pub function_evaluations: usize,
    pub segments: usize,
}

/// `metrics`: response metrics of `ender_dx` and `ender_dy`, with the settings that made them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// Tail window for final offsets and amplitudes (s).
    pub tail_s: f64,
    /// Settling band as a fraction of each signal's peak |x|.
    pub band_fraction: f64,
    pub ender_dx: SignalMetrics,
    pub ender_dy: SignalMetrics,
}

/// Metrics of one signal (SI units of the signal: m; s; Hz).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SignalMetrics {
    /// max |x|.
    pub peak_abs: f64,
    /// Mean over the tail window.
    pub final_offset: f64,
    /// Half the peak-to-peak over the tail window.
    pub final_amplitude: f64,
    /// Last time the signal is outside final_offset ± band (s); 0 if never; `null` if it is
    /// still outside in the tail window (then `settled` is false).
    pub settling_time: Option<f64>,
    /// False when the signal is still outside final_offset ± band in the tail window.
    pub settled: bool,
    /// The settling band's half-width (signal unit).
    pub band: f64,
    /// Strongest spectral peaks, strongest first, by the one rule of
    /// `spacearm_signal::dominant_frequencies` (detrended, ≥ 2 bins, ≥ 5 % of the strongest).
    pub dominant_frequencies: Vec<FrequencyAmplitude>,
}

impl SignalMetrics {
    /// The first dominant frequency (the same rule everywhere: summary, runs.csv, results.csv,
    /// the report), NaN if none.
    pub fn main_frequency_hz(&self) -> f64 {
        self.dominant_frequencies
            .first()
            .map_or(f64::NAN, |p| p.frequency_hz)
    }

    /// The five per-signal columns of `runs.csv` and `results.csv`: peak_abs, final_offset,
    /// final_amplitude, settling_time (NaN if not settled), dominant_frequency_hz (the main
    /// frequency).
    pub fn csv_cells(&self) -> [f64; 5] {
        [
            self.peak_abs,
            self.final_offset,
            self.final_amplitude,
            self.settling_time.unwrap_or(f64::NAN),
            self.main_frequency_hz(),
        ]
    }
}

/// One spectral peak.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrequencyAmplitude {
    pub frequency_hz: f64,
    pub amplitude: f64,
}

/// One mode (see `spacearm::modes`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeSummary {
    /// Undamped natural frequency (Hz).
    pub frequency_hz: f64,
    /// Damped frequency (Hz).
    pub damped_frequency_hz: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
    /// Joint-space mode shape (unit length, largest entry positive).
    pub shape: Vec<f64>,
}

/// A rigid-body mode of a free base (see the core's `linearize/free.rs`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RigidModeSummary {
    /// `translation_x`, `translation_y` or `rotation`.
    pub name: &'static str,
    /// 0 (Hz).
    pub frequency_hz: f64,
    /// The motion over `base_x`, `base_y`, `base_angle`, `theta{i}` (unit length).
    pub shape: Vec<f64>,
}

impl RigidModeSummary {
    /// The rigid-body modes of an analysis.
    pub fn of(a: &spacearm::modes::ModalAnalysis) -> Vec<RigidModeSummary> {
        a.rigid_modes
            .iter()
            .map(|r| RigidModeSummary {
                name: r.name,
                frequency_hz: 0.0,
                shape: r.shape.clone(),
            })
            .collect()
    }
}

impl From<&spacearm::modes::Mode> for ModeSummary {
    fn from(m: &spacearm::modes::Mode) -> ModeSummary {
        ModeSummary {
            frequency_hz: m.frequency_hz,
            damped_frequency_hz: m.damped_frequency_hz,
            damping_ratio: m.damping_ratio,
            shape: m.shape.clone(),
        }
    }
}

/// Metrics of `x` sampled at `fs` with the model's `[analysis]` settings.
pub fn signal_metrics(x: &[f64], fs: f64, a: &spacearm::Analysis) -> Result<SignalMetrics> {
    let band = a.band * peak_abs(x);
    let opts = spacearm_signal::MetricsOptions {
        tail_s: a.tail,
        // a signal that is identically zero has a zero band; any positive band then settles at 0
        band: if band > 0.0 { band } else { f64::MIN_POSITIVE },
        dominant_count: a.dominant_count,
    };
    let m = spacearm_signal::response_metrics(x, fs, &opts).map_err(StudyError::Metrics)?;
    Ok(SignalMetrics {
        peak_abs: m.peak_abs,
        final_offset: m.final_offset,
        final_amplitude: m.final_amplitude,
        settling_time: m.settling_time_s,
        settled: m.settling_time_s.is_some(),
        band,
        dominant_frequencies: m
            .dominant
            .iter()
            .map(|p| FrequencyAmplitude {
                frequency_hz: p.frequency_hz,
                amplitude: p.amplitude,
            })
            .collect(),
    })
}

/// `captures[i]`: what happened at one capture.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaptureSummary {
    /// t_c (s).
    pub time: f64,
    /// θ̇ just before and just after (rad/s).
    pub rates_before: Vec<f64>,
    pub rates_after: Vec<f64>,
    /// Kinetic energy relative to the base, just before and just after (J).
    pub kinetic_before: f64,
    pub kinetic_after: f64,
    /// Impulse received by the target, world frame (N·s).
    pub target_impulse: [f64; 2],
    /// A free base: (v_O,x, v_O,y, ω) just before and just after (m/s, rad/s), and the system's
    /// momentum without and with the target (see [`MomentumSummary`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_velocity_before: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_velocity_after: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub momentum_before: Option<MomentumSummary>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub momentum_after: Option<MomentumSummary>,
}

/// Linear (N·s, world) and angular (N·m·s, about the world origin) momentum of the system.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MomentumSummary {
    pub linear: [f64; 2],
    pub angular: f64,
}

impl From<spacearm::Momentum> for MomentumSummary {
    fn from(m: spacearm::Momentum) -> MomentumSummary {
        MomentumSummary {
            linear: m.linear,
            angular: m.angular,
        }
    }
}

/// `free_base` of `summary.json` (free-floating bases only).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FreeBaseSummary {
    /// The coordinates of `modes[].shape` (`base_angle` first with attitude control).
    pub mode_coordinates: Vec<String>,
    /// The rigid-body modes (0 Hz) of the arm as given.
    pub rigid_modes: Vec<RigidModeSummary>,
    /// The system's momentum at the first and the last sample.
    pub momentum_initial: MomentumSummary,
    pub momentum_final: MomentumSummary,
}

impl CaptureSummary {
    /// The summary of one capture; `free` adds the base velocities and momenta.
    pub fn of(c: &CaptureRecord, free: bool) -> CaptureSummary {
        CaptureSummary {
            base_velocity_before: free.then_some(c.base_velocity_before),
            base_velocity_after: free.then_some(c.base_velocity_after),
            momentum_before: free.then(|| c.momentum_before.into()),
            momentum_after: free.then(|| c.momentum_after.into()),
            ..CaptureSummary::from(c)
        }
    }
}

impl From<&CaptureRecord> for CaptureSummary {
    fn from(c: &CaptureRecord) -> CaptureSummary {
        CaptureSummary {
            base_velocity_before: None,
            base_velocity_after: None,
            momentum_before: None,
            momentum_after: None,
            time: c.time,
            rates_before: c.rates_before.clone(),
            rates_after: c.rates_after.clone(),
            kinetic_before: c.kinetic_before,
            kinetic_after: c.kinetic_after,
            target_impulse: c.target_impulse,
        }
    }
}

/// `energy`: the terms of the energy balance at the last sample, and how well it holds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EnergySummary {
    /// max_k |energy_residual_k| (J).
    pub max_abs_residual: f64,
    /// Kinetic energy relative to the base (J).
    pub final_kinetic: f64,
    /// Spring energy (J).
    pub final_spring: f64,
    /// Work of the ender loads (J).
    pub work_load: f64,
    /// Work of the base's inertial forces (J).
    pub work_base: f64,
    /// Work of the joint drives (J).
    pub work_drive: f64,
    /// Energy dissipated by joint friction (J).
    pub friction_dissipation: f64,
    /// Kinetic energy change at captures (J).
    pub capture_energy: f64,
}

/// Build the summary of `sim`, a simulation of `model` that took `wall_time_s` seconds to
/// integrate (the other phases of [`Summary::timing`] are the caller's to fill).
///
/// The groups whose columns the output lacks are left out: `ender_dx`, `ender_dy` and
/// `metrics` need `ender_dx` and `ender_dy`, `energy` the energy columns.
pub fn summarize(model: &Model, sim: &Simulation, wall_time_s: f64) -> Result<Summary> {
    let traj = &sim.trajectory;
    let has = |name: &str| traj.column(name).is_some();
    let s = &model.solver;
    let ender = has("ender_dx") && has("ender_dy");
    let energy = [
        "energy_residual",
        "kinetic_energy",
        "spring_energy",
        "work_load",
        "work_base",
        "work_drive",
        "friction_dissipation",
        "capture_energy",
    ]
    .iter()
    .all(|c| has(c));
    Ok(Summary {
        name: model.name.clone(),
        spacearm_version: SPACEARM_VERSION.into(),
        n_links: model.n(),
        duration: model.duration,
        output_rate: model.output_rate,
        samples: traj.len(),
        ender_dx: traj.column("ender_dx").map(PeakFinal::of),
        ender_dy: traj.column("ender_dy").map(PeakFinal::of),
        solver: SolverSummary {
            method: s.method.name().into(),
            rtol: s.rtol,
            atol: s.atol,
            accepted_steps: sim.stats.accepted_steps,
            rejected_steps: sim.stats.rejected_steps,
            function_evaluations: sim.stats.function_evaluations,
            segments: sim.stats.segments,
        },
        captures: sim
            .captures
            .iter()
            .map(|c| CaptureSummary::of(c, model.is_free()))
            .collect(),
        energy: if energy {
            Some(energy_summary(traj)?)
        } else {
            None
        },
        metrics: if ender {
            Some(metrics(model, traj)?)
        } else {
            None
        },
        modes: spacearm::modes::modes(model)?
            .iter()
            .map(ModeSummary::from)
            .collect(),
        modes_captured: spacearm::modes::modes_captured(model)?
            .map(|v| v.iter().map(ModeSummary::from).collect()),
        free_base: free_base_summary(model, traj)?,
        timing: Timing {
            integrating_s: wall_time_s,
            ..Timing::default()
        },
    })
}

/// `energy`: the terms of the balance at the last sample and the largest residual.
fn energy_summary(traj: &Trajectory) -> Result<EnergySummary> {
    let last = |name: &str| column(traj, name).map(|c| c.last().copied().unwrap_or(f64::NAN));
    Ok(EnergySummary {
        max_abs_residual: peak_abs(column(traj, "energy_residual")?),
        final_kinetic: last("kinetic_energy")?,
        final_spring: last("spring_energy")?,
        work_load: last("work_load")?,
        work_base: last("work_base")?,
        work_drive: last("work_drive")?,
        friction_dissipation: last("friction_dissipation")?,
        capture_energy: last("capture_energy")?,
    })
}

/// `free_base` for a free-floating base (`None` for a prescribed one).
fn free_base_summary(model: &Model, traj: &Trajectory) -> Result<Option<FreeBaseSummary>> {
    let momentum = ["momentum_x", "momentum_y", "angular_momentum"];
    if !model.is_free() || momentum.iter().any(|c| traj.column(c).is_none()) {
        return Ok(None);
    }
    let a = spacearm::modes::modal_analysis(
        model,
        spacearm::linearize::Linearization::Tangent,
        spacearm::linearize::Attached::Bare,
    )?;
    let at = |k: usize| -> Result<MomentumSummary> {
        Ok(MomentumSummary {
            linear: [
                column(traj, "momentum_x")?[k],
                column(traj, "momentum_y")?[k],
            ],
            angular: column(traj, "angular_momentum")?[k],
        })
    };
    Ok(Some(FreeBaseSummary {
        mode_coordinates: a.coordinates.clone(),
        rigid_modes: RigidModeSummary::of(&a),
        momentum_initial: at(0)?,
        momentum_final: at(traj.len().saturating_sub(1))?,
    }))
}

/// `metrics`: the response metrics of `ender_dx` and `ender_dy` of `traj` (a simulation of
/// `model`, full or ender output) with the model's `[analysis]` settings.
pub fn metrics(model: &Model, traj: &Trajectory) -> Result<Metrics> {
    Ok(Metrics {
        tail_s: model.analysis.tail,
        band_fraction: model.analysis.band,
        ender_dx: signal_metrics(
            column(traj, "ender_dx")?,
            model.output_rate,
            &model.analysis,
        )?,
        ender_dy: signal_metrics(
            column(traj, "ender_dy")?,
            model.output_rate,
            &model.analysis,
        )?,
    })
}

/// The column `name` of `traj`, or an error naming it.
pub fn column<'a>(traj: &'a Trajectory, name: &str) -> Result<&'a [f64]> {
    traj.column(name)
        .ok_or_else(|| StudyError::MissingColumn(name.to_string()))
}

/// max |x| (NaN if any x is NaN, 0 for an empty signal).
fn peak_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0_f64, |m, &v| {
        if v.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(v.abs())
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_and_final_of_a_signal() {
        let p = PeakFinal::of(&[0.0, -3.0, 2.0, 1.0]);
        assert_eq!(p.peak_abs, 3.0);
        assert_eq!(p.last, 1.0);
    }

    #[test]
    fn peak_of_a_signal_with_nan_is_nan() {
        assert!(peak_abs(&[1.0, f64::NAN, 2.0]).is_nan());
    }
}
