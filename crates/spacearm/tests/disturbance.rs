//! Random base disturbances: the realization has the spectrum, rms, derivatives and seeding it
//! must have, and bad tables are reported where they are. The PSD estimate is written here (the
//! core does not depend on spacearm-signal); every tolerance says where it comes from.

use std::f64::consts::TAU;

use spacearm::disturbance::{Channel, Spectrum};
use spacearm::{BaseMotion, Disturbance, Model, scenario};

/// A scenario of `duration` s whose base has the given `[[base.disturbance]]` tables.
fn model(duration: f64, tables: &[&str]) -> Model {
    let mut src = format!("duration = {duration}\noutput_rate = 100.0\n");
    for t in tables {
        src.push_str("\n[[base.disturbance]]\n");
        src.push_str(t);
        src.push('\n');
    }
    scenario::load_str(&src, "test.toml").unwrap()
}

/// The one disturbance of a model.
fn only(m: &Model) -> &Disturbance {
    assert_eq!(m.base.disturbances.len(), 1);
    &m.base.disturbances[0]
}

/// x(t_j), t_j = j/fs, j = 0..n.
fn realization(d: &Disturbance, fs: f64, n: usize) -> Vec<f64> {
    (0..n).map(|j| d.sample(j as f64 / fs).value).collect()
}

/// One-sided Welch PSD (unit²/Hz) with a periodic Hann window of `len` samples (a power of 2 is
/// not needed: a plain DFT), 50 % overlap, no detrending. Returns (bin spacing Hz, PSD, segments).
fn welch(x: &[f64], fs: f64, len: usize) -> (f64, Vec<f64>, usize) {
    let w: Vec<f64> = (0..len)
        .map(|n| 0.5 * (1.0 - (TAU * n as f64 / len as f64).cos()))
        .collect();
    let w2: f64 = w.iter().map(|v| v * v).sum();
    let (cos, sin): (Vec<f64>, Vec<f64>) = (0..len)
        .map(|m| (TAU * m as f64 / len as f64).sin_cos())
        .map(|(s, c)| (c, s))
        .unzip();
    let bins = len / 2 + 1;
    let mut psd = vec![0.0; bins];
    let mut segments = 0;
    let mut start = 0;
    while start + len <= x.len() {
        let seg: Vec<f64> = (0..len).map(|n| w[n] * x[start + n]).collect();
        for (k, p) in psd.iter_mut().enumerate() {
            let (mut re, mut im) = (0.0, 0.0);
            for (n, v) in seg.iter().enumerate() {
                let m = (k * n) % len;
                re += v * cos[m];
                im -= v * sin[m];
            }
            // one-sided: twice the two-sided density except at 0 and Nyquist
            let one_sided = if k == 0 || 2 * k == len { 1.0 } else { 2.0 };
            *p += one_sided * (re * re + im * im) / (fs * w2);
        }
        segments += 1;
        start += len / 2;
    }
    psd.iter_mut().for_each(|p| *p /= segments as f64);
    (fs / len as f64, psd, segments)
}

