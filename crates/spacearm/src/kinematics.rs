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
use crate::model::{Joint, Link, Model};

/// Stage 2: fill the angles and positions of `d` (`cos_w` … `ender_b`) for the joint angles `d.q`
/// and the base angle `d.base.angle`.
pub fn kinematics(model: &Model, d: &mut Data) {
    let n = d.n;
    let (s0, c0) = if d.base.angle == 0.0 {
        (0.0, 1.0)
    } else {
        d.base.angle.sin_cos()
    };
    // (slices of length N, so that the indexing below needs no bounds checks)
    let (links, q) = (&model.links[..n], &d.q[..n]);
    let (cos_b, sin_b) = (&mut d.cos_b[..n], &mut d.sin_b[..n]);
    let (cos_w, sin_w) = (&mut d.cos_w[..n], &mut d.sin_w[..n]);
    let joint_w = &mut d.joint_w[..n];
    let mut sigma = 0.0;
    let mut o = [0.0f64; 2];
    let mut ob = [0.0f64; 2];
    for i in 0..n {
        // σ_i = Σ θ_j ; base frame e(σ_i), world e(φ_i) = R(θ₀) e(σ_i)
        sigma += q[i];
        let (sb, cb) = sigma.sin_cos();
        cos_b[i] = cb;
        sin_b[i] = sb;
        cos_w[i] = c0 * cb - s0 * sb;
        sin_w[i] = s0 * cb + c0 * sb;
        joint_w[i] = o;
        // o_{i+1} = o_i + l_i e(φ_i)
        let l = links[i].length;
        o[0] += l * cos_w[i];
        o[1] += l * sin_w[i];
        ob[0] += l * cb;
        ob[1] += l * sb;
    }
    d.ender_w = o;
    d.ender_b = ob;
}

/// The base-frame part of [`kinematics`] alone: `cos_b`, `sin_b` and `ender_b` for the joint
/// angles `d.q` (the same values, without the world frame; for outputs that need only the
/// ender's displacement).
pub fn kinematics_base(model: &Model, d: &mut Data) {
    let mut sigma = 0.0;
    let mut ob = [0.0f64; 2];
    for i in 0..d.n {
        // σ_i = Σ θ_j ; p_E = Σ l_i e(σ_i)
        sigma += d.q[i];
        let (sb, cb) = sigma.sin_cos();
        d.cos_b[i] = cb;
        d.sin_b[i] = sb;
        let l = model.links[i].length;
        ob[0] += l * cb;
        ob[1] += l * sb;
    }
    d.ender_b = ob;
}

impl Model {
    /// The ender position in the base frame at the rest angles, p_E(θ_rest) (m): the origin of
    /// the output's `ender_dx`, `ender_dy`.
    pub fn rest_ender_position(&self) -> [f64; 2] {
        rest_ender_base(&self.links, &self.joints)
    }
}

/// The ender position in the base frame at the rest angles θ_rest, p_E,rest = Σ lᵢ e(σ_rest,i)
/// (m): the origin of the output's ender displacement. With every rest angle zero it is
/// (Σ lᵢ, 0) exactly, the straight pose.
pub fn rest_ender_base(links: &[Link], joints: &[Joint]) -> [f64; 2] {
    if joints.iter().all(|j| j.rest_angle == 0.0) {
        return [links.iter().map(|l| l.length).sum(), 0.0];
    }
    let mut sigma = 0.0;
    let mut p = [0.0f64; 2];
    for (l, j) in links.iter().zip(joints) {
        // σ_i = Σ_{j≤i} θ_rest,j
        sigma += j.rest_angle;
        let (s, c) = sigma.sin_cos();
        p[0] += l.length * c;
        p[1] += l.length * s;
    }
    p
}

/// The world-frame ender Jacobian J_E (2×N, row-major in `jac`), from [`kinematics`]'s results.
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

/// Write the base-frame ender velocity ṗ_E = J θ̇ and acceleration p̈_E = J θ̈ + J̇ θ̇ (relative to
/// the base frame, i.e. as seen by an observer fixed to the spacecraft) to `d.ender_vel_b` and
/// `d.ender_acc_b`, from `d.v`, `d.a` and [`kinematics`]'s results.
///
/// Using p_E = Σ l_i e(σ_i):  ṗ = Σ l_i σ̇_i e⊥(σ_i),  p̈ = Σ l_i (σ̈_i e⊥(σ_i) − σ̇_i² e(σ_i)),
/// with e⊥ = (−sin, cos), σ̇_i = Σ_{j≤i} θ̇_j — the same as J θ̈ + J̇ θ̇ expanded.
pub fn ender_motion(model: &Model, d: &mut Data) {
    let mut vel = [0.0; 2];
    let mut acc = [0.0; 2];
    let (mut sd, mut sdd) = (0.0, 0.0);
    for i in 0..d.n {
        sd += d.v[i];
        sdd += d.a[i];
        let (c, s, l) = (d.cos_b[i], d.sin_b[i], model.links[i].length);
        vel[0] += -l * sd * s;
        vel[1] += l * sd * c;
        acc[0] += l * (-sdd * s - sd * sd * c);
        acc[1] += l * (sdd * c - sd * sd * s);
    }
    d.ender_vel_b = vel;
    d.ender_acc_b = acc;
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
