//! The linear model of a free base (`crates/spacearm/src/linearize/free.rs`): its matrices against finite
//! differences of the nonlinear free-base dynamics, the flexible modes above the prescribed
//! base's and converging to them for a heavy base, the rigid-body modes, and the frequency
//! response inputs.

mod common;

use common::arms::{self, LAWS, LinkSpec, Rng};
use spacearm::free_base::{self, BASE_DOF};
use spacearm::linearize::{Attached, Input, Linearization, linearize};
use spacearm::modes::modal_analysis;
use spacearm::{Data, Model};

/// A random arm on a free base of `mass` (kg) and `inertia` (kg·m²), with `extra` text.
fn free_arm(seed: u64, n: usize, law: &str, base: &str) -> Model {
    let mut rng = Rng(seed);
    let links: Vec<LinkSpec> = (0..n).map(|_| arms::random_link(&mut rng, law)).collect();
    arms::model(&links, &format!("[base]\nfree = true\n{base}"))
}

/// The generalized accelerations q̈ (D) of the free base at joint angles `q`, rates `v`, base
/// angle `angle` and base rate `rate` (O at rest at the origin), with a base load `base` (F_x,
/// F_y, M_z at the base's centre) and an ender load `load` (F_x, F_y, M_z).
fn accel(
    model: &Model,
    q: &[f64],
    v: &[f64],
    angle_rate: [f64; 2],
    base: [f64; 3],
    load: [f64; 3],
) -> Vec<f64> {
    let mut d = Data::new(model);
    d.base.velocity_w = [0.0; 2];
    d.base.angle = angle_rate[0];
    d.base.rate = angle_rate[1];
    d.q.copy_from_slice(q);
    d.v.copy_from_slice(v);
    d.base_force_w = [base[0], base[1]];
    d.base_moment = base[2];
    d.force_w = [load[0], load[1]];
    d.moment = load[2];
    free_base::forward_with_loads(model, &mut d).unwrap();
    d.free.a.clone()
}

#[test]
fn free_base_state_and_input_matrices_match_finite_differences_of_the_dynamics() {
    for (seed, law) in LAWS.iter().enumerate() {
        for (n, base) in [
            (2, "mass = 8.0\ninertia = 0.4\nmount = [0.2, 0.05]\n"),
            (
                3,
                "mass = 15.0\ninertia = 1.1\nmount = [0.3, -0.1]\n[base.attitude]\nkp = 30.0\nkd = 4.0\ntarget = 0.3\n",
            ),
        ] {
            let model = free_arm(5 + seed as u64 * 7 + n as u64, n, law, base);
            let lin = linearize(&model, Linearization::Tangent, Attached::Bare).unwrap();
            let attitude = model.free_base.as_ref().unwrap().attitude;
            let target = attitude.map_or(0.0, |a| a.target);
            let ne = lin.mass.nrows();
            assert_eq!(ne, n + usize::from(attitude.is_some()), "{law}");
            assert_eq!(lin.state.len(), 2 * ne);
            let rest: Vec<f64> = model.joints.iter().map(|j| j.rest_angle).collect();
            // the elastic coordinates: (θ₀,) θ; their indices among q = (x, y, θ₀, θ)
            let first = BASE_DOF + n - ne;
            let h = 1e-7;
            // A: central differences in e and ė (the rigid coordinates' velocities are zero; the
            // damping acts on e only, so ṙ would not enter to first order)
            for j in 0..2 * ne {
                let run = |s: f64| {
                    let (mut q, mut v) = (rest.clone(), vec![0.0; n]);
                    let mut ar = [target, 0.0];
                    let (k, is_rate) = (j % ne, j >= ne);
                    let coord = first + k;
                    match (coord, is_rate) {
                        (2, false) => ar[0] += s,
                        (2, true) => ar[1] += s,
                        (c, false) => q[c - BASE_DOF] += s,
                        (c, true) => v[c - BASE_DOF] += s,
                    }
                    accel(&model, &q, &v, ar, [0.0; 3], [0.0; 3])
                };
                let (ap, am) = (run(h), run(-h));
                for i in 0..ne {
                    let fd = (ap[first + i] - am[first + i]) / (2.0 * h);
                    let exact = lin.a[(ne + i, j)];
                    // truncation ~h²·f''' and rounding ~ε/h of accelerations ~1e3: 1e-6 relative
                    assert!(
                        (fd - exact).abs() < 1e-6 * (1.0 + exact.abs()),
                        "{law}, N = {n}: A[{}, {j}] = {exact}, fd {fd}",
                        ne + i
                    );
                }
            }
            // B: the inputs enter linearly
            for (col, input) in lin.inputs.iter().enumerate() {
                let unit = |s: f64| match input {
                    Input::BaseForceX => ([s, 0.0, 0.0], [0.0; 3]),
                    Input::BaseForceY => ([0.0, s, 0.0], [0.0; 3]),
                    Input::BaseTorque => ([0.0, 0.0, s], [0.0; 3]),
                    Input::LoadForceX => ([0.0; 3], [s, 0.0, 0.0]),
                    Input::LoadForceY => ([0.0; 3], [0.0, s, 0.0]),
                    Input::LoadMoment => ([0.0; 3], [0.0, 0.0, s]),
                    other => panic!("{} is not a free-base input", other.name()),
                };
                let ((b1, l1), (b2, l2)) = (unit(1.0), unit(-1.0));
                let zero = vec![0.0; n];
                let ap = accel(&model, &rest, &zero, [target, 0.0], b1, l1);
                let am = accel(&model, &rest, &zero, [target, 0.0], b2, l2);
                for i in 0..ne {
                    let fd = (ap[first + i] - am[first + i]) / 2.0;
                    let exact = lin.b[(ne + i, col)];
                    assert!(
                        (fd - exact).abs() < 1e-10 * (1.0 + exact.abs()),
                        "{law}, N = {n}, {}: B = {exact}, fd {fd}",
                        input.name()
                    );
                }
            }
            assert_eq!(lin.inputs, Input::FREE.to_vec());
        }
    }
}

