//! Equations of motion of the arm on its moving base, and the forward-dynamics pipeline: every
//! stage takes `(&Model, &mut Data)`, reads its inputs from [`Data`] and writes its results there.
//!
//! With the base motion prescribed, the Lagrange equations of the joint coordinates θ are
//!
//! ```text
//! M(θ) θ̈ = τ_spring + τ_friction + τ_drive + τ_load + τ_coriolis + τ_base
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
//! bookkeeping: d/dt(½θ̇ᵀMθ̇ + V_spring) = θ̇ᵀ(τ_load + τ_base + τ_friction + τ_drive), since
//! θ̇ᵀ(½Ṁθ̇ + τ_coriolis) = 0.
//!
//! ## The stages (the order of [`forward`], like MuJoCo's `mj_forward`)
//!
//! | stage | function | reads | writes |
//! |---|---|---|---|
//! | 1 inputs at t | [`forward`] (`BaseMotion::state`, [`ender_load`]) | `t`, `piece_time`, model.base, model.loads | `base`, `force_w`, `moment` |
//! | 2 kinematics | [`kinematics`] | `q`, `base.angle` | `cos_w, sin_w, cos_b, sin_b, joint_w, ender_w, ender_b` |
//! | 3 mass matrix | [`mass_matrix`] | stage 2, `bodies` | `mass_matrix` |
//! | 4 bias | [`bias`] (two RNEA passes) | stage 2, `v`, `base` | `tau_coriolis, tau_base` |
//! | 5 joint and load forces | [`joint_torques`], [`load_torque`] | `t`, `piece_time`, `q`, `v`, stage 2, `force_w`, `moment` | `tau_spring, tau_friction, tau_drive, tau_load` |
//! | 6 acceleration | [`acceleration`] | stages 3–5 | `tau_total, mass_chol, a` |
//!
//! On request: [`rnea`] (inverse dynamics of `a` → `tau_inverse`), [`ender_motion`]
//! (`ender_vel_b, ender_acc_b`), [`kinematics_base`] (the base-frame part of stage 2 alone).
//! For N = 2, [`forward`] computes stages 3–6 in closed form (the crate's test-only
//! `closed_form.rs` has the equations and checks them against the recursions) and writes the
//! same fields except `mass_chol`.
//!
//! Also here, on the same workspace: the ender Jacobian and those of points on the last link
//! ([`ender_jacobian_world`], [`point_jacobian_world`]), merging a captured target into the last
//! link ([`attach`]) and the impulse of a plastic capture ([`plastic_capture`]).

pub mod free_base;

use crate::data::Data;
use crate::error::SimError;
use crate::model::Model;
use crate::{linalg, spring};

pub use crate::capture::{CaptureImpulse, attach, plastic_capture};
pub use crate::inertia::mass_matrix;
pub use crate::kinematics::{
    ender_jacobian_world, ender_motion, kinematics, kinematics_base, point_jacobian_world,
    point_on_last_link_w,
};