#[test]
fn a_flat_band_has_the_target_welch_level_and_no_power_outside() {
    // 200 s at 100 Hz, band 2–8 Hz, rms 0.5 rad/s: S₀ = rms²/6 Hz
    let m = model(
        200.0,
        &[
            "channel = \"rotation_rate\"\nspectrum = \"band\"\nlow = 2.0\nhigh = 8.0\nrms = 0.5\nseed = 7",
        ],
    );
    let d = only(&m);
    assert_eq!(d.component_count(), 2400);
    let fs = 100.0;
    let x = realization(d, fs, 20_000);
    let (df, psd, segments) = welch(&x, fs, 1024);
    assert_eq!(segments, 38);
    let s0 = 0.25 / 6.0;
    let freq = |k: usize| k as f64 * df;

    // Band average over 2.5–7.5 Hz (clear of the window's main lobe at the edges). For a Gaussian
    // process the relative std of a band-averaged Welch level is ≈ 1/sqrt(B·W) = 1/sqrt(5·200)
    // = 3.2 % (random phases with fixed amplitudes scatter less: 25 seeds stayed within ±5.1 %);
    // allow 4σ = 13 %.
    let inner: Vec<f64> = (0..psd.len())
        .filter(|&k| (2.5..=7.5).contains(&freq(k)))
        .map(|k| psd[k] / s0)
        .collect();
    let mean = inner.iter().sum::<f64>() / inner.len() as f64;
    assert!((mean - 1.0).abs() < 0.13, "band level {mean} × S₀");
    // Each bin is a χ² with about 2·38 degrees of freedom (relative std 1/sqrt(38) ≈ 16 %): a
    // bin below 0.3 S₀ or above 2 S₀ is more than 4σ out, a hole or a spike in the synthesis
    // (25 seeds: 0.66–1.41).
    for (i, &p) in inner.iter().enumerate() {
        assert!((0.3..2.0).contains(&p), "bin {i} of the band: {p} × S₀");
    }
    // Out of band (≥ 10 bins from the edges): only Hann leakage, whose power b bins from a
    // component is at most 1/(π²b²(b²−1)²) ≈ 1e-6 of it for b = 10, falling as b⁻⁶.
    let total: f64 = psd.iter().sum::<f64>() * df;
    let outside: f64 = (0..psd.len())
        .filter(|&k| freq(k) < 1.0 || freq(k) > 9.0)
        .map(|k| psd[k])
        .sum::<f64>()
        * df;
    assert!(
        outside < 1e-3 * total,
        "out-of-band power {outside} of {total}"
    );
    // Parseval for the estimate: ∫S df ≈ rms² within the band-average tolerance
    assert!((total / 0.25 - 1.0).abs() < 0.13, "∫S df = {total}");
}

#[test]
fn the_rms_is_exact_by_construction_and_the_sample_rms_is_close() {
    // 0–10 Hz over 20 s: K = 400 components at (k + ½)Δf, Δf = 1/40 Hz
    let m = model(
        20.0,
        &[
            "channel = \"acceleration_x\"\nspectrum = \"band\"\nlow = 0.0\nhigh = 10.0\nrms = 0.3\nseed = 3",
        ],
    );
    let d = only(&m);
    // sqrt(Σ A_k²/2) against `rms`: a sum of 400 squares rounds to a few ε
    assert!(
        (d.theoretical_rms() - 0.3).abs() < 1e-14,
        "{}",
        d.theoretical_rms()
    );
    // Over 1/Δf = 40 s, x² is periodic (x(t + 1/Δf) = −x(t) for a grid at odd multiples of Δf/2),
    // and sampled at 50 Hz every cross term sums to zero exactly: the sample rms is the
    // theoretical one to rounding (the first 20 s from the table, the rest from the exact sums).
    let fs = 50.0;
    let n = (fs / d.frequency_step()).round() as usize;
    assert_eq!(n, 2000);
    let x = realization(d, fs, n);
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    assert!((rms / 0.3 - 1.0).abs() < 1e-10, "full-period rms {rms}");

    // Over the run itself, half the period: the cross terms no longer cancel. With K equal
    // amplitudes and independent phases the mean square then has relative std 1/sqrt(K) (the
    // adjacent-pair terms ⟨cos(2π nΔf t + ψ)⟩ = −2 sin ψ/(πn) for odd n), the rms 1/(2 sqrt(K)):
    // for 0–10 Hz over 200 s (K = 4000) 0.8 % (25 seeds gave 0.95 %, with tails); allow 4σ = 3.2 %.
    let m = model(
        200.0,
        &["channel = \"rotation_rate\"\nspectrum = \"band\"\nhigh = 10.0\nrms = 0.3\nseed = 11"],
    );
    let d = only(&m);
    assert_eq!(d.component_count(), 4000);
    let x = realization(d, 100.0, 20_000);
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    let tol = 4.0 / (2.0 * (4000f64).sqrt());
    assert!(
        (rms / 0.3 - 1.0).abs() < tol,
        "sample rms {rms} (tolerance {tol})"
    );
}

