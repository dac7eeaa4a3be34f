//! The validated, static description of a simulation: [`Model`].
//!
//! A `Model` is built once — from a scenario file ([`crate::load`], [`crate::load_str`]), a
//! parsed [`crate::scenario::Scenario`] ([`Model::new`]) or Rust values ([`Model::builder`]) —
//! and every parameter is checked ([`Model::validate`], which [`crate::simulate`] runs again
//! before it integrates); after that, no step of a simulation can fail because of a bad
//! parameter. State and intermediate results live in [`crate::Data`].

use crate::base::BaseMotion;
use crate::base::FreeBase;
use crate::drive::Drive;
use crate::friction::Friction;
use crate::loads::Load;

/// One rigid link of the planar chain.
///
/// | symbol | field     | unit  | meaning                                                    |
/// |--------|-----------|-------|------------------------------------------------------------|
/// | l_i    | `length`  | m     | joint axis i to joint axis i+1 (last link: to the ender E) |
/// | c_i    | `com`     | m     | joint axis i to the mass centre C_i, along the link        |
/// | m_i    | `mass`    | kg    | mass                                                       |
/// | I_i    | `inertia` | kg·m² | moment of inertia about C_i (z axis)                       |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    pub length: f64,
    pub com: f64,
    pub mass: f64,
    pub inertia: f64,
}

impl Link {
    /// A link of the paper's arm (Table 1): l = 0.15 m, c = 0.075 m, m = 2 kg, I = 0.04 kg·m².
    pub const PAPER: Link = Link {
        length: 0.15,
        com: 0.075,
        mass: 2.0,
        inertia: 0.04,
    };
}

/// One flexible, frictional revolute joint; joint i drives link i.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// k_i (N·m/rad), ≥ 0.
    pub stiffness: f64,
    /// θ_rest,i (rad): the locked position of eq. (15).
    pub rest_angle: f64,
    /// Friction law of the joint.
    pub friction: Friction,
    /// A torque source at the joint (`[joint.drive]`), if any; with a motor it acts on the
    /// motor.
    pub drive: Option<Drive>,
    /// The motor behind the joint's spring (`[joint.motor]`, a two-mass joint), if any; without
    /// one the spring's other end is locked at `rest_angle`.
    pub motor: Option<Motor>,
}

/// The motor side of a two-mass flexible joint (Spong's model, IEEE J. Robot. Autom. 1987):
/// the motor angle θ_m is a state, the joint's spring acts between it and the link,
///
/// ```text
/// J_m θ̈_m = τ_drive − k (θ_m − θ) − f_m(θ̇_m)
/// ```
///
/// and the link side sees τ_spring = k (θ_m − θ). The rotor's mass is part of the links'; its
/// inertia is reflected through the gear to the joint side, and its gyroscopic coupling with
/// the link's rotation is neglected (Spong's assumption: J_m carries only the rotor's own spin).
#[derive(Debug, Clone, PartialEq)]
pub struct Motor {
    /// J_m (kg·m²), reflected to the joint side, > 0.
    pub inertia: f64,
    /// f_m: friction on the motor rate θ̇_m (any law, LuGre included).
    pub friction: Friction,
}

impl Joint {
    /// A joint of the paper (§3.1): k = 250 N·m/rad, θ_rest = 0, friction of eq. (14).
    pub const PAPER: Joint = Joint {
        stiffness: 250.0,
        rest_angle: 0.0,
        friction: Friction::PAPER,
        drive: None,
        motor: None,
    };
}

/// A free-flying target that becomes part of the last link at `time` (§2.3 of the paper).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capture {
    /// t_c (s).
    pub time: f64,
    /// m_t (kg), > 0.
    pub mass: f64,
    /// I_t (kg·m²) about the target's own mass centre, ≥ 0.
    pub inertia: f64,
    /// d (m): distance of the target's centre beyond the ender, along the last link.
    pub offset: f64,
    /// Target velocity before capture, world frame (m/s). `None`: the target arrives moving with
    /// its attachment point, so joint rates are continuous; `Some`: a perfectly plastic capture
    /// with a jump of joint rates (see [`crate::capture::plastic_capture`]).
    pub velocity: Option<[f64; 2]>,
    /// Target angular velocity before capture (rad/s, world z); used only with `velocity`.
    pub angular_velocity: f64,
}

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Dormand–Prince 8(5,3), adaptive, 7th-order dense output (the default).
    Dop853,
    /// Dormand–Prince 5(4), adaptive, 4th-order dense output.
    Dopri5,
    /// Classical 4th-order Runge–Kutta, fixed step, cubic Hermite dense output.
    Rk4,
    /// Radau IIA of order 5 (Hairer & Wanner's RADAU5), implicit, adaptive, for stiff problems
    /// (stiff joints, LuGre bristles); Jacobian by finite differences.
    Radau5,
}

