//! Joint friction laws.
//!
//! Every law is an odd, smooth function `f(v)` of the joint rate `v` (rad/s) giving the friction
//! torque magnitude (N·m); the generalized friction force on the joint is `τ_friction = −f(v)`.
//! All laws satisfy `f(v)·v ≥ 0` (friction only dissipates; a property test checks it).
//!
//! One law has a state of its own: LuGre ([`Friction::Lugre`]), whose bristle deflection z is
//! integrated with the motion ([`Friction::lugre`] gives its torque and ż); its `f(v)` is the
//! steady-state (sliding) curve.

/// A joint friction law with its coefficients. Coefficients are validated by
/// [`crate::Model::validate`] (each ≥ 0, those marked in [`FrictionLaw::coefficients`] > 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Friction {
    /// No friction: `f(v) = 0`.
    None,
    /// Eq. (14) of the paper, exactly:
    ///
    /// ```text
    /// f(v) = B_v·v + B_f1·(1 − 2/(1 + e^{2ω₁v})) + B_f2·(1 − 2/(1 + e^{2ω₂v}))
    ///      = B_v·v + B_f1·tanh(ω₁·v) + B_f2·tanh(ω₂·v)
    /// ```
    ///
    /// | symbol | field                 | unit        |
    /// |--------|-----------------------|-------------|
    /// | B_v    | `viscous`             | N·m·s/rad   |
    /// | B_f1   | `coulomb`             | N·m         |
    /// | B_f2   | `stribeck`            | N·m         |
    /// | ω₁     | `coulomb_sharpness`   | s/rad       |
    /// | ω₂     | `stribeck_sharpness`  | s/rad       |
    ///
    /// Note: despite its name, the B_f2 term *adds* to the Coulomb level; it does not produce the
    /// drop of friction with speed of a classical Stribeck curve (see [`Friction::Stribeck`]).
    StribeckTanh {
        viscous: f64,
        coulomb: f64,
        stribeck: f64,
        coulomb_sharpness: f64,
        stribeck_sharpness: f64,
    },
    /// Viscous plus Coulomb friction with a smoothed sign:
    ///
    /// ```text
    /// f(v) = B_v·v + F_c·tanh(v / v_ε)
    /// ```
    ///
    /// `smoothing` is v_ε (rad/s): below it the Coulomb part ramps linearly through zero.
    ViscousCoulomb {
        viscous: f64,
        coulomb: f64,
        smoothing: f64,
    },
    /// The classical Stribeck curve with a smoothed sign, plus viscous friction:
    ///
    /// ```text
    /// f(v) = [F_c + (F_s − F_c)·exp(−(v/v_s)²)]·tanh(v / v_ε) + B_v·v
    /// ```
    ///
    /// `static_friction` F_s ≥ `coulomb` F_c gives the breakaway peak at low speed; `stribeck_velocity`
    /// v_s (rad/s) its width; `smoothing` v_ε (rad/s) the regularisation of sign(v).
    Stribeck {
        viscous: f64,
        coulomb: f64,
        static_friction: f64,
        stribeck_velocity: f64,
        smoothing: f64,
    },
    /// The LuGre model (Canudas de Wit, Olsson, Åström & Lischinsky, IEEE TAC 1995), with a
    /// bristle deflection z (rad) as a state of its own:
    ///
    /// ```text
    /// ż = v − σ₀ |v| z / g(v),   g(v) = F_c + (F_s − F_c) e^{−(v/v_s)²}
    /// f = σ₀ z + σ₁ ż + σ₂ v
    /// ```
    ///
    /// | symbol | field               | unit      |
    /// |--------|---------------------|-----------|
    /// | σ₀     | `sigma0`            | N·m/rad   |
    /// | σ₁     | `sigma1`            | N·m·s/rad |
    /// | σ₂     | `viscous`           | N·m·s/rad |
    /// | F_c    | `coulomb`           | N·m       |
    /// | F_s    | `static_friction`   | N·m       |
    /// | v_s    | `stribeck_velocity` | rad/s     |
    ///
    /// Below F_s a joint sticks: the bristles deflect by about τ/σ₀ (pre-sliding) and return
    /// when the torque is removed; at F_s it breaks away. [`Friction::torque`] gives the
    /// steady-state curve g(v)·sign(v) + σ₂ v (ż = 0); the simulation uses [`Friction::lugre`].
    Lugre {
        sigma0: f64,
        sigma1: f64,
        viscous: f64,
        coulomb: f64,
        static_friction: f64,
        stribeck_velocity: f64,
    },
}

impl Friction {
    /// The paper's joint friction (§3.1): eq. (14) with B_v = 1.5, B_f1 = B_f2 = 0.2, ω₁ = ω₂ = 1.
    pub const PAPER: Friction = Friction::StribeckTanh {
        viscous: 1.5,
        coulomb: 0.2,
        stribeck: 0.2,
        coulomb_sharpness: 1.0,
        stribeck_sharpness: 1.0,
    };

