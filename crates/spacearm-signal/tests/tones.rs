//! Known tones: a sine at a bin frequency reads its amplitude, and an off-bin tone's
//! frequency is recovered by peak interpolation.

mod common;

use common::{XorShift64, sine};
use spacearm_signal::{
    Detrend, SpectrumOptions, Threshold, Window, amplitude_spectrum, find_peaks,
};

/// FFT rounding on O(1) data of a few thousand samples is ~1e-14; 1e-12 is a margin that
/// still detects any normalization error.
const ROUNDING: f64 = 1e-12;

fn options(window: Window, detrend: Detrend, nfft: Option<usize>) -> SpectrumOptions {
    SpectrumOptions {
        window,
        detrend,
        nfft,
    }
}

#[test]
fn sine_at_a_bin_frequency_reads_its_amplitude_for_every_window() {
    // 1 s at 1000 Hz (df = 1 Hz) and an odd 999-sample record (df = 1000/999 Hz)
    for (n, fs) in [(1000usize, 1000.0), (999, 1000.0)] {
        let df = fs / n as f64;
        for window in Window::ALL {
            for (k0, amplitude, phase) in [(50usize, 2.5, 0.0), (123, 0.3, 1.1), (7, 1.0, -2.0)] {
                let x = sine(n, fs, k0 as f64 * df, amplitude, phase);
                let s = amplitude_spectrum(&x, fs, &options(window, Detrend::None, None)).unwrap();
                assert!(
                    (s.amplitudes[k0] - amplitude).abs() < ROUNDING,
                    "{window:?} n={n} bin {k0}: {} vs {amplitude}",
                    s.amplitudes[k0]
                );
            }
        }
    }
}

#[test]
fn rectangular_window_puts_a_bin_tone_in_one_bin_and_hann_in_three() {
    let (n, fs, k0, a) = (512usize, 512.0, 40usize, 1.7);
    let x = sine(n, fs, k0 as f64, a, 0.4);

    // rectangular: A at k0, 0 elsewhere
    let rect =
        amplitude_spectrum(&x, fs, &options(Window::Rectangular, Detrend::None, None)).unwrap();
    for (k, v) in rect.amplitudes.iter().enumerate() {
        let want = if k == k0 { a } else { 0.0 };
        assert!((v - want).abs() < ROUNDING, "rect bin {k}: {v}");
    }

    // Hann: the window's transform is ½δ_0 − ¼δ_{±1}, so A at k0 and A/2 at k0 ± 1
    let hann = amplitude_spectrum(&x, fs, &options(Window::Hann, Detrend::None, None)).unwrap();
    for (k, v) in hann.amplitudes.iter().enumerate() {
        let want = match k.abs_diff(k0) {
            0 => a,
            1 => a / 2.0,
            _ => 0.0,
        };
        assert!((v - want).abs() < ROUNDING, "hann bin {k}: {v}");
    }
}

#[test]
fn zero_padded_tone_on_the_finer_grid_reads_its_amplitude() {
    // n = 300 zero-padded to nfft = 1200: fine bins of fs/1200, four per coarse bin
    let (n, nfft, fs, a) = (300usize, 1200usize, 600.0, 0.9);
    let fine_df = fs / nfft as f64;
    for (window, half_bin_gain) in [
        // gain of a tone half a bin off: |W(½)|/W(0) = 2/π (rect), 8/(3π) (Hann) for
        // large n; at n = 300 with the image leakage it is within 1 % of that
        (Window::Rectangular, 2.0 / std::f64::consts::PI),
        (Window::Hann, 8.0 / (3.0 * std::f64::consts::PI)),
    ] {
        // on a coarse bin (32 = fine bin 128) the padded spectrum reads A there
        let f = 128.0 * fine_df;
        let x = sine(n, fs, f, a, 0.2);
        let s = amplitude_spectrum(&x, fs, &options(window, Detrend::None, Some(nfft))).unwrap();
        assert_eq!(s.amplitudes.len(), nfft / 2 + 1);
        assert!((s.frequencies_hz[128] - f).abs() < 1e-12);
        assert!(
            (s.amplitudes[128] - a).abs() < ROUNDING,
            "{window:?}: {}",
            s.amplitudes[128]
        );

        // half a coarse bin off (fine bin 130): without padding the tone falls between
        // coarse bins 32 and 33 and reads A times the half-bin gain (scalloping) ...
        let f = 130.0 * fine_df;
        let x = sine(n, fs, f, a, 0.2);
        let coarse = amplitude_spectrum(&x, fs, &options(window, Detrend::None, None)).unwrap();
        let gain = coarse.amplitudes[32] / a;
        assert!(
            (gain / half_bin_gain - 1.0).abs() < 1e-2,
            "{window:?}: gain {gain}"
        );

        // ... while padding samples the main lobe at the tone itself, which reads A up to
        // the leakage of the negative-frequency image 65 coarse bins away (< 1 % for rect)
        let s = amplitude_spectrum(&x, fs, &options(window, Detrend::None, Some(nfft))).unwrap();
        let peak = s.peaks(Threshold::RelativeToMax(0.5)).unwrap()[0];
        assert_eq!(peak.bin, 130, "{window:?}");
        assert!((peak.frequency_hz - f).abs() < 0.05 * fine_df, "{window:?}");
        assert!((s.amplitudes[130] / a - 1.0).abs() < 1e-2, "{window:?}");
    }
}