impl Method {
    /// Every method, in the order the scenario reader lists them: one list drives the reader, its
    /// "expected one of" message and the resolved scenario.
    pub const ALL: [Method; 4] = [Method::Dop853, Method::Dopri5, Method::Rk4, Method::Radau5];

    /// The method's name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Method::Dop853 => "dop853",
            Method::Dopri5 => "dopri5",
            Method::Rk4 => "rk4",
            Method::Radau5 => "radau5",
        }
    }

    /// The method called `name` in a scenario file.
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }

    /// True for the methods with error control (`rtol`, `atol`); false for fixed-step RK4.
    pub fn is_adaptive(self) -> bool {
        self != Method::Rk4
    }
}

/// Integrator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solver {
    pub method: Method,
    /// Relative tolerance of the adaptive methods, > 0.
    pub rtol: f64,
    /// Absolute tolerance of the adaptive methods (rad and rad/s), > 0.
    pub atol: f64,
    /// RK4: the step (s). Adaptive methods: the largest step allowed (s).
    pub step: f64,
    /// Largest number of steps in one event-free segment.
    pub max_steps: usize,
    /// True when `step` was not given and holds the method's default (RK4: 1e-3 s; adaptive:
    /// the duration). A resolved scenario then leaves `step` out, so that changing the method
    /// or the duration (in a sweep, say) gets the new default rather than the old value.
    pub step_is_default: bool,
}

/// Settings of the response metrics (`[analysis]`); they change no simulated value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Analysis {
    /// Length of the tail window over which final offsets and amplitudes are taken (s), > 0.
    pub tail: f64,
    /// Half-width of the settling band as a fraction of the signal's peak |x|, > 0.
    pub band: f64,
    /// Number of dominant frequencies reported per signal, ≥ 1.
    pub dominant_count: usize,
    /// True when `tail` was not given (min(1 s, duration)); a resolved scenario then leaves it out.
    pub tail_is_default: bool,
    /// Highest frequency of every spectrum, spectrogram and PSD figure (Hz), > 0; `None`: the
    /// smaller of 2× the highest undamped mode and the output's Nyquist frequency.
    pub max_frequency: Option<f64>,
}

impl Default for Analysis {
    fn default() -> Self {
        Analysis {
            tail: 1.0,
            band: 0.02,
            dominant_count: 3,
            tail_is_default: true,
            max_frequency: None,
        }
    }
}

