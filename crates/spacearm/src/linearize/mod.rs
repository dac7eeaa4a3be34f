//! The linear model of the arm about rest: ẋ = A x + B u, y = C x + D u.
//!
//! # Operating point
//!
//! θ = θ_rest, θ̇ = 0, the base at rest (θ₀ = 0, ω_z = 0, α_z = 0, a_W = 0), no ender load; with
//! [`Attached::Captured`] every capture's target merged into the last link first. World and base
//! frames coincide there.
//!
//! # Equations
//!
//! With x = (δθ, θ̇) = (θ − θ_rest, θ̇), first order in x and in the inputs u:
//!
//! ```text
//! M δθ̈ + C δθ̇ + K δθ = G u          M = M(θ_rest),  K = diag(kᵢ + k_p,i (+ σ₀,ᵢ)),  C = diag(cᵢ + k_d,i)
//!
//! A = [[0, I], [−M⁻¹K, −M⁻¹C]]       B = [[0], [M⁻¹G]]
//! C_y = [[I, 0], [J_E, 0]]            D = 0
//! ```
//!
//! Nothing else survives at rest: τ_coriolis is quadratic in θ̇; τ_base is linear in (α_z, a_W)
//! and quadratic in ω_z (centrifugal) or bilinear in (ω_z, θ̇), so only α_z and a_W enter, and
//! their coefficients do not depend on θ to first order because they multiply inputs that are
//! zero at the operating point; M(θ)θ̈ contributes M(θ_rest) δθ̈ since θ̈ = 0 there.
//!
//! | input (`Input::name`)     | unit   | column of G (exact, from the dynamics with unit inputs) |
//! |---------------------------|--------|----------------------------------------------------------|
//! | `base.angular_acceleration` | rad/s² | τ_base at α_z = 1: −ID(θ_rest, 0, 0; ω = 0, α = 1, a = 0) = −M[:, 1] |
//! | `base.acceleration_x`, `_y` | m/s²   | τ_base at a_W = e_x, e_y: −ID(θ_rest, 0, 0; 0, 0, a_W)      |
//! | `load.force_x`, `_y`        | N      | τ_load = J_Eᵀ F at F = e_x, e_y                             |
//! | `load.moment`               | N·m    | τ_load = M_z·1 at M_z = 1                                   |
//!
//! The columns are computed by [`crate::dynamics::rnea`] and [`crate::dynamics::load_torque`]
//! with those unit inputs, not by finite differences (a test checks them against finite
//! differences of [`crate::forward`]). The outputs are `theta{i}` (δθᵢ, rad) and `ender_dx`,
//! `ender_dy` (the ender's displacement from its rest position in the base frame, m, through the
//! ender Jacobian J_E at rest).
//!
//! # Joint drives
//!
//! A PD drive (`[joint.drive] model = "pd"`) adds its gains to the joint: K gets k_p, C gets
//! k_d (the unsaturated law; τ_ref's feed-forward and the reference are inputs that are not
//! modelled). A torque table is an open-loop input and adds nothing. The operating point stays
//! θ_rest: with a drive whose target differs from θ_rest the arm's equilibrium is elsewhere, and
//! the model is its tangent at rest, not about that equilibrium.
//!
//! # Friction
//!
//! Each joint's friction law f(θ̇) enters as the viscous coefficient cᵢ chosen by the
//! [`Linearization`] rule: its exact slope at zero rate (`tangent`, the default), its viscous
//! part alone (`viscous`), or its describing function at a joint-rate amplitude (`equivalent`,
//! see [`crate::describing`]).
//!
//! LuGre friction at rest, to first order in (δθ, θ̇, z): ż = θ̇ (the term σ₀|θ̇|z/g is of second
//! order), f = σ₀ z + (σ₁ + σ₂) θ̇. With z(0) = δθ(0) (both 0 at rest), z = δθ at all times, so
//! under `tangent` the bristles are a spring σ₀ in parallel with the joint's (K gets σ₀) and a
//! damper σ₁ + σ₂ (C): the sticking joint of pre-sliding. `viscous` keeps σ₂ alone and
//! `equivalent` the describing function of the sliding curve g(v)·sign(v) + σ₂v; neither has
//! the bristle spring.
//!
//! # Two-mass joints
//!
//! A joint with a motor (`[joint.motor]`) adds its motor angle θ_m as a coordinate after the
//! joint angles (states `theta_m{i}`, `theta_m{i}_dot`): M gets J_m on the diagonal, the spring
//! kᵢ couples θᵢ and θ_m,i (K = [[k, −k], [−k, k]] on the pair), the link keeps its friction,
//! the motor its own and the drive's gains (`joint_blocks`). On a free base the motor angles are
//! elastic coordinates beside θ (`linearize/free.rs`).

