//! The inputs that move the arm against Pinocchio: joint drives (PD on a constant target or a
//! quintic profile, saturated or not; torque tables), a measured base motion (SciPy's
//! not-a-knot `CubicSpline`), half-sine and tabulated ender loads and half-sine thrusters, on
//! the prescribed and the free base.
//!
//! The reference data come from `tools/pinocchio/generate_inputs.py` (conventions in
//! `tools/pinocchio/README.md`), which writes each input law from the scenario format and lets
//! Pinocchio compute the rigid-body dynamics. Every sample and case carries its scenario text and
//! its table files, read here through `load_str_with`, so the file reader is part of what is
//! tested. These tests need no Python.

mod common;
use common::json::{f, load, matf, vecf};

use serde_json::Value;
use spacearm::scenario::{TableFile, load_str_with};
use spacearm::{Data, Model, free_base, simulate};

/// The model of a sample or case: its scenario text, its table files from the JSON (named as
/// the scenario names them, as if they lay beside it).
fn model_of(c: &Value, name: &str) -> Model {
    let tables = c["tables"].as_object().unwrap();
    let text = c["scenario_toml"].as_str().unwrap();
    load_str_with(text, &format!("{name}.toml"), &mut |file| {
        let t = tables.get(file).ok_or(format!("no table {file}"))?;
        Ok(TableFile {
            path: file.to_string(),
            text: t.as_str().unwrap().to_string(),
        })
    })
    .unwrap_or_else(|e| panic!("{name}: {e}\n{text}"))
}

/// The largest error of a comparison, |a − b|/max(1, |b|) (relative for large values, absolute
/// near zero), and where it was.
#[derive(Debug, Default)]
struct Worst {
    error: f64,
    what: String,
}

impl Worst {
    fn add(&mut self, what: &dyn Fn() -> String, ours: &[f64], theirs: &[f64]) {
        assert_eq!(ours.len(), theirs.len(), "{}: length", what());
        for (i, (a, b)) in ours.iter().zip(theirs).enumerate() {
            let e = (a - b).abs() / b.abs().max(1.0);
            // NaN counts as the worst
            if e.is_nan() || e > self.error {
                self.error = e;
                self.what = format!("{}[{i}]: {a} vs {b}", what());
            }
        }
    }

    /// As [`Worst::add`], relative to the largest |value| of `theirs` (at least 1): for columns
    /// computed from the state, whose error is the state's amplified by the dynamics.
    fn add_scaled(&mut self, what: &dyn Fn() -> String, ours: &[f64], theirs: &[f64]) {
        let scale = theirs.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        let ours: Vec<f64> = ours.iter().map(|x| x / scale).collect();
        let theirs: Vec<f64> = theirs.iter().map(|x| x / scale).collect();
        self.add(what, &ours, &theirs);
    }

    fn merge(&mut self, other: Worst) {
        if other.error.is_nan() || other.error > self.error {
            *self = other;
        }
    }
}

/// One prescribed-base sample: the base state, ender load, drive torques and θ̈ at time t.
fn compare_prescribed(s: &Value, model: &Model, name: &str) -> Worst {
    let mut d = Data::new(model);
    d.t = f(&s["t"]);
    d.q = vecf(&s["q"]);
    d.v = vecf(&s["v"]);
    set_joint_states(s, &mut d);
    spacearm::forward(model, &mut d).unwrap();
    let b = &s["base_state"];
    let mut w = Worst::default();
    let base = [d.base.angle, d.base.rate, d.base.alpha];
    let want = [f(&b["angle"]), f(&b["rate"]), f(&b["alpha"])];
    w.add(&|| format!("{name}: θ₀, ω, α"), &base, &want);
    w.add(
        &|| format!("{name}: a_W"),
        &d.base.accel_w,
        &vecf(&b["acceleration"]),
    );
    w.add(
        &|| format!("{name}: v_W"),
        &d.base.velocity_w,
        &vecf(&b["velocity"]),
    );
    w.add(&|| format!("{name}: F"), &d.force_w, &vecf(&s["force"]));
    w.add(&|| format!("{name}: M_z"), &[d.moment], &[f(&s["moment"])]);
    w.add(
        &|| format!("{name}: τ_drive"),
        &d.tau_drive,
        &vecf(&s["tau_drive"]),
    );
    w.add(&|| format!("{name}: θ̈"), &d.a, &vecf(&s["qdd"]));
    w.merge(compare_joint_states(s, &d, name));
    w
}

