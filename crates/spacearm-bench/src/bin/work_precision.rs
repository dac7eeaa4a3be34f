//! Work-precision data of spacearm on the peer problem (`spacearm_bench::PEER_SCENARIO`), as CSV.
//!
//! ```text
//! work_precision [--repeats N] [--reference PATH] [--only METHOD:VALUE]
//! ```
//!
//! For DOP853 and DOPRI5 at several rtol (atol = rtol·1e-3), RK4 at several steps and DOP853 at
//! rtol 1e-9 with its step capped (`dop853-hmax`, the scenario's `solver.step`), it times
//! `spacearm::simulate` of the 6 s problem (1 kHz output, as the peers' dense output) `N` times
//! (default 25), round-robin over the settings so that a burst of load on the shared machine
//! spreads over all of them, and prints one row per setting to stdout:
//!
//! ```text
//! method,setting,time_s,error_m,time_min_s,time_p25_s,time_p75_s,time_max_s,repeats,rhs_evals
//! ```
//!
//! `time_s` is the median wall time of one 6 s run (s); `error_m` the largest ender-displacement
//! error over the first second against DOP853 at rtol 1e-13 (m; `spacearm_bench` docs); then the
//! spread of the repeats (min, quartiles, max, s), their number, and the right-hand-side
//! evaluations of one run.
//! `--reference PATH` also writes that reference's first second (t, ender_dx, ender_dy, θ, θ̇)
//! as CSV, for `benches/peers/peers.py` to measure SciPy and MuJoCo against the same curve.
//! `--only dop853:1e-9` runs one setting (for a profiler).

use std::fmt::Write as _;
use std::process::ExitCode;

use spacearm::{Method, Model};
use spacearm_bench as bench;

/// The first second: the window of the error measure (s).
const ERROR_WINDOW: f64 = 1.0;

struct Setting {
    /// `dop853`, `dopri5`, `rk4`, or `dop853-hmax` (DOP853 with its step capped).
    method: &'static str,
    /// rtol (adaptive) or step in s (RK4).
    value: f64,
    /// `dop853-hmax`: the largest step (s), the scenario's `solver.step`.
    max_step: Option<f64>,
}

impl Setting {
    fn new(method: &'static str, value: f64) -> Setting {
        Setting {
            method,
            value,
            max_step: None,
        }
    }

    fn model(&self, peer: &Model) -> Model {
        match self.method {
            "dop853" | "dop853-hmax" => {
                let mut m = bench::with_tolerance(peer, Method::Dop853, self.value);
                if let Some(h) = self.max_step {
                    m.solver.step = h;
                }
                m
            }
            "dopri5" => bench::with_tolerance(peer, Method::Dopri5, self.value),
            _ => bench::with_rk4_step(peer, self.value),
        }
    }

    fn label(&self) -> String {
        match (self.method, self.max_step) {
            ("rk4", _) => format!("step={:e}", self.value),
            (_, Some(h)) => format!("rtol={:e} step<={h:e}", self.value),
            _ => format!("rtol={:e}", self.value),
        }
    }
}

fn settings() -> Vec<Setting> {
    let mut s = Vec::new();
    for k in 3..=12 {
        s.push(Setting::new("dop853", 10f64.powi(-k)));
    }
    for k in 3..=10 {
        s.push(Setting::new("dopri5", 10f64.powi(-k)));
    }
    // 5e-4 and below need more than 10 000 steps per piece, which spacearm 0.1 cannot do yet
    // (its RK4 does not pass `max_steps` on); they are skipped with a message until it can
    for step in [4e-3, 2e-3, 1e-3, 7.5e-4, 6.25e-4, 5e-4, 2.5e-4] {
        s.push(Setting::new("rk4", step));
    }
    // DOP853 with its step capped: the way to accurate output samples while the dense output is
    // inaccurate (spacearm_bench docs, "Why the reference's step is capped")
    for h in [4e-3, 2e-3, 1e-3] {
        s.push(Setting {
            max_step: Some(h),
            ..Setting::new("dop853-hmax", 1e-9)
        });
    }
    s
}

