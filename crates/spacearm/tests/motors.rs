//! Two-mass flexible joints (`[joint.motor]`, Spong's model): the exact solution of a linear
//! one-link case, the drive on the motor, the initial motor states, the energy balance and the
//! linear model's modes.

use nalgebra::{DMatrix, DVector};
use spacearm::Trajectory;

const LINK: &str = r#"
[[link]]
length = 0.5
com = 0.25
mass = 2.0
inertia = 0.01
"#;

/// The link's inertia about its joint (kg·m²).
const I_O: f64 = 0.01 + 2.0 * 0.25 * 0.25;

fn run(text: &str) -> Trajectory {
    let model = spacearm::load_str(text, "motor.toml").expect("valid scenario");
    spacearm::simulate(&model).expect("simulates").trajectory
}

fn col<'a>(t: &'a Trajectory, name: &str) -> &'a [f64] {
    t.column(name)
        .unwrap_or_else(|| panic!("no column {name}: {:?}", t.names))
}

/// A one-link arm on a fixed base with a motor: linear (one link has no Coriolis terms), with
/// viscous friction on both sides.
fn linear_case(extra: &str) -> String {
    format!(
        r#"
duration = 2.0
output_rate = 200.0
[solver]
rtol = 1e-12
atol = 1e-14
[initial]
angles = [0.1]
rates = [0.0]
motor_angles = [-0.05]
motor_rates = [0.3]
{LINK}
[[joint]]
stiffness = 40.0
[joint.friction]
model = "viscous-coulomb"
viscous = 0.02
coulomb = 0.0
[joint.motor]
inertia = 0.05
[joint.motor.friction]
model = "viscous-coulomb"
viscous = 0.1
coulomb = 0.0
{extra}
"#
    )
}

#[test]
fn a_linear_two_mass_joint_follows_its_exact_solution() {
    let traj = run(&linear_case(""));
    // x = (θ, θ_m, θ̇, θ̇_m), ẋ = A x
    let (k, jm, b, bm) = (40.0, 0.05, 0.02, 0.1);
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(4, 4, &[
        0.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
        -k / I_O, k / I_O, -b / I_O, 0.0,
        k / jm, -k / jm, 0.0, -bm / jm,
    ]);
    let x0 = DVector::from_vec(vec![0.1, -0.05, 0.0, 0.3]);
    let t = col(&traj, "t");
    let names = ["theta1", "theta_m1", "theta1_dot", "theta_m1_dot"];
    let mut worst = [0.0f64; 4];
    for (s, &tk) in t.iter().enumerate().step_by(20) {
        let x = (&a * tk).exp() * &x0;
        for (w, (name, exact)) in worst.iter_mut().zip(names.iter().zip(x.iter())) {
            *w = w.max((col(&traj, name)[s] - exact).abs());
        }
    }
    assert!(
        worst.iter().all(|&w| w < 1e-9),
        "largest errors (θ, θ_m, θ̇, θ̇_m): {worst:?}"
    );
    // the spring acts between motor and link: τ_spring = k(θ_m − θ)
    let (th, thm, spring) = (
        col(&traj, "theta1"),
        col(&traj, "theta_m1"),
        col(&traj, "tau_spring1"),
    );
    for s in 0..t.len() {
        assert!((spring[s] - k * (thm[s] - th[s])).abs() < 1e-12);
    }
}

#[test]
fn the_drive_turns_the_motor_and_the_link_follows_through_the_spring() {
    let text = linear_case("[joint.drive]\nmodel = \"pd\"\nkp = 20.0\nkd = 2.0\ntarget = 0.5\n")
        .replace("duration = 2.0", "duration = 20.0");
    let traj = run(&text);
    let last = col(&traj, "t").len() - 1;
    let (th, thm) = (col(&traj, "theta1")[last], col(&traj, "theta_m1")[last]);
    assert!(
        (thm - 0.5).abs() < 1e-6 && (th - 0.5).abs() < 1e-6,
        "θ = {th}, θ_m = {thm}"
    );
    // the drive's torque is kp(θ* − θ_m) + kd(0 − θ̇_m), on the motor: the column shows it
    let (tau, rate_m) = (col(&traj, "tau_drive1"), col(&traj, "theta_m1_dot"));
    let thm_all = col(&traj, "theta_m1");
    for s in (0..=last).step_by(97) {
        let expected = 20.0 * (0.5 - thm_all[s]) - 2.0 * rate_m[s];
        assert!((tau[s] - expected).abs() < 1e-12, "sample {s}");
    }
    // and the energy balance holds with the drive's work on the motor
    let residual = col(&traj, "energy_residual");
    let work = col(&traj, "work_drive");
    let scale = work.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(scale > 0.1);
    let worst = residual.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(worst < 1e-8 * scale, "residual {worst} J, works {scale} J");
}

