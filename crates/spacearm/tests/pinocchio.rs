//! Agreement with Pinocchio, an independent rigid-body library.
//!
//! The reference data come from `tools/pinocchio/generate_reference.py` (see its README for the
//! conventions and provenance); these tests need no Python.

mod common;
use common::json::{load, vecf};

use serde_json::Value;
use spacearm::{BaseState, Data, Friction, Joint, Link, Model, dynamics, scenario, simulate};

fn model_of(s: &Value) -> Model {
    let n = s["n"].as_u64().unwrap() as usize;
    let links: Vec<Link> = s["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| Link {
            length: l["length"].as_f64().unwrap(),
            com: l["com"].as_f64().unwrap(),
            mass: l["mass"].as_f64().unwrap(),
            inertia: l["inertia"].as_f64().unwrap(),
        })
        .collect();
    let f = &s["friction"];
    let (bv, bf1, bf2, w1, w2) = (
        vecf(&f["viscous"]),
        vecf(&f["coulomb"]),
        vecf(&f["stribeck"]),
        vecf(&f["coulomb_sharpness"]),
        vecf(&f["stribeck_sharpness"]),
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
        .collect::<Vec<_>>();
    Model::builder(1.0, 1000.0)
        .arm(&links, &joints)
        .build()
        .unwrap()
}

/// |a − b| ≤ tol·max(1, |b|): relative for large values, absolute near zero.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

#[test]
fn forward_dynamics_matches_pinocchio_for_random_states() {
    let data = load("pinocchio_dynamics.json");
    let samples = data["samples"].as_array().unwrap();
    assert!(samples.len() >= 80);
    // Tolerance: both sides are exact formulas evaluated in double precision; qdd reaches 1e5
    // rad/s² with M's condition number up to ~1e3, so 1e-9 relative leaves a wide margin.
    let tol = 1e-9;
    for (si, s) in samples.iter().enumerate() {
        let model = model_of(s);
        let n = model.n();
        let mut d = Data::new(&model);
        let b = &s["base"];
        let acc = vecf(&b["acceleration"]);
        d.base = BaseState {
            angle: b["angle"].as_f64().unwrap(),
            rate: b["rate"].as_f64().unwrap(),
            alpha: b["alpha"].as_f64().unwrap(),
            accel_w: [acc[0], acc[1]],
            velocity_w: [0.0; 2],
        };
        let force = vecf(&s["force"]);
        d.force_w = [force[0], force[1]];
        d.moment = s["moment"].as_f64().unwrap();
        d.q = vecf(&s["q"]);
        d.v = vecf(&s["v"]);
        dynamics::forward_with_base(&model, &mut d).unwrap();

        let mref: Vec<Vec<f64>> = s["mass_matrix"]
            .as_array()
            .unwrap()
            .iter()
            .map(vecf)
            .collect();
        let (bias, bias0, tl, qdd) = (
            vecf(&s["bias"]),
            vecf(&s["bias_fixed_base"]),
            vecf(&s["tau_load"]),
            vecf(&s["qdd"]),
        );
        for i in 0..n {
            for j in 0..n {
                assert!(
                    close(d.mass_matrix[i * n + j], mref[i][j], tol),
                    "sample {si} M[{i}][{j}]"
                );
            }
            let ours = -(d.tau_coriolis[i] + d.tau_base[i]);
            assert!(
                close(ours, bias[i], tol),
                "sample {si} bias[{i}]: {ours} vs {}",
                bias[i]
            );
            assert!(
                close(-d.tau_coriolis[i], bias0[i], tol),
                "sample {si} fixed-base bias[{i}]"
            );
            assert!(
                close(d.tau_load[i], tl[i], tol),
                "sample {si} tau_load[{i}]"
            );
            assert!(
                close(d.a[i], qdd[i], tol),
                "sample {si} qdd[{i}]: {} vs {}",
                d.a[i],
                qdd[i]
            );
        }
        let total: f64 = model.links.iter().map(|l| l.length).sum();
        assert!(close(
            d.ender_b[0] - total,
            s["ender_dx"].as_f64().unwrap(),
            1e-12
        ));
        assert!(close(d.ender_b[1], s["ender_dy"].as_f64().unwrap(), 1e-12));
    }
}

#[test]
fn trajectories_match_pinocchio_with_scipy_dop853() {
    let data = load("pinocchio_trajectories.json");
    let cases = data["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let model = scenario::load_str(c["scenario_toml"].as_str().unwrap(), name).unwrap();
        let sim = simulate(&model).unwrap();
        let tr = &sim.trajectory;
        let t_ref = vecf(&c["t"]);
        assert_eq!(tr.len(), t_ref.len(), "{name}: sample count");
        let (dx, dy) = (vecf(&c["ender_dx"]), vecf(&c["ender_dy"]));
        let (ox, oy, ot) = (
            tr.column("ender_dx").unwrap(),
            tr.column("ender_dy").unwrap(),
            tr.column("t").unwrap(),
        );
        // The reference measures the ender from the straight pose (Σ l, 0); spacearm from the
        // rest pose p_E(θ_rest) (docs/model.md §2): shift the reference by the difference.
        let total: f64 = model.links.iter().map(|l| l.length).sum();
        let rest = model.rest_ender_position();
        let shift = [total - rest[0], -rest[1]];
        // Both integrate at rtol 1e-12; 1e-7 m is the bound, far above either error.
        let mut worst = 0.0f64;
        for k in 0..t_ref.len() {
            assert_eq!(ot[k], t_ref[k], "{name}: time grid");
            worst = worst
                .max((ox[k] - (dx[k] + shift[0])).abs())
                .max((oy[k] - (dy[k] + shift[1])).abs());
        }
        assert!(worst < 1e-7, "{name}: worst ender error {worst:e} m");
        let theta: Vec<Vec<f64>> = c["theta"].as_array().unwrap().iter().map(vecf).collect();
        for i in 0..model.n() {
            let col = tr.column(&format!("theta{}", i + 1)).unwrap();
            for k in 0..t_ref.len() {
                assert!(
                    (col[k] - theta[k][i]).abs() < 1e-7,
                    "{name}: theta{} at t = {}",
                    i + 1,
                    ot[k]
                );
            }
        }
    }
}
