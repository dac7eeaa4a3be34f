//! The reproduction report: every number the paper states (§3.4, §3.5) beside ours, with the
//! reason for each difference and one-parameter fits of what the paper's numbers would need.
//! [`build`] composes named steps, each a section or a group of rows.

use anyhow::{Context, Result};
use spacearm::Model;
use spacearm::modes::{Mode, modes, modes_captured};
use spacearm_study::fit::{self, Fit, FitOptions, FitParameter, FitSpec, Target};
use spacearm_study::summary::{SignalMetrics, Summary, signal_metrics};

use super::{
    Block, CaseData, case_sections, first_mode, freq_list, main_frequency, mm, modes_table,
    settling, table,
};

/// What the steps share: the cases by name and the reference arm's modes.
struct Run<'a> {
    models: &'a [&'a Model],
    cases: &'a [CaseData],
    /// The arm the modes table and fits are about: a case with a capture, else the first.
    reference: Option<&'a Model>,
    bare: Vec<Mode>,
    captured: Option<Vec<Mode>>,
}

impl<'a> Run<'a> {
    fn new(models: &'a [&'a Model], cases: &'a [CaseData]) -> Result<Run<'a>> {
        let reference = models
            .iter()
            .find(|m| !m.captures.is_empty())
            .or(models.first())
            .copied();
        let (bare, captured) = match reference {
            Some(m) => (modes(m)?, modes_captured(m)?),
            None => (vec![], None),
        };
        Ok(Run {
            models,
            cases,
            reference,
            bare,
            captured,
        })
    }

    /// The summary and model of the case `name`.
    fn find(&self, name: &str) -> Option<(&'a Summary, &'a Model)> {
        self.cases
            .iter()
            .zip(self.models)
            .find(|(c, _)| c.summary.name == name)
            .map(|(c, m)| (&c.summary, *m))
    }
}

/// The joints' stiffness, one value for both, as the fits vary it (N·m/rad).
const STIFFNESS: &str = "joint[*].stiffness=20:2000";
/// The joints' viscous friction B_v of eq. (14), one value for both (N·m·s/rad).
const VISCOUS: &str = "joint[*].friction.viscous=0:50";

/// One row of the statements table: §, case, quantity, paper, spacearm, why they differ.
type Row = Vec<String>;

fn row(sec: &str, case: &str, what: &str, paper: &str, ours: String, why: String) -> Row {
    vec![
        sec.into(),
        case.into(),
        what.into(),
        paper.into(),
        ours,
        why,
    ]
}

/// The reproduction report.
pub fn build(models: &[&Model], cases: &[CaseData]) -> Result<Vec<Block>> {
    let run = Run::new(models, cases)?;
    let mut b = intro(models);
    b.push(Block::Heading(
        2,
        "The arm's modes (linearized about rest)".into(),
    ));
    b.push(modes_table(&run.bare, run.captured.as_deref()));
    let (fit_rows, e3_two_hz) = fits(&run)?;
    let mut rows = e1_rows(&run);
    rows.extend(e2_rows(&run));
    rows.extend(e3_rows(&run, e3_two_hz.as_ref()));
    rows.extend(random_rows(&run)?);
    b.push(Block::Heading(
        2,
        "Every number the paper states, beside ours".into(),
    ));
    b.push(table(
        &[
            "§",
            "case",
            "quantity",
            "paper",
            "spacearm",
            "why they differ",
        ],
        rows,
    ));
    b.extend(fits_section(fit_rows));
    b.extend(joint_fit(&run)?);
    b.extend(case_sections(models, cases, false)?);
    Ok(b)
}

