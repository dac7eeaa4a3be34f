//! [`Data`]: the state, inputs and every intermediate result of one evaluation of the equations
//! of motion, allocated once per simulation and reused; an evaluation allocates nothing.
//!
//! Like MuJoCo's `mjData`, each field says its size, its symbol and unit, and the stage that
//! writes it (the stages are listed in [`crate::dynamics`]; every stage takes `(&Model, &mut Data)`).
//! Sizes are in terms of N, the number of links. Positions are relative to the base origin O (the
//! axis of joint 1); vectors marked "world" have world-frame components, "base" ones base-frame
//! components. Matrices are row-major.

use crate::base::BaseState;
use crate::joint_states::JointState;
use crate::model::{Link, Model};

/// Workspace of the forward dynamics: inputs, then the stages' results in the order they are
/// computed, then private scratch.
///
/// ```
/// use spacearm::{Data, Model, dynamics::forward_with_base};
///
/// let model = Model::paper_arm(1.0);
/// let mut d = Data::new(&model);
/// // the arm bent at its second joint, swinging, with a 10 N ender force along y (set by hand:
/// // `forward` would take the model's loads at `d.t`; this reads the force and base state given)
/// d.q.copy_from_slice(&[0.0, 0.3]);
/// d.v.copy_from_slice(&[1.0, 0.0]);
/// d.force_w = [0.0, 10.0];
/// forward_with_base(&model, &mut d)?;
/// // M θ̈ = the sum of the sources, each kept apart
/// let n = d.n;
/// for i in 0..n {
///     let m_a: f64 = (0..n).map(|j| d.mass_matrix[i * n + j] * d.a[j]).sum();
///     let sources = d.tau_spring[i] + d.tau_friction[i] + d.tau_drive[i] + d.tau_load[i]
///         + d.tau_coriolis[i] + d.tau_base[i];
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
    /// t_p (s): a time inside the event-free piece [t_a, t_b] being integrated (its midpoint),
    /// written by the simulator per piece; `None` (the default) for an evaluation at one
    /// instant. Sources that switch at events (load edges, the ends and knots of tables) take
    /// their on/off state and segment from it, so a piece sees the same sources up to and
    /// including its ends; with `None` they switch at `t` (on half-open intervals [start, end)).
    pub piece_time: Option<f64>,
    /// F (2, N): ender force acting at `t`, world; written by [`crate::forward`] (stage 1,
    /// [`crate::dynamics::ender_load`]) from the model's loads ([`crate::dynamics::forward_with_base`]
    /// reads whatever it holds).
    pub force_w: [f64; 2],
    /// M_z (N·m): ender moment acting at `t`; written with `force_w`.
    pub moment: f64,
    /// r_O (2, m): position of O in the world. Free base: part of the state, written by the
    /// simulator; prescribed base: written for output rows from `BaseMotion::position`.
    pub base_position_w: [f64; 2],
    /// F_B (2, N): force of the base loads (`[[base.load]]`) acting now at the base's centre of
    /// mass, world (free base only); written by `free_base::forward` (stage 1, on or off by
    /// `piece_time`; `free_base::forward_with_loads` reads whatever it holds).
    pub base_force_w: [f64; 2],
    /// M_B (N·m): moment of the base loads acting now (free base only); written with
    /// `base_force_w`.
    pub base_moment: f64,

    // ---- stage 1, base state: written by `dynamics::forward` ----
    /// θ₀, ω_z, α_z, a_W, v_W at `t`; written by [`crate::forward`] from the model's base motion
    /// (stages 2–6 alone, [`crate::dynamics::forward_with_base`], read whatever it holds). For a
    /// free base, θ₀, ω_z and v_W are part of the state (written by the simulator) and α_z, a_W
    /// are solved for by [`crate::dynamics::free_base::forward`].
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
    /// τ_drive: the joint drives' torques on the links ([`crate::drive`]; 0 at a joint without
    /// one, and at a joint with a motor, where the drive acts on the motor: `motor_drive`), at
    /// `t` with on/off by `piece_time`; written by `dynamics::joint_torques`.
    pub tau_drive: Vec<f64>,

    // ---- the joints' own states (`crate::joint_states`): set by the caller from the state,
    // their derivatives written by `dynamics::joint_torques` ----
    /// The joint states in the order of the integrated state ([`crate::joint_states::layout`]);
    /// set by [`Data::new`].
    pub joint_states: Vec<JointState>,
    /// No joint has a drive, a motor or a LuGre state (the paper's joints): spring and
    /// friction only, which `dynamics::joint_torques` computes without the other cases' tests;
    /// set by [`Data::new`].
    pub plain_joints: bool,
    /// θ_m (N, rad): motor angles; at a joint without a motor its `rest_angle` (the spring's
    /// locked end), set by [`Data::new`] and never changed.
    pub motor_q: Vec<f64>,
    /// θ̇_m (N, rad/s): motor rates (0 without a motor).
    pub motor_v: Vec<f64>,
    /// θ̈_m (N, rad/s²) = (τ_drive − k(θ_m − θ) + τ_motor_friction)/J_m (0 without a motor);
    /// written by `dynamics::joint_torques`.
    pub motor_a: Vec<f64>,
    /// The drive torque acting on each motor (N, N·m; 0 without a motor or drive); written by
    /// `dynamics::joint_torques`.
    pub motor_drive: Vec<f64>,
    /// −f_m(θ̇_m) (N, N·m): the motors' friction (0 without a motor); written by
    /// `dynamics::joint_torques`.
    pub tau_motor_friction: Vec<f64>,
    /// z (N, rad): link-side LuGre bristle deflections (0 at a joint with another law).
    pub bristle: Vec<f64>,
    /// ż (N, rad/s); written by `dynamics::joint_torques`.
    pub bristle_dot: Vec<f64>,
    /// z_m (N, rad): the motors' LuGre bristle deflections.
    pub motor_bristle: Vec<f64>,
    /// ż_m (N, rad/s); written by `dynamics::joint_torques`.
    pub motor_bristle_dot: Vec<f64>,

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
    /// [`crate::forward`] it equals τ_spring + τ_friction + τ_load + τ_drive).
    pub tau_inverse: Vec<f64>,

    // ---- the free base (D = N + 3 coordinates (x_O, y_O, θ₀, θ)); unused for a prescribed base ----
    /// The free base's stages, written by [`crate::dynamics::free_base::forward`].
    pub free: FreeData,

    // ---- scratch of the recursive Newton–Euler pass (N each; written and read by it only) ----
    pub(crate) rnea_acc_com: Vec<[f64; 2]>,
    pub(crate) rnea_omega_dot: Vec<f64>,
    pub(crate) rnea_tau: Vec<f64>,
    /// f_O (2, N): the force the base applies to link 1 at O, world.
    pub(crate) rnea_force_o: [f64; 2],
}