/// One planar recursive Newton–Euler pass over the links `d.bodies` with the kinematics of `d`
/// (stage 2), written to the scratch `d.rnea_tau`: the joint torques that produce joint
/// accelerations `d.a` (or zero, when `with_acceleration` is false) at rates `d.v` while the base
/// rotates at `omega` with `alpha` and its origin accelerates at `accel_w` (world).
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
///
/// The force the base applies to link 1 at O, f_1, goes to the scratch `d.rnea_force_o` (the
/// free base's translation rows).
pub(crate) fn newton_euler(
    d: &mut Data,
    with_acceleration: bool,
    omega: f64,
    alpha: f64,
    accel_w: [f64; 2],
) {
    let n = d.n;
    // forward: accelerations of joints and mass centres
    let mut w = omega;
    let mut wd = alpha;
    let mut ao = accel_w;
    for i in 0..n {
        w += d.v[i];
        // (adding 0.0 rather than skipping keeps the sign of a zero Ω̇ as it always was)
        wd += if with_acceleration { d.a[i] } else { 0.0 };
        let (c, s) = (d.cos_w[i], d.sin_w[i]);
        // Ω̇ e⊥ − Ω² e
        let k = [-wd * s - w * w * c, wd * c - w * w * s];
        let lk = &d.bodies[i];
        d.rnea_acc_com[i] = [ao[0] + lk.com * k[0], ao[1] + lk.com * k[1]];
        d.rnea_omega_dot[i] = wd;
        ao = [ao[0] + lk.length * k[0], ao[1] + lk.length * k[1]];
    }
    // backward: forces and moments
    let mut f = [0.0f64; 2];
    let mut nz = 0.0;
    for i in (0..n).rev() {
        let lk = &d.bodies[i];
        let (c, s) = (d.cos_w[i], d.sin_w[i]);
        let ac = d.rnea_acc_com[i];
        let fm = [lk.mass * ac[0], lk.mass * ac[1]];
        // n_i = I Ω̇ + c e × m a_C + l e × f_{i+1} + n_{i+1}
        nz += lk.inertia * d.rnea_omega_dot[i]
            + lk.com * (c * fm[1] - s * fm[0])
            + lk.length * (c * f[1] - s * f[0]);
        f = [fm[0] + f[0], fm[1] + f[1]];
        d.rnea_tau[i] = nz;
    }
    d.rnea_force_o = f;
}

/// Inverse dynamics by the recursive Newton–Euler algorithm (planar): write to `d.tau_inverse`
/// the joint torques that produce the joint accelerations `d.a` at rates `d.v` in the base state
/// `d.base`, from the kinematics (stage 2) in `d`. Like Pinocchio's `rnea(model, data, q, v, a)`
/// → `data.tau`; the passes are documented at the private `newton_euler`.
///
/// ```text
/// τ_inverse = M θ̈ − τ_coriolis − τ_base
/// ```
///
/// so after [`forward`], `tau_inverse` = τ_spring + τ_friction + τ_drive + τ_load (a test
/// checks it).
pub fn rnea(_model: &Model, d: &mut Data) {
    let b = d.base;
    newton_euler(d, true, b.rate, b.alpha, b.accel_w);
    d.tau_inverse.copy_from_slice(&d.rnea_tau);
}

/// Stage 4: write `d.tau_coriolis` and `d.tau_base` for the rates `d.v` and the base state
/// `d.base`, from the kinematics (stage 2) in `d`:
///
/// ```text
/// τ_coriolis = −ID(θ, θ̇, θ̈=0; ω=0, α=0, a=0)
/// τ_base     = −ID(θ, θ̇, θ̈=0; ω, α, a) − τ_coriolis
/// ```
pub fn bias(_model: &Model, d: &mut Data) {
    let n = d.n;
    // h(θ, θ̇) on a fixed base
    newton_euler(d, false, 0.0, 0.0, [0.0; 2]);
    for i in 0..n {
        d.tau_coriolis[i] = -d.rnea_tau[i];
    }
    // total bias with the base motion; τ_base = −b_total − τ_coriolis
    let b = d.base;
    if b.rate == 0.0 && b.alpha == 0.0 && b.accel_w == [0.0, 0.0] {
        d.tau_base.fill(0.0);
        return;
    }
    newton_euler(d, false, b.rate, b.alpha, b.accel_w);
    for i in 0..n {
        d.tau_base[i] = -d.rnea_tau[i] - d.tau_coriolis[i];
    }
}

