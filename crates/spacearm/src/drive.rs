//! Joint drives (`[joint.drive]`): a torque source at a joint, written to `d.tau_drive`.
//!
//! A drive adds to the joint's spring and friction, which still act (`stiffness = 0` leaves the
//! drive alone). Two models:
//!
//! - `pd`: a saturated proportional–derivative servo on a reference θ_ref(t),
//!   ```text
//!   τ = clip(k_p (θ_ref − θ) + k_d (θ̇_ref − θ̇), ±τ_max)
//!   ```
//!   with θ_ref a constant `target` or a rest-to-rest quintic profile ([`Reference`]).
//! - `table`: a measured torque τ(t), linear between the given times and zero outside them
//!   ([`crate::tables::LinearTable`]).
//!
//! Events: a profile's start and end, and every time of a table, cut the run into pieces (the
//! reference's higher derivatives and the table's slope jump there). Saturation is a kink in θ
//! and θ̇, not in time; the adaptive step control takes it.
//!
//! Energy: the drive does work W_drive = ∫ θ̇ᵀ τ_drive dt on the arm, an external input in the
//! balance of `docs/model.md` §3 like the ender load's.

use crate::tables::LinearTable;

/// The drive models, by name (one list for the reader, its messages and the resolved file).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveModel {
    /// The saturated PD servo.
    Pd,
    /// A tabulated torque.
    Table,
}

impl DriveModel {
    /// Every model, in the order messages list them.
    pub const ALL: [DriveModel; 2] = [DriveModel::Pd, DriveModel::Table];

    /// The name written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            DriveModel::Pd => "pd",
            DriveModel::Table => "table",
        }
    }

    /// The model called `name`.
    pub fn from_name(name: &str) -> Option<DriveModel> {
        DriveModel::ALL.into_iter().find(|m| m.name() == name)
    }

    /// The keys of `[joint.drive]` this model takes (besides `model`).
    pub fn keys(self) -> &'static [&'static str] {
        match self {
            DriveModel::Pd => &["kp", "kd", "max_torque", "target", "profile"],
            DriveModel::Table => &["times", "torques"],
        }
    }
}

/// The shapes of a reference profile, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProfileShape {
    /// The rest-to-rest quintic 10s³ − 15s⁴ + 6s⁵ (zero rate and acceleration at both ends).
    Quintic,
}

impl ProfileShape {
    /// Every shape.
    pub const ALL: [ProfileShape; 1] = [ProfileShape::Quintic];

