//! Window shapes, coherent gain and equivalent noise bandwidth against closed forms.

use spacearm_signal::{Window, coherent_gain, enbw_bins, enbw_hz};

/// For n ≥ 2·terms − 1 the cosine sums vanish and the gains are exact:
/// CG = a_0 and ENBW = (a_0² + ½ Σ_{j≥1} a_j²) / a_0².
#[test]
fn coherent_gain_and_enbw_match_their_closed_forms() {
    for window in Window::ALL {
        let a = window.cosine_coefficients();
        let cg = a[0];
        let enbw = (a[0] * a[0] + 0.5 * a[1..].iter().map(|v| v * v).sum::<f64>()) / (a[0] * a[0]);
        for n in [2 * a.len() - 1, 64, 1000, 8001] {
            let w = window.coefficients(n);
            assert_eq!(w.len(), n);
            assert!(
                (coherent_gain(&w).unwrap() - cg).abs() < 1e-13,
                "{window:?} n={n}"
            );
            assert!(
                (enbw_bins(&w).unwrap() - enbw).abs() < 1e-12,
                "{window:?} n={n}"
            );
            // Hz = bins · fs / n
            let hz = enbw_hz(&w, 250.0).unwrap();
            assert!(
                (hz - enbw * 250.0 / n as f64).abs() < 1e-12,
                "{window:?} n={n}"
            );
        }
    }
    // the textbook values
    let hann = Window::Hann.coefficients(256);
    assert!((enbw_bins(&hann).unwrap() - 1.5).abs() < 1e-13);
    let hamming = Window::Hamming.coefficients(256);
    assert!((enbw_bins(&hamming).unwrap() - 1.362_825_788_751_714_6).abs() < 1e-12);
    let flattop = Window::FlatTop.coefficients(256);
    assert!((enbw_bins(&flattop).unwrap() - 3.770_246_447_443_428_7).abs() < 1e-12);
}

/// Periodic form: w[0] is the window's minimum (0 for Hann) and the window is symmetric
/// about n/2, w[i] = w[n − i], unlike the symmetric form where w[i] = w[n − 1 − i].
#[test]
fn windows_are_periodic_dft_even() {
    for window in Window::ALL {
        for n in [8usize, 9, 100] {
            let w = window.coefficients(n);
            for i in 1..n {
                assert!((w[i] - w[n - i]).abs() < 1e-15, "{window:?} n={n} i={i}");
            }
        }
    }
    let hann = Window::Hann.coefficients(4);
    let want = [0.0, 0.5, 1.0, 0.5];
    assert!(
        hann.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-15),
        "{hann:?}"
    );
    // SciPy's length guards
    assert_eq!(Window::Hann.coefficients(1), vec![1.0]);
    assert!(Window::FlatTop.coefficients(0).is_empty());
}
