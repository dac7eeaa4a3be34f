//! `[joint.friction]` → [`Friction`]: `model` names the law, only that law's keys are allowed,
//! absent ones take the law's defaults and required ones must be given. The values are checked
//! by [`crate::Model::validate`].

use crate::checks::quoted;
use crate::error::ModelError;
use crate::friction::{Friction, FrictionLaw};

use super::spec::FrictionSpec;

/// The friction law of one joint; `key` is the path of its table (`joint[0].friction`).
pub(super) fn friction(key: &str, f: &FrictionSpec) -> Result<Friction, ModelError> {
    let law = FrictionLaw::from_name(&f.model).ok_or_else(|| {
        ModelError::invalid(
            format!("{key}.model"),
            format!(
                "unknown friction model \"{}\"; expected one of {}",
                f.model,
                quoted(FrictionLaw::ALL.map(FrictionLaw::name))
            ),
        )
    })?;
    let coefficients = law.coefficients();
    let given = f.coefficients();
    // only the law's own keys
    for (name, value) in given {
        if value.is_some() && !coefficients.iter().any(|c| c.key == name) {
            let keys: Vec<&str> = coefficients.iter().map(|c| c.key).collect();
            return Err(ModelError::invalid(
                format!("{key}.{name}"),
                format!(
                    "not a coefficient of friction model \"{}\" (its keys: {})",
                    f.model,
                    if keys.is_empty() {
                        "none".to_string()
                    } else {
                        keys.join(", ")
                    }
                ),
            ));
        }
    }
    // the given value, else the default, else missing
    let values = coefficients
        .iter()
        .map(|c| {
            let value = given
                .iter()
                .find(|(n, _)| *n == c.key)
                .and_then(|(_, v)| *v);
            value.or(c.default).ok_or_else(|| {
                ModelError::invalid(
                    format!("{key}.{}", c.key),
                    format!("missing: friction model \"{}\" needs it", f.model),
                )
            })
        })
        .collect::<Result<Vec<f64>, _>>()?;
    Ok(Friction::from_coefficients(law, &values))
}
