//! `spacearm modes SCENARIO.toml [--json]`: modal analysis about rest.

use std::io::Write;

use serde::Serialize;

use crate::cli::ModesArgs;
use crate::error::{CliResult, ResultExt};
use crate::summary::ModeSummary;

#[derive(Serialize)]
struct ModesJson {
    modes: Vec<ModeSummary>,
    #[serde(skip_serializing_if = "Option::is_none")]
    modes_captured: Option<Vec<ModeSummary>>,
}

/// Print the modes of the scenario's arm (and with its targets attached).
pub fn modes(args: &ModesArgs) -> CliResult<()> {
    let model = super::load_scenario(&args.scenario)?;
    let out = ModesJson {
        modes: spacearm::modes::modes(&model)
            .iter()
            .map(ModeSummary::from)
            .collect(),
        modes_captured: spacearm::modes::modes_captured(&model)
            .map(|v| v.iter().map(ModeSummary::from).collect()),
    };
    let mut text = String::new();
    if args.json {
        text = serde_json::to_string_pretty(&out).failure()?;
        text.push('\n');
    } else {
        let mut table = |title: &str, modes: &[ModeSummary]| {
            text.push_str(&format!("{title}\n"));
            text.push_str("  mode  f_n (Hz)  f_d (Hz)  damping  shape\n");
            for (i, m) in modes.iter().enumerate() {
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
        };
        table(&format!("{}: modes about rest", model.name), &out.modes);
        if let Some(c) = &out.modes_captured {
            table("with the captured target(s) attached", c);
        }
    }
    std::io::stdout().write_all(text.as_bytes()).failure()
}