/// The stages of a free base ([`crate::dynamics::free_base`]), in generalized coordinates
/// q = (x_O, y_O, θ₀, θ₁ … θ_N), D = N + 3. Every field is written by
/// [`crate::dynamics::free_base::forward`] (its stage in brackets).
#[derive(Debug, Clone)]
pub struct FreeData {
    /// p_CB (2, m): the base's centre of mass relative to O, world (stage 2).
    pub com_w: [f64; 2],
    /// h̄ᵢ (N × 2, kg·m): first moment of links i…N about joint i, world (stage 3b).
    pub hbar: Vec<[f64; 2]>,
    /// M(q) (D × D, kg, kg·m, kg·m²): the mass matrix of base and arm (stage 3b).
    pub mass_matrix: Vec<f64>,
    /// h(q, q̇) (D, N and N·m): velocity terms, M q̈ + h = Q (stage 4).
    pub bias: Vec<f64>,
    /// Q_load on the base coordinates (3, N, N, N·m): the ender load (stage 5c).
    pub load_base: [f64; 3],
    /// Q_actuator on the base coordinates (3, N, N, N·m): base loads, force and torque
    /// disturbances and attitude control (stage 5c).
    pub actuator: [f64; 3],
    /// The attitude controller's torque (N·m), part of `actuator[2]` (stage 5c).
    pub attitude_torque: f64,
    /// L (D × D): Cholesky factor of M (stage 6).
    pub mass_chol: Vec<f64>,
    /// q̈ (D, m/s², rad/s²): (a_O, α, θ̈) (stage 6).
    pub a: Vec<f64>,
}

impl FreeData {
    /// Buffers for N links.
    pub fn new(n: usize) -> FreeData {
        let dim = n + crate::base::BASE_DOF;
        FreeData {
            com_w: [0.0; 2],
            hbar: vec![[0.0; 2]; n],
            mass_matrix: vec![0.0; dim * dim],
            bias: vec![0.0; dim],
            load_base: [0.0; 3],
            actuator: [0.0; 3],
            attitude_torque: 0.0,
            mass_chol: vec![0.0; dim * dim],
            a: vec![0.0; dim],
        }
    }
}

