//! Physics checks that do not depend on today's output: a second algorithm, closed forms,
//! symmetry and definiteness, energy balance, momentum balance at impact, convergence order.

use proptest::prelude::*;
use spacearm::dynamics::{forward_with_base, rnea};
use spacearm::{
    BaseMotion, BaseRotation, BaseState, Capture, Data, Friction, Joint, Link, LoadPulse, Method,
    Model, PulseShape, dynamics, scenario, simulate,
};

/// A small deterministic generator (xorshift64*), so the tests need no RNG crate.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

fn random_links(r: &mut Rng, n: usize) -> Vec<Link> {
    (0..n)
        .map(|_| {
            let length = r.range(0.05, 0.5);
            Link {
                length,
                com: length * r.range(0.1, 0.9),
                mass: r.range(0.5, 5.0),
                inertia: r.range(0.001, 0.1),
            }
        })
        .collect()
}

fn model_with(links: Vec<Link>) -> Model {
    let n = links.len();
    Model::builder(1.0, 1000.0)
        .arm(&links, &vec![Joint::PAPER; n])
        .build()
        .unwrap()
}

#[test]
fn mass_matrix_equals_inverse_dynamics_columns() {
    // M e_k = ID(θ, θ̇ = 0, θ̈ = e_k) on a base at rest (as Pinocchio's unittest/crba.cpp does)
    let mut r = Rng(11);
    for n in 1..=6 {
        let links = random_links(&mut r, n);
        let model = model_with(links.clone());
        let mut d = Data::new(&model);
        for i in 0..n {
            d.q[i] = r.range(-3.0, 3.0);
        }
        forward_with_base(&model, &mut d).unwrap();
        for k in 0..n {
            d.a.fill(0.0);
            d.a[k] = 1.0;
            rnea(&model, &mut d);
            for i in 0..n {
                assert!(
                    (d.tau_inverse[i] - d.mass_matrix[i * n + k]).abs() < 1e-12,
                    "n {n} M[{i}][{k}]"
                );
            }
        }
    }
}

#[test]
fn inverse_dynamics_of_the_forward_acceleration_gives_the_applied_forces() {
    // rnea(θ, θ̇, θ̈ = forward(θ, θ̇)) = M θ̈ − τ_coriolis − τ_base = τ_spring + τ_friction + τ_load,
    // on a moving base with a load, for the general recursions and the N = 2 closed form alike
    let mut r = Rng(5);
    for n in 1..=6 {
        let links = random_links(&mut r, n);
        let model = model_with(links);
        let mut d = Data::new(&model);
        for i in 0..n {
            d.q[i] = r.range(-3.0, 3.0);
            d.v[i] = r.range(-3.0, 3.0);
        }
        d.base = BaseState {
            angle: r.range(-1.0, 1.0),
            rate: r.range(-1.0, 1.0),
            alpha: r.range(-5.0, 5.0),
            accel_w: [r.range(-10.0, 10.0), r.range(-10.0, 10.0)],
            velocity_w: [0.0; 2],
        };
        d.force_w = [r.range(-100.0, 100.0), r.range(-100.0, 100.0)];
        d.moment = r.range(-10.0, 10.0);
        forward_with_base(&model, &mut d).unwrap();
        rnea(&model, &mut d);
        for i in 0..n {
            let applied = d.tau_spring[i] + d.tau_friction[i] + d.tau_load[i];
            // O(100) N·m terms through a solve with M's condition number ≲ 1e3: 1e-9 relative
            assert!(
                (d.tau_inverse[i] - applied).abs() < 1e-9 * applied.abs().max(1.0),
                "n {n} joint {i}: {} vs {applied}",
                d.tau_inverse[i]
            );
        }
    }
}

