//! Energy bookkeeping: the arm's mechanical energy and the balance that the output's energy
//! columns report.
//!
//! ```text
//! T_rel = ½ θ̇ᵀ M(θ) θ̇ + ½ Σ J_m,i θ̇_m,i²   (kinetic energy relative to the base frame)
//! V     = ½ Σ kᵢ (θᵢ − θ_m,i)²               (spring energy; θ_m = θ_rest without a motor)
//! (T_rel + V)(t) − (T_rel + V)(0) = W_load + W_base + W_drive − D_friction + ΔT_capture
//! ```
//!
//! with the works W_load = ∫ θ̇ᵀτ_load dt, W_base = ∫ θ̇ᵀτ_base dt, W_drive = ∫ θ̇ᵀτ_drive dt
//! (the joint drives, an external input like the ender load) and the dissipation
//! D_friction = −∫ θ̇ᵀτ_friction dt ≥ 0 integrated alongside the motion, and ΔT_capture the sum of
//! the jumps of T_rel at captures. With motors, W_drive and D_friction also hold the motors'
//! θ̇_mᵀτ_drive and θ̇_mᵀf_m(θ̇_m); LuGre's friction is a generalized force like the others, so
//! its dissipation is ∫ θ̇ f dt (the bristles store no energy of the balance: σ₀ z is part of
//! f). The power balance behind it, d/dt(T_rel + V) =
//! θ̇ᵀ(τ_load + τ_base + τ_drive + τ_friction), holds because θ̇ᵀ(½Ṁθ̇ + τ_coriolis) = 0 (a test checks
//! both at random states).
//!
//! For a free base ([`crate::dynamics::free_base`]) T is the whole system's kinetic energy in the inertial
//! frame, ½ q̇ᵀ M q̇, W_load the ender loads' work in that frame and W_base the work of the base's
//! actuators (thrusters, force and torque disturbances, attitude control), W_drive the joint
//! drives' work θ̇ᵀτ_drive as for a prescribed base; the same balance holds
//! (`tests/free_base_laws.rs`).

use crate::data::Data;
use crate::model::Model;
use crate::spring;

/// T_rel = ½ θ̇ᵀ M θ̇ (J), from `d.v` and `d.mass_matrix` (stage 3).
pub fn kinetic_energy(d: &Data) -> f64 {
    let (n, v) = (d.n, &d.v);
    let mut t = 0.0;
    for i in 0..n {
        for j in 0..n {
            t += v[i] * d.mass_matrix[i * n + j] * v[j];
        }
    }
    0.5 * t
}

/// V = ½ Σ kᵢ (θᵢ − θ_m,i)² (J), from `d.q` and `d.motor_q` (θ_m = θ_rest at a joint without
/// a motor).
pub fn spring_energy(model: &Model, d: &Data) -> f64 {
    model
        .joints
        .iter()
        .zip(d.q.iter().zip(&d.motor_q))
        .map(|(j, (&x, &xm))| spring::spring_energy(j.stiffness, xm, x))
        .sum()
}

/// ½ Σ J_m,i θ̇_m,i² (J): the kinetic energy of the motors (0 without motors).
pub fn motor_kinetic_energy(model: &Model, d: &Data) -> f64 {
    model
        .joints
        .iter()
        .zip(&d.motor_v)
        .filter_map(|(j, &vm)| j.motor.as_ref().map(|m| 0.5 * m.inertia * vm * vm))
        .sum()
}

/// The kinetic energy of the balance (J): T_rel for a prescribed base, the whole system's in the
/// inertial frame, ½ q̇ᵀ M q̇, for a free one ([`crate::dynamics::free_base::kinetic_energy`]),
/// plus the motors' ½ Σ J_m θ̇_m², from a [`crate::forward`] evaluation.
pub fn kinetic_energy_of(model: &Model, d: &Data) -> f64 {
    let links = if model.free_base.is_some() {
        crate::dynamics::free_base::kinetic_energy(d)
    } else {
        kinetic_energy(d)
    };
    links + motor_kinetic_energy(model, d)
}

/// T + V (J), from a [`crate::forward`] evaluation (T as [`kinetic_energy_of`]).
pub fn mechanical_energy(model: &Model, d: &Data) -> f64 {
    kinetic_energy_of(model, d) + spring_energy(model, d)
}

/// The number of works integrated alongside the motion: W_load, W_base, W_drive, D_friction.
pub const WORKS: usize = 4;

/// Every term of the energy balance at one instant (J).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyBalance {
    /// T_rel.
    pub kinetic: f64,
    /// V.
    pub spring: f64,
    /// W_load since t = 0.
    pub work_load: f64,
    /// W_base since t = 0.
    pub work_base: f64,
    /// W_drive since t = 0.
    pub work_drive: f64,
    /// D_friction since t = 0 (≥ 0).
    pub friction_dissipation: f64,
    /// ΔT_capture: the jumps of T_rel at the captures so far.
    pub capture: f64,
    /// (T_rel + V) − (T_rel + V)(0) − W_load − W_base − W_drive + D_friction − ΔT_capture: zero
    /// but for the integration error.
    pub residual: f64,
}

impl EnergyBalance {
    /// The balance at the state of `d` (after [`crate::forward`]), with the integrated works
    /// `[W_load, W_base, W_drive, D_friction]` ([`WORKS`] of them), the initial energy `e0` =
    /// (T_rel + V)(0) and the capture jumps so far.
    pub fn new(
        model: &Model,
        d: &Data,
        works: [f64; WORKS],
        e0: f64,
        capture: f64,
    ) -> EnergyBalance {
        let (kinetic, spring) = (kinetic_energy_of(model, d), spring_energy(model, d));
        let [work_load, work_base, work_drive, friction_dissipation] = works;
        EnergyBalance {
            kinetic,
            spring,
            work_load,
            work_base,
            work_drive,
            friction_dissipation,
            capture,
            residual: kinetic + spring - e0 - work_load - work_base - work_drive
                + friction_dissipation
                - capture,
        }
    }
}
