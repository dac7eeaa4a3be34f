//! Prescribed motion of the spacecraft base (§2.2 of the paper).
//!
//! The base is much heavier than the arm, so its motion is prescribed and the arm does not move it.
//! Frames: W is the inertial world frame, B the base frame, with origin O on the axis of joint 1
//! and rotated by θ₀(t) about z relative to W, θ₀(0) = 0.
//!
//! The deterministic motion below may carry random disturbances ([`crate::disturbance`]); each
//! adds to one channel (ω_z or a component of a_W) together with its exact integral and
//! derivative, so θ₀, ω_z, α_z (and v_W, a_W) stay consistent.

use crate::disturbance::{Channel, Disturbance};
use crate::loads::LoadPulse;
use crate::tables::CubicSpline;

/// The prescribed base motion.
///
/// ```text
/// a_W(t)  = acceleration                          (m/s², world frame, constant)
/// v_W(t)  = velocity + acceleration·t             (m/s, world frame)
/// ω_z(t)  = A·cos(2π f t + φ)                     (rad/s)
/// θ₀(t)   = A/(2π f)·(sin(2π f t + φ) − sin φ)    (rad; θ₀(0) = 0)
/// α_z(t)  = −2π f·A·sin(2π f t + φ)               (rad/s²)
/// ```
///
/// plus, for every disturbance, δω (its integral δθ₀, its derivative δα) or δa_x, δa_y (their
/// integrals δv_x, δv_y), all zero-integral at t = 0 so that θ₀(0) = 0 and v_W(0) = `velocity`.
///
/// A constant velocity has no inertial effect on the arm (Excitation 1); it is kept so that the
/// output records the case as the paper states it, and for the capture of a target whose velocity
/// is given in the world frame.
///
/// With a measured `motion` (`[base.motion]`) the deterministic part is the table's instead:
/// θ₀, ω_z, α_z and v_W, a_W are the values and derivatives of its splines ([`MotionTable`]);
/// `velocity`, `acceleration` and `rotation` are then zero and `None` (the reader refuses them
/// together), and disturbances still add.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseMotion {
    /// Velocity of O at t = 0, world frame (m/s).
    pub velocity: [f64; 2],
    /// Constant acceleration of O, world frame (m/s²).
    pub acceleration: [f64; 2],
    /// Periodic rotation about z, if any.
    pub rotation: Option<BaseRotation>,
    /// Random disturbances, added to the motion above (realizations drawn when built).
    pub disturbances: Vec<Disturbance>,
    /// A measured motion replacing the deterministic part, if any.
    pub motion: Option<MotionTable>,
}

/// A measured base motion (`[base.motion]`, the columns `t, x, y, angle` of a CSV file): O's
/// world position (m) and the base angle θ₀ (rad) at strictly increasing times (s), each column
/// interpolated by the not-a-knot cubic spline of SciPy's `CubicSpline` (its default), whose
/// first and second derivatives are the velocity and acceleration:
///
/// ```text
/// θ₀ = s_θ(t),  ω_z = s_θ′(t),  α_z = s_θ″(t),   v_W = (s_x′, s_y′),  a_W = (s_x″, s_y″)
/// ```
///
/// The spline is C² (its acceleration is continuous, its jerk jumps at the knots, so every knot
/// is an event). A run must lie inside [t₀, t_last] ([`crate::Model::validate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MotionTable {
    /// t_j (s), ≥ 2 strictly increasing times.
    pub(crate) times: Vec<f64>,
    /// x_j, y_j (m): O in the world frame.
    pub(crate) x: Vec<f64>,
    pub(crate) y: Vec<f64>,
    /// θ₀,j (rad).
    pub(crate) angle: Vec<f64>,
    /// The splines of `x`, `y`, `angle`.
    splines: [CubicSpline; 3],
}

impl MotionTable {
    /// The smallest number of rows a motion table may have: two (SciPy's `CubicSpline` takes
    /// two points as the line through them, three as the parabola, four or more not-a-knot).
    pub const MIN_ROWS: usize = 2;

