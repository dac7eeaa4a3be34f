//! The free-floating base: the spacecraft as a rigid body that the arm pushes (issue 11).
//!
//! With `[base] free = true` the base's position and angle become generalized coordinates,
//! alongside the joint angles:
//!
//! ```text
//! q = (x_O, y_O, θ₀, θ₁ … θ_N)        (D = N + 3 coordinates)
//! M(q) q̈ + h(q, q̇) = Q              Q = Q_spring + Q_friction + Q_load + Q_actuator
//! ```
//!
//! (x_O, y_O) is the mount point O (the axis of joint 1) in the world and θ₀ the base angle;
//! the base body has mass m_B and inertia I_B about its centre of mass C_B, which lies at
//! p_CB = O − R(θ₀)·mount. The arm block M[3.., 3..] is the prescribed-base mass matrix M(θ)
//! exactly, and the arm rows of M q̈ + h are the prescribed-base equations with
//! (a_W, α_z) = (ẍ_O, ÿ_O, θ̈₀): with the base accelerations solved for, `d.tau_coriolis` and
//! `d.tau_base` mean what they mean for a prescribed base and still sum with the joint sources
//! to M(θ) θ̈.
//!
//! ## The mass matrix (`mass_matrix`)
//!
//! With h̄ᵢ = Σ_{k≥i} m_k (p_Ck − oᵢ) the first moment of the composite body i…N about joint i
//! (world), H = m_B p_CB + h̄₁ (about O) and m = m_B + Σ m_k:
//!
//! ```text
//! M[x,x] = M[y,y] = m,   M[x,y] = 0,   M[x,θ₀] = −H_y,   M[y,θ₀] = H_x
//! M[θ₀,θ₀] = I_B + m_B |mount|² + M₁₁(θ)
//! M[x,θᵢ] = −h̄ᵢ,y,   M[y,θᵢ] = h̄ᵢ,x,   M[θ₀,θᵢ] = M₁ᵢ(θ)      (joint 1 and θ₀ turn about O)
//! M[θᵢ,θⱼ] = Mᵢⱼ(θ)                                        (the prescribed-base matrix)
//! ```
//!
//! ## The velocity terms h and the inverse dynamics
//!
//! The inverse dynamics of the whole system is the arm's recursive Newton–Euler pass with the
//! base accelerations as its base motion, plus the base body: with f_O the force and n₁ the
//! moment about O that the base applies to link 1,
//!
//! ```text
//! ID_x,y = f_O + m_B a_CB,      ID_θ₀ = n₁ + I_B α + p_CB × m_B a_CB,      ID_θᵢ = τᵢ
//! a_CB = a_O + α ẑ × p_CB − ω² p_CB
//! ```
//!
//! h = ID(q, q̇, q̈ = 0) (one pass with ω, α = 0, a_O = 0; the base body adds −m_B ω² p_CB to the
//! force rows and nothing to the moment, since p_CB × p_CB = 0).
//!
//! ## Generalized forces on the base coordinates
//!
//! | source | Q_x, Q_y | Q_θ₀ |
//! |---|---|---|
//! | ender load F, M_z (`[[load]]`) | F | (p_E − O) × F + M_z (= τ_load,1) |
//! | base load F_B, M_B at C_B (`[[base.load]]`, `force_x`/`force_y`/`torque` disturbances) | F_B | p_CB × F_B + M_B |
//! | attitude control (`[base.attitude]`) | 0 | −k_p (θ₀ − θ_target) − k_d ω |
//!
//! Springs and friction act on the joints only. The ender load's base rows and the actuator
//! rows are written to `d.free.load_base` and `d.free.actuator`.
//!
//! ## Checks
//!
//! Pinocchio (base as PX–PY–RZ joints at C_B, `tools/pinocchio/generate_free_base.py`): M, q̈,
//! a_O, the momentum and J* for random states, N = 2 and 3, to 1e-9 relative, and trajectories
//! with base loads, attitude control, ender loads and both kinds of capture to 1e-7 m
//! (`tests/free_base.rs`).

use crate::data::Data;
use crate::dynamics::{ender_load, joint_torques, kinematics, load_torque, newton_euler};
use crate::error::SimError;
use crate::inertia;
use crate::linalg;
use crate::model::Model;

pub use crate::base::{Attitude, BASE_DOF, FreeBase};