mod free;

use nalgebra::{Complex, DMatrix, DVector};
use thiserror::Error;

use crate::base::BaseState;
use crate::capture::attach;
use crate::data::Data;
use crate::model::{Link, Model};

/// How a friction law becomes a viscous coefficient in the linear model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Linearization {
    /// The law's exact slope df/dv at v = 0 ([`crate::Friction::slope_at_rest`]): the first-order
    /// expansion, valid for joint rates well below the law's smoothing scale.
    Tangent,
    /// The viscous coefficient B_v alone ([`crate::Friction::viscous_coefficient`]): Coulomb and
    /// Stribeck parts dropped.
    Viscous,
    /// The describing function N(a) at joint-rate amplitude `amplitude` (rad/s, > 0)
    /// ([`crate::Friction::describing_function`]): the damping of the same energy per cycle.
    Equivalent {
        /// Joint-rate amplitude a (rad/s).
        amplitude: f64,
    },
}

impl Linearization {
    /// Every rule's name, as the command line spells it.
    pub const NAMES: [&'static str; 3] = ["tangent", "viscous", "equivalent"];

    /// The rule's name.
    pub fn name(&self) -> &'static str {
        match self {
            Linearization::Tangent => "tangent",
            Linearization::Viscous => "viscous",
            Linearization::Equivalent { .. } => "equivalent",
        }
    }

    /// The rule named `name`; `amplitude` (rad/s) is required by `equivalent` and refused by the
    /// others.
    pub fn from_name(name: &str, amplitude: Option<f64>) -> Result<Linearization, LinearizeError> {
        let rule = match (name, amplitude) {
            ("tangent", None) => Linearization::Tangent,
            ("viscous", None) => Linearization::Viscous,
            ("equivalent", Some(a)) => Linearization::Equivalent { amplitude: a },
            ("equivalent", None) => return Err(LinearizeError::MissingAmplitude),
            ("tangent" | "viscous", Some(_)) => {
                return Err(LinearizeError::UnexpectedAmplitude { rule: name.into() });
            }
            _ => {
                return Err(LinearizeError::UnknownRule { name: name.into() });
            }
        };
        rule.validate()?;
        Ok(rule)
    }

    /// Check the amplitude of `equivalent` (positive and finite).
    pub fn validate(&self) -> Result<(), LinearizeError> {
        match *self {
            Linearization::Equivalent { amplitude }
                if !(amplitude.is_finite() && amplitude > 0.0) =>
            {
                Err(LinearizeError::InvalidAmplitude { value: amplitude })
            }
            _ => Ok(()),
        }
    }

    /// The amplitude of `equivalent` (rad/s), `None` for the other rules.
    pub fn amplitude(&self) -> Option<f64> {
        match *self {
            Linearization::Equivalent { amplitude } => Some(amplitude),
            _ => None,
        }
    }

    /// The damping (N·m·s/rad) of `joint` (without a motor) in the linear model: its friction
    /// law's viscous coefficient by this rule plus its PD drive's k_d.
    pub fn joint_damping(&self, joint: &crate::Joint) -> f64 {
        self.damping(&joint.friction) + joint.drive.as_ref().map_or(0.0, |d| d.gains().1)
    }

    /// The stiffness (N·m/rad) this rule gives `law`: LuGre's bristle stiffness σ₀ under
    /// `tangent` (pre-sliding: at rest ż = θ̇, so z follows the joint angle), 0 otherwise (the
    /// `viscous` and `equivalent` rules describe a sliding joint).
    pub fn stiffness(&self, law: &crate::Friction) -> f64 {
        match self {
            Linearization::Tangent => law.stiffness_at_rest(),
            _ => 0.0,
        }
    }

