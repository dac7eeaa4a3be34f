//! One output row: the stages the selected columns need, computed at the sample, then each
//! column's value from the table ([`crate::columns`]).

use crate::columns::{Sample, Selection, Stage};
use crate::data::Data;
use crate::dynamics::{ender_motion, forward, kinematics_base};
use crate::energy::EnergyBalance;
use crate::error::SimError;
use crate::model::Model;

use super::rhs::set_any_state;

/// What a row needs besides the sample's state: the displacement's origin and the energy
/// balance's reference values.
#[derive(Debug, Clone, Copy)]
pub(super) struct RowContext {
    /// p_E(θ_rest) in the base frame (m).
    pub(super) origin: [f64; 2],
    /// (T_rel + V)(0) (J).
    pub(super) e0: f64,
    /// The jumps of T_rel at the captures so far (J).
    pub(super) capture_energy: f64,
}

/// Append the row of sample (`t`, `y`) to `columns`, computing only the stages `selection`
/// needs.
pub(super) fn write_row(
    model: &Model,
    d: &mut Data,
    (t, y): (f64, &[f64]),
    context: &RowContext,
    selection: &Selection,
    columns: &mut [Vec<f64>],
) -> Result<(), SimError> {
    set_any_state(model, d, t, y);
    let needs = selection.needs();
    // the ender's displacement alone needs the base-frame kinematics only
    if needs == Stage::Displacement {
        kinematics_base(model, d);
    }
    if needs >= Stage::Forward {
        forward(model, d)?;
        // a prescribed base's position (a free base's is part of the state)
        if model.free_base.is_none() {
            d.base_position_w = model.base.position(t);
        }
    }
    let momentum = if needs >= Stage::Momentum {
        crate::momentum::momentum(model, d)
    } else {
        crate::momentum::Momentum::default()
    };
    if needs >= Stage::EnderMotion {
        ender_motion(model, d);
    }
    let energy = if needs >= Stage::Energy {
        let w = 2 * model.dof() + d.joint_states.len();
        let works = std::array::from_fn(|k| y[w + k]);
        EnergyBalance::new(model, d, works, context.e0, context.capture_energy)
    } else {
        EnergyBalance::default()
    };
    let displacement = if needs >= Stage::Displacement {
        [
            d.ender_b[0] - context.origin[0],
            d.ender_b[1] - context.origin[1],
        ]
    } else {
        [0.0; 2]
    };
    let sample = Sample {
        data: d,
        displacement,
        energy,
        momentum,
    };
    selection.push_values(&sample, columns);
    Ok(())
}
