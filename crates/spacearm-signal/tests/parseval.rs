//! Parseval for the Welch PSD: exactly against the time-domain weighted mean square, and
//! statistically against the variance of seeded white noise.

mod common;

use common::{XorShift64, mean_var};
use proptest::prelude::*;
use spacearm_signal::{Detrend, WelchOptions, Window, welch};

/// Time-domain side of Parseval for Welch:
/// (1/K) Σ_i Σ_j w_j² (x_{i·step+j} − x̄_i)² / Σ_j w_j².
fn weighted_mean_square(x: &[f64], options: &WelchOptions) -> f64 {
    let l = options.segment_len;
    let step = l - options.overlap;
    let w = options.window.coefficients(l);
    let sum_w2: f64 = w.iter().map(|v| v * v).sum();
    let count = 1 + (x.len() - l) / step;
    let mut total = 0.0;
    for i in 0..count {
        let seg = &x[i * step..i * step + l];
        // the trend a + b·(j − j̄) of the segment (b = 0 but for Detrend::Linear)
        let mean = match options.detrend {
            Detrend::None => 0.0,
            Detrend::Constant | Detrend::Linear => seg.iter().sum::<f64>() / l as f64,
        };
        let centre = (l as f64 - 1.0) / 2.0;
        let slope = match options.detrend {
            Detrend::Linear if l > 1 => {
                let num: f64 = seg
                    .iter()
                    .enumerate()
                    .map(|(j, v)| (j as f64 - centre) * (v - mean))
                    .sum();
                let den: f64 = (0..l).map(|j| (j as f64 - centre).powi(2)).sum();
                num / den
            }
            _ => 0.0,
        };
        total += seg
            .iter()
            .zip(&w)
            .enumerate()
            .map(|(j, (v, wj))| (wj * (v - mean - slope * (j as f64 - centre))).powi(2))
            .sum::<f64>()
            / sum_w2;
    }
    total / count as f64
}

#[test]
fn welch_total_power_equals_weighted_mean_square_exactly() {
    let mut rng = XorShift64::new(7);
    let x: Vec<f64> = rng.noise(3001).iter().map(|v| 0.4 + v).collect();
    let fs = 123.0;
    for window in Window::ALL {
        for (l, overlap, nfft) in [
            (256, 128, None),
            (255, 100, Some(300)),
            (1000, 0, Some(1001)),
        ] {
            for detrend in [Detrend::None, Detrend::Constant] {
                let options = WelchOptions {
                    window,
                    segment_len: l,
                    overlap,
                    nfft,
                    detrend,
                };
                let psd = welch(&x, fs, &options).unwrap();
                let want = weighted_mean_square(&x, &options);
                // two sums of ~3000 O(1) terms: rounding ~1e-13 relative
                let rel = (psd.total_power() - want).abs() / want;
                assert!(rel < 1e-11, "{window:?} L={l} {detrend:?}: rel {rel}");
            }
        }
    }
}

/// White noise, uniform on [−√3, √3), N = 32768 samples, Hann segments of L = 256 at 50 %
/// overlap (K = 255).
///
/// Expected: Σ S·df = (1 − 1/L)·σ̂² up to the window weighting. With 50 % overlap the
/// Hann² weights of a sample sum to 1 − ½ sin²(2θ) (mean ¾), relative spread
/// var(u) = 1/18; for uniform noise var(x²) = 0.8 σ⁴, so the relative standard deviation
/// of the difference is √(0.8/18/N) ≈ 1.2e-3. 1 % is ≈ 8σ.
#[test]
fn welch_parseval_on_white_noise_gives_the_variance() {
    let (n, fs, l) = (32768usize, 500.0, 256usize);
    let x = XorShift64::new(0xC0FFEE).noise(n);
    let (_, var) = mean_var(&x);
    let psd = welch(&x, fs, &WelchOptions::new(l)).unwrap();
    assert_eq!(psd.segments, 255);

    let expected = (1.0 - 1.0 / l as f64) * var;
    let rel = psd.total_power() / expected - 1.0;
    assert!(
        rel.abs() < 0.01,
        "Σ S df = {}, (1 − 1/L)σ² = {expected}",
        psd.total_power()
    );

    // the sample variance of N unit-variance uniform samples is 1 ± √(0.8/N) = 1 ± 0.5 %
    assert!((var - 1.0).abs() < 0.02, "variance {var}");

    // white: one-sided level 2σ²/fs, flat. The mean over the 127 interior bins has
    // relative spread ≈ 1/√(127·K·0.9) ≈ 0.6 %; 3 % leaves margin
    let interior = &psd.psd[1..psd.psd.len() - 1];
    let level = interior.iter().sum::<f64>() / interior.len() as f64;
    let white = 2.0 * var / fs;
    assert!(
        (level / white - 1.0).abs() < 0.03,
        "level {level} vs {white}"
    );
}

/// The proptest's shrunk failure (seed 1, n 8, L = 1, pad 0): a one-point transform has one
/// bin, and the bin width used to be read off the frequency axis as f₁ − f₀, which is 0 when
/// there is no f₁, so Σ S·df was 0 instead of the mean square (1.4569 here). Every window is
/// [1] at L = 1; constant detrending leaves exactly zero. Also pads 1 and 2 (two bins).
#[test]
fn welch_parseval_holds_for_one_sample_segments_and_a_one_point_transform() {
    let x = XorShift64::new(1).noise(8);
    for window in Window::ALL {
        for detrend in [Detrend::None, Detrend::Constant] {
            for nfft in [1, 2, 3] {
                let options = WelchOptions {
                    window,
                    segment_len: 1,
                    overlap: 0,
                    nfft: Some(nfft),
                    detrend,
                };
                let psd = welch(&x, 10.0, &options).unwrap();
                assert_eq!(psd.bin_width_hz(), 10.0 / nfft as f64);
                let want = weighted_mean_square(&x, &options);
                if detrend == Detrend::None {
                    assert!(want > 1.0, "{want}");
                }
                let got = psd.total_power();
                assert!(
                    (got - want).abs() <= 1e-14 * want,
                    "{window:?} {detrend:?} nfft {nfft}: {got} vs {want}"
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Parseval holds exactly for any segmentation, window and padding.
    #[test]
    fn welch_parseval_identity_holds_for_any_segmentation(
        seed in 1u64..u64::MAX,
        n in 8usize..600,
        l_frac in 0.05f64..1.0,
        overlap_frac in 0.0f64..0.95,
        pad in 0usize..40,
        window in prop::sample::select(Window::ALL.to_vec()),
        constant in any::<bool>(),
    ) {
        let x = XorShift64::new(seed).noise(n);
        let l = ((n as f64 * l_frac) as usize).max(1);
        let overlap = ((l as f64 * overlap_frac) as usize).min(l - 1);
        let detrend = if constant { Detrend::Constant } else { Detrend::None };
        let options = WelchOptions { window, segment_len: l, overlap, nfft: Some(l + pad), detrend };
        let psd = welch(&x, 10.0, &options).unwrap();
        let want = weighted_mean_square(&x, &options);
        // a one-sample Hann/Hamming/flat-top segment is [1]; constant detrending of one
        // sample leaves exactly zero, so compare absolutely as well
        prop_assert!((psd.total_power() - want).abs() <= 1e-11 * want.max(1e-300) + 1e-15);
    }
}
