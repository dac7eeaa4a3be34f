//! The implicit method (`solver.method = "radau5"`): its order, its agreement with DOP853 where
//! both work, and the stiff joints where it takes far fewer steps.

use spacearm::{Method, Simulation, load_str, simulate};

fn run_with(text: &str, method: &str, rtol: f64) -> Simulation {
    let text = text.replace(
        "[solver]",
        &format!(
            "[solver]\nmethod = \"{method}\"\nrtol = {rtol:e}\natol = {:e}",
            rtol * 1e-3
        ),
    );
    simulate(&load_str(&text, "stiff.toml").unwrap()).unwrap()
}

#[test]
fn radau5_is_a_method() {
    assert_eq!(Method::from_name("radau5"), Some(Method::Radau5));
    assert!(Method::Radau5.is_adaptive());
}

fn scenario(folder: &str, case: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/../../scenarios/{folder}/{case}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn paper(case: &str) -> String {
    scenario("paper", case)
}

fn example(case: &str) -> String {
    scenario("examples", case)
}

fn ender_gap(a: &Simulation, b: &Simulation) -> f64 {
    ["ender_dx", "ender_dy"]
        .iter()
        .map(|c| {
            let (x, y) = (
                a.trajectory.column(c).unwrap(),
                b.trajectory.column(c).unwrap(),
            );
            x.iter()
                .zip(y)
                .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
        })
        .fold(0.0, f64::max)
}

/// `scenarios/examples/stiff-joints.toml`: the paper's arm with stiff, heavily damped joints
/// (k = 1e5 N·m/rad, c = 200 N·m·s/rad): the fast modes decay at ~1e3–1e4 s⁻¹ while the run
/// lasts seconds. Its `[solver]` table is replaced by each run's.
fn stiff() -> String {
    let text = example("stiff-joints");
    let start = text.find("[solver]").unwrap();
    let end = text[start..].find("\n\n").unwrap() + start;
    format!("{}[solver]{}", &text[..start], &text[end..])
}

#[test]
fn radau5_agrees_with_dop853_on_the_paper_cases() {
    // Measured gaps to DOP853 at rtol 1e-12: 5.6e-11 (E1-I1), 1.8e-10 (E2-I3, a capture),
    // 1.8e-10 (E3-I2, a rotating base), 4.6e-11 m (E5-I1, a random disturbance) at rtol 1e-10.
    for case in ["E1-I1", "E2-I3", "E3-I2", "E5-I1"] {
        let mut text = paper(case);
        if !text.contains("[solver]") {
            text.push_str("\n[solver]\n");
        }
        let reference = run_with(&text, "dop853", 1e-12);
        let r = run_with(&text, "radau5", 1e-10);
        let gap = ender_gap(&r, &reference);
        // the energy balance closes (measured: 3.4e-9 to 2.4e-8 J)
        let residual = r.trajectory.column("energy_residual").unwrap();
        assert!(residual.iter().all(|x| x.abs() < 1e-7), "{case}");
        assert!(gap < 1e-9, "{case}: {gap:e} m");
        let loose = ender_gap(&run_with(&text, "radau5", 1e-6), &reference);
        assert!(
            gap < loose && loose < 1e-6,
            "{case}: {gap:e} then {loose:e} m"
        );
    }
}

#[test]
fn radau5_takes_far_fewer_evaluations_on_stiff_joints() {
    // Measured at rtol 1e-6: RADAU5 332 steps, 4292 evaluations (Jacobians included); DOP853
    // 12 551 steps (its stability limit, whatever the tolerance), 153 834 evaluations.
    // the reference: RADAU5 at rtol 1e-12, checked against DOP853 at 1e-9 (DOP853 at 1e-10
    // stops with a step too small at the pulse's start, 0.5 s)
    let reference = run_with(&stiff(), "radau5", 1e-12);
    let explicit = run_with(&stiff(), "dop853", 1e-9);
    assert!(ender_gap(&explicit, &reference) < 1e-10);
    let r = run_with(&stiff(), "radau5", 1e-6);
    let d = run_with(&stiff(), "dop853", 1e-6);
    assert!(ender_gap(&r, &reference) < 1e-8 && ender_gap(&d, &reference) < 1e-8);
    assert!(
        10 * r.stats.function_evaluations < d.stats.function_evaluations,
        "{} vs {} evaluations",
        r.stats.function_evaluations,
        d.stats.function_evaluations
    );
    // The works are integrated alongside, not under error control: over a stiff transient
    // that RADAU5 steps over (the 2 rad/s start decays in ~1e-4 s) their quadrature is only as
    // good as the steps. Measured largest |energy_residual|: 8.3e-5 J at rtol 1e-6, 7.5e-10 J at
    // rtol 1e-12 (DOP853 at 1e-6, forced to resolve it: 3.6e-9 J).
    let worst = |s: &Simulation| {
        let residual = s.trajectory.column("energy_residual").unwrap();
        residual.iter().fold(0.0f64, |m, x| m.max(x.abs()))
    };
    assert!(worst(&reference) < 1e-8, "{:e}", worst(&reference));
    assert!(worst(&r) < 1e-3, "{:e}", worst(&r));
}

/// The case that exposed a stale LU factorization in differential-equations 0.7.0's RADAU5
/// (vendor/README.md): the LuGre example under a narrow-band base-rate disturbance, ender output
/// only (the state without the energy integrals). With the factors of the previous step size
/// after a rejection, the Newton iteration diverged at t = 0.2728 s and the step size underflowed.
#[test]
fn radau5_refactors_after_a_rejected_step() {
    let text = format!(
        "{}\n[[base.disturbance]]\nchannel = \"rotation_rate\"\nspectrum = \"peak\"\n\
         centre = 2.0\nbandwidth = 0.5\nrms = 0.05\nseed = 1641586476595962205\n",
        example("lugre-arm")
    );
    let model = load_str(&text, "lugre-disturbed.toml").unwrap();
    assert_eq!(model.solver.method, Method::Radau5);
    let options = spacearm::SimOptions {
        output: spacearm::Output::Ender,
    };
    let sim = spacearm::simulate_with(&model, &options, &mut |_| true).expect("RADAU5 runs");
    // and it is the same motion as DOP853's (the example's tolerance: rtol 1e-8)
    let mut explicit = model.clone();
    explicit.solver.method = Method::Dop853;
    let reference = spacearm::simulate_with(&explicit, &options, &mut |_| true).unwrap();
    let gap = ender_gap(&sim, &reference);
    assert!(gap < 1e-7, "RADAU5 and DOP853 differ by {gap:e} m");
}
