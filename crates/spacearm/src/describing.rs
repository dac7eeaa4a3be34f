//! Equivalent viscous damping of the friction laws: the tangent slope, the viscous part, and the
//! describing function at a joint-rate amplitude (used by [`crate::linearize`]).
//!
//! # Describing function
//!
//! Drive a joint with the rate v(t) = a·sin φ, φ = Ωt. The friction torque f(a sin φ) is
//! periodic; its first Fourier harmonic in phase with v is N(a)·v with
//!
//! ```text
//! N(a) = (1/(π a)) ∫₀^{2π} f(a sin φ) sin φ dφ = (4/(π a)) ∫₀^{π/2} f(a sin φ) sin φ dφ
//! ```
//!
//! (the second form because every law is odd, so the integrand has quarter-wave symmetry). N(a)
//! is the viscous coefficient that dissipates the same energy per cycle as the law,
//! ∮ f(v) v dt = N(a)·∮ v² dt, and has no quadrature component (f depends on v alone). Term by
//! term, with b = a/s for a velocity scale s:
//!
//! | term of f(v)                      | its N(a)                                             |
//! |-----------------------------------|------------------------------------------------------|
//! | B_v·v                             | B_v (exactly)                                        |
//! | F·tanh(v/s)                       | (4F/(π a))·T(a/s),  T(b) = ∫₀^{π/2} tanh(b sin φ) sin φ dφ |
//! | F·sign(v) (the limit s → 0)       | 4F/(π a)                                             |
//! | (F_s − F_c)·e^{−(v/v_s)²}·sign(v) | (4(F_s − F_c)/(π a))·D(r)/r,  r = a/v_s, D Dawson's integral |
//!
//! T rises from T(b) = π b/4 (b → 0: N = F/s, the tangent slope) to 1 − π²/(24 b²) (b → ∞),
//! so a Coulomb level F gives the amplitude-dependent damping 4F/(πa) once a ≫ s: large at small
//! amplitude, small at large. The tanh terms and the Stribeck curve's Gaussian have no closed
//! form together, so [`Friction::describing_function`] evaluates the quarter-period integral by
//! composite 16-point Gauss–Legendre quadrature on panels that double in width from the law's
//! smallest velocity scale (φ₁ = s/a) to π/2: the integrand is analytic, with its nearest
//! singularity (tanh's pole at b sin φ = iπ/2) about 1.6 panel widths off the real axis, so each
//! panel is exact to rounding. The tests compare it with a periodic trapezoidal rule over a full
//! cycle (an independent quadrature, spectrally accurate for periodic analytic integrands), with
//! the closed forms of the table's last two rows, and with the tangent slope as a → 0.

use crate::friction::Friction;

/// Gauss–Legendre nodes and weights of order 16 on [−1, 1] (Abramowitz & Stegun, Table 25.4).
const GAUSS_16: [(f64, f64); 8] = [
    (0.095_012_509_837_637_44, 0.189_450_610_455_068_5),
    (0.281_603_550_779_258_9, 0.182_603_415_044_923_6),
    (0.458_016_777_657_227_4, 0.169_156_519_395_002_5),
    (0.617_876_244_402_643_7, 0.149_595_988_816_576_7),
    (0.755_404_408_355_003, 0.124_628_971_255_533_9),
    (0.865_631_202_387_831_7, 0.095_158_511_682_492_78),
    (0.944_575_023_073_232_6, 0.062_253_523_938_647_89),
    (0.989_400_934_991_649_9, 0.027_152_459_411_754_09),
];

impl Friction {
    /// The viscous coefficient B_v alone (N·m·s/rad): the law with its Coulomb and Stribeck
    /// parts dropped (the `viscous` linearization).
    pub fn viscous_coefficient(&self) -> f64 {
        match *self {
            Friction::None => 0.0,
            Friction::StribeckTanh { viscous, .. }
            | Friction::ViscousCoulomb { viscous, .. }
            | Friction::Stribeck { viscous, .. }
            | Friction::Lugre { viscous, .. } => viscous,
        }
    }

    /// The smallest velocity scale of the law (rad/s): where its smooth parts bend.
    fn velocity_scale(&self) -> f64 {
        match *self {
            Friction::None => f64::INFINITY,
            Friction::StribeckTanh {
                coulomb_sharpness,
                stribeck_sharpness,
                ..
            } => 1.0 / coulomb_sharpness.max(stribeck_sharpness),
            Friction::ViscousCoulomb { smoothing, .. } => smoothing,
            Friction::Stribeck {
                stribeck_velocity,
                smoothing,
                ..
            } => smoothing.min(stribeck_velocity),
            Friction::Lugre {
                stribeck_velocity, ..
            } => stribeck_velocity,
        }
    }

    /// The describing function N(a) (N·m·s/rad) of the law at joint-rate amplitude `a` (rad/s,
    /// positive): the viscous coefficient that dissipates, over a cycle of v = a·sin Ωt, the
    /// same energy as the law (module docs). N(a) tends to [`Friction::slope_at_rest`] as
    /// a → 0 and to B_v as a → ∞.
    pub fn describing_function(&self, a: f64) -> f64 {
        if matches!(self, Friction::None) {
            return 0.0;
        }
        let bv = self.viscous_coefficient();
        // N = B_v + (4/(π a)) ∫₀^{π/2} g(a sin φ) sin φ dφ, g = f − B_v v (the bounded part)
        let g = |phi: f64| {
            let v = a * phi.sin();
            (self.torque(v) - bv * v) * phi.sin()
        };
        // panels [0, φ₁], [φ₁, 2φ₁], … up to π/2, φ₁ = s/a
        let half_pi = std::f64::consts::FRAC_PI_2;
        let mut lo = 0.0;
        let mut hi = (self.velocity_scale() / a).min(half_pi);
        let mut integral = 0.0;
        loop {
            let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
            integral += half
                * GAUSS_16
                    .iter()
                    .map(|&(x, w)| w * (g(mid - half * x) + g(mid + half * x)))
                    .sum::<f64>();
            if hi >= half_pi {
                break;
            }
            lo = hi;
            hi = (2.0 * hi).min(half_pi);
        }
        bv + 4.0 / (std::f64::consts::PI * a) * integral
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_weights_integrate_polynomials_of_degree_31() {
        // Σ w = 2 and ∫₋₁¹ x³⁰ dx = 2/31
        let sum: f64 = GAUSS_16.iter().map(|&(_, w)| 2.0 * w).sum();
        assert!((sum - 2.0).abs() < 1e-15, "{sum}");
        let x30: f64 = GAUSS_16.iter().map(|&(x, w)| 2.0 * w * x.powi(30)).sum();
        assert!((x30 - 2.0 / 31.0).abs() < 1e-15, "{x30}");
    }
}
