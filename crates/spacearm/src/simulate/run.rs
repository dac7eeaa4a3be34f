//! One run's state between pieces and the named steps of the pipeline in [`super::run_pieces`].

use crate::capture;
use crate::columns::Selection;
use crate::dop853::{Dop853, Stats};
use crate::dynamics::forward;
use crate::energy::{kinetic_energy_of, mechanical_energy};
use crate::error::SimError;
use crate::kinematics::rest_ender_base;
use crate::model::Model;
use crate::state::StateVec;

use super::grid::Grid;
use super::integrate::{Tolerances, integrate};
use super::pieces::Piece;
use super::rhs::{Rhs, set_any_state};
use super::rows::{RowContext, write_row};
use super::{CaptureRecord, Simulation, SolverStats, Trajectory};

/// Everything a run carries from one piece to the next, allocated once.
pub(super) struct Run<'a, S> {
    model: &'a Model,
    selection: Selection,
    rhs: Rhs<'a>,
    /// The integrated state at the start of the next piece: θ, θ̇ (a free base: q, q̇), the
    /// joints' own states and, when they are integrated (`integrates_works`), the works W_load, W_base,
    /// W_drive, D_friction.
    y: Vec<f64>,
    /// The output sample times (t_k = k / output_rate, or the caller's of `simulate_at`).
    times: Vec<f64>,
    /// The output, one vector per selected column.
    columns: Vec<Vec<f64>>,
    row: RowContext,
    stats: SolverStats,
    captures: Vec<CaptureRecord>,
    // buffers of one piece, reused: the grid points, the output times and states
    points: Vec<f64>,
    out_t: Vec<f64>,
    out_y: Vec<f64>,
    tolerances: Tolerances,
    dop853: Dop853<S>,
}

impl<'a, S: StateVec> Run<'a, S> {
    /// The run's buffers and the initial state, with (T_rel + V)(0) from one evaluation at t = 0.
    pub(super) fn new(
        model: &'a Model,
        selection: Selection,
        times: Vec<f64>,
    ) -> Result<Self, SimError> {
        let works = if super::integrates_works(model, &selection) {
            crate::energy::WORKS
        } else {
            0
        };
        let joint_states = crate::joint_states::initial(model);
        let y: Vec<f64> = match &model.free_base {
            // O at the origin, θ₀ = 0; v_O and ω at their initial values
            Some(fb) => [0.0, 0.0, 0.0]
                .iter()
                .chain(&model.initial_angles)
                .chain(&[model.base.velocity[0], model.base.velocity[1], fb.rate])
                .chain(&model.initial_rates)
                .chain(&joint_states)
                .copied()
                .chain(std::iter::repeat_n(0.0, works))
                .collect(),
            None => model
                .initial_angles
                .iter()
                .chain(&model.initial_rates)
                .chain(&joint_states)
                .copied()
                .chain(std::iter::repeat_n(0.0, works))
                .collect(),
        };
        let rhs = Rhs::new(model);
        let e0 = {
            let mut d = rhs.data.borrow_mut();
            set_any_state(model, &mut d, 0.0, &y);
            forward(model, &mut d)?;
            mechanical_energy(model, &d)
        };
        let dim = y.len();
        Ok(Run {
            model,
            // (not `vec![…; n]`: cloning an empty vector drops its capacity)
            columns: (0..selection.len())
                .map(|_| Vec::with_capacity(times.len()))
                .collect(),
            selection,
            rhs,
            row: RowContext {
                origin: rest_ender_base(&model.links, &model.joints),
                e0,
                capture_energy: 0.0,
            },
            stats: SolverStats::default(),
            captures: Vec::new(),
            points: Vec::with_capacity(times.len() + 1),
            out_t: Vec::with_capacity(times.len() + 1),
            out_y: Vec::with_capacity((times.len() + 1) * dim),
            tolerances: Tolerances::new(model, dim),
            dop853: Dop853::new(&S::from_slice(&y)),
            times,
            y,
        })
    }

    /// Captures at `t`: merge each target into the last link (and jump θ̇ if plastic; on a
    /// free base q̇, conserving momentum), recording the jump of the kinetic energy.
    pub(super) fn apply_captures(&mut self, t: f64) -> Result<(), SimError> {
        let (model, n, dof) = (self.model, self.model.n(), self.model.dof());
        let tol = super::pieces::event_tolerance(model);
        for c in model.captures.iter().filter(|c| (c.time - t).abs() <= tol) {
            let mut d = self.rhs.data.borrow_mut();
            set_any_state(model, &mut d, t, &self.y);
            forward(model, &mut d)?;
            let before = kinetic_energy_of(model, &d);
            let rates_before = self.y[2 * dof - n..2 * dof].to_vec();
            let base_velocity_before = base_velocity(&d);
            let momentum_before = crate::momentum::momentum(model, &d);
            let mut impulse = [0.0; 2];
            if c.velocity.is_some() {
                if model.free_base.is_some() {
                    let r = capture::plastic_capture_free(&d, c);
                    self.y[dof..2 * dof].copy_from_slice(&r.velocity_after);
                    impulse = r.target_impulse;
                } else {
                    let r = capture::plastic_capture(&d, c);
                    self.y[n..2 * n].copy_from_slice(&r.rates_after);
                    impulse = r.target_impulse;
                }
            }
            let last_link = d.bodies[n - 1];
            d.bodies[n - 1] = capture::attach(&last_link, c);
            set_any_state(model, &mut d, t, &self.y);
            forward(model, &mut d)?;
            let after = kinetic_energy_of(model, &d);
            self.row.capture_energy += after - before;
            self.captures.push(CaptureRecord {
                time: t,
                rates_before,
                rates_after: self.y[2 * dof - n..2 * dof].to_vec(),
                kinetic_before: before,
                kinetic_after: after,
                target_impulse: impulse,
                base_velocity_before,
                base_velocity_after: base_velocity(&d),
                momentum_before,
                momentum_after: crate::momentum::momentum(model, &d),
            });
        }
        Ok(())
    }

