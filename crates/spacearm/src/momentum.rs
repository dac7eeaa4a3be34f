//! Linear and angular momentum of the system, and its centre of mass.
//!
//! Summed body by body, from the kinematics of [`crate::dynamics::kinematics`] and the
//! velocities in [`Data`] (independently of the mass matrix, so that the identity
//! P = M q̇ (base rows) is a check, `tests/free_base.rs`):
//!
//! ```text
//! Ω_k  = ω + Σ_{j≤k} θ̇_j                               (absolute rate of link k)
//! v_Ck = v_O + Σ_{j<k} Ω_j l_j e⊥(φ_j) + Ω_k c_k e⊥(φ_k)
//! P    = Σ m v_C                                         (N·s)
//! L    = Σ [I Ω + m (r_C × v_C)]                         (N·m·s, about the world origin)
//! ```
//!
//! with r_C = r_O + (p_C − O) the world position. The sums run over the links with their
//! captured targets (`d.bodies`) and, for a free base, the base body (v_CB = v_O + ω ẑ × p_CB,
//! angular momentum I_B ω). For a prescribed base the base's own momentum is not modelled
//! (its mass is not part of the model): the sums are those of the arm alone.
//!
//! Without external loads or attitude control, a free base conserves P and L exactly (the
//! joint springs and friction are internal); P = m ċ, so the centre of mass c moves uniformly.

use crate::data::Data;
use crate::model::Model;

/// The momentum of the system (or of the arm, for a prescribed base).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Momentum {
    /// P (N·s), world frame.
    pub linear: [f64; 2],
    /// L_z (N·m·s) about the world origin.
    pub angular: f64,
}

/// The momentum at the state of `d` (base position, velocity and rate in `d.base_position_w`
/// and `d.base`, θ̇ in `d.v`), from the kinematics (stage 2) in `d`.
pub fn momentum(model: &Model, d: &Data) -> Momentum {
    let mut p = [0.0; 2];
    let mut l = 0.0;
    let r_o = d.base_position_w;
    let v_o = d.base.velocity_w;
    // one body: P += m v, L += I Ω + m r × v
    let mut add = |mass: f64, inertia: f64, rate: f64, r: [f64; 2], v: [f64; 2]| {
        p[0] += mass * v[0];
        p[1] += mass * v[1];
        l += inertia * rate + mass * (r[0] * v[1] - r[1] * v[0]);
    };
    if let Some(fb) = &model.free_base {
        let c = fb.com_from_origin(d.base.angle);
        let w = d.base.rate;
        let v = [v_o[0] - w * c[1], v_o[1] + w * c[0]];
        add(fb.mass, fb.inertia, w, [r_o[0] + c[0], r_o[1] + c[1]], v);
    }
    // the links: the velocity of joint k accumulates Ω_j l_j e⊥(φ_j)
    let mut omega = d.base.rate;
    let mut v_joint = v_o;
    for k in 0..d.n {
        omega += d.v[k];
        let (c, s) = (d.cos_w[k], d.sin_w[k]);
        let b = &d.bodies[k];
        let r = [
            r_o[0] + d.joint_w[k][0] + b.com * c,
            r_o[1] + d.joint_w[k][1] + b.com * s,
        ];
        let v = [
            v_joint[0] - omega * b.com * s,
            v_joint[1] + omega * b.com * c,
        ];
        add(b.mass, b.inertia, omega, r, v);
        let len = model.links[k].length;
        v_joint = [v_joint[0] - omega * len * s, v_joint[1] + omega * len * c];
    }
    Momentum {
        linear: p,
        angular: l,
    }
}