    /// The table through the given samples (equal lengths, ≥ 2 strictly increasing times;
    /// [`crate::tables::parse_csv`] checks a file's).
    ///
    /// # Panics
    /// If the columns differ in length or have fewer than 2 values.
    pub fn new(times: Vec<f64>, x: Vec<f64>, y: Vec<f64>, angle: Vec<f64>) -> MotionTable {
        let splines = [
            CubicSpline::new(&times, &x),
            CubicSpline::new(&times, &y),
            CubicSpline::new(&times, &angle),
        ];
        MotionTable {
            times,
            x,
            y,
            angle,
            splines,
        }
    }

    /// (value, first, second derivative) of x, y and θ₀ at `t`.
    #[inline]
    pub fn eval(&self, t: f64) -> [[f64; 3]; 3] {
        [
            self.splines[0].eval(t),
            self.splines[1].eval(t),
            self.splines[2].eval(t),
        ]
    }

    /// The first and last time (s).
    pub fn span(&self) -> (f64, f64) {
        (self.times[0], self.times[self.times.len() - 1])
    }

    /// The samples: times t_j (s), x_j, y_j (m), θ₀,j (rad).
    pub fn samples(&self) -> [&[f64]; 4] {
        [&self.times, &self.x, &self.y, &self.angle]
    }
}

/// Periodic base rotation rate `ω_z(t) = rate_amplitude·cos(2π·frequency·t + phase)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseRotation {
    /// A (rad/s).
    pub rate_amplitude: f64,
    /// f (Hz), > 0.
    pub frequency: f64,
    /// φ (rad).
    pub phase: f64,
}

/// The base's motion at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BaseState {
    /// θ₀: rotation of B relative to W (rad).
    pub angle: f64,
    /// ω_z = θ̇₀ (rad/s).
    pub rate: f64,
    /// α_z = θ̈₀ (rad/s²).
    pub alpha: f64,
    /// Acceleration of O, world frame (m/s²).
    pub accel_w: [f64; 2],
    /// Velocity of O, world frame (m/s).
    pub velocity_w: [f64; 2],
}

impl BaseMotion {
    /// A base at rest.
    pub fn at_rest() -> Self {
        BaseMotion {
            velocity: [0.0; 2],
            acceleration: [0.0; 2],
            rotation: None,
            disturbances: vec![],
            motion: None,
        }
    }

    /// The base state at time `t` (s).
    #[inline]
    pub fn state(&self, t: f64) -> BaseState {
        let mut s = BaseState {
            accel_w: self.acceleration,
            velocity_w: [
                self.velocity[0] + self.acceleration[0] * t,
                self.velocity[1] + self.acceleration[1] * t,
            ],
            ..BaseState::default()
        };
        if let Some(m) = &self.motion {
            // θ₀, ω, α and v_W, a_W from the splines
            let [x, y, a] = m.eval(t);
            s.angle = a[0];
            s.rate = a[1];
            s.alpha = a[2];
            s.velocity_w = [x[1], y[1]];
            s.accel_w = [x[2], y[2]];
        }
        if let Some(r) = self.rotation {
            // ω = A cos(Ωt + φ), θ₀ = A/Ω (sin(Ωt + φ) − sin φ), α = −AΩ sin(Ωt + φ)
            let w = 2.0 * std::f64::consts::PI * r.frequency;
            let (sn, cs) = (w * t + r.phase).sin_cos();
            s.rate = r.rate_amplitude * cs;
            s.angle = r.rate_amplitude / w * (sn - r.phase.sin());
            s.alpha = -r.rate_amplitude * w * sn;
        }
        for dist in &self.disturbances {
            // δω, δθ₀ = ∫δω, δα = δω̇; or δa and δv = ∫δa
            let x = dist.sample(t);
            match dist.channel() {
                Channel::RotationRate => {
                    s.angle += x.integral;
                    s.rate += x.value;
                    s.alpha += x.derivative;
                }
                Channel::AccelerationX => {
                    s.accel_w[0] += x.value;
                    s.velocity_w[0] += x.integral;
                }
                Channel::AccelerationY => {
                    s.accel_w[1] += x.value;
                    s.velocity_w[1] += x.integral;
                }
                // forces on a free base: not part of a prescribed motion
                Channel::ForceX | Channel::ForceY | Channel::Torque => {}
            }
        }
        s
    }

