//! Writing a [`Model`] back out as a [`Scenario`] with every default filled in (except the
//! defaults that depend on other keys: `solver.step` and `analysis.tail`, left out when they were
//! not given), so that the resolved file reproduces the same model.

use crate::base::BaseMotion;
use crate::base::FreeBase;
use crate::disturbance::{Disturbance, Spectrum};
use crate::drive::{Drive, Reference};
use crate::friction::Friction;
use crate::loads::{Load, LoadPulse};
use crate::model::{Analysis, Capture, Joint, Link, Model, OutputSettings, Solver};

use super::spec::{
    AnalysisSpec, AttitudeSpec, BaseSpec, CaptureSpec, DisturbanceSpec, DriveSpec, FrictionSpec,
    InitialSpec, JointSpec, LinkSpec, LoadSpec, LoadTableSpec, MotionSpec, MotionTableSpec,
    MotorSpec, OutputSpec, ProfileSpec, RotationSpec, Scenario, SolverSpec,
};

impl Model {
    /// The scenario with every default written out; `Model::new(&m.to_scenario())` gives `m` back.
    pub fn to_scenario(&self) -> Scenario {
        Scenario {
            name: Some(self.name.clone()),
            duration: self.duration,
            output_rate: self.output_rate,
            solver: Some(solver_spec(&self.solver)),
            initial: Some(InitialSpec {
                angles: Some(self.initial_angles.clone()),
                rates: Some(self.initial_rates.clone()),
                motor_angles: self.initial_motor_angles.clone(),
                motor_rates: self.initial_motor_rates.clone(),
                bristle: self.initial_bristle.clone(),
            }),
            base: Some(base_spec(&self.base, self.free_base.as_ref())),
            links: self.links.iter().map(link_spec).collect(),
            joints: self.joints.iter().map(joint_spec).collect(),
            loads: self.loads.iter().map(load_spec).collect(),
            captures: self.captures.iter().map(capture_spec).collect(),
            analysis: Some(analysis_spec(&self.analysis)),
            output: output_spec(&self.output),
        }
    }

    /// The resolved scenario as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.to_scenario())
            .unwrap_or_else(|e| format!("# could not serialize: {e}\n"))
    }
}

/// `[solver]`; `step` only when it was given (its default follows the method and duration).
fn solver_spec(s: &Solver) -> SolverSpec {
    SolverSpec {
        method: Some(s.method.name().into()),
        rtol: Some(s.rtol),
        atol: Some(s.atol),
        step: (!s.step_is_default).then_some(s.step),
        max_steps: Some(s.max_steps as u64),
    }
}

/// `[base]` with its rotation and disturbances, or its measured motion written out (a resolved
/// scenario reads no file); for a free base its body, rate, attitude control and loads, and no
/// prescribed acceleration.
pub(super) fn base_spec(b: &BaseMotion, free: Option<&FreeBase>) -> BaseSpec {
    let measured = b.motion.is_some();
    BaseSpec {
        free: free.map(|_| true),
        mass: free.map(|f| f.mass),
        inertia: free.map(|f| f.inertia),
        mount: free.map(|f| f.mount.to_vec()),
        velocity: (!measured).then(|| b.velocity.to_vec()),
        rate: free.map(|f| f.rate),
        attitude: free.and_then(|f| f.attitude).map(|a| AttitudeSpec {
            kp: a.kp,
            kd: a.kd,
            target: Some(a.target),
        }),
        loads: free.iter().flat_map(|f| &f.loads).map(pulse_spec).collect(),
        acceleration: (free.is_none() && !measured).then(|| b.acceleration.to_vec()),
        rotation: b.rotation.map(|r| RotationSpec {
            rate_amplitude: r.rate_amplitude,
            frequency: r.frequency,
            phase: Some(r.phase),
        }),
        disturbances: b.disturbances.iter().map(disturbance_spec).collect(),
        motion: b.motion.as_ref().map(|m| MotionSpec {
            file: None,
            table: Some(MotionTableSpec {
                t: m.times.clone(),
                x: m.x.clone(),
                y: m.y.clone(),
                angle: m.angle.clone(),
            }),
        }),
    }
}

/// One `[[link]]`.
pub(super) fn link_spec(l: &Link) -> LinkSpec {
    LinkSpec {
        length: l.length,
        com: l.com,
        mass: l.mass,
        inertia: l.inertia,
    }
}

