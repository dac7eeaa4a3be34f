//! Joint flexibility: the linear torsional spring of eq. (15).

/// Spring torque on one joint, `τ_spring = −k·(θ − θ_rest)` (N·m).
///
/// | symbol  | field                 | unit    |
/// |---------|-----------------------|---------|
/// | k       | `Joint::stiffness`    | N·m/rad |
/// | θ_rest  | `Joint::rest_angle`   | rad     |
///
/// θ_rest is the locked position, written θ₀ in eq. (15) of the paper (where θ₀ also names the
/// base rotation angle; here the two are kept apart).
#[inline]
pub fn spring_torque(stiffness: f64, rest_angle: f64, angle: f64) -> f64 {
    -stiffness * (angle - rest_angle)
}

/// Potential energy of one joint spring, `½·k·(θ − θ_rest)²` (J).
#[inline]
pub fn spring_energy(stiffness: f64, rest_angle: f64, angle: f64) -> f64 {
    let d = angle - rest_angle;
    0.5 * stiffness * d * d
}