struct Args {
    repeats: usize,
    reference: Option<String>,
    only: Option<Setting>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        repeats: 25,
        reference: None,
        only: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut value = || it.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--repeats" => {
                let v = value()?;
                args.repeats = v
                    .parse()
                    .ok()
                    .filter(|&n| n > 0)
                    .ok_or(format!("--repeats: expected a positive integer, got {v}"))?;
            }
            "--reference" => args.reference = Some(value()?),
            "--only" => {
                let v = value()?;
                let (m, x) = v
                    .split_once(':')
                    .ok_or(format!("--only: expected METHOD:VALUE, got {v}"))?;
                let method = ["dop853", "dopri5", "rk4"]
                    .into_iter()
                    .find(|&k| k == m)
                    .ok_or(format!("--only: unknown method {m} (dop853, dopri5, rk4)"))?;
                let value = x
                    .parse::<f64>()
                    .ok()
                    .filter(|x| *x > 0.0)
                    .ok_or(format!("--only: expected a positive number, got {x}"))?;
                args.only = Some(Setting::new(method, value));
            }
            "-h" | "--help" => {
                return Err(
                    "usage: work_precision [--repeats N] [--reference PATH] [--only METHOD:VALUE]"
                        .into(),
                );
            }
            other => return Err(format!("unknown argument {other} (try --help)")),
        }
    }
    Ok(args)
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let peer = bench::peer_model();
    let reference = bench::reference(&peer);

    // the reference's first second, for the peers
    if let Some(path) = &args.reference {
        let tr = &reference.trajectory;
        let names = [
            "t",
            "ender_dx",
            "ender_dy",
            "theta1",
            "theta2",
            "theta1_dot",
            "theta2_dot",
        ];
        let cols: Vec<&[f64]> = names
            .iter()
            .map(|n| tr.column(n).expect("output column"))
            .collect();
        let mut text = names.join(",") + "\n";
        for k in (0..tr.len()).take_while(|&k| cols[0][k] <= ERROR_WINDOW) {
            let row: Vec<String> = cols.iter().map(|c| format!("{:e}", c[k])).collect();
            writeln!(text, "{}", row.join(",")).expect("write to a String");
        }
        if let Err(e) = std::fs::write(path, text) {
            eprintln!("cannot write {path}: {e}");
            return ExitCode::FAILURE;
        }
    }

    let settings = match args.only {
        Some(s) => vec![s],
        None => settings(),
    };
    let models: Vec<Model> = settings.iter().map(|s| s.model(&peer)).collect();

    // error and work of one run per setting (deterministic), before the timed repeats
    let mut errors = Vec::new();
    let mut evals = Vec::new();
    let mut kept = Vec::new();
    for (s, m) in settings.into_iter().zip(models) {
        match spacearm::simulate(&m) {
            Ok(sim) => {
                errors.push(bench::ender_error(&sim, &reference, ERROR_WINDOW));
                evals.push(sim.stats.function_evaluations);
                kept.push((s, m));
            }
            // reported, not fatal: the other settings are still worth measuring
            Err(e) => eprintln!("spacearm-{} {}: skipped: {e}", s.method, s.label()),
        }
    }
    let (settings, models): (Vec<Setting>, Vec<Model>) = kept.into_iter().unzip();

    // timed repeats, round-robin over the settings
    let mut times = vec![Vec::with_capacity(args.repeats); models.len()];
    for _ in 0..args.repeats {
        for (m, ts) in models.iter().zip(&mut times) {
            ts.extend(bench::time_repeats(1, || spacearm::simulate(m)));
        }
    }

    println!(
        "method,setting,time_s,error_m,time_min_s,time_p25_s,time_p75_s,time_max_s,repeats,rhs_evals"
    );
    for (i, s) in settings.iter().enumerate() {
        let t = bench::summarize(&times[i]);
        println!(
            "spacearm-{},{},{:.6e},{:.3e},{:.6e},{:.6e},{:.6e},{:.6e},{},{}",
            s.method,
            s.label(),
            t.median,
            errors[i],
            t.min,
            t.p25,
            t.p75,
            t.max,
            args.repeats,
            evals[i]
        );
    }
    ExitCode::SUCCESS
}
