//! Short-time Fourier transform magnitude: the spectrogram.

use serde::{Deserialize, Serialize};

use crate::error::SignalError;
use crate::fft::{Detrend, one_sided_factor, one_sided_frequencies};
use crate::segments::SegmentPlan;
use crate::window::Window;

/// What a spectrogram cell holds. All three are one-sided (see the crate's
/// [Conventions](crate#conventions)); with X_k the transform of one windowed segment,
/// c_k the one-sided factor (1 at DC and Nyquist, 2 elsewhere) and `w` the window:
///
/// | variant     | value                         | unit          | SciPy equivalent                                  |
/// |-------------|-------------------------------|---------------|---------------------------------------------------|
/// | `Amplitude` | c_k · \|X_k\| / Σw            | signal unit   | none (as [`amplitude_spectrum`](crate::amplitude_spectrum), per segment) |
/// | `Power`     | c_k · \|X_k\|² / (Σw)²        | unit²         | `spectrogram(..., scaling='spectrum', mode='psd')` |
/// | `Density`   | c_k · \|X_k\|² / (fs · Σw²)   | unit²/Hz      | `spectrogram(..., scaling='density', mode='psd')`  |
///
/// `Amplitude` reads A for a sine of amplitude A at a bin frequency; `Power` reads A²/2
/// there (its mean square); `Density` integrates to the mean square:
/// Σ_k Density_k · fs/nfft = Σ w²(x − x̄)² / Σw² for each segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpectrogramScaling {
    /// Peak amplitude per bin, in the unit of the signal.
    Amplitude,
    /// Power spectrum per bin, in unit².
    Power,
    /// Power spectral density, in unit²/Hz (SciPy's default).
    #[default]
    Density,
}

/// Options of [`spectrogram`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct StftOptions {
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
    /// What each cell holds.
    pub scaling: SpectrogramScaling,
}

impl StftOptions {
    /// Hann window, 50 % overlap (⌊L/2⌋), no zero padding, per-segment mean removal,
    /// density scaling. (SciPy's `spectrogram` defaults differ: Tukey(0.25) window and
    /// L/8 overlap.)
    pub fn new(segment_len: usize) -> Self {
        Self {
            window: Window::Hann,
            segment_len,
            overlap: segment_len / 2,
            nfft: None,
            detrend: Detrend::Constant,
            scaling: SpectrogramScaling::Density,
        }
    }
}

/// A spectrogram: `values[i·n_f + k]` is the cell of segment i (centred at `times_s[i]`)
/// and frequency `frequencies_hz[k]`, with n_f = `frequencies_hz.len()`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spectrogram {
    /// Segment centre times (i·step + L/2)/fs, in s, counted from the first sample
    /// (SciPy's `t`).
    pub times_s: Vec<f64>,
    /// f_k = k·fs/nfft, k = 0, …, ⌊nfft/2⌋, in Hz.
    pub frequencies_hz: Vec<f64>,
    /// Row-major matrix `[time][frequency]` of `times_s.len() × frequencies_hz.len()` cells,
    /// scaled as `scaling` says.
    pub values: Vec<f64>,
    /// The meaning and unit of `values`.
    pub scaling: SpectrogramScaling,
}

impl Spectrogram {
    /// Number of segments (rows).
    pub fn n_times(&self) -> usize {
        self.times_s.len()
    }

    /// Number of frequency bins (columns).
    pub fn n_frequencies(&self) -> usize {
        self.frequencies_hz.len()
    }

    /// The spectrum of segment `i`, or `None` if there is no such segment.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        let nf = self.n_frequencies();
        self.values.get(i * nf..(i + 1) * nf)
    }

    /// The rows in time order.
    pub fn rows(&self) -> impl Iterator<Item = &[f64]> {
        // A zero chunk size is invalid; a spectrogram always has ≥ 1 bin, but guard anyway.
        self.values.chunks(self.n_frequencies().max(1))
    }

    /// The cell at segment `i` and bin `k`, or `None` if out of range.
    pub fn value(&self, i: usize, k: usize) -> Option<f64> {
        if k < self.n_frequencies() {
            self.row(i).map(|r| r[k])
        } else {
            None
        }
    }
}

/// Spectrogram of `x` sampled at `fs` (Hz): one one-sided spectrum per segment.
///
/// Segment i covers samples `i·step .. i·step + L` with step = L − overlap, for
/// i = 0, …, ⌊(n − L)/step⌋ (samples after the last whole segment are not used). Each is
/// detrended, windowed, zero-padded to nfft and transformed:
///
/// ```text
/// X_{i,k} = Σ_{j=0}^{L−1} w[j]·(x[i·step + j] − x̄_i)·e^{−2πi·k·j/nfft}
/// ```
///
/// then scaled as in [`SpectrogramScaling`]. Times are segment centres (i·step + L/2)/fs
/// and frequencies k·fs/nfft. With `Power` or `Density` scaling this equals
/// `scipy.signal.spectrogram(x, fs, window, nperseg=L, noverlap, nfft, detrend,
/// return_onesided=True, scaling='spectrum' | 'density', mode='psd')`, transposed to
/// `[time][frequency]`.
///
/// # Errors
/// [`SignalError::EmptySignal`], [`SignalError::NonFinite`],
/// [`SignalError::InvalidSampleRate`], [`SignalError::EmptySegment`],
/// [`SignalError::SegmentLongerThanSignal`], [`SignalError::OverlapTooLarge`],
/// [`SignalError::NfftTooShort`].
pub fn spectrogram(x: &[f64], fs: f64, options: &StftOptions) -> Result<Spectrogram, SignalError> {
    let plan = SegmentPlan::new(
        x,
        fs,
        options.window,
        options.segment_len,
        options.overlap,
        options.nfft,
    )?;
    let nfft = plan.nfft;
    let n_freq = nfft / 2 + 1;

    // normalization of |X_k| (amplitude) or |X_k|² (power, density)
    let sum_w: f64 = plan.window.iter().sum();
    let sum_w2: f64 = plan.window.iter().map(|w| w * w).sum();
    let scale = match options.scaling {
        SpectrogramScaling::Amplitude => 1.0 / sum_w,
        SpectrogramScaling::Power => 1.0 / (sum_w * sum_w),
        SpectrogramScaling::Density => 1.0 / (fs * sum_w2),
    };
    let factors: Vec<f64> = (0..n_freq).map(|k| one_sided_factor(k, nfft)).collect();

    // one row per segment: c_k · scale · |X_k| (amplitude) or c_k · scale · |X_k|²
    let mut values = Vec::with_capacity(plan.count * n_freq);
    plan.for_each_segment(x, options.detrend, |_, bins| {
        values.extend(
            bins.iter()
                .zip(&factors)
                .map(|(z, c)| match options.scaling {
                    SpectrogramScaling::Amplitude => c * scale * z.norm(),
                    SpectrogramScaling::Power | SpectrogramScaling::Density => {
                        c * scale * z.norm_sqr()
                    }
                }),
        );
    });

    Ok(Spectrogram {
        times_s: (0..plan.count).map(|i| plan.centre_time(i, fs)).collect(),
        frequencies_hz: one_sided_frequencies(nfft, fs),
        values,
        scaling: options.scaling,
    })
}