/// The forward dynamics of a free base at time `d.t` and state (base position `d.base_position_w`,
/// angle `d.base.angle`, velocity `d.base.velocity_w`, rate `d.base.rate`; θ = `d.q`,
/// θ̇ = `d.v`): every stage of `d`, then the base's accelerations into `d.base.accel_w`,
/// `d.base.alpha` and `d.free.a`, the joints' into `d.a`.
///
/// For a prescribed base this is [`crate::dynamics::forward`]. Fails with
/// [`SimError::NonFinite`] if the mass matrix is not positive definite (impossible for a
/// validated model at a finite state) or an acceleration is not finite.
pub fn forward(model: &Model, d: &mut Data) -> Result<(), SimError> {
    let Some(fb) = model.free_base.as_ref() else {
        return crate::dynamics::forward(model, d);
    };
    // 1. the ender load and the thrusters at t (on or off by the piece's time)
    ender_load(model, d);
    let inside = d.piece_time.unwrap_or(d.t);
    (d.base_force_w, d.base_moment) = crate::loads::pulse_sum(&fb.loads, d.t, inside);
    forward_with_loads(model, d)
}

/// [`forward`] with the ender load already in `d.force_w`, `d.moment` and the thrusters' in
/// `d.base_force_w`, `d.base_moment` (stages 2–7).
pub fn forward_with_loads(model: &Model, d: &mut Data) -> Result<(), SimError> {
    let Some(fb) = model.free_base.as_ref() else {
        return crate::dynamics::forward_with_base(model, d);
    };
    // 2. kinematics: the links from θ and θ₀, the base's centre from θ₀
    kinematics(model, d);
    d.free.com_w = fb.com_from_origin(d.base.angle);
    // 3. M: the arm block by the composite-rigid-body sweep, then the base rows
    inertia::mass_matrix(model, d);
    mass_matrix(model, d);
    // 4. h(q, q̇): the velocity terms of the whole system
    velocity_bias(model, d);
    // 5. generalized forces: joints and ender load (arm rows), then the base rows
    joint_torques(model, d);
    load_torque(model, d);
    base_forces(model, d);
    // 6. q̈ = M⁻¹ (Q − h)
    acceleration(model, d)?;
    // 7. the arm rows split as for a prescribed base (τ_coriolis, τ_base)
    arm_terms(model, d);
    Ok(())
}

/// Stage 3b: the full D×D mass matrix `d.free.mass_matrix` (coordinates (x_O, y_O, θ₀, θ)) from
/// the arm's `d.mass_matrix` (stage 3), the kinematics and `d.free.com_w`; also h̄ᵢ into
/// `d.free.hbar`. The formulas are in the module docs.
pub fn mass_matrix(model: &Model, d: &mut Data) {
    let Some(fb) = model.free_base.as_ref() else {
        return;
    };
    let n = d.n;
    let dim = n + BASE_DOF;
    // h̄ᵢ = Σ_{k≥i} m_k (p_Ck − oᵢ), swept from the tip: shift the outer composite by lᵢ e(φᵢ),
    // then add link i at cᵢ e(φᵢ)
    let mut mbar = 0.0;
    let mut hbar = [0.0f64; 2];
    for i in (0..n).rev() {
        let (c, s) = (d.cos_w[i], d.sin_w[i]);
        let lk = &d.bodies[i];
        hbar[0] += mbar * lk.length * c + lk.mass * lk.com * c;
        hbar[1] += mbar * lk.length * s + lk.mass * lk.com * s;
        mbar += lk.mass;
        d.free.hbar[i] = hbar;
    }
    let m = &mut d.free.mass_matrix;
    let at = |i: usize, j: usize| i * dim + j;
    // the arm block, and θ₀'s column of the arm rows (joint 1 and θ₀ both turn about O)
    for i in 0..n {
        for j in 0..n {
            m[at(3 + i, 3 + j)] = d.mass_matrix[i * n + j];
        }
        let h = d.free.hbar[i];
        let cols = [-h[1], h[0], d.mass_matrix[i]];
        for (b, &x) in cols.iter().enumerate() {
            m[at(b, 3 + i)] = x;
            m[at(3 + i, b)] = x;
        }
    }
    // the base block: total mass, first moment H about O, inertia about O
    let total = fb.mass + mbar;
    let p = d.free.com_w;
    let h0 = d.free.hbar[0];
    let big_h = [fb.mass * p[0] + h0[0], fb.mass * p[1] + h0[1]];
    let rot = fb.inertia + fb.mass * (p[0] * p[0] + p[1] * p[1]) + d.mass_matrix[0];
    let block = [
        [total, 0.0, -big_h[1]],
        [0.0, total, big_h[0]],
        [-big_h[1], big_h[0], rot],
    ];
    for (i, row) in block.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            m[at(i, j)] = x;
        }
    }
}

