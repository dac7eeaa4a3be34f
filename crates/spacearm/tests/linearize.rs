//! The linear model about rest: its matrices against finite differences of the nonlinear
//! dynamics, the friction describing functions against quadrature and closed forms, and its
//! frequency response against simulated steady sines.

mod common;

use common::arms::{self, LAWS, LinkSpec, Rng};
use nalgebra::{Complex, DMatrix};
use spacearm::linearize::{Attached, FrfInput, Input, Linearization, linearize};
use spacearm::{Data, Friction, Model, dynamics};

/// θ̈ of the nonlinear model at (q, v) with the base state (α, a_W) and ender load (F, M_z),
/// base at rest otherwise.
fn accel(
    model: &Model,
    q: &[f64],
    v: &[f64],
    alpha: f64,
    a_w: [f64; 2],
    load: [f64; 3],
) -> Vec<f64> {
    let mut d = Data::new(model);
    d.base.alpha = alpha;
    d.base.accel_w = a_w;
    d.force_w = [load[0], load[1]];
    d.moment = load[2];
    d.q.copy_from_slice(q);
    d.v.copy_from_slice(v);
    dynamics::forward_with_base(model, &mut d).unwrap();
    d.a.clone()
}

fn random_arm(seed: u64, n: usize, law: &str) -> Model {
    let mut rng = Rng(seed);
    let links: Vec<LinkSpec> = (0..n).map(|_| arms::random_link(&mut rng, law)).collect();
    arms::model(&links, "")
}

#[test]
fn state_and_input_matrices_match_finite_differences_of_the_dynamics() {
    for (seed, law) in LAWS.iter().enumerate() {
        for n in 2..=5 {
            let model = random_arm(17 + seed as u64 * 11 + n as u64, n, law);
            let lin = linearize(&model, Linearization::Tangent, Attached::Bare).unwrap();
            let rest: Vec<f64> = model.joints.iter().map(|j| j.rest_angle).collect();
            let zero = vec![0.0; n];
            // A: central differences in θ and θ̇; h well below the smallest friction scale
            // (1e-3 rad/s), so the tanh is resolved; truncation error ~h²·f''' ≈ 1e-9 relative
            let h = 1e-7;
            for j in 0..2 * n {
                let (mut qp, mut vp) = (rest.clone(), zero.clone());
                let (mut qm, mut vm) = (rest.clone(), zero.clone());
                if j < n {
                    qp[j] += h;
                    qm[j] -= h;
                } else {
                    vp[j - n] += h;
                    vm[j - n] -= h;
                }
                let ap = accel(&model, &qp, &vp, 0.0, [0.0; 2], [0.0; 3]);
                let am = accel(&model, &qm, &vm, 0.0, [0.0; 2], [0.0; 3]);
                for i in 0..n {
                    let fd = (ap[i] - am[i]) / (2.0 * h);
                    let exact = lin.a[(n + i, j)];
                    let scale = lin.a.view((n, 0), (n, 2 * n)).amax();
                    assert!(
                        (fd - exact).abs() < 1e-6 * scale,
                        "{law}, N = {n}: A[{}, {j}] = {exact}, fd {fd}",
                        n + i
                    );
                }
            }
            // B: the inputs enter linearly, so a difference of ±1 is exact to rounding
            for (col, input) in Input::ALL.iter().enumerate() {
                let unit = |s: f64| match input {
                    Input::BaseAngularAcceleration => (s, [0.0, 0.0], [0.0; 3]),
                    Input::BaseAccelerationX => (0.0, [s, 0.0], [0.0; 3]),
                    Input::BaseAccelerationY => (0.0, [0.0, s], [0.0; 3]),
                    Input::LoadForceX => (0.0, [0.0; 2], [s, 0.0, 0.0]),
                    Input::LoadForceY => (0.0, [0.0; 2], [0.0, s, 0.0]),
                    Input::LoadMoment => (0.0, [0.0; 2], [0.0, 0.0, s]),
                    // a free base's inputs (tests/free_base_linear.rs), not in Input::ALL
                    Input::BaseForceX | Input::BaseForceY | Input::BaseTorque => {
                        (0.0, [0.0; 2], [0.0; 3])
                    }
                };
                let ((a1, w1, l1), (a2, w2, l2)) = (unit(1.0), unit(-1.0));
                let ap = accel(&model, &rest, &zero, a1, w1, l1);
                let am = accel(&model, &rest, &zero, a2, w2, l2);
                for i in 0..n {
                    let fd = (ap[i] - am[i]) / 2.0;
                    let exact = lin.b[(n + i, col)];
                    assert!(
                        (fd - exact).abs() < 1e-10 * (1.0 + exact.abs()),
                        "{law}, N = {n}, {}: B[{}] = {exact}, fd {fd}",
                        input.name(),
                        n + i
                    );
                    assert_eq!(lin.b[(i, col)], 0.0);
                }
            }
        }
    }
}

