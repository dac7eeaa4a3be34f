//! The linear model of a free-floating base about rest, with its rigid-body modes taken out.
//!
//! # Operating point
//!
//! θ = θ_rest, every rate zero, O at the origin and the base angle at the attitude target θ*
//! (0 without attitude control), no load; with [`Attached::Captured`] every target merged into
//! the last link first.
//!
//! # Rigid and elastic coordinates
//!
//! Linearized, the free base's equations (`crate::dynamics::free_base`) are
//! M δq̈ + C δq̇ + K δq = G u with q = (x_O, y_O, θ₀, θ, θ_m), M the mass matrix at rest (the
//! free base's D×D one, then J_m on the diagonal for the motor angles θ_m of the joints with
//! `[joint.motor]`), K = blockdiag(0, 0, k_p, K_joints), C = blockdiag(0, 0, k_d, C_joints) with
//! the joints' blocks of the prescribed base ([`crate::linearize`]'s `joint_blocks`: springs,
//! PD drives, friction by the [`Linearization`] rule, the spring coupling θᵢ and θ_m,i). The
//! motor equation J_m θ̈_m = τ_drive − k(θ_m − θ) − f_m(θ̇_m) does not see the base (Spong's
//! reduced model, docs/model.md §5), so the motor rows of M and G are zero but for J_m.
//! The translation (x_O, y_O), and the rotation θ₀ when there is no attitude control, meet no
//! spring and no damper: they are **rigid** coordinates r; the others (θ₀ with attitude
//! control, θ, θ_m) are **elastic** coordinates e. The rigid rows M_rr r̈ + M_re ë = G_r u give r̈ algebraically, and
//! substituting it leaves the exact model of e:
//!
//! ```text
//! M_red ë + C_e ė + K_e e = G_red u
//! M_red = M_ee − M_er M_rr⁻¹ M_re,     G_red = G_e − M_er M_rr⁻¹ G_r
//! ```
//!
//! M_red is the arm's (and the attitude's) inertia with the base free to recoil: it is smaller
//! than the prescribed-base M(θ) (M_er M_rr⁻¹ M_re ⪰ 0), so the flexible modes lie above the
//! prescribed base's and approach them as m_B, I_B → ∞ (tests/free_base_linear.rs). The
//! outputs (θᵢ, `ender_dx`, `ender_dy` in the base frame, and θ₀ when it is elastic) do not
//! depend on r, so the reduced model gives them exactly. The rigid coordinates are reported as
//! [`RigidMode`]s (0 Hz): `translation_x`, `translation_y` (O moves, nothing turns) and, without
//! attitude control, `rotation` (the rigid system turns about its centre of mass).
//!
//! # Inputs (columns of G, at the operating point)
//!
//! | input | unit | G column (x, y, θ₀ rows; joint rows) |
//! |---|---|---|
//! | `base.force_x`, `base.force_y` | N | e_x or e_y; p_CB × e; 0 |
//! | `base.torque` | N·m | 0, 0, 1; 0 |
//! | `load.force_x`, `load.force_y` | N | e; (p_E − O) × e; J_Eᵀ e |
//! | `load.moment` | N·m | 0, 0, 1; 1 |
//!
//! The load columns come from [`crate::dynamics::load_torque`] with unit loads; the base rows
//! of the load are its force and its moment about O (= τ_load,1).

use nalgebra::DMatrix;

use crate::data::Data;
use crate::dynamics::free_base::{self, BASE_DOF};
use crate::linearize::{
    Attached, Input, LinearModel, Linearization, LinearizeError, RigidMode, links_of, rest_angles,
    rest_data,
};
use crate::model::{Link, Model};