proptest! {
    #[test]
    fn mass_matrix_is_symmetric_positive_definite(
        seed in 1u64..u64::MAX, n in 1usize..8, base_angle in -3.0f64..3.0,
    ) {
        let mut r = Rng(seed);
        let links = random_links(&mut r, n);
        let model = model_with(links);
        let mut d = Data::new(&model);
        d.base.angle = base_angle;
        for i in 0..n {
            d.q[i] = r.range(-4.0, 4.0);
        }
        prop_assert!(forward_with_base(&model, &mut d).is_ok(), "Cholesky failed: not SPD");
        for i in 0..n {
            for j in 0..n {
                prop_assert_eq!(d.mass_matrix[i * n + j], d.mass_matrix[j * n + i]);
            }
        }
        // and M does not depend on the base angle
        let m1 = d.mass_matrix.clone();
        d.base.angle = 0.0;
        forward_with_base(&model, &mut d).unwrap();
        for (a, b) in m1.iter().zip(&d.mass_matrix) {
            prop_assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn friction_only_dissipates(v in -50.0f64..50.0, a in 0.0f64..3.0, b in 0.0f64..3.0, c in 0.0f64..3.0, w in 0.01f64..10.0) {
        let laws = [
            Friction::StribeckTanh { viscous: a, coulomb: b, stribeck: c, coulomb_sharpness: w, stribeck_sharpness: 1.0 / w },
            Friction::ViscousCoulomb { viscous: a, coulomb: b, smoothing: w },
            Friction::Stribeck { viscous: a, coulomb: b, static_friction: b + c, stribeck_velocity: w, smoothing: 0.01 },
            Friction::None,
        ];
        for f in laws {
            prop_assert!(f.torque(v) * v >= 0.0, "{:?} at v = {}", f, v);
            prop_assert_eq!(f.torque(-v), -f.torque(v));
        }
    }
}

/// A demanding case: base translation and rotation, two pulses (one with a moment), a capture.
fn everything_model(method: Method) -> Model {
    everything(method).build().unwrap()
}

/// [`everything_model`]'s builder, to vary it.
fn everything(method: Method) -> spacearm::ModelBuilder {
    Model::builder(2.0, 1000.0)
        .base(&BaseMotion {
            velocity: [0.3, -0.1],
            acceleration: [2.0, -3.0],
            rotation: Some(BaseRotation {
                rate_amplitude: 0.5,
                frequency: 1.0,
                phase: 0.3,
            }),
            disturbances: vec![],
            motion: None,
        })
        .load(LoadPulse {
            start: 0.0,
            duration: 0.2,
            force: [0.0, 100.0],
            moment: 0.0,
            shape: PulseShape::Rectangle,
        })
        .load(LoadPulse {
            start: 0.55,
            duration: 0.3,
            force: [-20.0, 10.0],
            moment: 1.5,
            shape: PulseShape::Rectangle,
        })
        .capture(Capture {
            time: 0.2,
            mass: 1.0,
            inertia: 0.002,
            offset: 0.03,
            velocity: None,
            angular_velocity: 0.0,
        })
        .initial_rates(&[1.0, -0.5])
        .method(method)
}

#[test]
fn energy_balance_holds_over_a_whole_run() {
    // Δ(T_rel + V) = W_load + W_base − D_friction + ΔT_capture, sample by sample
    let m = everything_model(Method::Dop853);
    let loose = {
        let s = simulate(&m).unwrap();
        let r = s.trajectory.column("energy_residual").unwrap().to_vec();
        r.iter().fold(0.0f64, |a, x| a.max(x.abs()))
    };
    let m = everything(Method::Dop853)
        .tolerances(1e-12, 1e-14)
        .build()
        .unwrap();
    let sim = simulate(&m).unwrap();
    let tr = &sim.trajectory;
    let res = tr.column("energy_residual").unwrap();
    let scale: f64 = tr
        .column("work_load")
        .unwrap()
        .iter()
        .fold(0.0, |a, x| a.max(x.abs()));
    let worst = res.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    // The residual is the integrator's, not the model's: it shrinks with the tolerance. Samples
    // inside a piece come from the dense output (the quadratures are not under error control);
    // samples on piece boundaries (0.2, 0.55, 0.85, 2 s) are step end points. Measured with
    // spacearm's DOP853: 4.4e-14 · scale anywhere, so 5e-13 leaves ~10× (with the crate's DOP853,
    // whose dense output was wrong, it was 1.7e-9 · scale).
    assert!(scale > 1.0, "the loads did work: {scale}");
    assert!(
        worst < 5e-13 * scale,
        "energy residual {worst:e} J (work scale {scale} J)"
    );
    assert!(
        worst < loose / 20.0,
        "residual {worst:e} at rtol 1e-12 vs {loose:e} at 1e-9"
    );
    for k in [200, 550, 850, 2000] {
        assert!(
            res[k].abs() < 1e-12 * scale,
            "at sample {k}: {:e} J",
            res[k]
        );
    }
    // friction only dissipates
    let d = tr.column("friction_dissipation").unwrap();
    assert!(d.windows(2).all(|w| w[1] >= w[0] - 1e-12));
    // the capture added the target's relative kinetic energy, and rates stayed continuous
    assert_eq!(sim.captures.len(), 1);
    let c = &sim.captures[0];
    assert_eq!(c.rates_before, c.rates_after);
    assert!(c.kinetic_after > c.kinetic_before);
}

#[test]
fn energy_is_conserved_without_friction_or_forcing() {
    let frictionless = Joint {
        friction: Friction::None,
        ..Joint::PAPER
    };
    let m = Model::builder(3.0, 1000.0)
        .arm(&[Link::PAPER; 2], &[frictionless.clone(), frictionless])
        .initial_rates(&[2.0, 2.0])
        .tolerances(1e-12, 1e-14)
        .build()
        .unwrap();
    let sim = simulate(&m).unwrap();
    let res = sim.trajectory.column("energy_residual").unwrap();
    let e0 = sim.trajectory.column("kinetic_energy").unwrap()[0];
    let worst = res.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    // 15 periods at rtol 1e-12: within 1e-11 of itself anywhere (dense output included; measured
    // 8.7e-13, so ~10× margin; the crate's DOP853 gave 3.1e-10) and within 1e-12 at the final
    // step end point (measured 1.7e-13)
    assert!(worst < 1e-11 * e0, "{worst:e} of {e0} J");
    assert!(
        res[res.len() - 1].abs() < 1e-12 * e0,
        "final {:e}",
        res[res.len() - 1]
    );
}

#[test]
fn plastic_capture_balances_the_impulse() {
    // M⁻ (θ̇⁺ − θ̇⁻) = −J_tᵀ P − 1·ΔL_t, with P the target's momentum change and ΔL_t its
    // angular momentum change about its centre; and the target then moves with the link.
    let mut r = Rng(3);
    for n in [2usize, 3, 5] {
        let links = random_links(&mut r, n);
        let model = model_with(links.clone());
        let mut d = Data::new(&model);
        let q: Vec<f64> = (0..n).map(|_| r.range(-2.0, 2.0)).collect();
        let v: Vec<f64> = (0..n).map(|_| r.range(-2.0, 2.0)).collect();
        d.q.copy_from_slice(&q);
        d.v.copy_from_slice(&v);
        d.base = BaseState {
            angle: 0.3,
            rate: 0.4,
            alpha: 0.0,
            accel_w: [0.0; 2],
            velocity_w: [0.5, -0.2],
        };
        forward_with_base(&model, &mut d).unwrap();
        let target = Capture {
            time: 0.0,
            mass: 1.3,
            inertia: 0.02,
            offset: 0.04,
            velocity: Some([0.7, -1.1]),
            angular_velocity: 0.9,
        };
        let out = dynamics::plastic_capture(&d, &target);
        let xt = links[n - 1].length + target.offset;
        let pt = dynamics::point_on_last_link_w(&d, xt);
        let mut jt = vec![0.0; 2 * n];
        dynamics::point_jacobian_world(&d, pt, &mut jt);
        let wlink_after = d.base.rate + out.rates_after.iter().sum::<f64>();
        let dl = target.inertia * (wlink_after - target.angular_velocity);
        for i in 0..n {
            let lhs: f64 = (0..n)
                .map(|j| d.mass_matrix[i * n + j] * (out.rates_after[j] - v[j]))
                .sum();
            let rhs = -(jt[i] * out.target_impulse[0] + jt[n + i] * out.target_impulse[1]) - dl;
            assert!((lhs - rhs).abs() < 1e-12, "n {n} row {i}: {lhs} vs {rhs}");
        }
    }
}

#[test]
fn a_target_moving_with_the_ender_gives_no_rate_jump() {
    let links = vec![Link::PAPER; 2];
    let model = model_with(links.clone());
    let mut d = Data::new(&model);
    let v = [1.2, -0.7];
    d.q.copy_from_slice(&[0.3, -0.4]);
    d.v.copy_from_slice(&v);
    d.base = BaseState {
        angle: 0.2,
        rate: 0.5,
        alpha: 0.0,
        accel_w: [0.0; 2],
        velocity_w: [3.0, 1.0],
    };
    forward_with_base(&model, &mut d).unwrap();
    let pt = dynamics::point_on_last_link_w(&d, 0.15);
    let mut jt = vec![0.0; 4];
    dynamics::point_jacobian_world(&d, pt, &mut jt);
    let w = d.base.rate;
    let vel = [
        3.0 - w * pt[1] + jt[0] * v[0] + jt[1] * v[1],
        1.0 + w * pt[0] + jt[2] * v[0] + jt[3] * v[1],
    ];
    let target = Capture {
        time: 0.0,
        mass: 1.0,
        inertia: 0.01,
        offset: 0.0,
        velocity: Some(vel),
        angular_velocity: w + v[0] + v[1],
    };
    let out = dynamics::plastic_capture(&d, &target);
    for i in 0..2 {
        assert!((out.rates_after[i] - v[i]).abs() < 1e-12);
    }
}

#[test]
fn pieces_restart_exactly_at_events() {
    // One run with a pulse on [0, 0.2) equals two runs glued at 0.2 s: the integrator never
    // steps across the pulse's end.
    let whole = Model::builder(0.5, 1000.0).load(LoadPulse {
        start: 0.0,
        duration: 0.2,
        force: [0.0, 100.0],
        moment: 0.0,
        shape: PulseShape::Rectangle,
    });
    let a = simulate(&whole.build().unwrap()).unwrap();
    let b = simulate(&whole.clone().duration(0.2).build().unwrap()).unwrap();
    let tb = &b.trajectory;
    let last = tb.len() - 1;
    let end = |name: &str| -> Vec<f64> {
        (1..=2)
            .map(|i| tb.column(&format!("theta{i}{name}")).unwrap()[last])
            .collect()
    };
    let second = Model::builder(0.3, 1000.0)
        .initial_angles(&end(""))
        .initial_rates(&end("_dot"))
        .build()
        .unwrap();
    let c = simulate(&second).unwrap();
    let (ya, yc) = (
        a.trajectory.column("ender_dy").unwrap(),
        c.trajectory.column("ender_dy").unwrap(),
    );
    // sample k of the second run is sample 200 + k of the whole run
    for k in 0..yc.len() {
        assert!(
            (ya[200 + k] - yc[k]).abs() < 1e-13,
            "k {k}: {} vs {}",
            ya[200 + k],
            yc[k]
        );
    }
    // the load column switches exactly at the edge: on at 0.199 s, off at 0.2 s
    let fy = a.trajectory.column("load_fy").unwrap();
    assert_eq!((fy[199], fy[200]), (100.0, 0.0));
    assert_eq!(a.stats.segments, 2);
}

#[test]
fn a_source_ending_at_duration_is_on_in_the_last_row() {
    // docs/scenario.md: the last row belongs to the last piece, so a pulse, a load table and a
    // drive table ending exactly at `duration` are on there; ending at an earlier sample, off
    let text = |end: f64| {
        format!(
            "duration = 1.0\noutput_rate = 10.0\n\
             [[load]]\nstart = 0.5\nduration = {d}\nforce = [1.0, 0.0]\n\
             [[load]]\n[load.table]\nt = [0.2, {end}]\nfx = [0.0, 0.0]\nfy = [3.0, 3.0]\nmz = [0.0, 0.0]\n\
             [[link]]\nlength = 0.15\ncom = 0.075\nmass = 2.0\ninertia = 0.04\n\
             [[joint]]\nstiffness = 250.0\n\
             [joint.drive]\nmodel = \"table\"\ntimes = [0.1, {end}]\ntorques = [0.5, 0.5]\n",
            d = end - 0.5
        )
    };
    for (end, on) in [(1.0, true), (0.8, false)] {
        let model = spacearm::load_str(&text(end), "end.toml").unwrap();
        let tr = simulate(&model).unwrap().trajectory;
        let last = tr.len() - 1;
        let row = if on { last } else { 8 };
        assert_eq!(tr.column("t").unwrap()[row], end);
        let value = |c: &str| tr.column(c).unwrap()[row];
        let expected = if on { [1.0, 3.0, 0.5] } else { [0.0; 3] };
        assert_eq!(
            [value("load_fx"), value("load_fy"), value("tau_drive1")],
            expected,
            "a source ending at {end} s"
        );
        // and on in the row before
        let before = |c: &str| tr.column(c).unwrap()[row - 1];
        assert_eq!(
            [before("load_fx"), before("load_fy"), before("tau_drive1")],
            [1.0, 3.0, 0.5]
        );
    }
}

fn ender_error(m: &Model, reference: &[f64]) -> f64 {
    let s = simulate(m).unwrap();
    let y = s.trajectory.column("ender_dy").unwrap();
    y.iter()
        .zip(reference)
        .fold(0.0f64, |a, (x, r)| a.max((x - r).abs()))
}

#[test]
fn rk4_converges_at_fourth_order() {
    // smooth case: free vibration on a rotating base, no events
    let m = Model::builder(1.0, 100.0)
        .initial_rates(&[2.0, 2.0])
        .rotation(BaseRotation {
            rate_amplitude: 0.5,
            frequency: 1.0,
            phase: 0.0,
        });
    let reference = m.clone().tolerances(1e-13, 1e-15).build().unwrap();
    let r = simulate(&reference).unwrap();
    let yref = r.trajectory.column("ender_dy").unwrap().to_vec();
    let errs: Vec<f64> = [4e-3, 2e-3, 1e-3]
        .iter()
        .map(|&h| {
            let rk4 = m.clone().method(Method::Rk4).step(h).build().unwrap();
            ender_error(&rk4, &yref)
        })
        .collect();
    // samples fall on step boundaries (10 ms is a multiple of h), so no interpolation error
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (order - 4.0).abs() < 0.3,
            "observed order {order} from {errs:?}"
        );
    }
}