/// The static, validated description of one simulation.
///
/// Its fields are public to read (like MuJoCo's `mjModel`); to change one, build a variant
/// ([`Model::to_builder`]) so that it is validated and the defaults that follow it follow it.
///
/// ```
/// use spacearm::Model;
///
/// let m = spacearm::load_str("duration = 1.0\noutput_rate = 100.0\n", "case.toml")?;
/// assert_eq!((m.name.as_str(), m.n(), m.sample_count()), ("case", 2, 101));
/// assert_eq!(m.links[0], spacearm::Link::PAPER);
/// let joint = spacearm::Joint { stiffness: 500.0, ..spacearm::Joint::PAPER };
/// let stiffer = m.to_builder().arm(&m.links, &[joint.clone(), joint]).build()?;
/// assert_eq!(stiffer.joints[1].stiffness, 500.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Case name (for output only).
    pub name: String,
    /// Links from the base outwards; N = `links.len()` ≥ 1.
    pub links: Vec<Link>,
    /// Joints; `joints.len()` = N.
    pub joints: Vec<Joint>,
    /// Prescribed base motion. With a free base: only its `velocity` (of O at t = 0) and its
    /// `disturbances` (the force and torque channels) are used.
    pub base: BaseMotion,
    /// The free-floating base (`[base] free = true`); `None`: the base motion is prescribed.
    pub free_base: Option<FreeBase>,
    /// Ender loads: pulses and tables.
    pub loads: Vec<Load>,
    /// Captures, sorted by time.
    pub captures: Vec<Capture>,
    /// θ(0) (rad).
    pub initial_angles: Vec<f64>,
    /// θ̇(0) (rad/s).
    pub initial_rates: Vec<f64>,
    /// θ_m(0) (rad, N values; used at the joints with a motor): `None`, the links' θ(0).
    pub initial_motor_angles: Option<Vec<f64>>,
    /// θ̇_m(0) (rad/s, N values; used at the joints with a motor): `None`, the links' θ̇(0).
    pub initial_motor_rates: Option<Vec<f64>>,
    /// z(0) of the link-side LuGre bristles (rad, N values; used at the joints with LuGre
    /// friction): `None`, 0. A motor's LuGre bristles start at 0.
    pub initial_bristle: Option<Vec<f64>>,
    /// Simulated time (s), > 0.
    pub duration: f64,
    /// Output sample rate (Hz): samples at t_k = k/output_rate, k = 0..=⌊duration·output_rate⌋.
    pub output_rate: f64,
    /// Integrator settings.
    pub solver: Solver,
    /// Response-metric settings.
    pub analysis: Analysis,
    /// What the time series holds and how it is written (`[output]`).
    pub output: OutputSettings,
}

/// `[output]`: the columns of the time series and its file format.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OutputSettings {
    /// The groups and columns to output ([`crate::columns::Selection::parse`]); `None`: every
    /// column.
    pub columns: Option<Vec<String>>,
    /// The file format of the time series.
    pub format: Format,
}

impl Model {
    /// Number of links (and joints) N.
    pub fn n(&self) -> usize {
        self.links.len()
    }

    /// Number of generalized coordinates: N for a prescribed base, N + 3 for a free one
    /// (x_O, y_O, θ₀ ahead of the joint angles).
    pub fn dof(&self) -> usize {
        self.n()
            + if self.free_base.is_some() {
                crate::base::BASE_DOF
            } else {
                0
            }
    }

    /// True when the base is free-floating.
    pub fn is_free(&self) -> bool {
        self.free_base.is_some()
    }

    /// Number of output samples.
    pub fn sample_count(&self) -> usize {
        // ⌊T·rate⌋ + 1 samples, so the last one is at or before T (a relative 1e-12 absorbs the
        // rounding of products such as 8.0 × 1000.0 that are integers in exact arithmetic)
        (self.duration * self.output_rate * (1.0 + 1e-12)).floor() as usize + 1
    }

    /// The output sample times t_k = k / output_rate.
    pub fn sample_times(&self) -> Vec<f64> {
        (0..self.sample_count())
            .map(|k| k as f64 / self.output_rate)
            .collect()
    }

    /// The paper's arm (Table 1, §3.1) at rest, with no base motion and no loads, output at
    /// 1 kHz, the default solver: [`Model::builder`] with nothing else set.
    ///
    /// # Panics
    /// If `duration` is not a positive number of seconds.
    pub fn paper_arm(duration: f64) -> Model {
        Model::builder(duration, 1000.0)
            .name("paper-arm")
            .build()
            .expect("the paper's arm is valid for a positive duration")
    }
}

/// The file formats of a time series (`[output] format`, `--format`): one list drives the
/// scenario reader, its "expected one of" message and the CLI's flag.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum Format {
    /// `timeseries.csv`: a header of column names, one row per sample, shortest round-trip
    /// decimals.
    #[default]
    Csv,
    /// `timeseries.parquet`: one DOUBLE column per output column, zstd-compressed.
    Parquet,
    /// `timeseries.npz`: a NumPy archive with one 1-D float64 array per column.
    Npz,
}

impl Format {
    /// Every format, in the order of the messages.
    pub const ALL: [Format; 3] = [Format::Csv, Format::Parquet, Format::Npz];

    /// The format's name as written in scenario files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Parquet => "parquet",
            Format::Npz => "npz",
        }
    }

    /// The format called `name`.
    pub fn from_name(name: &str) -> Option<Format> {
        Format::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Every name, for messages and the CLI's possible values.
    pub const NAMES: [&'static str; 3] = ["csv", "parquet", "npz"];
}