#[test]
fn angle_rate_and_alpha_are_derivatives_of_each_other() {
    // the paper's periodic rotation plus a 0–10 Hz rate disturbance and an x acceleration one
    let src = "duration = 8.0\noutput_rate = 100.0\n[base.rotation]\nrate_amplitude = 0.5\nfrequency = 1.0\n\
               [[base.disturbance]]\nchannel = \"rotation_rate\"\nspectrum = \"band\"\nhigh = 10.0\nrms = 0.3\nseed = 1\n\
               [[base.disturbance]]\nchannel = \"acceleration_x\"\nspectrum = \"peak\"\ncentre = 3.0\nbandwidth = 1.0\nrms = 2.0\nseed = 2\n";
    let m = scenario::load_str(src, "fd.toml").unwrap();
    let b = &m.base;
    assert_eq!(b.state(0.0).angle, 0.0);
    assert_eq!(b.state(0.0).velocity_w, [0.0, 0.0]);
    // Central differences err by h²/6·max|f'''| (+ rounding ε|f|/h and the table's 1e-15
    // relative error over h, both below 1e-10 here). Bounds of f''' from the components:
    // Σ A_k ω_k² for the angle → rate and velocity → acceleration, Σ A_k ω_k³ for rate → alpha,
    // with the periodic rotation's 0.5·(2π)² and 0.5·(2π)³ added.
    let moment = |d: &Disturbance, p: i32| {
        d.components()
            .map(|(f, a, _)| a * (TAU * f).powi(p))
            .sum::<f64>()
    };
    let (rot, acc) = (&b.disturbances[0], &b.disturbances[1]);
    let h = 1e-4;
    let tol_rate = h * h / 6.0 * (moment(rot, 2) + 0.5 * TAU.powi(2)) + 1e-10;
    let tol_alpha = h * h / 6.0 * (moment(rot, 3) + 0.5 * TAU.powi(3)) + 1e-10;
    let tol_acc = h * h / 6.0 * moment(acc, 2) + 1e-10;
    for i in 1..80 {
        let t = 0.1 * i as f64 + 0.0123;
        let (p, c, q) = (b.state(t - h), b.state(t), b.state(t + h));
        let fd = |a: f64, b: f64| (b - a) / (2.0 * h);
        assert!(
            (fd(p.angle, q.angle) - c.rate).abs() < tol_rate,
            "t = {t}: θ₀ vs ω"
        );
        assert!(
            (fd(p.rate, q.rate) - c.alpha).abs() < tol_alpha,
            "t = {t}: ω vs α"
        );
        assert!(
            (fd(p.velocity_w[0], q.velocity_w[0]) - c.accel_w[0]).abs() < tol_acc,
            "t = {t}: v_x vs a_x"
        );
        assert_eq!(c.accel_w[1], 0.0, "only x is disturbed");
    }
    // the bounds are not vacuous: the disturbance moves the rate by far more than they allow
    let spread = (0..800)
        .map(|i| b.state(i as f64 * 0.01).rate)
        .fold(0.0f64, |a, x| a.max(x.abs()));
    assert!(spread > 1e3 * tol_rate, "{spread} vs {tol_rate}");
    assert!(!b.is_inertial());
}