#[test]
fn adaptive_methods_meet_their_tolerance() {
    // error falls with the tolerance, and DOP853 at rtol 1e-9 is within 1e-10 m of the reference
    let m = Model::builder(2.0, 1000.0)
        .initial_rates(&[2.0, 2.0])
        .acceleration([5.0, -5.0])
        .load(LoadPulse {
            start: 0.0,
            duration: 0.2,
            force: [0.0, 100.0],
            moment: 0.0,
            shape: PulseShape::Rectangle,
        });
    let reference = m.clone().tolerances(1e-13, 1e-15).build().unwrap();
    let yref = simulate(&reference)
        .unwrap()
        .trajectory
        .column("ender_dy")
        .unwrap()
        .to_vec();
    for method in [Method::Dop853, Method::Dopri5] {
        let mut prev = f64::INFINITY;
        for rtol in [1e-6, 1e-8, 1e-10] {
            let at = m.clone().method(method).tolerances(rtol, rtol * 1e-3);
            let e = ender_error(&at.build().unwrap(), &yref);
            assert!(
                e < prev,
                "{method:?}: error {e:e} at rtol {rtol:e} not below {prev:e}"
            );
            prev = e;
        }
    }
    let m = m.method(Method::Dop853).build().unwrap();
    let e = ender_error(&m, &yref);
    // global error: the default tolerances (rtol 1e-9) keep the ender within 1e-10 m over 2 s
    // (measured 8.6e-12 m, dense output included; the crate's DOP853 gave 8.9e-9 m)
    assert!(e < 1e-10, "DOP853 at defaults: {e:e} m");
}

