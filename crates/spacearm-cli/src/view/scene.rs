//! The data embedded in `view.html`: the frames, the arm's geometry at each frame, the plotted
//! signals, and what the page needs to draw them ([`Scene`]).
//!
//! ## Frames (the decimation rule)
//!
//! Of the n output samples, the frames are samples k = 0, s, 2s, … and always the last one, with
//! the stride s = max(1, ⌈(n − 1)/([`MAX_FRAMES`] − 1)⌉); so there are at most [`MAX_FRAMES`]
//! frames, evenly spaced but for the last interval, which may be shorter ([`frame_samples`]).
//! Every embedded value of a frame is the sample's own (rounded to `f32`), except the ender load.
//! A frame stands for its own sample and those before the next frame; it shows its own sample's
//! load, or if none acts there, the first load acting among the others, so a pulse shorter than
//! the stride still shows (at most a frame early), and a pulse whose edges are frames shows on
//! exactly its frames.
//!
//! ## Geometry
//!
//! `point{i}_x`, `point{i}_y` (i = 1..N) are the end of link i in the base frame B (m, relative to
//! O): o_{i+1} for i < N, the ender p_E for i = N, computed by the core's
//! [`spacearm::dynamics::kinematics`] from the frame's joint angles. `rest_points` are the same at
//! the joints' rest angles θ_rest. The page draws point i at p_rest + k·(p − p_rest) (the
//! deflection ×k about the rest pose, like a finite-element program's deformation scale),
//! rotated by the base angle θ₀ and put at O's world position.
//!
//! The base: `base_angle` (θ₀) and `base_x`, `base_y` (O in the world, m) come from the time
//! series' columns of those names when it has them (a free-floating base writes them). Otherwise
//! θ₀ is the scenario's prescribed [`spacearm::BaseMotion`] and O's position is the integral of its
//! velocity by the trapezoidal rule over the output samples from O = 0 at t = 0 (exact for the
//! constant velocity and acceleration of Excitations 1 and 2).
//!
//! ## Encoding
//!
//! `times` is the base64 (standard alphabet, padded) of the frames' times (s), `frames`
//! little-endian IEEE-754 `f64` values, exactly the time series' `t`. `data` is the base64 of
//! the other columns one after the other, in the order of `columns`, each `frames` little-endian
//! `f32` values (7 significant digits: 0.1 µm on a 1 m arm).

use anyhow::{Context, Result, bail};
use base64::Engine as _;
use serde::Serialize;
use spacearm::Trajectory;
use spacearm::{Data, Model};

/// The most frames a view embeds.
pub const MAX_FRAMES: usize = 2000;

/// The deflection the default exaggeration k aims at, as a fraction of the arm's reach Σ lᵢ:
/// k is the largest of 1, 2, 5, 10, 20, … with k·(largest deflection) ≤ this fraction of the
/// reach (and 1 when the arm's deflection is already that large).
const DEFAULT_DEFLECTION_OF_REACH: f64 = 0.1;

/// The largest exaggeration offered.
pub const MAX_EXAGGERATION: f64 = 10_000.0;

/// Everything the page's script reads (serialized to JSON in the page).
#[derive(Debug, Serialize)]
pub struct Scene {
    /// Version of this layout.
    pub format: u32,
    pub name: String,
    pub spacearm_version: &'static str,
    pub n_links: usize,
    /// Simulated time (s).
    pub duration: f64,
    /// Output sample rate (Hz).
    pub output_rate: f64,
    /// Rows of the time series.
    pub samples: usize,
    /// Stride s of [`frame_samples`].
    pub stride: usize,
    /// Number of frames.
    pub frames: usize,
    /// lᵢ (m).
    pub link_lengths: Vec<f64>,
    /// The N points of the rest pose, base frame (m).
    pub rest_points: Vec<[f64; 2]>,
    /// Largest distance of a drawn point from its rest position over the frames (m).
    pub max_deflection: f64,
    /// The exaggeration k the page starts with.
    pub exaggeration: f64,
    /// Where θ₀ and O's position came from.
    pub base_source: BaseSource,
    /// Captured targets, in time order.
    pub captures: Vec<SceneCapture>,
    /// Names of the embedded columns, in the order of `data`.
    pub columns: Vec<String>,
    /// The plots the page offers.
    pub plots: Vec<PlotGroup>,
    /// The frames' times, see the module docs.
    pub times: String,
    /// The columns' values, see the module docs.
    pub data: String,
}

