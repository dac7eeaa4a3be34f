//! Levenberg–Marquardt for min ½‖r(x)‖², in Moré's trust-region form (MINPACK's `lmder`).
//!
//! # Method
//! Each outer iteration takes the Jacobian J at x (from the caller: finite differences in
//! parallel, see `fit::jacobian`) and its singular value decomposition J D⁻¹ = U Σ Vᵀ, with
//! Moré's scaling D = diag(dⱼ), dⱼ = the largest ‖Jⱼ‖ (column norm) seen so far (1 for a column
//! that has always been zero). Inner iterations then solve the trust-region problem
//!
//! ```text
//! min ‖r + J p‖  subject to  ‖D p‖ ≤ Δ
//! ```
//!
//! whose solution is p(λ) = −D⁻¹ V diag(σᵢ/(σᵢ² + λ)) Uᵀ r, with λ = 0 (the Gauss–Newton step,
//! pseudo-inverse for a rank-deficient J) when that step lies inside the region, otherwise the
//! λ > 0 with ‖D p(λ)‖ = Δ within 10 %, found by safeguarded Newton iteration on
//! 1/‖D p(λ)‖ − 1/Δ (Hebden's function, nearly linear in λ) inside the bracket
//! (0, ‖D⁻¹ Jᵀ r‖/Δ]. With the decomposition, every trial λ costs O(n) — no refactorization —
//! so the subproblem is solved exactly where MINPACK's `lmpar` solves it with Givens rotations.
//!
//! A trial point x + p is accepted when the ratio ρ of actual to predicted reduction of ‖r‖² is
//! at least 10⁻⁴. Δ shrinks (by ½, or the factor of the quadratic fit through the directional
//! derivative, at least 1/10) when ρ ≤ ¼, and grows to 2‖D p‖ when ρ ≥ ¾ (or λ = 0): MINPACK's
//! rules. The initial Δ is `initial_step`·‖D x₀‖ (or `initial_step` when x₀ = 0), then the first
//! step's length if that is shorter.
//!
//! # Stopping
//! | criterion | meaning | converged |
//! |---|---|---|
//! | `Ftol` | actual and predicted relative reductions of ‖r‖² both ≤ `ftol` | yes |
//! | `Xtol` | Δ ≤ `xtol`·‖D x‖: the relative change of x is at most `xtol` | yes |
//! | `FtolXtol` | both | yes |
//! | `Gtol` | the cosine of the angle between r and every column of J is ≤ `gtol` | yes |
//! | `ZeroResidual` | r = 0 | yes |
//! | `MaxIterations`, `MaxEvaluations` | the budget ran out | no |
//! | `Stalled` | Δ fell to the machine precision of x, or no step reduces ‖r‖ although the tolerances say the solution is not found (a noisy residual, tolerances too tight) | no |
//!
//! # Failure at a trial point
//! The residual function returns `Ok(None)` where it cannot be evaluated (an invalid model, a
//! simulation that fails at an extreme parameter): the step counts as unsuccessful (ρ < 0), Δ
//! shrinks and the iteration goes on. `Err` stops the minimization (an interrupt, a bug).
//!
//! # References
//! J. J. Moré, "The Levenberg–Marquardt algorithm: implementation and theory", Numerical
//! Analysis, Lecture Notes in Mathematics 630 (1978) 105–116; MINPACK-1 `lmder` (Moré, Garbow,
//! Hillstrom, 1980); Nocedal & Wright, *Numerical Optimization* (2006) §4.3 and §10.3.
//!
//! # Why not the `levenberg-marquardt` crate
//! Version 0.15 (a port of the same MINPACK code; it reaches the same accuracy on Thurber below)
//! ends the minimization when the residuals cannot be evaluated at a trial point
//! (`TerminationReason::User("residuals")`), where a simulation that fails at an extreme
//! parameter should only shorten the step; and it is built on nalgebra 0.34, the workspace on
//! 0.35.

use nalgebra::{DMatrix, DVector};