#[test]
fn constant_reads_at_dc_unless_detrended_and_nyquist_is_not_doubled() {
    let (n, fs, c) = (64usize, 64.0, -1.25);
    let x = vec![c; n];
    for window in Window::ALL {
        let raw = amplitude_spectrum(&x, fs, &options(window, Detrend::None, None)).unwrap();
        assert!((raw.amplitudes[0] - c.abs()).abs() < ROUNDING, "{window:?}");
        let removed =
            amplitude_spectrum(&x, fs, &options(window, Detrend::Constant, None)).unwrap();
        assert!(
            removed.amplitudes.iter().all(|v| v.abs() < ROUNDING),
            "{window:?}"
        );
    }

    // A·cos(π i) = A·(−1)^i is the Nyquist tone; it has no mirror, so c_k = 1 keeps A
    let a = 0.6;
    let x: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { a } else { -a }).collect();
    let s = amplitude_spectrum(&x, fs, &options(Window::Rectangular, Detrend::None, None)).unwrap();
    assert!((s.frequencies_hz[n / 2] - fs / 2.0).abs() < 1e-12);
    assert!(
        (s.amplitudes[n / 2] - a).abs() < ROUNDING,
        "{}",
        s.amplitudes[n / 2]
    );
}

/// Sweeps a tone across one bin; the log-parabola through the Hann main lobe locates it
/// within 0.05 bin (the brief's tolerance; its analytic error is ≈ 0.016 bin) and reads
/// its amplitude within 4 % (the worst case is ≈ 3.8 %, at a quarter bin).
#[test]
fn off_bin_tone_frequency_is_recovered_within_005_bin_with_hann() {
    let (n, fs) = (1024usize, 1024.0);
    let df = fs / n as f64;
    let mut worst = 0.0f64;
    for step in 0..=20 {
        let delta = step as f64 / 20.0;
        let f = (100.0 + delta) * df;
        let a = 1.3;
        let x = sine(n, fs, f, a, 0.3 + delta);
        let s =
            amplitude_spectrum(&x, fs, &options(Window::Hann, Detrend::Constant, None)).unwrap();
        let peak = s.peaks(Threshold::RelativeToMax(0.5)).unwrap()[0];
        let error_bins = (peak.frequency_hz - f).abs() / df;
        worst = worst.max(error_bins);
        assert!(error_bins < 0.05, "δ={delta}: error {error_bins} bin");
        assert!(
            (peak.amplitude / a - 1.0).abs() < 0.04,
            "δ={delta}: {}",
            peak.amplitude
        );
    }
    // the interpolation does something: a bin-centred estimate would err 0.5 bin
    assert!(worst < 0.02, "worst {worst}");
}

#[test]
fn peaks_are_sorted_strongest_first_and_thresholds_select() {
    // three on-bin tones (rect window: no leakage) plus weak noise
    let (n, fs) = (2000usize, 1000.0);
    let mut rng = XorShift64::new(42);
    let x: Vec<f64> = sine(n, fs, 60.0, 0.5, 0.0)
        .iter()
        .zip(sine(n, fs, 200.0, 2.0, 1.0))
        .zip(sine(n, fs, 333.5, 1.0, 2.0))
        .zip(rng.noise(n))
        .map(|(((a, b), c), e)| a + b + c + 1e-3 * e)
        .collect();
    let s = amplitude_spectrum(&x, fs, &options(Window::Hann, Detrend::Constant, None)).unwrap();

    let strong = s.peaks(Threshold::RelativeToMax(0.2)).unwrap();
    let freqs: Vec<f64> = strong.iter().map(|p| p.frequency_hz).collect();
    assert_eq!(strong.len(), 3, "{freqs:?}");
    for (p, (f, a)) in strong.iter().zip([(200.0, 2.0), (333.5, 1.0), (60.0, 0.5)]) {
        assert!((p.frequency_hz - f).abs() < 1e-3, "{freqs:?}");
        assert!((p.amplitude - a).abs() < 1e-2 * a, "{p:?}");
        assert_eq!(p.bin, (f * 2.0) as usize);
    }

    // an absolute level between the tones keeps the two strongest
    let two = s.peaks(Threshold::Absolute(0.75)).unwrap();
    assert_eq!(two.len(), 2);

    // every local maximum (noise included) is kept with a zero level, sorted
    let all = s.peaks(Threshold::Absolute(0.0)).unwrap();
    assert!(all.len() > 100);
    assert!(all.windows(2).all(|w| w[0].amplitude >= w[1].amplitude));
}

#[test]
fn find_peaks_handles_plateaus_edges_and_zero_neighbours() {
    let f: Vec<f64> = (0..7).map(|k| k as f64 * 0.5).collect();
    // edges are never peaks; a plateau counts once; zeros force the linear fit
    let v = [9.0, 1.0, 3.0, 3.0, 1.0, 0.0, 5.0];
    let peaks = find_peaks(&f, &v, Threshold::Absolute(0.0)).unwrap();
    assert_eq!(peaks.len(), 1, "{peaks:?}");
    assert_eq!(peaks[0].bin, 2);
    // the log-parabola through 1, 3, 3 has its vertex midway along the plateau: δ = ½
    assert!((peaks[0].frequency_hz - 1.25).abs() < 1e-15, "{peaks:?}");

    // a symmetric triple with a zero neighbour: linear parabola, vertex at the bin
    let v = [0.0, 2.0, 0.0];
    let p = find_peaks(&f[..3], &v, Threshold::Absolute(0.0)).unwrap();
    assert_eq!(p.len(), 1);
    assert!((p[0].frequency_hz - 0.5).abs() < 1e-15 && (p[0].amplitude - 2.0).abs() < 1e-15);

    // too short for any interior bin
    assert!(
        find_peaks(&[0.0, 1.0], &[1.0, 2.0], Threshold::Absolute(0.0))
            .unwrap()
            .is_empty()
    );
}
