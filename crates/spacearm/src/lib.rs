//! # spacearm
//!
//! Dynamics of a planar N-link manipulator with flexible, frictional joints, mounted on a
//! spacecraft whose motion is prescribed, hit by ender force pulses, a sudden joint lock and the
//! capture of a free-flying target — the system of Han, Zhang, Liu & Han (JVE 2013), rederived.
//!
//! ```text
//! M(θ) θ̈ = τ_spring + τ_friction + τ_load + τ_coriolis + τ_base
//! ```
//!
//! The flow: a scenario file is parsed into a [`scenario::Scenario`], validated into a [`Model`]
//! (static parameters), and [`simulate`]d with a [`Data`] workspace that holds every
//! intermediate result of [`forward`].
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

pub mod base;
pub mod capture;
mod checks;
pub mod closed_form;
pub mod columns;
pub mod data;
pub mod describing;
pub mod disturbance;
pub mod dop853;
pub mod dynamics;
pub mod energy;
pub mod error;
pub mod friction;
pub mod inertia;
pub mod key_path;
pub mod kinematics;
pub mod linalg;
pub mod linearize;
pub mod loads;
pub mod model;
pub mod modes;
pub mod scenario;
pub mod simulate;
pub mod spring;
pub mod state;
mod validation;

pub use base::{BaseMotion, BaseRotation, BaseState};
pub use data::Data;
pub use disturbance::{Disturbance, DisturbanceSample};
pub use dynamics::forward;
pub use error::{ModelError, ModelErrorKind, SimError};
pub use friction::{Coefficient, Friction, FrictionLaw};
pub use loads::LoadPulse;
pub use model::{Analysis, Capture, Joint, Link, Method, Model, Solver};
pub use simulate::{
    Output, SimOptions, Simulation, SolverStats, Trajectory, simulate, simulate_at, simulate_with,
    simulate_with_progress,
};
pub use validation::{MAX_LINKS, MAX_OUTPUT_BYTES, MAX_SAMPLES};
