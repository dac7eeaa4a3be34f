//! `simulate_at`: output at any instants from the same integration as the grid's.

use spacearm::{Output, SimError, SimOptions, simulate_at, simulate_with};

/// A short E1-I3-like case: locked while moving, a pulse and a capture inside the run.
fn model() -> spacearm::Model {
    spacearm::scenario::load_str(
        r#"
duration = 0.6
output_rate = 50.0
[initial]
rates = [2.0, 2.0]
[[load]]
start = 0.1
duration = 0.15
force = [0.0, 100.0]
[[capture]]
time = 0.3
mass = 1.0
"#,
        "at.toml",
    )
    .unwrap()
}

#[test]
fn the_grid_times_give_the_grid_rows_bit_for_bit() {
    // the output points do not steer the integrator, so the same instants get the same bits
    let m = model();
    let opts = SimOptions {
        output: Output::Full,
    };
    let grid = simulate_with(&m, &opts, &mut |_| true).unwrap();
    let at = simulate_at(&m, &opts, &m.sample_times(), &mut |_| true).unwrap();
    assert_eq!(grid.trajectory, at.trajectory);
    // a subset of the grid: those rows
    let some: Vec<f64> = m.sample_times().into_iter().step_by(7).collect();
    let sub = simulate_at(&m, &opts, &some, &mut |_| true).unwrap();
    for (c, name) in sub.trajectory.names.iter().enumerate() {
        let full = grid.trajectory.column(name).unwrap();
        for (k, x) in sub.trajectory.columns[c].iter().enumerate() {
            assert_eq!(x.to_bits(), full[7 * k].to_bits(), "{name} row {k}");
        }
    }
}

#[test]
fn instants_between_the_grid_agree_with_a_finer_grid() {
    // irregular instants, one on the capture, against a run on a grid that holds them
    let m = model();
    let opts = SimOptions {
        output: Output::Ender,
    };
    let times = [0.0, 0.0137, 0.1, 0.2513, 0.3, 0.30001, 0.45, 0.6];
    let at = simulate_at(&m, &opts, &times, &mut |_| true).unwrap();
    let mut fine = m.clone();
    fine.output_rate = 100_000.0;
    let grid = simulate_with(&fine, &opts, &mut |_| true).unwrap();
    let dy = grid.trajectory.column("ender_dy").unwrap();
    for (k, t) in times.iter().enumerate() {
        let i = (t * 100_000.0_f64).round() as usize;
        let (a, b) = (at.trajectory.column("ender_dy").unwrap()[k], dy[i]);
        // both are the dense output of the same steps (within its error, ~rtol)
        assert!((a - b).abs() < 1e-9, "t = {t}: {a} vs {b}");
        assert_eq!(at.trajectory.column("t").unwrap()[k], *t);
    }
}

#[test]
fn times_outside_the_run_or_decreasing_are_refused() {
    let m = model();
    let opts = SimOptions::default();
    for (times, index) in [(vec![0.0, 0.7], 1), (vec![-0.1], 0), (vec![0.2, 0.1], 1)] {
        match simulate_at(&m, &opts, &times, &mut |_| true) {
            Err(SimError::OutputTimes { index: i, .. }) => assert_eq!(i, index),
            other => panic!("{times:?}: {other:?}"),
        }
    }
}