/// Tolerances and budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LmOptions {
    /// Relative reduction of ‖r‖² below which the minimization has converged.
    pub ftol: f64,
    /// Relative change of x below which it has converged.
    pub xtol: f64,
    /// Cosine between r and J's columns below which it has converged.
    pub gtol: f64,
    /// Most outer iterations (Jacobian evaluations).
    pub max_iterations: usize,
    /// Most residual evaluations at trial points.
    pub max_evaluations: usize,
    /// The initial trust radius relative to ‖D x₀‖ (MINPACK's `factor`, 100).
    pub initial_step: f64,
}

impl Default for LmOptions {
    fn default() -> LmOptions {
        LmOptions {
            ftol: 1e-10,
            xtol: 1e-10,
            gtol: 1e-12,
            max_iterations: 100,
            max_evaluations: 1000,
            initial_step: 100.0,
        }
    }
}

/// Why the minimization stopped (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    Ftol,
    Xtol,
    FtolXtol,
    Gtol,
    ZeroResidual,
    MaxIterations,
    MaxEvaluations,
    Stalled,
}

impl Termination {
    /// Whether this is a solution (the first five) rather than a stop.
    pub fn converged(self) -> bool {
        matches!(
            self,
            Termination::Ftol
                | Termination::Xtol
                | Termination::FtolXtol
                | Termination::Gtol
                | Termination::ZeroResidual
        )
    }

    /// One line saying what happened.
    pub fn describe(self, o: &LmOptions) -> String {
        match self {
            Termination::Ftol => format!("the relative reduction of the cost fell below {:e}", o.ftol),
            Termination::Xtol => format!("the relative change of the parameters fell below {:e}", o.xtol),
            Termination::FtolXtol => format!(
                "the relative reduction of the cost fell below {:e} and the relative change of the parameters below {:e}",
                o.ftol, o.xtol
            ),
            Termination::Gtol => "the residuals are orthogonal to every Jacobian column (a stationary point)".into(),
            Termination::ZeroResidual => "the residuals are zero".into(),
            Termination::MaxIterations => format!("{} iterations without convergence", o.max_iterations),
            Termination::MaxEvaluations => format!("{} evaluations without convergence", o.max_evaluations),
            Termination::Stalled => "no step reduces the cost any more, but the tolerances are not met (the residuals may be noisy or the tolerances too tight)".into(),
        }
    }
}

/// The end state of a minimization.
#[derive(Debug, Clone, PartialEq)]
pub struct LmResult {
    /// The last accepted point.
    pub x: Vec<f64>,
    /// r(x).
    pub residuals: Vec<f64>,
    /// Outer iterations done (Jacobians evaluated).
    pub iterations: usize,
    /// Residual evaluations, the initial one and every trial point (not the Jacobian's).
    pub evaluations: usize,
    pub termination: Termination,
}

impl LmResult {
    /// ½‖r‖².
    pub fn cost(&self) -> f64 {
        0.5 * self.residuals.iter().map(|r| r * r).sum::<f64>()
    }
}

/// r(x): `Ok(None)` where it is not defined.
pub type Residuals<'a, E> = &'a mut dyn FnMut(&[f64]) -> Result<Option<Vec<f64>>, E>;
/// J at x, given r(x).
pub type Jacobian<'a, E> = &'a mut dyn FnMut(&[f64], &[f64]) -> Result<DMatrix<f64>, E>;

