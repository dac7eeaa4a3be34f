//! The fuzz harness: a seeded mutator over the shipped scenarios and sweep files, driving the
//! scenario parser, the sweep file parser and planner in-process, and a sample of the valid
//! mutants through `run --figures` and `modes`.
//!
//! What it asserts for every input: no panic; every error is bad input (exit code 2) — or, for
//! a simulation, a failure (exit code 1) — with a message that, once escaped as `main` prints
//! it, holds no control character but line breaks.
//!
//! - `cargo test -p spacearm-cli --bin spacearm fuzz::bounded`: 3 000 inputs, seed 1 (part of
//!   `cargo test`).
//! - `tools/fuzz.sh N [SEED]`: N inputs in a release build (the long run).

use std::path::{Path, PathBuf};

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use crate::error::{CliError, Kind};

/// The shipped scenario files.
fn scenario_seeds() -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut out = Vec::new();
    for sub in ["paper", "sweeps"] {
        let Ok(entries) = std::fs::read_dir(dir.join(sub)) else {
            continue;
        };
        let mut files: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
        files.sort();
        for f in files {
            if f.extension().is_some_and(|e| e == "toml") {
                let name = format!(
                    "{sub}/{}",
                    f.file_name().unwrap_or_default().to_string_lossy()
                );
                out.push((name, std::fs::read(&f).unwrap_or_default()));
            }
        }
    }
    out
}

/// Numbers that break careless code.
const HOSTILE_NUMBERS: [&str; 14] = [
    "0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e400",
    "nan",
    "inf",
    "-inf",
    "5e-324",
    "1e-320",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "1e12",
];

/// Values of every other TOML type.
const WRONG_TYPES: [&str; 8] = [
    "\"text\"",
    "[1, 2]",
    "[]",
    "{ a = 1 }",
    "true",
    "1979-05-27T07:32:00Z",
    "[[1], [2]]",
    "'''\nmulti\n'''",
];

/// Control characters and friends, raw or as TOML escapes.
const CONTROLS: [&str; 8] = [
    "\u{1b}[31m",
    "\r",
    "\u{7f}",
    "\u{9b}",
    "\\u001b[2J",
    "\\u0000",
    "\\r\\n",
    "\u{0}",
];

/// The seeded mutator.
pub struct Mutator {
    rng: ChaCha8Rng,
}

