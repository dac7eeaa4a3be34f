//! `[[base.disturbance]]` → [`Disturbance`]: `channel` and `spectrum` by name, only the
//! spectrum's keys allowed, its realization drawn by [`Disturbance::new`] (which checks the
//! values).

use crate::checks::quoted;
use crate::disturbance::{Channel, Disturbance, Spectrum, SpectrumKind};
use crate::error::ModelError;

use super::spec::DisturbanceSpec;

/// One disturbance for a run of `duration` (s); `key` is the path of its table. A free base
/// (`free`) takes the force and torque channels, a prescribed one the motion channels.
pub(super) fn disturbance(
    key: &str,
    d: &DisturbanceSpec,
    duration: f64,
    free: bool,
) -> Result<Disturbance, ModelError> {
    let allowed = Channel::of_base(free);
    let channel = Channel::from_name(&d.channel).ok_or_else(|| {
        ModelError::invalid(
            format!("{key}.channel"),
            format!(
                "unknown channel \"{}\"; expected one of {}",
                d.channel,
                quoted(allowed.map(Channel::name))
            ),
        )
    })?;
    if !allowed.contains(&channel) {
        return Err(crate::validation::channel_of_other_base(
            &format!("{key}.channel"),
            channel,
            free,
        ));
    }
    let kind = SpectrumKind::from_name(&d.spectrum).ok_or_else(|| {
        ModelError::invalid(
            format!("{key}.spectrum"),
            format!(
                "unknown spectrum \"{}\"; expected one of {}",
                d.spectrum,
                quoted(SpectrumKind::ALL.map(SpectrumKind::name))
            ),
        )
    })?;
    // only the shape's own keys (and rms)
    for (name, given) in d.given_keys() {
        if given && !kind.keys().contains(&name) {
            return Err(ModelError::invalid(
                format!("{key}.{name}"),
                format!(
                    "not a key of spectrum \"{}\" (its keys: {}, rms)",
                    d.spectrum,
                    kind.keys().join(", ")
                ),
            ));
        }
    }
    let spectrum = spectrum(key, kind, d)?;
    Disturbance::new(channel, spectrum, d.rms, d.seed, duration).map_err(|e| e.prefixed(key))
}

/// The spectrum of shape `kind` from its keys in `d` (required ones must be given).
fn spectrum(key: &str, kind: SpectrumKind, d: &DisturbanceSpec) -> Result<Spectrum, ModelError> {
    let missing = |name: &str| {
        ModelError::invalid(
            format!("{key}.{name}"),
            format!("missing: spectrum \"{}\" needs it", kind.name()),
        )
    };
    Ok(match kind {
        SpectrumKind::Band => Spectrum::Band {
            low: d.low.unwrap_or(0.0),
            high: d.high.ok_or_else(|| missing("high"))?,
        },
        SpectrumKind::Peak => Spectrum::Peak {
            centre: d.centre.ok_or_else(|| missing("centre"))?,
            bandwidth: d.bandwidth.ok_or_else(|| missing("bandwidth"))?,
        },
        SpectrumKind::Table => Spectrum::Table {
            frequencies: d
                .frequencies
                .clone()
                .ok_or_else(|| missing("frequencies"))?,
            psd: d.psd.clone().ok_or_else(|| missing("psd"))?,
        },
    })
}
