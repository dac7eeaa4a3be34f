//! Equations of motion of the arm on its moving base, and the forward-dynamics pipeline.
//!
//! With the base motion prescribed, the Lagrange equations of the joint coordinates θ are
//!
//! ```text
//! M(θ) θ̈ = τ_spring + τ_friction + τ_load + τ_coriolis + τ_base
//! ```
//!
//! derived in `docs/model.md`. Both bias terms come from one recursive Newton–Euler pass
//! ([`rnea`]) in the inertial frame, with absolute link rates Ω_i = ω_z + Σ_{j≤i} θ̇_j and the
//! base origin accelerating at a_W:
//!
//! ```text
//! τ_coriolis = −ID(θ, θ̇, θ̈=0; ω=0, α=0, a=0)
//! τ_base     = −ID(θ, θ̇, θ̈=0; ω, α, a) − τ_coriolis
//! ```
//!
//! where ID is the inverse dynamics. Keeping them apart gives the power balance used for energy
//! bookkeeping: d/dt(½θ̇ᵀMθ̇ + V_spring) = θ̇ᵀ(τ_load + τ_base + τ_friction), since
//! θ̇ᵀ(½Ṁθ̇ + τ_coriolis) = 0.

use crate::data::Data;
use crate::model::{Link, Model};
use crate::{inertia, kinematics, linalg, spring};

/// Inverse dynamics by the recursive Newton–Euler algorithm (planar), written to `tau`:
/// the joint torques that produce joint accelerations `qdd` at rates `v` while the base rotates
/// at `omega` with `alpha` and its origin accelerates at `accel_w` (world).
///
/// Forward pass (inertial accelerations, world components):
/// ```text
/// Ω_i = ω + Σ_{j≤i} θ̇_j,   Ω̇_i = α + Σ_{j≤i} θ̈_j,   a_O1 = a_W
/// a_Ci = a_Oi + c_i (Ω̇_i e⊥(φ_i) − Ω_i² e(φ_i)),   a_O(i+1) = a_Oi + l_i (Ω̇_i e⊥ − Ω_i² e)
/// ```
/// Backward pass (force f_i and moment n_i on link i from link i−1, about o_i):
/// ```text
/// f_i = m_i a_Ci + f_{i+1}
/// n_i = I_i Ω̇_i + (c_i e(φ_i)) × m_i a_Ci + (l_i e(φ_i)) × f_{i+1} + n_{i+1},   τ_i = n_i
/// ```
#[allow(clippy::too_many_arguments)]
pub fn rnea(
    links: &[Link],
    cos_w: &[f64],
    sin_w: &[f64],
    v: &[f64],
    qdd: &[f64],
    omega: f64,
    alpha: f64,
    accel_w: [f64; 2],
    acc_com: &mut [[f64; 2]],
    omega_dot: &mut [f64],
    tau: &mut [f64],
) {
    let n = links.len();
    // forward: accelerations of joints and mass centres
    let mut w = omega;
    let mut wd = alpha;
    let mut ao = accel_w;
    for i in 0..n {
        w += v[i];
        wd += qdd[i];
        let (c, s) = (cos_w[i], sin_w[i]);
        // Ω̇ e⊥ − Ω² e
        let k = [-wd * s - w * w * c, wd * c - w * w * s];
        let lk = &links[i];
        acc_com[i] = [ao[0] + lk.com * k[0], ao[1] + lk.com * k[1]];
        omega_dot[i] = wd;
        ao = [ao[0] + lk.length * k[0], ao[1] + lk.length * k[1]];
    }
    // backward: forces and moments
    let mut f = [0.0f64; 2];
    let mut nz = 0.0;
    for i in (0..n).rev() {
        let lk = &links[i];
        let (c, s) = (cos_w[i], sin_w[i]);
        let fm = [lk.mass * acc_com[i][0], lk.mass * acc_com[i][1]];
        // n_i = I Ω̇ + c e × m a_C + l e × f_{i+1} + n_{i+1}
        nz += lk.inertia * omega_dot[i]
            + lk.com * (c * fm[1] - s * fm[0])
            + lk.length * (c * f[1] - s * f[0]);
        f = [fm[0] + f[0], fm[1] + f[1]];
        tau[i] = nz;
    }
}