#[test]
fn ender_velocity_and_acceleration_are_derivatives_of_the_displacement() {
    let m = everything_model(Method::Dop853);
    let s = simulate(&m).unwrap();
    let tr = &s.trajectory;
    let h = 1.0 / m.output_rate;
    for (p, v, a) in [
        ("ender_dx", "ender_vx", "ender_ax"),
        ("ender_dy", "ender_vy", "ender_ay"),
    ] {
        let (p, v, a) = (
            tr.column(p).unwrap(),
            tr.column(v).unwrap(),
            tr.column(a).unwrap(),
        );
        // away from events (pulses and capture at 0, 0.2, 0.55, 0.85 s)
        for k in (1000..1900).step_by(37) {
            let dv = (p[k + 1] - p[k - 1]) / (2.0 * h);
            let da = (v[k + 1] - v[k - 1]) / (2.0 * h);
            // central differences at h = 1 ms on a ~5 Hz motion: truncation ≈ (ωh)²/6 ≈ 2e-4
            assert!(
                (dv - v[k]).abs() < 2e-3 * v[k].abs().max(1e-3),
                "velocity at {k}: {dv} vs {}",
                v[k]
            );
            assert!(
                (da - a[k]).abs() < 2e-3 * a[k].abs().max(1e-2),
                "acceleration at {k}: {da} vs {}",
                a[k]
            );
        }
    }
}

