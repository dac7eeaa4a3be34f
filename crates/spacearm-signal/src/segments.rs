//! Cutting a signal into overlapping windowed segments, shared by the spectrogram and
//! Welch's method (SciPy's `_spectral_helper` with `boundary=None, padded=False`).

use realfft::num_complex::Complex;

use crate::error::{SignalError, check_sample_rate, check_signal};
use crate::fft::{Detrend, RealFft};
use crate::window::Window;

/// A validated segmentation of a signal of known length.
pub(crate) struct SegmentPlan {
    /// Periodic window of length `segment_len`.
    pub window: Vec<f64>,
    /// L, samples per segment.
    pub segment_len: usize,
    /// L − overlap, samples between the starts of consecutive segments.
    pub step: usize,
    /// FFT length, ≥ L.
    pub nfft: usize,
    /// Number of segments, 1 + ⌊(n − L)/step⌋; trailing samples that fill no whole
    /// segment are not used.
    pub count: usize,
}

impl SegmentPlan {
    /// Checks the signal and the segmentation and builds the plan.
    pub(crate) fn new(
        x: &[f64],
        fs: f64,
        window: Window,
        segment_len: usize,
        overlap: usize,
        nfft: Option<usize>,
    ) -> Result<Self, SignalError> {
        check_signal(x)?;
        check_sample_rate(fs)?;
        if segment_len == 0 {
            return Err(SignalError::EmptySegment);
        }
        if segment_len > x.len() {
            return Err(SignalError::SegmentLongerThanSignal {
                segment_len,
                signal_len: x.len(),
            });
        }
        if overlap >= segment_len {
            return Err(SignalError::OverlapTooLarge {
                overlap,
                segment_len,
            });
        }
        let nfft = nfft.unwrap_or(segment_len);
        if nfft < segment_len {
            return Err(SignalError::NfftTooShort { nfft, segment_len });
        }
        let step = segment_len - overlap;
        Ok(Self {
            window: window.coefficients(segment_len),
            segment_len,
            step,
            nfft,
            count: 1 + (x.len() - segment_len) / step,
        })
    }

    /// Centre time of segment `i`, (i·step + L/2)/fs in s, as SciPy's `t` output.
    pub(crate) fn centre_time(&self, i: usize, fs: f64) -> f64 {
        (i as f64 * self.step as f64 + self.segment_len as f64 / 2.0) / fs
    }

    /// Calls `visit(i, X)` for each segment i with its one-sided transform
    /// X_k = Σ w[j]·(x[i·step + j] − x̄_i)·e^{−2πi·k·j/nfft}.
    pub(crate) fn for_each_segment(
        &self,
        x: &[f64],
        detrend: Detrend,
        mut visit: impl FnMut(usize, &[Complex<f64>]),
    ) {
        let mut fft = RealFft::new(self.nfft);
        for i in 0..self.count {
            let start = i * self.step;
            let segment = &x[start..start + self.segment_len];
            visit(i, fft.transform(segment, &self.window, detrend));
        }
    }
}