#[test]
fn the_same_seed_gives_the_same_realization_on_any_thread() {
    let text = "duration = 8.0\noutput_rate = 100.0\n[[base.disturbance]]\nchannel = \"rotation_rate\"\n\
                spectrum = \"band\"\nhigh = 10.0\nrms = 0.1\nseed = 42\n";
    let samples = |m: &Model| -> Vec<u64> {
        (0..800)
            .flat_map(|i| {
                let s = m.base.state(i as f64 * 0.01);
                [s.angle.to_bits(), s.rate.to_bits(), s.alpha.to_bits()]
            })
            .collect()
    };
    let a = scenario::load_str(text, "a.toml").unwrap();
    let b = scenario::load_str(text, "a.toml").unwrap();
    assert_eq!(a, b, "two builds from one text");
    assert_eq!(samples(&a), samples(&b));
    let threads: Vec<_> = (0..2)
        .map(|_| {
            let text = text.to_string();
            std::thread::spawn(move || {
                let m = scenario::load_str(&text, "a.toml").unwrap();
                (m.base.disturbances[0].clone(), samples(&m))
            })
        })
        .collect();
    for t in threads {
        let (d, s) = t.join().unwrap();
        assert_eq!(d, a.base.disturbances[0]);
        assert_eq!(s, samples(&a));
    }
    // another seed: other phases, another signal
    let c = scenario::load_str(&text.replace("seed = 42", "seed = 43"), "c.toml").unwrap();
    let (da, dc) = (&a.base.disturbances[0], &c.base.disturbances[0]);
    assert_eq!(da.component_count(), dc.component_count());
    let same_phases = da
        .components()
        .zip(dc.components())
        .filter(|(x, y)| x.2 == y.2)
        .count();
    assert_eq!(same_phases, 0);
    let (sa, sc) = (samples(&a), samples(&c));
    assert!(sa.iter().zip(&sc).skip(3).all(|(x, y)| x != y));
}