    /// Friction torque magnitude f(v) in N·m at joint rate `v` in rad/s (the generalized force is −f).
    #[inline]
    pub fn torque(&self, v: f64) -> f64 {
        match *self {
            Friction::None => 0.0,
            Friction::StribeckTanh {
                viscous,
                coulomb,
                stribeck,
                coulomb_sharpness,
                stribeck_sharpness,
            } => {
                // f = B_v v + B_f1 tanh(ω1 v) + B_f2 tanh(ω2 v); one tanh when ω1 = ω2
                if coulomb_sharpness == stribeck_sharpness {
                    viscous * v + (coulomb + stribeck) * (coulomb_sharpness * v).tanh()
                } else {
                    viscous * v
                        + coulomb * (coulomb_sharpness * v).tanh()
                        + stribeck * (stribeck_sharpness * v).tanh()
                }
            }
            Friction::ViscousCoulomb {
                viscous,
                coulomb,
                smoothing,
            } => viscous * v + coulomb * (v / smoothing).tanh(),
            Friction::Stribeck {
                viscous,
                coulomb,
                static_friction,
                stribeck_velocity,
                smoothing,
            } => {
                let r = v / stribeck_velocity;
                (coulomb + (static_friction - coulomb) * (-r * r).exp()) * (v / smoothing).tanh()
                    + viscous * v
            }
            Friction::Lugre { viscous, .. } => {
                // steady state: σ₀ z = g(v) sign(v), ż = 0
                if v == 0.0 {
                    0.0
                } else {
                    self.lugre_level(v).copysign(v) + viscous * v
                }
            }
        }
    }

    /// True for a law with a state of its own (LuGre's bristle deflection).
    #[inline]
    pub fn has_state(&self) -> bool {
        matches!(self, Friction::Lugre { .. })
    }

    /// LuGre's g(v) = F_c + (F_s − F_c)·e^{−(v/v_s)²} (N·m); 0 for the other laws.
    #[inline]
    fn lugre_level(&self, v: f64) -> f64 {
        match *self {
            Friction::Lugre {
                coulomb,
                static_friction,
                stribeck_velocity,
                ..
            } => {
                let r = v / stribeck_velocity;
                coulomb + (static_friction - coulomb) * (-r * r).exp()
            }
            _ => 0.0,
        }
    }

    /// LuGre at joint rate `v` (rad/s) and bristle deflection `z` (rad): the friction torque
    /// magnitude f (N·m; the generalized force is −f) and ż (rad/s). For the laws without a
    /// state, (f(v), 0).
    #[inline]
    pub fn lugre(&self, v: f64, z: f64) -> (f64, f64) {
        match *self {
            Friction::Lugre {
                sigma0,
                sigma1,
                viscous,
                ..
            } => {
                // ż = v − σ₀|v|z/g(v); g ≥ F_c, and F_s > 0 or F_c > 0 is checked at validation
                let zdot = v - sigma0 * v.abs() * z / self.lugre_level(v);
                (sigma0 * z + sigma1 * zdot + viscous * v, zdot)
            }
            _ => (self.torque(v), 0.0),
        }
    }

    /// The stiffness of the law at rest (N·m/rad): LuGre's bristles σ₀ (at rest, ż = v, so
    /// z − z(0) follows the joint angle and σ₀ z acts as a spring); 0 for the other laws.
    pub fn stiffness_at_rest(&self) -> f64 {
        match *self {
            Friction::Lugre { sigma0, .. } => sigma0,
            _ => 0.0,
        }
    }

    /// Slope df/dv at v = 0 (N·m·s/rad): the equivalent viscous damping of the linearized joint.
    pub fn slope_at_rest(&self) -> f64 {
        match *self {
            Friction::None => 0.0,
            Friction::StribeckTanh {
                viscous,
                coulomb,
                stribeck,
                coulomb_sharpness,
                stribeck_sharpness,
            } => viscous + coulomb * coulomb_sharpness + stribeck * stribeck_sharpness,
            Friction::ViscousCoulomb {
                viscous,
                coulomb,
                smoothing,
            } => viscous + coulomb / smoothing,
            Friction::Stribeck {
                viscous,
                static_friction,
                smoothing,
                ..
            } => viscous + static_friction / smoothing,
            // f = σ₀ z + (σ₁ + σ₂) v to first order about (v, z) = (0, 0), with ż = v
            Friction::Lugre {
                sigma1, viscous, ..
            } => sigma1 + viscous,
        }
    }

