//! Modal analysis of the linear model about rest ([`crate::linearize`]).
//!
//! # Undamped modes
//!
//! K φ = ω² M φ, a symmetric-definite problem solved through the Cholesky factor M = L Lᵀ:
//! (L⁻¹ K L⁻ᵀ) ψ = ω² ψ, φ = L⁻ᵀ ψ, so the φ are M-orthonormal. `frequency_hz` = ω/2π.
//!
//! # Poles
//!
//! The 2N eigenvalues λ of A = [[0, I], [−M⁻¹K, −M⁻¹C]] (rad/s), i.e. the roots of
//! det(λ² M + λ C + K) = 0. The eigenvector of λ is (z, λz) with z the null vector of
//! Q(λ) = λ² M + λ C + K, taken as the right singular vector of Q(λ)'s smallest singular value.
//!
//! # Pairing poles with modes (by eigenvector)
//!
//! Each pole's z is expanded in the undamped modes: z = Σ_k q_k φ_k with q_k = φ_kᵀ M z, and
//! w_k = |q_k|² / Σ_j |q_j|² is the share of mode k in the pole's motion (Σ_k w_k = 1). Poles are
//! assigned to modes greedily by decreasing share, two per mode: a complex pair (λ, λ̄, whose
//! z are conjugate and share their w) takes a mode alone; a real pole takes one of a mode's two
//! places, and only while enough empty modes remain for the complex pairs still unassigned, so
//! the assignment always completes. With proportional damping (C = αM + βK) every z is exactly
//! one φ_k (w_k = 1), and the pairing is exact; otherwise each pole goes to the mode it moves
//! most. Sorting poles by |λ| and matching them to ω in order is *not* used: with
//! non-proportional damping |λ| ≠ ω, and an overdamped mode's two real poles straddle ω.
//!
//! # Damped frequency and damping ratio of a mode, from its poles
//!
//! | poles                  | `damped_frequency_hz` | `damping_ratio`                    |
//! |------------------------|-----------------------|------------------------------------|
//! | a complex pair λ, λ̄    | \|Im λ\|/2π           | −Re λ/\|λ\|  (< 1)                  |
//! | two real λ₁, λ₂ < 0    | 0                     | (\|λ₁\| + \|λ₂\|)/(2√(λ₁λ₂))  (≥ 1) |
//!
//! For a mode with a single degree of freedom (λ = −ζω ± ω√(ζ²−1)) both rows give ζ; it is never
//! clamped, so an overdamped mode reports ζ > 1. A real pole at 0 (a joint without stiffness)
//! gives ζ = ∞ (`null` in JSON). Since |Im λ| ≤ |λ|, f_d ≤ |λ|/2π always.

use nalgebra::{Complex, DMatrix, DVector};

use crate::linearize::{
    Attached, LinearModel, Linearization, LinearizeError, RigidMode, linearize,
};
use crate::model::Model;

/// One mode of vibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Undamped natural frequency ω/2π (Hz), from K φ = ω² M φ.
    pub frequency_hz: f64,
    /// Damped frequency |Im λ|/2π of its poles (Hz); 0 for a mode with two real poles.
    pub damped_frequency_hz: f64,
    /// Damping ratio from its poles (module docs); > 1 for an overdamped mode.
    pub damping_ratio: f64,
    /// Undamped mode shape in joint space, normalized to unit length with its largest entry
    /// positive (rad per unit modal coordinate).
    pub shape: Vec<f64>,
    /// Its two poles (rad/s): a complex pair (upper first) or two real ones (slower first).
    pub poles: [Complex<f64>; 2],
}

/// The modal analysis of one linear model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalAnalysis {
    /// All 2N eigenvalues of A (rad/s), sorted by |λ| (then by Im λ, positive first).
    pub poles: Vec<Complex<f64>>,
    /// The modes, by increasing undamped frequency (for a free base: the flexible modes).
    pub modes: Vec<Mode>,
    /// A free base's rigid-body modes (0 Hz, the free base's linear model (`linearize/free.rs`)); empty for a prescribed base.
    pub rigid_modes: Vec<RigidMode>,
    /// The coordinates of the modes' shapes (`theta{i}`; a free base with attitude control
    /// `base_angle` first).
    pub coordinates: Vec<String>,
}

