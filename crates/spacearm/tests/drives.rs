//! Joint drives and shaped loads: the torque laws as the simulator applies them, their place in
//! the energy balance, the equilibria they hold, and the scenario keys with their mistakes.

use spacearm::{Simulation, scenario::load_str, simulate};

/// The paper's arm (two links) with the given `[[joint]]` tables and extra text.
fn arm(joints: &str, extra: &str, duration: f64) -> String {
    let link = "[[link]]\nlength = 0.15\ncom = 0.075\nmass = 2.0\ninertia = 0.04\n";
    format!(
        "duration = {duration}\noutput_rate = 200.0\n[solver]\nrtol = 1e-11\natol = 1e-13\n{link}{link}{joints}{extra}"
    )
}

fn run(text: &str) -> Simulation {
    simulate(&load_str(text, "drives.toml").unwrap()).unwrap()
}

const SLEW_JOINTS: &str = r#"
[[joint]]
stiffness = 0.0
[joint.friction]
model = "viscous-coulomb"
viscous = 0.2
coulomb = 0.1
[joint.drive]
model = "pd"
kp = 400.0
kd = 20.0
max_torque = 4.0
[joint.drive.profile]
shape = "quintic"
from = 0.0
to = 1.5707963267948966
start = 0.25
duration = 0.75
[[joint]]
stiffness = 250.0
[joint.friction]
model = "viscous-coulomb"
viscous = 0.5
[joint.drive]
model = "table"
times = [0.5, 0.6, 0.9]
torques = [1.0, -2.0, 3.0]
"#;

#[test]
fn drives_do_external_work_in_the_energy_balance() {
    let sim = run(&arm(SLEW_JOINTS, "", 3.0));
    let tr = &sim.trajectory;
    let residual = tr.column("energy_residual").unwrap();
    let work = tr.column("work_drive").unwrap();
    let worst = residual.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let most = work.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    // the drives put in and take out joules; the balance holds to the integration error
    assert!(most > 0.5, "the slew does work: {most}");
    assert!(
        worst < 1e-9 * most.max(1.0),
        "energy residual {worst:e} J against {most} J of work"
    );
    // without the drives' work the balance would be off by all of it
    let last = work.len() - 1;
    assert!((residual[last] + work[last]).abs() > 1e-3);
}

#[test]
fn a_saturated_pd_drive_never_exceeds_its_limit_and_reaches_its_target() {
    let sim = run(&arm(SLEW_JOINTS, "", 3.0));
    let tr = &sim.trajectory;
    let tau = tr.column("tau_drive1").unwrap();
    let peak = tau.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(peak <= 4.0, "|τ| ≤ max_torque: {peak}");
    assert!(peak == 4.0, "the slew saturates: peak {peak}");
    let theta = tr.column("theta1").unwrap();
    let end = theta[theta.len() - 1];
    // PD with Coulomb friction stops within F_c/k_p of the target
    assert!(
        (end - std::f64::consts::FRAC_PI_2).abs() <= 0.1 / 400.0 + 1e-6,
        "{end}"
    );
}

#[test]
fn a_table_drive_is_linear_between_its_times_and_zero_outside() {
    let sim = run(&arm(SLEW_JOINTS, "", 1.2));
    let tr = &sim.trajectory;
    let (t, tau) = (tr.column("t").unwrap(), tr.column("tau_drive2").unwrap());
    for (&t, &tau) in t.iter().zip(tau) {
        let want = if (0.5..0.6).contains(&t) {
            1.0 - 30.0 * (t - 0.5)
        } else if (0.6..0.9).contains(&t) {
            -2.0 + 5.0 / 0.3 * (t - 0.6)
        } else {
            0.0
        };
        assert!((tau - want).abs() < 1e-12, "t = {t}: {tau} vs {want}");
    }
}

#[test]
fn profile_ends_and_table_times_are_events() {
    // profile 0.25 and 1.0, table 0.5, 0.6, 0.9: with 0 and T, 6 event-free pieces
    let sim = run(&arm(SLEW_JOINTS, "", 3.0));
    assert_eq!(sim.stats.segments, 6);
}

