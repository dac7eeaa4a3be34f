//! The free-floating base against Pinocchio, an independent rigid-body library.
//!
//! The reference data come from `tools/pinocchio/generate_free_base.py` (conventions and
//! provenance in `tools/pinocchio/README.md`): the base is the chain PX–PY–RZ of Pinocchio
//! joints at the base's centre of mass C_B, so its generalized coordinates are
//! (x_C, y_C, θ₀, θ); spacearm's are (x_O, y_O, θ₀, θ) with O the mount point. The two are
//! related by p_O = p_C + R(θ₀)·mount, so q̇_O = T q̇_C with T the identity but for the θ₀
//! column of the translation rows, ẑ × R(θ₀)mount, and M_C = Tᵀ M_O T. These tests need no
//! Python.

mod common;
use common::json::{f, load, matf, vecf};

use serde_json::Value;
use spacearm::free_base::{self, Attitude, FreeBase};
use spacearm::{Data, Friction, Joint, Link, Model, momentum, scenario, simulate};

/// The model of one dynamics sample: its arm, joints and free base.
fn model_of(s: &Value) -> Model {
    let n = s["n"].as_u64().unwrap() as usize;
    let links = s["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| Link {
            length: f(&l["length"]),
            com: f(&l["com"]),
            mass: f(&l["mass"]),
            inertia: f(&l["inertia"]),
        })
        .collect();
    let fr = &s["friction"];
    let col = |k: &str| vecf(&fr[k]);
    let (bv, bf1, bf2, w1, w2) = (
        col("viscous"),
        col("coulomb"),
        col("stribeck"),
        col("coulomb_sharpness"),
        col("stribeck_sharpness"),
    );
    let (k, rest) = (vecf(&s["stiffness"]), vecf(&s["rest_angle"]));
    let joints = (0..n)
        .map(|i| Joint {
            stiffness: k[i],
            rest_angle: rest[i],
            friction: Friction::StribeckTanh {
                viscous: bv[i],
                coulomb: bf1[i],
                stribeck: bf2[i],
                coulomb_sharpness: w1[i],
                stribeck_sharpness: w2[i],
            },
            drive: None,
            motor: None,
        })
        .collect();
    let b = &s["base"];
    let mount = vecf(&b["mount"]);
    let att = &b["attitude"];
    let mut m = Model::paper_arm(1.0);
    m.links = links;
    m.joints = joints;
    m.initial_angles = vec![0.0; n];
    m.initial_rates = vec![0.0; n];
    m.free_base = Some(FreeBase {
        mass: f(&b["mass"]),
        inertia: f(&b["inertia"]),
        mount: [mount[0], mount[1]],
        rate: 0.0,
        attitude: Some(Attitude {
            kp: f(&att["kp"]),
            kd: f(&att["kd"]),
            target: f(&att["target"]),
        }),
        loads: vec![],
    });
    m
}

/// |a − b| ≤ tol·max(1, |b|): relative for large values, absolute near zero.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

/// A workspace at the sample's state (O's position and velocity from Pinocchio's frame at O),
/// with its loads, after the free base's forward dynamics.
fn evaluated(model: &Model, s: &Value) -> Data {
    let n = model.n();
    let (q, v) = (vecf(&s["q"]), vecf(&s["v"]));
    let (po, vo) = (vecf(&s["origin_position"]), vecf(&s["origin_velocity"]));
    let mut d = Data::new(model);
    d.base_position_w = [po[0], po[1]];
    d.base.angle = q[2];
    d.base.velocity_w = [vo[0], vo[1]];
    d.base.rate = v[2];
    d.q.copy_from_slice(&q[3..3 + n]);
    d.v.copy_from_slice(&v[3..3 + n]);
    let (force, base_force) = (vecf(&s["force"]), vecf(&s["base_force"]));
    d.force_w = [force[0], force[1]];
    d.moment = f(&s["moment"]);
    d.base_force_w = [base_force[0], base_force[1]];
    d.base_moment = f(&s["base_moment"]);
    free_base::forward_with_loads(model, &mut d).unwrap();
    d
}

