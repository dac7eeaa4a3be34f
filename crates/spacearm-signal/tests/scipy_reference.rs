//! Windows, Welch PSD and spectrograms against SciPy.
//!
//! The reference values are in `tests/data/scipy_reference.json`, written by
//! `tools/scipy/generate_signal_reference.py` (run `bash tools/scipy/run.sh`; its
//! provenance block names the numpy and SciPy versions). The test signals are defined by
//! formula both there and in [`build_signal`] here; their pseudo-noise is stored in the
//! JSON as explicit numbers. No Python is needed to run this test.

use std::f64::consts::PI;

use serde::Deserialize;
use spacearm_signal::{
    Detrend, SpectrogramScaling, StftOptions, WelchOptions, Window, spectrogram, welch,
};

const REFERENCE: &str = include_str!("data/scipy_reference.json");

#[derive(Deserialize)]
struct Reference {
    provenance: Provenance,
    signals: Vec<Signal>,
    windows: Vec<WindowCase>,
    welch: Vec<WelchCase>,
    spectrogram: Vec<SpectrogramCase>,
}

#[derive(Deserialize)]
struct Provenance {
    numpy: String,
    scipy: String,
}

#[derive(Deserialize)]
struct Signal {
    name: String,
    fs: f64,
    n: usize,
    noise: Vec<f64>,
    x: Vec<f64>,
}

#[derive(Deserialize)]
struct WindowCase {
    window: String,
    n: usize,
    values: Vec<f64>,
}

#[derive(Deserialize)]
struct WelchCase {
    signal: String,
    window: String,
    nperseg: usize,
    noverlap: usize,
    nfft: usize,
    detrend: String,
    f: Vec<f64>,
    psd: Vec<f64>,
}

#[derive(Deserialize)]
struct SpectrogramCase {
    signal: String,
    window: String,
    nperseg: usize,
    noverlap: usize,
    nfft: usize,
    detrend: String,
    scaling: String,
    f: Vec<f64>,
    t: Vec<f64>,
    sxx: Vec<Vec<f64>>,
}

fn reference() -> Reference {
    serde_json::from_str(REFERENCE).expect("tests/data/scipy_reference.json parses")
}

fn window(scipy_name: &str) -> Window {
    Window::ALL
        .into_iter()
        .find(|w| w.scipy_name() == scipy_name)
        .unwrap_or_else(|| panic!("unknown window {scipy_name}"))
}

fn detrend(name: &str) -> Detrend {
    match name {
        "constant" => Detrend::Constant,
        "none" => Detrend::None,
        other => panic!("unknown detrend {other}"),
    }
}

/// The formulas of `generate_signal_reference.py`, with t = i/fs.
fn build_signal(s: &Signal) -> Vec<f64> {
    (0..s.n)
        .map(|i| {
            let t = i as f64 / s.fs;
            let e = s.noise[i];
            match s.name.as_str() {
                "tones_chirp_noise" => {
                    0.25 + 1.5 * (2.0 * PI * 50.0 * t).sin()
                        + 0.7 * (2.0 * PI * 123.4 * t + 0.3).cos()
                        + 0.4 * (2.0 * PI * (20.0 * t + 60.0 * t * t)).sin()
                        + 0.1 * e
                }
                "decaying_sine_odd" => {
                    0.02 + (-0.8 * t).exp() * (2.0 * PI * 3.1 * t).sin() + 0.05 * e
                }
                "white_noise" => e,
                other => panic!("no formula for signal {other}"),
            }
        })
        .collect()
}

fn signal<'a>(r: &'a Reference, name: &str) -> (&'a Signal, Vec<f64>) {
    let s = r
        .signals
        .iter()
        .find(|s| s.name == name)
        .expect("signal exists");
    (s, build_signal(s))
}

/// |got − want| ≤ 1e-9·|want| + 1e-12·max|want| elementwise.
///
/// The relative part is the brief's 1e-9 (both sides are FFTs in f64, which agree to
/// ~1e-14 relative on bins holding power). The absolute floor, 1e-12 of the largest value
/// of the case, is for bins that hold only rounding noise — the DC bin after mean
/// removal is ~1e-30 where a relative comparison means nothing — and is still far below
/// any real spectral content.
fn assert_close(got: &[f64], want: &[f64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        let tol = 1e-9 * w.abs() + 1e-12 * scale;
        assert!(
            (g - w).abs() <= tol,
            "{what}[{k}]: {g} vs SciPy {w} (tol {tol:e})"
        );
    }
}