#[test]
fn the_paper_cases_parse_and_round_trip_through_the_resolved_file() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper");
    let mut count = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let text = std::fs::read_to_string(&p).unwrap();
            let m = scenario::load_str(&text, &p.to_string_lossy()).unwrap();
            let again = scenario::load_str(&m.to_toml(), "resolved.toml").unwrap();
            assert_eq!(m, again, "{}", p.display());
            count += 1;
        }
    }
    assert!(count >= 9);
}

#[test]
fn validation_errors_name_the_line_and_key() {
    let src = "duration = 1.0\noutput_rate = 10.0\n[[link]]\nlength = 0.1\ncom = 0.05\nmass = -2.0\ninertia = 0.01\n[[joint]]\nstiffness = 10.0\n";
    let e = scenario::load_str(src, "x.toml").unwrap_err();
    assert_eq!((e.line, e.key.as_str()), (6, "link[0].mass"), "{e}");
    assert!(e.to_string().starts_with("x.toml:6:"), "{e}");
    let e = scenario::load_str(
        "duration = 1.0\noutput_rate = 10.0\n[solver]\nmethod = \"euler\"\n",
        "y.toml",
    )
    .unwrap_err();
    assert_eq!((e.line, e.key.as_str()), (4, "solver.method"), "{e}");
    let e = scenario::load_str(
        "duration = 1.0\noutput_rate = 10.0\n[[link]]\nmasss = 1\n",
        "z.toml",
    )
    .unwrap_err();
    assert_eq!(e.line, 4, "{e}");
    assert!(e.message.contains("masss"), "{e}");
}