#[test]
fn free_base_dynamics_match_pinocchio_for_random_states() {
    let data = load("pinocchio_free_dynamics.json");
    let samples = data["samples"].as_array().unwrap();
    assert!(samples.len() >= 80);
    let sizes: Vec<u64> = samples.iter().map(|s| s["n"].as_u64().unwrap()).collect();
    assert!(sizes.contains(&2) && sizes.contains(&3));
    // Both sides evaluate exact formulas in double precision. Joint accelerations reach 1e5
    // rad/s² (springs stretched by up to 2π on light links) and M mixes kg and kg·m², so the
    // comparison is relative (to max(1, |x|)); 1e-9 leaves a wide margin over the rounding of
    // either side (observed ~1e-12).
    let tol = 1e-9;
    for (si, s) in samples.iter().enumerate() {
        let model = model_of(s);
        let n = model.n();
        let dim = n + 3;
        let d = evaluated(&model, s);

        // M_C = Tᵀ M_O T, T[x or y, θ₀] = (ẑ × R(θ₀) mount)_{x or y} = (ẑ × −p_CB)
        let zr = [d.free.com_w[1], -d.free.com_w[0]];
        let t = |i: usize, j: usize| -> f64 {
            match (i, j) {
                (0, 2) => zr[0],
                (1, 2) => zr[1],
                _ if i == j => 1.0,
                _ => 0.0,
            }
        };
        let mo = &d.free.mass_matrix;
        let mref = matf(&s["mass_matrix"]);
        for i in 0..dim {
            for j in 0..dim {
                let mc: f64 = (0..dim)
                    .flat_map(|a| (0..dim).map(move |b| (a, b)))
                    .map(|(a, b)| t(a, i) * mo[a * dim + b] * t(b, j))
                    .sum();
                assert!(
                    close(mc, mref[i][j], tol),
                    "sample {si}: M[{i}][{j}] {mc} vs {}",
                    mref[i][j]
                );
            }
        }

        // accelerations: α and θ̈ are the same in both coordinates; a_O from Pinocchio's frame
        let qdd = vecf(&s["qdd"]);
        assert!(close(d.base.alpha, qdd[2], tol), "sample {si}: alpha");
        for i in 0..n {
            assert!(
                close(d.a[i], qdd[3 + i], tol),
                "sample {si}: qdd[{i}] {} vs {}",
                d.a[i],
                qdd[3 + i]
            );
        }
        let ao = vecf(&s["origin_acceleration"]);
        for c in 0..2 {
            assert!(
                close(d.base.accel_w[c], ao[c], tol),
                "sample {si}: a_O[{c}] {} vs {}",
                d.base.accel_w[c],
                ao[c]
            );
        }

        // the system's momentum (body by body) and the generalized Jacobian
        let p = momentum::momentum(&model, &d);
        let pref = vecf(&s["momentum"]);
        for (c, x) in [p.linear[0], p.linear[1], p.angular]
            .into_iter()
            .enumerate()
        {
            assert!(close(x, pref[c], tol), "sample {si}: momentum[{c}]");
        }
        let mut jstar = vec![0.0; 3 * n];
        free_base::generalized_jacobian(&d, &mut jstar);
        let jref = matf(&s["generalized_jacobian"]);
        for r in 0..3 {
            for j in 0..n {
                assert!(
                    close(jstar[r * n + j], jref[r][j], tol),
                    "sample {si}: J*[{r}][{j}] {} vs {}",
                    jstar[r * n + j],
                    jref[r][j]
                );
            }
        }
        // the same through the state-by-parts API (Python's momentum and generalized_jacobian)
        let (q, v) = (vecf(&s["q"]), vecf(&s["v"]));
        let (po, vo) = (vecf(&s["origin_position"]), vecf(&s["origin_velocity"]));
        let state = momentum::SystemState {
            base_position: [po[0], po[1]],
            base_angle: q[2],
            base_velocity: [vo[0], vo[1]],
            base_rate: v[2],
            angles: q[3..].to_vec(),
            rates: v[3..].to_vec(),
            captured: false,
        };
        assert_eq!(momentum::at_state(&model, &state).unwrap(), p);
        assert_eq!(
            spacearm::momentum::generalized_jacobian_at(&model, &state).unwrap(),
            jstar
        );
        let pe = vecf(&s["ender_position"]);
        for c in 0..2 {
            assert!(close(d.base_position_w[c] + d.ender_w[c], pe[c], 1e-12));
        }
    }
}

#[test]
fn free_base_trajectories_match_pinocchio_with_scipy_dop853() {
    let data = load("pinocchio_free_trajectories.json");
    let cases = data["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4);
    let mut plastic = 0;
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let model = scenario::load_str(c["scenario_toml"].as_str().unwrap(), name).unwrap();
        assert!(model.is_free(), "{name}");
        plastic += model
            .captures
            .iter()
            .filter(|c| c.velocity.is_some())
            .count();
        let sim = simulate(&model).unwrap();
        let tr = &sim.trajectory;
        let col = |k: &str| tr.column(k).unwrap();
        let t_ref = vecf(&c["t"]);
        assert_eq!(tr.len(), t_ref.len(), "{name}: sample count");
        // Both integrate at rtol 1e-12; 1e-7 m (and rad) is the bound, far above either
        // integration error.
        let tol = 1e-7;
        let theta = matf(&c["theta"]);
        let (bx, by, ba) = (col("base_x"), col("base_y"), col("base_angle"));
        let (rx, ry, ra) = (
            vecf(&c["base_x"]),
            vecf(&c["base_y"]),
            vecf(&c["base_angle"]),
        );
        let (ex, ey) = (vecf(&c["ender_x"]), vecf(&c["ender_y"]));
        let mut d = Data::new(&model);
        let mut worst = 0.0f64;
        for k in 0..t_ref.len() {
            assert_eq!(col("t")[k], t_ref[k], "{name}: time grid");
            for i in 0..model.n() {
                let th = col(&format!("theta{}", i + 1))[k];
                worst = worst.max((th - theta[k][i]).abs());
                d.q[i] = th;
            }
            worst = worst
                .max((bx[k] - rx[k]).abs())
                .max((by[k] - ry[k]).abs())
                .max((ba[k] - ra[k]).abs());
            // the ender in the world, from the simulated base and joint angles
            d.base.angle = ba[k];
            spacearm::dynamics::kinematics(&model, &mut d);
            worst = worst
                .max((bx[k] + d.ender_w[0] - ex[k]).abs())
                .max((by[k] + d.ender_w[1] - ey[k]).abs());
        }
        assert!(worst < tol, "{name}: worst error {worst:e} (m or rad)");
        // the momentum columns against Pinocchio's centroidal momentum
        for (ours, theirs) in [
            ("momentum_x", "momentum_x"),
            ("momentum_y", "momentum_y"),
            ("angular_momentum", "angular_momentum"),
        ] {
            let (a, b) = (col(ours), vecf(&c[theirs]));
            let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            let err = a
                .iter()
                .zip(&b)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(err < 1e-7 * scale, "{name}: {ours} off by {err:e}");
        }
    }
    assert!(plastic >= 2, "the reference covers plastic captures");
}