    /// The sources that switch at events (load edges, table ends and knots, a free base's
    /// thruster pulses) keep, through `piece` and at its ends, the state they have inside it: at
    /// its midpoint.
    pub(super) fn set_piece(&mut self, piece: &Piece) {
        self.rhs.data.borrow_mut().piece_time = Some(0.5 * (piece.start + piece.end));
    }

    /// Integrate `piece`, collecting the states at its samples and at its end.
    pub(super) fn integrate_piece(
        &mut self,
        piece: &Piece,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<(), SimError> {
        self.points.clear();
        self.points
            .extend_from_slice(&self.times[piece.samples.clone()]);
        self.points.push(piece.end);
        self.out_t.clear();
        self.out_y.clear();
        let mut grid = Grid {
            points: &self.points,
            next: 0,
            dim: self.y.len(),
            out_t: &mut self.out_t,
            out_y: &mut self.out_y,
            progress: &mut *progress,
            cancelled: false,
            last_report: piece.start,
            report_every: self.model.duration / 200.0,
        };
        let y0 = S::from_slice(&self.y);
        let (ta, tb) = (piece.start, piece.end);
        let result = integrate(
            &self.rhs,
            &mut self.dop853,
            &self.tolerances,
            ta,
            tb,
            &y0,
            &mut grid,
        );
        let (cancelled, last_report) = (grid.cancelled, grid.last_report);
        // a failed right-hand side is reported as such, whatever the integrator made of it
        if let Some(e) = self.rhs.failure.borrow_mut().take() {
            return Err(e);
        }
        let piece_stats: Stats = result?;
        if cancelled {
            return Err(SimError::Cancelled { time: last_report });
        }
        self.stats.accepted_steps += piece_stats.accepted;
        self.stats.rejected_steps += piece_stats.rejected;
        self.stats.function_evaluations += piece_stats.evaluations;
        self.stats.segments += 1;
        Ok(())
    }

    /// One output row per sample of `piece`, from the states the integration collected.
    pub(super) fn write_rows(&mut self, piece: &Piece) -> Result<(), SimError> {
        let dim = self.y.len();
        let mut d = self.rhs.data.borrow_mut();
        let states = self.out_t.iter().zip(self.out_y.chunks_exact(dim));
        for (&t, y) in states.take(piece.samples.len()) {
            if !y.iter().all(|x| x.is_finite()) {
                return Err(SimError::NonFinite {
                    time: t,
                    field: "state",
                });
            }
            write_row(
                self.model,
                &mut d,
                (t, y),
                &self.row,
                &self.selection,
                &mut self.columns,
            )?;
        }
        Ok(())
    }

    /// Take the state at the end of `piece` as the start of the next, and report progress.
    pub(super) fn advance(
        &mut self,
        piece: &Piece,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<(), SimError> {
        let dim = self.y.len();
        let tb = piece.end;
        let (tl, yl) = (
            self.out_t.last().copied(),
            self.out_y.chunks_exact(dim).last(),
        );
        match (tl, yl) {
            (Some(t), Some(yl)) if t == tb => self.y.copy_from_slice(yl),
            _ => {
                return Err(SimError::Integrator {
                    time: tl.unwrap_or(piece.start),
                    message: format!(
                        "it stopped before the end of the event-free piece at t = {tb} s (try solver.method = \"dop853\")"
                    ),
                });
            }
        }
        if !self.y.iter().all(|x| x.is_finite()) {
            return Err(SimError::NonFinite {
                time: tb,
                field: "state",
            });
        }
        if !progress(tb) {
            return Err(SimError::Cancelled { time: tb });
        }
        Ok(())
    }

    /// The simulation: the named columns, the statistics and the capture records.
    pub(super) fn finish(self) -> Simulation {
        Simulation {
            trajectory: Trajectory {
                names: self.selection.names(),
                columns: self.columns,
            },
            stats: self.stats,
            captures: self.captures,
        }
    }

    /// The output sample times.
    pub(super) fn times(&self) -> &[f64] {
        &self.times
    }
}

/// (v_O,x, v_O,y, ω) of `d`.
fn base_velocity(d: &crate::data::Data) -> [f64; 3] {
    [d.base.velocity_w[0], d.base.velocity_w[1], d.base.rate]
}