/// Where the base's angle and position came from: `"columns"` (the time series) or
/// `"scenario"` (the prescribed motion; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct BaseSource {
    pub angle: &'static str,
    pub position: &'static str,
}

/// A captured target as the page draws it.
#[derive(Debug, Serialize)]
pub struct SceneCapture {
    /// t_c (s).
    pub time: f64,
    /// m_t (kg).
    pub mass: f64,
    /// I_t (kg·m²).
    pub inertia: f64,
    /// Distance of its centre beyond the ender along the last link (m).
    pub offset: f64,
}

/// One linked plot: a few columns on one axis.
#[derive(Debug, Serialize)]
pub struct PlotGroup {
    /// Short identifier (also the checkbox's value).
    pub id: String,
    pub title: String,
    /// Unit of the axis after `scale`.
    pub unit: String,
    /// Factor from the column's SI unit to `unit`.
    pub scale: f64,
    /// Shown when the page opens.
    pub shown: bool,
    pub series: Vec<PlotSeries>,
}

/// One line of a plot.
#[derive(Debug, Serialize)]
pub struct PlotSeries {
    /// The embedded column.
    pub column: String,
    /// Its legend label.
    pub label: String,
}

/// The samples shown as frames (see the module docs): k = 0, s, 2s, … and the last.
pub fn frame_samples(samples: usize) -> Vec<usize> {
    if samples == 0 {
        return Vec::new();
    }
    let stride = stride(samples);
    let mut frames: Vec<usize> = (0..samples).step_by(stride).collect();
    if frames.last() != Some(&(samples - 1)) {
        frames.push(samples - 1);
    }
    frames
}

/// s = max(1, ⌈(n − 1)/(MAX_FRAMES − 1)⌉).
fn stride(samples: usize) -> usize {
    samples.saturating_sub(1).div_ceil(MAX_FRAMES - 1).max(1)
}

/// The embedded columns while they are being built.
struct Columns {
    names: Vec<String>,
    values: Vec<Vec<f32>>,
}

impl Columns {
    fn push(&mut self, name: impl Into<String>, values: Vec<f32>) {
        self.names.push(name.into());
        self.values.push(values);
    }

    fn has(&self, name: &str) -> bool {
        self.names.iter().any(|n| n == name)
    }
}