/// Stage 4: h(q, q̇) into `d.free.bias` (D): one Newton–Euler pass with the base turning at ω
/// and no acceleration anywhere, plus the base body's centripetal force.
pub fn velocity_bias(model: &Model, d: &mut Data) {
    let Some(fb) = model.free_base.as_ref() else {
        return;
    };
    let n = d.n;
    // arm rows and the reaction at O: ID(θ, θ̇, θ̈ = 0; ω, α = 0, a_O = 0)
    newton_euler(d, false, d.base.rate, 0.0, [0.0; 2]);
    let w2 = d.base.rate * d.base.rate;
    let p = d.free.com_w;
    // the base body at zero accelerations: a_CB = −ω² p_CB (no moment about O: p_CB × p_CB = 0)
    d.free.bias[0] = d.rnea_force_o[0] - fb.mass * w2 * p[0];
    d.free.bias[1] = d.rnea_force_o[1] - fb.mass * w2 * p[1];
    d.free.bias[2] = d.rnea_tau[0];
    for i in 0..n {
        d.free.bias[BASE_DOF + i] = d.rnea_tau[i];
    }
}

/// Stage 5c: the generalized forces on the base coordinates, `d.free.load_base` (the ender
/// load) and `d.free.actuator` (base loads `d.base_force_w`/`d.base_moment`, the force and
/// torque disturbances at `d.t`, attitude control), after [`load_torque`].
pub fn base_forces(model: &Model, d: &mut Data) {
    let Some(fb) = model.free_base.as_ref() else {
        return;
    };
    // the ender load: F on O's translation, its moment about O on θ₀ (τ_load,1)
    d.free.load_base = [d.force_w[0], d.force_w[1], d.tau_load[0]];
    // thrusters and force/torque disturbances, at the base's centre of mass
    let mut f = d.base_force_w;
    let mut mz = d.base_moment;
    for dist in &model.base.disturbances {
        let x = dist.sample(d.t).value;
        match dist.channel() {
            crate::disturbance::Channel::ForceX => f[0] += x,
            crate::disturbance::Channel::ForceY => f[1] += x,
            crate::disturbance::Channel::Torque => mz += x,
            _ => {}
        }
    }
    let attitude = fb
        .attitude
        .map_or(0.0, |a| a.torque(d.base.angle, d.base.rate));
    d.free.attitude_torque = attitude;
    let p = d.free.com_w;
    d.free.actuator = [f[0], f[1], p[0] * f[1] - p[1] * f[0] + mz + attitude];
}

/// Stage 6: q̈ = M⁻¹ (Q − h) by the Cholesky factor of the full M, into `d.free.a`, `d.a`,
/// `d.base.accel_w` and `d.base.alpha`.
pub fn acceleration(_model: &Model, d: &mut Data) -> Result<(), SimError> {
    let n = d.n;
    let dim = n + BASE_DOF;
    // Q − h: base rows, then joint rows (τ_spring + τ_friction + τ_drive + τ_load − h)
    for b in 0..BASE_DOF {
        d.free.a[b] = d.free.load_base[b] + d.free.actuator[b] - d.free.bias[b];
    }
    for i in 0..n {
        d.free.a[BASE_DOF + i] =
            d.tau_spring[i] + d.tau_friction[i] + d.tau_drive[i] + d.tau_load[i]
                - d.free.bias[BASE_DOF + i];
    }
    if !linalg::cholesky(&d.free.mass_matrix, dim, &mut d.free.mass_chol) {
        return Err(SimError::NonFinite {
            time: d.t,
            field: "mass matrix",
        });
    }
    linalg::cholesky_solve(&d.free.mass_chol, dim, &mut d.free.a);
    if !d.free.a.iter().all(|x| x.is_finite()) {
        return Err(SimError::NonFinite {
            time: d.t,
            field: "accelerations",
        });
    }
    d.base.accel_w = [d.free.a[0], d.free.a[1]];
    d.base.alpha = d.free.a[2];
    d.a.copy_from_slice(&d.free.a[BASE_DOF..]);
    Ok(())
}

