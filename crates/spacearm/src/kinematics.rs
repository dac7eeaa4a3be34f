//! Kinematics of §2.1: link angles, joint and ender positions, the ender Jacobian and its rate.
//!
//! With relative joint angles θ_i, the absolute angle of link i in the world is
//! φ_i = θ₀ + σ_i with σ_i = Σ_{j≤i} θ_j its angle in the base frame. With e(φ) = (cos φ, sin φ):
//!
//! ```text
//! o_1 = 0,  o_{i+1} = o_i + l_i·e(φ_i),  p_E = o_{N+1}           (relative to O)
//! J_E[:, j] = ẑ × (p_E − o_j) = (−(p_E − o_j)_y, (p_E − o_j)_x)   (column of joint j)
//! ```
//!
//! For N = 2 this is eqs. (2)–(3) of the paper. The same formulas with σ instead of φ give the
//! base-frame quantities, in which the ender displacement of Fig. 2 is measured.

use crate::data::Data;
use crate::model::Link;

/// Fill the angles and positions of `d` for joint angles `q` and base angle `base_angle`.
pub fn update(links: &[Link], q: &[f64], base_angle: f64, d: &mut Data) {
    let (s0, c0) = if base_angle == 0.0 {
        (0.0, 1.0)
    } else {
        base_angle.sin_cos()
    };
    let mut sigma = 0.0;
    let mut o = [0.0f64; 2];
    let mut ob = [0.0f64; 2];
    for i in 0..links.len() {
        // σ_i = Σ θ_j ; base frame e(σ_i), world e(φ_i) = R(θ₀) e(σ_i)
        sigma += q[i];
        let (sb, cb) = sigma.sin_cos();
        d.cos_b[i] = cb;
        d.sin_b[i] = sb;
        d.cos_w[i] = c0 * cb - s0 * sb;
        d.sin_w[i] = s0 * cb + c0 * sb;
        d.joint_w[i] = o;
        // o_{i+1} = o_i + l_i e(φ_i)
        let l = links[i].length;
        o[0] += l * d.cos_w[i];
        o[1] += l * d.sin_w[i];
        ob[0] += l * cb;
        ob[1] += l * sb;
    }
    d.ender_w = o;
    d.ender_b = ob;
}

/// The world-frame ender Jacobian J_E (2×N, row-major in `jac`), from `update`'s results.
pub fn ender_jacobian_world(d: &Data, jac: &mut [f64]) {
    let n = d.n;
    for j in 0..n {
        let r = [
            d.ender_w[0] - d.joint_w[j][0],
            d.ender_w[1] - d.joint_w[j][1],
        ];
        jac[j] = -r[1];
        jac[n + j] = r[0];
    }
}

/// Base-frame ender velocity ṗ_E = J θ̇ and acceleration p̈_E = J θ̈ + J̇ θ̇ (relative to the
/// base frame, i.e. as seen by an observer fixed to the spacecraft), from `update`'s results.
///
/// Using p_E = Σ l_i e(σ_i):  ṗ = Σ l_i σ̇_i e⊥(σ_i),  p̈ = Σ l_i (σ̈_i e⊥(σ_i) − σ̇_i² e(σ_i)),
/// with e⊥ = (−sin, cos), σ̇_i = Σ_{j≤i} θ̇_j — the same as J θ̈ + J̇ θ̇ expanded.
pub fn ender_velocity_acceleration_base(
    links: &[Link],
    d: &Data,
    v: &[f64],
    a: &[f64],
) -> ([f64; 2], [f64; 2]) {
    let mut vel = [0.0; 2];
    let mut acc = [0.0; 2];
    let (mut sd, mut sdd) = (0.0, 0.0);
    for i in 0..links.len() {
        sd += v[i];
        sdd += a[i];
        let (c, s, l) = (d.cos_b[i], d.sin_b[i], links[i].length);
        vel[0] += -l * sd * s;
        vel[1] += l * sd * c;
        acc[0] += l * (-sdd * s - sd * sd * c);
        acc[1] += l * (sdd * c - sd * sd * s);
    }
    (vel, acc)
}

/// World position of a point at distance `x` along the last link from its joint (m, relative to O).
pub fn point_on_last_link_w(d: &Data, x: f64) -> [f64; 2] {
    let k = d.n - 1;
    [
        d.joint_w[k][0] + x * d.cos_w[k],
        d.joint_w[k][1] + x * d.sin_w[k],
    ]
}

/// The world-frame Jacobian (2×N, row-major) of a point `p` (world, relative to O) attached to the
/// last link: column j = ẑ × (p − o_j).
pub fn point_jacobian_world(d: &Data, p: [f64; 2], jac: &mut [f64]) {
    let n = d.n;
    for j in 0..n {
        jac[j] = -(p[1] - d.joint_w[j][1]);
        jac[n + j] = p[0] - d.joint_w[j][0];
    }
}