#[test]
fn angular_acceleration_column_is_minus_the_first_column_of_the_mass_matrix() {
    // τ_base = −M[:, 1]·α: joint 1 turns about O, as the base does, so the base rotation moves
    // every point as joint 1 does
    let model = random_arm(5, 4, LAWS[1]);
    let lin = linearize(&model, Linearization::Tangent, Attached::Bare).unwrap();
    for i in 0..4 {
        let m_i1 = lin.mass[(i, 0)];
        assert!((lin.input_forces[(i, 0)] + m_i1).abs() < 1e-12 * m_i1.abs());
    }
}

#[test]
fn output_matrix_is_the_ender_displacement_from_the_rest_pose() {
    let model = random_arm(9, 3, LAWS[0]);
    let lin = linearize(&model, Linearization::Tangent, Attached::Bare).unwrap();
    let rest: Vec<f64> = model.joints.iter().map(|j| j.rest_angle).collect();
    // p_E(θ) in the base frame at θ₀ = 0
    let ender = |q: &[f64]| {
        let mut d = Data::new(&model);
        d.q.copy_from_slice(q);
        d.v.fill(0.0);
        dynamics::forward_with_base(&model, &mut d).unwrap();
        d.ender_b
    };
    let h = 1e-6;
    for j in 0..3 {
        let (mut qp, mut qm) = (rest.clone(), rest.clone());
        qp[j] += h;
        qm[j] -= h;
        let (ep, em) = (ender(&qp), ender(&qm));
        for (row, k) in [(3, 0), (4, 1)] {
            let fd = (ep[k] - em[k]) / (2.0 * h);
            assert!((fd - lin.c[(row, j)]).abs() < 1e-9, "C[{row}, {j}]");
        }
        assert_eq!(lin.c[(j, j)], 1.0);
    }
    assert_eq!(
        lin.outputs,
        ["theta1", "theta2", "theta3", "ender_dx", "ender_dy"]
    );
    assert_eq!(
        lin.state,
        [
            "theta1",
            "theta2",
            "theta3",
            "theta1_dot",
            "theta2_dot",
            "theta3_dot"
        ]
    );
    assert!(lin.d.iter().all(|x| *x == 0.0));
}

/// N(a) by the trapezoidal rule over a full period of φ, K points: for a periodic analytic
/// integrand the error falls like e^{−K·d}, d the distance of its nearest singularity from the
/// real axis (for tanh(b sin φ), d ≈ π/(2b)); K = 2¹⁷ makes that e^{−200} for b ≤ 1000.
fn trapezoid(law: &Friction, a: f64) -> f64 {
    let k = 1 << 17;
    let h = 2.0 * std::f64::consts::PI / k as f64;
    let sum: f64 = (0..k)
        .map(|i| {
            let phi = i as f64 * h;
            law.torque(a * phi.sin()) * phi.sin()
        })
        .sum();
    sum * h / (std::f64::consts::PI * a)
}