/// Title, what the report is, the overview.
fn intro(models: &[&Model]) -> Vec<Block> {
    vec![
        Block::Heading(
            1,
            "spacearm: reproduction of Han, Zhang, Liu & Han (JVE 2013)".into(),
        ),
        Block::Paragraph(format!(
            "Written by `spacearm paper` (spacearm {}). Every case below was simulated from its \
             scenario file; the model is derived from first principles and checked against \
             Pinocchio (docs/model.md lists every difference from the paper's printed equations). \
             Displacements are those of the paper's Fig. 2: the ender position in the base frame \
             minus its rest position (the straight pose). Settling times use a band of ±{}% of each \
             signal's peak; final offsets and amplitudes are the mean and half the peak-to-peak \
             over the last {} s.",
            spacearm_study::summary::SPACEARM_VERSION,
            models.first().map_or(2.0, |m| m.analysis.band * 100.0),
            models.first().map_or(1.0, |m| m.analysis.tail),
        )),
        Block::Image(
            "overview.png".into(),
            "Ender displacement of every case".into(),
        ),
    ]
}

/// The values of `parameters` (key paths with bounds, as `spacearm fit --parameter`) of
/// `model` that reproduce `targets` (as `--target METRIC=VALUE`): the fit of `spacearm fit`.
fn fit_targets(model: &Model, parameters: &[&str], targets: &[(&str, f64)]) -> Result<Fit> {
    let parameters = parameters
        .iter()
        .map(|p| FitParameter::parse(p))
        .collect::<Result<Vec<_>, _>>()?;
    let targets = targets
        .iter()
        .map(|&(m, v)| Target::new(m, v))
        .collect::<Result<Vec<_>, _>>()?;
    let spec = FitSpec {
        options: FitOptions {
            jobs: spacearm_study::runner::threads(None, parameters.len()),
            ..FitOptions::default()
        },
        parameters,
        data: None,
        signals: None,
        targets,
        weights: vec![],
    };
    let problem = fit::Problem::new(model, &spec)?;
    Ok(fit::fit(&problem, &crate::interrupt::requested)?)
}

/// The one fitted value of a one-parameter fit that reproduces its target exactly.
fn fitted_value(f: &Fit) -> Result<f64> {
    let d = &f.document;
    anyhow::ensure!(
        d.converged && d.rms_residual < 1e-6,
        "the fit did not reach its target: {}",
        f.termination
    );
    Ok(d.parameters.0[0].1.value)
}

fn first_damped(modes: &[Mode]) -> f64 {
    modes.first().map_or(f64::NAN, |m| m.damped_frequency_hz)
}

/// The metrics of `column` of a fresh simulation of `model`.
fn metrics_of(model: &Model, column: &str) -> Result<SignalMetrics> {
    let sim = spacearm::simulate(model).with_context(|| format!("{}: simulation", model.name))?;
    let x = sim
        .trajectory
        .column(column)
        .with_context(|| format!("no column {column}"))?;
    Ok(signal_metrics(x, model.output_rate, &model.analysis)?)
}

/// The fits' rows, and E3-I1's metrics with a 2 Hz base rotation (for the E3 rows).
fn fits(run: &Run<'_>) -> Result<(Vec<Row>, Option<SignalMetrics>)> {
    let mut fit = Vec::new();
    let k_freq = match run.reference {
        Some(m) => Some(frequency_fits(m, &mut fit)?),
        None => None,
    };
    if let Some((_, e2)) = run.find("E2-I1") {
        let k = fitted_value(&fit_targets(
            e2,
            &[STIFFNESS],
            &[("metrics.ender_dy.final_offset", 7.5e-3)],
        )?)?;
        let note = match k_freq {
            Some(kf) => format!(
                "inconsistent with the k = {kf:.1} N·m/rad that gives 4.3 Hz: no single stiffness reproduces both"
            ),
            None => "—".into(),
        };
        fit.push(vec![
            "E2-I1 static offset = 7.5 mm (§3.4.2)".into(),
            format!("joint stiffness k = {k:.1} N·m/rad"),
            note,
        ]);
    }
    let e3_two_hz = match run.find("E3-I1") {
        Some((_, e3)) if e3.base.rotation.is_some() => {
            let mut v = e3.clone();
            if let Some(r) = &mut v.base.rotation {
                r.frequency = 2.0;
            }
            let my = metrics_of(&v, "ender_dy")?;
            fit.push(vec![
                "E3-I1 periodic amplitude 2.5 mm at 2 Hz (§3.4.3)".into(),
                "base rotation ω_z = 0.5 cos(2π·2t) instead of cos(2πt)".into(),
                format!(
                    "gives a periodic y amplitude of {} at {}",
                    mm(my.final_amplitude),
                    main_frequency(&my).map_or("—".into(), |f| format!("{f:.2} Hz"))
                ),
            ]);
            Some(my)
        }
        _ => None,
    };
    Ok((fit, e3_two_hz))
}