/// Linearize a free base's `model` about rest (module docs); for a prescribed base, see
/// [`crate::linearize::linearize`].
pub fn linearize(
    model: &Model,
    rule: Linearization,
    attached: Attached,
) -> Result<LinearModel, LinearizeError> {
    let fb = model
        .free_base
        .as_ref()
        .ok_or(LinearizeError::SingularMassMatrix)?;
    let links = links_of(model, attached)?;
    let n = links.len();
    let dim = n + BASE_DOF;
    let rest = rest_angles(model);
    let angle = fb.attitude.map_or(0.0, |a| a.target);

    // M at rest (D×D), from the free base's stages
    let mut d = rest_data(model, &links, &rest);
    d.base.angle = angle;
    crate::dynamics::kinematics(model, &mut d);
    crate::dynamics::mass_matrix(model, &mut d);
    d.free.com_w = fb.com_from_origin(angle);
    free_base::mass_matrix(model, &mut d);
    // the coordinates (x, y, θ₀, θ, θ_m of the joints with a motor)
    let motors = crate::linearize::motor_joints(model);
    let full = dim + motors.len();
    let (inertias, k_joints, c_joints) = crate::linearize::joint_blocks(model, rule, &motors);
    let mut m_full = DMatrix::zeros(full, full);
    m_full
        .view_mut((0, 0), (dim, dim))
        .copy_from(&DMatrix::from_row_slice(dim, dim, &d.free.mass_matrix));
    for (k, jm) in inertias.into_iter().enumerate() {
        m_full[(dim + k, dim + k)] = jm;
    }

    // K, C: the attitude controller on θ₀, the joints (springs, friction, PD drives, motors)
    let (kp, kd) = fb.attitude.map_or((0.0, 0.0), |a| (a.kp, a.kd));
    let embed = |base: f64, joints: &DMatrix<f64>| {
        let mut m = DMatrix::zeros(full, full);
        m[(2, 2)] = base;
        m.view_mut((BASE_DOF, BASE_DOF), (full - BASE_DOF, full - BASE_DOF))
            .copy_from(joints);
        m
    };
    let (k_full, c_full) = (embed(kp, &k_joints), embed(kd, &c_joints));
    let g = input_matrix(model, &mut d).resize_vertically(full, 0.0);

    // rigid r and elastic e coordinates: the rigid ones eliminated
    let rigid: Vec<usize> = if fb.attitude.is_some() {
        vec![0, 1]
    } else {
        vec![0, 1, 2]
    };
    let r = reduce(&m_full, &g, &rigid, &k_full, &c_full)?;
    let (a, b) = state_space(&r)?;
    let out = outputs(model, &links, &rest, r.elastic.len(), &motors);
    let ni = Input::FREE.len();
    Ok(LinearModel {
        linearization: rule,
        state: out.coordinates.into_iter().chain(out.rates).collect(),
        inputs: Input::FREE.to_vec(),
        d: DMatrix::zeros(out.names.len(), ni),
        outputs: out.names,
        a,
        b,
        c: out.c,
        mass: r.mass,
        stiffness: r.stiffness,
        damping: r.damping,
        input_forces: r.forces,
        rigid_modes: rigid_modes(model, &links, &rest, angle, motors.len()),
    })
}

/// G (D×6): the generalized forces of unit inputs, the columns of [`Input::FREE`]; the load
/// columns from [`crate::dynamics::load_torque`] at the kinematics of `d`.
fn input_matrix(model: &Model, d: &mut Data) -> DMatrix<f64> {
    let n = d.n;
    let dim = n + BASE_DOF;
    let mut g = DMatrix::zeros(dim, Input::FREE.len());
    let p = d.free.com_w;
    for (col, input) in Input::FREE.into_iter().enumerate() {
        let column: Vec<f64> = match input {
            Input::BaseForceX => vec_with(dim, &[(0, 1.0), (2, -p[1])]),
            Input::BaseForceY => vec_with(dim, &[(1, 1.0), (2, p[0])]),
            Input::BaseTorque => vec_with(dim, &[(2, 1.0)]),
            _ => {
                (d.force_w, d.moment) = match input {
                    Input::LoadForceX => ([1.0, 0.0], 0.0),
                    Input::LoadForceY => ([0.0, 1.0], 0.0),
                    _ => ([0.0, 0.0], 1.0),
                };
                crate::dynamics::load_torque(model, d);
                [d.force_w[0], d.force_w[1], d.tau_load[0]]
                    .into_iter()
                    .chain(d.tau_load.iter().copied())
                    .collect()
            }
        };
        for (i, x) in column.into_iter().enumerate() {
            g[(i, col)] = x;
        }
    }
    g
}

