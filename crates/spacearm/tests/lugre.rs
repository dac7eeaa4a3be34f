//! LuGre friction (`model = "lugre"`): pre-sliding, breakaway, the hysteresis of its bristles
//! against an independent integration, the energy balance and its linear model.

use spacearm::Trajectory;

/// One link turning about a fixed joint (no spring) with LuGre friction, driven by the torque
/// table `torques` at `times`; the output at 1 kHz.
fn one_link(sigma0: f64, times: &[f64], torques: &[f64], duration: f64) -> String {
    one_link_at(sigma0, times, torques, duration, 1000.0)
}

/// [`one_link`] with the output at `rate` (Hz).
fn one_link_at(sigma0: f64, times: &[f64], torques: &[f64], duration: f64, rate: f64) -> String {
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        r#"
duration = {duration}
output_rate = {rate:?}
[solver]
method = "radau5"
rtol = 1e-8
atol = 1e-12
[[link]]
length = 0.5
com = 0.25
mass = 2.0
inertia = 0.01
[[joint]]
stiffness = 0.0
[joint.friction]
model = "lugre"
sigma0 = {sigma0:?}
sigma1 = {sigma1:?}
viscous = 0.05
coulomb = 1.0
static_friction = 1.5
stribeck_velocity = 0.01
[joint.drive]
model = "table"
times = [{}]
torques = [{}]
"#,
        list(times),
        list(torques),
        // about critical damping of the bristle spring with the link's inertia (0.135 kg·m²)
        sigma1 = 2.0 * (sigma0 * 0.135f64).sqrt(),
    )
}

fn run(text: &str) -> Trajectory {
    let model = spacearm::load_str(text, "lugre.toml").expect("valid scenario");
    spacearm::simulate(&model).expect("simulates").trajectory
}

fn col<'a>(t: &'a Trajectory, name: &str) -> &'a [f64] {
    t.column(name)
        .unwrap_or_else(|| panic!("no column {name}: {:?}", t.names))
}

#[test]
fn a_torque_below_static_friction_gives_a_bounded_pre_sliding_displacement() {
    // a slow ramp to 0.5 N·m (a third of F_s), then held: quasi-static, v ≪ v_s, so g = F_s and
    // dz/dθ = 1 − σ₀z/F_s, z = τ/σ₀ in equilibrium, θ = −(F_s/σ₀)·ln(1 − τ/F_s)
    let sigma0 = 1e4;
    let traj = run(&one_link(sigma0, &[0.0, 2.0, 3.0], &[0.0, 0.5, 0.5], 3.0));
    let (theta, rate, z) = (
        col(&traj, "theta1"),
        col(&traj, "theta1_dot"),
        col(&traj, "bristle1"),
    );
    let last = theta.len() - 1;
    let tau: f64 = 0.5;
    let expected = -(1.5 / sigma0) * (1.0 - tau / 1.5).ln();
    assert!(
        (theta[last] - expected).abs() < 1e-3 * expected,
        "θ = {} rad, quasi-static LuGre {expected}",
        theta[last]
    );
    assert!(
        (z[last] - tau / sigma0).abs() < 1e-4 * tau / sigma0,
        "z = {}",
        z[last]
    );
    // it stays stuck: it creeps at the rate of the loading (θ/2 s ≈ 3e-5 rad/s), far below
    // v_s = 0.01 rad/s, and its displacement stays of order τ/σ₀
    let max_rate = rate.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(max_rate < 0.01 * 0.01, "max |θ̇| = {max_rate}");
    assert!(theta.iter().all(|&x| x.abs() < 2.0 * tau / sigma0));
    // a tanh law with the same levels has no sticking: it creeps and keeps turning
    let tanh = one_link(sigma0, &[0.0, 2.0, 3.0], &[0.0, 0.5, 0.5], 3.0)
        .replace("model = \"lugre\"", "model = \"stribeck\"")
        .replace(&format!("sigma0 = {sigma0:?}\n"), "smoothing = 0.001\n")
        .replace(
            &format!("sigma1 = {:?}\n", 2.0 * (sigma0 * 0.135f64).sqrt()),
            "",
        );
    // (F_s tanh(v/v_ε) = τ at v = v_ε atanh(τ/F_s) ≈ 3.5e-4 rad/s), where LuGre has stopped
    let creep = run(&tanh);
    let creep_last = *col(&creep, "theta1").last().unwrap();
    let creep_rate = *col(&creep, "theta1_dot").last().unwrap();
    assert!(creep_last > 10.0 * expected, "tanh law: θ = {creep_last}");
    assert!(
        (creep_rate - 1e-3 * (tau / 1.5).atanh()).abs() < 1e-2 * creep_rate,
        "tanh law: θ̇ = {creep_rate}"
    );
    assert!(rate[last].abs() < 1e-6, "LuGre: θ̇ = {}", rate[last]);
}