    /// The viscous coefficient (N·m·s/rad) this rule gives `law`.
    pub fn damping(&self, law: &crate::Friction) -> f64 {
        match *self {
            Linearization::Tangent => law.slope_at_rest(),
            Linearization::Viscous => law.viscous_coefficient(),
            Linearization::Equivalent { amplitude } => law.describing_function(amplitude),
        }
    }
}

/// Which arm is linearized.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Attached {
    /// The arm as the scenario gives it.
    Bare,
    /// The arm with every capture's target merged into its last link.
    Captured,
}

/// An input channel of the linear model (acceleration level).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// α_z (rad/s²).
    BaseAngularAcceleration,
    /// a_W,x (m/s²).
    BaseAccelerationX,
    /// a_W,y (m/s²).
    BaseAccelerationY,
    /// F_x at the ender, world (N).
    LoadForceX,
    /// F_y at the ender, world (N).
    LoadForceY,
    /// M_z at the ender (N·m).
    LoadMoment,
    /// F_x on a free base's centre of mass, world (N).
    BaseForceX,
    /// F_y on a free base's centre of mass, world (N).
    BaseForceY,
    /// A torque on a free base (N·m).
    BaseTorque,
}

impl Input {
    /// The inputs of a prescribed base, in the order of the columns of B.
    pub const ALL: [Input; 6] = [
        Input::BaseAngularAcceleration,
        Input::BaseAccelerationX,
        Input::BaseAccelerationY,
        Input::LoadForceX,
        Input::LoadForceY,
        Input::LoadMoment,
    ];

    /// The inputs of a free base, in the order of the columns of B
    /// (`linearize/free.rs`).
    pub const FREE: [Input; 6] = [
        Input::BaseForceX,
        Input::BaseForceY,
        Input::BaseTorque,
        Input::LoadForceX,
        Input::LoadForceY,
        Input::LoadMoment,
    ];

    /// The input's name.
    pub fn name(self) -> &'static str {
        match self {
            Input::BaseAngularAcceleration => "base.angular_acceleration",
            Input::BaseAccelerationX => "base.acceleration_x",
            Input::BaseAccelerationY => "base.acceleration_y",
            Input::LoadForceX => "load.force_x",
            Input::LoadForceY => "load.force_y",
            Input::LoadMoment => "load.moment",
            Input::BaseForceX => "base.force_x",
            Input::BaseForceY => "base.force_y",
            Input::BaseTorque => "base.torque",
        }
    }

    /// The input's unit.
    pub fn unit(self) -> &'static str {
        match self {
            Input::BaseAngularAcceleration => "rad/s²",
            Input::BaseAccelerationX | Input::BaseAccelerationY => "m/s²",
            Input::LoadForceX | Input::LoadForceY | Input::BaseForceX | Input::BaseForceY => "N",
            Input::LoadMoment | Input::BaseTorque => "N·m",
        }
    }

    /// The input named `name` (of either kind of base).
    pub fn from_name(name: &str) -> Option<Input> {
        Input::ALL
            .into_iter()
            .chain(Input::FREE)
            .find(|i| i.name() == name)
    }
}

/// A linearization could not be made.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LinearizeError {
    #[error(
        "the mass matrix at the rest angles is not positive definite (a link without mass or inertia about its joint)"
    )]
    SingularMassMatrix,
    #[error("--amplitude must be a positive, finite joint rate (rad/s), got {value}")]
    InvalidAmplitude { value: f64 },
    #[error(
        "the `equivalent` linearization needs --amplitude RAD_PER_S (the joint-rate amplitude of its describing function)"
    )]
    MissingAmplitude,
    #[error("--amplitude applies only to `--linearization equivalent`, not `{rule}`")]
    UnexpectedAmplitude { rule: String },
    #[error("unknown linearization `{name}`; expected one of tangent, viscous, equivalent")]
    UnknownRule { name: String },
    #[error("the scenario has no capture, so there is no captured arm to linearize")]
    NoCapture,
}