#[test]
fn motor_states_start_at_the_links_values_unless_given() {
    // no drive, no spring load: the motor starts where the link is and nothing moves
    let text = linear_case("")
        .replace("motor_angles = [-0.05]\n", "")
        .replace("motor_rates = [0.3]\n", "");
    let traj = run(&text);
    for name in ["theta1", "theta_m1"] {
        assert!(col(&traj, name).iter().all(|&x| x == 0.1), "{name}");
    }
    let model = spacearm::load_str(&text, "m.toml").unwrap();
    assert_eq!(model.initial_motor_angles, None);
    // the resolved scenario keeps "the links' values", so changing initial.angles moves both
    let resolved = model.to_toml();
    assert!(!resolved.contains("motor_angles"), "{resolved}");
    let again = spacearm::load_str(&resolved, "r.toml").unwrap();
    assert_eq!(again, model);
}

#[test]
fn a_joint_without_a_motor_has_no_motor_columns_and_its_old_equations() {
    let paper = spacearm::Model::paper_arm(0.5);
    let sim = spacearm::simulate(&paper).unwrap();
    assert!(sim.trajectory.column("theta_m1").is_none());
    assert!(sim.trajectory.column("bristle1").is_none());
    // asked for, the motor columns show the locked end of the spring
    let lean = spacearm::load_str(
        "duration = 0.1\noutput_rate = 100.0\n[output]\ncolumns = [\"motors\"]\n",
        "p.toml",
    )
    .unwrap();
    let t = spacearm::simulate(&lean).unwrap().trajectory;
    assert_eq!(
        t.names,
        [
            "t",
            "theta_m1",
            "theta_m2",
            "theta_m1_dot",
            "theta_m2_dot",
            "tau_motor_friction1",
            "tau_motor_friction2"
        ]
    );
    assert!(col(&t, "theta_m2").iter().all(|&x| x == 0.0));
}

#[test]
fn the_linear_model_has_the_two_mass_modes() {
    let model = spacearm::load_str(&linear_case(""), "m.toml").unwrap();
    let lin = spacearm::linearize::linearize(
        &model,
        spacearm::linearize::Linearization::Tangent,
        spacearm::linearize::Attached::Bare,
    )
    .unwrap();
    assert_eq!(
        lin.state,
        ["theta1", "theta_m1", "theta1_dot", "theta_m1_dot"]
    );
    let modes = spacearm::modes::analyze(&lin).modes;
    // a free rotation of link and motor together (0 Hz) and the two masses against each other
    let k = 40.0;
    let expected = (k * (1.0 / I_O + 1.0 / 0.05)).sqrt() / (2.0 * std::f64::consts::PI);
    assert_eq!(modes.len(), 2);
    assert!(
        modes[0].frequency_hz.abs() < 1e-6,
        "{}",
        modes[0].frequency_hz
    );
    assert!(
        (modes[1].frequency_hz - expected).abs() < 1e-9 * expected,
        "{} Hz vs {expected}",
        modes[1].frequency_hz
    );
    // the A matrix agrees with finite differences of the simulated right-hand side: its
    // eigenvalues are those of the exact case's A (which the simulation follows to 1e-9)
    let poles = spacearm::modes::analyze(&lin).poles;
    let a_exact = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0,
            0.0,
            1.0,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            -k / I_O,
            k / I_O,
            -0.02 / I_O,
            0.0,
            k / 0.05,
            -k / 0.05,
            0.0,
            -0.1 / 0.05,
        ],
    );
    assert!((&lin.a - &a_exact).abs().max() < 1e-9, "{}", lin.a);
    assert_eq!(poles.len(), 4);
}

#[test]
fn motor_keys_are_checked_with_their_paths() {
    let good = linear_case("");
    for (from, to, key) in [
        ("inertia = 0.05", "inertia = 0.0", "joint[0].motor.inertia"),
        (
            "viscous = 0.1",
            "viscous = -0.1",
            "joint[0].motor.friction.viscous",
        ),
        (
            "motor_angles = [-0.05]",
            "motor_angles = [-0.05, 0.0]",
            "initial.motor_angles",
        ),
        ("inertia = 0.05", "inertia = 0.05\nmass = 1.0", "mass"),
    ] {
        let text = good.replace(from, to);
        assert_ne!(text, good, "{from}");
        let e = spacearm::load_str(&text, "m.toml").unwrap_err();
        assert!(e.to_string().contains(key), "{key}: {e}");
    }
}
