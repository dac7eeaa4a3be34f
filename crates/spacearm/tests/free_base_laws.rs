//! Laws of the free-floating base that hold whatever the implementation: conservation of
//! momentum, uniform motion of the centre of mass, the momentum balance of loads and plastic
//! captures, the energy balance, the limit of an infinitely heavy base, the arm rows being the
//! prescribed-base equations, and the generalized Jacobian against a simulation.

use spacearm::dynamics::forward_with_base;
use spacearm::free_base::{self, BASE_DOF};
use spacearm::{Data, Model, Trajectory, momentum, scenario, simulate};

/// The paper's arm on a small spacecraft (base mass comparable to the arm's, so every coupling
/// is large), with `extra` appended to the scenario text.
fn free_scenario(extra: &str) -> String {
    format!(
        r#"
name = "free"
duration = 1.5
output_rate = 200.0

[solver]
rtol = 1e-11
atol = 1e-13

[initial]
angles = [0.3, -0.5]
rates = [1.5, -2.0]

[base]
free = true
mass = 12.0
inertia = 0.3
mount = [0.15, 0.04]
velocity = [0.2, -0.1]
rate = 0.4
{extra}
"#
    )
}

fn load(text: &str) -> Model {
    scenario::load_str(text, "law.toml").unwrap()
}

