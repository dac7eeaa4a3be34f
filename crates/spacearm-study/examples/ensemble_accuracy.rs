//! How far the streaming band of an ensemble (P² percentiles past the exactly held runs) lies
//! from the exact percentiles of the same runs (docs/ensembles-and-sweeps.md).
//!
//! ```sh
//! cargo run --release -p spacearm-study --example ensemble_accuracy -- scenarios/paper/E4-I1.toml 2000 3
//! ```
//!
//! Runs the ensemble (scenario, runs, seed) on two threads, keeps every run's `ender_dx` and
//! `ender_dy` (this program only: runs × samples × 16 bytes), and compares, at every sample and
//! for both signals, the default [`Reduction`]'s 5, 50 and 95 % values with NumPy's linear
//! percentiles of all runs: the rank error |F(p̂) − p| (F: the fraction of runs below the
//! estimate) and the error relative to the exact 5–95 % width. Prints the median, the 99th
//! percentile and the largest over the samples.

use spacearm_study::ensemble::{Ensemble, EnsembleRun, Reduction, percentile};
use spacearm_study::runner::{self, TaskError};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .map_or("scenarios/paper/E4-I1.toml", String::as_str);
    let runs: usize = args.get(2).map_or(2000, |s| s.parse().expect("runs"));
    let seed: u64 = args.get(3).map_or(3, |s| s.parse().expect("seed"));
    let model = spacearm::load(path).expect("a valid scenario");
    let ens = Ensemble::new(&model, seed);
    let samples = ens.samples;
    let mut reduction = Reduction::new(samples, runs);
    let mut all: Vec<(Vec<f64>, Vec<f64>)> = Vec::with_capacity(runs);
    let started = std::time::Instant::now();
    runner::run(
        runs,
        2,
        8,
        &runner::never,
        |i, _| {
            ens.run(i, &mut |_| true)
                .map_err(|e| TaskError::Failed(e.to_string()))
        },
        |_, r: EnsembleRun| {
            reduction.push(&r);
            all.push((r.dx, r.dy));
            Ok(())
        },
    )
    .expect("every run succeeds");
    eprintln!(
        "{runs} runs of {samples} samples in {:.1} s; exact up to {} runs, P² beyond: {}",
        started.elapsed().as_secs_f64(),
        reduction.exact_limit(),
        !reduction.is_exact()
    );
    let band = reduction.band();
    let ps = [5.0, 50.0, 95.0];
    // per percentile: rank errors and width-relative errors over samples and signals
    let mut rank: [Vec<f64>; 3] = Default::default();
    let mut width: [Vec<f64>; 3] = Default::default();
    let mut worst = (0.0, 0, 0, 0);
    let mut column = vec![0.0; runs];
    for k in 0..samples {
        for signal in 0..2 {
            for (c, (dx, dy)) in column.iter_mut().zip(&all) {
                *c = if signal == 0 { dx[k] } else { dy[k] };
            }
            column.sort_by(f64::total_cmp);
            let exact = ps.map(|p| percentile(&column, p));
            let w = exact[2] - exact[0];
            if w <= 0.0 {
                continue; // t = 0: every run starts at the same state
            }
            for j in 0..3 {
                let est = band[k][5 * signal + 2 + j];
                let below = column.partition_point(|&x| x < est) as f64 / runs as f64;
                rank[j].push((below - ps[j] / 100.0).abs());
                width[j].push((est - exact[j]).abs() / w);
                if (est - exact[j]).abs() / w > worst.0 {
                    worst = ((est - exact[j]).abs() / w, k, signal, j);
                }
            }
        }
    }
    eprintln!(
        "largest width-relative error {:.4} at sample {} (t = {} s) of {}, p{:02}",
        worst.0,
        worst.1,
        worst.1 as f64 / model.output_rate,
        ["ender_dx", "ender_dy"][worst.2],
        ps[worst.3] as u32
    );
    let stats = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        (at(0.5), at(0.99), v[v.len() - 1])
    };
    println!(
        "| percentile | rank error: median / 99 % / max | error / (p95 − p05): median / 99 % / max |"
    );
    println!("|---|---|---|");
    for j in 0..3 {
        let (r50, r99, rmax) = stats(&mut rank[j]);
        let (w50, w99, wmax) = stats(&mut width[j]);
        println!(
            "| p{:02} | {r50:.4} / {r99:.4} / {rmax:.4} | {w50:.4} / {w99:.4} / {wmax:.4} |",
            ps[j] as u32
        );
    }
}
