//! # spacearm
//!
//! Dynamics of a planar N-link manipulator with flexible, frictional joints, mounted on a
//! spacecraft whose motion is prescribed, hit by ender force pulses, a sudden joint lock and the
//! capture of a free-flying target — the system of Han, Zhang, Liu & Han (JVE 2013), rederived.
//!
//! ```text
//! M(θ) θ̈ = τ_spring + τ_friction + τ_drive + τ_load + τ_coriolis + τ_base
//! ```
//!
//! A scenario (a TOML file, `docs/scenario.md`) is read and validated into a [`Model`] (static
//! parameters; [`load`], [`load_str`], or [`Model::builder`] from Rust values), and
//! [`simulate`]d into a [`Simulation`]: a [`Trajectory`] of output columns
//! ([`columns::COLUMNS`] lists them with their units), solver statistics and capture records.
//! One evaluation of the equations of motion is [`forward`] on a [`Data`] workspace, which holds
//! the state and every intermediate result; the stages it runs are in [`dynamics`].
//!
//! ```
//! let model = spacearm::load_str(
//!     r#"
//!     duration = 0.5          # s
//!     output_rate = 200.0     # Hz
//!     [[load]]                # a 100 N pulse on the ender, along y, for 0.2 s
//!     start = 0.0
//!     duration = 0.2
//!     force = [0.0, 100.0]
//!     "#,
//!     "pulse.toml",
//! )?;
//! let sim = spacearm::simulate(&model)?;
//! let dy = sim.trajectory.column("ender_dy").expect("a column of the full output");
//! assert_eq!(dy.len(), 101);
//! // the pulse pushes the ender up (+y) while it acts (samples at 5 ms: 0.1 s is sample 20)
//! assert!(dy[20] > 0.0);
//! // and the joints' springs keep it a few centimetres from where it started (the arm: 0.3 m)
//! let peak = dy.iter().fold(0.0f64, |a, x| a.max(x.abs()));
//! assert!(peak > 0.01 && peak < 0.1, "{peak}");
//! // the energy balance closes to integration error
//! let residual = sim.trajectory.column("energy_residual").unwrap();
//! assert!(residual.iter().all(|r| r.abs() < 1e-6));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Public modules
//!
//! | module | what |
//! |---|---|
//! | [`dynamics`] | the stages of [`forward`] (`(&Model, &mut Data)` each), inverse dynamics, Jacobians, the plastic-capture impulse |
//! | [`free_base`] | a free-floating base: its stages of [`forward`], kinetic energy, the generalized Jacobian J* |
//! | [`momentum`] | the system's linear and angular momentum and centre of mass, at a [`Data`] or a given state |
//! | [`columns`] | the table of output columns and [`columns::Selection`] |
//! | [`energy`] | T_rel, V and the energy balance |
//! | [`scenario`] | the file format's types ([`scenario::Scenario`]), [`scenario::parse`] |
//! | [`key_path`] | setting one value of a resolved scenario by its key path (sweeps) |
//! | [`disturbance`] | random base disturbances: the synthesis, its limits |
//! | [`drive`] | joint drives: the saturated PD on a constant or quintic reference, torque tables |
//! | [`tables`] | measured inputs: CSV tables, the linear table and SciPy's not-a-knot spline |
//! | [`modes`], [`linearize`], [`describing`] | modal analysis, the linear model about rest, describing functions of friction |
//! | [`dop853`] | spacearm's DOP853 integrator, usable on its own ([`state::StateVec`] states) |
//!
//! ## Conventions
//! - SI units everywhere; angles in rad.
//! - Frames: W world (inertial), B base (spacecraft), origin O on the axis of joint 1, rotated by
//!   the base angle θ₀ about z. Joint angles are relative; zero position: the arm straight
//!   along the base x axis.
//! - Ender loads are given in W; ender displacements are reported in B, as the ender position
//!   minus its rest position (at θ = θ_rest; (Σ l_i, 0) when every rest angle is 0).
//! - The base acceleration a is the acceleration of O in W (the inertial force on a link is −m a).

/// The version of this library.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

mod base;
mod capture;
mod checks;
#[cfg(test)]
mod closed_form;
pub mod columns;
mod data;
pub mod describing;
pub mod disturbance;
pub mod dop853;
pub mod drive;
pub mod dynamics;
pub mod energy;
mod error;
mod friction;
mod inertia;
pub mod joint_states;
pub mod key_path;
mod kinematics;
mod linalg;
pub mod linearize;
mod loads;
mod model;
pub mod modes;
pub mod momentum;
pub mod scenario;
mod simulate;
mod spring;
pub mod state;
pub mod tables;
mod validation;

pub use base::{BaseMotion, BaseRotation, BaseState, MotionTable};
pub use data::Data;
pub use disturbance::{Channel, Disturbance, DisturbanceSample, Spectrum, SpectrumKind};
pub use drive::{Drive, Reference};
pub use dynamics::{forward, free_base};
pub use error::{ModelError, ModelErrorKind, SimError};
pub use free_base::{Attitude, FreeBase};
pub use friction::{Coefficient, Friction, FrictionLaw};
pub use loads::{Load, LoadPulse, LoadTable, PulseShape};
pub use model::{Analysis, Capture, Joint, Link, Method, Model, Motor, OutputSettings, Solver};
pub use momentum::Momentum;
pub use scenario::{ModelBuilder, ScenarioError, load, load_bytes, load_str};
pub use simulate::{
    CaptureRecord, EVENT_RESOLUTION, Output, SimOptions, Simulation, SolverStats, Trajectory,
    event_times, simulate, simulate_at, simulate_with, simulate_with_progress,
};
pub use validation::{MAX_LINKS, MAX_OUTPUT_BYTES, MAX_SAMPLES};