#[test]
fn missing_keys_are_located() {
    // a missing friction coefficient points at its [joint.friction] table
    let src = "duration = 1.0\noutput_rate = 10.0\n[[link]]\nlength = 0.1\ncom = 0.05\nmass = 1.0\ninertia = 0.01\n[[joint]]\nstiffness = 10.0\n[joint.friction]\nmodel = \"stribeck\"\ncoulomb = 0.1\nstribeck_velocity = 0.1\n";
    let e = scenario::load_str(src, "f.toml").unwrap_err();
    assert_eq!(e.key, "joint[0].friction.static_friction", "{e}");
    assert!(e.line >= 10, "{e}");
    // a missing top-level key is named as such
    let e = scenario::load_str("output_rate = 10.0\n", "g.toml").unwrap_err();
    assert_eq!(e.key, "duration", "{e}");
    // the key is printed once
    let e = scenario::load_str("duration = 1e6\noutput_rate = 1e6\n", "h.toml").unwrap_err();
    assert!(!e.to_string().contains("output_rate: output_rate"), "{e}");
}

#[test]
fn a_run_can_be_cancelled_from_the_progress_callback() {
    let m = Model::builder(8.0, 1000.0)
        .rotation(BaseRotation {
            rate_amplitude: 0.5,
            frequency: 1.0,
            phase: 0.0,
        })
        .build()
        .unwrap();
    let mut calls = 0;
    let r = spacearm::simulate_with_progress(&m, &mut |t| {
        calls += 1;
        t < 2.0
    });
    match r {
        Err(spacearm::SimError::Cancelled { time }) => {
            assert!((2.0..2.5).contains(&time), "{time}")
        }
        other => panic!("expected cancellation, got {other:?}"),
    }
    assert!(calls > 10, "progress is reported often: {calls}");
}