/// Stage 5a: write the joint forces `d.tau_spring` = −K(θ − θ_m) (eq. 15; θ_m = θ_rest at a
/// joint without a motor), `d.tau_friction` = −f(θ̇) (eq. 14 or another law; LuGre from the
/// bristles `d.bristle`, writing `d.bristle_dot`) and `d.tau_drive` (the joint drives,
/// [`crate::drive`], at `d.t`; on/off by `d.piece_time`) for `d.q`, `d.v`; at a joint with a
/// motor ([`crate::model::Motor`]) also the motor's drive, friction and θ̈_m
/// (`d.motor_drive`, `d.tau_motor_friction`, `d.motor_bristle_dot`, `d.motor_a`).
#[inline(always)]
pub fn joint_torques(model: &Model, d: &mut Data) {
    if d.plain_joints {
        // the same torques as below for a joint without drive, motor or state (τ_drive
        // stays 0, as `Data::new` made it)
        for (i, j) in model.joints.iter().enumerate() {
            d.tau_spring[i] = spring::spring_torque(j.stiffness, d.motor_q[i], d.q[i]);
            d.tau_friction[i] = -j.friction.torque(d.v[i]);
        }
        return;
    }
    let (t, inside) = (d.t, d.piece_time.unwrap_or(d.t));
    for (i, j) in model.joints.iter().enumerate() {
        let (q, v, qm) = (d.q[i], d.v[i], d.motor_q[i]);
        d.tau_spring[i] = spring::spring_torque(j.stiffness, qm, q);
        d.tau_friction[i] = if j.friction.has_state() {
            let (f, zdot) = j.friction.lugre(v, d.bristle[i]);
            d.bristle_dot[i] = zdot;
            -f
        } else {
            -j.friction.torque(v)
        };
        let Some(motor) = &j.motor else {
            d.tau_drive[i] = j
                .drive
                .as_ref()
                .map_or(0.0, |dr| dr.torque(t, inside, q, v));
            continue;
        };
        // a two-mass joint: the drive turns the motor, the spring couples it to the link
        let vm = d.motor_v[i];
        let drive = j
            .drive
            .as_ref()
            .map_or(0.0, |dr| dr.torque(t, inside, qm, vm));
        let (fm, zmdot) = motor.friction.lugre(vm, d.motor_bristle[i]);
        d.motor_bristle_dot[i] = zmdot;
        d.tau_drive[i] = 0.0;
        d.motor_drive[i] = drive;
        d.tau_motor_friction[i] = -fm;
        d.motor_a[i] = (drive - d.tau_spring[i] - fm) / motor.inertia;
    }
}

/// Stage 5b: write `d.tau_load = J_Eᵀ F + M_z·1` for the ender load in `d.force_w`, `d.moment`,
/// from the kinematics (stage 2) in `d`.
///
/// J_E[:, j] = ẑ × (p_E − o_j), so (J_Eᵀ F)_j = (p_E − o_j) × F (the moment of F about joint j).
#[inline]
pub fn load_torque(_model: &Model, d: &mut Data) {
    let f = d.force_w;
    for j in 0..d.n {
        let r = [
            d.ender_w[0] - d.joint_w[j][0],
            d.ender_w[1] - d.joint_w[j][1],
        ];
        d.tau_load[j] = r[0] * f[1] - r[1] * f[0] + d.moment;
    }
}

/// Stage 6: `d.tau_total` = the sum of the sources (stages 4–5), then θ̈ = M⁻¹ τ_total into
/// `d.a` by the Cholesky factor `d.mass_chol` of M (stage 3).
///
/// Fails with [`SimError::NonFinite`] (at `d.t`) if M is not positive definite (impossible for a
/// validated model at a finite state) or θ̈ is not finite.
pub fn acceleration(_model: &Model, d: &mut Data) -> Result<(), SimError> {
    let n = d.n;
    // τ_total = τ_spring + τ_friction + τ_drive + τ_load + τ_coriolis + τ_base
    for i in 0..n {
        d.tau_total[i] = total(d, i);
        d.a[i] = d.tau_total[i];
    }
    // θ̈ = M⁻¹ τ_total = L⁻ᵀ L⁻¹ τ_total
    if !linalg::cholesky(&d.mass_matrix, n, &mut d.mass_chol) {
        return Err(non_finite(d.t, "mass matrix"));
    }
    linalg::cholesky_solve(&d.mass_chol, n, &mut d.a);
    finite_acceleration(d)
}

