//! `[joint.drive]` → [`Drive`]: `model` names the drive, only its keys are allowed, required
//! ones must be given. The values are checked by [`crate::Model::validate`].

use crate::drive::{Drive, DriveModel, ProfileShape, Reference};
use crate::error::ModelError;
use crate::tables::LinearTable;

use super::spec::DriveSpec;
use crate::checks::quoted;

/// The drive of one joint; `key` is the path of its table (`joint[0].drive`).
pub(super) fn drive(key: &str, d: &DriveSpec) -> Result<Drive, ModelError> {
    let model = DriveModel::from_name(&d.model).ok_or_else(|| {
        ModelError::invalid(
            format!("{key}.model"),
            format!(
                "unknown drive model \"{}\"; expected one of {}",
                d.model,
                quoted(DriveModel::ALL.map(DriveModel::name))
            ),
        )
    })?;
    // only the model's own keys
    let given = [
        ("kp", d.kp.is_some()),
        ("kd", d.kd.is_some()),
        ("max_torque", d.max_torque.is_some()),
        ("target", d.target.is_some()),
        ("profile", d.profile.is_some()),
        ("times", d.times.is_some()),
        ("torques", d.torques.is_some()),
    ];
    for (name, present) in given {
        if present && !model.keys().contains(&name) {
            return Err(ModelError::invalid(
                format!("{key}.{name}"),
                format!(
                    "not a key of drive model \"{}\" (its keys: {})",
                    d.model,
                    model.keys().join(", ")
                ),
            ));
        }
    }
    let missing = |k: &str| {
        ModelError::invalid(
            format!("{key}.{k}"),
            format!("missing: drive model \"{}\" needs it", d.model),
        )
    };
    match model {
        DriveModel::Pd => {
            let reference = reference(key, d)?;
            Ok(Drive::Pd {
                kp: d.kp.ok_or_else(|| missing("kp"))?,
                kd: d.kd.unwrap_or(0.0),
                max_torque: d.max_torque,
                reference,
            })
        }
        DriveModel::Table => {
            let times = d.times.clone().ok_or_else(|| missing("times"))?;
            let torques = d.torques.clone().ok_or_else(|| missing("torques"))?;
            Ok(Drive::Table(LinearTable {
                times,
                channels: vec![torques],
            }))
        }
    }
}

/// The reference of a `"pd"` drive: `target` (a constant) or `[joint.drive.profile]`, exactly
/// one of them.
fn reference(key: &str, d: &DriveSpec) -> Result<Reference, ModelError> {
    let reference = match (d.target, &d.profile) {
        (Some(x), None) => Reference::Target(x),
        (None, Some(p)) => {
            let name = p.shape.as_deref().unwrap_or(ProfileShape::Quintic.name());
            let shape = ProfileShape::from_name(name).ok_or_else(|| {
                ModelError::invalid(
                    format!("{key}.profile.shape"),
                    format!(
                        "unknown profile shape \"{name}\"; expected one of {}",
                        quoted(ProfileShape::ALL.map(ProfileShape::name))
                    ),
                )
            })?;
            Reference::Profile {
                shape,
                from: p.from,
                to: p.to,
                start: p.start,
                duration: p.duration,
            }
        }
        (Some(_), Some(_)) => {
            return Err(ModelError::invalid(
                format!("{key}.target"),
                "`target` and [joint.drive.profile] are exclusive: give a constant target or a profile",
            ));
        }
        (None, None) => {
            return Err(ModelError::invalid(
                format!("{key}.target"),
                "missing: a \"pd\" drive needs a reference: `target` (rad) or a [joint.drive.profile] table",
            ));
        }
    };
    Ok(reference)
}
