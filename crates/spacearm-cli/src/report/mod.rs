//! The report of `spacearm paper`: `report.md` and a self-contained `report.html`.
//!
//! Two kinds, chosen by content: when every case is one of the paper's own scenarios (the same
//! validated model as a shipped `scenarios/paper/*.toml`, wherever the file lies and whatever
//! its comments), the reproduction report ([`paper`]) puts the paper's statements beside ours;
//! otherwise the general report ([`general`]) gives each case's modes, metrics and figures.
//! Every number is computed here, from the cases just simulated or small extra computations.
//! Names from scenario files are escaped ([`render::md_text`]) so they are shown, never
//! interpreted as Markdown or HTML.

mod free;
mod general;
mod paper;
mod render;

use std::path::Path;

use anyhow::{Context, Result};
use spacearm::Model;
use spacearm::modes::{Mode, modes, modes_captured};
use spacearm_study::summary::{SignalMetrics, Summary};

pub use free::FREE_DIR;
pub use render::md_text;

/// A simulated case, as the report and the overview need it: its summary and its displacement
/// (t s, dx mm, dy mm).
pub struct CaseData {
    pub summary: Summary,
    pub t: Vec<f64>,
    pub dx_mm: Vec<f64>,
    pub dy_mm: Vec<f64>,
}

/// A block of the report, rendered to both Markdown and HTML.
pub enum Block {
    Heading(usize, String),
    Paragraph(String),
    Table(Vec<String>, Vec<Vec<String>>),
    /// (file name relative to the report, caption)
    Image(String, String),
}

/// The paper's scenarios as shipped, compiled in: a run is the reproduction when its cases are
/// among these (compared as validated models).
const PAPER_SCENARIOS: [&str; 15] = [
    include_str!("../../../../scenarios/paper/E1-I1.toml"),
    include_str!("../../../../scenarios/paper/E1-I2.toml"),
    include_str!("../../../../scenarios/paper/E1-I3.toml"),
    include_str!("../../../../scenarios/paper/E2-I1.toml"),
    include_str!("../../../../scenarios/paper/E2-I2.toml"),
    include_str!("../../../../scenarios/paper/E2-I3.toml"),
    include_str!("../../../../scenarios/paper/E3-I1.toml"),
    include_str!("../../../../scenarios/paper/E3-I2.toml"),
    include_str!("../../../../scenarios/paper/E3-I3.toml"),
    include_str!("../../../../scenarios/paper/E4-I1.toml"),
    include_str!("../../../../scenarios/paper/E4-I2.toml"),
    include_str!("../../../../scenarios/paper/E4-I3.toml"),
    include_str!("../../../../scenarios/paper/E5-I1.toml"),
    include_str!("../../../../scenarios/paper/E5-I2.toml"),
    include_str!("../../../../scenarios/paper/E5-I3.toml"),
];

/// Whether every case is one of the paper's own (content, not path).
pub fn is_paper_run(models: &[&Model]) -> bool {
    let paper: Vec<Model> = PAPER_SCENARIOS
        .iter()
        .filter_map(|text| spacearm::scenario::load_str(text, "paper").ok())
        .collect();
    !models.is_empty() && models.iter().all(|m| paper.iter().any(|p| p == *m))
}

/// The overview figure's title.
pub fn overview_title(models: &[&Model]) -> &'static str {
    if is_paper_run(models) {
        "Ender displacement of the paper's cases (base frame)"
    } else {
        "Ender displacement of every case (base frame, from the rest position)"
    }
}

/// The report's content, built before it is written (so that the overview figure, which
/// `report.html` embeds, can be drawn meanwhile).
pub struct Report {
    blocks: Vec<Block>,
    title: &'static str,
}

/// Build the report of the cases in `dir` (which holds the case folders): the paper's
/// reproduction report when every case is one of the paper's own scenarios, else a general
/// one; with free-floating cases (`free`: their models and data, `paper --free`) it ends with
/// their comparison with the prescribed base ([`free::section`]), whose figure is drawn into
/// `dir` here.
pub fn build(
    dir: &Path,
    models: &[&Model],
    cases: &[CaseData],
    free: (&[&Model], &[CaseData]),
) -> Result<Report> {
    let (mut blocks, title) = if is_paper_run(models) {
        (paper::build(models, cases)?, "spacearm reproduction report")
    } else {
        (general::build(models, cases)?, "spacearm report")
    };
    blocks.extend(free::section(dir, models, cases, free.0, free.1)?);
    Ok(Report { blocks, title })
}

impl Report {
    /// Write `report.md` and `report.html` into `dir`, which must hold `overview.png` by now
    /// (`report.html` embeds every figure).
    pub fn write(&self, dir: &Path) -> Result<()> {
        let md = dir.join("report.md");
        std::fs::write(&md, render::markdown(&self.blocks))
            .with_context(|| format!("cannot write `{}`", md.display()))?;
        let html = render::html(&self.blocks, dir, self.title)?;
        let path = dir.join("report.html");
        std::fs::write(&path, html).with_context(|| format!("cannot write `{}`", path.display()))
    }
}

