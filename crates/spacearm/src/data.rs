//! [`Data`]: the state, inputs and every intermediate result of one evaluation of the equations
//! of motion, allocated once per simulation and reused; an evaluation allocates nothing.
//!
//! Positions are relative to the base origin O (the axis of joint 1). Vectors marked "world"
//! have world-frame components; "base" ones base-frame components.

use crate::model::{Link, Model};

/// Workspace of the forward dynamics. Each field says what it is, its symbol, unit and writer.
#[derive(Debug, Clone)]
pub struct Data {
    /// N.
    pub n: usize,
    /// Current inertial parameters of each link, with captured targets merged into the last one
    /// (kg, m, kg·m²); written by [`crate::capture::attach`].
    pub bodies: Vec<Link>,
    /// Ender force F acting now, world (N); written by the simulator per segment.
    pub force_w: [f64; 2],
    /// Ender moment M_z acting now (N·m); written by the simulator per segment.
    pub moment: f64,

    /// Base state at the last evaluation; written by [`crate::forward`].
    pub base: crate::base::BaseState,

    /// cos φ_i of the absolute link angle φ_i = θ₀ + Σ_{j≤i} θ_j; written by `kinematics::update`.
    pub cos_w: Vec<f64>,
    /// sin φ_i; written by `kinematics::update`.
    pub sin_w: Vec<f64>,
    /// cos σ_i of the link angle in the base frame σ_i = Σ_{j≤i} θ_j; written by `kinematics::update`.
    pub cos_b: Vec<f64>,
    /// sin σ_i; written by `kinematics::update`.
    pub sin_b: Vec<f64>,
    /// o_i: position of joint i, world (m); `joint_w[0]` = 0; written by `kinematics::update`.
    pub joint_w: Vec<[f64; 2]>,
    /// p_E: ender position, world (m); written by `kinematics::update`.
    pub ender_w: [f64; 2],
    /// p_E in the base frame (m); written by `kinematics::update`.
    pub ender_b: [f64; 2],

    /// M(θ): joint-space mass matrix, row-major N×N (kg·m²); written by `inertia::mass_matrix`.
    pub mass_matrix: Vec<f64>,
    /// Cholesky factor L of M (lower, row-major); written by `linalg::cholesky`.
    pub mass_chol: Vec<f64>,

    /// τ_spring = −K(θ − θ_rest) (N·m); written by `forward`.
    pub tau_spring: Vec<f64>,
    /// τ_friction = −f(θ̇) (N·m); written by `forward`.
    pub tau_friction: Vec<f64>,
    /// τ_load = J_Eᵀ F + M_z·1 (N·m); written by `dynamics::load_torque`.
    pub tau_load: Vec<f64>,
    /// τ_coriolis = −h(θ, θ̇): Coriolis and centripetal forces of the arm on a fixed base (N·m);
    /// written by `dynamics::bias`.
    pub tau_coriolis: Vec<f64>,
    /// τ_base: generalized inertial forces of the base motion (translation, rotation rate and
    /// rotational acceleration, and their coupling with θ̇) (N·m); written by `dynamics::bias`.
    pub tau_base: Vec<f64>,
    /// τ_total: the sum of all sources (N·m); written by `forward`.
    pub tau_total: Vec<f64>,
    /// θ̈ = M⁻¹ τ_total (rad/s²); written by `forward`.
    pub acc: Vec<f64>,

    // Scratch of the recursive Newton–Euler pass (written and read by `dynamics::rnea` only).
    pub(crate) rnea_acc_com: Vec<[f64; 2]>,
    pub(crate) rnea_omega_dot: Vec<f64>,
    pub(crate) rnea_tau: Vec<f64>,
    pub(crate) zeros: Vec<f64>,
    pub(crate) nonfinite: Option<(f64, &'static str)>,
}

impl Data {
    /// A workspace for `model`, with the links as given (no target captured yet).
    pub fn new(model: &Model) -> Data {
        Data::for_links(&model.links)
    }

    /// A workspace for a chain with the given links.
    pub fn for_links(links: &[Link]) -> Data {
        let n = links.len();
        Data {
            n,
            bodies: links.to_vec(),
            force_w: [0.0; 2],
            moment: 0.0,
            base: Default::default(),
            cos_w: vec![1.0; n],
            sin_w: vec![0.0; n],
            cos_b: vec![1.0; n],
            sin_b: vec![0.0; n],
            joint_w: vec![[0.0; 2]; n],
            ender_w: [0.0; 2],
            ender_b: [0.0; 2],
            mass_matrix: vec![0.0; n * n],
            mass_chol: vec![0.0; n * n],
            tau_spring: vec![0.0; n],
            tau_friction: vec![0.0; n],
            tau_load: vec![0.0; n],
            tau_coriolis: vec![0.0; n],
            tau_base: vec![0.0; n],
            tau_total: vec![0.0; n],
            acc: vec![0.0; n],
            rnea_acc_com: vec![[0.0; 2]; n],
            rnea_omega_dot: vec![0.0; n],
            rnea_tau: vec![0.0; n],
            zeros: vec![0.0; n],
            nonfinite: None,
        }
    }
}