    /// The position of O at time `t` (s), world frame (m): velocity·t + ½·acceleration·t² (O at
    /// the origin at t = 0) or, with a measured motion, the table's (x, y) splines; plus the
    /// double integral of every acceleration disturbance ([`Disturbance::double_integral`],
    /// exact sums: for output rows, not for the right-hand side).
    pub fn position(&self, t: f64) -> [f64; 2] {
        let mut p = match &self.motion {
            Some(m) => {
                let [x, y, _] = m.eval(t);
                [x[0], y[0]]
            }
            None => [
                self.velocity[0] * t + 0.5 * self.acceleration[0] * t * t,
                self.velocity[1] * t + 0.5 * self.acceleration[1] * t * t,
            ],
        };
        for dist in &self.disturbances {
            match dist.channel() {
                Channel::AccelerationX => p[0] += dist.double_integral(t),
                Channel::AccelerationY => p[1] += dist.double_integral(t),
                _ => {}
            }
        }
        p
    }

    /// True when the base frame is inertial (no acceleration, no rotation, no disturbance of
    /// non-zero amplitude).
    pub fn is_inertial(&self) -> bool {
        self.motion.is_none()
            && self.acceleration == [0.0, 0.0]
            && self.rotation.is_none_or(|r| r.rate_amplitude == 0.0)
            && self.disturbances.iter().all(Disturbance::is_zero)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_angle_rate_and_acceleration_are_consistent() {
        let b = BaseMotion {
            velocity: [0.0; 2],
            acceleration: [0.0; 2],
            rotation: Some(BaseRotation {
                rate_amplitude: 0.5,
                frequency: 1.3,
                phase: 0.4,
            }),
            disturbances: vec![],
            motion: None,
        };
        assert_eq!(b.state(0.0).angle, 0.0);
        let h = 1e-6;
        for &t in &[0.0, 0.3, 1.7] {
            let (m, c, p) = (b.state(t - h), b.state(t), b.state(t + h));
            assert!(((p.angle - m.angle) / (2.0 * h) - c.rate).abs() < 1e-8);
            assert!(((p.rate - m.rate) / (2.0 * h) - c.alpha).abs() < 1e-7);
        }
    }
}

/// Number of base coordinates (x_O, y_O, θ₀) ahead of the joint angles.
pub const BASE_DOF: usize = 3;

/// A free-floating base (`[base] free = true`): the spacecraft body, its initial rate, its
/// attitude controller and its thrusters. Its initial velocity is `BaseMotion::velocity` (the
/// velocity of O at t = 0, world frame); at t = 0, O is at the world origin and θ₀ = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeBase {
    /// m_B (kg), > 0.
    pub mass: f64,
    /// I_B (kg·m²) about the base's centre of mass, > 0.
    pub inertia: f64,
    /// The mount point O (joint 1) relative to the base's centre of mass, base frame (m).
    pub mount: [f64; 2],
    /// ω(0), the base's angular rate at t = 0 (rad/s).
    pub rate: f64,
    /// A PD attitude controller, if any.
    pub attitude: Option<Attitude>,
    /// Force/moment pulses on the base's centre of mass (thrusters); the force in the world
    /// frame, active on [start, start + duration) like the ender pulses.
    pub loads: Vec<LoadPulse>,
}

/// A PD attitude controller: the torque τ = −k_p (θ₀ − θ_target) − k_d ω on the base body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude {
    /// k_p (N·m/rad), ≥ 0.
    pub kp: f64,
    /// k_d (N·m·s/rad), ≥ 0.
    pub kd: f64,
    /// θ_target (rad).
    pub target: f64,
}

impl Attitude {
    /// The control torque at base angle `angle` (rad) and rate `rate` (rad/s) (N·m).
    #[inline]
    pub fn torque(&self, angle: f64, rate: f64) -> f64 {
        -self.kp * (angle - self.target) - self.kd * rate
    }
}

impl FreeBase {
    /// The base's centre of mass relative to O at base angle `angle`: −R(θ₀)·mount (m, world).
    #[inline]
    pub fn com_from_origin(&self, angle: f64) -> [f64; 2] {
        let (s, c) = angle.sin_cos();
        let [mx, my] = self.mount;
        [-(c * mx - s * my), -(s * mx + c * my)]
    }
}