/// Build the scene of `traj`, a simulation of `model`.
///
/// The trajectory needs `t` and `theta1..N`; every other column is used when present (see the
/// module docs for what replaces the base and load columns when they are missing).
pub fn build(model: &Model, traj: &Trajectory) -> Result<Scene> {
    let n = model.n();
    let col = |name: &str| {
        traj.column(name)
            .with_context(|| format!("the time series has no column `{name}`"))
    };
    let t = col("t")?;
    let theta: Vec<&[f64]> = (1..=n)
        .map(|i| col(&format!("theta{i}")))
        .collect::<Result<_>>()?;
    if t.is_empty() {
        bail!("the time series has no samples");
    }
    let frames = frame_samples(t.len());
    let at_frames = |x: &[f64]| -> Vec<f32> { frames.iter().map(|&k| x[k] as f32).collect() };
    let mut cols = Columns {
        names: Vec::new(),
        values: Vec::new(),
    };

    // the arm: the end of each link in the base frame, and the same at rest
    let (rest_points, max_deflection) = arm_columns(model, &theta, &frames, &mut cols);

    // the base: from the time series' columns, else from the prescribed motion
    let (base_x, base_y, base_angle, base_source) = base_at_samples(model, traj, t);
    cols.push("base_x", at_frames(&base_x));
    cols.push("base_y", at_frames(&base_y));
    cols.push("base_angle", at_frames(&base_angle));

    // the ender load: the frame's own, or the first one acting before the next frame
    let [fx, fy, mz] = load_at_samples(model, traj, t);
    let [fx, fy, mz] = load_at_frames(&frames, [&fx, &fy, &mz]);
    cols.push("load_fx", fx);
    cols.push("load_fy", fy);
    cols.push("load_mz", mz);

    // the plotted signals, as written in the time series
    let plots = plot_columns(n, traj, &at_frames, &mut cols)?;

    let reach: f64 = model.links.iter().map(|l| l.length).sum();
    // the columns one after the other, f32 little-endian; the frame times f64
    let mut bytes = Vec::with_capacity(4 * frames.len() * cols.values.len());
    for values in &cols.values {
        for v in values {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    let times: Vec<u8> = frames.iter().flat_map(|&k| t[k].to_le_bytes()).collect();
    Ok(Scene {
        format: 1,
        name: model.name.clone(),
        spacearm_version: spacearm_study::summary::SPACEARM_VERSION,
        n_links: n,
        duration: model.duration,
        output_rate: model.output_rate,
        samples: t.len(),
        stride: stride(t.len()),
        frames: frames.len(),
        link_lengths: model.links.iter().map(|l| l.length).collect(),
        rest_points,
        max_deflection,
        exaggeration: default_exaggeration(max_deflection, reach),
        base_source,
        captures: model
            .captures
            .iter()
            .map(|c| SceneCapture {
                time: c.time,
                mass: c.mass,
                inertia: c.inertia,
                offset: c.offset,
            })
            .collect(),
        columns: cols.names,
        plots,
        times: base64::engine::general_purpose::STANDARD.encode(times),
        data: base64::engine::general_purpose::STANDARD.encode(bytes),
    })
}

/// `point1_x, point1_y, …` (the end of each link in the base frame at each frame) into `cols`;
/// returns the ends at rest and the largest distance of a link end from its rest position (m).
fn arm_columns(
    model: &Model,
    theta: &[&[f64]],
    frames: &[usize],
    cols: &mut Columns,
) -> (Vec<[f64; 2]>, f64) {
    let n = model.n();
    let rest_angles: Vec<f64> = model.joints.iter().map(|j| j.rest_angle).collect();
    let mut d = Data::new(model);
    let rest_points = link_ends_base(model, &rest_angles, &mut d);
    let mut points = vec![[Vec::new(), Vec::new()]; n];
    let mut q = vec![0.0; n];
    let mut max_deflection = 0.0f64;
    for &k in frames {
        for (qi, th) in q.iter_mut().zip(theta) {
            *qi = th[k];
        }
        for (i, p) in link_ends_base(model, &q, &mut d).into_iter().enumerate() {
            let r = rest_points[i];
            max_deflection = max_deflection.max((p[0] - r[0]).hypot(p[1] - r[1]));
            points[i][0].push(p[0] as f32);
            points[i][1].push(p[1] as f32);
        }
    }
    for (i, [x, y]) in points.into_iter().enumerate() {
        cols.push(format!("point{}_x", i + 1), x);
        cols.push(format!("point{}_y", i + 1), y);
    }
    (rest_points, max_deflection)
}

/// The plot groups of N links with the series the time series has, their columns added to
/// `cols` (at the frames, by `at_frames`) when not there yet.
fn plot_columns(
    n: usize,
    traj: &Trajectory,
    at_frames: &dyn Fn(&[f64]) -> Vec<f32>,
    cols: &mut Columns,
) -> Result<Vec<PlotGroup>> {
    let plots = plot_groups(n);
    for group in &plots {
        for s in &group.series {
            if !cols.has(&s.column) {
                let x = traj
                    .column(&s.column)
                    .with_context(|| format!("internal: plot column `{}` is missing", s.column))?;
                cols.push(s.column.clone(), at_frames(x));
            }
        }
    }
    Ok(plots
        .into_iter()
        .filter_map(|mut g| {
            g.series.retain(|s| cols.has(&s.column));
            (!g.series.is_empty()).then_some(g)
        })
        .collect())
}

/// The end of each link in the base frame at joint angles `q`: o₂, …, o_N, p_E (m, from O).
fn link_ends_base(model: &Model, q: &[f64], d: &mut Data) -> Vec<[f64; 2]> {
    // with θ₀ = 0 the world frame of the kinematics is the base frame
    d.q.copy_from_slice(q);
    d.base.angle = 0.0;
    spacearm::dynamics::kinematics(model, d);
    let mut ends: Vec<[f64; 2]> = d.joint_w[1..].to_vec();
    ends.push(d.ender_b);
    ends
}

/// θ₀ and O's world position at every sample, and where they came from (module docs).
fn base_at_samples(
    model: &Model,
    traj: &Trajectory,
    t: &[f64],
) -> (Vec<f64>, Vec<f64>, Vec<f64>, BaseSource) {
    let (angle, angle_source) = match traj.column("base_angle") {
        Some(a) => (a.to_vec(), "columns"),
        None => {
            let a = t.iter().map(|&t| model.base.state(t).angle).collect();
            (a, "scenario")
        }
    };
    let source = |position| BaseSource {
        angle: angle_source,
        position,
    };
    if let (Some(x), Some(y)) = (traj.column("base_x"), traj.column("base_y")) {
        return (x.to_vec(), y.to_vec(), angle, source("columns"));
    }
    // p_O(t_k) = p_O(t_{k−1}) + (v(t_{k−1}) + v(t_k))/2 · (t_k − t_{k−1}),  p_O(t_0) = 0
    let (mut x, mut y) = (Vec::with_capacity(t.len()), Vec::with_capacity(t.len()));
    let (mut px, mut py) = (0.0, 0.0);
    let mut prev = (t[0], model.base.state(t[0]).velocity_w);
    for &tk in t {
        let v = model.base.state(tk).velocity_w;
        let h = tk - prev.0;
        px += 0.5 * (prev.1[0] + v[0]) * h;
        py += 0.5 * (prev.1[1] + v[1]) * h;
        x.push(px);
        y.push(py);
        prev = (tk, v);
    }
    (x, y, angle, source("scenario"))
}

/// F_x, F_y (world, N) and M_z (N·m) at every sample: the time series' `load_*` columns, else
/// the scenario's pulses.
fn load_at_samples(model: &Model, traj: &Trajectory, t: &[f64]) -> [Vec<f64>; 3] {
    if let (Some(fx), Some(fy), Some(mz)) = (
        traj.column("load_fx"),
        traj.column("load_fy"),
        traj.column("load_mz"),
    ) {
        return [fx.to_vec(), fy.to_vec(), mz.to_vec()];
    }
    let mut out = [Vec::new(), Vec::new(), Vec::new()];
    for &tk in t {
        let (f, m) = spacearm::Load::total(&model.loads, tk);
        out[0].push(f[0]);
        out[1].push(f[1]);
        out[2].push(m);
    }
    out
}

/// The load shown at each frame: its own sample's, or if that is zero, the first non-zero one
/// among the samples before the next frame.
fn load_at_frames(frames: &[usize], load: [&[f64]; 3]) -> [Vec<f32>; 3] {
    let mut out = [Vec::new(), Vec::new(), Vec::new()];
    let samples = load[0].len();
    for (f, &k) in frames.iter().enumerate() {
        let end = frames.get(f + 1).copied().unwrap_or(samples);
        let acts = |j: usize| load.iter().any(|c| c[j] != 0.0);
        let j = (k..end).find(|&j| acts(j)).unwrap_or(k);
        for (o, c) in out.iter_mut().zip(load) {
            o.push(c[j] as f32);
        }
    }
    out
}

/// The default exaggeration (see [`DEFAULT_DEFLECTION_OF_REACH`]).
fn default_exaggeration(max_deflection: f64, reach: f64) -> f64 {
    let mut k = 1.0;
    if max_deflection.is_nan() || max_deflection <= 0.0 {
        return k;
    }
    let limit = DEFAULT_DEFLECTION_OF_REACH * reach / max_deflection;
    for next in exaggerations() {
        if next <= limit {
            k = next;
        }
    }
    k
}

/// The exaggerations offered: 1, 2, 5, 10, 20, 50, … up to [`MAX_EXAGGERATION`].
pub fn exaggerations() -> impl Iterator<Item = f64> {
    (0..5)
        .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
        .filter(|&k| k <= MAX_EXAGGERATION)
}

/// The plots offered for N links, with the columns they draw.
fn plot_groups(n: usize) -> Vec<PlotGroup> {
    let series = |cols: Vec<(String, String)>| {
        cols.into_iter()
            .map(|(column, label)| PlotSeries { column, label })
            .collect()
    };
    let per_joint = |f: &dyn Fn(usize) -> (String, String)| (1..=n).map(f).collect::<Vec<_>>();
    let mut groups = vec![
        PlotGroup {
            id: "displacement".into(),
            title: "Ender displacement (base frame)".into(),
            unit: "mm".into(),
            scale: 1e3,
            shown: true,
            series: series(vec![
                ("ender_dx".into(), "dx".into()),
                ("ender_dy".into(), "dy".into()),
            ]),
        },
        PlotGroup {
            id: "angles".into(),
            title: "Joint angles".into(),
            unit: "mrad".into(),
            scale: 1e3,
            shown: true,
            series: series(per_joint(&|i| (format!("theta{i}"), format!("θ{i}")))),
        },
        PlotGroup {
            id: "rates".into(),
            title: "Joint rates".into(),
            unit: "rad/s".into(),
            scale: 1.0,
            shown: false,
            series: series(per_joint(&|i| (format!("theta{i}_dot"), format!("θ̇{i}")))),
        },
    ];
    for j in 1..=n {
        groups.push(PlotGroup {
            id: format!("torques{j}"),
            title: format!("Torques at joint {j} by source"),
            unit: "N·m".into(),
            scale: 1.0,
            shown: j == 1,
            series: series(
                ["spring", "friction", "load", "base", "coriolis"]
                    .map(|s| (format!("tau_{s}{j}"), s.to_string()))
                    .to_vec(),
            ),
        });
    }
    groups.push(PlotGroup {
        id: "base".into(),
        title: "Base rotation θ₀".into(),
        unit: "mrad".into(),
        scale: 1e3,
        shown: false,
        series: series(vec![("base_angle".into(), "θ₀".into())]),
    });
    groups.push(PlotGroup {
        id: "energy".into(),
        title: "Energy".into(),
        unit: "J".into(),
        scale: 1.0,
        shown: false,
        series: series(vec![
            ("kinetic_energy".into(), "kinetic (relative)".into()),
            ("spring_energy".into(), "spring".into()),
        ]),
    });
    groups
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_at_most_the_maximum_evenly_strided_with_both_ends() {
        for n in (1..12_000).chain([80_001, 1_000_001]) {
            let f = frame_samples(n);
            let s = stride(n);
            assert!(f.len() <= MAX_FRAMES, "n = {n}: {} frames", f.len());
            assert_eq!(f[0], 0);
            assert_eq!(*f.last().unwrap(), n - 1);
            for w in f.windows(2) {
                assert!(w[1] > w[0] && w[1] - w[0] <= s, "n = {n}");
            }
            // every sample is a frame while they fit; then the stride is the smallest that fits
            if n <= MAX_FRAMES {
                assert_eq!(f.len(), n);
            } else {
                assert!((n - 1).div_ceil(s - 1) + 1 > MAX_FRAMES, "n = {n}, s = {s}");
            }
        }
        assert!(frame_samples(0).is_empty());
        // the paper's cases: 8001 samples, every 5th
        assert_eq!(stride(8001), 5);
        assert_eq!(frame_samples(8001).len(), 1601);
    }

    #[test]
    fn a_pulse_between_frames_shows_at_the_frame_before_it() {
        // samples 0..=10, frames 0, 5, 10; a load only at samples 2 and 3 (values 1 and 2)
        let frames = [0, 5, 10];
        let mut fy = vec![0.0; 11];
        fy[2] = 1.0;
        fy[3] = 2.0;
        let zero = vec![0.0; 11];
        let [fx_f, fy_f, mz_f] = load_at_frames(&frames, [&zero, &fy, &zero]);
        assert_eq!(fy_f, [1.0, 0.0, 0.0]);
        assert_eq!(fx_f, [0.0; 3]);
        assert_eq!(mz_f, [0.0; 3]);
        // a frame's own load wins over a later one
        fy[0] = 7.0;
        let [_, fy_f, _] = load_at_frames(&frames, [&zero, &fy, &zero]);
        assert_eq!(fy_f, [7.0, 0.0, 0.0]);
        // a pulse on samples 0..5 (its edges are frames) shows on frame 0 only
        let pulse: Vec<f64> = (0..11).map(|k| if k < 5 { 3.0 } else { 0.0 }).collect();
        let [_, fy_f, _] = load_at_frames(&frames, [&zero, &pulse, &zero]);
        assert_eq!(fy_f, [3.0, 0.0, 0.0]);
    }

    #[test]
    fn default_exaggeration_brings_the_deflection_to_a_tenth_of_the_reach() {
        // reach 0.3 m: a tenth is 30 mm
        assert_eq!(default_exaggeration(0.0, 0.3), 1.0);
        assert_eq!(default_exaggeration(0.05, 0.3), 1.0);
        assert_eq!(default_exaggeration(0.022, 0.3), 1.0);
        assert_eq!(default_exaggeration(0.012, 0.3), 2.0);
        assert_eq!(default_exaggeration(0.001, 0.3), 20.0);
        assert_eq!(default_exaggeration(1e-9, 0.3), MAX_EXAGGERATION);
        assert_eq!(exaggerations().count(), 13);
    }
}
