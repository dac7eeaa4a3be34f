//! Time integration: piecewise between events, with dense output onto the output grid.
//!
//! Events are the start and end of every load pulse and every capture. The interval [0, T] is cut
//! at every event time and each piece is integrated separately, so no step ever straddles a
//! discontinuity of the right-hand side; captures are applied between pieces. Output samples
//! t_k = k/output_rate are interpolated by the method's dense output; a sample that falls exactly
//! on an event time belongs to the piece that starts there (it shows the state just after).
//!
//! The integrated state is y = (θ, θ̇, W_load, W_base, D_friction): the last three are the work of
//! the ender loads, the work of the base's inertial forces and the energy dissipated by friction,
//! integrated alongside the motion (with tolerances that let them not influence the step size)
//! for the energy balance.

use std::cell::RefCell;

use differential_equations::interpolate::Interpolation;
use differential_equations::ode::OrdinaryNumericalMethod;
use differential_equations::prelude::*;

use crate::capture;
use crate::data::Data;
use crate::dynamics::forward;
use crate::error::SimError;
use crate::inertia::relative_kinetic_energy;
use crate::kinematics;
use crate::loads::total_load;
use crate::model::{Method, Model};
use crate::spring::spring_energy;

/// Solver statistics summed over all pieces.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolverStats {
    /// Accepted steps.
    pub accepted_steps: usize,
    /// Rejected steps.
    pub rejected_steps: usize,
    /// Right-hand-side evaluations by the integrator.
    pub function_evaluations: usize,
    /// Event-free pieces integrated.
    pub segments: usize,
}

/// What happened at one capture.
#[derive(Debug, Clone, PartialEq)]
pub struct CaptureRecord {
    /// t_c (s).
    pub time: f64,
    /// θ̇ before and after (rad/s).
    pub rates_before: Vec<f64>,
    pub rates_after: Vec<f64>,
    /// Relative kinetic energy before and after (J).
    pub kinetic_before: f64,
    pub kinetic_after: f64,
    /// Impulse received by the target, world frame (N·s); zero for a rate-continuous capture.
    pub target_impulse: [f64; 2],
}

/// A named table of sampled signals, one column per signal, all of the same length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Column names (see `docs/scenario.md` for each name's meaning and unit).
    pub names: Vec<String>,
    /// Column data; `columns[i]` belongs to `names[i]`.
    pub columns: Vec<Vec<f64>>,
}

impl Trajectory {
    /// The column called `name`, if any.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The result of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// The sampled output.
    pub trajectory: Trajectory,
    /// Solver statistics.
    pub stats: SolverStats,
    /// One record per capture.
    pub captures: Vec<CaptureRecord>,
}

/// The column names of the output for N links, in order.
pub fn column_names(n: usize) -> Vec<String> {
    let mut c = vec!["t".to_string()];
    fn idx<'a>(n: usize, p: &'a str, s: &'a str) -> impl Iterator<Item = String> + 'a {
        (1..=n).map(move |i| format!("{p}{i}{s}"))
    }
    c.extend(idx(n, "theta", ""));
    c.extend(idx(n, "theta", "_dot"));
    for s in [
        "ender_dx", "ender_dy", "ender_vx", "ender_vy", "ender_ax", "ender_ay",
    ] {
        c.push(s.into());
    }
    c.extend(idx(n, "theta", "_ddot"));
    for s in [
        "base_angle",
        "base_rate",
        "base_alpha",
        "base_ax",
        "base_ay",
        "load_fx",
        "load_fy",
        "load_mz",
    ] {
        c.push(s.into());
    }
    for src in ["spring", "friction", "load", "base", "coriolis"] {
        c.extend((1..=n).map(|i| format!("tau_{src}{i}")));
    }
    for s in [
        "kinetic_energy",
        "spring_energy",
        "work_load",
        "work_base",
        "friction_dissipation",
        "capture_energy",
        "energy_residual",
    ] {
        c.push(s.into());
    }
    c
}

/// The right-hand side handed to the integrator.
struct Rhs<'a> {
    model: &'a Model,
    data: RefCell<Data>,
}