impl Data {
    /// The generalized velocity of a free base's state, q̇ = (v_O, ω, θ̇) (N + 3 values), into
    /// `out`.
    pub fn generalized_velocity(&self, out: &mut [f64]) {
        use crate::base::BASE_DOF;
        out[0] = self.base.velocity_w[0];
        out[1] = self.base.velocity_w[1];
        out[2] = self.base.rate;
        out[BASE_DOF..BASE_DOF + self.n].copy_from_slice(&self.v);
    }

    /// A workspace for `model` at t = 0 in its initial state (θ(0), θ̇(0) and the joints' own
    /// states; for a free base also O at the origin, θ₀ = 0, v_O and ω at their initial
    /// values), with the links as given (no target captured yet) and no load.
    pub fn new(model: &Model) -> Data {
        let n = model.n();
        let mut d = Data::without_joint_states(model, n);
        let initial = crate::joint_states::initial(model);
        d.set_joint_states(&initial);
        d
    }

    /// Set the joint states (motor angles and rates, bristles) from their values `s`, in the
    /// order of `joint_states`.
    #[inline]
    pub fn set_joint_states(&mut self, s: &[f64]) {
        for (state, &x) in self.joint_states.iter().zip(s) {
            match *state {
                JointState::MotorAngle(i) => self.motor_q[i] = x,
                JointState::MotorRate(i) => self.motor_v[i] = x,
                JointState::Bristle(i) => self.bristle[i] = x,
                JointState::MotorBristle(i) => self.motor_bristle[i] = x,
            }
        }
    }

    /// Write the joint states' derivatives into `out`, in the order of `joint_states` (after
    /// `dynamics::joint_torques`).
    #[inline]
    pub fn joint_state_rates(&self, out: &mut [f64]) {
        for (state, x) in self.joint_states.iter().zip(out) {
            *x = match *state {
                JointState::MotorAngle(i) => self.motor_v[i],
                JointState::MotorRate(i) => self.motor_a[i],
                JointState::Bristle(i) => self.bristle_dot[i],
                JointState::MotorBristle(i) => self.motor_bristle_dot[i],
            };
        }
    }

    /// The workspace with every joint state at its neutral value (motors at rest angle).
    fn without_joint_states(model: &Model, n: usize) -> Data {
        let joint_states = crate::joint_states::layout(model);
        // no state means no motor and no LuGre law; the drives are the rest of the general path
        let plain_joints =
            joint_states.is_empty() && model.joints.iter().all(|j| j.drive.is_none());
        Data {
            n,
            t: 0.0,
            q: model.initial_angles.clone(),
            v: model.initial_rates.clone(),
            bodies: model.links.clone(),
            piece_time: None,
            force_w: [0.0; 2],
            moment: 0.0,
            base_position_w: [0.0; 2],
            base_force_w: [0.0; 2],
            base_moment: 0.0,
            base: match &model.free_base {
                None => BaseState::default(),
                Some(fb) => BaseState {
                    velocity_w: model.base.velocity,
                    rate: fb.rate,
                    ..BaseState::default()
                },
            },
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
            tau_drive: vec![0.0; n],
            joint_states,
            plain_joints,
            motor_q: model.joints.iter().map(|j| j.rest_angle).collect(),
            motor_v: vec![0.0; n],
            motor_a: vec![0.0; n],
            motor_drive: vec![0.0; n],
            tau_motor_friction: vec![0.0; n],
            bristle: vec![0.0; n],
            bristle_dot: vec![0.0; n],
            motor_bristle: vec![0.0; n],
            motor_bristle_dot: vec![0.0; n],
            tau_total: vec![0.0; n],
            mass_chol: vec![0.0; n * n],
            a: vec![0.0; n],
            ender_vel_b: [0.0; 2],
            ender_acc_b: [0.0; 2],
            tau_inverse: vec![0.0; n],
            rnea_acc_com: vec![[0.0; 2]; n],
            rnea_omega_dot: vec![0.0; n],
            rnea_tau: vec![0.0; n],
            free: FreeData::new(n),
            rnea_force_o: [0.0; 2],
        }
    }
}