impl Mutator {
    pub fn new(seed: u64) -> Mutator {
        Mutator {
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    fn below(&mut self, n: usize) -> usize {
        (self.rng.next_u64() % n.max(1) as u64) as usize
    }

    fn pick<'a>(&mut self, xs: &[&'a str]) -> &'a str {
        xs[self.below(xs.len())]
    }

    /// One to three mutations of `input`.
    pub fn mutate(&mut self, input: &[u8]) -> Vec<u8> {
        let mut x = input.to_vec();
        for _ in 0..1 + self.below(3) {
            x = self.once(x);
        }
        x
    }

    fn once(&mut self, mut x: Vec<u8>) -> Vec<u8> {
        let text = String::from_utf8_lossy(&x).into_owned();
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let at = self.below(x.len() + 1);
        let line = self.below(lines.len());
        match self.below(12) {
            // byte flip
            0 if !x.is_empty() => {
                let i = at.min(x.len() - 1);
                x[i] ^= 1 << self.below(8);
                x
            }
            // a raw byte, often one that is not UTF-8 or not text
            1 => {
                let b = [0u8, 0xff, 0xc3, 0x1b, b'\n', b'"', b'[', b'='][self.below(8)];
                x.insert(at, b);
                x
            }
            // line edits: delete, duplicate, swap
            2 if !lines.is_empty() => {
                lines.remove(line);
                lines.join("\n").into_bytes()
            }
            3 if !lines.is_empty() => {
                let l = lines[line].clone();
                lines.insert(self.below(lines.len() + 1), l);
                lines.join("\n").into_bytes()
            }
            4 if lines.len() > 1 => {
                let other = self.below(lines.len());
                lines.swap(line, other);
                lines.join("\n").into_bytes()
            }
            // values: hostile numbers, wrong types, deep nesting, huge strings, control characters
            k @ 5..=9 => self.edit_value(k, lines, line),
            // truncation
            10 => {
                x.truncate(at);
                x
            }
            // a table header from elsewhere
            _ => {
                let h = self.pick(&[
                    "[[link]]",
                    "[[joint]]",
                    "[joint.friction]",
                    "[base.rotation]",
                    "[[base.disturbance]]",
                    "[[parameter]]",
                    "[solver]",
                    "[[capture]]",
                    "[[load]]",
                ]);
                lines.insert(line.min(lines.len()), h.to_string());
                lines.join("\n").into_bytes()
            }
        }
    }

    /// Mutation `kind` (5 to 9 of `once`) on the value or the key of line `line`.
    fn edit_value(&mut self, kind: usize, mut lines: Vec<String>, line: usize) -> Vec<u8> {
        match kind {
            // a hostile number or a wrong type as a value
            5 | 6 => {
                let value = if self.below(2) == 0 {
                    self.pick(&HOSTILE_NUMBERS)
                } else {
                    self.pick(&WRONG_TYPES)
                };
                self.replace_value(&mut lines, line, value);
                lines.join("\n").into_bytes()
            }
            // deep nesting
            7 => {
                let depth = 1 + self.below(5000);
                let (open, close) = if self.below(2) == 0 {
                    ("[", "]")
                } else {
                    ("{ a = ", " }")
                };
                let v = format!("{}1{}", open.repeat(depth), close.repeat(depth));
                self.replace_value(&mut lines, line, &v);
                lines.join("\n").into_bytes()
            }
            // huge strings, as a value or as a key
            8 => {
                let s = "x".repeat(1 + self.below(1 << 20));
                if self.below(2) == 0 {
                    self.replace_value(&mut lines, line, &format!("\"{s}\""));
                } else {
                    lines.insert(line.min(lines.len()), format!("{s} = 1"));
                }
                lines.join("\n").into_bytes()
            }
            // control characters inside a string or a key (9)
            _ => {
                let c = self.pick(&CONTROLS);
                let text = lines.join("\n");
                match text.find('"') {
                    Some(q) if self.below(2) == 0 => {
                        format!("{}{c}{}", &text[..=q], &text[q + 1..]).into_bytes()
                    }
                    _ => format!("\"k{c}ey\" = 1\n{text}").into_bytes(),
                }
            }
        }
    }

    /// Replace the value of the `key = value` line nearest after `line` by `value`.
    fn replace_value(&mut self, lines: &mut [String], line: usize, value: &str) {
        let n = lines.len();
        for k in 0..n {
            let i = (line + k) % n.max(1);
            if let Some((key, _)) = lines[i].split_once('=')
                && !lines[i].trim_start().starts_with('#')
            {
                lines[i] = format!("{key}= {value}");
                return;
            }
        }
    }
}

/// Assert that `e` is a clean refusal of kind `want` (or, when `simulated`, a failure) with a
/// printable message.
fn assert_clean(e: &CliError, simulated: bool, what: &str) {
    let ok_kind = e.kind == Kind::BadInput || (simulated && e.kind == Kind::Failure);
    assert!(ok_kind, "{what}: unexpected {:?}: {e}", e.kind);
    let printed = crate::input::escape_message(&e.to_string()).into_owned();
    assert!(
        !printed.chars().any(|c| c.is_control() && c != '\n'),
        "{what}: control character in {printed:?}"
    );
}

/// Counts of what a fuzz run did.
#[derive(Debug, Default)]
pub struct Counts {
    pub inputs: usize,
    pub valid_scenarios: usize,
    pub valid_sweeps: usize,
    pub simulated: usize,
}

