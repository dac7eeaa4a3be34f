//! Work-precision of the implicit RADAU5 against DOP853 on a non-stiff case (the paper's E1-I1)
//! and two stiff ones (`scenarios/examples/stiff-joints.toml`, and the LuGre friction of
//! `scenarios/examples/lugre-arm.toml` with its bristle stiffness σ₀ = 1e4 N·m/rad, and with
//! σ₀ = 1e5 and 1e6 at both joints: `lugre-arm-s1e5`, `lugre-arm-s1e6`), as CSV.
//!
//! ```text
//! cargo run --release -p spacearm-bench --bin stiff_work_precision [-- --repeats N]
//! ```
//!
//! For each case and method, rtol = 1e-4, 1e-6, 1e-8, 1e-10 (atol = rtol·1e-3), one row:
//!
//! ```text
//! case,method,rtol,error_m,rhs_evals,steps,time_s
//! ```
//!
//! `error_m` is the largest ender-displacement error over the whole run against the case's
//! reference (E1-I1: DOP853 at rtol 1e-13 with steps ≤ 1e-4 s, `spacearm_bench::reference`;
//! stiff joints: RADAU5 at rtol 1e-12, checked in `tests/stiff.rs` against DOP853; LuGre:
//! RADAU5 at rtol 1e-12, checked in `tests/examples.rs` against DOP853 at σ₀ = 1e4; at the
//! larger σ₀ RADAU5 at rtol 1e-12 too, and the DOP853 rows' agreement with it is the check),
//! `rhs_evals`
//! the right-hand-side evaluations (RADAU5's finite-difference Jacobians included), `time_s`
//! the median wall time of `N` runs (default 5). A setting that fails is reported on stderr.

use std::process::ExitCode;

use spacearm::{Method, Model, Simulation};
use spacearm_bench as bench;

/// The settings' relative tolerances.
const RTOLS: [f64; 4] = [1e-4, 1e-6, 1e-8, 1e-10];

/// `scenarios/examples/NAME.toml`.
fn example(name: &str) -> Model {
    let path = bench::paper_dir().join(format!("../examples/{name}.toml"));
    spacearm::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The largest ender-displacement error of `sim` against `reference` over the whole run (m).
fn error(sim: &Simulation, reference: &Simulation) -> f64 {
    bench::ender_error(sim, reference, f64::INFINITY)
}

fn main() -> ExitCode {
    let mut repeats = 5;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match (
            a.as_str(),
            args.next().and_then(|v| v.parse::<usize>().ok()),
        ) {
            ("--repeats", Some(n)) if n > 0 => repeats = n,
            _ => {
                eprintln!("usage: stiff_work_precision [--repeats N]");
                return ExitCode::from(2);
            }
        }
    }
    let paper = bench::e1_i1(8.0);
    let stiff = example("stiff-joints");
    let stiff_reference = spacearm::simulate(&bench::with_tolerance(&stiff, Method::Radau5, 1e-12))
        .expect("the stiff reference run succeeds");
    let lugre = example("lugre-arm");
    let lugre_reference = spacearm::simulate(&bench::with_tolerance(&lugre, Method::Radau5, 1e-12))
        .expect("the LuGre reference run succeeds");
    let stiffer = |sigma0: f64| {
        let mut m = lugre.clone();
        for j in &mut m.joints {
            if let spacearm::Friction::Lugre { sigma0: s, .. } = &mut j.friction {
                *s = sigma0;
            }
        }
        let reference = spacearm::simulate(&bench::with_tolerance(&m, Method::Radau5, 1e-12))
            .expect("the LuGre reference run succeeds");
        (reference, m)
    };
    let (s1e5_reference, s1e5) = stiffer(1e5);
    let (s1e6_reference, s1e6) = stiffer(1e6);
    let cases = [
        ("E1-I1", bench::reference(&paper), paper),
        ("stiff-joints", stiff_reference, stiff),
        ("lugre-arm", lugre_reference, lugre),
        ("lugre-arm-s1e5", s1e5_reference, s1e5),
        ("lugre-arm-s1e6", s1e6_reference, s1e6),
    ];
    println!("case,method,rtol,error_m,rhs_evals,steps,time_s");
    for (name, reference, model) in &cases {
        for method in [Method::Dop853, Method::Radau5] {
            for rtol in RTOLS {
                let m = bench::with_tolerance(model, method, rtol);
                let sim = match spacearm::simulate(&m) {
                    Ok(s) => s,
                    Err(e) => {
                        eprintln!("{name} {} rtol={rtol:e}: {e}", method.name());
                        continue;
                    }
                };
                let times = bench::time_repeats(repeats, || spacearm::simulate(&m));
                println!(
                    "{name},{},{rtol:e},{:.3e},{},{},{:.4e}",
                    method.name(),
                    error(&sim, reference),
                    sim.stats.function_evaluations,
                    sim.stats.accepted_steps,
                    bench::summarize(&times).median
                );
            }
        }
    }
    ExitCode::SUCCESS
}
