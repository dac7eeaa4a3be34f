//! Ender load pulses (eqs. 7–8 of the paper).

/// A force/moment pulse on the ender, active on `[start, start + duration)`.
///
/// ```text
/// F_s(t) = F,  M_s(t) = M_z   for start ≤ t < start + duration;   0 otherwise
/// ```
///
/// The force is given in the world frame W (as the paper's Fx, Fy "along the global axes") and acts
/// at the ender point E; the moment is about z. Its generalized force is `τ_load = J_Eᵀ F + M_z·1`
/// (see [`crate::dynamics`]). The pulse is open at its end so that a pulse ending where another
/// starts never counts twice; the simulator never steps across either edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadPulse {
    /// t₁ (s).
    pub start: f64,
    /// Δt (s), > 0.
    pub duration: f64,
    /// F = (F_x, F_y), world frame (N).
    pub force: [f64; 2],
    /// M_z (N·m).
    pub moment: f64,
}

impl LoadPulse {
    /// The time the pulse ends (s).
    pub fn end(&self) -> f64 {
        self.start + self.duration
    }

    /// True when the pulse acts at time `t`.
    pub fn is_active(&self, t: f64) -> bool {
        t >= self.start && t < self.end()
    }
}

impl LoadPulse {
    /// The total ender load of all `pulses` active at `t`: (F world frame in N, M_z in N·m).
    pub fn total(pulses: &[LoadPulse], t: f64) -> ([f64; 2], f64) {
        total_load(pulses, t)
    }
}

/// The total ender load of all pulses active at `t`: (F world frame in N, M_z in N·m).
pub(crate) fn total_load(pulses: &[LoadPulse], t: f64) -> ([f64; 2], f64) {
    let mut f = [0.0; 2];
    let mut m = 0.0;
    for p in pulses.iter().filter(|p| p.is_active(t)) {
        f[0] += p.force[0];
        f[1] += p.force[1];
        m += p.moment;
    }
    (f, m)
}
