//! Integrating one event-free piece with the model's method: spacearm's own DOP853
//! ([`crate::dop853`]), or DOPRI5, RK4 and RADAU5 from the `differential-equations` crate.

use std::ops::ControlFlow;

use differential_equations::interpolate::Interpolation;
use differential_equations::ode::OrdinaryNumericalMethod;
use differential_equations::prelude::*;

use crate::dop853::{self, Dop853};
use crate::error::SimError;
use crate::model::{Method, Model};
use crate::state::StateVec;

use super::grid::Grid;
use super::rhs::Rhs;

/// Per-component tolerances of the integrated state (2N + quadratures), built once per run.
pub(super) struct Tolerances {
    pub(super) rtol: Vec<f64>,
    pub(super) atol: Vec<f64>,
    /// RADAU5's relative tolerances: the model's on every component (it rescales each
    /// component's pair by atol/rtol, so a zero rtol would be 0/0); the quadratures are still
    /// out of error control through their huge atol.
    pub(super) rtol_implicit: Vec<f64>,
}

impl Tolerances {
    /// q, q̇ (θ, θ̇, and a free base's coordinates and rates) and the joints' own states under
    /// error control with the model's tolerances; the components after them (the energy works)
    /// not (rtol 0, atol huge), so that they never shorten a step.
    pub(super) fn new(model: &Model, dim: usize) -> Tolerances {
        let n2 = 2 * model.dof() + crate::joint_states::count(model);
        Tolerances {
            rtol: (0..dim)
                .map(|i| if i < n2 { model.solver.rtol } else { 0.0 })
                .collect(),
            atol: (0..dim)
                .map(|i| {
                    if i < n2 {
                        model.solver.atol
                    } else {
                        dop853::UNCONTROLLED
                    }
                })
                .collect(),
            rtol_implicit: vec![model.solver.rtol; dim],
        }
    }
}

/// Integrate one event-free piece [ta, tb] from `y0`, putting the states at the grid's points
/// into the grid.
pub(super) fn integrate<S: StateVec>(
    rhs: &Rhs<'_>,
    dop853: &mut Dop853<S>,
    tol: &Tolerances,
    ta: f64,
    tb: f64,
    y0: &S,
    grid: &mut Grid<'_>,
) -> Result<dop853::Stats, SimError> {
    let s = &rhs.model.solver;
    let len = tb - ta;
    match s.method {
        Method::Dop853 => {
            let settings = dop853::Settings {
                rtol: &tol.rtol,
                atol: &tol.atol,
                h_max: s.step.min(len),
                h_initial: 0.0,
                max_steps: s.max_steps,
            };
            let mut f = |t: f64, y: &S, dydt: &mut S| rhs.eval(t, y.as_ref(), dydt.as_mut());
            dop853.solve(&mut f, ta, tb, y0, &settings, &mut |step| {
                if grid.accept(step) {
                    ControlFlow::Continue(())
                } else {
                    ControlFlow::Break(())
                }
            })
        }
        Method::Dopri5 => run(
            ExplicitRungeKutta::dopri5()
                .rtol(tol.rtol.clone())
                .atol(tol.atol.clone())
                .h_max(s.step.min(len))
                .max_steps(s.max_steps),
            rhs,
            ta,
            tb,
            y0,
            grid,
            (s.max_steps, ADAPTIVE_ADVICE),
        ),
        Method::Radau5 => run(
            ImplicitRungeKutta::radau5()
                .rtol(tol.rtol_implicit.clone())
                .atol(tol.atol.clone())
                .h_max(s.step.min(len))
                .max_steps(s.max_steps),
            rhs,
            ta,
            tb,
            y0,
            grid,
            (s.max_steps, ADAPTIVE_ADVICE),
        ),
        Method::Rk4 => {
            // equal steps that land exactly on tb
            let steps = (len / s.step).ceil().max(1.0);
            if steps > s.max_steps as f64 {
                return Err(SimError::TooManySteps {
                    time: ta,
                    max_steps: s.max_steps,
                    advice: RK4_ADVICE,
                });
            }
            run(
                // the crate's own default step limit (10 000) must not override the model's
                ExplicitRungeKutta::rk4(len / steps).max_steps(s.max_steps),
                rhs,
                ta,
                tb,
                y0,
                grid,
                (s.max_steps, RK4_ADVICE),
            )
        }
    }
}

/// What to change when an adaptive method needs more than `solver.max_steps` steps in a piece.
const ADAPTIVE_ADVICE: &str = "raise solver.max_steps or loosen the tolerances";

/// What to change when RK4 needs more than `solver.max_steps` steps in a piece.
const RK4_ADVICE: &str = "raise solver.max_steps or lengthen solver.step";

/// Integrate one piece with a method of the `differential-equations` crate; `limit` is the
/// step limit and what to change when it is reached.
fn run<M, S: StateVec>(
    method: M,
    rhs: &Rhs<'_>,
    ta: f64,
    tb: f64,
    y0: &S,
    grid: &mut Grid<'_>,
    limit: (usize, &'static str),
) -> Result<dop853::Stats, SimError>
where
    M: OrdinaryNumericalMethod<f64, S> + Interpolation<f64, S>,
{
    let sol = IVP::ode(rhs, ta, tb, y0.clone())
        .method(method)
        .solout(grid)
        .solve()
        .map_err(|e| match e {
            Error::StepSize { t, .. } => SimError::StepTooSmall { time: t },
            Error::MaxSteps { t, .. } => SimError::TooManySteps {
                time: t,
                max_steps: limit.0,
                advice: limit.1,
            },
            Error::Stiffness { t, .. } => SimError::Integrator {
                time: t,
                message: "stiffness detected".into(),
            },
            other => SimError::Integrator {
                time: ta,
                message: format!("{other:?}"),
            },
        })?;
    // a finite-difference Jacobian costs one evaluation per component
    let dim = y0.as_ref().len();
    Ok(dop853::Stats {
        accepted: sol.steps.accepted,
        rejected: sol.steps.rejected,
        evaluations: sol.evals.function + sol.evals.jacobian * dim,
    })
}