/// Minimize ½‖r(x)‖² from `x0`. `residuals(x)` is r(x) (`Ok(None)`: not defined at x);
/// `jacobian(x, r)` is J at x, given r = r(x). The residuals at `x0` must be defined
/// (`Ok(None)` there returns `Err(None)`); any `Err(e)` of the callbacks is returned as
/// `Err(Some(e))`.
pub fn minimize<E>(
    x0: &[f64],
    residuals: Residuals<'_, E>,
    jacobian: Jacobian<'_, E>,
    options: &LmOptions,
) -> Result<LmResult, Option<E>> {
    let n = x0.len();
    let mut x = DVector::from_column_slice(x0);
    let r0 = residuals(x0).map_err(Some)?.ok_or(None)?;
    let m = r0.len();
    let mut r = DVector::from_vec(r0);
    let mut fnorm = r.norm();
    let mut evaluations = 1;
    let mut iterations = 0;
    let mut diag = DVector::<f64>::zeros(n);
    let mut delta = 0.0;
    let mut xnorm = 0.0;
    let done = |x: &DVector<f64>, r: &DVector<f64>, iterations, evaluations, t| LmResult {
        x: x.as_slice().to_vec(),
        residuals: r.as_slice().to_vec(),
        iterations,
        evaluations,
        termination: t,
    };
    if fnorm == 0.0 {
        return Ok(done(&x, &r, 0, evaluations, Termination::ZeroResidual));
    }
    loop {
        if iterations >= options.max_iterations {
            return Ok(done(
                &x,
                &r,
                iterations,
                evaluations,
                Termination::MaxIterations,
            ));
        }
        let jac = jacobian(x.as_slice(), r.as_slice()).map_err(Some)?;
        assert_eq!(jac.shape(), (m, n), "the Jacobian is m × n");
        iterations += 1;

        // Moré's scaling: D = the largest column norms seen so far
        let col_norms: Vec<f64> = (0..n).map(|j| jac.column(j).norm()).collect();
        for j in 0..n {
            diag[j] = if iterations == 1 {
                if col_norms[j] == 0.0 {
                    1.0
                } else {
                    col_norms[j]
                }
            } else {
                diag[j].max(col_norms[j])
            };
        }
        if iterations == 1 {
            xnorm = x.component_mul(&diag).norm();
            delta = if xnorm == 0.0 {
                options.initial_step
            } else {
                options.initial_step * xnorm
            };
        }

        // gtol: max_j |Jⱼᵀ r| / (‖Jⱼ‖ ‖r‖)
        let g = jac.tr_mul(&r);
        let gnorm = (0..n)
            .filter(|&j| col_norms[j] > 0.0)
            .map(|j| (g[j] / (col_norms[j] * fnorm)).abs())
            .fold(0.0, f64::max);
        if gnorm <= options.gtol {
            return Ok(done(&x, &r, iterations, evaluations, Termination::Gtol));
        }

        // J D⁻¹ = U Σ Vᵀ; c = Uᵀ r
        let mut scaled = jac.clone();
        for j in 0..n {
            scaled.column_mut(j).scale_mut(1.0 / diag[j]);
        }
        let sub = Subproblem::new(&scaled, &r);

        // inner iterations: shrink Δ until a step is accepted
        loop {
            let (lambda, p_scaled) = sub.step(delta);
            let pnorm = p_scaled.norm();
            let p = p_scaled.component_div(&diag);
            if iterations == 1 {
                delta = delta.min(pnorm);
            }
            let trial = &x + &p;
            let r_trial = residuals(trial.as_slice()).map_err(Some)?;
            evaluations += 1;
            let r_trial = r_trial
                .map(DVector::from_vec)
                .filter(|v| v.len() == m && v.iter().all(|x| x.is_finite()));
            let fnorm1 = r_trial.as_ref().map_or(f64::INFINITY, |v| v.norm());

            // actual and predicted relative reductions of ‖r‖², the directional derivative
            let actred = if 0.1 * fnorm1 < fnorm {
                1.0 - (fnorm1 / fnorm).powi(2)
            } else {
                -1.0
            };
            let t1 = sub.model_norm(lambda) / fnorm;
            let t2 = lambda.sqrt() * pnorm / fnorm;
            let prered = t1 * t1 + 2.0 * t2 * t2;
            let dirder = -(t1 * t1 + t2 * t2);
            let ratio = if prered != 0.0 { actred / prered } else { 0.0 };

            // update the trust radius (MINPACK's rules)
            if ratio <= 0.25 {
                let mut temp = if actred >= 0.0 {
                    0.5
                } else {
                    0.5 * dirder / (dirder + 0.5 * actred)
                };
                if 0.1 * fnorm1 >= fnorm || temp < 0.1 {
                    temp = 0.1;
                }
                delta = temp * delta.min(pnorm / 0.1);
            } else if lambda == 0.0 || ratio >= 0.75 {
                delta = pnorm / 0.5;
            }

            // accept
            let accepted = ratio >= 1e-4;
            if accepted && let Some(rt) = r_trial {
                x = trial;
                r = rt;
                fnorm = fnorm1;
                xnorm = x.component_mul(&diag).norm();
            }

            // the tests
            if accepted && fnorm == 0.0 {
                return Ok(done(
                    &x,
                    &r,
                    iterations,
                    evaluations,
                    Termination::ZeroResidual,
                ));
            }
            let f_ok = actred.abs() <= options.ftol && prered <= options.ftol && 0.5 * ratio <= 1.0;
            let x_ok = delta <= options.xtol * xnorm;
            match (f_ok, x_ok) {
                (true, true) => {
                    return Ok(done(&x, &r, iterations, evaluations, Termination::FtolXtol));
                }
                (true, false) => {
                    return Ok(done(&x, &r, iterations, evaluations, Termination::Ftol));
                }
                (false, true) => {
                    return Ok(done(&x, &r, iterations, evaluations, Termination::Xtol));
                }
                _ => {}
            }
            if evaluations >= options.max_evaluations {
                return Ok(done(
                    &x,
                    &r,
                    iterations,
                    evaluations,
                    Termination::MaxEvaluations,
                ));
            }
            // nothing more to gain at the precision of the arithmetic
            let stalled =
                (actred.abs() <= f64::EPSILON && prered <= f64::EPSILON && 0.5 * ratio <= 1.0)
                    || delta <= f64::EPSILON * xnorm
                    || (xnorm == 0.0 && delta <= f64::MIN_POSITIVE);
            if stalled {
                return Ok(done(&x, &r, iterations, evaluations, Termination::Stalled));
            }
            if accepted {
                break;
            }
        }
    }
}