/// τ_total,i: the sum of every source at joint `i`.
#[inline(always)]
fn total(d: &Data, i: usize) -> f64 {
    d.tau_spring[i]
        + d.tau_friction[i]
        + d.tau_drive[i]
        + d.tau_load[i]
        + d.tau_coriolis[i]
        + d.tau_base[i]
}

/// The forward dynamics at time `d.t`, state (θ = `d.q`, θ̇ = `d.v`): fills every stage of `d`
/// (the table in the module docs) and writes θ̈ to `d.a`.
///
/// Fails with [`SimError::NonFinite`] if M is not positive definite (impossible for a validated
/// model at a finite state) or θ̈ is not finite.
///
/// With a free base (`model.free_base`) the base coordinates are part of the state and this is
/// [`crate::dynamics::free_base::forward`].
pub fn forward(model: &Model, d: &mut Data) -> Result<(), SimError> {
    if model.free_base.is_some() {
        return crate::dynamics::free_base::forward(model, d);
    }
    // 1. base motion and ender load at t
    d.base = model.base.state(d.t);
    ender_load(model, d);
    forward_with_base(model, d)
}

/// Stage 1b: write the ender load acting at `d.t` to `d.force_w`, `d.moment`, each load on or
/// off by `d.piece_time` (by `d.t` when it is `None`).
#[inline]
pub fn ender_load(model: &Model, d: &mut Data) {
    let inside = d.piece_time.unwrap_or(d.t);
    (d.force_w, d.moment) = crate::loads::sum(&model.loads, d.t, inside);
}

/// [`forward`] with the base state already in `d.base` and the ender load in `d.force_w`,
/// `d.moment` (stages 2–6). For N = 2 it computes
/// stages 3–6 in closed form (the same equations, fewer operations); otherwise, and always in
/// [`forward_general`], by the recursive algorithms.
#[inline]
pub fn forward_with_base(model: &Model, d: &mut Data) -> Result<(), SimError> {
    if d.n == 2 {
        forward_two_link(model, d)
    } else {
        forward_general(model, d)
    }
}

/// Stages 2–6 by the general N-link algorithms (CRBA, two RNEA passes, Cholesky), with the base
/// state already in `d.base`.
pub fn forward_general(model: &Model, d: &mut Data) -> Result<(), SimError> {
    kinematics(model, d);
    mass_matrix(model, d);
    bias(model, d);
    joint_torques(model, d);
    load_torque(model, d);
    acceleration(model, d)
}

/// Stages 2–6 for N = 2, stages 3, 4 and 6 in closed form (see the test-only `closed_form.rs`
/// for the equations). Writes the same fields of `d` as [`forward_general`], except `mass_chol`.
#[inline]
fn forward_two_link(model: &Model, d: &mut Data) -> Result<(), SimError> {
    // 2. kinematics (general: it also fills the positions used by loads and captures)
    kinematics(model, d);
    let (l1, l2) = (d.bodies[0], d.bodies[1]);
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
    let v = [d.v[0], d.v[1]];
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
    joint_torques(model, d);
    load_torque(model, d);
    // 6. θ̈ = M⁻¹ τ_total (2×2, by Cramer's rule; M is SPD for positive masses)
    for i in 0..2 {
        d.tau_total[i] = total(d, i);
    }
    let det = m11 * m22 - m12 * m12;
    if det.is_nan() || det <= 0.0 || m11 <= 0.0 {
        return Err(non_finite(d.t, "mass matrix"));
    }
    d.a[0] = (m22 * d.tau_total[0] - m12 * d.tau_total[1]) / det;
    d.a[1] = (m11 * d.tau_total[1] - m12 * d.tau_total[0]) / det;
    finite_acceleration(d)
}

/// `Ok` when every θ̈ is finite.
#[inline]
fn finite_acceleration(d: &Data) -> Result<(), SimError> {
    if d.a.iter().all(|a| a.is_finite()) {
        Ok(())
    } else {
        Err(non_finite(d.t, "joint accelerations"))
    }
}

#[cold]
fn non_finite(time: f64, field: &'static str) -> SimError {
    SimError::NonFinite { time, field }
}