#[test]
fn the_joint_breaks_away_when_the_torque_reaches_static_friction() {
    // a ramp of 0.5 N·m/s from 0 to 2 N·m: the joint sticks up to F_s = 1.5 N·m, then slides
    let sigma0 = 1e4;
    let traj = run(&one_link(sigma0, &[0.0, 4.0], &[0.0, 2.0], 4.0));
    let (t, rate) = (col(&traj, "t"), col(&traj, "theta1_dot"));
    // breakaway: the first sample where θ̇ exceeds the Stribeck velocity
    let k = rate.iter().position(|&v| v > 0.01).expect("it breaks away");
    let torque = 0.5 * t[k];
    assert!(
        (torque - 1.5).abs() < 0.05 * 1.5,
        "breakaway at τ = {torque} N·m (t = {} s)",
        t[k]
    );
    // and not before: at 90 % of F_s it is still stuck
    let k90 = t.iter().position(|&x| 0.5 * x >= 0.9 * 1.5).unwrap();
    assert!(rate[k90].abs() < 1e-3, "θ̇ = {} at 0.9 F_s", rate[k90]);
}

/// z(t) of ż = v − σ₀|v|z/g(v) for the rate samples `v` at `dt`, by classical RK4 with the rate
/// interpolated linearly between samples (`sub` steps per sample): an integration independent of
/// the engine's.
fn bristle_reference(v: &[f64], dt: f64, sigma0: f64, sub: usize) -> Vec<f64> {
    let g = |v: f64| 1.0 + 0.5 * (-(v / 0.01) * (v / 0.01)).exp();
    let f = |v: f64, z: f64| v - sigma0 * v.abs() * z / g(v);
    let h = dt / sub as f64;
    let mut z = 0.0;
    let mut out = vec![0.0];
    for k in 0..v.len() - 1 {
        for s in 0..sub {
            let at = |x: f64| v[k] + (v[k + 1] - v[k]) * x;
            let (x0, x1) = (s as f64 / sub as f64, (s + 1) as f64 / sub as f64);
            let xm = 0.5 * (x0 + x1);
            let k1 = f(at(x0), z);
            let k2 = f(at(xm), z + 0.5 * h * k1);
            let k3 = f(at(xm), z + 0.5 * h * k2);
            let k4 = f(at(x1), z + h * k3);
            z += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        out.push(z);
    }
    out
}

#[test]
fn the_bristles_follow_an_independent_integration_and_draw_a_hysteresis_loop() {
    // a sinusoidal torque of 3 N·m at 1 Hz: stick, slide, stick, slide back
    let sigma0 = 1e3;
    let n = 201;
    let times: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
    let torques: Vec<f64> = times
        .iter()
        .map(|&t| 3.0 * (2.0 * std::f64::consts::PI * t).sin())
        .collect();
    let text = one_link_at(sigma0, &times, &torques, 2.0, 20000.0);
    let traj = run(&text);
    let (rate, z) = (col(&traj, "theta1_dot"), col(&traj, "bristle1"));
    let reference = bristle_reference(rate, 1.0 / 20000.0, sigma0, 4);
    let amplitude = z.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = z
        .iter()
        .zip(&reference)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        worst < 2e-3 * amplitude,
        "|z − z_ref| ≤ {worst} for an amplitude of {amplitude}"
    );
    // it slides: the rate reaches well beyond v_s both ways
    let (lo, hi) = rate
        .iter()
        .fold((0.0f64, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    assert!(lo < -0.1 && hi > 0.1, "θ̇ in [{lo}, {hi}]");
    // hysteresis: in the second period, the friction at a given small rate differs on the way
    // up and on the way down (the loop has an area)
    let f: Vec<f64> = col(&traj, "tau_friction1").iter().map(|x| -x).collect();
    let second = rate.len() / 2;
    let loop_area: f64 = (second..rate.len() - 1)
        .map(|k| 0.5 * (f[k] + f[k + 1]) * (rate[k + 1] - rate[k]))
        .sum();
    assert!(loop_area.abs() > 1e-3, "∮ f dv = {loop_area}");
}

#[test]
fn the_energy_balance_holds_with_lugre_friction() {
    let times: Vec<f64> = (0..101).map(|k| k as f64 * 0.02).collect();
    let torques: Vec<f64> = times
        .iter()
        .map(|&t| 3.0 * (2.0 * std::f64::consts::PI * t).sin())
        .collect();
    let traj = run(&one_link(1e3, &times, &torques, 2.0));
    let residual = col(&traj, "energy_residual");
    let work = col(&traj, "work_drive");
    let scale = work.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = residual.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        worst < 1e-6 * scale,
        "residual {worst} J for works of {scale} J"
    );
    assert!(*col(&traj, "friction_dissipation").last().unwrap() > 0.0);
}

#[test]
fn the_tangent_linear_model_is_the_sticking_joint() {
    // at rest LuGre is a spring σ₀ and a damper σ₁ + σ₂: one mode at √(σ₀/I_O)/2π
    let sigma0 = 1e4;
    let model =
        spacearm::load_str(&one_link(sigma0, &[0.0, 1.0], &[0.0, 0.0], 1.0), "l.toml").unwrap();
    let lin = spacearm::linearize::linearize(
        &model,
        spacearm::linearize::Linearization::Tangent,
        spacearm::linearize::Attached::Bare,
    )
    .unwrap();
    let inertia = 0.01 + 2.0 * 0.25 * 0.25;
    assert!((lin.stiffness[(0, 0)] - sigma0).abs() < 1e-9);
    assert!((lin.damping[(0, 0)] - (2.0 * (sigma0 * 0.135f64).sqrt() + 0.05)).abs() < 1e-9);
    let modes = spacearm::modes::analyze(&lin).modes;
    let f = modes[0].frequency_hz;
    let expected = (sigma0 / inertia).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(
        (f - expected).abs() < 1e-9 * expected,
        "{f} Hz vs {expected}"
    );
    // the sliding rules have no bristle spring
    let viscous = spacearm::linearize::linearize(
        &model,
        spacearm::linearize::Linearization::Viscous,
        spacearm::linearize::Attached::Bare,
    )
    .unwrap();
    assert_eq!(viscous.stiffness[(0, 0)], 0.0);
    assert_eq!(viscous.damping[(0, 0)], 0.05);
}

#[test]
fn lugre_keys_are_checked_with_their_paths() {
    let good = one_link(1e4, &[0.0, 1.0], &[0.0, 0.0], 1.0);
    for (from, to, key) in [
        (
            "sigma0 = 10000.0",
            "sigma0 = 0.0",
            "joint[0].friction.sigma0",
        ),
        (
            "coulomb = 1.0",
            "coulomb = 0.0",
            "joint[0].friction.coulomb",
        ),
        (
            "static_friction = 1.5",
            "static_friction = 0.5",
            "joint[0].friction.static_friction",
        ),
        (
            "stribeck_velocity = 0.01",
            "stribeck_velocity = -1.0",
            "joint[0].friction.stribeck_velocity",
        ),
        (
            "coulomb = 1.0",
            "coulomb = 1.0\nsmoothing = 0.1",
            "joint[0].friction.smoothing",
        ),
    ] {
        let text = good.replace(from, to);
        assert_ne!(text, good, "{from}");
        let e = spacearm::load_str(&text, "l.toml").unwrap_err();
        assert!(e.to_string().contains(key), "{key}: {e}");
    }
    // sigma0 and the levels are required
    let e = spacearm::load_str(&good.replace("sigma0 = 10000.0\n", ""), "l.toml").unwrap_err();
    assert!(e.to_string().contains("joint[0].friction.sigma0"), "{e}");
}