/// A sample's joint states, if it has them (`joint_states`: θ_m, θ̇_m, z of every joint, the
/// rest angle, 0 and 0 where a joint has no motor or no LuGre friction), into `d`.
fn set_joint_states(s: &Value, d: &mut Data) {
    if let Some(js) = s.get("joint_states") {
        d.motor_q = vecf(&js["motor_angles"]);
        d.motor_v = vecf(&js["motor_rates"]);
        d.bristle = vecf(&js["bristle"]);
    }
}

/// The joint-state outputs of a sample that has them: the drive on the motor, the motor's
/// friction, θ̈_m and ż (0 where the joint has no motor or no LuGre friction).
fn compare_joint_states(s: &Value, d: &Data, name: &str) -> Worst {
    let mut w = Worst::default();
    if s.get("joint_states").is_none() {
        return w;
    }
    // (a joint without a motor or LuGre leaves its fields at Data::new's 0, as the reference has)
    w.add(
        &|| format!("{name}: drive on the motor"),
        &d.motor_drive,
        &vecf(&s["motor_drive"]),
    );
    w.add(
        &|| format!("{name}: motor friction"),
        &d.tau_motor_friction,
        &vecf(&s["tau_motor_friction"]),
    );
    w.add(
        &|| format!("{name}: θ̈_m"),
        &d.motor_a,
        &vecf(&s["motor_qdd"]),
    );
    w.add(
        &|| format!("{name}: ż"),
        &d.bristle_dot,
        &vecf(&s["bristle_dot"]),
    );
    w
}

/// One free-base sample: loads, thrusters, drive torques, α, a_O and θ̈ at time t.
fn compare_free(s: &Value, model: &Model, name: &str) -> Worst {
    assert!(model.is_free(), "{name}");
    let n = model.n();
    let (q, v) = (vecf(&s["q"]), vecf(&s["v"]));
    let (po, vo) = (vecf(&s["origin_position"]), vecf(&s["origin_velocity"]));
    let mut d = Data::new(model);
    d.t = f(&s["t"]);
    d.base_position_w = [po[0], po[1]];
    d.base.angle = q[2];
    d.base.velocity_w = [vo[0], vo[1]];
    d.base.rate = v[2];
    d.q.copy_from_slice(&q[3..3 + n]);
    d.v.copy_from_slice(&v[3..3 + n]);
    set_joint_states(s, &mut d);
    free_base::forward(model, &mut d).unwrap();
    let mut w = Worst::default();
    w.add(&|| format!("{name}: F"), &d.force_w, &vecf(&s["force"]));
    w.add(&|| format!("{name}: M_z"), &[d.moment], &[f(&s["moment"])]);
    w.add(
        &|| format!("{name}: F_B"),
        &d.base_force_w,
        &vecf(&s["base_force"]),
    );
    w.add(
        &|| format!("{name}: M_B"),
        &[d.base_moment],
        &[f(&s["base_moment"])],
    );
    w.add(
        &|| format!("{name}: τ_drive"),
        &d.tau_drive,
        &vecf(&s["tau_drive"]),
    );
    let qdd = vecf(&s["qdd"]);
    w.add(&|| format!("{name}: α"), &[d.base.alpha], &qdd[2..3]);
    w.add(&|| format!("{name}: θ̈"), &d.a, &qdd[3..]);
    let ao = vecf(&s["origin_acceleration"]);
    w.add(&|| format!("{name}: a_O"), &d.base.accel_w, &ao);
    w.merge(compare_joint_states(s, &d, name));
    w
}

/// Every single-instant sample of `samples` against the model `build` makes of it.
fn compare_samples(samples: &[Value], build: &dyn Fn(&Value, &str) -> Model) -> Worst {
    let mut worst = Worst::default();
    for (si, s) in samples.iter().enumerate() {
        let name = format!("sample {si} ({} base)", s["base"].as_str().unwrap());
        let model = build(s, &name);
        worst.merge(match s["base"].as_str().unwrap() {
            "prescribed" => compare_prescribed(s, &model, &name),
            _ => compare_free(s, &model, &name),
        });
    }
    worst
}

