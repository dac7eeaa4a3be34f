//! The scenario file as written: serde types that mirror the TOML tables (every key optional
//! where the file may omit it, unknown keys refused). Reading them into a [`crate::Model`] is
//! `build.rs`'s job, writing a model back out `resolve.rs`'s.

use serde::{Deserialize, Serialize};

/// A scenario file as written.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub duration: f64,
    pub output_rate: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<InitialSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<BaseSpec>,
    #[serde(default, rename = "link", skip_serializing_if = "Vec::is_empty")]
    pub links: Vec<LinkSpec>,
    #[serde(default, rename = "joint", skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<JointSpec>,
    #[serde(default, rename = "load", skip_serializing_if = "Vec::is_empty")]
    pub loads: Vec<LoadSpec>,
    #[serde(default, rename = "capture", skip_serializing_if = "Vec::is_empty")]
    pub captures: Vec<CaptureSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analysis: Option<AnalysisSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output: Option<OutputSpec>,
}

/// `[output]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub columns: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<String>,
}

/// `[analysis]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tail: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dominant_count: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_frequency: Option<f64>,
}

/// `[solver]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u64>,
}

/// `[[link]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    pub length: f64,
    pub com: f64,
    pub mass: f64,
    pub inertia: f64,
}

/// `[[joint]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    pub stiffness: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_angle: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drive: Option<DriveSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor: Option<MotorSpec>,
}

/// `[joint.motor]`: a two-mass joint's motor side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorSpec {
    pub inertia: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionSpec>,
}

/// `[joint.drive]`: `model` selects the drive; only its keys are allowed.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveSpec {
    pub model: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kp: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kd: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_torque: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<ProfileSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub times: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torques: Option<Vec<f64>>,
}

/// `[joint.drive.profile]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProfileSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<String>,
    pub from: f64,
    pub to: f64,
    pub start: f64,
    pub duration: f64,
}

/// `[joint.friction]`: `model` selects the law; the other keys are its coefficients.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    pub model: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscous: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stribeck: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb_sharpness: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stribeck_sharpness: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_friction: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stribeck_velocity: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoothing: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma0: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma1: Option<f64>,
}

/// `[initial]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angles: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rates: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_angles: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_rates: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bristle: Option<Vec<f64>>,
}

/// `[base]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSpec {
    /// `true`: a free-floating base (the keys `mass` … `load` apply); `false` (the default):
    /// the prescribed base (`acceleration` and `rotation` apply).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mount: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<RotationSpec>,
    #[serde(default, rename = "disturbance", skip_serializing_if = "Vec::is_empty")]
    pub disturbances: Vec<DisturbanceSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude: Option<AttitudeSpec>,
    #[serde(default, rename = "load", skip_serializing_if = "Vec::is_empty")]
    pub loads: Vec<LoadSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<MotionSpec>,
}

/// `[base.attitude]`: a free base's PD attitude controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttitudeSpec {
    pub kp: f64,
    pub kd: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<f64>,
}

/// `[base.motion]`: a measured base motion, from a file or written out.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// A CSV file with the columns `t, x, y, angle`, relative to the scenario file; read by
    /// [`crate::scenario::load_str_with`] into `table`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// The same columns written out (`[base.motion.table]`), as a resolved scenario has them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<MotionTableSpec>,
}

/// `[base.motion.table]`: the columns of a motion file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionTableSpec {
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub angle: Vec<f64>,
}

/// `[base.rotation]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotationSpec {
    pub rate_amplitude: f64,
    pub frequency: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<f64>,
}

/// `[[base.disturbance]]`: `spectrum` selects the PSD shape; only that shape's keys are allowed.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    pub channel: String,
    pub spectrum: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub high: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bandwidth: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequencies: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub psd: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms: Option<f64>,
    pub seed: u64,
}

/// `[[load]]`: a pulse (`start`, `duration`, `force`, `moment`, `shape`) or a table (`file`,
/// or `[load.table]` written out).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<String>,
    /// A CSV file with the columns `t, fx, fy, mz`, relative to the scenario file; read by
    /// [`crate::scenario::load_str_with`] into `table`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// The same columns written out (`[load.table]`), as a resolved scenario has them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<LoadTableSpec>,
}

/// `[load.table]`: the columns of a load file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadTableSpec {
    pub t: Vec<f64>,
    pub fx: Vec<f64>,
    pub fy: Vec<f64>,
    pub mz: Vec<f64>,
}

/// `[[capture]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptureSpec {
    pub time: f64,
    pub mass: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_velocity: Option<f64>,
}

impl FrictionSpec {
    /// The coefficient keys of `[joint.friction]` with their values, in the order the table
    /// declares them (the union of every law's keys; [`crate::FrictionLaw::coefficients`] says
    /// which belong to which law).
    pub fn coefficients(&self) -> [(&'static str, Option<f64>); 10] {
        [
            ("sigma0", self.sigma0),
            ("sigma1", self.sigma1),
            ("viscous", self.viscous),
            ("coulomb", self.coulomb),
            ("stribeck", self.stribeck),
            ("coulomb_sharpness", self.coulomb_sharpness),
            ("stribeck_sharpness", self.stribeck_sharpness),
            ("static_friction", self.static_friction),
            ("stribeck_velocity", self.stribeck_velocity),
            ("smoothing", self.smoothing),
        ]
    }

    /// Set the coefficient called `key` (one of [`FrictionSpec::coefficients`]'s keys).
    ///
    /// # Panics
    /// For any other key (a friction law with a coefficient this table has no field for).
    pub fn set_coefficient(&mut self, key: &str, value: f64) {
        let field = match key {
            "viscous" => &mut self.viscous,
            "coulomb" => &mut self.coulomb,
            "stribeck" => &mut self.stribeck,
            "coulomb_sharpness" => &mut self.coulomb_sharpness,
            "stribeck_sharpness" => &mut self.stribeck_sharpness,
            "static_friction" => &mut self.static_friction,
            "stribeck_velocity" => &mut self.stribeck_velocity,
            "smoothing" => &mut self.smoothing,
            "sigma0" => &mut self.sigma0,
            "sigma1" => &mut self.sigma1,
            other => panic!("[joint.friction] has no key `{other}`"),
        };
        *field = Some(value);
    }
}

impl DisturbanceSpec {
    /// Which spectrum keys are given, in the order the table declares them (every shape's keys;
    /// [`crate::disturbance::SpectrumKind::keys`] says which belong to which shape).
    pub fn given_keys(&self) -> [(&'static str, bool); 6] {
        [
            ("low", self.low.is_some()),
            ("high", self.high.is_some()),
            ("centre", self.centre.is_some()),
            ("bandwidth", self.bandwidth.is_some()),
            ("frequencies", self.frequencies.is_some()),
            ("psd", self.psd.is_some()),
        ]
    }
}
