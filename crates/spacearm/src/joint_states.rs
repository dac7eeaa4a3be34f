//! The joints' own states, integrated after the coordinates and their rates: the motor angle
//! and rate of a two-mass joint (`[joint.motor]`, [`crate::model::Motor`]) and the bristle
//! deflection of a LuGre friction law ([`crate::Friction::Lugre`]), on the link side or on the
//! motor.
//!
//! The integrated state is y = (q, q̇, s, [works]) with s the joint states in the order of
//! [`layout`]: every motor angle, then every motor rate, then the link-side bristles, then the
//! motors' bristles, each in joint order. A model with neither has none, and y is what it was.

use crate::model::Model;

/// One joint state; the `usize` is the joint index (from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointState {
    /// θ_m (rad): the motor angle of a two-mass joint.
    MotorAngle(usize),
    /// θ̇_m (rad/s): its rate.
    MotorRate(usize),
    /// z (rad): the bristle deflection of the joint's LuGre friction.
    Bristle(usize),
    /// z_m (rad): the bristle deflection of the motor's LuGre friction.
    MotorBristle(usize),
}

impl JointState {
    /// The state's name, as the output column of its value is called (`theta_m1`,
    /// `theta_m1_dot`, `bristle1`, `motor_bristle1`).
    pub fn name(self) -> String {
        match self {
            JointState::MotorAngle(i) => format!("theta_m{}", i + 1),
            JointState::MotorRate(i) => format!("theta_m{}_dot", i + 1),
            JointState::Bristle(i) => format!("bristle{}", i + 1),
            JointState::MotorBristle(i) => format!("motor_bristle{}", i + 1),
        }
    }
}

/// The joint states of `model`, in state order (module docs).
pub fn layout(model: &Model) -> Vec<JointState> {
    let joints = || model.joints.iter().enumerate();
    let motors = || joints().filter(|(_, j)| j.motor.is_some()).map(|(i, _)| i);
    let motor_bristles = joints()
        .filter(|(_, j)| j.motor.as_ref().is_some_and(|m| m.friction.has_state()))
        .map(|(i, _)| JointState::MotorBristle(i));
    motors()
        .map(JointState::MotorAngle)
        .chain(motors().map(JointState::MotorRate))
        .chain(
            joints()
                .filter(|(_, j)| j.friction.has_state())
                .map(|(i, _)| JointState::Bristle(i)),
        )
        .chain(motor_bristles)
        .collect()
}

/// The number of joint states of `model`.
pub fn count(model: &Model) -> usize {
    layout(model).len()
}

/// The joint states' values at t = 0, in state order: θ_m(0) and θ̇_m(0) as
/// `initial.motor_angles` and `initial.motor_rates` give them (else the links' θ(0), θ̇(0)),
/// z(0) as `initial.bristle` gives it (else 0), a motor's bristles at 0.
pub fn initial(model: &Model) -> Vec<f64> {
    let angles = model
        .initial_motor_angles
        .as_ref()
        .unwrap_or(&model.initial_angles);
    let rates = model
        .initial_motor_rates
        .as_ref()
        .unwrap_or(&model.initial_rates);
    layout(model)
        .into_iter()
        .map(|s| match s {
            JointState::MotorAngle(i) => angles[i],
            JointState::MotorRate(i) => rates[i],
            JointState::Bristle(i) => model.initial_bristle.as_ref().map_or(0.0, |z| z[i]),
            JointState::MotorBristle(_) => 0.0,
        })
        .collect()
}
