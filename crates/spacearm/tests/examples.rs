//! The scenarios of `scenarios/examples/` (docs/examples.md) load from their files (table files
//! beside them) and do what their comments and the docs say.

use spacearm::{Simulation, Trajectory, load, simulate};

fn run(name: &str) -> Simulation {
    let path = format!(
        "{}/../../scenarios/examples/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    simulate(&load(&path).unwrap_or_else(|e| panic!("{e}"))).unwrap()
}

fn col<'a>(tr: &'a Trajectory, name: &str) -> &'a [f64] {
    tr.column(name).unwrap()
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

#[test]
fn the_slew_saturates_its_drive_and_settles_at_90_degrees() {
    let sim = run("slew");
    let tr = &sim.trajectory;
    let (theta1, tau) = (col(tr, "theta1"), col(tr, "tau_drive1"));
    assert!((theta1[theta1.len() - 1] - std::f64::consts::FRAC_PI_2).abs() < 1e-4);
    // at the limit for a while, never past it
    assert!(max_abs(tau) <= 2.5);
    assert!(tau.iter().filter(|x| x.abs() == 2.5).count() > 100);
    // it overshoots (1.65° measured) and comes back
    let peak = theta1.iter().fold(f64::MIN, |m, &x| m.max(x));
    assert!(
        peak.to_degrees() > 91.0 && peak.to_degrees() < 92.5,
        "{}",
        peak.to_degrees()
    );
}

#[test]
fn the_free_floating_slew_turns_the_base_back_and_keeps_the_momentum() {
    let sim = run("slew-free-floating");
    let tr = &sim.trajectory;
    let base = col(tr, "base_angle");
    // measured: −23.2° at most, −23.04° at the end, the arm at +90°
    assert!((base[base.len() - 1].to_degrees() + 23.04).abs() < 0.05);
    assert!(max_abs(col(tr, "angular_momentum")) < 1e-12);
}

#[test]
fn the_saturated_pd_stops_the_captured_target() {
    let sim = run("capture-stabilization");
    let tr = &sim.trajectory;
    assert!(max_abs(col(tr, "tau_drive1")) <= 3.0);
    let dy = col(tr, "ender_dy");
    // 3.0 mm at the peak, back within 2 % of it over the last second
    assert!((max_abs(dy) - 3.03e-3).abs() < 0.05e-3, "{}", max_abs(dy));
    let last_second = &dy[dy.len() - 1000..];
    assert!(max_abs(last_second) < 0.02 * max_abs(dy));
}

#[test]
fn the_telemetry_replay_follows_the_table() {
    let sim = run("telemetry-replay");
    let tr = &sim.trajectory;
    // the base angle at the table's times is the table's (the spline interpolates)
    let (t, angle) = (col(tr, "t"), col(tr, "base_angle"));
    let k = t.iter().position(|&x| (x - 2.5).abs() < 1e-12).unwrap();
    let expect = 0.02 * (2.0 * std::f64::consts::PI * 1.5 * 2.5f64).sin() * (-0.25f64).exp();
    assert!(
        (angle[k] - (expect * 1e5).round() / 1e5).abs() < 1e-12,
        "{}",
        angle[k]
    );
    // the push (40 N over 1.2–1.8 s) is the load
    let fy = col(tr, "load_fy");
    let k = t.iter().position(|&x| (x - 1.5).abs() < 1e-12).unwrap();
    assert_eq!(fy[k], 40.0);
}

#[test]
fn the_stiff_joints_run_with_the_implicit_method() {
    let sim = run("stiff-joints");
    assert!(
        sim.stats.accepted_steps < 1000,
        "{}",
        sim.stats.accepted_steps
    );
    // the push holds the ender 0.112 mm off its rest
    let tr = &sim.trajectory;
    let (t, dy) = (col(tr, "t"), col(tr, "ender_dy"));
    let k = t.iter().position(|&x| (x - 1.0).abs() < 1e-12).unwrap();
    assert!((dy[k] - 0.1125e-3).abs() < 0.001e-3, "{}", dy[k]);
}

