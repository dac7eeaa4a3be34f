//! spacearm's DOP853 (`spacearm::dop853`): accuracy of the dense output against exact
//! solutions and a tighter run, convergence order with a fixed step, and its failures as
//! `SimError`s.
//!
//! The regression behind these tests: the DOP853 of the `differential-equations` crate (0.7.0)
//! nests s and 1 − s the wrong way round in the higher-order terms of its dense output, so its
//! samples between steps were 1e3–1e4 times less accurate than its steps.

use std::f64::consts::PI;
use std::ops::ControlFlow;

use spacearm::dop853::{Dop853, Settings, Step};
use spacearm::{Friction, Joint, Model, Output, SimError, SimOptions, simulate_with};

/// Largest errors of one run against the exact solution, per component.
struct Errors<const M: usize> {
    /// Over the output samples (dense output inside steps).
    samples: [f64; M],
    /// Over the end points of all accepted steps.
    step_ends: [f64; M],
    /// At t_end.
    end: [f64; M],
    accepted: usize,
}

/// Integrate y' = f on [0, t_end], sampling `samples` + 1 equally spaced times.
fn errors<const M: usize>(
    f: &mut impl FnMut(f64, &[f64; M], &mut [f64; M]),
    exact: &dyn Fn(f64) -> [f64; M],
    t_end: f64,
    samples: usize,
    settings: &Settings<'_>,
) -> Errors<M> {
    let grid: Vec<f64> = (0..=samples)
        .map(|k| t_end * k as f64 / samples as f64)
        .collect();
    let mut next = 1;
    let (mut on_samples, mut on_steps, mut end) = ([0.0f64; M], [0.0f64; M], [f64::NAN; M]);
    let update = |worst: &mut [f64; M], got: &[f64], want: [f64; M]| {
        for i in 0..M {
            worst[i] = worst[i].max((got[i] - want[i]).abs());
        }
    };
    let mut w = Dop853::new(&[0.0; M]);
    let stats = w
        .solve(
            f,
            0.0,
            t_end,
            &exact(0.0),
            settings,
            &mut |step: &mut Step<'_, [f64; M], _>| {
                while next < grid.len() && grid[next] <= step.t() {
                    let t = grid[next];
                    let mut u = [0.0; M];
                    if t == step.t() {
                        u.copy_from_slice(step.y());
                    } else {
                        step.interpolate(t, &mut u);
                    }
                    update(&mut on_samples, &u, exact(t));
                    next += 1;
                }
                update(&mut on_steps, step.y(), exact(step.t()));
                if step.t() == t_end {
                    end = [0.0; M];
                    update(&mut end, step.y(), exact(t_end));
                }
                ControlFlow::Continue(())
            },
        )
        .unwrap();
    assert_eq!(next, grid.len(), "every sample was taken");
    Errors {
        samples: on_samples,
        step_ends: on_steps,
        end,
        accepted: stats.accepted,
    }
}

fn max<const M: usize>(x: [f64; M]) -> f64 {
    x.iter().fold(0.0f64, |a, &b| a.max(b))
}

/// ω of the oscillator (rad/s).
const OMEGA: f64 = 10.0;

/// y'' = −ω² y as (y, y').
fn oscillator(_t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
    *dy = [y[1], -OMEGA * OMEGA * y[0]];
}

/// Its solution from y(0) = 1, y'(0) = 0.
fn oscillator_exact(t: f64) -> [f64; 2] {
    [(OMEGA * t).cos(), -OMEGA * (OMEGA * t).sin()]
}

/// Eccentricity of the Kepler orbit.
const ECCENTRICITY: f64 = 0.1;

/// The Kepler problem, y = (x, y, ẋ, ẏ): r̈ = −r/|r|³.
fn kepler(_t: f64, y: &[f64; 4], dy: &mut [f64; 4]) {
    let r3 = (y[0] * y[0] + y[1] * y[1]).powf(1.5);
    *dy = [y[2], y[3], -y[0] / r3, -y[1] / r3];
}

/// Its solution from the pericentre (period 2π): Kepler's equation E − e sin E = t solved by
/// Newton's method, then x = cos E − e, y = √(1 − e²) sin E.
fn kepler_exact(t: f64) -> [f64; 4] {
    let e = ECCENTRICITY;
    let mut big_e = t;
    for _ in 0..50 {
        big_e -= (big_e - e * big_e.sin() - t) / (1.0 - e * big_e.cos());
    }
    let (s, c) = big_e.sin_cos();
    let w = (1.0 - e * e).sqrt();
    let d = 1.0 - e * c;
    [c - e, w * s, -s / d, w * c / d]
}

