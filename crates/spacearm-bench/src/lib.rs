//! # spacearm-bench
//!
//! The problems, states and error measures shared by the criterion benchmarks (`benches/`) and
//! the work-precision program (`src/bin/work_precision.rs`) that `benches/peers/run.sh` compares
//! with SciPy and MuJoCo. Everything here goes through the public API of `spacearm` only; the
//! results and how they were measured are in `docs/performance.md`.
//!
//! ## Error measure
//! The error of a run is the largest distance, over the output samples with t ≤ `until`,
//! between its ender displacement (`ender_dx`, `ender_dy`: base frame, m) and that of a
//! reference run on the same output grid:
//!
//! ```text
//! e = max_{t_k ≤ until} ‖p_E(t_k) − p_E,ref(t_k)‖₂      (m)
//! ```
//!
//! The reference is the same model integrated by DOP853 at rtol = [`REFERENCE_RTOL`],
//! atol = rtol·[`ATOL_PER_RTOL`].
//!
//! ## Tolerances
//! Every adaptive run here sets atol = rtol·[`ATOL_PER_RTOL`] (the scenario default is
//! rtol 1e-9, atol 1e-12, the same ratio), and SciPy's runs in `benches/peers/peers.py` do too.
//!
//! ## Timing
//! [`time_repeats`] times a closure `repeats` times with `std::time::Instant` on the calling
//! thread (spacearm's simulation is single-threaded) and returns every repeat, so callers can
//! report the median and the spread.

use std::time::Instant;

use spacearm::{Method, Model, Simulation};

/// rtol of the reference runs.
pub const REFERENCE_RTOL: f64 = 1e-13;

/// atol / rtol of every adaptive run (rad and rad/s per unit of rtol).
pub const ATOL_PER_RTOL: f64 = 1e-3;

/// Largest step of the reference runs (s); see "Why the reference's step is capped".
pub const REFERENCE_MAX_STEP: f64 = 1e-4;

/// Simulated time of every timed run (s).
pub const DURATION: f64 = 6.0;

/// The peer problem of `benches/peers/`: the paper's arm (2 links: l = 0.15 m, c = 0.075 m,
/// m = 2 kg, I = 0.04 kg·m²; k = 250 N·m/rad) in free vibration from θ = 0, θ̇ = (2, 2) rad/s,
/// with the friction replaced by viscous 1.9 N·m·s/rad per joint so that MuJoCo's joint stiffness
/// and damping express the model exactly; no base motion, no loads, 6 s at 1 kHz output.
///
/// 1.9 N·m·s/rad is the slope at rest of the paper's friction (1.5 + 0.2·1 + 0.2·1), so the
/// linearized damping is the paper's.
pub const PEER_SCENARIO: &str = r#"
name = "peer-2r-viscous"
duration = 6.0
output_rate = 1000.0

[[link]]
length = 0.15
com = 0.075
mass = 2.0
inertia = 0.04

[[link]]
length = 0.15
com = 0.075
mass = 2.0
inertia = 0.04

[[joint]]
stiffness = 250.0
[joint.friction]
model = "viscous-coulomb"
viscous = 1.9
coulomb = 0.0

[[joint]]
stiffness = 250.0
[joint.friction]
model = "viscous-coulomb"
viscous = 1.9
coulomb = 0.0

[initial]
angles = [0.0, 0.0]
rates = [2.0, 2.0]
"#;

/// The peer problem as a validated model (DOP853 at the default tolerances).
pub fn peer_model() -> Model {
    spacearm::scenario::load_str(PEER_SCENARIO, "peer-2r-viscous.toml")
        .expect("the peer scenario is valid")
}

/// Folder of the paper's scenario files (`scenarios/paper/` at the repository root).
pub fn paper_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper")
}