#[test]
fn the_lean_output_agrees_with_the_full_one() {
    // Output::Ender integrates (θ, θ̇) without the energy quadratures: the step-size control sees
    // another error norm, so the two agree to their integration error, not bit for bit. Both are
    // compared with a reference at rtol 1e-14: their own error at rtol 1e-12 is at most 5.2e-13
    // rad (θ2, full; 1.3e-14 m for the ender), so 5e-12 leaves ~10× (with the crate's DOP853,
    // whose dense output was wrong, it was ≈ 1e-9 rad).
    let reference = everything(Method::Dop853).tolerances(1e-14, 1e-16);
    let r = simulate(&reference.build().unwrap()).unwrap();
    let m = everything(Method::Dop853)
        .tolerances(1e-12, 1e-14)
        .build()
        .unwrap();
    let full = simulate(&m).unwrap();
    let lean = spacearm::simulate_with(
        &m,
        &spacearm::SimOptions {
            output: spacearm::Output::Ender,
        },
        &mut |_| true,
    )
    .unwrap();
    assert_eq!(
        lean.trajectory.names,
        spacearm::Output::Ender
            .selection(&spacearm::Model::paper_arm(1.0))
            .names()
    );
    for c in ["theta1", "theta2", "ender_dx", "ender_dy"] {
        let want = r.trajectory.column(c).unwrap();
        for (label, sim) in [("full", &full), ("lean", &lean)] {
            let got = sim.trajectory.column(c).unwrap();
            assert_eq!(got.len(), want.len());
            let worst = got
                .iter()
                .zip(want)
                .fold(0.0f64, |w, (x, y)| w.max((x - y).abs()));
            assert!(worst < 5e-12, "{label} {c}: {worst:e}");
        }
    }
}

#[test]
fn rk4_is_not_limited_to_ten_thousand_steps() {
    // regression: the integrator's default limit of 10 000 steps per piece used to apply to RK4
    let m = Model::builder(6.0, 10.0)
        .initial_rates(&[2.0, 2.0])
        .method(Method::Rk4)
        .step(2.5e-4) // 24 000 steps
        .build()
        .unwrap();
    let s = simulate(&m).unwrap();
    assert!(
        s.stats.accepted_steps >= 24_000,
        "{}",
        s.stats.accepted_steps
    );
}

/// A random state of an arm of `n` links: angles, rates, a moving base and an ender load.
fn random_state(r: &mut Rng, model: &Model) -> Data {
    let mut d = Data::new(model);
    for i in 0..model.n() {
        d.q[i] = r.range(-2.0, 2.0);
        d.v[i] = r.range(-3.0, 3.0);
    }
    d.base = BaseState {
        angle: r.range(-1.0, 1.0),
        rate: r.range(-1.0, 1.0),
        alpha: r.range(-5.0, 5.0),
        accel_w: [r.range(-10.0, 10.0), r.range(-10.0, 10.0)],
        velocity_w: [0.0; 2],
    };
    d.force_w = [r.range(-50.0, 50.0), r.range(-50.0, 50.0)];
    d.moment = r.range(-5.0, 5.0);
    d
}

/// θ̇ᵀ Ṁ θ̇ at the state of `d`, Ṁ = dM/dt along θ̇ by a central difference of step `h` (s).
fn v_mdot_v(model: &Model, d: &Data, h: f64) -> f64 {
    let n = d.n;
    let mass_at = |sign: f64| {
        let mut e = d.clone();
        for i in 0..n {
            e.q[i] = d.q[i] + sign * h * d.v[i];
        }
        dynamics::kinematics(model, &mut e);
        dynamics::mass_matrix(model, &mut e);
        e.mass_matrix
    };
    let (plus, minus) = (mass_at(1.0), mass_at(-1.0));
    let mut s = 0.0;
    for i in 0..n {
        for j in 0..n {
            s += d.v[i] * (plus[i * n + j] - minus[i * n + j]) / (2.0 * h) * d.v[j];
        }
    }
    s
}

#[test]
fn mdot_minus_twice_the_coriolis_matrix_is_skew_symmetric() {
    // θ̇ᵀ(Ṁ − 2C)θ̇ = 0 with C θ̇ = h = −τ_coriolis (RigidBodyDynamics.jl's single-state check),
    // for the general recursions (N ≠ 2) and the closed form (N = 2), at random states
    let mut r = Rng(21);
    for n in 1..=6 {
        for _ in 0..20 {
            let model = model_with(random_links(&mut r, n));
            let mut d = random_state(&mut r, &model);
            forward_with_base(&model, &mut d).unwrap();
            let vmv = v_mdot_v(&model, &d, 1e-5);
            let vcv: f64 = (0..n).map(|i| -d.v[i] * d.tau_coriolis[i]).sum();
            // the central difference errs by O(h²)·|d³M/dt³| and ε·|M|/h in rounding; measured:
            // at most 1.8e-9 of the terms' size over these 120 states, so 2e-8 is 10×
            let scale = vmv.abs().max(2.0 * vcv.abs()).max(1e-3);
            approx::assert_abs_diff_eq!(vmv, 2.0 * vcv, epsilon = 2e-8 * scale);
        }
    }
}

