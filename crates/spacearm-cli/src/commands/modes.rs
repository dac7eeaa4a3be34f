//! `spacearm modes SCENARIO.toml [--json] [--linearization RULE] [--amplitude A]`: modal
//! analysis about rest.

use std::io::Write;

use spacearm::linearize::Linearization;
use spacearm::modes::ModalAnalysis;

use crate::cli::{LinearizationArgs, ModesArgs};
use crate::error::{CliError, CliResult, ResultExt};

/// The rule of `--linearization` and `--amplitude` (bad input if they do not fit together).
pub fn rule(args: &LinearizationArgs) -> CliResult<Linearization> {
    Linearization::from_name(&args.linearization, args.amplitude).map_err(CliError::bad_input)
}

/// Print the modes of the scenario's arm (and with its targets attached).
pub fn modes(args: &ModesArgs) -> CliResult<()> {
    let model = super::load_scenario(&args.scenario)?;
    let rule = rule(&args.linearization)?;
    let (bare, captured) = spacearm_study::modes::analyses(&model, rule).bad_input()?;
    let text = if args.json {
        let out = spacearm_study::modes::document(rule, &bare, captured.as_ref());
        let mut t = serde_json::to_string_pretty(&out).failure()?;
        t.push('\n');
        t
    } else {
        let rule_text = match rule.amplitude() {
            Some(a) => format!("equivalent, amplitude {a} rad/s"),
            None => rule.name().to_string(),
        };
        let mut t = table(
            &format!(
                "{}: modes about rest (friction: {rule_text})",
                crate::input::escape(&model.name)
            ),
            &bare,
        );
        if let Some(c) = &captured {
            t.push_str(&table("with the captured target(s) attached", c));
        }
        t
    };
    std::io::stdout().write_all(text.as_bytes()).failure()
}

/// The text table of one analysis: the modes, then the poles.
fn table(title: &str, a: &ModalAnalysis) -> String {
    let mut text = format!("{title}\n  mode  f_n (Hz)  f_d (Hz)  damping  shape\n");
    for (i, m) in a.modes.iter().enumerate() {
        let shape: Vec<String> = m.shape.iter().map(|x| format!("{x:+.4}")).collect();
        text.push_str(&format!(
            "  {:>4}  {:>8.4}  {:>8.4}  {:>7.4}  [{}]\n",
            i + 1,
            m.frequency_hz,
            m.damped_frequency_hz,
            m.damping_ratio,
            shape.join(", ")
        ));
    }
    if !a.rigid_modes.is_empty() {
        // (x_O, y_O, θ₀, θ, θ_m): the flexible coordinates without an elastic θ₀
        let over: Vec<&str> = ["base_x", "base_y", "base_angle"]
            .into_iter()
            .chain(
                a.coordinates
                    .iter()
                    .map(String::as_str)
                    .filter(|c| *c != "base_angle"),
            )
            .collect();
        text.push_str(&format!(
            "  rigid-body modes (0 Hz; shapes over {}):\n",
            over.join(", ")
        ));
        for r in &a.rigid_modes {
            let shape: Vec<String> = r.shape.iter().map(|x| format!("{x:+.4}")).collect();
            text.push_str(&format!("    {:<14} [{}]\n", r.name, shape.join(", ")));
        }
        text.push_str(&format!(
            "  flexible-mode shapes over: {}\n",
            a.coordinates.join(", ")
        ));
    }
    let poles: Vec<String> = a
        .poles
        .iter()
        .map(|p| format!("{:.4}{:+.4}i", p.re, p.im))
        .collect();
    text.push_str(&format!("  poles (rad/s): {}\n", poles.join(", ")));
    text
}
