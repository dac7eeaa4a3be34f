//! Modal analysis: the arm linearized about a state of rest.
//!
//! About θ = θ* (default: the rest angles) with θ̇ = 0 and the base at rest, the equations of
//! motion linearize to
//!
//! ```text
//! M(θ*) δθ̈ + C δθ̇ + K δθ = 0,    C = diag(f'ᵢ(0)),  K = diag(kᵢ)
//! ```
//!
//! where f'(0) is each friction law's slope at zero rate ([`Friction::slope_at_rest`]): the
//! friction replaced by its tangent viscous damping. (The Coriolis terms are quadratic in θ̇ and
//! vanish at rest.) Undamped modes solve K φ = ω² M φ (a symmetric-definite problem, via the
//! Cholesky factor of M); damped modes are the eigenvalues λ of the first-order state matrix
//! A = [[0, I], [−M⁻¹K, −M⁻¹C]], with damped frequency |Im λ|/2π and damping ratio −Re λ/|λ|.
//! Modes are ordered by undamped frequency; each damped eigenvalue pair is matched to the
//! undamped mode nearest in |λ|.
//!
//! [`Friction::slope_at_rest`]: crate::Friction::slope_at_rest

use nalgebra::{DMatrix, DVector};

use crate::capture::attach;
use crate::model::{Link, Model};

/// One mode of vibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Undamped natural frequency ω/2π (Hz).
    pub frequency_hz: f64,
    /// Damped frequency |Im λ|/2π (Hz); 0 for an overdamped mode.
    pub damped_frequency_hz: f64,
    /// Damping ratio ζ = −Re λ/|λ|.
    pub damping_ratio: f64,
    /// Undamped mode shape in joint space, normalized to unit length with its largest entry
    /// positive (rad per unit modal coordinate).
    pub shape: Vec<f64>,
}

/// The modes of `links` with `model`'s joints, linearized about joint angles `at`.
pub fn modes_of(model: &Model, links: &[Link], at: &[f64]) -> Vec<Mode> {
    let n = links.len();
    let mut d = crate::Data::for_links(links);
    crate::kinematics::update(links, at, 0.0, &mut d);
    crate::inertia::mass_matrix(links, &mut d);
    let m = DMatrix::from_row_slice(n, n, &d.mass_matrix);
    let k = DMatrix::from_diagonal(&DVector::from_iterator(
        n,
        model.joints.iter().map(|j| j.stiffness),
    ));
    let c = DMatrix::from_diagonal(&DVector::from_iterator(
        n,
        model.joints.iter().map(|j| j.friction.slope_at_rest()),
    ));
    // undamped: L⁻¹ K L⁻ᵀ ψ = ω² ψ, φ = L⁻ᵀ ψ
    let l = m.clone().cholesky().expect("M is SPD").l();
    let linv = l.clone().try_inverse().expect("L is invertible");
    let s = &linv * &k * linv.transpose();
    let eig = s.symmetric_eigen();
    let mut undamped: Vec<(f64, Vec<f64>)> = (0..n)
        .map(|i| {
            let w2 = eig.eigenvalues[i].max(0.0);
            let phi = linv.transpose() * eig.eigenvectors.column(i);
            let norm = phi.norm();
            let big = phi
                .iter()
                .fold(0.0f64, |a, &x| if x.abs() > a.abs() { x } else { a });
            let sign = if big < 0.0 { -1.0 } else { 1.0 };
            (w2.sqrt(), phi.iter().map(|x| sign * x / norm).collect())
        })
        .collect();
    undamped.sort_by(|a, b| a.0.total_cmp(&b.0));
    // damped: eigenvalues of A
    let minv = m.try_inverse().expect("M is invertible");
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
    }
    a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * &k));
    a.view_mut((n, n), (n, n)).copy_from(&(-&minv * &c));
    let lambdas = a.complex_eigenvalues();
    let mut pool: Vec<nalgebra::Complex<f64>> = lambdas.iter().copied().collect();
    undamped
        .into_iter()
        .map(|(w, shape)| {
            // the eigenvalue (pair) nearest in magnitude, upper half-plane first
            let best = pool
                .iter()
                .enumerate()
                .min_by(|x, y| {
                    let kx = ((x.1.norm() - w).abs(), x.1.im < 0.0);
                    let ky = ((y.1.norm() - w).abs(), y.1.im < 0.0);
                    kx.partial_cmp(&ky).unwrap_or(std::cmp::Ordering::Equal)
                })
                .map(|(i, _)| i);
            let (damped, zeta) = match best {
                Some(i) => {
                    let lam = pool.remove(i);
                    // drop its conjugate (or the other real root of an overdamped pair)
                    if let Some(j) = pool.iter().position(|z| {
                        (z.re - lam.re).abs() < 1e-9 * lam.norm().max(1.0)
                            && (z.im + lam.im).abs() < 1e-9 * lam.norm().max(1.0)
                            && lam.im != 0.0
                    }) {
                        pool.remove(j);
                    }
                    let mag = lam.norm();
                    (
                        lam.im.abs() / (2.0 * std::f64::consts::PI),
                        if mag > 0.0 { -lam.re / mag } else { 0.0 },
                    )
                }
                None => (0.0, 0.0),
            };
            Mode {
                frequency_hz: w / (2.0 * std::f64::consts::PI),
                damped_frequency_hz: damped,
                damping_ratio: zeta,
                shape,
            }
        })
        .collect()
}

/// Modes of the model's arm as given, about its rest angles.
pub fn modes(model: &Model) -> Vec<Mode> {
    let at: Vec<f64> = model.joints.iter().map(|j| j.rest_angle).collect();
    modes_of(model, &model.links, &at)
}

/// Modes with every capture's target attached to the last link, about the rest angles; `None`
/// when the model has no capture.
pub fn modes_captured(model: &Model) -> Option<Vec<Mode>> {
    if model.captures.is_empty() {
        return None;
    }
    let mut links = model.links.clone();
    let last = links.len() - 1;
    for c in &model.captures {
        links[last] = attach(&links[last], c);
    }
    let at: Vec<f64> = model.joints.iter().map(|j| j.rest_angle).collect();
    Some(modes_of(model, &links, &at))
}