/// A trajectory case against the simulation of `model`: the state (θ, θ̇, O's position and θ₀,
/// and the ender: in the base frame on a prescribed base, in the world on a free one), and the
/// output rows' inputs and accelerations (θ̈, τ_drive, the ender load, ω, v_O) and the drives'
/// work, relative to each column's scale.
fn compare_trajectory(c: &Value, model: &Model, name: &str) -> (Worst, Worst) {
    let sim = simulate(model).unwrap();
    let tr = &sim.trajectory;
    let col = |k: &str| {
        tr.column(k)
            .unwrap_or_else(|| panic!("{name}: no column {k}"))
    };
    let t_ref = vecf(&c["t"]);
    assert_eq!(col("t"), t_ref.as_slice(), "{name}: time grid");
    let mut w = Worst::default();
    let (theta, theta_dot) = (matf(&c["theta"]), matf(&c["theta_dot"]));
    for i in 0..model.n() {
        let th_ref: Vec<f64> = theta.iter().map(|r| r[i]).collect();
        let thd_ref: Vec<f64> = theta_dot.iter().map(|r| r[i]).collect();
        w.add(
            &|| format!("{name}: theta{}", i + 1),
            col(&format!("theta{}", i + 1)),
            &th_ref,
        );
        w.add(
            &|| format!("{name}: theta{}_dot", i + 1),
            col(&format!("theta{}_dot", i + 1)),
            &thd_ref,
        );
    }
    for key in ["base_x", "base_y", "base_angle"] {
        w.add(&|| format!("{name}: {key}"), col(key), &vecf(&c[key]));
    }
    let mut ender = [vec![], vec![]];
    if model.is_free() {
        // the ender in the world, from the simulated base and joint angles
        let mut d = Data::new(model);
        for k in 0..t_ref.len() {
            for i in 0..model.n() {
                d.q[i] = col(&format!("theta{}", i + 1))[k];
            }
            d.base.angle = col("base_angle")[k];
            spacearm::dynamics::kinematics(model, &mut d);
            ender[0].push(col("base_x")[k] + d.ender_w[0]);
            ender[1].push(col("base_y")[k] + d.ender_w[1]);
        }
        w.add(
            &|| format!("{name}: ender_x"),
            &ender[0],
            &vecf(&c["ender_x"]),
        );
        w.add(
            &|| format!("{name}: ender_y"),
            &ender[1],
            &vecf(&c["ender_y"]),
        );
    } else {
        // The reference measures the ender from the straight pose (Σ l, 0); spacearm from the
        // rest pose p_E(θ_rest) (docs/model.md §2): shift the reference by the difference.
        let total: f64 = model.links.iter().map(|l| l.length).sum();
        let rest = model.rest_ender_position();
        let dx: Vec<f64> = vecf(&c["ender_dx"])
            .iter()
            .map(|x| x + total - rest[0])
            .collect();
        let dy: Vec<f64> = vecf(&c["ender_dy"]).iter().map(|y| y - rest[1]).collect();
        w.add(&|| format!("{name}: ender_dx"), col("ender_dx"), &dx);
        w.add(&|| format!("{name}: ender_dy"), col("ender_dy"), &dy);
    }
    // the joint states: motor angles and rates, bristles (cases with motors or LuGre)
    // (the group `motors` is written only with a motor, `bristles` only with LuGre)
    let text = c["scenario_toml"].as_str().unwrap();
    let motors = text.contains("[joint.motor]");
    for key in ["theta_m", "theta_m_dot", "bristle"] {
        let written = if key == "bristle" {
            text.contains("model = \"lugre\"")
        } else {
            motors
        };
        if c.get(key).is_none() || !written {
            continue;
        }
        let reference = matf(&c[key]);
        for i in 0..model.n() {
            let column = match key {
                "theta_m_dot" => format!("theta_m{}_dot", i + 1),
                _ => format!("{key}{}", i + 1),
            };
            let want: Vec<f64> = reference.iter().map(|r| r[i]).collect();
            w.add(&|| format!("{name}: {column}"), col(&column), &want);
        }
    }
    // the output rows: inputs and accelerations at each sample
    let mut rows = Worst::default();
    if let Some(reference) = c.get("tau_motor_friction").filter(|_| motors) {
        for (i, r) in (0..model.n()).map(|i| (i, matf(reference))) {
            let column = format!("tau_motor_friction{}", i + 1);
            let want: Vec<f64> = r.iter().map(|r| r[i]).collect();
            rows.add_scaled(&|| format!("{name}: {column}"), col(&column), &want);
        }
    }
    let (tau_drive, theta_ddot) = (matf(&c["tau_drive"]), matf(&c["theta_ddot"]));
    for i in 0..model.n() {
        let name_i = |k: &str| k.replace("{i}", &(i + 1).to_string());
        for (key, reference) in [("tau_drive{i}", &tau_drive), ("theta{i}_ddot", &theta_ddot)] {
            let want: Vec<f64> = reference.iter().map(|r| r[i]).collect();
            rows.add_scaled(
                &|| format!("{name}: {}", name_i(key)),
                col(&name_i(key)),
                &want,
            );
        }
    }
    for key in [
        "load_fx",
        "load_fy",
        "load_mz",
        "base_rate",
        "base_vx",
        "base_vy",
        "work_drive",
    ] {
        rows.add_scaled(&|| format!("{name}: {key}"), col(key), &vecf(&c[key]));
    }
    (w, rows)
}