#[test]
fn a_pd_drive_on_a_spring_holds_the_weighted_equilibrium() {
    // k (0 − θ) + k_p (θ_ref − θ) = 0 → θ* = k_p θ_ref / (k + k_p)
    let joints = r#"
[[joint]]
stiffness = 250.0
[joint.friction]
model = "viscous-coulomb"
viscous = 2.0
[joint.drive]
model = "pd"
kp = 750.0
kd = 5.0
target = 0.4
[[joint]]
stiffness = 250.0
[joint.friction]
model = "viscous-coulomb"
viscous = 2.0
"#;
    let sim = run(&arm(joints, "", 8.0));
    let th = sim.trajectory.column("theta1").unwrap();
    assert!(
        (th[th.len() - 1] - 0.3).abs() < 1e-9,
        "{}",
        th[th.len() - 1]
    );
}

#[test]
fn a_half_sine_pulse_follows_its_sine_and_is_smooth_at_its_edges() {
    let joints = "[[joint]]\nstiffness = 250.0\n[[joint]]\nstiffness = 250.0\n";
    let load = "[[load]]\nstart = 0.1\nduration = 0.2\nforce = [30.0, -60.0]\nmoment = 2.0\nshape = \"half-sine\"\n";
    let sim = run(&arm(joints, load, 0.5));
    let tr = &sim.trajectory;
    let t = tr.column("t").unwrap();
    for (name, peak) in [("load_fx", 30.0), ("load_fy", -60.0), ("load_mz", 2.0)] {
        for (&t, &f) in t.iter().zip(tr.column(name).unwrap()) {
            let want = if (0.1..0.3).contains(&t) {
                peak * (std::f64::consts::PI * (t - 0.1) / 0.2).sin()
            } else {
                0.0
            };
            assert!(
                (f - want).abs() < 1e-12 * peak.abs(),
                "{name} at {t}: {f} vs {want}"
            );
        }
    }
}

#[test]
fn drive_mistakes_name_their_keys() {
    let pd = "[[joint]]\nstiffness = 0.0\n[joint.drive]\n";
    let rest = "[[joint]]\nstiffness = 250.0\n";
    let cases = [
        (
            "model = \"servo\"",
            "joint[0].drive.model",
            "unknown drive model \"servo\"; expected one of \"pd\", \"table\"",
        ),
        (
            "model = \"pd\"\ntarget = 1.0",
            "joint[0].drive.kp",
            "missing: drive model \"pd\" needs it",
        ),
        (
            "model = \"pd\"\nkp = 1.0",
            "joint[0].drive.target",
            "needs a reference",
        ),
        (
            "model = \"pd\"\nkp = 1.0\ntimes = [0.0, 1.0]\ntarget = 0.0",
            "joint[0].drive.times",
            "not a key of drive model \"pd\"",
        ),
        (
            "model = \"table\"\ntimes = [0.0, 1.0]\ntorques = [1.0, 2.0]\nkp = 1.0",
            "joint[0].drive.kp",
            "not a key of drive model \"table\"",
        ),
        (
            "model = \"table\"\ntimes = [0.0, 1.0]",
            "joint[0].drive.torques",
            "missing",
        ),
        (
            "model = \"pd\"\nkp = -1.0\ntarget = 0.0",
            "joint[0].drive.kp",
            "must not be negative",
        ),
        (
            "model = \"pd\"\nkp = 1.0\nmax_torque = 0.0\ntarget = 0.0",
            "joint[0].drive.max_torque",
            "must be positive",
        ),
        (
            "model = \"table\"\ntimes = [0.0, 1.0, 0.5]\ntorques = [1.0, 2.0, 3.0]",
            "joint[0].drive.times[2]",
            "increase strictly",
        ),
        (
            "model = \"table\"\ntimes = [0.0, 1.0]\ntorques = [1.0]",
            "joint[0].drive.torques",
            "1 torques for 2 times",
        ),
        (
            "model = \"pd\"\nkp = 1.0\ntarget = 0.0\n[joint.drive.profile]\nfrom = 0.0\nto = 1.0\nstart = 0.0\nduration = 1.0",
            "joint[0].drive.target",
            "exclusive",
        ),
        (
            "model = \"pd\"\nkp = 1.0\n[joint.drive.profile]\nshape = \"cubic\"\nfrom = 0.0\nto = 1.0\nstart = 0.0\nduration = 1.0",
            "joint[0].drive.profile.shape",
            "expected one of \"quintic\"",
        ),
        (
            "model = \"pd\"\nkp = 1.0\n[joint.drive.profile]\nfrom = 0.0\nto = 1.0\nstart = 0.0\nduration = 0.0",
            "joint[0].drive.profile.duration",
            "must be positive",
        ),
    ];
    for (drive, key, message) in cases {
        let text = arm(&format!("{pd}{drive}\n{rest}"), "", 1.0);
        let e = load_str(&text, "d.toml").unwrap_err();
        assert_eq!(e.key, key, "{drive}: {e}");
        assert!(e.message.contains(message), "{drive}: {e}");
        assert!(e.line > 0, "{drive}: located: {e}");
    }
}

