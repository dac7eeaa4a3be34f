//! The right-hand side handed to the integrator: y = (θ, θ̇, s[, W_load, W_base, W_drive,
//! D_friction]) and dy/dt = (θ̇, θ̈, ṡ[, θ̇ᵀτ_load, θ̇ᵀτ_base, P_drive, P_friction]) from one
//! [`forward`] evaluation, s the joints' own states ([`crate::joint_states`]: motor angles and
//! rates, LuGre bristles; none for the paper's joints), P_drive = θ̇ᵀτ_drive + θ̇_mᵀτ_drive,m and
//! P_friction = −θ̇ᵀτ_friction − θ̇_mᵀτ_friction,m; for a free base y = (q, q̇, s[, W_load,
//! W_actuator, W_drive, D_friction]) with q = (x_O, y_O, θ₀, θ) and the works of the ender loads
//! and of the base's actuators in the inertial frame.

use std::cell::RefCell;

use differential_equations::prelude::*;

use crate::data::Data;
use crate::dynamics::forward;
use crate::dynamics::free_base::{self, BASE_DOF};
use crate::error::SimError;
use crate::model::Model;
use crate::state::StateVec;

/// The right-hand side handed to the integrator.
pub(super) struct Rhs<'a> {
    pub(super) model: &'a Model,
    pub(super) data: RefCell<Data>,
    /// The first failed evaluation (the integrator's callback cannot return an error).
    pub(super) failure: RefCell<Option<SimError>>,
}

impl<S: StateVec> ODE<f64, S> for Rhs<'_> {
    fn diff(&self, t: f64, y: &S, dydt: &mut S) {
        self.eval(t, y.as_ref(), dydt.as_mut());
    }
}

impl<'a> Rhs<'a> {
    /// The right-hand side of `model`, with a fresh workspace.
    pub(super) fn new(model: &'a Model) -> Rhs<'a> {
        Rhs {
            model,
            data: RefCell::new(Data::new(model)),
            failure: RefCell::new(None),
        }
    }

    /// dy/dt at (t, y); records the first failed evaluation in `failure`.
    pub(super) fn eval(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        if self.model.free_base.is_some() {
            return self.eval_free(t, y, dydt);
        }
        let mut d = self.data.borrow_mut();
        let n = d.n;
        set_state(&mut d, t, y);
        let result = forward(self.model, &mut d);
        // dθ/dt = θ̇, dθ̇/dt = θ̈, the joint states' rates, and the power of loads, base forces,
        // drives and friction
        let v = &y[n..2 * n];
        dydt[..n].copy_from_slice(v);
        dydt[n..2 * n].copy_from_slice(&d.a);
        let w = 2 * n + d.joint_states.len();
        d.joint_state_rates(&mut dydt[2 * n..w]);
        if dydt.len() > w {
            let dot = |a: &[f64]| a.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
            dydt[w] = dot(&d.tau_load);
            dydt[w + 1] = dot(&d.tau_base);
            [dydt[w + 2], dydt[w + 3]] = drive_and_friction_power(&d);
        }
        if let Err(e) = result {
            self.record(e);
        }
    }

    /// dy/dt for a free base: y = (q, q̇[, W_load, W_actuator, W_drive, D_friction]).
    fn eval_free(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let mut d = self.data.borrow_mut();
        let dim = d.n + BASE_DOF;
        set_state_free(&mut d, t, y);
        let result = free_base::forward(self.model, &mut d);
        // dq/dt = q̇, dq̇/dt = q̈, the joint states' rates, and the power of loads, actuators,
        // drives and friction
        dydt[..dim].copy_from_slice(&y[dim..2 * dim]);
        dydt[dim..2 * dim].copy_from_slice(&d.free.a);
        let w = 2 * dim + d.joint_states.len();
        d.joint_state_rates(&mut dydt[2 * dim..w]);
        if dydt.len() > w {
            dydt[w] = free_base::load_power(&d);
            dydt[w + 1] = free_base::actuator_power(&d);
            [dydt[w + 2], dydt[w + 3]] = drive_and_friction_power(&d);
        }
        if let Err(e) = result {
            self.record(e);
        }
    }

    #[cold]
    fn record(&self, e: SimError) {
        let mut failure = self.failure.borrow_mut();
        if failure.is_none() {
            *failure = Some(e);
        }
    }
}

/// (P_drive, P_friction) = (θ̇ᵀτ_drive + θ̇_mᵀτ_drive,m, −θ̇ᵀτ_friction − θ̇_mᵀτ_friction,m), the
/// same for either kind of base (θ̇ = `d.v`, the joint rates).
#[inline]
fn drive_and_friction_power(d: &Data) -> [f64; 2] {
    let dot = |a: &[f64]| a.iter().zip(&d.v).map(|(x, y)| x * y).sum::<f64>();
    [
        dot(&d.tau_drive) + motor_power(d, &d.motor_drive),
        -dot(&d.tau_friction) - motor_power(d, &d.tau_motor_friction),
    ]
}

/// θ̇_mᵀ τ for a torque `tau` acting on the motors (0 without motors).
#[inline]
fn motor_power(d: &Data, tau: &[f64]) -> f64 {
    if d.joint_states.is_empty() {
        return 0.0;
    }
    tau.iter().zip(&d.motor_v).map(|(x, y)| x * y).sum()
}

/// Set the state of `d` to (t, θ, θ̇, s) = (`t`, `y[..N]`, `y[N..2N]`, the joint states after
/// them).
#[inline]
pub(super) fn set_state(d: &mut Data, t: f64, y: &[f64]) {
    let n = d.n;
    d.t = t;
    if n == 2 {
        // the paper's arm: four stores, without a loop or a call to memcpy
        (d.q[0], d.q[1], d.v[0], d.v[1]) = (y[0], y[1], y[2], y[3]);
    } else {
        d.q.copy_from_slice(&y[..n]);
        d.v.copy_from_slice(&y[n..2 * n]);
    }
    if !d.joint_states.is_empty() {
        let s = d.joint_states.len();
        d.set_joint_states(&y[2 * n..2 * n + s]);
    }
}

/// Set the state of `d` to (t, q, q̇) for a free base: y = (x_O, y_O, θ₀, θ, v_O, ω, θ̇, …).
#[inline]
pub(super) fn set_state_free(d: &mut Data, t: f64, y: &[f64]) {
    let n = d.n;
    let dim = n + BASE_DOF;
    d.t = t;
    d.base_position_w = [y[0], y[1]];
    d.base.angle = y[2];
    d.q.copy_from_slice(&y[BASE_DOF..dim]);
    d.base.velocity_w = [y[dim], y[dim + 1]];
    d.base.rate = y[dim + 2];
    d.v.copy_from_slice(&y[dim + BASE_DOF..2 * dim]);
    let s = d.joint_states.len();
    d.set_joint_states(&y[2 * dim..2 * dim + s]);
}

/// Set the state of `d` for either kind of base.
#[inline]
pub(super) fn set_any_state(model: &Model, d: &mut Data, t: f64, y: &[f64]) {
    if model.free_base.is_some() {
        set_state_free(d, t, y);
    } else {
        set_state(d, t, y);
    }
}