/// Write `d.tau_coriolis` and `d.tau_base` for rates `v` and the base state in `d.base`.
pub fn bias(links: &[Link], v: &[f64], d: &mut Data) {
    let n = d.n;
    // h(θ, θ̇) on a fixed base
    rnea(
        links,
        &d.cos_w,
        &d.sin_w,
        v,
        &d.zeros,
        0.0,
        0.0,
        [0.0; 2],
        &mut d.rnea_acc_com,
        &mut d.rnea_omega_dot,
        &mut d.rnea_tau,
    );
    for i in 0..n {
        d.tau_coriolis[i] = -d.rnea_tau[i];
    }
    // total bias with the base motion; τ_base = −b_total − τ_coriolis
    let b = d.base;
    if b.rate == 0.0 && b.alpha == 0.0 && b.accel_w == [0.0, 0.0] {
        d.tau_base.fill(0.0);
        return;
    }
    rnea(
        links,
        &d.cos_w,
        &d.sin_w,
        v,
        &d.zeros,
        b.rate,
        b.alpha,
        b.accel_w,
        &mut d.rnea_acc_com,
        &mut d.rnea_omega_dot,
        &mut d.rnea_tau,
    );
    for i in 0..n {
        d.tau_base[i] = -d.rnea_tau[i] - d.tau_coriolis[i];
    }
}

/// Write `d.tau_load = J_Eᵀ F + M_z·1` for the ender load in `d.force_w`, `d.moment`.
///
/// J_E[:, j] = ẑ × (p_E − o_j), so (J_Eᵀ F)_j = (p_E − o_j) × F (the moment of F about joint j).
pub fn load_torque(d: &mut Data) {
    let f = d.force_w;
    for j in 0..d.n {
        let r = [
            d.ender_w[0] - d.joint_w[j][0],
            d.ender_w[1] - d.joint_w[j][1],
        ];
        d.tau_load[j] = r[0] * f[1] - r[1] * f[0] + d.moment;
    }
}

/// The forward dynamics at time `t`, state (θ = `q`, θ̇ = `v`): fills every stage of `d` and
/// writes θ̈ to `d.acc`. Like MuJoCo's `mj_forward`, the order of the computation lives here:
///
/// 1. base state at t (`base`)
/// 2. kinematics (depends on θ and θ₀)
/// 3. mass matrix M(θ)
/// 4. bias forces: Coriolis/centripetal and base motion
/// 5. generalized forces by source: spring, friction, ender load
/// 6. θ̈ = M⁻¹ τ_total
///
/// Returns `false` if M is not positive definite (impossible for a validated model, kept as a
/// guard against non-finite states).
pub fn forward(model: &Model, d: &mut Data, t: f64, q: &[f64], v: &[f64]) -> bool {
    // 1. base motion at t
    d.base = model.base.state(t);
    forward_with_base(model, d, q, v)
}

/// [`forward`] with the base state already in `d.base` (stages 2–6). For N = 2 it uses the
/// closed form of [`crate::closed_form`] (the same equations, fewer operations); otherwise, and
/// always in [`forward_general`], the recursive algorithms.
pub fn forward_with_base(model: &Model, d: &mut Data, q: &[f64], v: &[f64]) -> bool {
    if d.n == 2 {
        forward_two_link(model, d, q, v)
    } else {
        forward_general(model, d, q, v)
    }
}