/// Modal analysis of `model`'s arm (bare or with its targets) with friction by `rule`.
pub fn modal_analysis(
    model: &Model,
    rule: Linearization,
    attached: Attached,
) -> Result<ModalAnalysis, LinearizeError> {
    Ok(analyze(&linearize(model, rule, attached)?))
}

/// Modes of the model's arm as given, about its rest angles, with the `tangent` rule (for a free
/// base: its flexible modes; the rigid-body modes are in [`modal_analysis`]'s result).
pub fn modes(model: &Model) -> Result<Vec<Mode>, LinearizeError> {
    Ok(modal_analysis(model, Linearization::Tangent, Attached::Bare)?.modes)
}

/// Modes with every capture's target attached, `tangent` rule; `None` without a capture.
pub fn modes_captured(model: &Model) -> Result<Option<Vec<Mode>>, LinearizeError> {
    if model.captures.is_empty() {
        return Ok(None);
    }
    Ok(Some(
        modal_analysis(model, Linearization::Tangent, Attached::Captured)?.modes,
    ))
}

/// Undamped modes (ω rad/s, M-orthonormal φ), by increasing ω.
fn undamped(lin: &LinearModel) -> Vec<(f64, DVector<f64>)> {
    let n = lin.mass.nrows();
    // L⁻¹ K L⁻ᵀ ψ = ω² ψ ;  φ = L⁻ᵀ ψ (the linearization checked that M is SPD)
    let l = match lin.mass.clone().cholesky() {
        Some(c) => c.l(),
        None => return Vec::new(),
    };
    let linv = l
        .solve_lower_triangular(&DMatrix::identity(n, n))
        .unwrap_or_else(|| DMatrix::identity(n, n));
    let s = &linv * &lin.stiffness * linv.transpose();
    let eig = (0.5 * (&s + s.transpose())).symmetric_eigen();
    let mut out: Vec<(f64, DVector<f64>)> = (0..n)
        .map(|i| {
            let w = eig.eigenvalues[i].max(0.0).sqrt();
            (w, linv.transpose() * eig.eigenvectors.column(i))
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// z with Q(λ) z = 0: the right singular vector of Q(λ)'s smallest singular value.
fn null_vector(lin: &LinearModel, lambda: Complex<f64>) -> DVector<Complex<f64>> {
    let c = |m: &DMatrix<f64>| m.map(|x| Complex::new(x, 0.0));
    let q = c(&lin.mass) * (lambda * lambda) + c(&lin.damping) * lambda + c(&lin.stiffness);
    let svd = q.svd(false, true);
    let k = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(k, _)| k);
    match svd.v_t {
        Some(vt) => vt.row(k).adjoint(),
        None => DVector::zeros(lin.mass.nrows()),
    }
}

/// The share w_k of each undamped mode in z (Σ w = 1).
fn shares(lin: &LinearModel, phis: &[(f64, DVector<f64>)], z: &DVector<Complex<f64>>) -> Vec<f64> {
    let mz = lin.mass.map(|x| Complex::new(x, 0.0)) * z;
    let q2: Vec<f64> = phis
        .iter()
        .map(|(_, phi)| {
            phi.iter()
                .zip(mz.iter())
                .map(|(p, m)| m * *p)
                .sum::<Complex<f64>>()
                .norm_sqr()
        })
        .collect();
    let total: f64 = q2.iter().sum();
    q2.iter()
        .map(|x| if total > 0.0 { x / total } else { 0.0 })
        .collect()
}

/// A group of poles assigned together: a complex pair (by its upper member) or one real pole.
struct Unit {
    pole: Complex<f64>,
    complex: bool,
    shares: Vec<f64>,
}

/// Assign the units to modes (module docs); returns, per mode, its poles.
fn pair(units: &[Unit], n: usize) -> Vec<Vec<Complex<f64>>> {
    let mut slots: Vec<Vec<Complex<f64>>> = vec![Vec::new(); n];
    let mut done = vec![false; units.len()];
    let mut complex_left = units.iter().filter(|u| u.complex).count();
    // candidates (share, unit, mode), strongest first
    let mut cand: Vec<(f64, usize, usize)> = units
        .iter()
        .enumerate()
        .flat_map(|(u, unit)| unit.shares.iter().enumerate().map(move |(k, &w)| (w, u, k)))
        .collect();
    cand.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    for (_, u, k) in cand {
        if done[u] {
            continue;
        }
        let empty = slots.iter().filter(|s| s.is_empty()).count();
        let fits = if units[u].complex {
            slots[k].is_empty()
        } else {
            // a real pole may open an empty mode only if the complex pairs left still fit
            slots[k].len() == 1 || (slots[k].is_empty() && empty > complex_left)
        };
        if !fits {
            continue;
        }
        if units[u].complex {
            slots[k].push(units[u].pole);
            slots[k].push(units[u].pole.conj());
            complex_left -= 1;
        } else {
            slots[k].push(units[u].pole);
        }
        done[u] = true;
    }
    slots
}

/// Damped frequency (Hz) and damping ratio of a mode from its two poles.
fn damped(poles: &[Complex<f64>]) -> (f64, f64) {
    let two_pi = 2.0 * std::f64::consts::PI;
    match poles {
        [p, q] if p.im != 0.0 || q.im != 0.0 => (p.im.abs() / two_pi, -p.re / p.norm()),
        // ζ = (|λ₁| + |λ₂|)/(2√(λ₁λ₂)); λ₁λ₂ = 0 gives ∞
        [p, q] => (
            0.0,
            (p.re.abs() + q.re.abs()) / (2.0 * (p.re * q.re).sqrt()),
        ),
        _ => (f64::NAN, f64::NAN),
    }
}

/// Poles and paired modes of a linear model.
pub fn analyze(lin: &LinearModel) -> ModalAnalysis {
    let n = lin.mass.nrows();
    let mut poles: Vec<Complex<f64>> = lin.a.complex_eigenvalues().iter().copied().collect();
    poles.sort_by(|a, b| a.norm().total_cmp(&b.norm()).then(b.im.total_cmp(&a.im)));
    let phis = undamped(lin);
    let units: Vec<Unit> = poles
        .iter()
        .filter(|p| p.im >= 0.0)
        .map(|&p| {
            let complex = p.im > 0.0;
            let pole = if complex { p } else { Complex::new(p.re, 0.0) };
            Unit {
                pole,
                complex,
                shares: shares(lin, &phis, &null_vector(lin, pole)),
            }
        })
        .collect();
    let slots = pair(&units, n);
    let modes = phis
        .iter()
        .zip(slots)
        .map(|((w, phi), mut ps)| {
            // complex: upper first; real: slower first
            ps.sort_by(|a, b| b.im.total_cmp(&a.im).then(b.re.total_cmp(&a.re)));
            let (fd, zeta) = damped(&ps);
            let norm = phi.norm();
            let big = phi
                .iter()
                .fold(0.0f64, |a, &x| if x.abs() > a.abs() { x } else { a });
            let sign = if big < 0.0 { -1.0 } else { 1.0 };
            let nan = Complex::new(f64::NAN, f64::NAN);
            Mode {
                frequency_hz: w / (2.0 * std::f64::consts::PI),
                damped_frequency_hz: fd,
                damping_ratio: zeta,
                shape: phi.iter().map(|x| sign * x / norm).collect(),
                poles: [
                    ps.first().copied().unwrap_or(nan),
                    ps.get(1).copied().unwrap_or(nan),
                ],
            }
        })
        .collect();
    ModalAnalysis {
        poles,
        modes,
        rigid_modes: lin.rigid_modes.clone(),
        coordinates: lin.state[..n].to_vec(),
    }
}
