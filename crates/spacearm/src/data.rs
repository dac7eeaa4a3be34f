//! [`Data`]: the state, inputs and every intermediate result of one evaluation of the equations
//! of motion, allocated once per simulation and reused; an evaluation allocates nothing.
//!
//! Like MuJoCo's `mjData`, each field says its size, its symbol and unit, and the stage that
//! writes it (the stages are listed in [`crate::dynamics`]; every stage takes `(&Model, &mut Data)`).
//! Sizes are in terms of N, the number of links. Positions are relative to the base origin O (the
//! axis of joint 1); vectors marked "world" have world-frame components, "base" ones base-frame
//! components. Matrices are row-major.

use crate::base::BaseState;
use crate::model::{Link, Model};

/// Workspace of the forward dynamics: inputs, then the stages' results in the order they are
/// computed, then private scratch.
///
/// ```
/// use spacearm::{Data, Model, forward};
///
/// let model = Model::paper_arm(1.0);
/// let mut d = Data::new(&model);
/// // the arm bent at its second joint, swinging, with a 10 N ender force along y
/// d.q.copy_from_slice(&[0.0, 0.3]);
/// d.v.copy_from_slice(&[1.0, 0.0]);
/// d.force_w = [0.0, 10.0];
/// forward(&model, &mut d)?;
/// // M θ̈ = the sum of the sources, each kept apart
/// let n = d.n;
/// for i in 0..n {
///     let m_a: f64 = (0..n).map(|j| d.mass_matrix[i * n + j] * d.a[j]).sum();
///     let sources = d.tau_spring[i] + d.tau_friction[i] + d.tau_load[i] + d.tau_coriolis[i] + d.tau_base[i];
///     assert!((m_a - sources).abs() < 1e-12 * sources.abs().max(1.0));
/// }
/// # Ok::<(), spacearm::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Data {
    /// N, the number of links (and joints).
    pub n: usize,

    // ---- state and inputs: written by the caller (the simulator, per evaluation) ----
    /// t (s): the time the base state is evaluated at by [`crate::forward`].
    pub t: f64,
    /// θ (N, rad): relative joint angles.
    pub q: Vec<f64>,
    /// θ̇ (N, rad/s): joint rates.
    pub v: Vec<f64>,
    /// Current inertial parameters of each link (N), with captured targets merged into the last
    /// one (m, kg, kg·m²); set to the model's links by [`Data::new`], rewritten by the simulator
    /// at each capture ([`crate::capture::attach`]).
    pub bodies: Vec<Link>,
    /// F (2, N): ender force acting now, world; written by the simulator per event-free piece.
    pub force_w: [f64; 2],
    /// M_z (N·m): ender moment acting now; written by the simulator per event-free piece.
    pub moment: f64,

    // ---- stage 1, base state: written by `dynamics::forward` ----
    /// θ₀, ω_z, α_z, a_W, v_W at `t`; written by [`crate::forward`] from the model's base motion
    /// (stages 2–6 alone, [`crate::dynamics::forward_with_base`], read whatever it holds).
    pub base: BaseState,

    // ---- stage 2, kinematics: written by `dynamics::kinematics` ----
    /// cos φ_i (N) of the absolute link angle φ_i = θ₀ + Σ_{j≤i} θ_j.
    pub cos_w: Vec<f64>,
    /// sin φ_i (N).
    pub sin_w: Vec<f64>,
    /// cos σ_i (N) of the link angle in the base frame σ_i = Σ_{j≤i} θ_j (also written by
    /// `dynamics::kinematics_base`).
    pub cos_b: Vec<f64>,
    /// sin σ_i (N) (also written by `dynamics::kinematics_base`).
    pub sin_b: Vec<f64>,
    /// o_i (N × 2, m): position of joint i, world; `joint_w[0]` = 0.
    pub joint_w: Vec<[f64; 2]>,
    /// p_E (2, m): ender position, world.
    pub ender_w: [f64; 2],
    /// p_E (2, m): ender position, base frame (also written by `dynamics::kinematics_base`).
    pub ender_b: [f64; 2],

    // ---- stage 3, mass matrix: written by `dynamics::mass_matrix` ----
    /// M(θ) (N × N, kg·m²): joint-space mass matrix.
    pub mass_matrix: Vec<f64>,

    // ---- stages 4 and 5, generalized forces by source (N each, N·m) ----
    /// τ_coriolis = −h(θ, θ̇): Coriolis and centripetal forces of the arm on a fixed base;
    /// written by `dynamics::bias`.
    pub tau_coriolis: Vec<f64>,
    /// τ_base: generalized inertial forces of the base motion (translation, rotation rate and
    /// rotational acceleration, and their coupling with θ̇); written by `dynamics::bias`.
    pub tau_base: Vec<f64>,
    /// τ_spring = −K(θ − θ_rest); written by `dynamics::joint_torques`.
    pub tau_spring: Vec<f64>,
    /// τ_friction = −f(θ̇); written by `dynamics::joint_torques`.
    pub tau_friction: Vec<f64>,
    /// τ_load = J_Eᵀ F + M_z·1; written by `dynamics::load_torque`.
    pub tau_load: Vec<f64>,

    // ---- stage 6, acceleration: written by `dynamics::acceleration` ----
    /// τ_total (N, N·m): the sum of all sources.
    pub tau_total: Vec<f64>,
    /// L (N × N): Cholesky factor of M (lower; the strict upper triangle zero). Not written by
    /// the closed-form N = 2 path of [`crate::forward`].
    pub mass_chol: Vec<f64>,
    /// θ̈ = M⁻¹ τ_total (N, rad/s²). Also the input of `dynamics::rnea`.
    pub a: Vec<f64>,

    // ---- derived quantities, written on request (output rows, tests) ----
    /// ṗ_E (2, m/s): ender velocity relative to the base frame; written by
    /// `dynamics::ender_motion` (from `v` and stage 2).
    pub ender_vel_b: [f64; 2],
    /// p̈_E (2, m/s²): ender acceleration relative to the base frame; written by
    /// `dynamics::ender_motion` (from `v`, `a` and stage 2).
    pub ender_acc_b: [f64; 2],
    /// τ_inverse = ID(θ, θ̇, θ̈ = `a`; base) (N, N·m): the joint torques that produce `a` in the
    /// base state `base`, with no other force acting; written by `dynamics::rnea` (after
    /// [`crate::forward`] it equals τ_spring + τ_friction + τ_load).
    pub tau_inverse: Vec<f64>,

    // ---- scratch of the recursive Newton–Euler pass (N each; written and read by it only) ----
    pub(crate) rnea_acc_com: Vec<[f64; 2]>,
    pub(crate) rnea_omega_dot: Vec<f64>,
    pub(crate) rnea_tau: Vec<f64>,
}

