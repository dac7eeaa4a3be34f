//! Window functions (periodic form) and their coherent gain and noise bandwidth.
//!
//! Every window here is a sum of cosines,
//!
//! ```text
//! w[i] = Σ_j (−1)^j · a_j · cos(2π·j·i / n),   i = 0, …, n−1
//! ```
//!
//! in the *periodic* ("DFT-even") form: the n points are the first n of a symmetric
//! window of n+1 points, so `w` is exactly periodic with period n. This is what
//! `scipy.signal.get_window(name, n)` returns by default (`fftbins=True`), and what a
//! spectral analysis wants; the symmetric form (`numpy.hanning`) is for filter design
//! and is not provided. As in SciPy, a window of length 1 is `[1.0]`.

use serde::{Deserialize, Serialize};

use crate::error::SignalError;

/// Windows kept per thread by [`Window::coefficients`] (the most recently used last).
const WINDOW_CACHE: usize = 4;

thread_local! {
    static WINDOWS: std::cell::RefCell<Vec<(Window, usize, Vec<f64>)>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// A window function. See the [module docs](self) for the periodic form.
///
/// | variant       | coefficients a_j                                            | SciPy name | coherent gain | ENBW (bins) |
/// |---------------|-------------------------------------------------------------|------------|---------------|-------------|
/// | `Rectangular` | 1                                                           | `boxcar`   | 1             | 1           |
/// | `Hann`        | 0.5, 0.5                                                    | `hann`     | 0.5           | 1.5         |
/// | `Hamming`     | 0.54, 0.46                                                  | `hamming`  | 0.54          | 1.3628      |
/// | `FlatTop`     | 0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368 | `flattop`  | 0.2156        | 3.7702      |
///
/// The coherent gain and ENBW columns are the large-n values (exact for n ≥ 2·terms−1);
/// [`coherent_gain`] and [`enbw_bins`] compute them for a given length. The flat-top
/// coefficients are SciPy's (the same as MATLAB's `flattopwin`); its peak is 1.000000003,
/// not exactly 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Window {
    /// Rectangular (boxcar): w = 1. Best frequency resolution, worst leakage.
    Rectangular,
    /// Hann: w = 0.5 − 0.5·cos(2πi/n). The default for spectra and spectrograms here.
    Hann,
    /// Hamming: w = 0.54 − 0.46·cos(2πi/n).
    Hamming,
    /// Flat-top (5 terms): amplitude error under 0.01 dB for a tone between bins, at the
    /// cost of a main lobe about 3.8 bins wide (ENBW).
    FlatTop,
}

impl Window {
    /// All windows, in the order of the table above.
    pub const ALL: [Window; 4] = [
        Window::Rectangular,
        Window::Hann,
        Window::Hamming,
        Window::FlatTop,
    ];

