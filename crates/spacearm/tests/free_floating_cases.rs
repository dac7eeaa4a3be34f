//! `scenarios/free-floating/`: the paper's 15 cases on a free-floating spacecraft. Each file
//! claims (in its comments, and `tools/free_floating/make_cases.py` says why) that it keeps
//! the paper's arm and impact and replaces the prescribed base motion by the forces that would
//! give the rigid system (arm locked at rest) that motion. These tests check every claim
//! against the paper's file, with the rigid system's mass, centre of mass and inertia computed
//! here from the model, and that the excitation does what it says when the arm is rigid.

use spacearm::disturbance::{Channel, Spectrum};
use spacearm::{Model, scenario, simulate};

fn case(dir: &str, name: &str) -> Model {
    let path = format!(
        "{}/../../scenarios/{dir}/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    scenario::load_str(&std::fs::read_to_string(&path).unwrap(), &path).unwrap()
}

fn names() -> Vec<String> {
    (1..=5)
        .flat_map(|e| (1..=3).map(move |i| format!("E{e}-I{i}")))
        .collect()
}

/// Mass, centre of mass (relative to O, world = base frame at rest) and inertia about it of the
/// spacecraft with the arm at its rest angles, plus `targets` captured targets.
fn rigid(m: &Model, targets: usize) -> (f64, [f64; 2], f64) {
    let fb = m.free_base.as_ref().unwrap();
    let mut bodies = vec![(fb.mass, fb.com_from_origin(0.0), fb.inertia)];
    let mut links = m.links.clone();
    for c in &m.captures[..targets] {
        let last = links.len() - 1;
        links[last] = spacearm::dynamics::attach(&links[last], c);
    }
    let (mut o, mut phi) = ([0.0f64; 2], 0.0);
    for (l, j) in links.iter().zip(&m.joints) {
        phi += j.rest_angle;
        let e = [phi.cos(), phi.sin()];
        bodies.push((
            l.mass,
            [o[0] + l.com * e[0], o[1] + l.com * e[1]],
            l.inertia,
        ));
        o = [o[0] + l.length * e[0], o[1] + l.length * e[1]];
    }
    let mass: f64 = bodies.iter().map(|b| b.0).sum();
    let c = [0, 1].map(|k| bodies.iter().map(|b| b.0 * b.1[k]).sum::<f64>() / mass);
    let inertia = bodies
        .iter()
        .map(|b| b.2 + b.0 * ((b.1[0] - c[0]).powi(2) + (b.1[1] - c[1]).powi(2)))
        .sum();
    (mass, c, inertia)
}

fn near(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-12)
}