#[test]
fn reference_data_has_provenance_and_the_formulas_reproduce_its_signals() {
    let r = reference();
    assert!(!r.provenance.numpy.is_empty() && !r.provenance.scipy.is_empty());
    assert_eq!(r.signals.len(), 3);
    for s in &r.signals {
        let x = build_signal(s);
        assert_eq!(x.len(), s.x.len());
        // libm sin/cos/exp vs numpy's: a few ulp on O(1) values
        for (i, (a, b)) in x.iter().zip(&s.x).enumerate() {
            assert!((a - b).abs() < 1e-12, "{} sample {i}: {a} vs {b}", s.name);
        }
    }
}

#[test]
fn windows_match_scipy_get_window() {
    let r = reference();
    assert_eq!(r.windows.len(), 20);
    for case in &r.windows {
        let w = window(&case.window).coefficients(case.n);
        // values ≤ 1: absolute 1e-14 is a few ulp of the cosine sums
        assert_eq!(w.len(), case.values.len());
        for (i, (a, b)) in w.iter().zip(&case.values).enumerate() {
            assert!(
                (a - b).abs() < 1e-14,
                "{} n={} [{i}]: {a} vs {b}",
                case.window,
                case.n
            );
        }
    }
}

#[test]
fn welch_matches_scipy_welch() {
    let r = reference();
    assert_eq!(r.welch.len(), 9);
    for case in &r.welch {
        let (s, x) = signal(&r, &case.signal);
        let options = WelchOptions {
            window: window(&case.window),
            segment_len: case.nperseg,
            overlap: case.noverlap,
            nfft: Some(case.nfft),
            detrend: detrend(&case.detrend),
        };
        let what = format!(
            "welch {} {} L={} overlap={} nfft={} {}",
            case.signal, case.window, case.nperseg, case.noverlap, case.nfft, case.detrend
        );
        let psd = welch(&x, s.fs, &options).unwrap();
        assert_close(&psd.frequencies_hz, &case.f, &format!("{what} f"));
        assert_close(&psd.psd, &case.psd, &format!("{what} psd"));
    }
}

#[test]
fn spectrogram_matches_scipy_spectrogram() {
    let r = reference();
    assert_eq!(r.spectrogram.len(), 8);
    for case in &r.spectrogram {
        let (s, x) = signal(&r, &case.signal);
        let scaling = match case.scaling.as_str() {
            "density" => SpectrogramScaling::Density,
            "spectrum" => SpectrogramScaling::Power,
            other => panic!("unknown scaling {other}"),
        };
        let options = StftOptions {
            window: window(&case.window),
            segment_len: case.nperseg,
            overlap: case.noverlap,
            nfft: Some(case.nfft),
            detrend: detrend(&case.detrend),
            scaling,
        };
        let what = format!(
            "spectrogram {} {} L={} overlap={} nfft={} {} {}",
            case.signal,
            case.window,
            case.nperseg,
            case.noverlap,
            case.nfft,
            case.detrend,
            case.scaling
        );
        let sg = spectrogram(&x, s.fs, &options).unwrap();
        assert_close(&sg.frequencies_hz, &case.f, &format!("{what} f"));
        assert_close(&sg.times_s, &case.t, &format!("{what} t"));
        assert_eq!(sg.n_times(), case.sxx.len(), "{what}: segments");
        let flat: Vec<f64> = case.sxx.iter().flatten().copied().collect();
        assert_close(&sg.values, &flat, &format!("{what} sxx"));

        // Amplitude scaling is SciPy's 'spectrum' under a square root: c_k|X_k|/Σw =
        // √(c_k · c_k|X_k|²/(Σw)²), with c_k = 1 at DC and Nyquist and 2 elsewhere
        if scaling == SpectrogramScaling::Power {
            let amplitude = spectrogram(
                &x,
                s.fs,
                &StftOptions {
                    scaling: SpectrogramScaling::Amplitude,
                    ..options
                },
            )
            .unwrap();
            let nfft = case.nfft;
            let want: Vec<f64> = case
                .sxx
                .iter()
                .flat_map(|row| {
                    row.iter().enumerate().map(move |(k, p)| {
                        let c = if k == 0 || (nfft.is_multiple_of(2) && k == nfft / 2) {
                            1.0
                        } else {
                            2.0
                        };
                        (c * p).sqrt()
                    })
                })
                .collect();
            // the square root halves relative errors but lifts the rounding-noise floor
            // to √(1e-30): compare with the same rule on amplitudes
            assert_close(&amplitude.values, &want, &format!("{what} amplitude"));
        }
    }
}