/// The case with every `key = x` line of its scenario scaled to x·(1 + `rel`) (each element of
/// an array), and every value
/// but the time of its table files likewise: what a mistake of that size would look like.
fn perturbed(c: &Value, keys: &[&str], tables: bool, rel: f64) -> Value {
    let scale = |x: &str| (x.trim().parse::<f64>().unwrap() * (1.0 + rel)).to_string();
    // a number, or an array of numbers
    let value = |x: &str| match x.strip_prefix('[').and_then(|x| x.strip_suffix(']')) {
        Some(items) => format!(
            "[{}]",
            items.split(", ").map(scale).collect::<Vec<_>>().join(", ")
        ),
        None => scale(x),
    };
    let mut out = c.clone();
    let text: Vec<String> = c["scenario_toml"]
        .as_str()
        .unwrap()
        .lines()
        .map(|l| match l.split_once(" = ") {
            Some((k, x)) if keys.contains(&k) => format!("{k} = {}", value(x)),
            _ => l.to_string(),
        })
        .collect();
    out["scenario_toml"] = Value::from(text.join("\n") + "\n");
    if tables {
        for t in out["tables"].as_object_mut().unwrap().values_mut() {
            let rows: Vec<String> = t
                .as_str()
                .unwrap()
                .lines()
                .enumerate()
                .map(|(i, l)| match l.split_once(", ") {
                    // comment and header first, then rows "t, values…"
                    Some((time, rest)) if i > 1 => {
                        let vals: Vec<String> = rest.split(", ").map(scale).collect();
                        format!("{time}, {}", vals.join(", "))
                    }
                    _ => l.to_string(),
                })
                .collect();
            *t = Value::from(rows.join("\n") + "\n");
        }
    }
    out
}

#[test]
fn inputs_and_accelerations_match_pinocchio_at_single_instants() {
    let data = load("pinocchio_input_dynamics.json");
    let samples = data["samples"].as_array().unwrap();
    // The reference covers what it claims: both bases, clipped and unclipped PD drives,
    // quintic profiles, torque tables, motion tables of 2, 3 and more rows, half-sine pulses and
    // load tables.
    let text = |s: &Value| s["scenario_toml"].as_str().unwrap().to_string();
    let count = |p: &dyn Fn(&Value) -> bool| samples.iter().filter(|s| p(s)).count();
    let clipped = |s: &Value| s["saturated"].as_array().unwrap().iter().any(|x| x == true);
    let rows = |s: &Value, k: usize| {
        s["tables"]
            .get("telemetry.csv")
            .is_some_and(|t| t.as_str().unwrap().lines().count() == k + 2)
    };
    assert!(count(&|s| s["base"] == "free") >= 40);
    assert!(count(&|s| s["base"] == "prescribed") >= 40);
    assert!(count(&clipped) >= 20 && count(&|s| !clipped(s)) >= 20);
    assert!(count(&|s| text(s).contains("[joint.drive.profile]")) >= 20);
    assert!(count(&|s| text(s).contains("model = \"table\"")) >= 10);
    assert!(count(&|s| text(s).contains("shape = \"half-sine\"")) >= 20);
    assert!(count(&|s| text(s).contains("file = \"force")) >= 10);
    assert!(count(&|s| rows(s, 2)) >= 1 && count(&|s| rows(s, 3)) >= 1);
    assert!(count(&|s| rows(s, 15)) >= 1);
    // and the joint states: two-mass joints and LuGre on both bases, a drive on a motor
    let states = |s: &Value| s.get("joint_states").is_some();
    for base in ["prescribed", "free"] {
        assert!(
            count(&|s| states(s) && s["base"] == base && text(s).contains("[joint.motor]")) >= 15
        );
        assert!(count(&|s| states(s) && s["base"] == base && text(s).contains("\"lugre\"")) >= 8);
    }
    assert!(count(&|s| states(s) && vecf(&s["motor_drive"]).iter().any(|&x| x != 0.0)) >= 15);
    // Both sides evaluate exact formulas in double precision; θ̈ reaches 1e4–1e5 rad/s² and the
    // spline's second derivative differs from SciPy's by rounding of its slopes (~1e-12 of its
    // scale), so 1e-9 relative leaves a wide margin.
    let tol = 1e-9;
    let worst = compare_samples(samples, &model_of);
    eprintln!("worst error {:.1e} ({})", worst.error, worst.what);
    assert!(
        worst.error < tol,
        "worst error {:e}: {}",
        worst.error,
        worst.what
    );
}

