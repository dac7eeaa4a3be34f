//! Capture of a free-flying target (§2.3, §3.3 Impact 3): the target becomes part of the last link.

use crate::data::Data;
use crate::kinematics;
use crate::linalg;
use crate::model::{Capture, Link};

/// The last link with the target merged in (mass, mass centre and inertia of the composite body).
///
/// The target's centre lies at x_t = l_N + d along the link. With m' = m + m_t:
/// ```text
/// c' = (m c + m_t x_t) / m'
/// I' = I + m (c − c')² + I_t + m_t (x_t − c')²
/// ```
/// The link's length (joint to ender) is unchanged: the ender stays where it was.
pub fn attach(link: &Link, target: &Capture) -> Link {
    let xt = link.length + target.offset;
    let m = link.mass + target.mass;
    let c = (link.mass * link.com + target.mass * xt) / m;
    Link {
        length: link.length,
        com: c,
        mass: m,
        inertia: link.inertia
            + link.mass * (link.com - c).powi(2)
            + target.inertia
            + target.mass * (xt - c).powi(2),
    }
}

/// Result of an impulsive capture.
#[derive(Debug, Clone, PartialEq)]
pub struct CaptureImpulse {
    /// θ̇ just after the capture (rad/s).
    pub rates_after: Vec<f64>,
    /// Linear impulse the target received, world frame (N·s): m_t (v_t⁺ − v_t).
    pub target_impulse: [f64; 2],
}

/// Perfectly plastic capture of a target moving at `target.velocity` (world) and
/// `target.angular_velocity`, at joint rates θ̇⁻ = `d.v`, base state in `d.base`.
///
/// Joint-space momentum is conserved through the impact (spring and friction torques are finite,
/// so they give no impulse; the base, held by the station, takes whatever the joints don't):
///
/// ```text
/// M⁺ θ̇⁺ = M⁻ θ̇⁻ + J_tᵀ m_t (v_t − v_f) + 1·I_t (ω_t − ω)
/// M⁺ = M⁻ + J_tᵀ m_t J_t + 1·I_t·1ᵀ,   v_f = v_O + ω ẑ × p_t
/// ```
///
/// where p_t is the target centre, J_t its Jacobian (world), and v_f the velocity p_t would have if
/// fixed to the base. `d` must hold the kinematics and `d.mass_matrix` of the arm *before* capture,
/// evaluated at this state; `d.bodies` is left unchanged.
pub fn plastic_capture(d: &Data, target: &Capture) -> CaptureImpulse {
    let (n, v) = (d.n, &d.v);
    let vt = target.velocity.unwrap_or([0.0; 2]);
    let xt = d.bodies[n - 1].length + target.offset;
    let pt = kinematics::point_on_last_link_w(d, xt);
    let mut jt = vec![0.0; 2 * n];
    kinematics::point_jacobian_world(d, pt, &mut jt);
    let w = d.base.rate;
    let vf = [
        d.base.velocity_w[0] - w * pt[1],
        d.base.velocity_w[1] + w * pt[0],
    ];
    let dv = [vt[0] - vf[0], vt[1] - vf[1]];
    // rhs = M⁻ θ̇⁻ + J_tᵀ m_t (v_t − v_f) + 1 I_t (ω_t − ω);  M⁺ = M⁻ + m_t J_tᵀ J_t + I_t 1 1ᵀ
    let mut rhs = vec![0.0; n];
    let mut mplus = d.mass_matrix.clone();
    for i in 0..n {
        rhs[i] = (0..n).map(|j| d.mass_matrix[i * n + j] * v[j]).sum::<f64>()
            + target.mass * (jt[i] * dv[0] + jt[n + i] * dv[1])
            + target.inertia * (target.angular_velocity - w);
        for j in 0..n {
            mplus[i * n + j] +=
                target.mass * (jt[i] * jt[j] + jt[n + i] * jt[n + j]) + target.inertia;
        }
    }
    let mut l = vec![0.0; n * n];
    let ok = linalg::cholesky(&mplus, n, &mut l);
    debug_assert!(ok, "M⁺ is a sum of an SPD and PSD matrices");
    linalg::cholesky_solve(&l, n, &mut rhs);
    // target velocity after: v_f + J_t θ̇⁺
    let vt_after = [
        vf[0] + (0..n).map(|j| jt[j] * rhs[j]).sum::<f64>(),
        vf[1] + (0..n).map(|j| jt[n + j] * rhs[j]).sum::<f64>(),
    ];
    CaptureImpulse {
        target_impulse: [
            target.mass * (vt_after[0] - vt[0]),
            target.mass * (vt_after[1] - vt[1]),
        ],
        rates_after: rhs,
    }
}

