//! Spectral peaks: local maxima with sub-bin frequency by log-parabolic interpolation.

use serde::{Deserialize, Serialize};

use crate::error::SignalError;

/// Which local maxima [`find_peaks`] keeps, by the value of their bin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Threshold {
    /// Keep maxima whose bin value is ≥ this level (in the unit of the values).
    Absolute(f64),
    /// Keep maxima whose bin value is ≥ this fraction of the largest value of the whole
    /// slice (DC included), e.g. 0.1 for "within 20 dB of the strongest" in amplitude.
    RelativeToMax(f64),
}

/// A spectral peak.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    /// Interpolated frequency f_b + δ·df, in Hz.
    pub frequency_hz: f64,
    /// Interpolated peak value, in the unit of the values searched (signal unit for an
    /// amplitude spectrum, unit²/Hz for a PSD).
    pub amplitude: f64,
    /// Index b of the bin that is the local maximum.
    pub bin: usize,
}

/// Local maxima of a spectrum, strongest first, with sub-bin frequency and value.
///
/// A peak is an interior bin b (0 < b < len − 1; the first and last bins have a neighbour
/// on one side only and are never peaks) with
///
/// ```text
/// v[b−1] < v[b] ≥ v[b+1]      (so a flat top counts once, at its first bin)
/// ```
///
/// and `v[b]` at or above the [`Threshold`]. Its position is refined by fitting a parabola
/// through the **natural logarithms** of the three values (Gaussian interpolation):
///
/// ```text
/// α = ln v[b−1],  β = ln v[b],  γ = ln v[b+1]
/// δ = ½ · (α − γ) / (α − 2β + γ)                     ∈ [−½, ½] bins
/// frequency_hz = f[b] + δ · (f[b+1] − f[b−1]) / 2
/// amplitude    = exp(β − ¼ · (α − γ) · δ)
/// ```
///
/// For the Hann window the log-parabola is within 0.02 bin of the true frequency of an
/// isolated tone (a parabola through the linear amplitudes errs up to 0.05 bin) and recovers
/// its amplitude within 4 %. For the rectangular and flat-top windows the main lobe is not
/// log-parabolic and the error grows to about 0.15 bin. If a neighbour is ≤ 0 (no logarithm) the parabola is fitted
/// to the values themselves. Peaks are sorted by interpolated value, largest first (ties
/// by frequency). Non-finite values are never peaks.
///
/// `frequencies_hz` should be uniformly spaced (as every spectrum of this crate is).
///
/// # Errors
/// [`SignalError::LengthMismatch`] if the slices differ in length,
/// [`SignalError::InvalidParameter`] if the threshold level is NaN.
pub fn find_peaks(
    frequencies_hz: &[f64],
    values: &[f64],
    threshold: Threshold,
) -> Result<Vec<Peak>, SignalError> {
    if frequencies_hz.len() != values.len() {
        return Err(SignalError::LengthMismatch {
            frequencies: frequencies_hz.len(),
            values: values.len(),
        });
    }

    // level below which maxima are dropped
    let level = match threshold {
        Threshold::Absolute(a) => a,
        Threshold::RelativeToMax(r) => {
            r * values
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .fold(f64::NEG_INFINITY, f64::max)
        }
    };
    if level.is_nan() {
        let value = match threshold {
            Threshold::Absolute(v) | Threshold::RelativeToMax(v) => v,
        };
        return Err(SignalError::InvalidParameter {
            name: "threshold",
            value,
            expected: "a number (not NaN)",
        });
    }

    // interior local maxima v[b−1] < v[b] ≥ v[b+1] at or above the level
    let mut peaks: Vec<Peak> = (1..values.len().saturating_sub(1))
        .filter(|&b| {
            let (l, c, r) = (values[b - 1], values[b], values[b + 1]);
            l.is_finite() && c.is_finite() && r.is_finite() && l < c && c >= r && c >= level
        })
        .map(|b| interpolate(frequencies_hz, values, b))
        .collect();

    // strongest first
    peaks.sort_by(|p, q| {
        q.amplitude
            .total_cmp(&p.amplitude)
            .then(p.frequency_hz.total_cmp(&q.frequency_hz))
    });
    Ok(peaks)
}

/// Parabolic interpolation of the peak at interior bin `b` (log values when all three are
/// positive, linear values otherwise).
fn interpolate(frequencies_hz: &[f64], values: &[f64], b: usize) -> Peak {
    let (l, c, r) = (values[b - 1], values[b], values[b + 1]);
    let log = l > 0.0 && r > 0.0;
    let (alpha, beta, gamma) = if log {
        (l.ln(), c.ln(), r.ln())
    } else {
        (l, c, r)
    };

    // δ = ½ (α − γ)/(α − 2β + γ); the denominator is < 0 because α < β ≥ γ
    let curvature = alpha - 2.0 * beta + gamma;
    let delta = if curvature < 0.0 {
        (0.5 * (alpha - gamma) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };

    // vertex height β − ¼(α − γ)δ, back from the log domain if needed
    let top = beta - 0.25 * (alpha - gamma) * delta;
    let amplitude = if log { top.exp() } else { top };

    // f = f[b] + δ·df with df the local spacing
    let df = 0.5 * (frequencies_hz[b + 1] - frequencies_hz[b - 1]);
    Peak {
        frequency_hz: frequencies_hz[b] + delta * df,
        amplitude,
        bin: b,
    }
}