/// The stiffness (and target mass) that give the paper's 4.3 Hz (and 3.3 Hz); returns the
/// stiffness.
fn frequency_fits(m: &Model, fit: &mut Vec<Row>) -> Result<f64> {
    let fitted = fit_targets(m, &[STIFFNESS], &[("modes[0].damped_frequency_hz", 4.3)])?;
    let k = fitted_value(&fitted)?;
    let cap = modes_captured(&fitted.model)?.map(|c| first_damped(&c));
    fit.push(vec![
        "first damped mode of the bare arm = 4.3 Hz (§3.4.1)".into(),
        format!(
            "joint stiffness k = {k:.1} N·m/rad (stated: {})",
            m.joints[0].stiffness
        ),
        match cap {
            Some(f) => format!("with the target the first mode is then {f:.2} Hz (paper: 3.3 Hz)"),
            None => "—".into(),
        },
    ]);
    if !m.captures.is_empty() {
        let base = m.captures[0];
        let mt = fitted_value(&fit_targets(
            m,
            &["capture[0].mass=0.01:50"],
            &[("modes_captured[0].damped_frequency_hz", 3.3)],
        )?)?;
        fit.push(vec![
            "first damped mode with the target = 3.3 Hz (§3.4.1)".into(),
            format!("target mass m_t = {mt:.2} kg (stated: {} kg)", base.mass),
            "at the stated stiffness".into(),
        ]);
    }
    Ok(k)
}

/// Why our settling differs: the first mode's decay rate against the paper's time.
fn decay_note(m: &Model, paper_s: f64) -> String {
    let rate = first_mode(m).map(|f| f.damping_ratio * 2.0 * std::f64::consts::PI * f.frequency_hz);
    match rate {
        Some(zw) => format!(
            "our first mode{} decays as e^(−{zw:.2} t), reaching 2 % in {:.2} s; the paper's {paper_s} s needs a decay rate of about {:.2} s⁻¹, i.e. less damping than eq. (14) with its stated coefficients gives (or a looser, visual criterion)",
            if m.captures.is_empty() {
                ""
            } else {
                " (target attached)"
            },
            (50f64).ln() / zw,
            (50f64).ln() / paper_s
        ),
        None => "—".into(),
    }
}

/// Why our first frequency differs from the paper's 4.3 Hz.
fn freq_note(run: &Run<'_>) -> String {
    match (
        run.bare.first(),
        run.captured.as_ref().and_then(|c| c.first()),
    ) {
        (Some(a), Some(c)) => format!(
            "the stated arm's first damped mode is {:.2} Hz; 4.3 Hz is what the arm with the 1 kg target gives ({:.2} Hz) — see the fits below",
            a.damped_frequency_hz, c.damped_frequency_hz
        ),
        (Some(a), None) => format!(
            "the stated arm's first damped mode is {:.2} Hz",
            a.damped_frequency_hz
        ),
        _ => "—".into(),
    }
}