/// Case E1-I1 of the paper (`scenarios/paper/E1-I1.toml`) with `duration` seconds simulated, at
/// the file's (default) solver settings.
pub fn e1_i1(duration: f64) -> Model {
    let path = paper_dir().join("E1-I1.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let mut model = spacearm::scenario::load_str(&text, &path.to_string_lossy())
        .unwrap_or_else(|e| panic!("{e}"));
    model.duration = duration;
    model
}

/// Every `scenarios/paper/*.toml`, sorted by name: the models that load, and the files that do
/// not with their error (a case still being written should not stop the benchmark; the caller
/// reports what it skipped).
pub fn paper_models() -> (Vec<Model>, Vec<String>) {
    let mut paths: Vec<_> = std::fs::read_dir(paper_dir())
        .expect("scenarios/paper exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    let mut models = Vec::new();
    let mut skipped = Vec::new();
    for p in paths {
        let text = std::fs::read_to_string(&p).expect("readable scenario");
        match spacearm::scenario::load_str(&text, &p.to_string_lossy()) {
            Ok(m) => models.push(m),
            Err(e) => skipped.push(e.to_string()),
        }
    }
    (models, skipped)
}

/// `model` with the adaptive `method` at `rtol` (atol = rtol·[`ATOL_PER_RTOL`]) and no step limit.
pub fn with_tolerance(model: &Model, method: Method, rtol: f64) -> Model {
    let mut m = model.clone();
    m.solver.method = method;
    m.solver.rtol = rtol;
    m.solver.atol = rtol * ATOL_PER_RTOL;
    m.solver.step = m.duration;
    m
}

/// `model` with fixed-step RK4 at `step` (s).
pub fn with_rk4_step(model: &Model, step: f64) -> Model {
    let mut m = model.clone();
    m.solver.method = Method::Rk4;
    m.solver.step = step;
    m.solver.max_steps = m
        .solver
        .max_steps
        .max((m.duration / step).ceil() as usize + 1);
    m
}

/// The reference run of `model`: DOP853 at rtol = [`REFERENCE_RTOL`], steps of at most
/// [`REFERENCE_MAX_STEP`].
pub fn reference(model: &Model) -> Simulation {
    let mut m = with_tolerance(model, Method::Dop853, REFERENCE_RTOL);
    m.solver.step = REFERENCE_MAX_STEP;
    spacearm::simulate(&m).expect("the reference run succeeds")
}

/// Ender displacement samples (t, dx, dy) of a simulation (s, m, m).
pub fn ender_track(sim: &Simulation) -> (&[f64], &[f64], &[f64]) {
    let tr = &sim.trajectory;
    let col = |name| tr.column(name).expect("output column");
    (col("t"), col("ender_dx"), col("ender_dy"))
}

/// The error of `sim` against `reference` over the samples with t ≤ `until` (module docs).
/// Both runs must share the output grid.
pub fn ender_error(sim: &Simulation, reference: &Simulation, until: f64) -> f64 {
    let (t, dx, dy) = ender_track(sim);
    let (tr, rx, ry) = ender_track(reference);
    assert_eq!(t.len(), tr.len(), "runs on different output grids");
    (0..t.len())
        .take_while(|&k| t[k] <= until)
        .map(|k| (dx[k] - rx[k]).hypot(dy[k] - ry[k]))
        .fold(0.0, f64::max)
}

/// One point of a tolerance sweep: DOP853 at `rtol` (atol = rtol·[`ATOL_PER_RTOL`]), its step
/// capped at `max_step` if given, and the error of the run there (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    pub rtol: f64,
    pub max_step: Option<f64>,
    pub error: f64,
}

impl SweepPoint {
    /// `model` at this point's settings.
    pub fn apply(&self, model: &Model) -> Model {
        let mut m = with_tolerance(model, Method::Dop853, self.rtol);
        if let Some(h) = self.max_step {
            m.solver.step = h;
        }
        m
    }

    /// "DOP853 rtol 1e-9" or "DOP853 rtol 1e-9, step ≤ 1e-3 s".
    pub fn label(&self) -> String {
        match self.max_step {
            None => format!("DOP853 rtol {:.1e}", self.rtol),
            Some(h) => format!("DOP853 rtol {:.1e}, step ≤ {h:.1e} s", self.rtol),
        }
    }
}

/// Steps caps of [`dop853_sweep`] at rtol 1e-9 (s).
pub const SWEEP_MAX_STEPS: [f64; 4] = [4e-3, 2e-3, 1e-3, 5e-4];

/// Errors of DOP853 runs of `model` against `reference` over t ≤ `until`: at rtol = 10^(−k/2),
/// k = 6..=24 (1e-3 … 1e-12) with no step cap, then at rtol 1e-9 with the steps capped at each
/// of [`SWEEP_MAX_STEPS`] (the way to small errors at the output samples while the dense output
/// limits them; module docs).
pub fn dop853_sweep(model: &Model, reference: &Simulation, until: f64) -> Vec<SweepPoint> {
    let uncapped = (6..=24).map(|k| (10f64.powf(-(k as f64) / 2.0), None));
    let capped = SWEEP_MAX_STEPS.iter().map(|&h| (1e-9, Some(h)));
    uncapped
        .chain(capped)
        .map(|(rtol, max_step)| {
            let mut p = SweepPoint {
                rtol,
                max_step,
                error: 0.0,
            };
            let sim = spacearm::simulate(&p.apply(model)).expect("sweep run succeeds");
            p.error = ender_error(&sim, reference, until);
            p
        })
        .collect()
}

/// The cheapest point of `sweep` for an error ≤ `target` (m): the loosest uncapped rtol whose
/// error, and every tighter one's, is within it (so an error that dips at one loose tolerance is
/// not picked); failing that, the largest step cap whose error, and every smaller cap's, is
/// within it; `None` if no point reaches it.
pub fn cheapest_for(sweep: &[SweepPoint], target: f64) -> Option<SweepPoint> {
    // sorted from cheapest to dearest: uncapped by falling rtol, then capped by falling cap
    let pick = |mut pts: Vec<SweepPoint>, key: fn(&SweepPoint) -> f64| {
        pts.sort_by(|a, b| key(b).total_cmp(&key(a)));
        (0..pts.len())
            .find(|&i| pts[i..].iter().all(|p| p.error <= target))
            .map(|i| pts[i])
    };
    let uncapped: Vec<_> = sweep
        .iter()
        .filter(|p| p.max_step.is_none())
        .copied()
        .collect();
    let capped: Vec<_> = sweep
        .iter()
        .filter(|p| p.max_step.is_some())
        .copied()
        .collect();
    pick(uncapped, |p| p.rtol).or_else(|| pick(capped, |p| p.max_step.unwrap_or(0.0)))
}

/// Wall times (s) of `repeats` calls of `f`, in call order.
pub fn time_repeats<T>(repeats: usize, mut f: impl FnMut() -> T) -> Vec<f64> {
    (0..repeats)
        .map(|_| {
            let t0 = Instant::now();
            std::hint::black_box(f());
            t0.elapsed().as_secs_f64()
        })
        .collect()
}

/// Order statistics of repeated timings (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub median: f64,
    pub min: f64,
    pub max: f64,
    /// First and third quartiles (linear interpolation between order statistics).
    pub p25: f64,
    pub p75: f64,
}