fn laws() -> Vec<Friction> {
    vec![
        Friction::PAPER,
        Friction::StribeckTanh {
            viscous: 0.1,
            coulomb: 0.4,
            stribeck: 0.3,
            coulomb_sharpness: 50.0,
            stribeck_sharpness: 2.0,
        },
        Friction::ViscousCoulomb {
            viscous: 0.3,
            coulomb: 0.5,
            smoothing: 1e-3,
        },
        Friction::Stribeck {
            viscous: 0.3,
            coulomb: 0.5,
            static_friction: 0.8,
            stribeck_velocity: 0.1,
            smoothing: 0.01,
        },
    ]
}

#[test]
fn describing_functions_match_a_periodic_trapezoid_over_a_cycle() {
    for law in laws() {
        for a in [1e-4, 1e-3, 3e-3, 0.02, 0.1, 0.5, 1.0, 3.0, 20.0] {
            let (df, trap) = (law.describing_function(a), trapezoid(&law, a));
            assert!(
                (df - trap).abs() < 1e-11 * trap.abs(),
                "{law:?} at a = {a}: {df} vs trapezoid {trap}"
            );
        }
    }
}

#[test]
fn describing_functions_reach_their_limits() {
    for law in laws() {
        // a → 0: the tangent slope (f(v) = f'(0) v + O(v³), so N − f'(0) ∝ a²)
        let small = law.describing_function(1e-7);
        assert!(
            (small - law.slope_at_rest()).abs() < 1e-6 * law.slope_at_rest(),
            "{law:?}: N(1e-7) = {small}, slope {}",
            law.slope_at_rest()
        );
        // a → ∞: the viscous part
        let big = law.describing_function(1e6);
        assert!(
            (big - law.viscous_coefficient()).abs() < 1e-5,
            "{law:?}: {big}"
        );
    }
    // Coulomb with a sharp sign: 4F/(πa), corrected by −(4F/(πa))·π²/(24 b²), b = a/v_ε
    let vc = Friction::ViscousCoulomb {
        viscous: 0.3,
        coulomb: 0.5,
        smoothing: 1e-3,
    };
    for a in [0.1, 1.0, 10.0] {
        let b = a / 1e-3;
        let sharp = 0.3 + 4.0 * 0.5 / (std::f64::consts::PI * a);
        let corrected = 0.3
            + 4.0 * 0.5 / (std::f64::consts::PI * a)
                * (1.0 - std::f64::consts::PI.powi(2) / (24.0 * b * b));
        let n = vc.describing_function(a);
        // the next term of the expansion is O(b⁻⁴)
        let next = 4.0 * 0.5 / (std::f64::consts::PI * a) * 2.0 / b.powi(4);
        assert!(
            (n - corrected).abs() < next + 1e-13 * n,
            "a = {a}: {n} vs {corrected}"
        );
        assert!(n < sharp);
    }
    // Stribeck with a sharp sign: B_v + (4/(πa))·(F_c + (F_s − F_c)·D(r)/r), r = a/v_s, with
    // Dawson's integral D(r) = e^{−r²} ∫₀^r e^{t²} dt (Simpson, 2·10⁵ intervals)
    let st = Friction::Stribeck {
        viscous: 0.3,
        coulomb: 0.5,
        static_friction: 0.8,
        stribeck_velocity: 0.1,
        smoothing: 1e-7,
    };
    let dawson = |r: f64| {
        let m = 200_000;
        let h = r / m as f64;
        let f = |t: f64| (t * t - r * r).exp();
        let inner: f64 = (1..m)
            .map(|i| if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h))
            .sum();
        (f(0.0) + inner + f(r)) * h / 3.0
    };
    for a in [0.05, 0.1, 0.3, 1.0] {
        let r = a / 0.1;
        let closed = 0.3 + 4.0 / (std::f64::consts::PI * a) * (0.5 + 0.3 * dawson(r) / r);
        let n = st.describing_function(a);
        // the smoothing of 1e-7 rad/s changes N by ≈ (π²/24)(v_ε/a)²·F: below 1e-10
        assert!((n - closed).abs() < 1e-9 * n, "a = {a}: {n} vs {closed}");
    }
}