/// x (m) in mm with three decimals.
fn mm(x: f64) -> String {
    format!("{:.3} mm", x * 1e3)
}

/// The first dominant frequency (the one rule of spacearm-signal), if any.
fn main_frequency(m: &SignalMetrics) -> Option<f64> {
    Some(m.main_frequency_hz()).filter(|f| !f.is_nan())
}

/// The settling time with `digits` decimals, or "not settled".
fn settling(m: &SignalMetrics, digits: usize) -> String {
    match m.settling_time {
        Some(t) => format!("{t:.digits$} s"),
        None => "not settled".into(),
    }
}

/// The dominant frequencies with their amplitudes, or "—".
fn freq_list(m: &SignalMetrics) -> String {
    let v: Vec<String> = m
        .dominant_frequencies
        .iter()
        .map(|p| format!("{:.2} Hz ({:.3} mm)", p.frequency_hz, p.amplitude * 1e3))
        .collect();
    if v.is_empty() {
        "—".into()
    } else {
        v.join(", ")
    }
}

/// The first mode of a case's arm after its captures (the bare arm if it captures nothing).
fn first_mode(m: &Model) -> Option<Mode> {
    modes_captured(m)
        .ok()
        .flatten()
        .or_else(|| modes(m).ok())?
        .first()
        .cloned()
}

/// The rows of a modes table: system, mode, undamped, damped, damping ratio.
fn mode_rows(bare: &[Mode], captured: Option<&[Mode]>) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for (label, list) in [("arm", Some(bare)), ("arm + captured target", captured)] {
        for (i, m) in list.into_iter().flatten().enumerate() {
            rows.push(vec![
                label.to_string(),
                format!("{}", i + 1),
                format!("{:.3}", m.frequency_hz),
                format!("{:.3}", m.damped_frequency_hz),
                format!("{:.4}", m.damping_ratio),
            ]);
        }
    }
    rows
}

/// A table with these headers.
fn table(headers: &[&str], rows: Vec<Vec<String>>) -> Block {
    Block::Table(headers.iter().map(|h| h.to_string()).collect(), rows)
}

/// The modes table of `bare` and `captured`.
fn modes_table(bare: &[Mode], captured: Option<&[Mode]>) -> Block {
    table(
        &[
            "system",
            "mode",
            "undamped (Hz)",
            "damped (Hz)",
            "damping ratio",
        ],
        mode_rows(bare, captured),
    )
}

/// The metrics table of one case.
fn metrics_table(s: &Summary) -> Block {
    let r = |label: &str, x: &SignalMetrics| {
        vec![
            label.to_string(),
            mm(x.peak_abs),
            mm(x.final_offset),
            mm(x.final_amplitude),
            settling(x, 3),
            freq_list(x),
        ]
    };
    table(
        &[
            "signal",
            "peak |x|",
            "final offset",
            "final amplitude",
            "settling time",
            "dominant frequencies",
        ],
        s.metrics
            .as_ref()
            .map(|m| vec![r("ender_dx", &m.ender_dx), r("ender_dy", &m.ender_dy)])
            .unwrap_or_default(),
    )
}

/// The figures of one case, as images.
fn figures(name: &str, model: Option<&Model>) -> Vec<Block> {
    let mut figs: Vec<(String, String)> = [
        ("displacement", "ender displacement"),
        ("angles", "joint angles"),
        ("torques", "generalized forces by source"),
        ("spectrogram_dy", "spectrogram of the y displacement"),
        ("spectrum_dy", "amplitude spectrum of the y displacement"),
    ]
    .map(|(f, c)| (f.to_string(), c.to_string()))
    .to_vec();
    for j in 0..model.map_or(0, |m| m.base.disturbances.len()) {
        figs.push((format!("disturbance{j}"), format!("base disturbance {j}")));
        figs.push((
            format!("disturbance{j}_psd"),
            format!("PSD of base disturbance {j}"),
        ));
    }
    figs.into_iter()
        .map(|(f, cap)| {
            Block::Image(
                format!("{name}/{f}.png"),
                format!("{}: {cap}", md_text(name)),
            )
        })
        .collect()
}

/// One section per case: heading, (modes,) metrics, figures.
fn case_sections(models: &[&Model], cases: &[CaseData], with_modes: bool) -> Result<Vec<Block>> {
    let mut b = vec![Block::Heading(2, "Cases".into())];
    for c in cases {
        let s = &c.summary;
        let model = models.iter().find(|m| m.name == s.name).copied();
        b.push(Block::Heading(3, md_text(&s.name)));
        if let (true, Some(m)) = (with_modes, model) {
            b.push(Block::Paragraph(format!(
                "{} links; modes about rest (friction by its slope at zero rate):",
                m.n()
            )));
            let captured = modes_captured(m)?;
            b.push(modes_table(&modes(m)?, captured.as_deref()));
        }
        b.push(metrics_table(s));
        b.extend(figures(&s.name, model));
    }
    Ok(b)
}