/// The equations of the elastic coordinates with the rigid ones eliminated.
struct Reduced {
    /// The elastic coordinates' indices in q.
    elastic: Vec<usize>,
    /// M_red = M_ee − M_er M_rr⁻¹ M_re.
    mass: DMatrix<f64>,
    /// K and C on the elastic coordinates.
    stiffness: DMatrix<f64>,
    damping: DMatrix<f64>,
    /// G_red = G_e − M_er M_rr⁻¹ G_r.
    forces: DMatrix<f64>,
}

/// Eliminate the `rigid` coordinates of M q̈ + C q̇ + K q = G u; their rows and columns of K
/// and C are zero (no spring or damper acts on them).
fn reduce(
    m_full: &DMatrix<f64>,
    g: &DMatrix<f64>,
    rigid: &[usize],
    k: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Result<Reduced, LinearizeError> {
    let elastic: Vec<usize> = (0..m_full.nrows()).filter(|i| !rigid.contains(i)).collect();
    let pick = |m: &DMatrix<f64>, rows: &[usize], cols: &[usize]| {
        DMatrix::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
    };
    let all: Vec<usize> = (0..Input::FREE.len()).collect();
    let m_rr = pick(m_full, rigid, rigid);
    let m_re = pick(m_full, rigid, &elastic);
    let m_ee = pick(m_full, &elastic, &elastic);
    let (g_r, g_e) = (pick(g, rigid, &all), pick(g, &elastic, &all));
    // M_red = M_ee − M_er M_rr⁻¹ M_re, G_red = G_e − M_er M_rr⁻¹ G_r
    let rr = m_rr.cholesky().ok_or(LinearizeError::SingularMassMatrix)?;
    let mass = &m_ee - m_re.transpose() * rr.solve(&m_re);
    let forces = &g_e - m_re.transpose() * rr.solve(&g_r);
    debug_assert!(
        rigid
            .iter()
            .all(|&r| k.row(r).iter().chain(c.row(r).iter()).all(|&x| x == 0.0)),
        "a spring or damper on a rigid coordinate"
    );
    let (stiffness, damping) = (pick(k, &elastic, &elastic), pick(c, &elastic, &elastic));
    Ok(Reduced {
        elastic,
        mass,
        stiffness,
        damping,
        forces,
    })
}

/// A = [[0, I], [−M⁻¹K, −M⁻¹C]],  B = [[0], [M⁻¹G]] of the reduced equations.
fn state_space(r: &Reduced) -> Result<(DMatrix<f64>, DMatrix<f64>), LinearizeError> {
    let ne = r.elastic.len();
    let chol = r
        .mass
        .clone()
        .cholesky()
        .ok_or(LinearizeError::SingularMassMatrix)?;
    let (mk, mc, mg) = (
        chol.solve(&r.stiffness),
        chol.solve(&r.damping),
        chol.solve(&r.forces),
    );
    let ni = Input::FREE.len();
    let mut a = DMatrix::zeros(2 * ne, 2 * ne);
    a.view_mut((0, ne), (ne, ne)).fill_with_identity();
    a.view_mut((ne, 0), (ne, ne)).copy_from(&(-mk));
    a.view_mut((ne, ne), (ne, ne)).copy_from(&(-mc));
    let mut b = DMatrix::zeros(2 * ne, ni);
    b.view_mut((ne, 0), (ne, ni)).copy_from(&mg);
    Ok((a, b))
}

/// The names of the state's coordinates and rates, and the outputs with their matrix C.
struct Outputs {
    coordinates: Vec<String>,
    rates: Vec<String>,
    names: Vec<String>,
    c: DMatrix<f64>,
}

/// y = (θ₀ if elastic, δθ, J_E,base δθ) for `ne` elastic coordinates ((θ₀,) θ, θ_m of the
/// joints `motors`): the ender Jacobian in the base frame (θ₀ = 0).
fn outputs(model: &Model, links: &[Link], rest: &[f64], ne: usize, motors: &[usize]) -> Outputs {
    let n = links.len();
    let mut db = rest_data(model, links, rest);
    crate::dynamics::kinematics(model, &mut db);
    let mut jac = vec![0.0; 2 * n];
    crate::kinematics::ender_jacobian_world(&db, &mut jac);
    let joint0 = ne - n - motors.len();
    let base = (joint0 == 1).then_some(("base_angle", "base_rate"));
    let coordinates: Vec<String> = base
        .map(|b| b.0.to_string())
        .into_iter()
        .chain((1..=n).map(|i| format!("theta{i}")))
        .chain(motors.iter().map(|i| format!("theta_m{}", i + 1)))
        .collect();
    let rates: Vec<String> = base
        .map(|b| b.1.to_string())
        .into_iter()
        .chain(coordinates[joint0..].iter().map(|c| format!("{c}_dot")))
        .collect();
    let names: Vec<String> = coordinates[..joint0 + n]
        .iter()
        .cloned()
        .chain(["ender_dx".to_string(), "ender_dy".to_string()])
        .collect();
    let m = joint0 + n;
    let mut c = DMatrix::zeros(names.len(), 2 * ne);
    c.view_mut((0, 0), (m, m)).fill_with_identity();
    for j in 0..n {
        c[(m, joint0 + j)] = jac[j];
        c[(m + 1, joint0 + j)] = jac[n + j];
    }
    Outputs {
        coordinates,
        rates,
        names,
        c,
    }
}

/// The rigid-body modes at base angle `angle`: O translates; without attitude control the
/// rigid system also turns about its centre of mass. `motors` motor angles follow the joint
/// angles among the coordinates; a rigid mode does not turn them (they are relative angles).
fn rigid_modes(
    model: &Model,
    links: &[Link],
    rest: &[f64],
    angle: f64,
    motors: usize,
) -> Vec<RigidMode> {
    let dim = links.len() + BASE_DOF + motors;
    let (centre, _) = {
        let mut dc = rest_data(model, links, rest);
        dc.base.angle = angle;
        crate::dynamics::kinematics(model, &mut dc);
        crate::momentum::centre_of_mass(model, &dc)
    };
    let mut modes = vec![
        RigidMode {
            name: "translation_x",
            shape: vec_with(dim, &[(0, 1.0)]),
        },
        RigidMode {
            name: "translation_y",
            shape: vec_with(dim, &[(1, 1.0)]),
        },
    ];
    if model
        .free_base
        .as_ref()
        .is_some_and(|fb| fb.attitude.is_none())
    {
        // δO = δθ₀ ẑ × (O − c), O at the origin
        let s = vec_with(dim, &[(0, centre[1]), (1, -centre[0]), (2, 1.0)]);
        let norm = s.iter().map(|x| x * x).sum::<f64>().sqrt();
        modes.push(RigidMode {
            name: "rotation",
            shape: s.iter().map(|x| x / norm).collect(),
        });
    }
    modes
}

/// A vector of length `len`, zero but for `entries` (index, value).
fn vec_with(len: usize, entries: &[(usize, f64)]) -> Vec<f64> {
    let mut v = vec![0.0; len];
    for &(i, x) in entries {
        v[i] = x;
    }
    v
}