/// 1e-9 relative in accelerations sees a mistake of 1e-6 in a gain or in a table's values.
#[test]
fn single_instants_see_a_mistake_of_one_in_a_million() {
    let data = load("pinocchio_input_dynamics.json");
    let samples = data["samples"].as_array().unwrap();
    for (keys, tables) in [
        (&["kp"][..], false),
        (&["kd"][..], false),
        (&["max_torque"][..], false),
        (&[][..], true),
    ] {
        let worst = compare_samples(samples, &|s, name| {
            model_of(&perturbed(s, keys, tables, 1e-6), name)
        });
        eprintln!("{keys:?} tables {tables}: {:.1e}", worst.error);
        assert!(
            worst.error > 1e-8,
            "{keys:?}, tables {tables}: {:e}",
            worst.error
        );
    }
}

#[test]
fn input_trajectories_match_pinocchio_with_scipy_dop853() {
    let data = load("pinocchio_input_trajectories.json");
    let cases = data["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 13);
    // two-mass joints on both bases, LuGre friction
    let text = |c: &Value| c["scenario_toml"].as_str().unwrap().to_string();
    let count = |p: &dyn Fn(&str) -> bool| cases.iter().filter(|c| p(&text(c))).count();
    assert_eq!(
        count(&|t| t.contains("[joint.motor]") && !t.contains("free = true")),
        1
    );
    assert_eq!(
        count(&|t| t.contains("[joint.motor]") && t.contains("free = true")),
        1
    );
    assert_eq!(count(&|t| t.contains("model = \"lugre\"")), 1);
    // Both integrate at rtol 1e-12; 1e-7 (m, rad, and relative to max(1, |θ̇|) for rates) is the
    // issue's bound, far above either integration error.
    let tol = 1e-7;
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let (worst, rows) = compare_trajectory(c, &model_of(c, name), name);
        eprintln!("{name}: worst error {:.1e} ({})", worst.error, worst.what);
        eprintln!("{name}: rows {:.1e} ({})", rows.error, rows.what);
        assert!(
            worst.error < tol,
            "worst error {:e}: {}",
            worst.error,
            worst.what
        );
        // LuGre's rows (θ̈, through σ₀z + σ₁ż) are the states' errors amplified by about
        // σ₀/M ~ 1e4 (ż = v − σ₀|v|z/g): states at 2e-9 give θ̈ at ~5e-7 of its scale.
        let rows_tol = if name.starts_with("lugre") { 1e-5 } else { tol };
        assert!(
            rows.error < rows_tol,
            "worst error {:e}: {}",
            rows.error,
            rows.what
        );
    }
}

/// 1e-7 in trajectories sees a mistake of 1e-6 in the gains or the tables of each case.
#[test]
fn trajectories_see_a_mistake_of_one_in_a_million() {
    let data = load("pinocchio_input_trajectories.json");
    for c in data["cases"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let wrong = perturbed(
            c,
            &["kp", "kd", "max_torque", "torques", "force"],
            true,
            1e-6,
        );
        let (worst, _) = compare_trajectory(c, &model_of(&wrong, name), name);
        eprintln!("{name}: {:.1e} ({})", worst.error, worst.what);
        assert!(worst.error > 1e-7, "{name}: {:e}", worst.error);
    }
}