/// The linear model ẋ = A x + B u, y = C x + D u (module docs), with the matrices it is built
/// from.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// The friction rule used.
    pub linearization: Linearization,
    /// Names of the 2n states: the coordinates `theta{i}` (θᵢ − θ_rest,i, rad) — for a free base
    /// with attitude control `base_angle` (θ₀ − θ*, rad) first, then `theta_m{i}` (θ_m,i −
    /// θ_rest,i) of the joints with a motor — then their rates (`base_rate`, `theta{i}_dot`,
    /// `theta_m{i}_dot`). n = N + motors for a prescribed base.
    pub state: Vec<String>,
    /// The inputs, in column order of B and D ([`Input::ALL`], or [`Input::FREE`] for a free base).
    pub inputs: Vec<Input>,
    /// Names of the outputs: `theta{i}`, `ender_dx`, `ender_dy` (rad, m); a free base with
    /// attitude control also `base_angle` first.
    pub outputs: Vec<String>,
    /// A (2n×2n).
    pub a: DMatrix<f64>,
    /// B (2n×6).
    pub b: DMatrix<f64>,
    /// C (outputs × 2n).
    pub c: DMatrix<f64>,
    /// D (outputs × 6), zero.
    pub d: DMatrix<f64>,
    /// The mass matrix of the coordinates (n×n): M(θ_rest) (kg·m²); for a free base the
    /// reduced M_red with the rigid coordinates eliminated (`linearize/free.rs`).
    pub mass: DMatrix<f64>,
    /// K (n×n, N·m/rad).
    pub stiffness: DMatrix<f64>,
    /// The friction's viscous coefficients (and the attitude controller's k_d) as a diagonal
    /// matrix (n×n, N·m·s/rad).
    pub damping: DMatrix<f64>,
    /// G: generalized forces of the unit inputs (n×6, N·m per input unit; reduced for a free
    /// base).
    pub input_forces: DMatrix<f64>,
    /// A free base's rigid-body modes (0 Hz), eliminated from the model through their momentum
    /// (`linearize/free.rs`); empty for a prescribed base.
    pub rigid_modes: Vec<RigidMode>,
}

/// A rigid-body mode of a free base: a motion of the whole system that no spring resists.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidMode {
    /// `translation_x`, `translation_y` or `rotation`.
    pub name: &'static str,
    /// The motion in generalized coordinates (x_O, y_O, θ₀, θ₁ … θ_N, then the motor angles
    /// θ_m of the joints with a motor) (m, rad per unit), of unit length: a translation moves O
    /// alone; the rotation turns the rigid system about its centre of mass (neither turns a
    /// joint or a motor).
    pub shape: Vec<f64>,
}

/// The stiffness (N·m/rad) of `joint` (without a motor) in the linear model by `rule`: its
/// spring's k plus its PD drive's k_p plus LuGre's σ₀ under `tangent`.
pub fn joint_stiffness(joint: &crate::Joint, rule: Linearization) -> f64 {
    joint.stiffness
        + joint.drive.as_ref().map_or(0.0, |d| d.gains().0)
        + rule.stiffness(&joint.friction)
}

/// The links of the chosen arm (targets merged for [`Attached::Captured`]).
pub fn links_of(model: &Model, attached: Attached) -> Result<Vec<Link>, LinearizeError> {
    let mut links = model.links.clone();
    if attached == Attached::Captured {
        if model.captures.is_empty() {
            return Err(LinearizeError::NoCapture);
        }
        let last = links.len() - 1;
        for c in &model.captures {
            links[last] = attach(&links[last], c);
        }
    }
    Ok(links)
}

/// The rest angles θ_rest (rad).
pub fn rest_angles(model: &Model) -> Vec<f64> {
    model.joints.iter().map(|j| j.rest_angle).collect()
}

/// A workspace at the operating point: kinematics and M at θ_rest, θ̇ = 0, base at rest.
pub(crate) fn rest_data(model: &Model, links: &[Link], rest: &[f64]) -> Data {
    let mut d = Data::new(model);
    d.bodies.copy_from_slice(links);
    d.q.copy_from_slice(rest);
    d.v.fill(0.0);
    crate::dynamics::kinematics(model, &mut d);
    crate::dynamics::mass_matrix(model, &mut d);
    d
}