    /// The law (its name and coefficient keys).
    pub fn law(&self) -> FrictionLaw {
        match self {
            Friction::None => FrictionLaw::None,
            Friction::StribeckTanh { .. } => FrictionLaw::StribeckTanh,
            Friction::ViscousCoulomb { .. } => FrictionLaw::ViscousCoulomb,
            Friction::Stribeck { .. } => FrictionLaw::Stribeck,
            Friction::Lugre { .. } => FrictionLaw::Lugre,
        }
    }

    /// The law's name as written in scenario files.
    pub fn model_name(&self) -> &'static str {
        self.law().name()
    }

    /// The coefficients, in the order of [`FrictionLaw::coefficients`], with their values.
    pub fn coefficients(&self) -> Vec<(&'static Coefficient, f64)> {
        let values: &[f64] = match self {
            Friction::None => &[],
            Friction::StribeckTanh {
                viscous,
                coulomb,
                stribeck,
                coulomb_sharpness,
                stribeck_sharpness,
            } => &[
                *viscous,
                *coulomb,
                *stribeck,
                *coulomb_sharpness,
                *stribeck_sharpness,
            ],
            Friction::ViscousCoulomb {
                viscous,
                coulomb,
                smoothing,
            } => &[*viscous, *coulomb, *smoothing],
            Friction::Stribeck {
                viscous,
                coulomb,
                static_friction,
                stribeck_velocity,
                smoothing,
            } => &[
                *viscous,
                *coulomb,
                *static_friction,
                *stribeck_velocity,
                *smoothing,
            ],
            Friction::Lugre {
                sigma0,
                sigma1,
                viscous,
                coulomb,
                static_friction,
                stribeck_velocity,
            } => &[
                *sigma0,
                *sigma1,
                *viscous,
                *coulomb,
                *static_friction,
                *stribeck_velocity,
            ],
        };
        self.law()
            .coefficients()
            .iter()
            .zip(values.iter().copied())
            .collect()
    }

    /// The law `law` with the coefficient values `values`, one per [`FrictionLaw::coefficients`]
    /// entry and in that order.
    ///
    /// # Panics
    /// If `values` has another length than the law's coefficient list.
    pub fn from_coefficients(law: FrictionLaw, values: &[f64]) -> Friction {
        assert_eq!(
            values.len(),
            law.coefficients().len(),
            "{law:?}: coefficients"
        );
        match law {
            FrictionLaw::None => Friction::None,
            FrictionLaw::StribeckTanh => Friction::StribeckTanh {
                viscous: values[0],
                coulomb: values[1],
                stribeck: values[2],
                coulomb_sharpness: values[3],
                stribeck_sharpness: values[4],
            },
            FrictionLaw::ViscousCoulomb => Friction::ViscousCoulomb {
                viscous: values[0],
                coulomb: values[1],
                smoothing: values[2],
            },
            FrictionLaw::Stribeck => Friction::Stribeck {
                viscous: values[0],
                coulomb: values[1],
                static_friction: values[2],
                stribeck_velocity: values[3],
                smoothing: values[4],
            },
            FrictionLaw::Lugre => Friction::Lugre {
                sigma0: values[0],
                sigma1: values[1],
                viscous: values[2],
                coulomb: values[3],
                static_friction: values[4],
                stribeck_velocity: values[5],
            },
        }
    }
}

/// The friction laws by name: one list ([`FrictionLaw::ALL`]) drives the scenario reader, its
/// "expected one of" message and the resolved scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrictionLaw {
    /// `"stribeck-tanh"`: [`Friction::StribeckTanh`], eq. (14) of the paper.
    StribeckTanh,
    /// `"viscous-coulomb"`: [`Friction::ViscousCoulomb`].
    ViscousCoulomb,
    /// `"stribeck"`: [`Friction::Stribeck`].
    Stribeck,
    /// `"lugre"`: [`Friction::Lugre`].
    Lugre,
    /// `"none"`: [`Friction::None`].
    None,
}

/// One coefficient of a friction law: its key in `[joint.friction]`, its default (`None`:
/// required) and whether it must be > 0 (otherwise ≥ 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficient {
    /// The key (`viscous`, `smoothing`, …).
    pub key: &'static str,
    /// The value when the key is absent; `None` when it is required.
    pub default: Option<f64>,
    /// True when the value must be > 0 (a width or a smoothing), false when ≥ 0 suffices.
    pub positive: bool,
}

const fn coefficient(key: &'static str, default: Option<f64>, positive: bool) -> Coefficient {
    Coefficient {
        key,
        default,
        positive,
    }
}

impl FrictionLaw {
    /// Every law, in the order the scenario reader lists them.
    pub const ALL: [FrictionLaw; 5] = [
        FrictionLaw::StribeckTanh,
        FrictionLaw::ViscousCoulomb,
        FrictionLaw::Stribeck,
        FrictionLaw::Lugre,
        FrictionLaw::None,
    ];

