//! The nine deterministic cases of Table 2 behave as the mechanics says they must.
//! Numbers quoted in docs/model.md are the ones asserted here.

use spacearm::{Model, scenario, simulate};

fn case(name: &str) -> Model {
    let path = format!(
        "{}/../../scenarios/paper/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    scenario::load_str(&std::fs::read_to_string(&path).unwrap(), &path).unwrap()
}

fn tail(col: &[f64], n: usize) -> &[f64] {
    &col[col.len() - n..]
}

#[test]
fn excitation_1_cases_settle_at_zero() {
    // a constant base velocity has no inertial effect: the springs bring the ender back to zero
    for imp in ["I1", "I2", "I3"] {
        let s = simulate(&case(&format!("E1-{imp}"))).unwrap();
        for c in ["ender_dx", "ender_dy"] {
            let last = tail(s.trajectory.column(c).unwrap(), 1000);
            let worst = last.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            assert!(
                worst < 1e-5,
                "E1-{imp} {c}: |{c}| = {worst:e} m over the last second"
            );
        }
    }
}

/// Static equilibrium of the 2R arm (plus a point target at the ender) in the uniform inertial
/// field of a base accelerating at `a`: the minimum of
/// U(θ) = Σ_k m_k a·p_k(θ) + ½ Σ k_i θ_i², found by Newton's method on a finite-difference
/// gradient — independent of the simulator's recursions. Returns dy (m).
fn static_dy(a: [f64; 2], target_mass: f64) -> f64 {
    let (l, c, m, k) = (0.15, 0.075, 2.0, 250.0);
    let u = |t: [f64; 2]| {
        let (p1, p12) = (t[0], t[0] + t[1]);
        let com1 = [c * p1.cos(), c * p1.sin()];
        let j2 = [l * p1.cos(), l * p1.sin()];
        let com2 = [j2[0] + c * p12.cos(), j2[1] + c * p12.sin()];
        let end = [j2[0] + l * p12.cos(), j2[1] + l * p12.sin()];
        let dot = |p: [f64; 2]| a[0] * p[0] + a[1] * p[1];
        m * dot(com1)
            + m * dot(com2)
            + target_mass * dot(end)
            + 0.5 * k * (t[0] * t[0] + t[1] * t[1])
    };
    let h = 1e-5;
    let grad = |t: [f64; 2]| {
        let g = |i: usize| {
            let (mut p, mut q) = (t, t);
            p[i] += h;
            q[i] -= h;
            (u(p) - u(q)) / (2.0 * h)
        };
        [g(0), g(1)]
    };
    let mut t = [0.0, 0.0];
    for _ in 0..30 {
        let g0 = grad(t);
        let col = |i: usize| {
            let mut p = t;
            p[i] += h;
            let g = grad(p);
            [(g[0] - g0[0]) / h, (g[1] - g0[1]) / h]
        };
        let (c0, c1) = (col(0), col(1));
        let det = c0[0] * c1[1] - c1[0] * c0[1];
        t[0] -= (c1[1] * g0[0] - c1[0] * g0[1]) / det;
        t[1] -= (-c0[1] * g0[0] + c0[0] * g0[1]) / det;
    }
    l * t[0].sin() + l * (t[0] + t[1]).sin()
}

#[test]
fn excitation_2_settles_at_the_static_deflection() {
    // Under a = (5, −5) m/s² the inertial force −m a pushes the arm up (+y) and back (−x).
    // Linear estimate about θ = 0 for the bare arm: K θ = (3, 0.75) N·m → dy ≈ 4.05 mm; with the
    // 1 kg target: (4.5, 1.5) N·m → ≈ 6.3 mm; the −x force adds a geometric softening of ~2 %.
    for (imp, target, linear_mm) in [("I1", 0.0, 4.05), ("I2", 0.0, 4.05), ("I3", 1.0, 6.3)] {
        let s = simulate(&case(&format!("E2-{imp}"))).unwrap();
        let y = tail(s.trajectory.column("ender_dy").unwrap(), 500);
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        let spread = y.iter().fold(0.0f64, |a, x| a.max((x - mean).abs()));
        let exact = static_dy([5.0, -5.0], target);
        // FD Newton is good to ~1e-9 m; the run has settled to well below that after 8 s
        assert!(
            (mean - exact).abs() < 1e-8,
            "E2-{imp}: {mean} m vs static {exact} m"
        );
        assert!(spread < 1e-8, "E2-{imp}: not settled, spread {spread:e} m");
        assert!(
            (exact * 1e3 - linear_mm).abs() < 0.03 * linear_mm,
            "E2-{imp}: {} mm",
            exact * 1e3
        );
    }
}

#[test]
fn excitation_3_becomes_periodic_with_the_base_period() {
    for imp in ["I1", "I2", "I3"] {
        let s = simulate(&case(&format!("E3-{imp}"))).unwrap();
        let y = s.trajectory.column("ender_dy").unwrap();
        let n = y.len();
        let amp = tail(y, 1000).iter().fold(0.0f64, |a, x| a.max(x.abs()));
        // one period is 1000 samples; the transient decays as e^{−ζωt}, gone after 8 s
        let worst = (n - 1000..n).fold(0.0f64, |a, k| a.max((y[k] - y[k - 1000]).abs()));
        assert!(
            amp > 1e-4,
            "E3-{imp}: the base rotation drives the arm ({amp} m)"
        );
        assert!(
            worst < 1e-3 * amp,
            "E3-{imp}: not periodic: {worst:e} vs amplitude {amp:e}"
        );
    }
}

#[test]
fn random_excitations_shake_the_ender_by_about_5_mm() {
    // §3.4.4–5: after the transient, the ender_dy of Excitations 4 and 5 "oscillate in the range
    // from −5 mm to 5 mm". The paper gives the disturbances' shapes but not their levels; the
    // scenario files choose the rms to match (their comments quote the measured ranges). This
    // documents the choice: the largest |dy| over the last 4 s is within a factor 2 of 5 mm, and
    // at least twice what Excitation 3 alone leaves (±0.9 mm, ±1.4 mm with the target), so the
    // disturbance, not the periodic base rotation, sets it.
    for exc in ["E4", "E5"] {
        for imp in ["I1", "I2", "I3"] {
            let name = format!("{exc}-{imp}");
            let m = case(&name);
            assert_eq!(m.base.disturbances.len(), 1, "{name}");
            let late = |m: &Model| {
                let s = simulate(m).unwrap();
                tail(s.trajectory.column("ender_dy").unwrap(), 4000)
                    .iter()
                    .fold(0.0f64, |a, x| a.max(x.abs()))
            };
            let peak = late(&m);
            assert!(
                (2.5e-3..=10e-3).contains(&peak),
                "{name}: late max |dy| = {} mm",
                peak * 1e3
            );
            let periodic = late(&case(&format!("E3-{imp}")));
            assert!(
                peak > 2.0 * periodic,
                "{name}: {} mm vs Excitation 3 alone {} mm",
                peak * 1e3,
                periodic * 1e3
            );
        }
    }
}
