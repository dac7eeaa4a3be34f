//! Welch's averaged-periodogram estimate of the power spectral density.

use serde::{Deserialize, Serialize};

use crate::error::SignalError;
use crate::fft::{Detrend, one_sided_factor, one_sided_frequencies};
use crate::peaks::{Peak, Threshold, find_peaks};
use crate::segments::SegmentPlan;
use crate::window::Window;

/// Options of [`welch`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct WelchOptions {
    /// Window applied to each segment (periodic form of length `segment_len`).
    pub window: Window,
    /// Samples per segment, L (SciPy `nperseg`). 1 ≤ L ≤ n.
    pub segment_len: usize,
    /// Samples shared by consecutive segments (SciPy `noverlap`). < L.
    pub overlap: usize,
    /// FFT length (SciPy `nfft`); `None` means L. Must be ≥ L; segments are zero-padded.
    pub nfft: Option<usize>,
    /// Mean removal, per segment.
    pub detrend: Detrend,
}

impl WelchOptions {
    /// SciPy's `welch` defaults for a given `nperseg`: Hann window, ⌊L/2⌋ overlap,
    /// nfft = L, per-segment mean removal.
    pub fn new(segment_len: usize) -> Self {
        Self {
            window: Window::Hann,
            segment_len,
            overlap: segment_len / 2,
            nfft: None,
            detrend: Detrend::Constant,
        }
    }
}

/// A one-sided power spectral density: `psd[k]` at `frequencies_hz[k]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PowerSpectralDensity {
    /// f_k = k·fs/nfft, k = 0, …, ⌊nfft/2⌋, in Hz.
    pub frequencies_hz: Vec<f64>,
    /// One-sided density S_k, in unit²/Hz.
    pub psd: Vec<f64>,
    /// Number of segments averaged, K.
    pub segments: usize,
    /// Sample rate fs of the signal, in Hz.
    pub sample_rate_hz: f64,
    /// FFT length nfft (≥ L); with `sample_rate_hz` it gives the bin width even when there is
    /// only one bin (nfft = 1), which the frequency axis alone cannot.
    pub nfft: usize,
}

impl PowerSpectralDensity {
    /// Bin width df = fs/nfft, in Hz (fs for a one-point transform, nfft = 1).
    pub fn bin_width_hz(&self) -> f64 {
        self.sample_rate_hz / self.nfft as f64
    }

    /// Σ_k S_k · df, in unit²: the mean square of the (detrended) signal that the estimate
    /// accounts for; ≈ the variance for [`Detrend::Constant`] (Parseval).
    pub fn total_power(&self) -> f64 {
        self.psd.iter().sum::<f64>() * self.bin_width_hz()
    }

    /// Local maxima of the density, strongest first; see [`find_peaks`]. The `amplitude`
    /// of each peak is then a density, in unit²/Hz.
    ///
    /// # Errors
    /// As [`find_peaks`] (only for a non-finite threshold).
    pub fn peaks(&self, threshold: Threshold) -> Result<Vec<Peak>, SignalError> {
        find_peaks(&self.frequencies_hz, &self.psd, threshold)
    }
}

/// Welch power spectral density of `x` sampled at `fs` (Hz): the mean over segments of
/// one-sided periodograms, compatible with `scipy.signal.welch(x, fs, window,
/// nperseg=L, noverlap, nfft, detrend, return_onesided=True, scaling='density',
/// average='mean')`.
///
/// ```text
/// X_{i,k} = Σ_{j=0}^{L−1} w[j]·(x[i·step + j] − x̄_i)·e^{−2πi·k·j/nfft}    (segments as in spectrogram)
/// S_k     = (1/K) Σ_{i=0}^{K−1} c_k · |X_{i,k}|² / (fs · Σ_j w[j]²)       unit²/Hz
/// f_k     = k · fs / nfft                                                  Hz
/// ```
///
/// with c_k = 1 at DC and (nfft even) Nyquist, 2 elsewhere, and K = 1 + ⌊(n − L)/step⌋.
///
/// Parseval: for each segment Σ_k c_k|X_k|² · (1/nfft) = Σ_j (w_j·(x_j − x̄))², so
///
/// ```text
/// Σ_k S_k · fs/nfft = (1/K) Σ_i Σ_j w[j]²(x[i·step + j] − x̄_i)² / Σ_j w[j]²
/// ```
///
/// exactly: a window-weighted mean square of the detrended segments. For white noise of
/// variance σ² its expectation is σ²·(1 − 1/L) with [`Detrend::Constant`] (each segment's
/// mean removal takes one of its L degrees of freedom) and σ² (plus the squared mean) with
/// [`Detrend::None`]. See [`PowerSpectralDensity::total_power`].
///
/// Unlike SciPy, a segment longer than the signal is an error rather than a warning and
/// a silent shortening.
///
/// # Errors
/// [`SignalError::EmptySignal`], [`SignalError::NonFinite`],
/// [`SignalError::InvalidSampleRate`], [`SignalError::EmptySegment`],
/// [`SignalError::SegmentLongerThanSignal`], [`SignalError::OverlapTooLarge`],
/// [`SignalError::NfftTooShort`].
pub fn welch(
    x: &[f64],
    fs: f64,
    options: &WelchOptions,
) -> Result<PowerSpectralDensity, SignalError> {
    let plan = SegmentPlan::new(
        x,
        fs,
        options.window,
        options.segment_len,
        options.overlap,
        options.nfft,
    )?;
    let nfft = plan.nfft;

    // Σ_i |X_{i,k}|² over all segments
    let mut sum_power = vec![0.0; nfft / 2 + 1];
    plan.for_each_segment(x, options.detrend, |_, bins| {
        for (acc, z) in sum_power.iter_mut().zip(bins) {
            *acc += z.norm_sqr();
        }
    });

    // S_k = c_k · (Σ_i |X_{i,k}|² / K) / (fs Σw²)
    let sum_w2: f64 = plan.window.iter().map(|w| w * w).sum();
    let scale = 1.0 / (plan.count as f64 * fs * sum_w2);
    let psd = sum_power
        .iter()
        .enumerate()
        .map(|(k, p)| one_sided_factor(k, nfft) * scale * p)
        .collect();

    Ok(PowerSpectralDensity {
        frequencies_hz: one_sided_frequencies(nfft, fs),
        psd,
        segments: plan.count,
        sample_rate_hz: fs,
        nfft,
    })
}
