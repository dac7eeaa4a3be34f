//! Time integration: piecewise between events, with dense output onto the output grid.
//!
//! Events are the start and end of every load pulse, every time of a load or drive table or of a
//! measured base motion, the start and end of every drive profile, and every capture. The
//! interval [0, T] is cut at every event time and each piece is integrated separately, so no step
//! ever straddles a discontinuity of the right-hand side; captures are applied between pieces.
//! Output samples t_k = k/output_rate are interpolated by the method's dense output; a sample
//! that falls exactly on an event time belongs to the piece that starts there (it shows the
//! state just after). Each piece [t_a, t_b] is integrated with `Data::piece_time` = (t_a + t_b)/2,
//! so the sources that switch at its ends (pulses, table ends) keep the state they have inside
//! it up to and including t_a and t_b. Events closer than [`EVENT_RESOLUTION`]·max(1 s, T) are
//! one event (the first): the times of two tables that should coincide rarely do to the last bit.
//!
//! The integrated state is y = (θ, θ̇, W_load, W_base, W_drive, D_friction) (for a free base
//! (q, q̇, …) with q = (x_O, y_O, θ₀, θ), [`crate::dynamics::free_base`]): the last four are the work of
//! the ender loads, of the base's inertial forces (a free base: of its actuators) and of the
//! joint drives, and the energy dissipated by friction, integrated alongside the motion (with
//! tolerances that let them not influence the step size) for the energy balance. Without energy
//! columns ([`Output::Ender`]) they are left out and y = (θ, θ̇).
//!
//! At each output sample, the row computes only the stages its columns need
//! ([`crate::columns`]): the lean output needs the base-frame kinematics alone, the full output
//! one more [`crate::forward`] evaluation, the ender's motion and the energy balance.
//!
//! DOP853 is spacearm's own ([`crate::dop853`]: Hairer's algorithm and dense output); DOPRI5 and RK4
//! come from the `differential-equations` crate. The DOP853 of that crate (0.7.0) is not used:
//! its dense output nests s and 1 − s the wrong way round in the higher-order terms, so samples
//! between steps were far less accurate than the steps (docs/model.md §6).

mod grid;
mod integrate;
mod pieces;
mod rhs;
mod rows;
mod run;

use crate::columns::{ENDER, Selection};
use crate::error::{ModelError, SimError};
use crate::model::{Method, Model};
use crate::state::StateVec;

use pieces::pieces;
pub use pieces::{EVENT_RESOLUTION, event_times};
use run::Run;

/// What the output trajectory holds.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Output {
    /// Every column of [`crate::columns::COLUMNS`] that applies to the model
    /// ([`Selection::full`]): state, ender kinematics, base motion, loads, torques by source, the
    /// energy balance, momentum, and the motors and bristles where the model has them (one extra
    /// evaluation of the model per sample).
    #[default]
    Full,
    /// Only `t`, the joint angles and rates, `ender_dx` and `ender_dy` (kinematics only): for
    /// ensembles, sweeps and benchmarks.
    Ender,
    /// The columns of a [`Selection`] (`[output] columns`, `spacearm run --columns`); each
    /// sample computes only the stages they need.
    Columns(Selection),
}

impl Output {
    /// The columns of this output for `model` (a [`Output::Columns`] selection as it is:
    /// [`simulate_with`] refuses one made for another number of links).
    pub fn selection(&self, model: &Model) -> Selection {
        match self {
            Output::Full => Selection::full(model),
            Output::Ender => Selection::named(model.n(), &ENDER),
            Output::Columns(s) => s.clone(),
        }
    }

    /// The output `model`'s `[output] columns` ask for: [`Output::Full`] when it names none.
    pub fn of_model(model: &Model) -> Result<Output, SimError> {
        match &model.output.columns {
            None => Ok(Output::Full),
            Some(names) => Selection::parse(model.n(), names)
                .map(Output::Columns)
                .map_err(|e| SimError::InvalidModel(crate::validation::columns_error(e))),
        }
    }
}

/// Options of [`simulate_with`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SimOptions {
    /// The output columns.
    pub output: Output,
}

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
    /// Kinetic energy before and after (J): relative to the base for a prescribed base, the
    /// system's in the inertial frame for a free one.
    pub kinetic_before: f64,
    pub kinetic_after: f64,
    /// Impulse received by the target, world frame (N·s); zero for a rate-continuous capture.
    pub target_impulse: [f64; 2],
    /// (v_O,x, v_O,y, ω) before and after (m/s, rad/s): continuous for a prescribed base, jumps
    /// with a plastic capture on a free base.
    pub base_velocity_before: [f64; 3],
    pub base_velocity_after: [f64; 3],
    /// The system's momentum before (without the target) and after (with it).
    pub momentum_before: crate::momentum::Momentum,
    pub momentum_after: crate::momentum::Momentum,
}