#[test]
fn the_phases_of_a_seed_never_change() {
    // Regression guard of the documented recipe φ_k = 2π·(u_k >> 11)·2⁻⁵³ with u_k the outputs of
    // ChaCha8Rng::seed_from_u64(seed): if this fails, every scenario's realization has changed
    // (a new rand_chacha stream or seed expansion), and the paper cases' levels must be rechecked.
    let d = Disturbance::new(
        Channel::RotationRate,
        Spectrum::Band {
            low: 0.0,
            high: 1.0,
        },
        Some(1.0),
        1,
        2.0,
    )
    .unwrap();
    let phases: Vec<f64> = d.components().map(|c| c.2).collect();
    // the recipe, followed independently
    use rand_chacha::rand_core::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let recipe: Vec<f64> = (0..4)
        .map(|_| TAU * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
        .collect();
    assert_eq!(phases, recipe);
    // and the numbers it gave when it was introduced
    assert_eq!(phases, PHASES_OF_SEED_1, "{phases:?}");
}

/// The four phases of seed 1 (rad), recorded when the recipe was introduced.
const PHASES_OF_SEED_1: [f64; 4] = [
    2.528892008289398,
    0.5050657388842066,
    3.7482981636982755,
    1.3780569815991395,
];

#[test]
fn a_peak_spectrum_has_its_maximum_at_the_centre() {
    // centre 2 Hz, bandwidth 0.5 Hz (σ = 0.25 Hz, components on [1, 3] Hz), 200 s at 20 Hz
    let m = model(
        200.0,
        &[
            "channel = \"acceleration_y\"\nspectrum = \"peak\"\ncentre = 2.0\nbandwidth = 0.5\nrms = 1.0\nseed = 5",
        ],
    );
    let d = only(&m);
    let (lo, hi) = d.spectrum().support();
    assert_eq!((lo, hi), (1.0, 3.0));
    let fs = 20.0;
    let x = realization(d, fs, 4000);
    let (df, psd, _) = welch(&x, fs, 256);
    let freq = |k: usize| k as f64 * df;
    // The argmax: bins 1σ away have 0.61 of the peak level; with 18 % scatter per bin
    // (1/sqrt(30 segments)) a bin that far winning is a > 3σ event. It must be within σ.
    let kmax = (0..psd.len())
        .max_by(|&a, &b| psd[a].total_cmp(&psd[b]))
        .unwrap();
    assert!(
        (freq(kmax) - 2.0).abs() <= 0.25,
        "peak at {} Hz",
        freq(kmax)
    );
    // The power-weighted centroid c = Σ f P / Σ P: with relative scatter s = 18 % per bin,
    // std(c) ≈ s·sqrt(Σ(f − c)²P²)/ΣP ≈ 0.0525·s·sqrt(1.9 for Hann-correlated bins) = 0.013 Hz
    // (25 seeds: within ±0.024 Hz); allow 0.06 Hz.
    let (num, den) =
        (0..psd.len()).fold((0.0, 0.0), |(n, s), k| (n + freq(k) * psd[k], s + psd[k]));
    assert!((num / den - 2.0).abs() < 0.06, "centroid {} Hz", num / den);
    // nothing below 0.5 Hz or above 3.5 Hz (≥ 6 bins beyond the support [1, 3] Hz, whose edges
    // carry e⁻⁸ = 3e-4 of the peak level) but leakage of at most ≈ 2e-5 per component
    let outside: f64 = (0..psd.len())
        .filter(|&k| freq(k) < 0.5 || freq(k) > 3.5)
        .map(|k| psd[k])
        .sum();
    assert!(outside < 1e-5 * den, "{outside} of {den}");
    // the Gaussian width: the PSD's power-weighted standard deviation about the centroid is σ
    // (0.9997σ after the truncation at ±4σ) widened by the Hann kernel, whose spectral variance
    // is 1/(3T_seg²) (T_seg = 12.8 s: 0.045 Hz): sqrt(0.25² + 0.045²) = 0.254 Hz. Its scatter is
    // a few % (25 seeds: within ±4.6 %); allow 10 %.
    let c = num / den;
    let var = (0..psd.len())
        .map(|k| (freq(k) - c).powi(2) * psd[k])
        .sum::<f64>()
        / den;
    let expected = (0.0625f64 + 1.0 / (3.0 * 12.8f64.powi(2))).sqrt();
    assert!(
        (var.sqrt() / expected - 1.0).abs() < 0.1,
        "spread {} Hz",
        var.sqrt()
    );
}

#[test]
fn bad_disturbances_are_reported_at_their_line_and_key() {
    let base = "duration = 8.0\noutput_rate = 100.0\n\n[[base.disturbance]]\nchannel = \"rotation_rate\"\nspectrum = \"band\"\nhigh = 10.0\nrms = 0.1\nseed = 1\n";
    let err = |src: &str| scenario::load_str(src, "bad.toml").unwrap_err();
    // line numbers: 5 channel, 6 spectrum, 7 high, 8 rms, 9 seed; a second table starts at 11
    let cases: Vec<(String, usize, &str, &str)> = vec![
        (
            base.replace("\"rotation_rate\"", "\"yaw\""),
            5,
            "base.disturbance[0].channel",
            "unknown channel",
        ),
        (
            base.replace("\"band\"", "\"pink\""),
            6,
            "base.disturbance[0].spectrum",
            "unknown spectrum",
        ),
        (
            base.replace("rms = 0.1", "rms = -0.1"),
            8,
            "base.disturbance[0].rms",
            "must not be negative",
        ),
        (
            base.replace("high = 10.0", "high = 0.0"),
            7,
            "base.disturbance[0].high",
            "greater than `low`",
        ),
        (
            base.replace("high = 10.0", "high = inf"),
            7,
            "base.disturbance[0].high",
            "finite",
        ),
        (
            base.replace("high = 10.0", "high = 10.0\ncentre = 2.0"),
            8,
            "base.disturbance[0].centre",
            "not a key of spectrum \"band\"",
        ),
        (
            base.replace("seed = 1", "seed = -1"),
            9,
            "base.disturbance[0].seed",
            "u64",
        ),
        (
            base.replace("seed = 1", "seed = 1.5"),
            9,
            "base.disturbance[0].seed",
            "u64",
        ),
        (
            base.replace("rms = 0.1", "rms = 0.1\nlevel = 3"),
            9,
            "base.disturbance[0].level",
            "level",
        ),
        (
            format!(
                "{base}\n[[base.disturbance]]\nchannel = \"acceleration_x\"\nspectrum = \"peak\"\ncentre = 2.0\nbandwidth = 0.0\nrms = 1.0\nseed = 2\n"
            ),
            15,
            "base.disturbance[1].bandwidth",
            "must be positive",
        ),
        (
            format!(
                "{base}\n[[base.disturbance]]\nchannel = \"acceleration_y\"\nspectrum = \"table\"\nfrequencies = [1.0, 3.0, 2.0]\npsd = [1.0, 1.0, 1.0]\nseed = 2\n"
            ),
            14,
            "base.disturbance[1].frequencies[2]",
            "increase strictly",
        ),
        (
            format!(
                "{base}\n[[base.disturbance]]\nchannel = \"acceleration_y\"\nspectrum = \"table\"\nfrequencies = [1.0, 2.0]\npsd = [1.0, 1.0, 1.0]\nseed = 2\n"
            ),
            15,
            "base.disturbance[1].psd",
            "one PSD value per frequency",
        ),
        (
            format!(
                "{base}\n[[base.disturbance]]\nchannel = \"acceleration_y\"\nspectrum = \"table\"\nfrequencies = [1.0, 2.0]\npsd = [1.0, -1.0]\nseed = 2\n"
            ),
            15,
            "base.disturbance[1].psd[1]",
            "must not be negative",
        ),
        (
            format!(
                "{base}\n[[base.disturbance]]\nchannel = \"acceleration_y\"\nspectrum = \"table\"\nfrequencies = [1.0]\npsd = [1.0]\nseed = 2\n"
            ),
            14,
            "base.disturbance[1].frequencies",
            "at least 2 points",
        ),
    ];
    for (src, line, key, text) in &cases {
        let e = err(src);
        assert_eq!((e.line, e.key.as_str()), (*line, *key), "{e}\n{src}");
        assert!(e.message.contains(text), "{e}");
        assert!(
            e.to_string().starts_with(&format!("bad.toml:{line}:")),
            "{e}"
        );
    }
    // a missing key of the chosen spectrum points at its table
    let e = err(&base.replace("high = 10.0\n", ""));
    assert_eq!(e.key, "base.disturbance[0].high", "{e}");
    assert!(e.line >= 4 && e.message.contains("missing"), "{e}");
}

#[test]
fn a_table_spectrum_keeps_its_own_level_unless_rms_is_given() {
    // S = 0.02 unit²/Hz flat on 1–3 Hz as a table: rms² = ∫S df = 0.04
    let t = "channel = \"acceleration_x\"\nspectrum = \"table\"\nfrequencies = [1.0, 3.0]\npsd = [0.02, 0.02]\nseed = 4";
    let m = model(8.0, &[t]);
    assert!((only(&m).theoretical_rms() - 0.2).abs() < 1e-15);
    assert_eq!(only(&m).rms(), None);
    let m = model(8.0, &[&format!("{t}\nrms = 0.5")]);
    assert!((only(&m).theoretical_rms() - 0.5).abs() < 1e-15);
    // rms = 0: a disturbance that does nothing, and an inertial base
    let m = model(8.0, &[&format!("{t}\nrms = 0.0")]);
    assert!(only(&m).is_zero() && m.base.is_inertial());
    assert_eq!(m.base.state(1.3), BaseMotion::at_rest().state(1.3));
    // the resolved file writes the table back as given (no rms invented)
    let m = model(8.0, &[t]);
    let again = scenario::load_str(&m.to_toml(), "resolved.toml").unwrap();
    assert_eq!(m, again);
    assert!(!m.to_toml().contains("rms"), "{}", m.to_toml());
}
