//! One planned real-to-complex FFT with its buffers, shared by every spectral estimate.

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{RealFftPlanner, RealToComplex};
use serde::{Deserialize, Serialize};

/// What to subtract from the data before windowing (SciPy's `detrend` argument).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Detrend {
    /// Use the data as it is (SciPy `detrend=False`).
    None,
    /// Subtract the mean of the data being transformed — the whole signal for an amplitude
    /// spectrum, each segment for a spectrogram or Welch estimate (SciPy
    /// `detrend='constant'`, the default there and here).
    #[default]
    Constant,
    /// Subtract the least-squares straight line through the data being transformed
    /// (SciPy `detrend='linear'`): removes an offset and a drift, such as the slow tail of a
    /// transient, that would otherwise leak into the lowest bins.
    Linear,
}

thread_local! {
    static PLANNER: std::cell::RefCell<RealFftPlanner<f64>> =
        std::cell::RefCell::new(RealFftPlanner::new());
}

/// A forward real FFT of length `nfft`, planned once, with its input, output and
/// scratch buffers.
pub(crate) struct RealFft {
    plan: Arc<dyn RealToComplex<f64>>,
    input: Vec<f64>,
    output: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl RealFft {
    /// Plans a transform of length `nfft` (≥ 1). The plan comes from this thread's planner,
    /// which keeps every plan it made: the metrics of each run of an ensemble, a sweep or a
    /// fit plan the same lengths again, and planning (twiddles, the choice of algorithm) cost
    /// more than some of the transforms. The same length gets the same plan, so the same bits.
    pub(crate) fn new(nfft: usize) -> Self {
        let plan = PLANNER.with(|p| p.borrow_mut().plan_fft_forward(nfft));
        let input = plan.make_input_vec();
        let output = plan.make_output_vec();
        let scratch = plan.make_scratch_vec();
        Self {
            plan,
            input,
            output,
            scratch,
        }
    }

    /// Transforms `data` (detrended, times `window`, zero-padded to nfft) and returns the
    /// nfft/2 + 1 one-sided bins
    ///
    /// ```text
    /// X_k = Σ_{i=0}^{L−1} w[i]·(x[i] − x̄)·e^{−2πi·k·i/nfft},   k = 0, …, ⌊nfft/2⌋
    /// ```
    ///
    /// with x̄ the mean of `data` for [`Detrend::Constant`], 0 for [`Detrend::None`], and the
    /// least-squares line through `data` for [`Detrend::Linear`].
    /// The caller guarantees `data.len() == window.len() <= nfft`.
    pub(crate) fn transform(
        &mut self,
        data: &[f64],
        window: &[f64],
        detrend: Detrend,
    ) -> &[Complex<f64>] {
        // the trend x̂_i = x̄ + b·(i − ī): b = 0 for a constant, 0 and x̄ = 0 without detrending
        let len = data.len() as f64;
        let mean = match detrend {
            Detrend::None => 0.0,
            Detrend::Constant | Detrend::Linear => data.iter().sum::<f64>() / len,
        };
        let centre = 0.5 * (len - 1.0);
        // b = Σ (i − ī)(x_i − x̄) / Σ (i − ī)²,  Σ (i − ī)² = L(L² − 1)/12
        let slope = match detrend {
            Detrend::Linear if data.len() > 1 => {
                let sxy: f64 = data
                    .iter()
                    .enumerate()
                    .map(|(i, &x)| (i as f64 - centre) * (x - mean))
                    .sum();
                sxy / (len * (len * len - 1.0) / 12.0)
            }
            _ => 0.0,
        };

        // input = w·(x − x̂), then zeros up to nfft
        let (head, tail) = self.input.split_at_mut(data.len());
        for (i, ((dst, &x), &w)) in head.iter_mut().zip(data).zip(window).enumerate() {
            *dst = w * (x - mean - slope * (i as f64 - centre));
        }
        tail.fill(0.0);

        // X = rfft(input); the buffer lengths come from the plan itself, so the
        // transform cannot fail.
        self.plan
            .process_with_scratch(&mut self.input, &mut self.output, &mut self.scratch)
            .expect("buffers were made by the plan, so their lengths match");
        &self.output
    }
}

/// Factor that folds the negative frequencies of a real signal's spectrum onto bin k.
///
/// ```text
/// c_k = 1   for k = 0 (DC) and, when nfft is even, k = nfft/2 (Nyquist)
/// c_k = 2   otherwise
/// ```
///
/// Applied once to amplitudes (so a sine reads its amplitude) and once to powers (so the
/// one-sided power sums to the two-sided one).
pub(crate) fn one_sided_factor(k: usize, nfft: usize) -> f64 {
    if k == 0 || (nfft.is_multiple_of(2) && k == nfft / 2) {
        1.0
    } else {
        2.0
    }
}

/// The one-sided frequency axis of an `nfft`-point transform at sample rate `fs`.
///
/// ```text
/// f_k = k · fs / nfft,   k = 0, …, ⌊nfft/2⌋        (Hz)
/// ```
///
/// The last bin is the Nyquist frequency fs/2 when `nfft` is even and just below it when
/// `nfft` is odd; `numpy.fft.rfftfreq(nfft, 1/fs)`. Empty for `nfft = 0`.
pub fn one_sided_frequencies(nfft: usize, fs: f64) -> Vec<f64> {
    if nfft == 0 {
        return Vec::new();
    }
    (0..=nfft / 2)
        .map(|k| k as f64 * fs / nfft as f64)
        .collect()
}
