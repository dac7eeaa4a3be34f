//! The general report, for cases that are not (all) the paper's: what each case is, its modes,
//! its metrics and its figures; no comparison with the paper.

use anyhow::Result;
use spacearm::Model;

use super::{
    Block, CaseData, case_sections, first_mode, main_frequency, md_text, mm, settling, table,
};

/// The general report.
pub fn build(models: &[&Model], cases: &[CaseData]) -> Result<Vec<Block>> {
    let mut b = intro(models);
    b.push(Block::Heading(2, "Summary".into()));
    b.push(summary_table(models, cases));
    b.extend(case_sections(models, cases, true)?);
    Ok(b)
}

/// Title, definitions, the overview.
fn intro(models: &[&Model]) -> Vec<Block> {
    vec![
        Block::Heading(1, format!("spacearm: {} cases", models.len())),
        Block::Paragraph(format!(
            "Written by `spacearm paper` (spacearm {}) from the scenario files of this run, which \
             are not (all) the paper's, so this report compares nothing with the paper. \
             Displacements are the ender's position in the base frame minus its rest position \
             (θ = θ_rest). Modes are those of the arm linearized about rest, each friction law \
             replaced by its slope at zero rate (`spacearm modes --linearization` offers other \
             rules). Settling times use a band of ±(`analysis.band` × 100)% of each signal's peak \
             and are \"not settled\" while the signal is outside it in the last `analysis.tail` \
             seconds; final offsets and amplitudes are the mean and half the peak-to-peak over that \
             tail; dominant frequencies are the peaks of the detrended, Hann-windowed spectrum at \
             ≥ 2 bins and ≥ 5 % of the strongest (docs/scenario.md).",
            spacearm_study::summary::SPACEARM_VERSION,
        )),
        Block::Image(
            "overview.png".into(),
            "Ender displacement of every case".into(),
        ),
    ]
}

/// One row per case: links, peaks, final offset, settling, main frequency, first mode.
fn summary_table(models: &[&Model], cases: &[CaseData]) -> Block {
    let rows = cases
        .iter()
        .filter_map(|c| {
            let s = &c.summary;
            let model = models.iter().find(|m| m.name == s.name).copied();
            let metrics = s.metrics.as_ref()?;
            let dy = &metrics.ender_dy;
            Some(vec![
                md_text(&s.name),
                s.n_links.to_string(),
                mm(metrics.ender_dx.peak_abs),
                mm(dy.peak_abs),
                mm(dy.final_offset),
                settling(dy, 2),
                main_frequency(dy).map_or("—".into(), |f| format!("{f:.2} Hz")),
                model.and_then(first_mode).map_or("—".into(), |m| {
                    format!(
                        "{:.2} Hz (ζ = {:.3})",
                        m.damped_frequency_hz, m.damping_ratio
                    )
                }),
            ])
        })
        .collect();
    table(
        &[
            "case",
            "links",
            "peak |dx|",
            "peak |dy|",
            "final dy",
            "dy settles",
            "dy main frequency",
            "first mode (after captures)",
        ],
        rows,
    )
}