#[test]
fn power_balance_holds_at_random_states() {
    // d/dt(T_rel + V) = θ̇ᵀ(τ_load + τ_base + τ_friction) along the motion (θ̇, θ̈) of forward,
    // with the derivative taken by central differences of the energy functions
    let mut r = Rng(22);
    for n in 1..=6 {
        for _ in 0..20 {
            let links = random_links(&mut r, n);
            let joints: Vec<Joint> = (0..n)
                .map(|_| Joint {
                    stiffness: r.range(10.0, 500.0),
                    rest_angle: r.range(-0.5, 0.5),
                    friction: Friction::PAPER,
                    drive: None,
                    motor: None,
                })
                .collect();
            let model = Model::builder(1.0, 100.0)
                .arm(&links, &joints)
                .build()
                .unwrap();
            let mut d = random_state(&mut r, &model);
            forward_with_base(&model, &mut d).unwrap();
            let power: f64 = (0..n)
                .map(|i| d.v[i] * (d.tau_load[i] + d.tau_base[i] + d.tau_friction[i]))
                .sum();
            // E along the tangent (θ + sθ̇, θ̇ + sθ̈): its derivative at s = 0 is d/dt(T_rel + V)
            let energy_at = |s: f64| {
                let mut e = d.clone();
                for i in 0..n {
                    e.q[i] = d.q[i] + s * d.v[i];
                    e.v[i] = d.v[i] + s * d.a[i];
                }
                dynamics::kinematics(&model, &mut e);
                dynamics::mass_matrix(&model, &mut e);
                spacearm::energy::mechanical_energy(&model, &e)
            };
            // the fourth-order central difference: its truncation is O(h⁴), its rounding
            // ≈ ε·|E|/h ≈ 1e-12·|E| at h = 1e-4 s
            let h = 1e-4;
            let de_dt = (-energy_at(2.0 * h) + 8.0 * energy_at(h) - 8.0 * energy_at(-h)
                + energy_at(-2.0 * h))
                / (12.0 * h);
            // measured: at most 5.1e-9 of the larger side over these 120 states; 5e-8 is 10×
            let scale = power.abs().max(de_dt.abs()).max(1.0);
            approx::assert_abs_diff_eq!(de_dt, power, epsilon = 5e-8 * scale);
        }
    }
}

#[test]
fn plain_joints_take_a_short_path_to_the_same_torques() {
    // joints without drive, motor or LuGre state (every law of the paper's kind) are computed
    // without the other cases' tests; forcing the general path must give the same bits
    let mut r = Rng(17);
    let paper = model_with(random_links(&mut r, 1)).joints[0].friction;
    let friction = [
        paper,
        Friction::ViscousCoulomb {
            viscous: 0.3,
            coulomb: 0.2,
            smoothing: 1e-3,
        },
        Friction::None,
    ];
    for n in 1..=4 {
        let mut model = model_with(random_links(&mut r, n));
        for (i, j) in model.joints.iter_mut().enumerate() {
            j.friction = friction[i % friction.len()];
            j.rest_angle = r.range(-0.5, 0.5);
        }
        let mut plain = Data::new(&model);
        assert!(plain.plain_joints, "N = {n}: no drive, motor or state");
        for i in 0..n {
            plain.q[i] = r.range(-3.0, 3.0);
            plain.v[i] = r.range(-3.0, 3.0);
        }
        let mut general = plain.clone();
        general.plain_joints = false;
        dynamics::joint_torques(&model, &mut plain);
        dynamics::joint_torques(&model, &mut general);
        for i in 0..n {
            assert_eq!(
                plain.tau_spring[i].to_bits(),
                general.tau_spring[i].to_bits()
            );
            assert_eq!(
                plain.tau_friction[i].to_bits(),
                general.tau_friction[i].to_bits()
            );
            assert_eq!(plain.tau_drive[i].to_bits(), general.tau_drive[i].to_bits());
        }
    }
    // a LuGre joint has a state, so its model is not plain
    let mut model = model_with(random_links(&mut r, 2));
    model.joints[1].friction = Friction::Lugre {
        sigma0: 1e4,
        sigma1: 10.0,
        viscous: 0.1,
        coulomb: 0.5,
        static_friction: 0.8,
        stribeck_velocity: 0.01,
    };
    assert!(!Data::new(&model).plain_joints);
}