/// The [`Summary`] of `xs` (non-empty).
pub fn summarize(xs: &[f64]) -> Summary {
    let mut s = xs.to_vec();
    s.sort_by(f64::total_cmp);
    // q-quantile at position q·(n − 1), interpolated
    let q = |q: f64| {
        let x = q * (s.len() - 1) as f64;
        let (i, f) = (x.floor() as usize, x - x.floor());
        if i + 1 < s.len() {
            s[i] + f * (s[i + 1] - s[i])
        } else {
            s[i]
        }
    };
    Summary {
        median: q(0.5),
        min: s[0],
        max: s[s.len() - 1],
        p25: q(0.25),
        p75: q(0.75),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peer_scenario_is_the_papers_arm_with_viscous_joints() {
        let m = peer_model();
        assert_eq!(m.n(), 2);
        assert_eq!(m.links, vec![spacearm::Link::PAPER; 2]);
        for j in &m.joints {
            assert_eq!(j.stiffness, 250.0);
            assert_eq!(j.friction.slope_at_rest(), 1.9);
            // viscous only: f(v) = 1.9 v exactly
            assert_eq!(j.friction.torque(2.0), 3.8);
        }
        assert!(m.base.is_inertial());
        assert_eq!(m.initial_rates, vec![2.0, 2.0]);
        assert_eq!(m.duration, DURATION);
    }

    #[test]
    fn error_measure_is_zero_against_itself_and_shrinks_with_the_tolerance() {
        // 1 s of the peer problem keeps the reference (10 000 capped steps) quick in a test build
        let mut m = peer_model();
        m.duration = 1.0;
        let r = reference(&m);
        assert_eq!(ender_error(&r, &r, 1.0), 0.0);
        let loose = spacearm::simulate(&with_tolerance(&m, Method::Dop853, 1e-5)).unwrap();
        let tight = spacearm::simulate(&with_tolerance(&m, Method::Dop853, 1e-9)).unwrap();
        let (e_loose, e_tight) = (ender_error(&loose, &r, 1.0), ender_error(&tight, &r, 1.0));
        // the ender moves by about 1 cm; any DOP853 run at rtol ≤ 1e-5 is within 0.1 mm of it
        assert!(
            e_loose < 1e-4 && e_tight < e_loose && e_tight > 0.0,
            "{e_loose} {e_tight}"
        );
    }

    #[test]
    fn cheapest_point_skips_a_lucky_dip_and_falls_back_to_a_step_cap() {
        let p = |rtol, max_step, error| SweepPoint {
            rtol,
            max_step,
            error,
        };
        let sweep = [
            p(1e-3, None, 1e-2),
            p(1e-4, None, 1e-7), // a dip
            p(1e-5, None, 1e-5),
            p(1e-6, None, 1e-8),
            p(1e-9, Some(4e-3), 1e-9),
            p(1e-9, Some(2e-3), 1e-11),
            p(1e-9, Some(1e-3), 1e-14),
        ];
        assert_eq!(cheapest_for(&sweep, 1e-6).unwrap().rtol, 1e-6);
        assert_eq!(cheapest_for(&sweep, 1e-1).unwrap().rtol, 1e-3);
        assert_eq!(cheapest_for(&sweep, 1e-9).unwrap().max_step, Some(4e-3));
        assert_eq!(cheapest_for(&sweep, 1e-12).unwrap().max_step, Some(1e-3));
        assert!(cheapest_for(&sweep, 1e-15).is_none());
    }

    #[test]
    fn summary_of_even_and_odd_counts() {
        let s = summarize(&[3.0, 1.0, 2.0]);
        assert_eq!(
            (s.median, s.min, s.max, s.p25, s.p75),
            (2.0, 1.0, 3.0, 1.5, 2.5)
        );
        let s = summarize(&[4.0, 1.0, 2.0, 3.0, 5.0]);
        assert_eq!((s.median, s.p25, s.p75), (3.0, 2.0, 4.0));
        assert_eq!(summarize(&[4.0, 1.0, 2.0, 3.0]).median, 2.5);
    }
}