#[test]
fn describing_function_dissipates_the_laws_energy_per_cycle() {
    // ∮ f(v) v dt = N(a) ∮ v² dt for v = a sin φ, by midpoint sums over one cycle
    for law in laws() {
        let a = 0.37;
        let k = 1 << 16;
        let (mut fv, mut vv) = (0.0, 0.0);
        for i in 0..k {
            let v = a * (2.0 * std::f64::consts::PI * (i as f64 + 0.5) / k as f64).sin();
            fv += law.torque(v) * v;
            vv += v * v;
        }
        let n = law.describing_function(a);
        assert!((fv / vv - n).abs() < 1e-10 * n, "{law:?}");
    }
}

#[test]
fn the_three_rules_give_the_expected_damping() {
    let vc = Friction::ViscousCoulomb {
        viscous: 0.3,
        coulomb: 0.5,
        smoothing: 1e-3,
    };
    assert_eq!(Linearization::Tangent.damping(&vc), 0.3 + 0.5 / 1e-3);
    assert_eq!(Linearization::Viscous.damping(&vc), 0.3);
    let eq = Linearization::from_name("equivalent", Some(1.0)).unwrap();
    assert_eq!(eq.damping(&vc), vc.describing_function(1.0));
    assert!(Linearization::from_name("equivalent", None).is_err());
    assert!(Linearization::from_name("equivalent", Some(-1.0)).is_err());
    assert!(Linearization::from_name("tangent", Some(1.0)).is_err());
    assert!(Linearization::from_name("secant", None).is_err());
}

/// The complex amplitude of the component e^{jΩt} of `y` (least squares on c + p cos + q sin
/// over the samples with t ≥ `from`): Re((p − jq) e^{jΩt}) = p cos Ωt + q sin Ωt.
fn phasor(t: &[f64], y: &[f64], omega: f64, from: f64) -> Complex<f64> {
    let rows: Vec<(f64, f64)> = t
        .iter()
        .zip(y)
        .filter(|(t, _)| **t >= from)
        .map(|(t, y)| (*t, *y))
        .collect();
    let x = DMatrix::from_fn(rows.len(), 3, |i, j| match j {
        0 => 1.0,
        1 => (omega * rows[i].0).cos(),
        _ => (omega * rows[i].0).sin(),
    });
    let b = nalgebra::DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
    let coef = (x.transpose() * &x)
        .lu()
        .solve(&(x.transpose() * b))
        .unwrap();
    Complex::new(coef[1], -coef[2])
}

#[test]
fn frequency_response_matches_a_simulated_steady_sine() {
    // a lightly damped viscous arm driven by ω_z = A cos(2πft), A small enough that the ω²
    // terms (relative size A/(2πf)) stay below 1e-4
    let base = "[[link]]\nlength = 0.15\ncom = 0.075\nmass = 2.0\ninertia = 0.04\n\
                [[link]]\nlength = 0.15\ncom = 0.075\nmass = 2.0\ninertia = 0.04\n\
                [[joint]]\nstiffness = 250.0\nfriction = { model = \"viscous-coulomb\", viscous = 0.6 }\n\
                [[joint]]\nstiffness = 250.0\nfriction = { model = \"viscous-coulomb\", viscous = 0.6 }\n";
    let probe = spacearm::scenario::load_str(
        &format!("duration = 1.0\noutput_rate = 100.0\n{base}"),
        "probe.toml",
    )
    .unwrap();
    let lin = linearize(&probe, Linearization::Tangent, Attached::Bare).unwrap();
    let modes = spacearm::modes::modes(&probe).unwrap();
    let (f1, zeta1) = (modes[0].damped_frequency_hz, modes[0].damping_ratio);
    assert!(zeta1 < 0.05, "lightly damped: ζ₁ = {zeta1}");
    // the transient decays as e^{−ζωt}: 12/(ζω) leaves e^{−12} ≈ 6e-6 of it
    let decay = zeta1 * 2.0 * std::f64::consts::PI * modes[0].frequency_hz;
    let duration = (12.0 / decay).ceil() + 2.0;
    for f in [0.5 * f1, f1] {
        let amp = 1e-4;
        let text = format!(
            "duration = {duration}\noutput_rate = 400.0\n[base.rotation]\nrate_amplitude = {amp:e}\nfrequency = {f}\n{base}"
        );
        let model = spacearm::scenario::load_str(&text, "sine.toml").unwrap();
        let sim = spacearm::simulate(&model).unwrap();
        let t = sim.trajectory.column("t").unwrap();
        for out in ["theta1", "theta2", "ender_dy"] {
            let y = sim.trajectory.column(out).unwrap();
            let measured = phasor(t, y, 2.0 * std::f64::consts::PI * f, duration - 2.0) / amp;
            let h = lin.frequency_response(
                FrfInput::BaseRotationRate,
                lin.output_index(out).unwrap(),
                &[f],
            )[0];
            // amplitude and phase within 1 %: |ΔH| < 0.01 |H|
            assert!(
                (measured - h).norm() < 0.01 * h.norm(),
                "{out} at {f} Hz: simulated {measured}, FRF {h}"
            );
        }
    }
}