#[test]
fn dense_output_of_an_oscillator_is_as_accurate_as_the_steps() {
    // ω = 10 over 1 s at rtol 1e-12, sampled at 1 kHz (the crate's DOP853: 3e-8)
    let (rtol, atol) = ([1e-12; 2], [1e-12; 2]);
    let settings = Settings {
        rtol: &rtol,
        atol: &atol,
        h_max: 1.0,
        h_initial: 0.0,
        max_steps: 100_000,
    };
    let e = errors(&mut oscillator, &oscillator_exact, 1.0, 1000, &settings);
    assert!(
        e.accepted > 10,
        "{} steps: samples fall inside steps",
        e.accepted
    );
    // Measured: y 3.8e-12 on the samples (9.2e-13 at the step ends), y' 2.3e-11 (1.1e-11); the
    // crate's DOP853 was off by 3e-8. y' has amplitude ω = 10, hence its 10× looser bound.
    let [y, v] = e.samples;
    assert!(y < 1e-11, "y off by {y:e}");
    assert!(v < 1e-10, "y' off by {v:e}");
    // and the samples are about as accurate as the steps themselves
    for i in 0..2 {
        assert!(
            e.samples[i] < 10.0 * e.step_ends[i],
            "component {i}: samples {:e}, step ends {:e}",
            e.samples[i],
            e.step_ends[i]
        );
    }
}

#[test]
fn dense_output_of_the_peer_problem_matches_a_tighter_run() {
    // The peer problem (the paper's arm, free vibration from θ̇ = (2, 2) rad/s, viscous joints):
    // ender samples at 1 kHz at rtol 1e-12 against rtol 1e-14 (atol = 1e-3 rtol). Measured:
    // 1.3e-14 m over 654 steps; the crate's DOP853 was off by 3.5e-10 m.
    let viscous = Joint {
        friction: Friction::ViscousCoulomb {
            viscous: 1.9,
            coulomb: 0.0,
            smoothing: 1e-3,
        },
        ..Joint::PAPER
    };
    let m = Model::builder(6.0, 1000.0)
        .arm(&[spacearm::Link::PAPER; 2], &[viscous.clone(), viscous])
        .initial_rates(&[2.0, 2.0]);
    let run = |rtol: f64| {
        let m = m.clone().tolerances(rtol, rtol * 1e-3).build().unwrap();
        let options = SimOptions {
            output: Output::Ender,
        };
        simulate_with(&m, &options, &mut |_| true).unwrap()
    };
    let (sim, reference) = (run(1e-12), run(1e-14));
    let mut worst = 0.0f64;
    for c in ["ender_dx", "ender_dy"] {
        let (a, b) = (
            sim.trajectory.column(c).unwrap(),
            reference.trajectory.column(c).unwrap(),
        );
        assert_eq!(a.len(), 6001);
        worst = a
            .iter()
            .zip(b)
            .fold(worst, |w, (x, y)| w.max((x - y).abs()));
    }
    assert!(sim.stats.accepted_steps < 2000, "samples fall inside steps");
    assert!(worst < 1e-12, "ender off by {worst:e} m");
}

/// End-point and largest dense-output errors of the Kepler problem (e = 0.1, one period) with
/// `steps` equal steps: tolerances so loose that every step is accepted, h_initial = h_max = h.
fn kepler_fixed(steps: usize) -> (f64, f64) {
    let (rtol, atol) = ([1e30; 4], [1e30; 4]);
    let h = 2.0 * PI / steps as f64;
    let settings = Settings {
        rtol: &rtol,
        atol: &atol,
        h_max: h,
        h_initial: h,
        max_steps: 10 * steps,
    };
    let e = errors(&mut kepler, &kepler_exact, 2.0 * PI, 997, &settings);
    assert_eq!(e.accepted, steps, "equal steps");
    (max(e.end), max(e.samples))
}

#[test]
fn fixed_steps_converge_at_order_8() {
    // The global error falls as h⁸, at the end point and inside steps (local error of the 7th-degree
    // interpolant O(h⁸)). Measured: end 8.9e-8, 4.5e-10, 1.9e-12 (orders 7.64, 7.88), samples
    // 1.1e-7, 5.0e-10, 2.0e-12 (7.81, 7.93) for 16, 32, 64 steps per period. 128 steps (7.6e-15)
    // reach round-off, which would make the last ratio meaningless. An error in one digit of a
    // coefficient of A or b costs the order; one in the dense-output coefficients, the order of
    // the samples.
    let runs: Vec<(f64, f64)> = [16, 32, 64].iter().map(|&n| kepler_fixed(n)).collect();
    for w in runs.windows(2) {
        let end = (w[0].0 / w[1].0).log2();
        let samples = (w[0].1 / w[1].1).log2();
        assert!(
            (end - 8.0).abs() < 0.5,
            "end point: order {end} from {runs:?}"
        );
        assert!(
            (samples - 8.0).abs() < 0.5,
            "samples: order {samples} from {runs:?}"
        );
    }
}

