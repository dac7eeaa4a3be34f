//! Ender loads (eqs. 7–8 of the paper): force and moment pulses, and measured load tables.
//!
//! Every load is given in the world frame W (as the paper's Fx, Fy "along the global axes"),
//! acts at the ender point E (the moment about z), and adds to the others; its generalized force
//! is `τ_load = J_Eᵀ F + M_z·1` ([`crate::dynamics::load_torque`]). A load switches on and off
//! at its edges like a pulse, on half-open intervals [start, end) so that two loads that meet
//! never add at the shared instant; the simulator cuts the run at every edge (and at a table's
//! every time), and takes the on/off state of each load from a time inside the piece it
//! integrates ([`crate::Data::piece_time`]).

use crate::tables::LinearTable;

/// The time profile of a pulse, by name (one list for the reader and its messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PulseShape {
    /// F and M_z constant on the pulse (eqs. 7–8; the default).
    #[default]
    Rectangle,
    /// F·sin(π(t − start)/duration) and M_z·sin(…) on the pulse: a smooth impact.
    HalfSine,
}

impl PulseShape {
    /// Every shape, in the order messages list them.
    pub const ALL: [PulseShape; 2] = [PulseShape::Rectangle, PulseShape::HalfSine];

    /// The name written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            PulseShape::Rectangle => "rectangle",
            PulseShape::HalfSine => "half-sine",
        }
    }

    /// The shape called `name`.
    pub fn from_name(name: &str) -> Option<PulseShape> {
        PulseShape::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// A force/moment pulse on the ender, acting on `[start, start + duration)`.
///
/// ```text
/// rectangle:  F_s(t) = F,               M_s(t) = M_z                 for start ≤ t < start + duration
/// half-sine:  F_s(t) = F·sin(π τ),      M_s(t) = M_z·sin(π τ),  τ = (t − start)/duration
/// ```
/// and zero otherwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadPulse {
    /// t₁ (s).
    pub start: f64,
    /// Δt (s), > 0.
    pub duration: f64,
    /// F = (F_x, F_y), world frame (N): the constant value, or the half-sine's peak.
    pub force: [f64; 2],
    /// M_z (N·m), likewise.
    pub moment: f64,
    /// The time profile on the pulse.
    pub shape: PulseShape,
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

    /// The factor of F and M_z at time `t` of a piece holding the time `inside` (on or off by
    /// `inside`).
    #[inline]
    pub fn factor(&self, t: f64, inside: f64) -> f64 {
        if !self.is_active(inside) {
            return 0.0;
        }
        match self.shape {
            PulseShape::Rectangle => 1.0,
            PulseShape::HalfSine => (std::f64::consts::PI * (t - self.start) / self.duration).sin(),
        }
    }
}

/// A measured ender load: F_x, F_y (N, world) and M_z (N·m) at the table's times (s), linear
/// between them and zero outside [t₀, t_last) (the columns `t, fx, fy, mz` of a CSV file).
#[derive(Debug, Clone, PartialEq)]
pub struct LoadTable {
    /// The channels F_x, F_y, M_z, in that order.
    pub table: LinearTable,
}

/// One `[[load]]`: a pulse or a table.
#[derive(Debug, Clone, PartialEq)]
pub enum Load {
    Pulse(LoadPulse),
    Table(LoadTable),
}

impl From<LoadPulse> for Load {
    fn from(p: LoadPulse) -> Load {
        Load::Pulse(p)
    }
}

impl From<LoadTable> for Load {
    fn from(t: LoadTable) -> Load {
        Load::Table(t)
    }
}

impl Load {
    /// (F in N, world; M_z in N·m) at time `t` of a piece holding the time `inside`.
    #[inline]
    pub fn value(&self, t: f64, inside: f64) -> ([f64; 2], f64) {
        match self {
            Load::Pulse(p) => {
                let k = p.factor(t, inside);
                ([k * p.force[0], k * p.force[1]], k * p.moment)
            }
            Load::Table(LoadTable { table }) => (
                [table.value(0, t, inside), table.value(1, t, inside)],
                table.value(2, t, inside),
            ),
        }
    }

    /// The times where the load switches or its slope jumps (s).
    pub fn events(&self) -> Vec<f64> {
        match self {
            Load::Pulse(p) => vec![p.start, p.end()],
            Load::Table(t) => t.table.times.clone(),
        }
    }
}

impl Load {
    /// The total ender load of all `loads` at `t` (one instant: every load on or off by `t`
    /// itself): (F world frame in N, M_z in N·m).
    pub fn total(loads: &[Load], t: f64) -> ([f64; 2], f64) {
        total_load(loads, t)
    }
}

/// The total ender load at `t` (one instant: every load on or off by `t` itself), (F world
/// frame in N, M_z in N·m).
pub(crate) fn total_load(loads: &[Load], t: f64) -> ([f64; 2], f64) {
    sum(loads, t, t)
}

/// The total of `pulses` (a free base's thrusters) at `t` of a piece holding the time `inside`:
/// (F world frame in N, M_z in N·m).
#[inline]
pub(crate) fn pulse_sum(pulses: &[LoadPulse], t: f64, inside: f64) -> ([f64; 2], f64) {
    let mut f = [0.0; 2];
    let mut m = 0.0;
    for p in pulses {
        let k = p.factor(t, inside);
        f[0] += k * p.force[0];
        f[1] += k * p.force[1];
        m += k * p.moment;
    }
    (f, m)
}

/// The total ender load at `t` of a piece holding the time `inside`.
#[inline]
pub(crate) fn sum(loads: &[Load], t: f64, inside: f64) -> ([f64; 2], f64) {
    let mut f = [0.0; 2];
    let mut m = 0.0;
    for l in loads {
        let (fl, ml) = l.value(t, inside);
        f[0] += fl[0];
        f[1] += fl[1];
        m += ml;
    }
    (f, m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_half_sine_rises_and_falls_on_its_pulse() {
        let p = Load::Pulse(LoadPulse {
            start: 1.0,
            duration: 0.5,
            force: [2.0, -4.0],
            moment: 1.0,
            shape: PulseShape::HalfSine,
        });
        assert_eq!(p.value(0.9, 0.9), ([0.0, 0.0], 0.0));
        assert_eq!(p.value(1.0, 1.0), ([0.0, 0.0], 0.0));
        let (f, m) = p.value(1.25, 1.25);
        assert!(
            (f[0] - 2.0).abs() < 1e-15 && (f[1] + 4.0).abs() < 1e-15 && (m - 1.0).abs() < 1e-15
        );
        // off at its end for one instant; the piece ending there sees sin(π) ≈ 0
        assert_eq!(p.value(1.5, 1.5), ([0.0, 0.0], 0.0));
        assert!(p.value(1.5, 1.25).0[1].abs() < 1e-15);
        assert_eq!(p.events(), vec![1.0, 1.5]);
    }
}