#[test]
fn the_lugre_arm_sticks_off_its_rest_position() {
    let sim = run("lugre-arm");
    let tr = &sim.trajectory;
    let t = col(tr, "t");
    for j in ["1", "2"] {
        let (theta, rate) = (
            col(tr, &format!("theta{j}")),
            col(tr, &format!("theta{j}_dot")),
        );
        // measured: stopped (|θ̇| ≤ 1e-4 rad/s for good) from 0.41 s, 0.44 and 0.57 mrad off rest
        let moving = rate.iter().rposition(|v| v.abs() > 1e-4).unwrap();
        assert!(t[moving] < 0.5, "joint {j} moves until {} s", t[moving]);
        let last = *theta.last().unwrap();
        assert!(last.abs() > 1e-4, "joint {j}: θ = {last}");
        // held by the bristles: the spring's torque is below the static friction
        assert!(250.0 * last.abs() < 0.6);
        assert!(theta[moving..].iter().all(|&x| (x - last).abs() < 1e-6));
    }
    // the same answer from the explicit method
    let path = format!(
        "{}/../../scenarios/examples/lugre-arm.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut implicit = load(&path).unwrap();
    implicit.solver.rtol = 1e-10;
    let mut explicit = implicit.clone();
    explicit.solver.method = spacearm::Method::Dop853;
    let (a, b) = (simulate(&implicit).unwrap(), simulate(&explicit).unwrap());
    for c in ["ender_dx", "ender_dy"] {
        let worst = col(&a.trajectory, c)
            .iter()
            .zip(col(&b.trajectory, c))
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(worst < 1e-8, "{c}: RADAU5 and DOP853 differ by {worst} m");
    }
}

#[test]
fn the_two_mass_slew_reaches_90_degrees_through_the_springs() {
    let sim = run("two-mass-slew");
    let tr = &sim.trajectory;
    let (theta1, motor1) = (col(tr, "theta1"), col(tr, "theta_m1"));
    let ninety = std::f64::consts::FRAC_PI_2;
    assert!((theta1[theta1.len() - 1] - ninety).abs() < 1e-6);
    assert!((motor1[motor1.len() - 1] - ninety).abs() < 1e-6);
    // the link overshoots more than its motor (measured 92.27° against 91.71°)
    let peak = |x: &[f64]| x.iter().fold(f64::MIN, |m, &v| m.max(v)).to_degrees();
    assert!((peak(theta1) - 92.27).abs() < 0.05, "{}", peak(theta1));
    assert!((peak(motor1) - 91.71).abs() < 0.05, "{}", peak(motor1));
    assert!(max_abs(col(tr, "tau_drive1")) <= 2.5);
    assert!(max_abs(col(tr, "energy_residual")) < 1e-9);
}

#[test]
fn the_two_mass_slews_modes_on_a_prescribed_and_a_free_base() {
    use spacearm::linearize::{Attached, Linearization};
    let path = format!(
        "{}/../../scenarios/examples/two-mass-slew.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let fixed = load(&path).unwrap();
    let freqs = |m: &spacearm::Model| -> Vec<f64> {
        spacearm::modes::modal_analysis(m, Linearization::Tangent, Attached::Bare)
            .unwrap()
            .modes
            .iter()
            .map(|m| m.frequency_hz)
            .collect()
    };
    // docs/examples.md: 4.14, 12.89, 28.88 and 31.27 Hz over (θ₁, θ₂, θ_m1, θ_m2)
    let f = freqs(&fixed);
    for (got, want) in f.iter().zip([4.14, 12.89, 28.88, 31.27]) {
        assert!((got - want).abs() < 0.005, "{f:?}");
    }
    // docs/model.md §9: damping on the motors alone moves mode 1's poles above its f_n
    let first = &spacearm::modes::modal_analysis(&fixed, Linearization::Tangent, Attached::Bare)
        .unwrap()
        .modes[0];
    assert!(
        (first.damped_frequency_hz - 4.92).abs() < 0.005,
        "{first:?}"
    );
    let pole = first.poles[0].norm() / (2.0 * std::f64::consts::PI);
    assert!((pole - 5.12).abs() < 0.005, "{pole}");
    // near the arm's with its springs anchored at rest (no motors, no drives)
    let mut anchored = fixed.clone();
    for j in &mut anchored.joints {
        (j.motor, j.drive) = (None, None);
    }
    assert!(
        (freqs(&anchored)[0] - 5.32).abs() < 0.005,
        "{:?}",
        freqs(&anchored)
    );
    // on the 180 kg spacecraft of scenarios/free-floating/ (I_B = 21.56 kg·m², mount 0.4826 m)
    // the base recoils: every mode a little higher (4.26, 12.94, 28.90, 31.30 Hz)
    let text = std::fs::read_to_string(&path).unwrap();
    let free = spacearm::load_str(
        &format!(
            "{text}\n[base]\nfree = true\nmass = 180.0\ninertia = 21.56\nmount = [0.4826, 0.0]\n"
        ),
        "free-two-mass.toml",
    )
    .unwrap();
    let g = freqs(&free);
    for ((got, want), low) in g.iter().zip([4.26, 12.94, 28.90, 31.30]).zip(&f) {
        assert!((got - want).abs() < 0.005 && got > low, "{g:?}");
    }
}