/// The trust-region subproblem of one outer iteration, from the SVD of J D⁻¹.
struct Subproblem {
    /// Singular values σᵢ (those below the rank threshold set to 0).
    sigma: Vec<f64>,
    /// cᵢ = (Uᵀ r)ᵢ.
    c: Vec<f64>,
    /// V (n × n).
    v: DMatrix<f64>,
}

impl Subproblem {
    fn new(scaled: &DMatrix<f64>, r: &DVector<f64>) -> Subproblem {
        let (m, n) = scaled.shape();
        let svd = scaled.clone().svd(true, true);
        let u = svd.u.expect("U was requested");
        let v_t = svd.v_t.expect("Vᵀ was requested");
        let smax = svd.singular_values.iter().copied().fold(0.0, f64::max);
        // numerical rank: σ ≤ max(m, n)·ε·σ_max counts as zero (LAPACK's default for lstsq)
        let threshold = m.max(n) as f64 * f64::EPSILON * smax;
        let sigma: Vec<f64> = svd
            .singular_values
            .iter()
            .map(|&s| if s > threshold { s } else { 0.0 })
            .collect();
        let c: Vec<f64> = (0..sigma.len()).map(|i| u.column(i).dot(r)).collect();
        Subproblem {
            sigma,
            c,
            v: v_t.transpose(),
        }
    }

    /// ‖D p(λ)‖² (p(0): the pseudo-inverse step).
    fn norm2(&self, lambda: f64) -> f64 {
        self.sigma
            .iter()
            .zip(&self.c)
            .filter(|(s, _)| **s > 0.0)
            .map(|(s, c)| (s * c / (s * s + lambda)).powi(2))
            .sum()
    }

    /// d‖D p(λ)‖²/dλ.
    fn dnorm2(&self, lambda: f64) -> f64 {
        self.sigma
            .iter()
            .zip(&self.c)
            .filter(|(s, _)| **s > 0.0)
            .map(|(s, c)| -2.0 * (s * c).powi(2) / (s * s + lambda).powi(3))
            .sum()
    }