/// The centre of mass of the system (world, m) and its total mass (kg), at the state of `d`
/// (the bodies of [`momentum`]).
pub fn centre_of_mass(model: &Model, d: &Data) -> ([f64; 2], f64) {
    let r_o = d.base_position_w;
    let mut m = 0.0;
    let mut s = [0.0; 2];
    if let Some(fb) = &model.free_base {
        let c = fb.com_from_origin(d.base.angle);
        m += fb.mass;
        s[0] += fb.mass * (r_o[0] + c[0]);
        s[1] += fb.mass * (r_o[1] + c[1]);
    }
    for k in 0..d.n {
        let b = &d.bodies[k];
        let r = [
            r_o[0] + d.joint_w[k][0] + b.com * d.cos_w[k],
            r_o[1] + d.joint_w[k][1] + b.com * d.sin_w[k],
        ];
        m += b.mass;
        s[0] += b.mass * r[0];
        s[1] += b.mass * r[1];
    }
    ([s[0] / m, s[1] / m], m)
}

/// A state of the system given by its parts (for [`at_state`] and
/// [`generalized_jacobian_at`]): SI units, world frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SystemState {
    /// r_O, O's position (m).
    pub base_position: [f64; 2],
    /// θ₀ (rad).
    pub base_angle: f64,
    /// v_O (m/s).
    pub base_velocity: [f64; 2],
    /// ω (rad/s).
    pub base_rate: f64,
    /// θ (N, rad).
    pub angles: Vec<f64>,
    /// θ̇ (N, rad/s).
    pub rates: Vec<f64>,
    /// With every capture's target merged into the last link.
    pub captured: bool,
}

/// A state given by its parts does not fit the model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    #[error("`{what}` has {got} values; the arm has {expected} joints")]
    WrongLength {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("`{what}` must be finite")]
    NonFinite { what: &'static str },
    #[error("the generalized Jacobian needs a free-floating base (`[base] free = true`)")]
    NotFree,
}

/// A workspace of `model` at `s`, with the kinematics evaluated.
pub(crate) fn data_at(model: &Model, s: &SystemState) -> Result<Data, StateError> {
    let n = model.n();
    for (what, v) in [("angles", &s.angles), ("rates", &s.rates)] {
        if v.len() != n {
            return Err(StateError::WrongLength {
                what,
                expected: n,
                got: v.len(),
            });
        }
        if !v.iter().all(|x| x.is_finite()) {
            return Err(StateError::NonFinite { what });
        }
    }
    let base = [
        s.base_position[0],
        s.base_position[1],
        s.base_angle,
        s.base_velocity[0],
        s.base_velocity[1],
        s.base_rate,
    ];
    if !base.iter().all(|x| x.is_finite()) {
        return Err(StateError::NonFinite { what: "base state" });
    }
    let mut d = Data::new(model);
    if s.captured {
        let last = n - 1;
        for c in &model.captures {
            d.bodies[last] = crate::capture::attach(&d.bodies[last], c);
        }
    }
    d.base_position_w = s.base_position;
    d.base.angle = s.base_angle;
    d.base.velocity_w = s.base_velocity;
    d.base.rate = s.base_rate;
    d.q.copy_from_slice(&s.angles);
    d.v.copy_from_slice(&s.rates);
    crate::dynamics::kinematics(model, &mut d);
    Ok(d)
}

/// The momentum of the system at the state `s` (see [`momentum`]; for a prescribed base, of
/// the arm moving on a base with that velocity and rate).
pub fn at_state(model: &Model, s: &SystemState) -> Result<Momentum, StateError> {
    Ok(momentum(model, &data_at(model, s)?))
}

/// J* (3×N, row-major: rows v_x, v_y of the ender and Ω_N) of a free base at the base angle and
/// joint angles of `s` (its velocities and position do not enter); see
/// [`crate::dynamics::free_base::generalized_jacobian`].
pub fn generalized_jacobian_at(model: &Model, s: &SystemState) -> Result<Vec<f64>, StateError> {
    let fb = model.free_base.as_ref().ok_or(StateError::NotFree)?;
    let mut d = data_at(model, s)?;
    d.free.com_w = fb.com_from_origin(d.base.angle);
    crate::inertia::mass_matrix(model, &mut d);
    crate::dynamics::free_base::mass_matrix(model, &mut d);
    let mut out = vec![0.0; 3 * d.n];
    crate::dynamics::free_base::generalized_jacobian(&d, &mut out);
    Ok(out)
}