/// A named table of sampled signals, one column per signal, all of the same length.
///
/// ```
/// let model = spacearm::Model::paper_arm(0.1);
/// let lean = spacearm::SimOptions { output: spacearm::Output::Ender };
/// let sim = spacearm::simulate_with(&model, &lean, &mut |_| true)?;
/// let t = &sim.trajectory;
/// assert_eq!(t.names, ["t", "theta1", "theta2", "theta1_dot", "theta2_dot", "ender_dx", "ender_dy"]);
/// assert_eq!((t.len(), t.column("t").unwrap()[100]), (101, 0.1));
/// assert!(t.column("kinetic_energy").is_none()); // a column of the full output only
/// # Ok::<(), spacearm::SimError>(())
/// ```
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
///
/// ```
/// // a target captured at 0.1 s by an arm at rest: joint rates stay zero, no energy jump
/// let model = spacearm::load_str(
///     "duration = 0.2\noutput_rate = 100.0\n[[capture]]\ntime = 0.1\nmass = 1.0\n",
///     "capture.toml",
/// )?;
/// let sim = spacearm::simulate(&model)?;
/// assert_eq!((sim.captures.len(), sim.stats.segments), (1, 2));
/// assert_eq!(sim.captures[0].kinetic_after, 0.0);
/// assert!(sim.stats.accepted_steps > 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// The sampled output.
    pub trajectory: Trajectory,
    /// Solver statistics.
    pub stats: SolverStats,
    /// One record per capture.
    pub captures: Vec<CaptureRecord>,
}

/// Simulate `model` over [0, duration].
///
/// The output holds the columns of the model's `[output] columns` (every column when it names
/// none).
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
    let output = Output::of_model(model)?;
    simulate_with(model, &SimOptions { output }, progress)
}

/// Simulate `model` with `options`, reporting progress as [`simulate_with_progress`] does.
///
/// The state is a fixed-size array up to 22 components (2D + 4 with energy columns; D = N for a
/// prescribed base, N + 3 for a free one: D ≤ 9, so N ≤ 6 links on a free base; the integration
/// then allocates nothing per step or per sample) and a `Vec` beyond.
pub fn simulate_with(
    model: &Model,
    options: &SimOptions,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Simulation, SimError> {
    model.validate().map_err(SimError::InvalidModel)?;
    run_at(model, options, model.sample_times(), progress)
}

/// [`simulate_with`] with the output samples at `times` (s) instead of the grid
/// t_k = k/output_rate: the integrator's dense output at any instants (`spacearm fit` compares
/// a simulation with a measurement at its own times). `times` must be non-decreasing and inside
/// [0, duration], else [`SimError::OutputTimes`]; as on the grid, a sample at an event time
/// shows the state just after the event.
pub fn simulate_at(
    model: &Model,
    options: &SimOptions,
    times: &[f64],
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Simulation, SimError> {
    model.validate().map_err(SimError::InvalidModel)?;
    let bad = times
        .iter()
        .enumerate()
        .find(|&(k, &t)| !(0.0..=model.duration).contains(&t) || (k > 0 && t < times[k - 1]));
    if let Some((index, &time)) = bad {
        return Err(SimError::OutputTimes { index, time });
    }
    run_at(model, options, times.to_vec(), progress)
}

/// Integrate with output at `times` (checked), choosing the state's storage.
fn run_at(
    model: &Model,
    options: &SimOptions,
    times: Vec<f64>,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Simulation, SimError> {
    let selection = options.output.selection(model);
    if selection.links() != model.n() {
        return Err(SimError::InvalidModel(ModelError::invalid(
            "output.columns",
            format!(
                "the selection was made for {} links but the arm has {}",
                selection.links(),
                model.n()
            ),
        )));
    }
    // energy columns integrate the works too (2D + 4 components, D = N for a prescribed base,
    // N + 3 for a free one)
    let works = integrates_works(model, &selection);
    let len = 2 * model.dof()
        + crate::joint_states::count(model)
        + if works { crate::energy::WORKS } else { 0 };
    macro_rules! by_length {
        ($($len:literal)*) => {
            match len {
                $($len => run_pieces::<[f64; $len]>(model, selection, times, progress),)*
                _ => run_pieces::<Vec<f64>>(model, selection, times, progress),
            }
        };
    }
    by_length!(2 4 5 6 7 8 9 10 11 12 13 14 16 18 20 22)
}

/// The pipeline: for every event-free piece, apply its captures, set its sources, integrate it,
/// write its output rows and carry its end state over to the next.
fn run_pieces<S: StateVec>(
    model: &Model,
    selection: Selection,
    times: Vec<f64>,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Simulation, SimError> {
    let mut run = Run::<S>::new(model, selection, times)?;
    for piece in pieces(model, run.times()) {
        run.apply_captures(piece.start)?;
        run.set_piece(&piece);
        run.integrate_piece(&piece, progress)?;
        run.write_rows(&piece)?;
        run.advance(&piece, progress)?;
    }
    Ok(run.finish())
}

/// Whether a run of `model` with `selection` integrates the works of the energy balance
/// (W_load, W_base, W_drive, D_friction) with the motion: when energy columns are selected,
/// and always with DOPRI5 and RADAU5. Those methods (from `differential-equations`) average
/// their error norm over every component, so the works, although out of error control, would
/// change their steps, and the motion would depend on the columns chosen. spacearm's DOP853
/// counts only the components under error control and RK4 takes fixed steps: there the works
/// are integrated only when needed, and the motion is the same whatever the columns.
pub(crate) fn integrates_works(model: &Model, selection: &Selection) -> bool {
    selection.needs() >= crate::columns::Stage::Energy
        || matches!(model.solver.method, Method::Dopri5 | Method::Radau5)
}