/// §3.4.1: Excitation 1, settling and the frequency centre.
fn e1_rows(run: &Run<'_>) -> Vec<Row> {
    let mut rows = Vec::new();
    for (case, paper_settle) in [("E1-I1", 2.5), ("E1-I2", 3.5), ("E1-I3", 5.0)] {
        let Some((s, model)) = run.find(case) else {
            continue;
        };
        let Some(m) = &s.metrics else {
            continue;
        };
        let (dy, dx) = (&m.ender_dy, &m.ender_dx);
        rows.push(row(
            "3.4.1",
            case,
            "stabilizes at 0 after",
            &format!("≈ {paper_settle} s"),
            format!(
                "{} (y), {} (x); final offsets {}, {}",
                settling(dy, 2),
                settling(dx, 2),
                mm(dy.final_offset),
                mm(dx.final_offset)
            ),
            decay_note(model, paper_settle),
        ));
        let paper_f = if case == "E1-I3" { "3.3 Hz" } else { "4.3 Hz" };
        rows.push(row(
            "3.4.1",
            case,
            "frequency centre of y",
            paper_f,
            main_frequency(dy).map_or("—".into(), |f| format!("{f:.2} Hz")),
            if case == "E1-I3" {
                "after the capture our first mode is the captured arm's (see the modes table); the paper's 3.3 Hz needs a heavier target or softer joints (fits below)".into()
            } else {
                freq_note(run)
            },
        ));
    }
    rows
}

/// §3.4.2: Excitation 2, the static offsets and their frequencies.
fn e2_rows(run: &Run<'_>) -> Vec<Row> {
    let mut rows = Vec::new();
    let y_centre = |s: &Summary| {
        format!(
            "0 Hz (offset) and {}",
            s.metrics
                .as_ref()
                .and_then(|m| main_frequency(&m.ender_dy))
                .map_or("—".into(), |f| format!("{f:.2} Hz"))
        )
    };
    if let Some((s, _)) = run.find("E2-I1")
        && let Some(m) = &s.metrics
    {
        rows.push(row(
            "3.4.2",
            "E2-I1",
            "offset at 3 s: y / x",
            "7.5 mm / ≈ 0 mm",
            format!("{} / {}", mm(m.ender_dy.final_offset), mm(m.ender_dx.final_offset)),
            "the static deflection under the inertial force −m·a; an independent energy minimization gives the same (test paper_cases::excitation_2_settles_at_the_static_deflection). The paper's value needs softer joints (fits below). Our offset is +y because the base accelerates at (5, −5) m/s² and the arm feels −m·a (docs/model.md, difference 2)".into(),
        ));
        rows.push(row(
            "3.4.2",
            "E2-I1",
            "frequency centres of y",
            "0 Hz and 4.3 Hz",
            y_centre(s),
            freq_note(run),
        ));
    }
    if let Some((s, e2i3)) = run.find("E2-I3")
        && let Some(m) = &s.metrics
    {
        let bare = run
            .find("E2-I1")
            .and_then(|(s, _)| s.metrics.as_ref())
            .map_or(f64::NAN, |m| m.ender_dy.final_offset);
        let ours = m.ender_dy.final_offset;
        rows.push(row(
            "3.4.2",
            "E2-I3",
            "stabilizing time; offset y",
            "≈ 4 s; 11.5 mm",
            format!("{}; {}", settling(&m.ender_dy, 2), mm(ours)),
            format!(
                "offset: the static deflection with the target, {:.2}× the bare arm's (the paper's 11.5/7.5 = {:.2}×), so the paper's offsets are ≈ {:.2}× and {:.2}× ours; time: {}",
                ours / bare,
                11.5 / 7.5,
                7.5e-3 / bare,
                11.5e-3 / ours,
                decay_note(e2i3, 4.0)
            ),
        ));
        rows.push(row(
            "3.4.2",
            "E2-I3",
            "frequency centres of y",
            "0 Hz and 3.3 Hz",
            y_centre(s),
            "the captured arm's first mode; see the fits".into(),
        ));
    }
    rows
}