/// Stage 7: the arm rows split by source as for a prescribed base moving with the solved
/// (a_O, α): `d.tau_coriolis` = −ID(θ, θ̇, 0; ω = α = a = 0) and
/// `d.tau_base` = −h_arm − M_arm,base q̈_base − τ_coriolis, so that
/// τ_spring + τ_friction + τ_drive + τ_load + τ_coriolis + τ_base = M(θ) θ̈ (`d.tau_total`).
pub fn arm_terms(_model: &Model, d: &mut Data) {
    let n = d.n;
    let dim = n + BASE_DOF;
    newton_euler(d, false, 0.0, 0.0, [0.0; 2]);
    for i in 0..n {
        d.tau_coriolis[i] = -d.rnea_tau[i];
        let row = (BASE_DOF + i) * dim;
        let coupling: f64 = (0..BASE_DOF)
            .map(|b| d.free.mass_matrix[row + b] * d.free.a[b])
            .sum();
        d.tau_base[i] = -d.free.bias[BASE_DOF + i] - coupling - d.tau_coriolis[i];
        d.tau_total[i] = d.tau_spring[i]
            + d.tau_friction[i]
            + d.tau_drive[i]
            + d.tau_load[i]
            + d.tau_coriolis[i]
            + d.tau_base[i];
    }
}

/// The generalized velocity q̇ = (v_O, ω, θ̇) of `d` (D values) into `out`.
pub fn generalized_velocity(d: &Data, out: &mut [f64]) {
    d.generalized_velocity(out);
}

/// The kinetic energy of the whole system in the inertial frame, T = ½ q̇ᵀ M q̇ (J), from
/// `d.free.mass_matrix` (stage 3b) and the velocities in `d`.
pub fn kinetic_energy(d: &Data) -> f64 {
    let n = d.n;
    let dim = n + BASE_DOF;
    let v = |i: usize| match i {
        0 => d.base.velocity_w[0],
        1 => d.base.velocity_w[1],
        2 => d.base.rate,
        _ => d.v[i - BASE_DOF],
    };
    let mut t = 0.0;
    for i in 0..dim {
        for j in 0..dim {
            t += v(i) * d.free.mass_matrix[i * dim + j] * v(j);
        }
    }
    0.5 * t
}

/// The power of the ender load, Σ q̇ᵢ Q_load,i = F·v_E + M_z Ω_N (W), from stage 5.
pub fn load_power(d: &Data) -> f64 {
    let l = d.free.load_base;
    let base = l[0] * d.base.velocity_w[0] + l[1] * d.base.velocity_w[1] + l[2] * d.base.rate;
    base + d.tau_load.iter().zip(&d.v).map(|(t, v)| t * v).sum::<f64>()
}

/// The power of the base loads, disturbances and attitude control on the base body (W).
pub fn actuator_power(d: &Data) -> f64 {
    let a = d.free.actuator;
    a[0] * d.base.velocity_w[0] + a[1] * d.base.velocity_w[1] + a[2] * d.base.rate
}

/// The generalized Jacobian J* (3×N, row-major into `out`): the ender's velocity (v_x, v_y,
/// world) and the last link's angular rate produced by joint rates θ̇ when the base moves so
/// that the system's total momentum (linear and angular) is zero (Umetani & Yoshida 1989):
///
/// ```text
/// M_bb q̇_b + M_bθ θ̇ = 0   ⇒   q̇_b = −M_bb⁻¹ M_bθ θ̇
/// J* = J_θ − J_b M_bb⁻¹ M_bθ,   J_b = [[1, 0, −p_E,y], [0, 1, p_E,x], [0, 0, 1]]
/// J_θ[:, j] = (ẑ × (p_E − o_j), 1)
/// ```
///
/// (p_E relative to O.) Reads the kinematics and `d.free.mass_matrix` (stages 2 and 3b).
pub fn generalized_jacobian(d: &Data, out: &mut [f64]) {
    let n = d.n;
    let dim = n + BASE_DOF;
    let m = &d.free.mass_matrix;
    // M_bb (3×3) by Cholesky, then X = M_bb⁻¹ M_bθ column by column
    let mbb: [f64; 9] = std::array::from_fn(|k| m[(k / 3) * dim + k % 3]);
    let mut l = [0.0; 9];
    let ok = linalg::cholesky(&mbb, 3, &mut l);
    debug_assert!(
        ok,
        "the base block of a validated model is positive definite"
    );
    let pe = d.ender_w;
    for j in 0..n {
        let mut x = [m[3 + j], m[dim + 3 + j], m[2 * dim + 3 + j]];
        linalg::cholesky_solve(&l, 3, &mut x);
        let r = [pe[0] - d.joint_w[j][0], pe[1] - d.joint_w[j][1]];
        // J_θ column minus J_b x
        out[j] = -r[1] - (x[0] - pe[1] * x[2]);
        out[n + j] = r[0] - (x[1] + pe[0] * x[2]);
        out[2 * n + j] = 1.0 - x[2];
    }
}