/// Stages 2–6 for N = 2 in closed form (see [`crate::closed_form`] for the equations).
/// Writes the same fields of `d` as [`forward_general`], except `mass_chol`.
fn forward_two_link(model: &Model, d: &mut Data, q: &[f64], v: &[f64]) -> bool {
    // 2. kinematics (general: it also fills the positions used by loads and captures)
    let links = std::mem::take(&mut d.bodies);
    kinematics::update(&links, q, d.base.angle, d);
    let (l1, l2) = (links[0], links[1]);
    d.bodies = links;
    let (m2, c2, len1) = (l2.mass, l2.com, l1.length);
    // cos θ₂, sin θ₂ from σ₁ = θ₁ and σ₂ = θ₁ + θ₂
    let co2 = d.cos_b[1] * d.cos_b[0] + d.sin_b[1] * d.sin_b[0];
    let s2 = d.sin_b[1] * d.cos_b[0] - d.cos_b[1] * d.sin_b[0];
    // 3. M(θ)
    let m22 = m2 * c2 * c2 + l2.inertia;
    let m12 = m22 + m2 * len1 * c2 * co2;
    let m11 = l1.mass * l1.com * l1.com
        + l1.inertia
        + m22
        + m2 * len1 * len1
        + 2.0 * m2 * len1 * c2 * co2;
    d.mass_matrix[0] = m11;
    d.mass_matrix[1] = m12;
    d.mass_matrix[2] = m12;
    d.mass_matrix[3] = m22;
    // 4. τ_coriolis = −[−h(2θ̇₁θ̇₂ + θ̇₂²), h θ̇₁²]; τ_base from w₁ = ω + θ̇₁, α and a
    let h = m2 * len1 * c2 * s2;
    d.tau_coriolis[0] = h * (2.0 * v[0] * v[1] + v[1] * v[1]);
    d.tau_coriolis[1] = -h * v[0] * v[0];
    let b = d.base;
    if b.rate == 0.0 && b.alpha == 0.0 && b.accel_w == [0.0, 0.0] {
        d.tau_base[0] = 0.0;
        d.tau_base[1] = 0.0;
    } else {
        let w = b.rate;
        // bias(ω + θ̇₁) − bias(θ̇₁) = [−2hωθ̇₂, h(ω² + 2ωθ̇₁)]
        let (ax, ay) = (b.accel_w[0], b.accel_w[1]);
        let g1 = (l1.mass * l1.com + m2 * len1) * (-d.sin_w[0] * ax + d.cos_w[0] * ay)
            + m2 * c2 * (-d.sin_w[1] * ax + d.cos_w[1] * ay);
        let g2 = m2 * c2 * (-d.sin_w[1] * ax + d.cos_w[1] * ay);
        d.tau_base[0] = -(m11 * b.alpha - 2.0 * h * w * v[1] + g1);
        d.tau_base[1] = -(m12 * b.alpha + h * (w * w + 2.0 * w * v[0]) + g2);
    }
    // 5. joints and load
    for i in 0..2 {
        let j = &model.joints[i];
        d.tau_spring[i] = spring::spring_torque(j.stiffness, j.rest_angle, q[i]);
        d.tau_friction[i] = -j.friction.torque(v[i]);
    }
    load_torque(d);
    // 6. θ̈ = M⁻¹ τ_total (2×2, by Cramer's rule; M is SPD for positive masses)
    for i in 0..2 {
        d.tau_total[i] =
            d.tau_spring[i] + d.tau_friction[i] + d.tau_load[i] + d.tau_coriolis[i] + d.tau_base[i];
    }
    let det = m11 * m22 - m12 * m12;
    if det.is_nan() || det <= 0.0 || m11 <= 0.0 {
        return false;
    }
    d.acc[0] = (m22 * d.tau_total[0] - m12 * d.tau_total[1]) / det;
    d.acc[1] = (m11 * d.tau_total[1] - m12 * d.tau_total[0]) / det;
    true
}

/// Stages 2–6 by the general N-link algorithms (CRBA, two RNEA passes, Cholesky), with the base
/// state already in `d.base`.
pub fn forward_general(model: &Model, d: &mut Data, q: &[f64], v: &[f64]) -> bool {
    let n = d.n;
    // 2. kinematics
    let links = std::mem::take(&mut d.bodies);
    kinematics::update(&links, q, d.base.angle, d);
    // 3. M(θ)
    inertia::mass_matrix(&links, d);
    // 4. τ_coriolis, τ_base
    bias(&links, v, d);
    d.bodies = links;
    // 5. τ_spring = −K(θ − θ_rest), τ_friction = −f(θ̇), τ_load = J_Eᵀ F + M_z 1
    for i in 0..n {
        let j = &model.joints[i];
        d.tau_spring[i] = spring::spring_torque(j.stiffness, j.rest_angle, q[i]);
        d.tau_friction[i] = -j.friction.torque(v[i]);
    }
    load_torque(d);
    // 6. θ̈ = M⁻¹ (τ_spring + τ_friction + τ_load + τ_coriolis + τ_base)
    for i in 0..n {
        d.tau_total[i] =
            d.tau_spring[i] + d.tau_friction[i] + d.tau_load[i] + d.tau_coriolis[i] + d.tau_base[i];
        d.acc[i] = d.tau_total[i];
    }
    if !linalg::cholesky(&d.mass_matrix, n, &mut d.mass_chol) {
        return false;
    }
    linalg::cholesky_solve(&d.mass_chol, n, &mut d.acc);
    true
}