/// One `[[joint]]` with its friction law and drive.
pub(super) fn joint_spec(j: &Joint) -> JointSpec {
    JointSpec {
        stiffness: j.stiffness,
        rest_angle: Some(j.rest_angle),
        friction: Some(friction_spec(&j.friction)),
        drive: j.drive.as_ref().map(drive_spec),
        motor: j.motor.as_ref().map(|m| MotorSpec {
            inertia: m.inertia,
            friction: Some(friction_spec(&m.friction)),
        }),
    }
}

/// `[joint.drive]` of a drive: its model and keys.
fn drive_spec(d: &Drive) -> DriveSpec {
    let mut s = DriveSpec {
        model: d.model().name().into(),
        ..Default::default()
    };
    match d {
        Drive::Pd {
            kp,
            kd,
            max_torque,
            reference,
        } => {
            s.kp = Some(*kp);
            s.kd = Some(*kd);
            s.max_torque = *max_torque;
            match *reference {
                Reference::Target(x) => s.target = Some(x),
                Reference::Profile {
                    shape,
                    from,
                    to,
                    start,
                    duration,
                } => {
                    s.profile = Some(ProfileSpec {
                        shape: Some(shape.name().into()),
                        from,
                        to,
                        start,
                        duration,
                    });
                }
            }
        }
        Drive::Table(t) => {
            s.times = Some(t.times.clone());
            s.torques = Some(t.channels[0].clone());
        }
    }
    s
}

/// One pulse (`[[load]]`, `[[base.load]]`) with its shape.
pub(super) fn pulse_spec(p: &LoadPulse) -> LoadSpec {
    LoadSpec {
        start: Some(p.start),
        duration: Some(p.duration),
        force: Some(p.force.to_vec()),
        moment: Some(p.moment),
        shape: Some(p.shape.name().into()),
        ..Default::default()
    }
}

/// One `[[load]]`: a pulse with its shape, or a table written out.
pub(super) fn load_spec(l: &Load) -> LoadSpec {
    match l {
        Load::Pulse(p) => pulse_spec(p),
        Load::Table(t) => {
            let c = &t.table.channels;
            LoadSpec {
                table: Some(LoadTableSpec {
                    t: t.table.times.clone(),
                    fx: c[0].clone(),
                    fy: c[1].clone(),
                    mz: c[2].clone(),
                }),
                ..Default::default()
            }
        }
    }
}

/// One `[[capture]]`; the target's velocities only for a plastic capture.
pub(super) fn capture_spec(c: &Capture) -> CaptureSpec {
    CaptureSpec {
        time: c.time,
        mass: c.mass,
        inertia: Some(c.inertia),
        offset: Some(c.offset),
        velocity: c.velocity.map(|v| v.to_vec()),
        angular_velocity: c.velocity.map(|_| c.angular_velocity),
    }
}

/// `[output]`, only when it differs from the default (every column, CSV), so that the resolved
/// scenario of a file without it is unchanged.
fn output_spec(o: &OutputSettings) -> Option<OutputSpec> {
    (o != &OutputSettings::default()).then(|| OutputSpec {
        columns: o.columns.clone(),
        format: Some(o.format.name().into()),
    })
}

/// `[analysis]`; `tail` only when it was given (its default follows the duration).
fn analysis_spec(a: &Analysis) -> AnalysisSpec {
    AnalysisSpec {
        tail: (!a.tail_is_default).then_some(a.tail),
        band: Some(a.band),
        dominant_count: Some(a.dominant_count as u64),
        max_frequency: a.max_frequency,
    }
}

/// `[joint.friction]` of a law: its name and every coefficient.
fn friction_spec(f: &Friction) -> FrictionSpec {
    let mut s = FrictionSpec {
        model: f.model_name().into(),
        ..Default::default()
    };
    for (c, value) in f.coefficients() {
        s.set_coefficient(c.key, value);
    }
    s
}

/// `[[base.disturbance]]` of a disturbance: names, its spectrum's keys, rms and seed.
fn disturbance_spec(d: &Disturbance) -> DisturbanceSpec {
    let mut s = DisturbanceSpec {
        channel: d.channel().name().into(),
        spectrum: d.spectrum().name().into(),
        rms: d.rms(),
        seed: d.seed(),
        ..Default::default()
    };
    match d.spectrum() {
        Spectrum::Band { low, high } => {
            s.low = Some(*low);
            s.high = Some(*high);
        }
        Spectrum::Peak { centre, bandwidth } => {
            s.centre = Some(*centre);
            s.bandwidth = Some(*bandwidth);
        }
        Spectrum::Table { frequencies, psd } => {
            s.frequencies = Some(frequencies.clone());
            s.psd = Some(psd.clone());
        }
    }
    s
}