    /// The law's name as written in scenario files (`model = "…"`).
    pub fn name(self) -> &'static str {
        match self {
            FrictionLaw::StribeckTanh => "stribeck-tanh",
            FrictionLaw::ViscousCoulomb => "viscous-coulomb",
            FrictionLaw::Stribeck => "stribeck",
            FrictionLaw::Lugre => "lugre",
            FrictionLaw::None => "none",
        }
    }

    /// The law called `name` in a scenario file.
    pub fn from_name(name: &str) -> Option<FrictionLaw> {
        FrictionLaw::ALL.into_iter().find(|l| l.name() == name)
    }

    /// The law's coefficients, in the order of its [`Friction`] variant's fields.
    pub fn coefficients(self) -> &'static [Coefficient] {
        const STRIBECK_TANH: [Coefficient; 5] = [
            coefficient("viscous", Some(0.0), false),
            coefficient("coulomb", Some(0.0), false),
            coefficient("stribeck", Some(0.0), false),
            coefficient("coulomb_sharpness", Some(1.0), false),
            coefficient("stribeck_sharpness", Some(1.0), false),
        ];
        const VISCOUS_COULOMB: [Coefficient; 3] = [
            coefficient("viscous", Some(0.0), false),
            coefficient("coulomb", Some(0.0), false),
            coefficient("smoothing", Some(1e-3), true),
        ];
        const STRIBECK: [Coefficient; 5] = [
            coefficient("viscous", Some(0.0), false),
            coefficient("coulomb", Some(0.0), false),
            coefficient("static_friction", None, false),
            coefficient("stribeck_velocity", None, true),
            coefficient("smoothing", Some(1e-3), true),
        ];
        const LUGRE: [Coefficient; 6] = [
            coefficient("sigma0", None, true),
            coefficient("sigma1", Some(0.0), false),
            coefficient("viscous", Some(0.0), false),
            coefficient("coulomb", None, false),
            coefficient("static_friction", None, false),
            coefficient("stribeck_velocity", None, true),
        ];
        match self {
            FrictionLaw::Lugre => &LUGRE,
            FrictionLaw::StribeckTanh => &STRIBECK_TANH,
            FrictionLaw::ViscousCoulomb => &VISCOUS_COULOMB,
            FrictionLaw::Stribeck => &STRIBECK,
            FrictionLaw::None => &[],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stribeck_tanh_matches_the_papers_exponential_form() {
        // 1 − 2/(1 + e^{2ωv}) as printed in eq. (14)
        let f = Friction::StribeckTanh {
            viscous: 1.5,
            coulomb: 0.2,
            stribeck: 0.3,
            coulomb_sharpness: 1.0,
            stribeck_sharpness: 2.5,
        };
        for v in [-3.0f64, -0.4, 0.0, 0.01, 0.7, 2.0] {
            let printed = 1.5 * v
                + 0.2 * (1.0 - 2.0 / (1.0 + (2.0 * 1.0 * v).exp()))
                + 0.3 * (1.0 - 2.0 / (1.0 + (2.0 * 2.5 * v).exp()));
            assert!((f.torque(v) - printed).abs() < 1e-14, "v = {v}");
        }
    }

    #[test]
    fn coefficients_round_trip_through_the_law() {
        let laws = [
            Friction::PAPER,
            Friction::ViscousCoulomb {
                viscous: 0.3,
                coulomb: 0.5,
                smoothing: 0.01,
            },
            Friction::Stribeck {
                viscous: 0.3,
                coulomb: 0.5,
                static_friction: 0.8,
                stribeck_velocity: 0.1,
                smoothing: 0.01,
            },
            Friction::None,
        ];
        for f in laws {
            let values: Vec<f64> = f.coefficients().iter().map(|(_, v)| *v).collect();
            assert_eq!(Friction::from_coefficients(f.law(), &values), f);
            assert_eq!(FrictionLaw::from_name(f.model_name()), Some(f.law()));
        }
    }

    #[test]
    fn slope_at_rest_matches_a_central_difference() {
        let laws = [
            Friction::PAPER,
            Friction::ViscousCoulomb {
                viscous: 0.3,
                coulomb: 0.5,
                smoothing: 0.01,
            },
            Friction::Stribeck {
                viscous: 0.3,
                coulomb: 0.5,
                static_friction: 0.8,
                stribeck_velocity: 0.1,
                smoothing: 0.01,
            },
        ];
        for law in laws {
            let h = 1e-7;
            let fd = (law.torque(h) - law.torque(-h)) / (2.0 * h);
            let rel = (fd - law.slope_at_rest()).abs() / law.slope_at_rest();
            assert!(rel < 1e-6, "{law:?}: fd {fd} vs {}", law.slope_at_rest());
        }
    }
}