#[test]
fn static_gain_of_the_base_acceleration_is_the_e2_offset() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper/E2-I1.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let e2 = spacearm::scenario::load_str(&text, path).unwrap();
    let lin = linearize(&e2, Linearization::Tangent, Attached::Bare).unwrap();
    let dy = lin.output_index("ender_dy").unwrap();
    let gain = |i: Input| lin.frequency_response(FrfInput::Input(i), dy, &[0.0])[0].re;
    // E2: a_W = (5, −5) m/s²; along the straight arm a_x bends nothing to first order
    assert!(gain(Input::BaseAccelerationX).abs() < 1e-12);
    let linear = 5.0 * gain(Input::BaseAccelerationX) - 5.0 * gain(Input::BaseAccelerationY);
    let sim = spacearm::simulate(&e2).unwrap();
    let y = sim.trajectory.column("ender_dy").unwrap();
    let offset = y[y.len() - 1000..].iter().sum::<f64>() / 1000.0;
    // the −x part of the inertial force softens the arm by ≈ 1.3 % (docs/model.md §7)
    assert!(
        (offset - linear).abs() < 0.02 * linear,
        "E2-I1 offset {offset} vs linear {linear}"
    );
    // a small acceleration along y alone: linear to 1e-4
    let small = text
        .replace("acceleration = [5.0, -5.0]", "acceleration = [0.0, -0.01]")
        .replace("rates = [2.0, 2.0]", "rates = [0.0, 0.0]");
    assert_ne!(small, text);
    let m = spacearm::scenario::load_str(&small, "small.toml").unwrap();
    let y = spacearm::simulate(&m).unwrap();
    let y = y.trajectory.column("ender_dy").unwrap();
    let want = -0.01 * gain(Input::BaseAccelerationY);
    assert!(
        (y[y.len() - 1] - want).abs() < 1e-4 * want.abs(),
        "{} vs {want}",
        y[y.len() - 1]
    );
}

#[test]
fn frequency_response_peaks_at_the_damped_frequencies() {
    // a lightly damped 3-link arm: |H| of each mode's strongest output peaks within the
    // half-power width 2ζf of its damped frequency
    let mut rng = Rng(3);
    let links: Vec<LinkSpec> = (0..3)
        .map(|_| arms::random_link(&mut rng, &arms::viscous(0.05)))
        .collect();
    let model = arms::model(&links, "");
    let lin = linearize(&model, Linearization::Tangent, Attached::Bare).unwrap();
    let modes = spacearm::modes::modes(&model).unwrap();
    for m in &modes {
        let fd = m.damped_frequency_hz;
        let k = m
            .shape
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .unwrap()
            .0;
        let band: Vec<f64> = (0..2001)
            .map(|i| fd * (0.9 + 0.2 * i as f64 / 2000.0))
            .collect();
        let h = lin.frequency_response(FrfInput::Input(Input::LoadMoment), k, &band);
        let (i, _) = h
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
            .unwrap();
        assert!(
            (band[i] - fd).abs() < 2.0 * m.damping_ratio * fd,
            "mode at {fd} Hz (ζ = {}): |H| peaks at {}",
            m.damping_ratio,
            band[i]
        );
    }
}

