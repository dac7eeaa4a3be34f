//! Closed-form equations of motion of the 2R arm (eq. 13 of the paper, rederived).
//!
//! An independent second implementation of [`crate::dynamics`] for N = 2, used by the tests.
//! With ψ₁ = θ₀ + θ₁ the absolute angle of link 1, w₁ = ω + θ̇₁, h = m₂ l₁ c₂ sin θ₂ and
//! the world accelerations of the base a = (a_x, a_y):
//!
//! ```text
//! M11 = m₁c₁² + m₂(l₁² + c₂² + 2 l₁ c₂ cos θ₂) + I₁ + I₂
//! M12 = M21 = m₂(c₂² + l₁ c₂ cos θ₂) + I₂,      M22 = m₂c₂² + I₂
//!
//! inverse dynamics with the base moving (ψ̈₁ = α + θ̈₁):
//! τ = M [ψ̈₁, θ̈₂]ᵀ + [ −h(2 w₁ θ̇₂ + θ̇₂²),  h w₁² ]ᵀ + G_a
//! G_a,1 = (m₁c₁ + m₂l₁)(−sin ψ₁ a_x + cos ψ₁ a_y) + m₂c₂(−sin ψ₁₂ a_x + cos ψ₁₂ a_y)
//! G_a,2 = m₂c₂(−sin ψ₁₂ a_x + cos ψ₁₂ a_y),      ψ₁₂ = ψ₁ + θ₂
//! ```
//!
//! The paper's C21 multiplies (θ̇₀ + θ̇₁) by θ̇₁ instead of by (θ̇₀ + θ̇₁), its C11, C12 use θ̇₁
//! without θ̇₀, it has no α term, and the moment arms of F in G1, G2 are wrong; see docs/model.md.

use crate::base::BaseState;
use crate::model::Link;

/// Mass matrix, fixed-base bias and base terms of the 2R arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoLinkTerms {
    /// M(θ) (kg·m²).
    pub mass_matrix: [[f64; 2]; 2],
    /// τ_coriolis (N·m).
    pub tau_coriolis: [f64; 2],
    /// τ_base (N·m).
    pub tau_base: [f64; 2],
    /// τ_load = Jᵀ F + M_z (N·m).
    pub tau_load: [f64; 2],
}

/// Evaluate the closed form for links `l`, state (`q`, `v`), base state `b`, ender load (`f`, `mz`).
pub fn two_link(
    l: &[Link; 2],
    q: [f64; 2],
    v: [f64; 2],
    b: &BaseState,
    f: [f64; 2],
    mz: f64,
) -> TwoLinkTerms {
    let (m1, m2) = (l[0].mass, l[1].mass);
    let (c1, c2) = (l[0].com, l[1].com);
    let (l1, l2) = (l[0].length, l[1].length);
    let (s2, co2) = q[1].sin_cos();
    let m11 =
        m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * co2) + l[0].inertia + l[1].inertia;
    let m12 = m2 * (c2 * c2 + l1 * c2 * co2) + l[1].inertia;
    let m22 = m2 * c2 * c2 + l[1].inertia;
    let h = m2 * l1 * c2 * s2;
    let bias = |w1: f64| [-h * (2.0 * w1 * v[1] + v[1] * v[1]), h * w1 * w1];
    let fixed = bias(v[0]);
    let moving = bias(b.rate + v[0]);
    let psi1 = b.angle + q[0];
    let psi12 = psi1 + q[1];
    let (s01, c01) = psi1.sin_cos();
    let (s012, c012) = psi12.sin_cos();
    let (ax, ay) = (b.accel_w[0], b.accel_w[1]);
    let g1 = (m1 * c1 + m2 * l1) * (-s01 * ax + c01 * ay) + m2 * c2 * (-s012 * ax + c012 * ay);
    let g2 = m2 * c2 * (-s012 * ax + c012 * ay);
    // τ_base = −(M[:,0] α + bias(ω + θ̇₁) − bias(θ̇₁) + G_a)
    let tau_base = [
        -(m11 * b.alpha + moving[0] - fixed[0] + g1),
        -(m12 * b.alpha + moving[1] - fixed[1] + g2),
    ];
    // τ_load = Jᵀ F + M_z with the paper's J of eq. (3) (world frame)
    let j = [
        [-l2 * s012 - l1 * s01, -l2 * s012],
        [l2 * c012 + l1 * c01, l2 * c012],
    ];
    let tau_load = [
        j[0][0] * f[0] + j[1][0] * f[1] + mz,
        j[0][1] * f[0] + j[1][1] * f[1] + mz,
    ];
    TwoLinkTerms {
        mass_matrix: [[m11, m12], [m12, m22]],
        tau_coriolis: [-fixed[0], -fixed[1]],
        tau_base,
        tau_load,
    }
}
