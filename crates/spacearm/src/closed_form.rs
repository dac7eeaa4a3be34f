//! Closed-form equations of motion of the 2R arm (eq. 13 of the paper, rederived).
//!
//! An independent second implementation of [`crate::dynamics`] for N = 2, compiled for the
//! tests only: the test below checks the general recursions and the closed-form N = 2 path of
//! [`crate::forward`] against it.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Data, Joint, Model};

    /// A small deterministic generator (xorshift64*).
    struct Rng(u64);
    impl Rng {
        fn range(&mut self, a: f64, b: f64) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
            a + (b - a) * u
        }
    }

    fn random_links(r: &mut Rng, n: usize) -> Vec<Link> {
        (0..n)
            .map(|_| {
                let length = r.range(0.05, 0.5);
                Link {
                    length,
                    com: length * r.range(0.1, 0.9),
                    mass: r.range(0.5, 5.0),
                    inertia: r.range(0.001, 0.1),
                }
            })
            .collect()
    }

    fn model_with(links: Vec<Link>) -> Model {
        let n = links.len();
        Model::builder(1.0, 1000.0)
            .arm(&links, &vec![Joint::PAPER; n])
            .build()
            .unwrap()
    }

    #[test]
    fn general_algorithms_match_the_2r_closed_form() {
        let mut r = Rng(7);
        for _ in 0..200 {
            let links = random_links(&mut r, 2);
            let model = model_with(links.clone());
            let mut d = Data::new(&model);
            let q = [r.range(-3.0, 3.0), r.range(-3.0, 3.0)];
            let v = [r.range(-3.0, 3.0), r.range(-3.0, 3.0)];
            d.base = BaseState {
                angle: r.range(-1.0, 1.0),
                rate: r.range(-1.0, 1.0),
                alpha: r.range(-5.0, 5.0),
                accel_w: [r.range(-10.0, 10.0), r.range(-10.0, 10.0)],
                velocity_w: [0.0; 2],
            };
            d.force_w = [r.range(-100.0, 100.0), r.range(-100.0, 100.0)];
            d.moment = r.range(-10.0, 10.0);
            // the general recursions (forward_with_base itself uses the closed form for N = 2)
            d.q.copy_from_slice(&q);
            d.v.copy_from_slice(&v);
            crate::dynamics::forward_general(&model, &mut d).unwrap();
            let cf = two_link(&[links[0], links[1]], q, v, &d.base, d.force_w, d.moment);
            // both are exact expressions of O(1)–O(100) magnitude: 1e-12 relative is round-off level
            let tol = |x: f64| 1e-12 * x.abs().max(1.0);
            for i in 0..2 {
                for j in 0..2 {
                    assert!(
                        (d.mass_matrix[i * 2 + j] - cf.mass_matrix[i][j]).abs()
                            < tol(cf.mass_matrix[i][j])
                    );
                }
                assert!((d.tau_coriolis[i] - cf.tau_coriolis[i]).abs() < tol(cf.tau_coriolis[i]));
                assert!(
                    (d.tau_base[i] - cf.tau_base[i]).abs() < tol(cf.tau_base[i]),
                    "{} {}",
                    d.tau_base[i],
                    cf.tau_base[i]
                );
                assert!((d.tau_load[i] - cf.tau_load[i]).abs() < tol(cf.tau_load[i]));
            }
            // and the fast N = 2 path of forward_with_base gives the same accelerations
            let general = d.a.clone();
            crate::dynamics::forward_with_base(&model, &mut d).unwrap();
            for i in 0..2 {
                assert!(
                    (d.a[i] - general[i]).abs() < 1e-12 * general[i].abs().max(1.0),
                    "{:?} vs {general:?}",
                    d.a
                );
                assert!((d.tau_base[i] - cf.tau_base[i]).abs() < tol(cf.tau_base[i]));
            }
        }
    }
}