/// G (N×6): the generalized force of each unit input at the operating point in `d`.
fn input_forces(model: &Model, d: &mut Data) -> DMatrix<f64> {
    let n = d.n;
    let mut g = DMatrix::zeros(n, Input::ALL.len());
    for (col, input) in Input::ALL.into_iter().enumerate() {
        let tau: Vec<f64> = match input {
            // τ_base = −ID(θ, 0, 0; ω = 0, α, a_W), linear in (α, a_W)
            Input::BaseAngularAcceleration
            | Input::BaseAccelerationX
            | Input::BaseAccelerationY => {
                let (alpha, accel_w) = match input {
                    Input::BaseAngularAcceleration => (1.0, [0.0, 0.0]),
                    Input::BaseAccelerationX => (0.0, [1.0, 0.0]),
                    _ => (0.0, [0.0, 1.0]),
                };
                d.base = BaseState {
                    alpha,
                    accel_w,
                    ..BaseState::default()
                };
                d.a.fill(0.0);
                crate::dynamics::rnea(model, d);
                d.tau_inverse.iter().map(|t| -t).collect()
            }
            // τ_load = J_Eᵀ F + M_z·1
            Input::LoadForceX | Input::LoadForceY | Input::LoadMoment => {
                (d.force_w, d.moment) = match input {
                    Input::LoadForceX => ([1.0, 0.0], 0.0),
                    Input::LoadForceY => ([0.0, 1.0], 0.0),
                    _ => ([0.0, 0.0], 1.0),
                };
                crate::dynamics::load_torque(model, d);
                d.tau_load.clone()
            }
            // a free base's inputs (linearize/free.rs): not among Input::ALL
            Input::BaseForceX | Input::BaseForceY | Input::BaseTorque => vec![0.0; n],
        };
        for i in 0..n {
            g[(i, col)] = tau[i];
        }
    }
    (d.force_w, d.moment) = ([0.0; 2], 0.0);
    d.base = BaseState::default();
    g
}

/// Linearize `model`'s arm (bare or with its targets) about rest, friction by `rule`.
pub fn linearize(
    model: &Model,
    rule: Linearization,
    attached: Attached,
) -> Result<LinearModel, LinearizeError> {
    rule.validate()?;
    if model.is_free() {
        return free::linearize(model, rule, attached);
    }
    let links = links_of(model, attached)?;
    let n = links.len();
    let rest = rest_angles(model);
    let mut d = rest_data(model, &links, &rest);
    // the coordinates: θ, then the motor angles θ_m of the joints with a motor
    let motors = motor_joints(model);
    let nc = n + motors.len();
    let (mass, stiffness, damping) = second_order(model, rule, &d.mass_matrix, &motors);
    let g_links = input_forces(model, &mut d);
    let mut g = DMatrix::zeros(nc, Input::ALL.len());
    g.view_mut((0, 0), (n, Input::ALL.len()))
        .copy_from(&g_links);
    // M⁻¹ [K, C, G] by Cholesky
    let chol = mass
        .clone()
        .cholesky()
        .ok_or(LinearizeError::SingularMassMatrix)?;
    let (mk, mc, mg) = (chol.solve(&stiffness), chol.solve(&damping), chol.solve(&g));
    // A = [[0, I], [−M⁻¹K, −M⁻¹C]],  B = [[0], [M⁻¹G]]
    let mut a = DMatrix::zeros(2 * nc, 2 * nc);
    a.view_mut((0, nc), (nc, nc)).fill_with_identity();
    a.view_mut((nc, 0), (nc, nc)).copy_from(&(-mk));
    a.view_mut((nc, nc), (nc, nc)).copy_from(&(-mc));
    let mut b = DMatrix::zeros(2 * nc, Input::ALL.len());
    b.view_mut((nc, 0), (nc, Input::ALL.len())).copy_from(&mg);
    // y = (δθ, J_E δθ): base-frame ender Jacobian at rest (world = base at θ₀ = 0)
    let mut jac = vec![0.0; 2 * n];
    crate::kinematics::ender_jacobian_world(&d, &mut jac);
    let mut c = DMatrix::zeros(n + 2, 2 * nc);
    c.view_mut((0, 0), (n, n)).fill_with_identity();
    for j in 0..n {
        c[(n, j)] = jac[j];
        c[(n + 1, j)] = jac[n + j];
    }
    let names = (1..=n).map(|i| format!("theta{i}"));
    let coordinates: Vec<String> = names
        .clone()
        .chain(motors.iter().map(|i| format!("theta_m{}", i + 1)))
        .collect();
    Ok(LinearModel {
        linearization: rule,
        state: coordinates
            .iter()
            .cloned()
            .chain(coordinates.iter().map(|c| format!("{c}_dot")))
            .collect(),
        inputs: Input::ALL.to_vec(),
        outputs: names
            .chain(["ender_dx".to_string(), "ender_dy".to_string()])
            .collect(),
        a,
        b,
        d: DMatrix::zeros(n + 2, Input::ALL.len()),
        c,
        mass,
        stiffness,
        damping,
        input_forces: g,
        rigid_modes: Vec::new(),
    })
}