#[test]
fn free_floating_cases_are_the_papers_cases_on_the_documented_spacecraft() {
    for name in names() {
        let (paper, free) = (case("paper", &name), case("free-floating", &name));
        let fb = free.free_base.as_ref().expect(&name);
        // the spacecraft of the comments: 180 kg, a uniform 0.965 × 0.711 m box, mount at a face
        let box_inertia = 180.0 * (0.9652f64.powi(2) + 0.7112f64.powi(2)) / 12.0;
        assert_eq!((fb.mass, fb.mount), (180.0, [0.4826, 0.0]), "{name}");
        assert!(
            near(fb.inertia, box_inertia, 1e-3),
            "{name}: {}",
            fb.inertia
        );
        // the paper's arm, joints, impact and run
        assert_eq!(free.name, paper.name);
        assert_eq!(
            (free.duration, free.output_rate),
            (paper.duration, paper.output_rate)
        );
        assert_eq!(
            (&free.links, &free.joints),
            (&paper.links, &paper.joints),
            "{name}"
        );
        assert_eq!(free.initial_angles, paper.initial_angles, "{name}");
        assert_eq!(free.initial_rates, paper.initial_rates, "{name}");
        assert_eq!(
            (&free.loads, &free.captures),
            (&paper.loads, &paper.captures),
            "{name}"
        );

        let (_, c0, i0) = rigid(&free, 0);
        let exc = &name[..2];
        let pb = &paper.base;
        match exc {
            "E1" => {
                // coasting at the paper's velocity, nothing acting
                assert_eq!(free.base.velocity, pb.velocity, "{name}");
                assert!(fb.attitude.is_none() && fb.loads.is_empty() && fb.rate == 0.0);
            }
            "E2" => {
                // thrust m_sys·a through the system's centre of mass, for the whole run, per
                // segment between captures (the target joins m_sys)
                assert!(fb.attitude.is_none() && fb.rate == 0.0);
                let mut end = 0.0;
                for (k, p) in fb.loads.iter().enumerate() {
                    assert_eq!(p.start, end, "{name}: thrust without a gap");
                    end = p.end();
                    let (m, c, _) = rigid(&free, k);
                    for i in 0..2 {
                        assert!(near(p.force[i], m * pb.acceleration[i], 1e-9), "{name}");
                    }
                    // the moment of the force at C_B about c, cancelled
                    let lever = [-0.4826 - c[0], -c[1]];
                    let torque = lever[0] * p.force[1] - lever[1] * p.force[0] + p.moment;
                    assert!(torque.abs() < 1e-6, "{name}: net torque {torque}");
                }
                assert!(
                    near(end, free.duration, 1e-12),
                    "{name}: thrust till the end"
                );
                assert_eq!(fb.loads.len(), 1 + free.captures.len());
            }
            _ => {
                // the 1 Hz loop rings as ω = A cos(2πft): kp = I_sys (2πf)², kd = 0, ω(0) = A,
                // and O moves with the rigid rotation about the system's centre (P = 0)
                let rot = pb.rotation.unwrap();
                let a = fb.attitude.expect(&name);
                let w0 = 2.0 * std::f64::consts::PI * rot.frequency;
                assert!(
                    near(a.kp, i0 * w0 * w0, 1e-6),
                    "{name}: kp {} vs {}",
                    a.kp,
                    i0 * w0 * w0
                );
                assert_eq!((a.kd, a.target, fb.rate), (0.0, 0.0, rot.rate_amplitude));
                let v = [-fb.rate * -c0[1], fb.rate * -c0[0]];
                assert!(near(free.base.velocity[1], v[1], 1e-12) && free.base.velocity[0] == v[0]);
            }
        }
        // E4/E5: a torque with the PSD of I_sys δω̇ of the paper's rate noise
        assert_eq!(
            free.base.disturbances.len(),
            pb.disturbances.len(),
            "{name}"
        );
        for (t, r) in free.base.disturbances.iter().zip(&pb.disturbances) {
            assert_eq!(
                (t.channel(), r.channel()),
                (Channel::Torque, Channel::RotationRate)
            );
            assert_eq!(t.seed(), r.seed());
            let Spectrum::Table { frequencies, psd } = t.spectrum() else {
                panic!("{name}: a table");
            };
            let rms = r.rms().unwrap();
            let (lo, hi) = r.spectrum().support();
            // the paper's S_ω, rescaled to its rms over its support (trapezoid on the table)
            let shape: Vec<f64> = frequencies.iter().map(|&f| r.spectrum().shape(f)).collect();
            let area: f64 = (1..shape.len())
                .map(|k| 0.5 * (shape[k] + shape[k - 1]) * (frequencies[k] - frequencies[k - 1]))
                .sum();
            assert!(near(frequencies[0], lo, 1e-9) && near(*frequencies.last().unwrap(), hi, 1e-9));
            for ((&f, &s), &sh) in frequencies.iter().zip(psd).zip(&shape) {
                let want = (2.0 * std::f64::consts::PI * f * i0).powi(2) * sh * rms * rms / area;
                assert!(
                    (s - want).abs() <= 1e-3 * want + 1e-9,
                    "{name}: S_tau({f}) = {s} vs {want}"
                );
            }
        }
    }
}

#[test]
fn the_rigid_spacecraft_moves_as_the_papers_base() {
    // with the joints made very stiff (the rigid system), E2's thrust gives O the paper's
    // velocity a·t and no rotation, and E3's loop gives the paper's rate ω = A cos(2πft)
    for name in ["E2-I1", "E3-I1"] {
        let mut m = case("free-floating", name);
        for j in &mut m.joints {
            j.stiffness = 1e7;
        }
        m.initial_rates = vec![0.0; m.n()];
        m.duration = 2.0;
        let paper = case("paper", name);
        let tr = simulate(&m).unwrap().trajectory;
        let col = |c: &str| tr.column(c).unwrap();
        let t = col("t");
        for k in (0..tr.len()).step_by(97) {
            let want = paper.base.state(t[k]);
            if name == "E2-I1" {
                // (the stiff joints ring at ~1e4 rad/s after the thrust starts, so O's
                // acceleration carries a ~0.1 m/s² ripple; its velocity does not)
                for (c, i) in [("base_vx", 0), ("base_vy", 1)] {
                    let v = col(c)[k];
                    assert!(
                        (v - want.velocity_w[i]).abs() < 1e-4,
                        "{name} {c} at {}",
                        t[k]
                    );
                }
                assert!(col("base_angle")[k].abs() < 1e-6, "{name} angle");
            } else {
                assert!(
                    (col("base_rate")[k] - want.rate).abs() < 1e-4,
                    "{name} rate at {}",
                    t[k]
                );
                assert!(
                    (col("base_angle")[k] - want.angle).abs() < 1e-4,
                    "{name} angle"
                );
            }
        }
    }
}
