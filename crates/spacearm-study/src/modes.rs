//! The `modes --json` document: poles and modes about rest of the arm as given and, for a
//! scenario with captures, with its targets attached.

use serde::Serialize;
use spacearm::Model;
use spacearm::linearize::{Attached, Linearization, LinearizeError};
use spacearm::modes::{ModalAnalysis, modal_analysis};

use crate::summary::{ModeSummary, RigidModeSummary};

/// One pole (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoleJson {
    pub real: f64,
    pub imag: f64,
}

/// Everything `modes --json` prints (and Python's `Scenario.modes()` returns).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModesDocument {
    /// The friction rule's name (`tangent`, `viscous`, `equivalent`).
    pub linearization: &'static str,
    /// The joint-rate amplitude of the `equivalent` rule (rad/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<f64>,
    /// Eigenvalues of A (rad/s).
    pub poles: Vec<PoleJson>,
    pub modes: Vec<ModeSummary>,
    /// The same with every captured target attached (scenarios with a capture only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub poles_captured: Option<Vec<PoleJson>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub modes_captured: Option<Vec<ModeSummary>>,
    /// A free base: the coordinates of the flexible modes' shapes (`base_angle` first with
    /// attitude control, then `theta{i}`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coordinates: Option<Vec<String>>,
    /// A free base: its rigid-body modes (0 Hz), shapes over `base_x`, `base_y`, `base_angle`,
    /// `theta{i}`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rigid_modes: Option<Vec<RigidModeSummary>>,
}

/// The poles of an analysis.
fn poles(a: &ModalAnalysis) -> Vec<PoleJson> {
    a.poles
        .iter()
        .map(|p| PoleJson {
            real: p.re,
            imag: p.im,
        })
        .collect()
}

/// The analyses of the bare arm and (with captures) the captured arm.
pub fn analyses(
    model: &Model,
    rule: Linearization,
) -> Result<(ModalAnalysis, Option<ModalAnalysis>), LinearizeError> {
    let bare = modal_analysis(model, rule, Attached::Bare)?;
    let captured = if model.captures.is_empty() {
        None
    } else {
        Some(modal_analysis(model, rule, Attached::Captured)?)
    };
    Ok((bare, captured))
}

/// The document of `bare` and `captured` (from [`analyses`]) made with `rule`.
pub fn document(
    rule: Linearization,
    bare: &ModalAnalysis,
    captured: Option<&ModalAnalysis>,
) -> ModesDocument {
    let summaries = |a: &ModalAnalysis| a.modes.iter().map(ModeSummary::from).collect();
    let free = !bare.rigid_modes.is_empty();
    ModesDocument {
        linearization: rule.name(),
        amplitude: rule.amplitude(),
        poles: poles(bare),
        modes: summaries(bare),
        poles_captured: captured.map(poles),
        modes_captured: captured.map(summaries),
        coordinates: free.then(|| bare.coordinates.clone()),
        rigid_modes: free.then(|| RigidModeSummary::of(bare)),
    }
}