/// The case with the `key = x` lines of the tables `[section]` scaled to x·(1 + `rel`).
fn perturbed_in(c: &Value, section: &str, key: &str, rel: f64) -> Value {
    let mut out = c.clone();
    let mut inside = false;
    let text: Vec<String> = c["scenario_toml"]
        .as_str()
        .unwrap()
        .lines()
        .map(|l| {
            if l.starts_with('[') {
                inside = l == format!("[{section}]");
            }
            match l.split_once(" = ") {
                Some((k, x)) if inside && k == key => {
                    format!("{k} = {}", x.parse::<f64>().unwrap() * (1.0 + rel))
                }
                _ => l.to_string(),
            }
        })
        .collect();
    assert_ne!(text.join("\n") + "\n", c["scenario_toml"].as_str().unwrap());
    out["scenario_toml"] = Value::from(text.join("\n") + "\n");
    out
}

/// 1e-9 at single instants sees a mistake of 1e-6 in J_m, in the motor's friction and in
/// LuGre's σ₀, σ₁ and F_s.
#[test]
fn joint_state_instants_see_a_mistake_of_one_in_a_million() {
    let data = load("pinocchio_input_dynamics.json");
    let samples: Vec<Value> = data["samples"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s.get("joint_states").is_some())
        .cloned()
        .collect();
    for (section, key, marker) in [
        ("joint.motor", "inertia", "[joint.motor]"),
        ("joint.motor.friction", "viscous", "[joint.motor]"),
        ("joint.friction", "sigma0", "\"lugre\""),
        ("joint.friction", "sigma1", "\"lugre\""),
        ("joint.friction", "static_friction", "\"lugre\""),
    ] {
        let with: Vec<Value> = samples
            .iter()
            .filter(|s| s["scenario_toml"].as_str().unwrap().contains(marker))
            .cloned()
            .collect();
        let worst = compare_samples(&with, &|s, name| {
            model_of(&perturbed_in(s, section, key, 1e-6), name)
        });
        eprintln!("{section}.{key}: {:.1e} ({})", worst.error, worst.what);
        assert!(worst.error > 1e-8, "{section}.{key}: {:e}", worst.error);
    }
}

/// 1e-7 in trajectories sees a mistake of 1e-6 in the motors' inertia J_m and in LuGre's σ₀,
/// σ₁ and F_s.
#[test]
fn joint_state_trajectories_see_a_mistake_of_one_in_a_million() {
    let data = load("pinocchio_input_trajectories.json");
    let cases = data["cases"].as_array().unwrap();
    let mut checked = 0;
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let text = c["scenario_toml"].as_str().unwrap();
        let mut edits = vec![];
        if text.contains("[joint.motor]") {
            edits.push(("joint.motor", "inertia"));
        }
        if text.contains("model = \"lugre\"") {
            edits.extend([
                ("joint.friction", "sigma0"),
                ("joint.friction", "sigma1"),
                ("joint.friction", "static_friction"),
            ]);
        }
        for (section, key) in edits {
            let wrong = perturbed_in(c, section, key, 1e-6);
            let (worst, _) = compare_trajectory(c, &model_of(&wrong, name), name);
            eprintln!(
                "{name} {section}.{key}: {:.1e} ({})",
                worst.error, worst.what
            );
            assert!(
                worst.error > 1e-7,
                "{name} {section}.{key}: {:e}",
                worst.error
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 5);
}

/// The cases' scenarios and table files written to a folder and read by `spacearm::load` (the
/// tables found beside the scenario, as the CLI reads them) give the models tested above.
#[test]
fn the_reference_scenarios_read_from_files_give_the_same_models() {
    let data = load("pinocchio_input_trajectories.json");
    let dir =
        std::env::temp_dir().join(format!("spacearm-pinocchio-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for c in data["cases"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let case_dir = dir.join(name);
        std::fs::create_dir_all(&case_dir).unwrap();
        for (file, text) in c["tables"].as_object().unwrap() {
            std::fs::write(case_dir.join(file), text.as_str().unwrap()).unwrap();
        }
        let path = case_dir.join(format!("{name}.toml"));
        std::fs::write(&path, c["scenario_toml"].as_str().unwrap()).unwrap();
        let from_files = spacearm::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(from_files, model_of(c, name), "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
