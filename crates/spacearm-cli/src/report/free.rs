//! The report's comparison of the prescribed base with a free-floating spacecraft
//! (`spacearm paper --free`): each case beside the free-floating case of its name, by first
//! mode, peak and final offset of the ender displacement, as a table and a figure.

use std::path::Path;

use anyhow::Result;
use spacearm::Model;
use spacearm::linearize::{Attached, Linearization};
use spacearm::modes::{Mode, modal_analysis};
use spacearm_study::summary::SignalMetrics;

use super::{Block, CaseData, first_mode, md_text, mm, table};

/// The folder of the free-floating cases in a `paper --free` output.
pub const FREE_DIR: &str = "free";

/// The comparison section, with its figure drawn into `dir`; empty without free cases.
///
/// `models`/`cases` are the prescribed-base cases, `free_models`/`free_cases` the free-floating
/// ones; a free case is paired with the prescribed case of its name (the CLI checks that every
/// case has one).
pub fn section(
    dir: &Path,
    models: &[&Model],
    cases: &[CaseData],
    free_models: &[&Model],
    free_cases: &[CaseData],
) -> Result<Vec<Block>> {
    if free_cases.is_empty() {
        return Ok(Vec::new());
    }
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    for c in cases {
        let name = &c.summary.name;
        let Some(fi) = free_cases.iter().position(|f| &f.summary.name == name) else {
            continue;
        };
        let (f, fm) = (&free_cases[fi], free_models.get(fi).copied());
        let pm = models.iter().find(|m| &m.name == name).copied();
        rows.push(row(c, f, pm, fm));
        panels.push((
            name.clone(),
            c.t.clone(),
            c.dy_mm.clone(),
            f.t.clone(),
            f.dy_mm.clone(),
            pm.map(crate::figures::events).unwrap_or_default(),
        ));
    }
    crate::figures::free_vs_prescribed(dir, &panels)?;
    Ok(vec![
        Block::Heading(
            2,
            "The prescribed base against a free-floating spacecraft".into(),
        ),
        Block::Paragraph(format!(
            "The paper prescribes the base's motion whatever the arm does. Here each case is also \
             run on a free-floating spacecraft ({}; the cases in `{}/`): the spacecraft is a \
             rigid body that the arm pushes, its position and angle generalized coordinates, \
             and the paper's excitation becomes the forces that would give the rigid system \
             (arm locked at rest) the paper's base motion. First mode: the arm's first mode \
             about rest (after its captures) on the prescribed base; on the free base the first \
             mode of the arm, the first flexible mode whose shape is largest in a joint angle \
             (the rigid-body modes at 0 Hz aside, and the mode of an attitude loop, which is \
             mostly the spacecraft turning). Peaks and offsets are of \
             the ender displacement in the base frame; the change is the free base's peak \
             |dy| relative to the prescribed base's; the final offset and amplitude are the mean \
             and half the peak-to-peak over the tail window (as in `summary.json`).",
            spacecraft(free_models),
            FREE_DIR,
        )),
        table(
            &[
                "case",
                "first mode, prescribed (Hz)",
                "first mode, free (Hz)",
                "peak |dx|, prescribed",
                "peak |dx|, free",
                "peak |dy|, prescribed",
                "peak |dy|, free",
                "change of peak |dy|",
                "final offset dy, prescribed",
                "final offset dy, free",
                "final amplitude dy, prescribed",
                "final amplitude dy, free",
            ],
            rows,
        ),
        Block::Image(
            "free_vs_prescribed.png".into(),
            "ender y displacement on the prescribed base and on the free-floating spacecraft"
                .into(),
        ),
    ])
}

/// The table row of the case `c` (model `pm`) and its free-floating twin `f` (model `fm`).
fn row(c: &CaseData, f: &CaseData, pm: Option<&Model>, fm: Option<&Model>) -> Vec<String> {
    let hz = |m: Option<Mode>| m.map_or("—".to_string(), |m| format!("{:.3}", m.frequency_hz));
    let mut row = vec![
        md_text(&c.summary.name),
        hz(pm.and_then(first_mode)),
        hz(fm.and_then(first_arm_mode)),
    ];
    // the metrics, when the output's columns gave them (the ender's displacement)
    match (&c.summary.metrics, &f.summary.metrics) {
        (Some(p), Some(q)) => row.extend([
            mm(p.ender_dx.peak_abs),
            mm(q.ender_dx.peak_abs),
            mm(p.ender_dy.peak_abs),
            mm(q.ender_dy.peak_abs),
            change(&p.ender_dy, &q.ender_dy),
            mm(p.ender_dy.final_offset),
            mm(q.ender_dy.final_offset),
            mm(p.ender_dy.final_amplitude),
            mm(q.ender_dy.final_amplitude),
        ]),
        _ => row.extend(std::iter::repeat_n("—".to_string(), 9)),
    }
    row
}

/// The first mode of a free base's arm about rest (after its captures): the first flexible
/// mode whose shape's largest entry is a joint angle (not the base angle of an attitude loop).
fn first_arm_mode(m: &Model) -> Option<Mode> {
    let attached = if m.captures.is_empty() {
        Attached::Bare
    } else {
        Attached::Captured
    };
    let a = modal_analysis(m, Linearization::Tangent, attached).ok()?;
    a.modes.into_iter().find(|mode| {
        let largest = (0..mode.shape.len())
            .max_by(|&i, &j| mode.shape[i].abs().total_cmp(&mode.shape[j].abs()));
        largest.is_some_and(|k| a.coordinates[k].starts_with("theta"))
    })
}

/// The spacecraft of the free cases in words: mass, inertia and mount of each distinct body.
fn spacecraft(free_models: &[&Model]) -> String {
    let mut bodies: Vec<String> = Vec::new();
    for fb in free_models.iter().filter_map(|m| m.free_base.as_ref()) {
        let s = format!(
            "{} kg, {} kg·m² about its centre of mass, the arm mounted at ({}, {}) m from it",
            fb.mass, fb.inertia, fb.mount[0], fb.mount[1]
        );
        if !bodies.contains(&s) {
            bodies.push(s);
        }
    }
    bodies.join("; ")
}

/// The relative change of the peak |x| from `prescribed` to `free`, in percent.
fn change(prescribed: &SignalMetrics, free: &SignalMetrics) -> String {
    if prescribed.peak_abs == 0.0 {
        return "—".into();
    }
    format!(
        "{:+.1} %",
        100.0 * (free.peak_abs - prescribed.peak_abs) / prescribed.peak_abs
    )
}