    /// The name written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            ProfileShape::Quintic => "quintic",
        }
    }

    /// The shape called `name`.
    pub fn from_name(name: &str) -> Option<ProfileShape> {
        ProfileShape::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The reference θ_ref(t) of a PD drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reference {
    /// A constant angle (rad).
    Target(f64),
    /// A rest-to-rest move from `from` to `to` (rad) during [start, start + duration] (s):
    ///
    /// ```text
    /// θ_ref = from + (to − from)·(10s³ − 15s⁴ + 6s⁵),   s = clamp((t − start)/duration, 0, 1)
    /// θ̇_ref = (to − from)/duration · 30 s²(1 − s)²
    /// ```
    Profile {
        shape: ProfileShape,
        from: f64,
        to: f64,
        start: f64,
        duration: f64,
    },
}

impl Reference {
    /// (θ_ref, θ̇_ref) at time `t` (rad, rad/s).
    #[inline]
    pub fn at(&self, t: f64) -> (f64, f64) {
        match *self {
            Reference::Target(x) => (x, 0.0),
            Reference::Profile {
                shape: ProfileShape::Quintic,
                from,
                to,
                start,
                duration,
            } => {
                let s = ((t - start) / duration).clamp(0.0, 1.0);
                // 10s³ − 15s⁴ + 6s⁵ and its s-derivative 30s²(1 − s)²
                let p = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
                let dp = 30.0 * s * s * (1.0 - s) * (1.0 - s);
                (from + (to - from) * p, (to - from) * dp / duration)
            }
        }
    }

    /// The reference once the motion is over: the target, or the profile's `to`.
    pub fn final_value(&self) -> f64 {
        match *self {
            Reference::Target(x) => x,
            Reference::Profile { to, .. } => to,
        }
    }
}

/// A joint drive; its parameters are checked by [`crate::Model::validate`].
#[derive(Debug, Clone, PartialEq)]
pub enum Drive {
    /// τ = clip(k_p (θ_ref − θ) + k_d (θ̇_ref − θ̇), ±τ_max).
    ///
    /// | symbol | field        | unit      |
    /// |--------|--------------|-----------|
    /// | k_p    | `kp`         | N·m/rad   |
    /// | k_d    | `kd`         | N·m·s/rad |
    /// | τ_max  | `max_torque` | N·m       |
    Pd {
        kp: f64,
        kd: f64,
        /// `None`: no saturation.
        max_torque: Option<f64>,
        reference: Reference,
    },
    /// τ(t) from one channel of torques (N·m), linear between the times, zero outside.
    Table(LinearTable),
}

impl Drive {
    /// The model's name (`pd`, `table`).
    pub fn model(&self) -> DriveModel {
        match self {
            Drive::Pd { .. } => DriveModel::Pd,
            Drive::Table(_) => DriveModel::Table,
        }
    }

    /// The drive torque (N·m) at time `t` on a joint at angle `q` and rate `v`; a table switches
    /// on and off by `inside`, a time inside the piece being integrated
    /// ([`LinearTable::value`]).
    #[inline]
    pub fn torque(&self, t: f64, inside: f64, q: f64, v: f64) -> f64 {
        match self {
            Drive::Pd {
                kp,
                kd,
                max_torque,
                reference,
            } => {
                // τ = k_p (θ_ref − θ) + k_d (θ̇_ref − θ̇), clipped to ±τ_max
                let (r, dr) = reference.at(t);
                let tau = kp * (r - q) + kd * (dr - v);
                match max_torque {
                    Some(m) => tau.clamp(-m, *m),
                    None => tau,
                }
            }
            Drive::Table(table) => table.value(0, t, inside),
        }
    }

    /// The feedback gains (k_p, k_d) of the unsaturated law, as the linear model about rest
    /// sees them: a PD drive's, (0, 0) for a torque table (an open-loop input).
    pub fn gains(&self) -> (f64, f64) {
        match *self {
            Drive::Pd { kp, kd, .. } => (kp, kd),
            Drive::Table(_) => (0.0, 0.0),
        }
    }

    /// The times where the drive's torque or its derivatives jump (s): a profile's start and
    /// end, a table's times.
    pub fn events(&self) -> Vec<f64> {
        match self {
            Drive::Pd {
                reference:
                    Reference::Profile {
                        start, duration, ..
                    },
                ..
            } => vec![*start, start + duration],
            Drive::Pd { .. } => vec![],
            Drive::Table(table) => table.times.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quintic() -> Reference {
        Reference::Profile {
            shape: ProfileShape::Quintic,
            from: 0.2,
            to: 1.2,
            start: 0.5,
            duration: 2.0,
        }
    }

    #[test]
    fn the_quintic_moves_rest_to_rest_and_its_rate_is_its_derivative() {
        let r = quintic();
        assert_eq!(r.at(0.0), (0.2, 0.0));
        assert_eq!(r.at(0.5), (0.2, 0.0));
        assert_eq!(r.at(2.5), (1.2, 0.0));
        assert_eq!(r.at(9.0), (1.2, 0.0));
        // the midpoint: s = ½ gives half the move at the peak rate 15/8·Δ/T
        let (x, v) = r.at(1.5);
        assert!((x - 0.7).abs() < 1e-15 && (v - 15.0 / 8.0 * 1.0 / 2.0).abs() < 1e-15);
        let h = 1e-6;
        for k in 1..40 {
            let t = 0.5 + 2.0 * k as f64 / 40.0;
            let fd = (r.at(t + h).0 - r.at(t - h).0) / (2.0 * h);
            assert!((fd - r.at(t).1).abs() < 1e-8, "{t}");
        }
    }

    #[test]
    fn a_pd_drive_saturates_symmetrically() {
        let d = Drive::Pd {
            kp: 100.0,
            kd: 10.0,
            max_torque: Some(5.0),
            reference: Reference::Target(1.0),
        };
        assert!((d.torque(0.0, 0.0, 0.99, 0.0) - 1.0).abs() < 1e-12);
        assert_eq!(d.torque(0.0, 0.0, 0.0, 0.0), 5.0);
        assert_eq!(d.torque(0.0, 0.0, 2.0, 0.0), -5.0);
        assert_eq!(d.torque(0.0, 0.0, 1.0, 0.3), -3.0);
        assert_eq!(d.events(), Vec::<f64>::new());
    }
}
