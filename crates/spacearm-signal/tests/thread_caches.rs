//! The per-thread FFT planner and window cache change no bit: the same call gives the same
//! result on a fresh thread (empty caches) and after any history of other transforms.

mod common;

use common::XorShift64;
use spacearm_signal::{
    Detrend, SpectrumOptions, StftOptions, WelchOptions, Window, amplitude_spectrum, spectrogram,
    welch,
};

/// Every number of a Welch PSD, an amplitude spectrum and a spectrogram of each case, as bits.
fn results(x: &[f64]) -> Vec<u64> {
    let mut bits = Vec::new();
    for window in Window::ALL {
        for (l, nfft) in [
            (1, 1),
            (1, 2),
            (7, 7),
            (16, 16),
            (16, 37),
            (100, 128),
            (97, 97),
        ] {
            for detrend in [Detrend::None, Detrend::Constant, Detrend::Linear] {
                let welch_options = WelchOptions {
                    window,
                    segment_len: l,
                    overlap: l / 3,
                    nfft: Some(nfft),
                    detrend,
                };
                let psd = welch(x, 50.0, &welch_options).unwrap();
                bits.extend(psd.psd.iter().map(|v| v.to_bits()));
                bits.push(psd.total_power().to_bits());
                let stft = StftOptions {
                    window,
                    segment_len: l,
                    overlap: l / 3,
                    nfft: Some(nfft),
                    detrend,
                    ..StftOptions::new(l)
                };
                let s = spectrogram(x, 50.0, &stft).unwrap();
                bits.extend(s.values.iter().map(|v| v.to_bits()));
                let spectrum_options = SpectrumOptions {
                    window,
                    detrend,
                    nfft: Some(x.len() + nfft),
                };
                let a = amplitude_spectrum(&x[..l.max(2)], 50.0, &spectrum_options).unwrap();
                bits.extend(a.amplitudes.iter().map(|v| v.to_bits()));
            }
            bits.extend(window.coefficients(l).iter().map(|v| v.to_bits()));
        }
    }
    bits
}

/// Transforms of other lengths and windows, more windows than the cache keeps.
fn history(x: &[f64]) {
    for (i, window) in Window::ALL.iter().cycle().take(11).enumerate() {
        let l = 5 + 13 * i;
        let options = WelchOptions {
            window: *window,
            nfft: Some(l + i),
            ..WelchOptions::new(l)
        };
        welch(x, 3.0, &options).unwrap();
        amplitude_spectrum(x, 3.0, &SpectrumOptions::default()).unwrap();
    }
}

#[test]
fn cached_plans_and_windows_give_the_bits_of_fresh_ones() {
    let x: Vec<f64> = XorShift64::new(0xA5A5)
        .noise(300)
        .iter()
        .enumerate()
        .map(|(i, v)| v + 0.01 * i as f64)
        .collect();
    let fresh = {
        let x = x.clone();
        std::thread::spawn(move || results(&x)).join().unwrap()
    };
    let after_history = {
        let x = x.clone();
        std::thread::spawn(move || {
            history(&x);
            let first = results(&x);
            history(&x);
            (first, results(&x))
        })
        .join()
        .unwrap()
    };
    assert!(fresh.len() > 10_000, "{}", fresh.len());
    assert!(
        fresh == after_history.0,
        "results changed after other transforms"
    );
    assert!(
        fresh == after_history.1,
        "results changed on the second pass"
    );
    // and on this (test) thread, whatever ran on it before
    assert!(fresh == results(&x), "results differ between threads");
}