    /// ‖J p(λ)‖, the reduction the linear model predicts.
    fn model_norm(&self, lambda: f64) -> f64 {
        self.sigma
            .iter()
            .zip(&self.c)
            .filter(|(s, _)| **s > 0.0)
            .map(|(s, c)| (s * s * c / (s * s + lambda)).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// D p(λ) = −V diag(σ/(σ² + λ)) c.
    fn scaled_step(&self, lambda: f64) -> DVector<f64> {
        let n = self.v.nrows();
        let mut p = DVector::zeros(n);
        for (i, (s, c)) in self.sigma.iter().zip(&self.c).enumerate() {
            if *s > 0.0 {
                p -= self.v.column(i) * (s * c / (s * s + lambda));
            }
        }
        p
    }

    /// (λ, D p) for the trust radius Δ.
    fn step(&self, delta: f64) -> (f64, DVector<f64>) {
        // the Gauss–Newton step, if it lies (nearly) inside the region
        let gn = self.norm2(0.0).sqrt();
        if gn <= 1.1 * delta {
            return (0.0, self.scaled_step(0.0));
        }
        // ψ(λ) = 1/‖D p(λ)‖ − 1/Δ: increasing, ψ(0) < 0, ψ(λ_hi) ≥ 0 with λ_hi = ‖Σ c‖/Δ
        let grad: f64 = self
            .sigma
            .iter()
            .zip(&self.c)
            .map(|(s, c)| (s * c).powi(2))
            .sum::<f64>()
            .sqrt();
        let (mut lo, mut hi) = (0.0, grad / delta);
        // Newton from λ = 0 (below the root) approaches it from below
        let mut lambda = 0.0;
        for _ in 0..100 {
            let q2 = self.norm2(lambda);
            let q = q2.sqrt();
            if (q - delta).abs() <= 0.1 * delta {
                break;
            }
            let psi = 1.0 / q - 1.0 / delta;
            if psi < 0.0 {
                lo = lambda;
            } else {
                hi = lambda;
            }
            // ψ'(λ) = −½ (‖Dp‖²)' / ‖Dp‖³
            let dpsi = -0.5 * self.dnorm2(lambda) / (q2 * q);
            let next = lambda - psi / dpsi;
            lambda = if next > lo && next < hi && next.is_finite() {
                next
            } else {
                0.5 * (lo + hi)
            };
        }
        (lambda, self.scaled_step(lambda))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Forward-difference Jacobian of `f` (for problems given without one).
    fn fd(f: &dyn Fn(&[f64]) -> Vec<f64>, x: &[f64], r: &[f64]) -> DMatrix<f64> {
        let mut j = DMatrix::zeros(r.len(), x.len());
        for c in 0..x.len() {
            let h = 1e-8 * x[c].abs().max(1.0);
            let mut xp = x.to_vec();
            xp[c] += h;
            let rp = f(&xp);
            for k in 0..r.len() {
                j[(k, c)] = (rp[k] - r[k]) / h;
            }
        }
        j
    }

    fn solve(f: &dyn Fn(&[f64]) -> Vec<f64>, x0: &[f64], o: &LmOptions) -> LmResult {
        minimize::<()>(x0, &mut |x| Ok(Some(f(x))), &mut |x, r| Ok(fd(f, x, r)), o).unwrap()
    }

    #[test]
    fn rosenbrock_from_the_standard_start() {
        // r = (10 (x₂ − x₁²), 1 − x₁): minimum 0 at (1, 1); start (−1.2, 1) (Moré, Garbow,
        // Hillstrom 1981, problem 1), with its exact Jacobian
        let f = |x: &[f64]| vec![10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]];
        let res = minimize::<()>(
            &[-1.2, 1.0],
            &mut |x| Ok(Some(f(x))),
            &mut |x, _| {
                Ok(DMatrix::from_row_slice(
                    2,
                    2,
                    &[-20.0 * x[0], 10.0, -1.0, 0.0],
                ))
            },
            &LmOptions::default(),
        )
        .unwrap();
        assert!(res.termination.converged(), "{:?}", res.termination);
        assert!(
            (res.x[0] - 1.0).abs() < 1e-10 && (res.x[1] - 1.0).abs() < 1e-10,
            "{:?}",
            res.x
        );
        assert!(res.cost() < 1e-20);
    }

    /// NIST StRD Misra1a (lower difficulty): y = b₁(1 − e^(−b₂x)), 14 observations.
    /// Data and certified values from the NIST Statistical Reference Datasets,
    /// https://www.itl.nist.gov/div898/strd/nls/data/misra1a.shtml (public domain).
    const MISRA1A_X: [f64; 14] = [
        77.6, 114.9, 141.1, 190.8, 239.9, 289.0, 332.8, 378.4, 434.8, 477.3, 536.8, 593.1, 689.1,
        760.0,
    ];
    const MISRA1A_Y: [f64; 14] = [
        10.07, 14.73, 17.94, 23.93, 29.61, 35.18, 40.02, 44.82, 50.76, 55.05, 61.01, 66.40, 75.47,
        81.78,
    ];

    fn misra1a(b: &[f64]) -> Vec<f64> {
        MISRA1A_X
            .iter()
            .zip(MISRA1A_Y)
            .map(|(x, y)| b[0] * (1.0 - (-b[1] * x).exp()) - y)
            .collect()
    }

    #[test]
    fn misra1a_reaches_the_certified_values_from_both_starts() {
        for start in [[500.0, 1e-4], [250.0, 5e-4]] {
            let res = solve(&misra1a, &start, &LmOptions::default());
            assert!(res.termination.converged(), "{:?}", res.termination);
            // certified: b₁ = 2.3894212918E+02, b₂ = 5.5015643181E-04, RSS = 1.2455138894E-01;
            // the certified values have 11 significant digits, a forward-difference Jacobian
            // limits the position of the minimum to about 1e-8 relative
            let rel = |a: f64, b: f64| ((a - b) / b).abs();
            assert!(rel(res.x[0], 2.3894212918E+02) < 1e-7, "{:?}", res.x);
            assert!(rel(res.x[1], 5.5015643181E-04) < 1e-7, "{:?}", res.x);
            assert!(rel(2.0 * res.cost(), 1.2455138894E-01) < 1e-9);
        }
    }

    /// NIST StRD Thurber (higher difficulty): a cubic/cubic rational function, 37 observations,
    /// 7 parameters. Same source, https://www.itl.nist.gov/div898/strd/nls/data/thurber.shtml.
    const THURBER: [(f64, f64); 37] = [
        (80.574, -3.067),
        (84.248, -2.981),
        (87.264, -2.921),
        (87.195, -2.912),
        (89.076, -2.840),
        (89.608, -2.797),
        (89.868, -2.702),
        (90.101, -2.699),
        (92.405, -2.633),
        (95.854, -2.481),
        (100.696, -2.363),
        (101.060, -2.322),
        (401.672, -1.501),
        (390.724, -1.460),
        (567.534, -1.274),
        (635.316, -1.212),
        (733.054, -1.100),
        (759.087, -1.046),
        (894.206, -0.915),
        (990.785, -0.714),
        (1090.109, -0.566),
        (1080.914, -0.545),
        (1122.643, -0.400),
        (1178.351, -0.309),
        (1260.531, -0.109),
        (1273.514, -0.103),
        (1288.339, 0.010),
        (1327.543, 0.119),
        (1353.863, 0.377),
        (1414.509, 0.790),
        (1425.208, 0.963),
        (1421.384, 1.006),
        (1442.962, 1.115),
        (1464.350, 1.572),
        (1468.705, 1.841),
        (1447.894, 2.047),
        (1457.628, 2.200),
    ];
    const THURBER_CERTIFIED: [f64; 7] = [
        1.2881396800E+03,
        1.4910792535E+03,
        5.8323836877E+02,
        7.5416644291E+01,
        9.6629502864E-01,
        3.9797285797E-01,
        4.9727297349E-02,
    ];

    fn thurber(b: &[f64]) -> Vec<f64> {
        THURBER
            .iter()
            .map(|(y, x)| {
                (b[0] + b[1] * x + b[2] * x * x + b[3] * x * x * x)
                    / (1.0 + b[4] * x + b[5] * x * x + b[6] * x * x * x)
                    - y
            })
            .collect()
    }

    /// The exact Jacobian of [`thurber`]: ∂/∂b_k = x^k/q (k < 4), −(p/q²) x^(k−3) (k ≥ 4).
    fn thurber_jacobian(b: &[f64]) -> DMatrix<f64> {
        let mut j = DMatrix::zeros(THURBER.len(), 7);
        for (i, (_, x)) in THURBER.iter().enumerate() {
            let p = b[0] + b[1] * x + b[2] * x * x + b[3] * x * x * x;
            let q = 1.0 + b[4] * x + b[5] * x * x + b[6] * x * x * x;
            for k in 0..4 {
                j[(i, k)] = x.powi(k as i32) / q;
            }
            for k in 4..7 {
                j[(i, k)] = -p / (q * q) * x.powi(k as i32 - 3);
            }
        }
        j
    }

    #[test]
    fn thurber_reaches_the_certified_values_from_both_starts() {
        for start in [
            [1000.0, 1000.0, 400.0, 40.0, 0.7, 0.3, 0.03],
            [1300.0, 1500.0, 500.0, 75.0, 1.0, 0.4, 0.05],
        ] {
            // with the exact Jacobian: the minimizer alone is tested (its parameters are
            // correlated to |ρ| > 0.99, so a forward-difference Jacobian's error moves the
            // minimum by about 1e-6 relative); tight tolerances, since along the valley of
            // correlated parameters a relative cost change of 1e-10 still moves b₇ by 1e-6
            let tight = LmOptions {
                ftol: 1e-15,
                xtol: 1e-15,
                ..LmOptions::default()
            };
            let res = minimize::<()>(
                &start,
                &mut |b| Ok(Some(thurber(b))),
                &mut |b, _| Ok(thurber_jacobian(b)),
                &tight,
            )
            .unwrap();
            assert!(res.termination.converged(), "{:?}", res.termination);
            for (b, c) in res.x.iter().zip(THURBER_CERTIFIED) {
                // the certified values have 11 significant digits; in double precision the
                // valley's conditioning leaves about 7 (levenberg-marquardt 0.15
                // reaches the same)
                assert!(((b - c) / c).abs() < 1e-7, "{:?}", res.x);
            }
            // certified residual sum of squares 5.6427082397E+03
            assert!((2.0 * res.cost() / 5.6427082397E+03 - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn a_point_where_the_residuals_are_undefined_shrinks_the_step() {
        // the Misra1a problem, undefined for b₂ > 8e-4: the first steps from start 1
        // overshoot there and must be retried shorter
        let mut refused = 0;
        let res = minimize::<()>(
            &[500.0, 1e-4],
            &mut |b| {
                if b[1] > 8e-4 {
                    refused += 1;
                    Ok(None)
                } else {
                    Ok(Some(misra1a(b)))
                }
            },
            &mut |b, r| Ok(fd(&misra1a, b, r)),
            &LmOptions::default(),
        )
        .unwrap();
        assert!(res.termination.converged());
        assert!(((res.x[0] - 2.3894212918E+02) / 2.3894212918E+02).abs() < 1e-7);
        assert!(refused > 0, "the test must exercise refused points");
    }

    #[test]
    fn a_rank_deficient_problem_converges_and_an_error_stops() {
        // r = (x₁ + x₂ − 2): one equation, two unknowns; J has rank 1
        let res = solve(
            &|x| vec![x[0] + x[1] - 2.0],
            &[0.0, 0.0],
            &LmOptions::default(),
        );
        assert!(res.termination.converged(), "{res:?}");
        assert!((res.x[0] + res.x[1] - 2.0).abs() < 1e-10, "{res:?}");
        // the minimum-norm step: both move alike
        assert!((res.x[0] - res.x[1]).abs() < 1e-10);
        let e = minimize::<&str>(
            &[1.0],
            &mut |_| Err("stop"),
            &mut |_, _| Ok(DMatrix::zeros(1, 1)),
            &LmOptions::default(),
        );
        assert_eq!(e, Err(Some("stop")));
        let e = minimize::<&str>(
            &[1.0],
            &mut |_| Ok(None),
            &mut |_, _| Ok(DMatrix::zeros(1, 1)),
            &LmOptions::default(),
        );
        assert_eq!(e, Err(None));
    }

    #[test]
    fn the_budget_stops_without_convergence() {
        let o = LmOptions {
            max_iterations: 1,
            ..LmOptions::default()
        };
        let res = solve(&thurber, &[1000.0, 1000.0, 400.0, 40.0, 0.7, 0.3, 0.03], &o);
        assert_eq!(res.termination, Termination::MaxIterations);
        assert!(!res.termination.converged());
        assert_eq!(res.iterations, 1);
    }
}
