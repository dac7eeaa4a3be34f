//! Whole simulations: case E1-I1 for 6 s at the default settings and at the tolerances that give
//! about 1e-6, 1e-9 and 1e-12 m of ender error, and every paper case (`scenarios/paper/*.toml`).
//!
//! The settings are chosen in the setup, not hard-coded: DOP853 runs of E1-I1 at rtol
//! 1e-3 … 1e-12 (half decades, atol = rtol·1e-3), and at rtol 1e-9 with the step capped, are
//! compared with the reference run (rtol 1e-13) over all 6 s (`spacearm_bench::ender_error`), and
//! each target gets the cheapest setting that meets it (`spacearm_bench::cheapest_for`): the
//! loosest rtol if a tolerance alone gets there, else the largest step cap (today 1e-12 m needs a
//! cap: the dense output limits the error at the output samples). The sweep is printed, so the
//! timing can be read against the error it buys. Every run writes its full output table (1 kHz, every column) in memory, as
//! `spacearm run` would before writing files; no file is written.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use spacearm_bench as bench;

fn e1_i1(c: &mut Criterion) {
    let model = bench::e1_i1(bench::DURATION);
    let reference = bench::reference(&model);
    let whole = model.duration;

    let default_run = spacearm::simulate(&model).expect("E1-I1 runs");
    eprintln!(
        "E1-I1 6 s, default settings (DOP853 rtol {:e}, atol {:e}): error {:.2e} m, {} steps, {} rhs evaluations",
        model.solver.rtol,
        model.solver.atol,
        bench::ender_error(&default_run, &reference, whole),
        default_run.stats.accepted_steps,
        default_run.stats.function_evaluations,
    );
    let sweep = bench::dop853_sweep(&model, &reference, whole);
    eprintln!("E1-I1 6 s, DOP853 sweep (ender error over 6 s against rtol 1e-13):");
    for p in &sweep {
        eprintln!("  {}: {:.2e} m", p.label(), p.error);
    }

    let mut group = c.benchmark_group("E1-I1 6 s");
    group.sample_size(30);
    group.bench_function("default (DOP853 rtol 1e-9)", |b| {
        b.iter(|| spacearm::simulate(black_box(&model)).expect("E1-I1 runs"))
    });
    // the same run with output at 10 Hz: the integration without most of the output's cost
    let mut sparse = model.clone();
    sparse.output_rate = 10.0;
    group.bench_function("default, output at 10 Hz", |b| {
        b.iter(|| spacearm::simulate(black_box(&sparse)).expect("E1-I1 runs"))
    });
    for target in [1e-6, 1e-9, 1e-12] {
        let Some(p) = bench::cheapest_for(&sweep, target) else {
            eprintln!("no setting of the sweep reaches {target:e} m; skipped");
            continue;
        };
        eprintln!(
            "target {target:.0e} m: {} (error {:.2e} m)",
            p.label(),
            p.error
        );
        let m = p.apply(&model);
        group.bench_function(format!("error {target:.0e} m ({})", p.label()), |b| {
            b.iter(|| spacearm::simulate(black_box(&m)).expect("E1-I1 runs"))
        });
    }
    // the lean output: t, θ, θ̇, ender_dx, ender_dy (Output::Ender) at 1 kHz
    if let Some(p) = bench::cheapest_for(&sweep, 1e-9) {
        let m = p.apply(&model);
        let lean = spacearm::SimOptions {
            output: spacearm::Output::Ender,
        };
        group.bench_function(
            format!("error 1e-9 m ({}), t θ θ̇ ender_dx ender_dy", p.label()),
            |b| {
                b.iter(|| {
                    spacearm::simulate_with(black_box(&m), &lean, &mut |_| true)
                        .expect("E1-I1 runs")
                })
            },
        );
    }
    group.finish();
}

fn paper_cases(c: &mut Criterion) {
    let (models, skipped) = bench::paper_models();
    for s in &skipped {
        eprintln!("paper cases: skipped {s}");
    }
    let names: Vec<&str> = models.iter().map(|m| m.name.as_str()).collect();
    eprintln!(
        "paper cases: {} simulated: {}",
        models.len(),
        names.join(" ")
    );
    let mut group = c.benchmark_group("paper cases");
    group.sample_size(10);
    group.bench_function(format!("all {} simulations", models.len()), |b| {
        b.iter(|| {
            for m in &models {
                black_box(spacearm::simulate(m).expect("paper case runs"));
            }
        })
    });
    group.finish();
}

/// One run of an E4-I1 ensemble, as `spacearm ensemble` does it (lean `Output::Ender`, a new
/// disturbance seed per run); runs per second per core = 1 / this time. The ensemble's per-run
/// metrics and PSD are not included (they are CLI work, measured by the `ensemble` command in
/// docs/performance.md).
fn ensemble_run(c: &mut Criterion) {
    let path = bench::paper_dir().join("E4-I1.toml");
    let text = std::fs::read_to_string(&path).expect("E4-I1.toml is shipped");
    let base =
        spacearm::scenario::load_str(&text, &path.to_string_lossy()).expect("E4-I1 is valid");
    let spec = base.to_scenario();
    let models: Vec<spacearm::Model> = (0..16u64)
        .map(|k| {
            let mut s = spec.clone();
            if let Some(b) = &mut s.base {
                for d in &mut b.disturbances {
                    d.seed = 1000 + k;
                }
            }
            spacearm::Model::new(&s).expect("a reseeded E4-I1 is valid")
        })
        .collect();
    let options = spacearm::SimOptions {
        output: spacearm::Output::Ender,
    };
    let mut group = c.benchmark_group("E4-I1 ensemble");
    group.sample_size(20);
    let mut k = 0;
    group.bench_function("one run (8 s, Output::Ender)", |b| {
        b.iter(|| {
            k = (k + 1) % models.len();
            black_box(
                spacearm::simulate_with(&models[k], &options, &mut |_| true).expect("E4-I1 runs"),
            )
        })
    });
    group.finish();
}

/// Building a 600 s broad-band disturbance (E5-I1's 0–10 Hz band, K = 8192 components, 13 500
/// Chebyshev segments) against integrating the run it drives (lean output at 1 kHz): the
/// building should cost at most a tenth of the integration.
fn disturbance_table(c: &mut Criterion) {
    let path = bench::paper_dir().join("E5-I1.toml");
    let text = std::fs::read_to_string(&path).expect("E5-I1.toml is shipped");
    let mut spec = spacearm::scenario::load_str(&text, &path.to_string_lossy())
        .expect("E5-I1 is valid")
        .to_scenario();
    spec.duration = 600.0;
    let model = spacearm::Model::new(&spec).expect("E5-I1 over 600 s is valid");
    let d = &model.base.disturbances[0];
    eprintln!(
        "E5-I1 600 s: K = {} components, tabulated: {}",
        d.component_count(),
        d.is_tabulated()
    );
    let mut group = c.benchmark_group("E5-I1 600 s");
    group.sample_size(10);
    group.bench_function("build the model (disturbance table)", |b| {
        b.iter(|| spacearm::Model::new(black_box(&spec)).expect("valid"))
    });
    let options = spacearm::SimOptions {
        output: spacearm::Output::Ender,
    };
    group.bench_function("integrate (Output::Ender, 1 kHz)", |b| {
        b.iter(|| {
            spacearm::simulate_with(black_box(&model), &options, &mut |_| true).expect("runs")
        })
    });
    group.finish();
}

criterion_group!(benches, e1_i1, paper_cases, ensemble_run, disturbance_table);
criterion_main!(benches);