/// §3.4.3: Excitation 3, the periodic amplitude and its frequencies.
fn e3_rows(run: &Run<'_>, e3_two_hz: Option<&SignalMetrics>) -> Vec<Row> {
    let mut rows = Vec::new();
    for (case, paper_amp, paper_f) in [
        (
            "E3-I1",
            "0.02 mm (x), 2.5 mm (y) after 2.5 s",
            "2 Hz and 4.3 Hz",
        ),
        ("E3-I3", "≈ 3 mm (y) after 4 s", "2 Hz and 3.3 Hz"),
    ] {
        let Some((s, _)) = run.find(case) else {
            continue;
        };
        let Some(m) = &s.metrics else {
            continue;
        };
        let (dx, dy) = (&m.ender_dx, &m.ender_dy);
        let two_hz = match (e3_two_hz, case) {
            (Some(m), "E3-I1") => format!(
                "; with a 2 Hz base rotation it would be {} at 2 Hz (fits below)",
                mm(m.final_amplitude)
            ),
            _ => String::new(),
        };
        rows.push(row(
            "3.4.3",
            case,
            "periodic amplitude",
            paper_amp,
            format!("{} (x), {} (y)", mm(dx.final_amplitude), mm(dy.final_amplitude)),
            format!(
                "the base rotation acts through the Euler term −M·α (y, at the base frequency) and the centrifugal term ∝ ω² (x, at twice it); with ω_z = 0.5 cos(2πt) our y amplitude is below the paper's{two_hz}"
            ),
        ));
        rows.push(row(
            "3.4.3",
            case,
            "frequency centres of y",
            paper_f,
            freq_list(dy),
            format!(
                "the periodic part is at the base frequency 1 Hz in y (x: {}); the paper's 2 Hz is twice the stated base frequency",
                main_frequency(dx).map_or("—".into(), |f| format!("{f:.2} Hz"))
            ),
        ));
    }
    rows
}

/// The y range (mm) over the second half of a run, and the frequency below which 99 % of that
/// half's (mean-removed, Hann-windowed) spectral power lies.
fn late_range_and_band(c: &CaseData) -> Result<(f64, f64, f64)> {
    let t_end = c.t.last().copied().unwrap_or(0.0);
    let late: Vec<f64> =
        c.t.iter()
            .zip(&c.dy_mm)
            .filter(|(t, _)| **t >= t_end / 2.0)
            .map(|(_, y)| *y)
            .collect();
    let lo = late.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = late.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let fs = if c.t.len() > 1 {
        1.0 / (c.t[1] - c.t[0])
    } else {
        1.0
    };
    let sp = spacearm_signal::amplitude_spectrum(
        &late,
        fs,
        &spacearm_signal::SpectrumOptions::default(),
    )
    .context("spectrum of the late response")?;
    let power: Vec<f64> = sp.amplitudes.iter().map(|a| a * a).collect();
    let total: f64 = power.iter().sum();
    let (mut acc, mut f99) = (0.0, 0.0);
    for (f, p) in sp.frequencies_hz.iter().zip(&power) {
        acc += p;
        f99 = *f;
        if acc >= 0.99 * total {
            break;
        }
    }
    Ok((lo, hi, f99))
}

/// Why the noise content of a random case is what it is: its disturbance band and first mode.
fn noise_note(model: Option<&Model>, narrow_band: bool) -> String {
    let bands: Vec<String> = model
        .map(|m| {
            m.base
                .disturbances
                .iter()
                .map(|d| {
                    let (lo, hi) = d.spectrum().support();
                    format!("[{lo:.1}, {hi:.1}] Hz")
                })
                .collect()
        })
        .unwrap_or_default();
    let f1 = model
        .and_then(first_mode)
        .map_or(f64::NAN, |f| f.damped_frequency_hz);
    format!(
        "set by our disturbance's own band, {} (the paper gives the shape, not the band edges), shaped by the arm's first mode at {f1:.2} Hz{}",
        if bands.is_empty() {
            "—".to_string()
        } else {
            bands.join(", ")
        },
        if narrow_band {
            "; a narrow band around 2 Hz gives the paper's 0–6 Hz content only if it is wider than ours"
        } else {
            ""
        }
    )
}