/// M, K, C of the coordinates (θ, θ_m of the joints `motors`) at rest, from the links' mass
/// matrix `m_links` (N×N, row-major):
///
/// ```text
/// M = [[M(θ_rest), 0], [0, diag J_m]]
/// K = [[K_θ, −K_m], [−K_mᵀ, K_mm]]   C = [[C_θ, 0], [0, C_mm]]
/// ```
///
/// K and C are [`joint_blocks`].
fn second_order(
    model: &Model,
    rule: Linearization,
    m_links: &[f64],
    motors: &[usize],
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = model.n();
    let (inertias, stiffness, damping) = joint_blocks(model, rule, motors);
    let mut mass = DMatrix::from_diagonal(&DVector::from_iterator(
        n + motors.len(),
        std::iter::repeat_n(0.0, n).chain(inertias),
    ));
    mass.view_mut((0, 0), (n, n))
        .copy_from(&DMatrix::from_row_slice(n, n, m_links));
    (mass, stiffness, damping)
}

/// The motors' inertias J_m and the joints' K and C on the coordinates (θ, θ_m of the joints
/// `motors`, in that order; N + `motors.len()` square).
///
/// At a joint without a motor K_θ,ii = kᵢ + k_p,i + σ₀,ᵢ (the spring, a PD drive, LuGre's
/// bristles under the `tangent` rule) and C_θ,ii = its friction's coefficient by the rule plus
/// k_d,i. At a joint with one, the spring kᵢ couples θᵢ and θ_m,i (K_m,ii = kᵢ), the link keeps
/// its friction (K_θ,ii = kᵢ + σ₀,ᵢ) and the motor takes the drive and its own friction
/// (K_mm = kᵢ + k_p,i + σ₀,m, C_mm = f_m's coefficient + k_d,i). Neither depends on the base:
/// the joint forces act between relative angles.
pub(crate) fn joint_blocks(
    model: &Model,
    rule: Linearization,
    motors: &[usize],
) -> (Vec<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = model.n();
    let nc = n + motors.len();
    let mut inertias = vec![0.0; motors.len()];
    let mut stiffness = DMatrix::zeros(nc, nc);
    let mut damping = DMatrix::zeros(nc, nc);
    for (i, j) in model.joints.iter().enumerate() {
        let (kp, kd) = j.drive.as_ref().map_or((0.0, 0.0), |d| d.gains());
        let friction = (rule.stiffness(&j.friction), rule.damping(&j.friction));
        let motor = j.motor.as_ref().zip(motors.iter().position(|&m| m == i));
        match motor {
            None => {
                stiffness[(i, i)] = j.stiffness + kp + friction.0;
                damping[(i, i)] = friction.1 + kd;
            }
            Some((motor, k)) => {
                let (m, mf) = (n + k, &motor.friction);
                inertias[k] = motor.inertia;
                stiffness[(i, i)] = j.stiffness + friction.0;
                stiffness[(i, m)] = -j.stiffness;
                stiffness[(m, i)] = -j.stiffness;
                stiffness[(m, m)] = j.stiffness + kp + rule.stiffness(mf);
                damping[(i, i)] = friction.1;
                damping[(m, m)] = rule.damping(mf) + kd;
            }
        }
    }
    (inertias, stiffness, damping)
}