#[test]
fn an_arm_at_rest_has_no_ender_displacement_whatever_its_rest_angles() {
    // regression: ender_dx/dy were measured from the straight pose, so a bent rest pose showed
    // its geometry as a constant "displacement"
    let model = random_arm(21, 3, LAWS[1]);
    assert!(model.joints.iter().all(|j| j.rest_angle != 0.0));
    let text = arms::scenario_text(
        &{
            let mut rng = Rng(21);
            (0..3)
                .map(|_| arms::random_link(&mut rng, LAWS[1]))
                .collect::<Vec<_>>()
        },
        "",
    )
    .replace("duration = 1.0", "duration = 0.2")
        + &format!(
            "[initial]\nangles = [{}]\n",
            model
                .joints
                .iter()
                .map(|j| format!("{:e}", j.rest_angle))
                .collect::<Vec<_>>()
                .join(", ")
        );
    let at_rest = spacearm::scenario::load_str(&text, "rest.toml").unwrap();
    for output in [spacearm::Output::Full, spacearm::Output::Ender] {
        let sim = spacearm::simulate_with(
            &at_rest,
            &spacearm::SimOptions {
                output: output.clone(),
            },
            &mut |_| true,
        )
        .unwrap();
        for c in ["ender_dx", "ender_dy"] {
            let peak = sim
                .trajectory
                .column(c)
                .unwrap()
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(peak < 1e-15, "{output:?} {c}: {peak}");
        }
    }
}

#[test]
fn a_pd_drive_enters_the_linear_model_as_stiffness_and_damping() {
    let link = "[[link]]\nlength = 0.15\ncom = 0.075\nmass = 2.0\ninertia = 0.04\n";
    let load = |joints: &str| {
        spacearm::scenario::load_str(
            &format!("duration = 1.0\noutput_rate = 100.0\n{link}{link}{joints}{joints}"),
            "drive.toml",
        )
        .unwrap()
    };
    // a PD drive holding rest equals a spring and a damper of its gains
    let driven = load(
        "[[joint]]\nstiffness = 50.0\n[joint.drive]\nmodel = \"pd\"\nkp = 200.0\nkd = 0.6\ntarget = 0.0\n",
    );
    let sprung = load(
        "[[joint]]\nstiffness = 250.0\nfriction = { model = \"viscous-coulomb\", viscous = 0.6 }\n",
    );
    let (a, b) = (
        linearize(&driven, Linearization::Tangent, Attached::Bare).unwrap(),
        linearize(&sprung, Linearization::Tangent, Attached::Bare).unwrap(),
    );
    assert!((&a.a - &b.a).abs().max() < 1e-9 * b.a.abs().max());
    assert_eq!(a.stiffness, b.stiffness);
    // and the state matrix is the tangent of the nonlinear dynamics (drive included)
    let n = driven.n();
    let h = 1e-6;
    for j in 0..2 * n {
        let mut plus = vec![0.0; 2 * n];
        plus[j] = h;
        let mut minus = vec![0.0; 2 * n];
        minus[j] = -h;
        let fp = accel(&driven, &plus[..n], &plus[n..], 0.0, [0.0; 2], [0.0; 3]);
        let fm = accel(&driven, &minus[..n], &minus[n..], 0.0, [0.0; 2], [0.0; 3]);
        for i in 0..n {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            let lin = a.a[(n + i, j)];
            assert!(
                (fd - lin).abs() < 1e-5 * lin.abs().max(1.0),
                "A[{}][{j}]: {fd} vs {lin}",
                n + i
            );
        }
    }
}