    /// The cosine-sum coefficients a_j of the [module formula](self).
    pub fn cosine_coefficients(self) -> &'static [f64] {
        match self {
            Window::Rectangular => &[1.0],
            Window::Hann => &[0.5, 0.5],
            Window::Hamming => &[0.54, 0.46],
            Window::FlatTop => &[
                0.215_578_95,
                0.416_631_58,
                0.277_263_158,
                0.083_578_947,
                0.006_947_368,
            ],
        }
    }

    /// The name `scipy.signal.get_window` knows this window by.
    pub fn scipy_name(self) -> &'static str {
        match self {
            Window::Rectangular => "boxcar",
            Window::Hann => "hann",
            Window::Hamming => "hamming",
            Window::FlatTop => "flattop",
        }
    }

    /// The `n` periodic window coefficients, `scipy.signal.get_window(self.scipy_name(), n)`.
    ///
    /// ```text
    /// w[i] = Σ_j (−1)^j · a_j · cos(2π·j·i / n),   i = 0, …, n−1;   w = [1] if n = 1
    /// ```
    ///
    /// Dimensionless. Returns an empty vector for `n = 0`.
    pub fn coefficients(self, n: usize) -> Vec<f64> {
        // SciPy's length guard: a one-point window is [1], whatever the formula says.
        if n == 1 {
            return vec![1.0];
        }
        // the last few windows of this thread, computed once (the metrics of every run ask for
        // the same lengths again): the same values, without n cosines each time
        WINDOWS.with(|cache| {
            let mut cache = cache.borrow_mut();
            if let Some(i) = cache.iter().position(|(w, len, _)| *w == self && *len == n) {
                let hit = cache.remove(i);
                let values = hit.2.clone();
                cache.push(hit);
                return values;
            }
            let values = self.compute(n);
            if cache.len() == WINDOW_CACHE {
                cache.remove(0);
            }
            cache.push((self, n, values.clone()));
            values
        })
    }

    /// [`Window::coefficients`] without the cache.
    fn compute(self, n: usize) -> Vec<f64> {
        let a = self.cosine_coefficients();
        (0..n)
            .map(|i| {
                // w[i] = Σ_j (−1)^j a_j cos(2π j i / n)
                let phase = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                a.iter()
                    .enumerate()
                    .map(|(j, &aj)| {
                        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                        sign * aj * (j as f64 * phase).cos()
                    })
                    .sum()
            })
            .collect()
    }
}

/// Coherent gain of a window: the factor by which it scales a tone's amplitude.
///
/// ```text
/// CG = Σ w[i] / n
/// ```
///
/// Dimensionless. A windowed sine of amplitude A at a bin frequency gives |X_k| = A·n·CG/2,
/// which is why the amplitude spectrum divides by Σw (= n·CG) and doubles.
///
/// # Errors
/// [`SignalError::EmptySignal`] if `w` is empty.
pub fn coherent_gain(w: &[f64]) -> Result<f64, SignalError> {
    if w.is_empty() {
        return Err(SignalError::EmptySignal);
    }
    Ok(w.iter().sum::<f64>() / w.len() as f64)
}

/// Equivalent noise bandwidth of a window, in bins.
///
/// ```text
/// ENBW = n · Σ w[i]² / (Σ w[i])²      (bins; 1 for the rectangular window)
/// ```
///
/// The width of the rectangular filter that passes the same white-noise power as the
/// window's spectral main lobe. Multiply by the bin width fs/n to get Hz
/// ([`enbw_hz`]). Power spectral density = power spectrum / (ENBW in Hz), which is the
/// link between [`SpectrogramScaling::Power`](crate::SpectrogramScaling::Power) and
/// [`SpectrogramScaling::Density`](crate::SpectrogramScaling::Density).
///
/// # Errors
/// [`SignalError::EmptySignal`] if `w` is empty, [`SignalError::ZeroWindowSum`] if Σw = 0.
pub fn enbw_bins(w: &[f64]) -> Result<f64, SignalError> {
    if w.is_empty() {
        return Err(SignalError::EmptySignal);
    }
    let sum: f64 = w.iter().sum();
    if sum == 0.0 {
        return Err(SignalError::ZeroWindowSum);
    }
    let sum_sq: f64 = w.iter().map(|v| v * v).sum();
    Ok(w.len() as f64 * sum_sq / (sum * sum))
}

/// Equivalent noise bandwidth of a window used at sample rate `fs` (Hz), in Hz.
///
/// ```text
/// ENBW_Hz = fs · Σ w[i]² / (Σ w[i])² = enbw_bins(w) · fs / n
/// ```
///
/// # Errors
/// As [`enbw_bins`], and [`SignalError::InvalidSampleRate`] if `fs` is not positive and
/// finite.
pub fn enbw_hz(w: &[f64], fs: f64) -> Result<f64, SignalError> {
    crate::error::check_sample_rate(fs)?;
    Ok(enbw_bins(w)? * fs / w.len() as f64)
}