/// The joints that have a motor, in joint order (their θ_m follow the joint angles among the
/// linear model's coordinates).
pub(crate) fn motor_joints(model: &Model) -> Vec<usize> {
    (0..model.n())
        .filter(|&i| model.joints[i].motor.is_some())
        .collect()
}

/// A frequency-response input: one of the model's inputs, or the base rotation rate ω_z, which
/// acts through its derivative α_z = jΩ·ω_z.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrfInput {
    /// `base.rotation_rate` (rad/s): H = jΩ·H_α.
    BaseRotationRate,
    /// An acceleration-level input of the linear model.
    Input(Input),
}

impl FrfInput {
    /// Every frequency-response input's name of a prescribed base (a free base's:
    /// [`LinearModel::frf_inputs`]).
    pub fn names() -> Vec<&'static str> {
        std::iter::once("base.rotation_rate")
            .chain(Input::ALL.map(Input::name))
            .collect()
    }

    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            FrfInput::BaseRotationRate => "base.rotation_rate",
            FrfInput::Input(i) => i.name(),
        }
    }

    /// The unit.
    pub fn unit(self) -> &'static str {
        match self {
            FrfInput::BaseRotationRate => "rad/s",
            FrfInput::Input(i) => i.unit(),
        }
    }

    /// The input named `name`.
    pub fn from_name(name: &str) -> Option<FrfInput> {
        if name == "base.rotation_rate" {
            Some(FrfInput::BaseRotationRate)
        } else {
            Input::from_name(name).map(FrfInput::Input)
        }
    }
}

impl LinearModel {
    /// The frequency-response inputs of this model: `base.rotation_rate` and the inputs of a
    /// prescribed base, or a free base's inputs ([`Input::FREE`]).
    pub fn frf_inputs(&self) -> Vec<FrfInput> {
        let rate = self
            .inputs
            .contains(&Input::BaseAngularAcceleration)
            .then_some(FrfInput::BaseRotationRate);
        rate.into_iter()
            .chain(self.inputs.iter().map(|&i| FrfInput::Input(i)))
            .collect()
    }

    /// The frequency-response input called `name`, if this model has it.
    pub fn frf_input(&self, name: &str) -> Option<FrfInput> {
        self.frf_inputs().into_iter().find(|i| i.name() == name)
    }

    /// The row of output `name` in C and D.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|o| o == name)
    }

    /// H(jΩ) = C (jΩ I − A)⁻¹ B + D from `input` to output row `output` at each frequency in
    /// `frequencies_hz` (Ω = 2π f); for [`FrfInput::BaseRotationRate`], jΩ·H_α.
    pub fn frequency_response(
        &self,
        input: FrfInput,
        output: usize,
        frequencies_hz: &[f64],
    ) -> Vec<Complex<f64>> {
        let (col, through_rate) = match input {
            FrfInput::BaseRotationRate => (0, true),
            FrfInput::Input(i) => (self.inputs.iter().position(|x| *x == i).unwrap_or(0), false),
        };
        let m = self.a.nrows();
        let a = self.a.map(|x| Complex::new(x, 0.0));
        let b = DVector::from_iterator(m, self.b.column(col).iter().map(|&x| Complex::new(x, 0.0)));
        frequencies_hz
            .iter()
            .map(|&f| {
                let jw = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
                // (jΩ I − A) z = B
                let lhs = DMatrix::from_fn(
                    m,
                    m,
                    |i, j| {
                        if i == j { jw - a[(i, j)] } else { -a[(i, j)] }
                    },
                );
                let z = lhs
                    .lu()
                    .solve(&b)
                    .unwrap_or_else(|| DVector::from_element(m, Complex::new(f64::NAN, f64::NAN)));
                let mut h: Complex<f64> = (0..m).map(|k| z[k] * self.c[(output, k)]).sum();
                h += self.d[(output, col)];
                if through_rate { jw * h } else { h }
            })
            .collect()
    }
}