impl Data {
    /// A workspace for `model` at t = 0 in its initial state (θ(0), θ̇(0)), with the links as
    /// given (no target captured yet) and no ender load.
    pub fn new(model: &Model) -> Data {
        let n = model.n();
        Data {
            n,
            t: 0.0,
            q: model.initial_angles.clone(),
            v: model.initial_rates.clone(),
            bodies: model.links.clone(),
            force_w: [0.0; 2],
            moment: 0.0,
            base: BaseState::default(),
            cos_w: vec![1.0; n],
            sin_w: vec![0.0; n],
            cos_b: vec![1.0; n],
            sin_b: vec![0.0; n],
            joint_w: vec![[0.0; 2]; n],
            ender_w: [0.0; 2],
            ender_b: [0.0; 2],
            mass_matrix: vec![0.0; n * n],
            tau_coriolis: vec![0.0; n],
            tau_base: vec![0.0; n],
            tau_spring: vec![0.0; n],
            tau_friction: vec![0.0; n],
            tau_load: vec![0.0; n],
            tau_total: vec![0.0; n],
            mass_chol: vec![0.0; n * n],
            a: vec![0.0; n],
            ender_vel_b: [0.0; 2],
            ender_acc_b: [0.0; 2],
            tau_inverse: vec![0.0; n],
            rnea_acc_com: vec![[0.0; 2]; n],
            rnea_omega_dot: vec![0.0; n],
            rnea_tau: vec![0.0; n],
        }
    }
}