#[test]
fn a_resolved_drive_reproduces_the_model() {
    let m = load_str(&arm(SLEW_JOINTS, "", 1.0), "d.toml").unwrap();
    let again = load_str(&m.to_toml(), "resolved.toml").unwrap();
    assert_eq!(again.joints, m.joints);
}

#[test]
fn event_times_that_differ_by_rounding_are_one_event() {
    // Regression: a telemetry time 0.1 + 0.05·2 = 0.20000000000000004 next to a load-table time
    // 0.2 made a piece of 4e-17 s, and DOP853 stopped with "step size too small". Times closer
    // than 1e-12·max(1 s, T) are now one event; a capture at the later one still happens.
    let joints = r#"
[[joint]]
stiffness = 250.0
[joint.drive]
model = "table"
times = [0.30000000000000004, 0.4]
torques = [1.0, 1.0]
[[joint]]
stiffness = 250.0
"#;
    let extra = "[[load]]\nstart = 0.3\nduration = 0.1\nforce = [0.0, 10.0]\n[[capture]]\ntime = 0.30000000000000004\nmass = 1.0\n";
    let model = load_str(&arm(joints, extra, 0.5), "d.toml").unwrap();
    assert_eq!(spacearm::event_times(&model), vec![0.0, 0.3, 0.4, 0.5]);
    let sim = simulate(&model).unwrap();
    assert_eq!(sim.captures.len(), 1);
    assert_eq!(sim.captures[0].time, 0.3);
}

#[test]
fn drives_on_a_free_base_are_internal_torques() {
    // On a free base without external loads the drives only move the arm against the base: the
    // system's momentum stays constant (the spacecraft turns back as the arm slews) and the
    // energy balance closes with W_drive.
    let base = "[base]\nfree = true\nmass = 12.0\ninertia = 0.3\nmount = [0.15, 0.04]\n";
    let sim = run(&arm(SLEW_JOINTS, base, 2.0));
    let tr = &sim.trajectory;
    let spread = |name: &str| {
        let c = tr.column(name).unwrap();
        let (lo, hi) = c
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        hi - lo
    };
    for name in ["momentum_x", "momentum_y", "angular_momentum"] {
        assert!(spread(name) < 1e-9, "{name} changes by {}", spread(name));
    }
    let angle = tr.column("base_angle").unwrap();
    assert!(
        angle.iter().any(|a| a.abs() > 0.05),
        "the base turns as the arm slews"
    );
    let residual = tr.column("energy_residual").unwrap();
    let worst = residual.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let most = spread("work_drive");
    assert!(
        most > 0.1 && worst < 1e-8 * most.max(1.0),
        "{worst:e} vs {most}"
    );
}