/// §3.4.4 and §3.4.5: random excitations, the late range and the noise content.
fn random_rows(run: &Run<'_>) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    for (sec, prefix, paper_range, paper_band) in [
        (
            "3.4.4",
            "E4",
            "±5 mm after ≈ 2.5 / 1.5 / 2 s (I1 / I2 / I3)",
            6.0,
        ),
        ("3.4.5", "E5", "±5 mm, as E4", 10.0),
    ] {
        let present: Vec<&CaseData> = ["I1", "I2", "I3"]
            .iter()
            .filter_map(|i| {
                let name = format!("{prefix}-{i}");
                run.cases.iter().find(|c| c.summary.name == name)
            })
            .collect();
        if present.is_empty() {
            rows.push(row(
                sec,
                &format!("{prefix}-*"),
                "range and noise content",
                paper_range,
                "not simulated".into(),
                "no E4/E5 scenario files in this run".into(),
            ));
        }
        for c in present {
            let name = &c.summary.name;
            let (lo, hi, f99) = late_range_and_band(c)?;
            rows.push(row(
                sec,
                name,
                "late range of y (second half of the run)",
                paper_range,
                format!("[{lo:.2}, {hi:.2}] mm"),
                "the paper shows the disturbance's shape, not its level: our rms was chosen to give about ±5 mm (see the scenario file); the transient of the impact dominates the peak".into(),
            ));
            let model = run.models.iter().find(|m| &m.name == name).copied();
            rows.push(row(
                sec,
                name,
                "noise content of y",
                &format!("0–{paper_band} Hz"),
                format!("99 % of the late power below {f99:.1} Hz"),
                noise_note(model, sec == "3.4.4"),
            ));
        }
    }
    Ok(rows)
}

/// "What the paper's numbers would need": the fits' table.
fn fits_section(fit: Vec<Row>) -> Vec<Block> {
    vec![
        Block::Heading(2, "What the paper's numbers would need".into()),
        Block::Paragraph(
            "With its stated parameters the paper's frequencies, offsets and amplitudes cannot be reached. \
             Each row changes one parameter. The first three find, with `spacearm fit` on spacearm's modal \
             analysis or simulation (one parameter, one target), the value that reproduces one of the paper's numbers; the last \
             tries the base frequency that the paper's 2 Hz suggests and shows how close it comes."
                .into(),
        ),
        table(&["paper's number", "parameter that reaches it", "consequence"], fit),
    ]
}