/// Feed `n` mutants (seed `seed`) through the drivers; panics on the first broken guarantee.
pub fn fuzz(n: usize, seed: u64, max_simulated: usize) -> Counts {
    let seeds = scenario_seeds();
    let scenarios: Vec<&(String, Vec<u8>)> = seeds
        .iter()
        .filter(|(n, _)| n.starts_with("paper/"))
        .collect();
    let sweeps: Vec<&(String, Vec<u8>)> = seeds
        .iter()
        .filter(|(n, _)| n.starts_with("sweeps/"))
        .collect();
    assert!(
        !scenarios.is_empty() && !sweeps.is_empty(),
        "no seed files found"
    );
    let dir = tempfile::tempdir().expect("temp dir");
    // the sweeps' scenario, where their relative path finds it
    let paper = dir.path().join("paper");
    std::fs::create_dir_all(&paper).expect("paper dir");
    for (name, bytes) in &scenarios {
        std::fs::write(dir.path().join(name), bytes).expect("copy scenario");
    }
    let sweep_dir = dir.path().join("sweeps");
    std::fs::create_dir_all(&sweep_dir).expect("sweeps dir");
    let mut m = Mutator::new(seed);
    let mut counts = Counts::default();
    for i in 0..n {
        counts.inputs += 1;
        let sweep = i % 4 == 3;
        let pool = if sweep { &sweeps } else { &scenarios };
        let (name, original) = pool[m.below(pool.len())];
        let mutant = m.mutate(original);
        let what = format!("input {i} (seed {seed}, from {name})");
        let path = if sweep {
            sweep_dir.join("fuzz.toml")
        } else {
            dir.path().join("fuzz.toml")
        };
        std::fs::write(&path, &mutant).expect("write mutant");
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            if sweep {
                drive_sweep(&path, &what, &mut counts)
            } else {
                drive_scenario(&path, dir.path(), &what, &mut counts, max_simulated)
            }
        }));
        if outcome.is_err() {
            let keep = std::env::temp_dir().join(format!("spacearm-fuzz-crash-{seed}-{i}.toml"));
            let _ = std::fs::write(&keep, &mutant);
            panic!("{what} panicked; the input is in {}", keep.display());
        }
    }
    counts
}

/// The scenario parser, and for a sample of valid small mutants `run --figures` and `modes`.
fn drive_scenario(path: &Path, dir: &Path, what: &str, counts: &mut Counts, max_sim: usize) {
    let model = match crate::commands::load_scenario(path) {
        Ok(m) => m,
        Err(e) => return assert_clean(&e, false, what),
    };
    counts.valid_scenarios += 1;
    let _ = crate::commands::sampling_warnings(&model);
    let small = model.sample_count() <= 10_000 && model.n() <= 4 && model.duration <= 10.0;
    if counts.simulated >= max_sim || !small {
        return;
    }
    counts.simulated += 1;
    let modes = crate::commands::modes::modes(&crate::cli::ModesArgs {
        scenario: path.to_path_buf(),
        json: true,
        linearization: crate::cli::LinearizationArgs {
            linearization: "tangent".into(),
            amplitude: None,
        },
    });
    if let Err(e) = modes {
        assert_clean(&e, true, what);
    }
    let run = crate::commands::run::run(&crate::cli::RunArgs {
        scenario: path.to_path_buf(),
        out: dir.join("out"),
        quiet: true,
        figures: true,
        view: true,
        columns: None,
        format: None,
    });
    if let Err(e) = run {
        assert_clean(&e, true, what);
    }
}

/// The sweep file parser and planner, and the first and last runs of a valid plan.
fn drive_sweep(path: &Path, what: &str, counts: &mut Counts) {
    use crate::commands::sweep::{plan::Plan, spec};
    let sweep = match spec::load(path) {
        Ok(s) => s,
        Err(e) => return assert_clean(&e, false, what),
    };
    let base = match crate::commands::load_scenario(&sweep.scenario) {
        Ok(b) => b,
        Err(e) => return assert_clean(&e, false, what),
    };
    let plan = match Plan::new(&sweep, &base) {
        Ok(p) => p,
        Err(e) => return assert_clean(&e, false, what),
    };
    counts.valid_sweeps += 1;
    assert!(plan.runs <= spec::MAX_RUNS, "{what}: {} runs", plan.runs);
    for k in [0, plan.runs / 2, plan.runs.saturating_sub(1)] {
        if let Err(e) = plan.run(k) {
            assert_clean(&e, false, what);
        }
    }
}

#[test]
fn bounded() {
    // 3 000 inputs, 12 of them simulated: a few seconds in a debug test build
    let c = fuzz(3_000, 1, 12);
    eprintln!("fuzz: {c:?}");
    // the mutator must leave enough inputs valid to reach past the parser
    assert!(c.valid_scenarios > 100 && c.valid_sweeps > 20, "{c:?}");
    assert!(c.simulated > 0, "{c:?}");
}

#[test]
#[ignore = "the long run: tools/fuzz.sh N [SEED]"]
fn long() {
    let n = std::env::var("SPACEARM_FUZZ_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100_000);
    let seed = std::env::var("SPACEARM_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2);
    let c = fuzz(n, seed, n / 100);
    eprintln!("fuzz: {c:?}");
}