fn col<'a>(tr: &'a Trajectory, name: &str) -> &'a [f64] {
    tr.column(name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// A workspace at output sample k of a free-base trajectory, with the kinematics evaluated.
fn state_at(model: &Model, tr: &Trajectory, k: usize) -> Data {
    let mut d = Data::new(model);
    for i in 0..model.n() {
        d.q[i] = col(tr, &format!("theta{}", i + 1))[k];
        d.v[i] = col(tr, &format!("theta{}_dot", i + 1))[k];
    }
    d.base_position_w = [col(tr, "base_x")[k], col(tr, "base_y")[k]];
    d.base.angle = col(tr, "base_angle")[k];
    d.base.velocity_w = [col(tr, "base_vx")[k], col(tr, "base_vy")[k]];
    d.base.rate = col(tr, "base_rate")[k];
    spacearm::dynamics::kinematics(model, &mut d);
    d
}

/// max |x − x₀| of the three momentum columns, and the largest |x|.
fn momentum_drift(tr: &Trajectory) -> (f64, f64) {
    let mut drift = 0.0f64;
    let mut scale = 0.0f64;
    for name in ["momentum_x", "momentum_y", "angular_momentum"] {
        let x = col(tr, name);
        for &v in x {
            drift = drift.max((v - x[0]).abs());
            scale = scale.max(v.abs());
        }
    }
    (drift, scale)
}

#[test]
fn momentum_is_constant_without_external_load_or_attitude_control() {
    // springs and friction (the paper's joints) are internal: P and L about the world origin stay
    let model = load(&free_scenario(""));
    let tr = simulate(&model).unwrap().trajectory;
    let (drift, scale) = momentum_drift(&tr);
    assert!(scale > 0.1, "the case has momentum ({scale})");
    // the state is integrated at rtol 1e-11; momentum is computed from it, so it drifts by the
    // integration error only (observed 4e-12 relative)
    assert!(
        drift < 1e-9 * scale,
        "momentum drifts by {drift:e} of {scale:e}"
    );
    // a control case: with attitude control the angular momentum is not conserved
    let controlled = load(&free_scenario("[base.attitude]\nkp = 5.0\nkd = 1.0\n"));
    let (drift, _) = momentum_drift(&simulate(&controlled).unwrap().trajectory);
    assert!(
        drift > 1e-3,
        "attitude control changes the momentum ({drift:e})"
    );
}

#[test]
fn two_mass_joints_with_drives_keep_the_momentum_of_base_and_links() {
    // Spong's reduced model: a drive turns its motor, the motor reaches the link only through
    // the joint's spring, which is internal; so P and L of base, links and targets stay constant
    // while the drives slew the motors (the rotors' own spin J_m θ̇_m is not part of L)
    let joint = |to: f64| {
        format!(
            "[[joint]]\nstiffness = 250.0\n[joint.motor]\ninertia = 0.02\n\
             [joint.drive]\nmodel = \"pd\"\nkp = 40.0\nkd = 2.0\n\
             [joint.drive.profile]\nfrom = 0.0\nto = {to}\nstart = 0.2\nduration = 0.8\n"
        )
    };
    let link = "[[link]]\nlength = 0.15\ncom = 0.075\nmass = 2.0\ninertia = 0.04\n";
    let model = load(&free_scenario(&format!(
        "{link}{link}{}{}",
        joint(0.8),
        joint(-0.6)
    )));
    let tr = simulate(&model).unwrap().trajectory;
    assert!(
        col(&tr, "tau_drive1").iter().any(|t| t.abs() > 1.0),
        "the drives work"
    );
    let (drift, scale) = momentum_drift(&tr);
    assert!(
        drift < 1e-9 * scale,
        "momentum drifts by {drift:e} of {scale:e}"
    );
}

#[test]
fn the_centre_of_mass_moves_uniformly() {
    let model = load(&free_scenario(""));
    let tr = simulate(&model).unwrap().trajectory;
    let (c0, mass) = momentum::centre_of_mass(&model, &state_at(&model, &tr, 0));
    let (px, py) = (col(&tr, "momentum_x")[0], col(&tr, "momentum_y")[0]);
    let t = col(&tr, "t");
    let mut worst = 0.0f64;
    for k in 0..tr.len() {
        // c(t) = c(0) + (P/m) t
        let (c, _) = momentum::centre_of_mass(&model, &state_at(&model, &tr, k));
        worst = worst
            .max((c[0] - c0[0] - px / mass * t[k]).abs())
            .max((c[1] - c0[1] - py / mass * t[k]).abs());
    }
    // the base moves by ~0.3 m and the arm swings; the state error at rtol 1e-11 is ~1e-12 m
    // (observed 3e-13 m)
    assert!(
        worst < 1e-9,
        "centre of mass off a straight line by {worst:e} m"
    );
}

#[test]
fn momentum_is_the_base_rows_of_the_generalized_momentum() {
    // P = (M q̇)_{x,y}, L about O = (M q̇)_θ₀: the body-by-body sums against the mass matrix
    let model = load(&free_scenario(""));
    let tr = simulate(&model).unwrap().trajectory;
    let dim = model.n() + BASE_DOF;
    for k in [0, tr.len() / 3, tr.len() - 1] {
        let mut d = state_at(&model, &tr, k);
        free_base::forward(&model, &mut d).unwrap();
        let mut qd = vec![0.0; dim];
        free_base::generalized_velocity(&d, &mut qd);
        let row = |i: usize| {
            (0..dim)
                .map(|j| d.free.mass_matrix[i * dim + j] * qd[j])
                .sum::<f64>()
        };
        let p = momentum::momentum(&model, &d);
        let o = d.base_position_w;
        let l_origin = row(2) + o[0] * row(1) - o[1] * row(0);
        for (a, b) in [
            (p.linear[0], row(0)),
            (p.linear[1], row(1)),
            (p.angular, l_origin),
        ] {
            assert!((a - b).abs() < 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
    }
}

#[test]
fn loads_change_the_momentum_by_their_impulse() {
    // ender pulses and base thruster pulses: ΔP = Σ F Δt exactly (piecewise constant forces);
    // the disturbance force adds its own integral
    let extra = r#"
[[base.load]]
start = 0.2
duration = 0.3
force = [6.0, -4.0]
moment = 0.5

[[base.disturbance]]
channel = "force_y"
spectrum = "band"
low = 0.5
high = 5.0
rms = 2.0
seed = 3

[[load]]
start = 0.6
duration = 0.25
force = [-3.0, 8.0]
moment = 0.2
"#;
    let model = load(&free_scenario(extra));
    let tr = simulate(&model).unwrap().trajectory;
    let last = tr.len() - 1;
    let t_end = col(&tr, "t")[last];
    let dist = model.base.disturbances[0].sample(t_end).integral;
    let expected = [6.0 * 0.3 - 3.0 * 0.25, -4.0 * 0.3 + 8.0 * 0.25 + dist];
    for (c, name) in ["momentum_x", "momentum_y"].iter().enumerate() {
        let x = col(&tr, name);
        let got = x[last] - x[0];
        assert!(
            (got - expected[c]).abs() < 1e-8,
            "{name}: ΔP = {got} vs the impulse {}",
            expected[c]
        );
    }
    assert!(dist.abs() > 1e-3, "the disturbance acted ({dist})");
}

#[test]
fn a_plastic_capture_adds_the_targets_momentum() {
    // a tumbling target, while an ender pulse and a thruster act (finite forces give no impulse)
    let extra = r#"
[[base.load]]
start = 0.0
duration = 1.0
force = [3.0, 1.0]
moment = -0.3

[[load]]
start = 0.1
duration = 0.5
force = [0.0, 20.0]

[[capture]]
time = 0.4
mass = 1.5
inertia = 0.02
offset = 0.05
velocity = [0.3, -0.8]
angular_velocity = 2.5
"#;
    let model = load(&free_scenario(extra));
    let sim = simulate(&model).unwrap();
    let c = &sim.captures[0];
    let cap = &model.captures[0];
    // the target's position at the capture: offset beyond the ender along the last link
    let k = sim
        .trajectory
        .column("t")
        .unwrap()
        .iter()
        .position(|&t| t == cap.time)
        .unwrap();
    let d = state_at(&model, &sim.trajectory, k);
    let n = model.n();
    let pt = spacearm::dynamics::point_on_last_link_w(&d, model.links[n - 1].length + cap.offset);
    let r = [d.base_position_w[0] + pt[0], d.base_position_w[1] + pt[1]];
    let v = cap.velocity.unwrap();
    let p_t = [cap.mass * v[0], cap.mass * v[1]];
    let l_t = r[0] * p_t[1] - r[1] * p_t[0] + cap.inertia * cap.angular_velocity;
    let jump = [
        c.momentum_after.linear[0] - c.momentum_before.linear[0],
        c.momentum_after.linear[1] - c.momentum_before.linear[1],
        c.momentum_after.angular - c.momentum_before.angular,
    ];
    for (got, want) in jump.into_iter().zip([p_t[0], p_t[1], l_t]) {
        assert!(
            (got - want).abs() < 1e-12,
            "momentum jump {got} vs target {want}"
        );
    }
    // the joint rates and the base velocity jump
    assert!(c.rates_before != c.rates_after);
    assert!(c.base_velocity_before != c.base_velocity_after);
    // a plastic capture loses kinetic energy: T⁺ ≤ T⁻ + the target's own
    let t_target = 0.5 * cap.mass * (v[0] * v[0] + v[1] * v[1])
        + 0.5 * cap.inertia * cap.angular_velocity * cap.angular_velocity;
    assert!(c.kinetic_after < c.kinetic_before + t_target);
}

#[test]
fn a_capture_moving_with_the_ender_keeps_the_velocities() {
    let model = load(&free_scenario(
        "[[capture]]\ntime = 0.5\nmass = 1.0\ninertia = 0.01\noffset = 0.02\n",
    ));
    let sim = simulate(&model).unwrap();
    let c = &sim.captures[0];
    assert_eq!(c.rates_before, c.rates_after);
    assert_eq!(c.base_velocity_before, c.base_velocity_after);
    assert!(
        c.kinetic_after > c.kinetic_before,
        "the target brings its kinetic energy"
    );
    // momentum constant before and after (no external force), jumping by the target's own
    let m = col(&sim.trajectory, "momentum_x");
    let k = col(&sim.trajectory, "t")
        .iter()
        .position(|&t| t == 0.5)
        .unwrap();
    assert!((m[k - 1] - m[0]).abs() < 1e-9 && (m[m.len() - 1] - m[k]).abs() < 1e-9);
}

#[test]
fn the_energy_balance_closes_for_a_free_base() {
    // everything at once: friction, ender and base pulses, attitude control, a force and a
    // torque disturbance, a capture moving with the ender and a plastic one
    let extra = r#"
[base.attitude]
kp = 8.0
kd = 1.5
target = 0.2

[[base.load]]
start = 0.1
duration = 0.4
force = [4.0, -2.0]
moment = 0.4

[[base.disturbance]]
channel = "torque"
spectrum = "peak"
centre = 3.0
bandwidth = 1.0
rms = 0.5
seed = 11

[[base.disturbance]]
channel = "force_x"
spectrum = "band"
high = 8.0
rms = 1.0
seed = 12

[[load]]
start = 0.3
duration = 0.2
force = [10.0, 25.0]
moment = 0.5

[[capture]]
time = 0.6
mass = 0.5

[[capture]]
time = 0.9
mass = 0.8
inertia = 0.01
velocity = [-0.4, 0.6]
angular_velocity = -1.0
"#;
    let model = load(&free_scenario(extra));
    let tr = simulate(&model).unwrap().trajectory;
    let scale = [
        "kinetic_energy",
        "work_load",
        "work_base",
        "friction_dissipation",
    ]
    .iter()
    .flat_map(|c| col(&tr, c).iter())
    .fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = col(&tr, "energy_residual")
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(scale > 1.0, "the case moves ({scale} J)");
    // the quadratures ride along at the state's tolerance (1e-11 relative; observed 1e-11)
    assert!(
        worst < 1e-8 * scale,
        "energy residual {worst:e} J of {scale:e} J"
    );
    for c in ["work_load", "work_base", "capture_energy"] {
        let last = *col(&tr, c).last().unwrap();
        assert!(last.abs() > 1e-3, "{c} takes part ({last})");
    }
}

#[test]
fn a_very_heavy_free_base_is_the_fixed_base() {
    // m_B = I_B = 1e9: the arm's motion must be that of the prescribed base at rest
    let common = r#"
name = "heavy"
duration = 2.0
output_rate = 500.0

[solver]
rtol = 1e-11
atol = 1e-13

[initial]
rates = [2.0, 2.0]

[[load]]
start = 0.3
duration = 0.2
force = [0.0, 100.0]

[[capture]]
time = 0.5
mass = 1.0
velocity = [0.2, -0.1]
"#;
    let fixed = load(common);
    let heavy = load(&format!(
        "{common}\n[base]\nfree = true\nmass = 1e9\ninertia = 1e9\nmount = [0.5, 0.0]\n"
    ));
    let (a, b) = (
        simulate(&fixed).unwrap().trajectory,
        simulate(&heavy).unwrap().trajectory,
    );
    let mut worst = 0.0f64;
    let mut peak = 0.0f64;
    for name in ["theta1", "theta2", "ender_dx", "ender_dy"] {
        for (x, y) in col(&a, name).iter().zip(col(&b, name)) {
            worst = worst.max((x - y).abs());
            peak = peak.max(x.abs());
        }
    }
    // the base's recoil scales with m_arm/m_B ≈ 4e-9 (an arm of 4 kg, a 1 kg target): observed
    // 5e-9 of the peak; with m_B = 1e3 the same difference is 5e-3 of it
    assert!(
        worst < 1e-7 * peak,
        "heavy base differs by {worst:e} (peak {peak:e})"
    );
    let light = load(&format!(
        "{common}\n[base]\nfree = true\nmass = 1e3\ninertia = 1e3\nmount = [0.5, 0.0]\n"
    ));
    let c = simulate(&light).unwrap().trajectory;
    let diff = col(&a, "theta1")
        .iter()
        .zip(col(&c, "theta1"))
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        diff > 1e3 * worst,
        "a 1 t base recoils visibly ({diff:e} vs {worst:e})"
    );
}

#[test]
fn the_arm_rows_are_the_prescribed_base_equations() {
    // with the base accelerations solved for, the prescribed-base pipeline (N = 2 closed form
    // and the general recursions) gives the same joint accelerations and torques by source
    let model = load(&free_scenario(
        "[base.attitude]\nkp = 3.0\nkd = 0.5\n[[base.load]]\nstart = 0.0\nduration = 1.0\nforce = [5.0, 2.0]\nmoment = 0.3\n",
    ));
    let mut d = Data::new(&model);
    d.q = vec![0.7, -1.1];
    d.v = vec![1.3, 2.1];
    d.base.angle = 0.4;
    d.force_w = [12.0, -7.0];
    d.moment = 0.8;
    d.base_force_w = [5.0, 2.0];
    d.base_moment = 0.3;
    free_base::forward_with_loads(&model, &mut d).unwrap();
    let mut prescribed = model.clone();
    prescribed.free_base = None;
    for general in [false, true] {
        let mut p = d.clone();
        if general {
            spacearm::dynamics::forward_general(&prescribed, &mut p).unwrap();
        } else {
            forward_with_base(&prescribed, &mut p).unwrap();
        }
        for i in 0..model.n() {
            for (x, y) in [
                (p.a[i], d.a[i]),
                (p.tau_base[i], d.tau_base[i]),
                (p.tau_coriolis[i], d.tau_coriolis[i]),
                (p.tau_total[i], d.tau_total[i]),
            ] {
                assert!((x - y).abs() < 1e-10 * y.abs().max(1.0), "{x} vs {y}");
            }
        }
    }
}

#[test]
fn the_generalized_jacobian_matches_a_free_simulation_from_zero_momentum() {
    // start with joint rates θ̇ and the base velocity that makes the total momentum zero; the
    // ender's world velocity at t = 0, from finite differences of the simulated positions, is
    // J* θ̇ (springs act, but only on accelerations)
    let text = free_scenario("");
    let base_model = load(&text);
    let n = base_model.n();
    let rates = [1.5, -2.0];
    let mut d = Data::new(&base_model);
    d.q = base_model.initial_angles.clone();
    spacearm::dynamics::kinematics(&base_model, &mut d);
    d.free.com_w = base_model.free_base.as_ref().unwrap().com_from_origin(0.0);
    spacearm::dynamics::mass_matrix(&base_model, &mut d);
    free_base::mass_matrix(&base_model, &mut d);
    let mut jstar = vec![0.0; 3 * n];
    free_base::generalized_jacobian(&d, &mut jstar);
    // q̇_b = −M_bb⁻¹ M_bθ θ̇ (3×3 solve by Cramer's rule, independent of the library's)
    let dim = n + BASE_DOF;
    let m = |i: usize, j: usize| d.free.mass_matrix[i * dim + j];
    let rhs: Vec<f64> = (0..3)
        .map(|i| -(0..n).map(|j| m(i, 3 + j) * rates[j]).sum::<f64>())
        .collect();
    let det3 = |c: [[f64; 3]; 3]| {
        c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1])
            - c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0])
            + c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0])
    };
    let mbb: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| m(i, j)));
    let qb: Vec<f64> = (0..3)
        .map(|k| {
            let mut c = mbb;
            for i in 0..3 {
                c[i][k] = rhs[i];
            }
            det3(c) / det3(mbb)
        })
        .collect();
    let h = 1e-5;
    let model = load(
        &text
            .replace("duration = 1.5", &format!("duration = {}", 4.0 * h))
            .replace("output_rate = 200.0", &format!("output_rate = {}", 1.0 / h))
            .replace(
                "rates = [1.5, -2.0]",
                &format!("rates = [{:e}, {:e}]", rates[0], rates[1]),
            )
            .replace(
                "velocity = [0.2, -0.1]",
                &format!("velocity = [{:e}, {:e}]", qb[0], qb[1]),
            )
            .replace("rate = 0.4", &format!("rate = {:e}", qb[2]))
            .replace("rtol = 1e-11", "rtol = 1e-14")
            .replace("atol = 1e-13", "atol = 1e-16"),
    );
    let tr = simulate(&model).unwrap().trajectory;
    assert_eq!(tr.len(), 5);
    let (drift, scale) = momentum_drift(&tr);
    assert!(scale < 1e-12 && drift < 1e-12, "zero momentum ({scale:e})");
    // ṗ_E(0) ≈ (−25 p₀ + 48 p₁ − 36 p₂ + 16 p₃ − 3 p₄)/(12h), truncation error h⁴/5·|p⁽⁵⁾|:
    // the loaded springs ring at ~70 rad/s, |p⁽⁵⁾| ~ 1e9 m/s⁵, so h = 1e-5 s leaves ~1e-11 m/s;
    // at rtol 1e-14 the positions' integration error (~1e-15 m) adds ~1e-9 m/s. Observed
    // |FD − J*θ̇| ≈ 1e-10 m/s (with h = 1e-4, 1.3e-7: the h⁴ truncation)
    let p: Vec<[f64; 2]> = (0..5)
        .map(|k| {
            let s = state_at(&model, &tr, k);
            [
                s.base_position_w[0] + s.ender_w[0],
                s.base_position_w[1] + s.ender_w[1],
            ]
        })
        .collect();
    for c in 0..2 {
        let fd = (-25.0 * p[0][c] + 48.0 * p[1][c] - 36.0 * p[2][c] + 16.0 * p[3][c]
            - 3.0 * p[4][c])
            / (12.0 * h);
        let js: f64 = (0..n).map(|j| jstar[c * n + j] * rates[j]).sum();
        assert!(
            (fd - js).abs() < 1e-6 * js.abs().max(0.1),
            "v_E[{c}]: {fd} vs J*θ̇ = {js}"
        );
    }
    // the last link's angular rate: ω + Σ θ̇
    let w_fd = col(&tr, "base_rate")[0] + rates.iter().sum::<f64>();
    let w_js: f64 = (0..n).map(|j| jstar[2 * n + j] * rates[j]).sum();
    assert!((w_fd - w_js).abs() < 1e-10, "Ω_N: {w_fd} vs {w_js}");
}