/// Result of an impulsive capture on a free base.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeCaptureImpulse {
    /// q̇⁺ = (v_O, ω, θ̇) just after the capture (D values: m/s, rad/s).
    pub velocity_after: Vec<f64>,
    /// Linear impulse the target received, world frame (N·s): m_t (v_t⁺ − v_t).
    pub target_impulse: [f64; 2],
}

/// Perfectly plastic capture on a free base: the linear and angular momentum of base, arm and
/// target are conserved through the impact (no external impulse acts; springs, friction,
/// loads and attitude control are finite). In generalized coordinates q = (x_O, y_O, θ₀, θ):
///
/// ```text
/// M⁺ q̇⁺ = M⁻ q̇⁻ + J_tᵀ p_t,     p_t = (m_t v_t, I_t ω_t),     M⁺ = M⁻ + J_tᵀ diag(m_t, m_t, I_t) J_t
/// J_t = rows (v_x, v_y, ω) of the target centre p_t on the last link:
///       x, y columns (1, 0, 0), (0, 1, 0); θ₀ column (ẑ × (p_t − O), 1); joint j (ẑ × (p_t − o_j), 1)
/// ```
///
/// The base rows of J_tᵀ p_t are the target's linear momentum and its angular momentum about O,
/// so the system's momentum jumps by exactly the target's (a test checks it). `d` must hold the
/// state, the kinematics and `d.free.mass_matrix` before the capture; `d.bodies` is unchanged.
pub fn plastic_capture_free(d: &Data, target: &Capture) -> FreeCaptureImpulse {
    let n = d.n;
    let dim = n + crate::base::BASE_DOF;
    let vt = target.velocity.unwrap_or([0.0; 2]);
    let xt = d.bodies[n - 1].length + target.offset;
    let pt = kinematics::point_on_last_link_w(d, xt);
    // J_t (3 × D), row-major
    let mut jt = vec![0.0; 3 * dim];
    jt[0] = 1.0;
    jt[dim + 1] = 1.0;
    jt[2] = -pt[1];
    jt[dim + 2] = pt[0];
    for j in 0..n {
        jt[3 + j] = -(pt[1] - d.joint_w[j][1]);
        jt[dim + 3 + j] = pt[0] - d.joint_w[j][0];
    }
    for c in 2..dim {
        jt[2 * dim + c] = 1.0;
    }
    let mt = [target.mass, target.mass, target.inertia];
    let pt_mom = [
        target.mass * vt[0],
        target.mass * vt[1],
        target.inertia * target.angular_velocity,
    ];
    // rhs = M⁻ q̇⁻ + J_tᵀ p_t ;  M⁺ = M⁻ + J_tᵀ M_t J_t
    let mut qd = vec![0.0; dim];
    d.generalized_velocity(&mut qd);
    let m = &d.free.mass_matrix;
    let mut rhs = vec![0.0; dim];
    let mut mplus = m.clone();
    for i in 0..dim {
        rhs[i] = (0..dim).map(|j| m[i * dim + j] * qd[j]).sum::<f64>()
            + (0..3).map(|r| jt[r * dim + i] * pt_mom[r]).sum::<f64>();
        for j in 0..dim {
            mplus[i * dim + j] += (0..3)
                .map(|r| jt[r * dim + i] * mt[r] * jt[r * dim + j])
                .sum::<f64>();
        }
    }
    let mut l = vec![0.0; dim * dim];
    let ok = linalg::cholesky(&mplus, dim, &mut l);
    debug_assert!(ok, "M⁺ is a sum of an SPD and a PSD matrix");
    linalg::cholesky_solve(&l, dim, &mut rhs);
    // target velocity after: J_t (linear rows) q̇⁺
    let after = |r: usize| (0..dim).map(|j| jt[r * dim + j] * rhs[j]).sum::<f64>();
    FreeCaptureImpulse {
        target_impulse: [
            target.mass * (after(0) - vt[0]),
            target.mass * (after(1) - vt[1]),
        ],
        velocity_after: rhs,
    }
}