#[test]
fn integrator_failures_are_sim_errors() {
    // a step limit far below what the run needs
    let m = Model::builder(2.0, 1000.0)
        .initial_rates(&[2.0, 2.0])
        .max_steps(10)
        .build()
        .unwrap();
    match spacearm::simulate(&m) {
        Err(SimError::TooManySteps {
            max_steps, time, ..
        }) => {
            assert_eq!(max_steps, 10);
            assert!(time > 0.0 && time < 2.0, "{time}");
        }
        other => panic!("expected TooManySteps, got {other:?}"),
    }
}

/// The Kepler problem as the `differential-equations` crate's ODE.
struct KeplerOde;

impl differential_equations::ode::ODE<f64, [f64; 4]> for KeplerOde {
    fn diff(&self, t: f64, y: &[f64; 4], dy: &mut [f64; 4]) {
        kepler(t, y, dy);
    }
}

/// End-point error, accepted and rejected steps of the crate's RADAU5 (spacearm's `radau5`) on
/// one Kepler period with `steps` equal steps (h_initial = h_max = h; tolerances loose enough
/// that no step is rejected, the Newton iteration converged to far below the error).
fn kepler_radau5(steps: usize) -> (f64, usize, usize) {
    use differential_equations::prelude::*;
    let h = 2.0 * PI / steps as f64;
    let y0 = kepler_exact(0.0);
    let sol = IVP::ode(&KeplerOde, 0.0, 2.0 * PI, y0)
        .method(
            ImplicitRungeKutta::radau5()
                .rtol(1e-2)
                .atol(1e-2)
                .h0(h)
                .h_max(h)
                .newton_tol(1e-10)
                .max_newton_iter(50),
        )
        .solve()
        .unwrap();
    let (_, y) = sol.last().unwrap();
    let exact = kepler_exact(2.0 * PI);
    let err = y
        .iter()
        .zip(exact)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    (err, sol.steps.accepted, sol.steps.rejected)
}

#[test]
fn radau5_converges_at_order_5() {
    // Radau IIA with 3 stages has order 2s − 1 = 5 at the step points. Measured end-point
    // errors: 3.3e-4, 1.0e-5, 3.2e-7, 1.0e-8 for 16, 32, 64, 128 steps per period (orders 5.00,
    // 5.00, 5.00); no step rejected. (64 and 128 take one more step: the last lands on 2π by a
    // sliver.)
    let runs: Vec<(f64, usize, usize)> = [16, 32, 64, 128]
        .iter()
        .map(|&n| kepler_radau5(n))
        .collect();
    for (n, r) in [16, 32, 64, 128].iter().zip(&runs) {
        assert_eq!(r.2, 0, "{n} steps: rejections in {runs:?}");
        assert!(r.1 == *n || r.1 == n + 1, "{n} steps: {runs:?}");
    }
    for w in runs.windows(2) {
        let order = (w[0].0 / w[1].0).log2();
        assert!((order - 5.0).abs() < 0.3, "order {order} from {runs:?}");
    }
}

/// The motion does not depend on the columns asked for: with energy columns the works of the
/// energy balance are integrated with the motion, without them not (DOP853, RK4), or always
/// (DOPRI5 and RADAU5, whose error norm averages over every component). Bit for bit, for every
/// method, on a prescribed base with a pulse, a free base, and LuGre joints (joint states).
#[test]
fn the_motion_is_the_same_whatever_the_columns() {
    let dir = format!("{}/../../scenarios", env!("CARGO_MANIFEST_DIR"));
    for case in ["paper/E1-I1", "free-floating/E2-I3", "examples/lugre-arm"] {
        let base = spacearm::load(format!("{dir}/{case}.toml")).unwrap();
        for method in ["dop853", "dopri5", "rk4", "radau5"] {
            let mut model = base.clone();
            model.duration = model.duration.min(1.0);
            model.solver.method = spacearm::Method::from_name(method).unwrap();
            if method == "rk4" {
                model.solver.step = 1e-4;
            }
            let run = |output: Output| {
                simulate_with(&model, &SimOptions { output }, &mut |_| true)
                    .unwrap_or_else(|e| panic!("{case} {method}: {e}"))
            };
            let (full, ender) = (run(Output::Full), run(Output::Ender));
            for c in ["theta1", "theta2_dot", "ender_dx", "ender_dy"] {
                let (a, b) = (
                    full.trajectory.column(c).unwrap(),
                    ender.trajectory.column(c).unwrap(),
                );
                assert!(
                    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()),
                    "{case} {method}: {c} differs with the columns"
                );
            }
            assert_eq!(
                full.stats.accepted_steps, ender.stats.accepted_steps,
                "{case} {method}"
            );
        }
    }
}
