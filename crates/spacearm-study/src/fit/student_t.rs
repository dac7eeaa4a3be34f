//! Student's t distribution: the quantile behind the 95 % intervals of a fit.
//!
//! ```text
//! P(T ≤ t) = 1 − ½ I_{ν/(ν+t²)}(ν/2, ½)   (t ≥ 0)
//! ```
//!
//! with the regularized incomplete beta function I evaluated by its continued fraction
//! (modified Lentz; Numerical Recipes §6.4) and ln Γ by Lanczos' approximation (g = 7, 9 terms,
//! relative error below 1e-15). The quantile inverts the CDF by bisection to 1e-14 in t.

/// ln Γ(x) for x > 0.
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // reflection: Γ(x) Γ(1 − x) = π / sin(πx)
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The continued fraction of I_x(a, b) (converges fast for x < (a + 1)/(a + b + 2)).
fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..1000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        // even step
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        h *= d * c;
        // odd step
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-16 {
            break;
        }
    }
    h
}

/// The regularized incomplete beta function I_x(a, b), 0 ≤ x ≤ 1.
fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_fraction(b, a, 1.0 - x) / b
    }
}

/// P(T ≤ t) for Student's t with `nu` > 0 degrees of freedom.
pub fn cdf(t: f64, nu: f64) -> f64 {
    let tail = 0.5 * incomplete_beta(0.5 * nu, 0.5, nu / (nu + t * t));
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// The p-quantile (0 < p < 1) of Student's t with `nu` > 0 degrees of freedom.
pub fn quantile(p: f64, nu: f64) -> f64 {
    if p == 0.5 {
        return 0.0;
    }
    if p < 0.5 {
        return -quantile(1.0 - p, nu);
    }
    // bracket: the quantile lies below that of ν = 1 (Cauchy), tan(π(p − ½))
    let (mut lo, mut hi) = (0.0, (std::f64::consts::PI * (p - 0.5)).tan().max(1.0));
    while cdf(hi, nu) < p {
        hi *= 2.0;
    }
    while hi - lo > 1e-14 * hi {
        let mid = 0.5 * (lo + hi);
        if cdf(mid, nu) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms_for_one_and_two_degrees_of_freedom() {
        // ν = 1 (Cauchy): t_p = tan(π(p − ½)); ν = 2: t_p = (2p − 1)·sqrt(2/(4p(1 − p)))
        for p in [0.6, 0.9, 0.975, 0.995] {
            let cauchy = (std::f64::consts::PI * (p - 0.5)).tan();
            assert!((quantile(p, 1.0) / cauchy - 1.0).abs() < 1e-12, "{p}");
            let two = (2.0 * p - 1.0) * (2.0 / (4.0 * p * (1.0 - p))).sqrt();
            assert!((quantile(p, 2.0) / two - 1.0).abs() < 1e-12, "{p}");
        }
    }

    #[test]
    fn the_cdf_integrates_the_density() {
        // an independent check: Simpson's rule on the density
        // f(t) = Γ((ν+1)/2) / (sqrt(νπ) Γ(ν/2)) (1 + t²/ν)^(−(ν+1)/2) from 0 to t_p gives p − ½
        for nu in [3.0, 7.5, 30.0, 1000.0] {
            let t = quantile(0.975, nu);
            let c = (ln_gamma(0.5 * (nu + 1.0)) - ln_gamma(0.5 * nu)).exp()
                / (nu * std::f64::consts::PI).sqrt();
            let f = |x: f64| c * (1.0 + x * x / nu).powf(-0.5 * (nu + 1.0));
            let n = 2000;
            let h = t / n as f64;
            let mut s = f(0.0) + f(t);
            for k in 1..n {
                s += f(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
            }
            assert!((s * h / 3.0 - 0.475).abs() < 1e-10, "ν = {nu}");
        }
    }

    #[test]
    fn large_degrees_of_freedom_approach_the_normal_quantile() {
        // z_0.975 = 1.959963984540054; t_0.975 − z = z(z² + 1)/(4ν) + O(ν⁻²)
        let z = 1.959963984540054;
        let nu = 1e5;
        let expected = z + z * (z * z + 1.0) / (4.0 * nu);
        assert!((quantile(0.975, nu) - expected).abs() < 1e-8);
    }
}