#[test]
fn flexible_modes_lie_above_the_prescribed_bases_and_converge_to_them() {
    let mut rng = Rng(99);
    for trial in 0..12 {
        let n = 2 + trial % 3;
        let links: Vec<LinkSpec> = (0..n)
            .map(|_| arms::random_link(&mut rng, LAWS[1]))
            .collect();
        let fixed = arms::model(&links, "");
        let f_fixed = spacearm::modes::modes(&fixed).unwrap();
        let mut last_gap = f64::INFINITY;
        for mass in [5.0, 50.0, 5e3, 1e9] {
            let base = format!(
                "[base]\nfree = true\nmass = {mass:e}\ninertia = {:e}\nmount = [{:e}, {:e}]\n",
                0.1 * mass,
                rng.range(-0.3, 0.3),
                rng.range(-0.3, 0.3)
            );
            let free = arms::model(&links, &base);
            let a = modal_analysis(&free, Linearization::Tangent, Attached::Bare).unwrap();
            assert_eq!(
                a.rigid_modes.len(),
                3,
                "no attitude control: x, y and rotation"
            );
            assert_eq!(a.modes.len(), n);
            // M_red ⪯ M: every flexible frequency at or above the prescribed base's
            let mut gap = 0.0f64;
            for (fr, fx) in a.modes.iter().zip(&f_fixed) {
                assert!(
                    fr.frequency_hz >= fx.frequency_hz * (1.0 - 1e-12),
                    "m_B = {mass}: {} Hz below the fixed base's {} Hz",
                    fr.frequency_hz,
                    fx.frequency_hz
                );
                gap = gap.max(fr.frequency_hz / fx.frequency_hz - 1.0);
            }
            assert!(
                gap <= last_gap * (1.0 + 1e-9),
                "the gap shrinks with the base's mass"
            );
            last_gap = gap;
            if mass == 1e9 {
                // m_arm/m_B ~ 1e-9: the frequencies agree to that order
                assert!(gap < 1e-7, "1e9 kg: relative gap {gap:e}");
            }
        }
    }
}

