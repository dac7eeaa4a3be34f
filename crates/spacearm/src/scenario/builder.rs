//! [`ModelBuilder`]: a validated model from Rust values, through the same defaults and checks as
//! a scenario file (it fills a [`Scenario`] and calls [`Model::new`]).

use crate::base::FreeBase;
use crate::base::{BaseMotion, BaseRotation};
use crate::error::ModelError;
use crate::loads::Load;
use crate::model::{Capture, Joint, Link, Method, Model};

use super::resolve::{base_spec, capture_spec, joint_spec, link_spec, load_spec};
use super::spec::{AnalysisSpec, BaseSpec, InitialSpec, Scenario, SolverSpec};

/// Builds a [`Model`] with the defaults of a scenario file (the paper's arm, a base at rest, no
/// loads or captures, DOP853 at rtol 1e-9) for whatever is not set; [`ModelBuilder::build`]
/// validates it as [`Model::new`] does.
///
/// ```
/// use spacearm::{LoadPulse, Method, Model, PulseShape};
///
/// let model = Model::builder(2.0, 500.0)
///     .initial_rates(&[1.0, -0.5])
///     .load(LoadPulse {
///         start: 0.0,
///         duration: 0.2,
///         force: [0.0, 100.0],
///         moment: 0.0,
///         shape: PulseShape::Rectangle,
///     })
///     .method(Method::Dop853)
///     .tolerances(1e-10, 1e-13)
///     .build()?;
/// assert_eq!((model.n(), model.sample_count()), (2, 1001));
/// // a variant of a model: start from it
/// let shorter = model.to_builder().duration(1.0).build()?;
/// assert_eq!(shorter.analysis.tail, 1.0);
/// # Ok::<(), spacearm::ModelError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ModelBuilder {
    spec: Scenario,
}

impl Model {
    /// A builder for a run of `duration` s with output samples at `output_rate` Hz.
    pub fn builder(duration: f64, output_rate: f64) -> ModelBuilder {
        ModelBuilder {
            spec: Scenario {
                duration,
                output_rate,
                ..Scenario::default()
            },
        }
    }

    /// A builder holding this model (its resolved scenario), to build a variant of it. Defaults
    /// that follow other values (`solver.step`, `analysis.tail`) follow them again.
    pub fn to_builder(&self) -> ModelBuilder {
        ModelBuilder {
            spec: self.to_scenario(),
        }
    }
}

impl ModelBuilder {
    /// The case name (for output only).
    pub fn name(mut self, name: &str) -> Self {
        self.spec.name = Some(name.into());
        self
    }

    /// The simulated time T (s).
    pub fn duration(mut self, duration: f64) -> Self {
        self.spec.duration = duration;
        self
    }

    /// The output sample rate (Hz).
    pub fn output_rate(mut self, rate: f64) -> Self {
        self.spec.output_rate = rate;
        self
    }

    /// The arm: N links from the base outwards and their N joints. The initial angles and rates
    /// become N zeros unless set (after this call).
    pub fn arm(mut self, links: &[Link], joints: &[Joint]) -> Self {
        self.spec.links = links.iter().map(link_spec).collect();
        self.spec.joints = joints.iter().map(joint_spec).collect();
        self.spec.initial = None;
        self
    }

    /// θ(0) (rad), one per link.
    pub fn initial_angles(mut self, angles: &[f64]) -> Self {
        self.initial().angles = Some(angles.to_vec());
        self
    }

    /// θ̇(0) (rad/s), one per link.
    pub fn initial_rates(mut self, rates: &[f64]) -> Self {
        self.initial().rates = Some(rates.to_vec());
        self
    }

    /// The whole base motion (its disturbances are drawn again, from their parameters).
    pub fn base(mut self, base: &BaseMotion) -> Self {
        self.spec.base = Some(base_spec(base, None));
        self
    }

    /// A periodic base rotation.
    pub fn rotation(mut self, rotation: BaseRotation) -> Self {
        self.base_table().rotation = base_spec(
            &BaseMotion {
                rotation: Some(rotation),
                ..BaseMotion::at_rest()
            },
            None,
        )
        .rotation;
        self
    }

    /// A constant base acceleration, world frame (m/s²).
    pub fn acceleration(mut self, acceleration: [f64; 2]) -> Self {
        self.base_table().acceleration = Some(acceleration.to_vec());
        self
    }

    /// A free-floating base ([`FreeBase`]: `[base] free = true`, its body, initial rate,
    /// attitude control and thruster pulses), replacing any prescribed acceleration and
    /// rotation; the initial velocity of O and the disturbances (which must then be force or
    /// torque channels) stay as set.
    pub fn free_base(mut self, free_base: &FreeBase) -> Self {
        let free = base_spec(&BaseMotion::at_rest(), Some(free_base));
        let t = self.base_table();
        (t.free, t.mass, t.inertia, t.mount, t.rate) =
            (free.free, free.mass, free.inertia, free.mount, free.rate);
        (t.attitude, t.loads) = (free.attitude, free.loads);
        (t.acceleration, t.rotation) = (None, None);
        self
    }

    /// One more ender load: a [`crate::LoadPulse`] or a [`crate::LoadTable`].
    pub fn load(mut self, load: impl Into<Load>) -> Self {
        self.spec.loads.push(load_spec(&load.into()));
        self
    }

    /// One more capture.
    pub fn capture(mut self, capture: Capture) -> Self {
        self.spec.captures.push(capture_spec(&capture));
        self
    }

    /// The integration method.
    pub fn method(mut self, method: Method) -> Self {
        self.solver().method = Some(method.name().into());
        self
    }

    /// The relative and absolute tolerances of the adaptive methods.
    pub fn tolerances(mut self, rtol: f64, atol: f64) -> Self {
        let s = self.solver();
        (s.rtol, s.atol) = (Some(rtol), Some(atol));
        self
    }

    /// RK4's step, or the adaptive methods' largest step (s).
    pub fn step(mut self, step: f64) -> Self {
        self.solver().step = Some(step);
        self
    }

    /// The most steps in one event-free piece.
    pub fn max_steps(mut self, max_steps: u64) -> Self {
        self.solver().max_steps = Some(max_steps);
        self
    }

    /// The tail window of the response metrics (s).
    pub fn tail(mut self, tail: f64) -> Self {
        self.spec
            .analysis
            .get_or_insert_with(AnalysisSpec::default)
            .tail = Some(tail);
        self
    }

    /// The validated model, with every default filled in.
    ///
    /// # Errors
    /// The first [`ModelError`] of [`Model::new`], with the key path a scenario file would have.
    pub fn build(&self) -> Result<Model, ModelError> {
        let mut model = Model::new(&self.spec)?;
        if self.spec.name.is_none() {
            model.name = "model".into();
        }
        Ok(model)
    }

    fn initial(&mut self) -> &mut InitialSpec {
        self.spec.initial.get_or_insert_with(InitialSpec::default)
    }

    fn base_table(&mut self) -> &mut BaseSpec {
        self.spec.base.get_or_insert_with(BaseSpec::default)
    }

    fn solver(&mut self) -> &mut SolverSpec {
        self.spec.solver.get_or_insert_with(SolverSpec::default)
    }
}