/// "Stiffness and damping at once": the joint fit of both joints' stiffness and viscous
/// friction to the paper's 4.3 Hz, 7.5 mm and 2.5 s, and how well it reproduces them.
///
/// On E2-I1 (the case whose offset the paper states; its modes are every bare case's), with
/// three targets: the first damped mode, the static offset, and the 2.5 s as a decay rate —
/// the first mode's envelope e^(−σt) falls to the settling band (2 % of the peak) at
/// t = ln(1/band)/σ. A settling time is a step function of the parameters (the last sample
/// outside the band), which a Jacobian cannot use; the decay rate is smooth, and E1-I1 is then
/// simulated with the fitted joints to give the settling time itself.
fn joint_fit(run: &Run<'_>) -> Result<Vec<Block>> {
    let Some((_, e2)) = run.find("E2-I1") else {
        return Ok(vec![]);
    };
    let (paper_f, paper_offset, paper_settle) = (4.3, 7.5e-3, 2.5);
    // σ = ln(1/band)/t_s
    let sigma = (1.0 / e2.analysis.band).ln() / paper_settle;
    let f = fit_targets(
        e2,
        &[STIFFNESS, VISCOUS],
        &[
            ("modes[0].damped_frequency_hz", paper_f),
            ("metrics.ender_dy.final_offset", paper_offset),
            ("poles[0].real", -sigma),
        ],
    )?;
    let d = &f.document;
    // E1-I1 with the fitted joints: its settling time, simulated
    let e1_settling = match run.find("E1-I1") {
        Some((_, e1)) => {
            let mut m = e1.clone();
            m.joints = f.model.joints.clone();
            Some(metrics_of(&m, "ender_dy")?)
        }
        None => None,
    };
    let parameter_rows = joint_fit_parameter_rows(&f);
    let miss = |got: f64, want: f64| format!("{:+.2} %", 100.0 * (got / want - 1.0));
    let (_, _, f_got) = f.targets[0];
    let (_, _, offset_got) = f.targets[1];
    let (_, _, pole_got) = f.targets[2];
    let mut target_rows = vec![
        vec![
            "first damped mode 4.3 Hz (§3.4.1)".into(),
            format!("{paper_f} Hz"),
            format!("{f_got:.3} Hz"),
            miss(f_got, paper_f),
        ],
        vec![
            "E2-I1 static offset 7.5 mm (§3.4.2)".into(),
            mm(paper_offset),
            mm(offset_got),
            miss(offset_got, paper_offset),
        ],
        vec![
            "E1-I1 settles after ≈ 2.5 s (§3.4.1), as the first mode's decay rate σ".into(),
            format!("{sigma:.3} s⁻¹"),
            format!("{:.3} s⁻¹", -pole_got),
            miss(-pole_got, sigma),
        ],
    ];
    if let Some(m) = &e1_settling {
        target_rows.push(vec![
            "E1-I1 settling time, simulated with the fitted joints".into(),
            format!("≈ {paper_settle} s"),
            settling(m, 2),
            m.settling_time
                .map_or("—".into(), |t| miss(t, paper_settle)),
        ]);
    }
    let mut b = vec![
        Block::Heading(2, "Stiffness and damping at once: a joint fit".into()),
        Block::Paragraph(joint_fit_intro(e2.analysis.band, &f)),
        table(
            &["parameter", "stated", "fitted", "95 % interval"],
            parameter_rows,
        ),
        table(&["paper's number", "paper", "fitted", "miss"], target_rows),
    ];
    if !d.warnings.is_empty() {
        b.push(Block::Paragraph(format!(
            "The fit's warnings: {}.",
            d.warnings.join("; ")
        )));
    }
    Ok(b)
}

/// The parameter rows of the joint fit's table.
fn joint_fit_parameter_rows(f: &Fit) -> Vec<Vec<String>> {
    let units = ["N·m/rad", "N·m·s/rad"];
    f.document
        .parameters
        .0
        .iter()
        .zip(units)
        .map(|((key, p), unit)| {
            vec![
                format!("`{key}`"),
                format!("{} {unit}", p.initial),
                format!("{:.4} {unit}", p.value),
                p.ci95
                    .map_or("—".into(), |[a, b]| format!("[{a:.4}, {b:.4}]")),
            ]
        })
        .collect()
}

/// The paragraph that introduces the joint fit.
fn joint_fit_intro(band: f64, f: &Fit) -> String {
    let d = &f.document;
    format!(
        "`spacearm fit` varies both joints' stiffness and viscous friction B_v together \
         (E2-I1, targets alone, Levenberg–Marquardt) to reproduce three of the paper's \
         numbers at once: the first damped mode of 4.3 Hz, E2-I1's static offset of 7.5 mm \
         and E1-I1's settling after about 2.5 s. A settling time is a step function of the \
         parameters, so the fit uses the decay rate that gives it: the first mode's \
         envelope e^(−σt) reaches the settling band (±{}% of the peak) after 2.5 s for \
         σ = ln(1/{})/2.5 s; E1-I1 is then simulated with the fitted joints. Each number \
         is weighted by 1/|its value|, so the residuals are relative misses. The fit {} \
         after {} iterations ({} evaluations) with an rms relative miss of {:.2} %: three \
         numbers, two parameters, so the intervals below come from that miss with one \
         degree of freedom, not from measurement noise.",
        band * 100.0,
        band,
        if d.converged {
            "converged"
        } else {
            "did not converge"
        },
        d.iterations,
        d.evaluations,
        100.0 * d.rms_residual,
    )
}