#[test]
fn rigid_body_modes_move_the_whole_system_without_moving_its_centre_of_mass() {
    let model = free_arm(
        3,
        3,
        LAWS[0],
        "mass = 6.0\ninertia = 0.2\nmount = [0.25, 0.1]\n",
    );
    let lin = linearize(&model, Linearization::Tangent, Attached::Bare).unwrap();
    let names: Vec<&str> = lin.rigid_modes.iter().map(|r| r.name).collect();
    assert_eq!(names, ["translation_x", "translation_y", "rotation"]);
    // the rotation as a velocity: zero linear momentum (the centre of mass stays), angular
    // momentum I_sys·ω about the centre of mass; unit length
    let rot = &lin.rigid_modes[2].shape;
    let mut d = Data::new(&model);
    d.q = model.joints.iter().map(|j| j.rest_angle).collect();
    d.base.velocity_w = [rot[0], rot[1]];
    d.base.rate = rot[2];
    d.v = rot[BASE_DOF..].to_vec();
    spacearm::dynamics::kinematics(&model, &mut d);
    let p = spacearm::momentum::momentum(&model, &d);
    assert!(
        p.linear[0].abs() < 1e-14 && p.linear[1].abs() < 1e-14,
        "{p:?}"
    );
    assert!((rot.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-14);
    // with attitude control the rotation is no longer rigid, and θ₀ is an output
    let held = free_arm(
        3,
        3,
        LAWS[0],
        "mass = 6.0\ninertia = 0.2\nmount = [0.25, 0.1]\n[base.attitude]\nkp = 5.0\nkd = 1.0\n",
    );
    let lin = linearize(&held, Linearization::Tangent, Attached::Bare).unwrap();
    assert_eq!(lin.rigid_modes.len(), 2);
    assert_eq!(lin.state[0], "base_angle");
    assert_eq!(lin.outputs[0], "base_angle");
}

#[test]
fn frequency_response_inputs_follow_the_kind_of_base() {
    let free = free_arm(4, 2, LAWS[1], "mass = 10.0\ninertia = 0.5\n");
    let lin = linearize(&free, Linearization::Tangent, Attached::Bare).unwrap();
    let names: Vec<&str> = lin.frf_inputs().iter().map(|i| i.name()).collect();
    assert_eq!(
        names,
        [
            "base.force_x",
            "base.force_y",
            "base.torque",
            "load.force_x",
            "load.force_y",
            "load.moment"
        ]
    );
    assert!(lin.frf_input("base.rotation_rate").is_none());
    assert!(lin.frf_input("base.acceleration_x").is_none());
    let mut rng = Rng(4);
    let links: Vec<LinkSpec> = (0..2)
        .map(|_| arms::random_link(&mut rng, LAWS[1]))
        .collect();
    let fixed = linearize(
        &arms::model(&links, ""),
        Linearization::Tangent,
        Attached::Bare,
    )
    .unwrap();
    assert!(fixed.frf_input("base.torque").is_none());
    assert_eq!(fixed.frf_inputs().len(), 7);
    // the response of ender_dy to a base torque peaks at the first flexible mode
    let f1 = modal_analysis(&free, Linearization::Tangent, Attached::Bare)
        .unwrap()
        .modes[0]
        .frequency_hz;
    let input = lin.frf_input("base.torque").unwrap();
    let row = lin.output_index("ender_dy").unwrap();
    let freqs: Vec<f64> = (0..2000).map(|k| 0.2 * f1 + k as f64 * 1e-3 * f1).collect();
    let h = lin.frequency_response(input, row, &freqs);
    let k = (0..h.len())
        .max_by(|&a, &b| h[a].norm().total_cmp(&h[b].norm()))
        .unwrap();
    assert!(
        (freqs[k] / f1 - 1.0).abs() < 0.05,
        "peak at {} Hz, mode at {f1} Hz",
        freqs[k]
    );
}

/// [`free_arm`] with a motor (`J_m`, viscous friction and a PD drive holding it at rest) on each
/// joint in `motors` (0-based).
fn free_arm_with_motors(seed: u64, n: usize, base: &str, motors: &[usize]) -> Model {
    let mut rng = Rng(seed);
    let links: Vec<LinkSpec> = (0..n)
        .map(|_| arms::random_link(&mut rng, LAWS[1]))
        .collect();
    let mut text = arms::scenario_text(&links, &format!("[base]\nfree = true\n{base}"));
    // each joint's table ends with its `friction = ...` line: the motor goes after it
    let mut at = 0;
    for (i, l) in links.iter().enumerate() {
        let line = format!("friction = {}\n", l.friction);
        at = text[at..].find(&line).unwrap() + at + line.len();
        if motors.contains(&i) {
            let jm = rng.range(0.01, 0.1);
            let motor = format!(
                "motor = {{ inertia = {jm:e}, friction = {{ model = \"viscous-coulomb\", viscous = {:e}, coulomb = 0.0 }} }}\n\
                 drive = {{ model = \"pd\", kp = {:e}, kd = {:e}, target = {:e} }}\n",
                rng.range(0.05, 0.5),
                rng.range(10.0, 80.0),
                rng.range(0.5, 3.0),
                l.rest_angle
            );
            text.insert_str(at, &motor);
            at += motor.len();
        }
    }
    spacearm::scenario::load_str(&text, "arm.toml").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

#[test]
fn free_base_with_motors_matches_finite_differences_of_the_dynamics() {
    for (seed, n, base, motors) in [
        (
            11,
            2,
            "mass = 8.0\ninertia = 0.4\nmount = [0.2, 0.05]\n",
            vec![1],
        ),
        (
            12,
            3,
            "mass = 15.0\ninertia = 1.1\nmount = [0.3, -0.1]\n[base.attitude]\nkp = 30.0\nkd = 4.0\ntarget = 0.3\n",
            vec![0, 2],
        ),
    ] {
        let model = free_arm_with_motors(seed, n, base, &motors);
        let lin = linearize(&model, Linearization::Tangent, Attached::Bare).unwrap();
        let attitude = model.free_base.as_ref().unwrap().attitude;
        let target = attitude.map_or(0.0, |a| a.target);
        let held = usize::from(attitude.is_some());
        let ne = lin.mass.nrows();
        assert_eq!(ne, held + n + motors.len());
        let motor_names: Vec<String> = motors.iter().map(|i| format!("theta_m{}", i + 1)).collect();
        assert_eq!(lin.state[held + n..ne], motor_names[..]);
        assert_eq!(lin.state[ne + held + n], format!("{}_dot", motor_names[0]));
        // motor angles are not outputs
        assert_eq!(lin.outputs.len(), held + n + 2);
        let rest: Vec<f64> = model.joints.iter().map(|j| j.rest_angle).collect();
        // the accelerations of the elastic coordinates ((θ₀,) θ, θ_m) at a perturbed state
        let accel = |coord: usize, is_rate: bool, s: f64| {
            // Data::new starts the motors at the scenario's initial state: put them at rest
            let mut d = Data::new(&model);
            d.q.copy_from_slice(&rest);
            d.motor_q.copy_from_slice(&rest);
            d.base.angle = target;
            let k = coord;
            match (k < held, k < held + n) {
                (true, _) if is_rate => d.base.rate += s,
                (true, _) => d.base.angle += s,
                (false, true) if is_rate => d.v[k - held] += s,
                (false, true) => d.q[k - held] += s,
                (false, false) if is_rate => d.motor_v[motors[k - held - n]] += s,
                (false, false) => d.motor_q[motors[k - held - n]] += s,
            }
            free_base::forward_with_loads(&model, &mut d).unwrap();
            let base = (held == 1).then_some(d.free.a[2]);
            base.into_iter()
                .chain(d.free.a[BASE_DOF..].iter().copied())
                .chain(motors.iter().map(|&i| d.motor_a[i]))
                .collect::<Vec<f64>>()
        };
        let h = 1e-7;
        for j in 0..2 * ne {
            let (ap, am) = (accel(j % ne, j >= ne, h), accel(j % ne, j >= ne, -h));
            for i in 0..ne {
                let fd = (ap[i] - am[i]) / (2.0 * h);
                let exact = lin.a[(ne + i, j)];
                assert!(
                    (fd - exact).abs() < 1e-6 * (1.0 + exact.abs()),
                    "N = {n}, motors {motors:?}: A[{}, {j}] = {exact}, fd {fd}",
                    ne + i
                );
            }
        }
        // the motor rows of B are zero: no input reaches a motor but through the spring
        for m in held + n..ne {
            assert!(lin.b.row(ne + m).iter().all(|&x| x == 0.0));
        }
    }
}

#[test]
fn motor_modes_of_a_free_base_lie_above_the_prescribed_bases_and_converge_to_them() {
    let motors = [0, 1];
    for seed in [21, 22, 23] {
        let fixed = {
            // the same arm on a prescribed base: the free model's text without its [base]
            let m = free_arm_with_motors(seed, 2, "mass = 1.0\ninertia = 1.0\n", &motors);
            let mut fixed = m.clone();
            fixed.free_base = None;
            fixed
        };
        let f_fixed = spacearm::modes::modes(&fixed).unwrap();
        assert_eq!(f_fixed.len(), 4, "two links, two motors");
        let mut last_gap = f64::INFINITY;
        for mass in [5.0, 500.0, 1e9] {
            let base = format!(
                "mass = {mass:e}\ninertia = {:e}\nmount = [0.1, 0.2]\n",
                0.1 * mass
            );
            let free = free_arm_with_motors(seed, 2, &base, &motors);
            let a = modal_analysis(&free, Linearization::Tangent, Attached::Bare).unwrap();
            assert_eq!(a.rigid_modes.len(), 3);
            assert!(
                a.rigid_modes
                    .iter()
                    .all(|r| r.shape.len() == BASE_DOF + 4 && r.shape[5..] == [0.0, 0.0])
            );
            assert_eq!(a.coordinates, ["theta1", "theta2", "theta_m1", "theta_m2"]);
            let mut gap = 0.0f64;
            for (fr, fx) in a.modes.iter().zip(&f_fixed) {
                assert!(
                    fr.frequency_hz >= fx.frequency_hz * (1.0 - 1e-12),
                    "m_B = {mass}: {} Hz below {} Hz",
                    fr.frequency_hz,
                    fx.frequency_hz
                );
                gap = gap.max(fr.frequency_hz / fx.frequency_hz - 1.0);
            }
            assert!(gap <= last_gap * (1.0 + 1e-9));
            last_gap = gap;
            if mass == 1e9 {
                assert!(gap < 1e-7, "1e9 kg: relative gap {gap:e}");
            }
        }
    }
}