impl ODE<f64, Vec<f64>> for Rhs<'_> {
    fn diff(&self, t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        let mut d = self.data.borrow_mut();
        let n = d.n;
        let (q, v) = (&y[..n], &y[n..2 * n]);
        let ok = forward(self.model, &mut d, t, q, v);
        // dθ/dt = θ̇, dθ̇/dt = θ̈, and the power of loads, base forces and friction
        dydt[..n].copy_from_slice(v);
        dydt[n..2 * n].copy_from_slice(&d.acc);
        let dot = |a: &[f64]| a.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
        dydt[2 * n] = dot(&d.tau_load);
        dydt[2 * n + 1] = dot(&d.tau_base);
        dydt[2 * n + 2] = -dot(&d.tau_friction);
        if d.nonfinite.is_none() {
            if !ok {
                d.nonfinite = Some((t, "mass matrix"));
            } else if !d.acc.iter().all(|a| a.is_finite()) {
                d.nonfinite = Some((t, "joint accelerations"));
            }
        }
    }
}

/// Simulate `model` over [0, duration].
pub fn simulate(model: &Model) -> Result<Simulation, SimError> {
    simulate_with_progress(model, &mut |_| true)
}

/// Simulate `model`, calling `progress(t)` with the simulated time reached, about 200 times per
/// run and at the end of each event-free piece; returning `false` from it cancels the run with
/// [`SimError::Cancelled`].
pub fn simulate_with_progress(
    model: &Model,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Simulation, SimError> {
    let n = model.n();
    let times = model.sample_times();
    let names = column_names(n);
    let mut columns: Vec<Vec<f64>> = names
        .iter()
        .map(|_| Vec::with_capacity(times.len()))
        .collect();

    // event times: 0, T, every pulse edge, every capture, sorted and unique
    let mut events = vec![0.0, model.duration];
    for p in &model.loads {
        events.push(p.start);
        events.push(p.end());
    }
    events.extend(model.captures.iter().map(|c| c.time));
    events.retain(|&t| (0.0..=model.duration).contains(&t));
    events.sort_by(f64::total_cmp);
    events.dedup();

    let rhs = Rhs {
        model,
        data: RefCell::new(Data::new(model)),
    };
    let mut y: Vec<f64> = model
        .initial_angles
        .iter()
        .chain(&model.initial_rates)
        .copied()
        .chain([0.0; 3])
        .collect();
    let mut stats = SolverStats::default();
    let mut records = Vec::new();
    let mut capture_energy = 0.0;
    let e0 = {
        let mut d = rhs.data.borrow_mut();
        forward(model, &mut d, 0.0, &y[..n], &y[n..2 * n]);
        energy(model, &d, &y[..n], &y[n..2 * n])
    };
    let mut k = 0; // next output sample

    for (si, w) in events.windows(2).enumerate() {
        let (ta, tb) = (w[0], w[1]);
        let last = si + 2 == events.len();
        // captures at ta: merge the target into the last link (and jump θ̇ if plastic)
        for c in model.captures.iter().filter(|c| c.time == ta) {
            let mut d = rhs.data.borrow_mut();
            forward(model, &mut d, ta, &y[..n], &y[n..2 * n]);
            let before = relative_kinetic_energy(&d, &y[n..2 * n]);
            let rates_before = y[n..2 * n].to_vec();
            let mut impulse = [0.0; 2];
            if c.velocity.is_some() {
                let r = capture::plastic_capture(&mut d, c, &y[n..2 * n]);
                y[n..2 * n].copy_from_slice(&r.rates_after);
                impulse = r.target_impulse;
            }
            let last_link = d.bodies[n - 1];
            d.bodies[n - 1] = capture::attach(&last_link, c);
            forward(model, &mut d, ta, &y[..n], &y[n..2 * n]);
            let after = relative_kinetic_energy(&d, &y[n..2 * n]);
            capture_energy += after - before;
            records.push(CaptureRecord {
                time: ta,
                rates_before,
                rates_after: y[n..2 * n].to_vec(),
                kinetic_before: before,
                kinetic_after: after,
                target_impulse: impulse,
            });
        }
        // the load acting on [ta, tb)
        {
            let (f, m) = total_load(&model.loads, ta);
            let mut d = rhs.data.borrow_mut();
            d.force_w = f;
            d.moment = m;
        }
        // output samples of this piece: [ta, tb), and tb itself on the last piece
        let k_end = k + times[k..]
            .iter()
            .take_while(|&&t| t < tb || (last && t <= tb))
            .count();
        let mut points: Vec<f64> = times[k..k_end].to_vec();
        points.push(tb);
        let mut solout = GridSolout {
            points,
            next: 0,
            progress: &mut *progress,
            cancelled: false,
            last_report: ta,
            report_every: model.duration / 200.0,
        };
        let sol = integrate(model, &rhs, ta, tb, &y, &mut solout)?;
        if solout.cancelled {
            return Err(SimError::Cancelled {
                time: solout.last_report,
            });
        }
        {
            let d = rhs.data.borrow();
            if let Some((time, field)) = d.nonfinite {
                return Err(SimError::NonFinite { time, field });
            }
        }
        stats.accepted_steps += sol.steps.accepted;
        stats.rejected_steps += sol.steps.rejected;
        stats.function_evaluations += sol.evals.function;
        stats.segments += 1;
        // write the output rows
        let mut d = rhs.data.borrow_mut();
        for (t, ys) in sol.t.iter().zip(&sol.y).take(k_end - k) {
            if !ys.iter().all(|x| x.is_finite()) {
                return Err(SimError::NonFinite {
                    time: *t,
                    field: "state",
                });
            }
            write_row(model, &mut d, *t, ys, e0, capture_energy, &mut columns);
        }
        k = k_end;
        let (tl, yl) = (sol.t.last().copied(), sol.y.last());
        match (tl, yl) {
            (Some(t), Some(yl)) if t == tb => y.copy_from_slice(yl),
            _ => {
                return Err(SimError::Integrator {
                    time: tl.unwrap_or(ta),
                    message: "the integrator did not reach the end of the piece".into(),
                });
            }
        }
        if !y.iter().all(|x| x.is_finite()) {
            return Err(SimError::NonFinite {
                time: tb,
                field: "state",
            });
        }
        drop(d);
        if !progress(tb) {
            return Err(SimError::Cancelled { time: tb });
        }
    }
    Ok(Simulation {
        trajectory: Trajectory { names, columns },
        stats,
        captures: records,
    })
}

/// Kinetic (relative to the base) plus spring energy, from a `forward` evaluation (J).
fn energy(model: &Model, d: &Data, q: &[f64], v: &[f64]) -> f64 {
    relative_kinetic_energy(d, v)
        + model
            .joints
            .iter()
            .zip(q)
            .map(|(j, &x)| spring_energy(j.stiffness, j.rest_angle, x))
            .sum::<f64>()
}

/// Evaluate the model at one output sample and append the row.
fn write_row(
    model: &Model,
    d: &mut Data,
    t: f64,
    y: &[f64],
    e0: f64,
    capture_energy: f64,
    cols: &mut [Vec<f64>],
) {
    let n = d.n;
    let (q, v) = (&y[..n], &y[n..2 * n]);
    forward(model, d, t, q, v);
    let (vel, acc) = kinematics::ender_velocity_acceleration_base(&d.bodies, d, v, &d.acc);
    let total_length: f64 = d.bodies.iter().map(|l| l.length).sum();
    let ke = relative_kinetic_energy(d, v);
    let se: f64 = model
        .joints
        .iter()
        .zip(q)
        .map(|(j, &x)| spring_energy(j.stiffness, j.rest_angle, x))
        .sum();
    let (wl, wb, df) = (y[2 * n], y[2 * n + 1], y[2 * n + 2]);
    let mut c = cols.iter_mut();
    let mut push = |x: f64| c.next().expect("column count").push(x);
    push(t);
    q.iter().for_each(|&x| push(x));
    v.iter().for_each(|&x| push(x));
    push(d.ender_b[0] - total_length);
    push(d.ender_b[1]);
    push(vel[0]);
    push(vel[1]);
    push(acc[0]);
    push(acc[1]);
    d.acc.iter().for_each(|&x| push(x));
    let b = d.base;
    for x in [
        b.angle,
        b.rate,
        b.alpha,
        b.accel_w[0],
        b.accel_w[1],
        d.force_w[0],
        d.force_w[1],
        d.moment,
    ] {
        push(x);
    }
    for src in [
        &d.tau_spring,
        &d.tau_friction,
        &d.tau_load,
        &d.tau_base,
        &d.tau_coriolis,
    ] {
        src.iter().for_each(|&x| push(x));
    }
    push(ke);
    push(se);
    push(wl);
    push(wb);
    push(df);
    push(capture_energy);
    push(ke + se - e0 - wl - wb + df - capture_energy);
}

/// Integrate one event-free piece [ta, tb] from `y0`, returning the states at `points`.
fn integrate(
    model: &Model,
    rhs: &Rhs<'_>,
    ta: f64,
    tb: f64,
    y0: &[f64],
    solout: &mut GridSolout<'_>,
) -> Result<Solution<f64, Vec<f64>>, SimError> {
    let s = &model.solver;
    let n = model.n();
    // θ, θ̇ under error control; the three energy quadratures not (atol huge)
    let atol: Vec<f64> = (0..2 * n).map(|_| s.atol).chain([1e30; 3]).collect();
    let rtol: Vec<f64> = (0..2 * n).map(|_| s.rtol).chain([0.0; 3]).collect();
    let len = tb - ta;
    match s.method {
        Method::Dop853 => run(
            ExplicitRungeKutta::dop853()
                .rtol(rtol)
                .atol(atol)
                .h_max(s.step.min(len))
                .max_steps(s.max_steps),
            rhs,
            ta,
            tb,
            y0,
            solout,
            s.max_steps,
        ),
        Method::Dopri5 => run(
            ExplicitRungeKutta::dopri5()
                .rtol(rtol)
                .atol(atol)
                .h_max(s.step.min(len))
                .max_steps(s.max_steps),
            rhs,
            ta,
            tb,
            y0,
            solout,
            s.max_steps,
        ),
        Method::Rk4 => {
            // equal steps that land exactly on tb
            let steps = (len / s.step).ceil().max(1.0);
            if steps > s.max_steps as f64 {
                return Err(SimError::TooManySteps {
                    time: ta,
                    max_steps: s.max_steps,
                });
            }
            run(
                ExplicitRungeKutta::rk4(len / steps),
                rhs,
                ta,
                tb,
                y0,
                solout,
                s.max_steps,
            )
        }
    }
}

fn run<M>(
    method: M,
    rhs: &Rhs<'_>,
    ta: f64,
    tb: f64,
    y0: &[f64],
    solout: &mut GridSolout<'_>,
    max_steps: usize,
) -> Result<Solution<f64, Vec<f64>>, SimError>
where
    M: OrdinaryNumericalMethod<f64, Vec<f64>> + Interpolation<f64, Vec<f64>>,
{
    IVP::ode(rhs, ta, tb, y0.to_vec())
        .method(method)
        .solout(solout)
        .solve()
        .map_err(|e| match e {
            Error::StepSize { t, .. } => SimError::StepTooSmall { time: t },
            Error::MaxSteps { t, .. } => SimError::TooManySteps { time: t, max_steps },
            Error::Stiffness { t, .. } => SimError::Integrator {
                time: t,
                message: "stiffness detected".into(),
            },
            other => SimError::Integrator {
                time: ta,
                message: format!("{other:?}"),
            },
        })
}

/// Output onto the sample grid of one piece, with progress reports and cancellation.
///
/// `points` are sorted, within [ta, tb]; each is taken from the step that contains it: the step's
/// end point exactly when it falls there, the method's dense output otherwise.
struct GridSolout<'p> {
    points: Vec<f64>,
    next: usize,
    progress: &'p mut dyn FnMut(f64) -> bool,
    cancelled: bool,
    last_report: f64,
    report_every: f64,
}

impl Solout<f64, Vec<f64>> for &mut GridSolout<'_> {
    fn solout<I>(
        &mut self,
        t_curr: f64,
        t_prev: f64,
        y_curr: &Vec<f64>,
        _y_prev: &Vec<f64>,
        interpolator: &mut I,
        solution: &mut Solution<f64, Vec<f64>>,
    ) -> ControlFlag<f64, Vec<f64>>
    where
        I: Interpolation<f64, Vec<f64>> + ?Sized,
    {
        while let Some(&t) = self.points.get(self.next) {
            let in_step = (t == t_prev && self.next == 0) || (t > t_prev && t <= t_curr);
            if !in_step {
                if t > t_curr {
                    break;
                }
                self.next += 1;
                continue;
            }
            if t == t_curr {
                solution.push(t, y_curr.clone());
            } else {
                match interpolator.interpolate(t) {
                    Ok(y) => solution.push(t, y),
                    Err(_) => return ControlFlag::Terminate,
                }
            }
            self.next += 1;
        }
        if t_curr - self.last_report >= self.report_every {
            self.last_report = t_curr;
            if !(self.progress)(t_curr) {
                self.cancelled = true;
                return ControlFlag::Terminate;
            }
        }
        ControlFlag::Continue
    }
}
