//! The memory of `spacearm ensemble`: each run's model is built and dropped inside its task,
//! and each run's signals are reduced as they come (spacearm_study::ensemble::Reduction: the
//! first 2²¹ / samples runs held for exact percentiles, P² beyond), so the peak does not grow
//! with the run count (docs/performance.md).
//!
//! The peak is the process's `VmHWM` (Linux), read while the command holds at its last test
//! phase (`SPACEARM_TEST_HOLD=done`, after its output is in place), so nothing is missed.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

/// E5-I1's broad-band disturbance and two more (three tables per run), 8001 samples (0.5 s at
/// 16 kHz: the samples of the issue's 8 s at 1 kHz for a sixteenth of the integration).
const THREE: &str = r#"name = "three"
duration = 0.5
output_rate = 16000.0

[base.rotation]
rate_amplitude = 0.5
frequency = 1.0

[[base.disturbance]]
channel = "rotation_rate"
spectrum = "band"
low = 0.0
high = 10.0
rms = 0.1
seed = 1

[[base.disturbance]]
channel = "acceleration_x"
spectrum = "band"
low = 0.0
high = 10.0
rms = 0.5
seed = 2

[[base.disturbance]]
channel = "acceleration_y"
spectrum = "peak"
centre = 4.0
bandwidth = 1.0
rms = 0.5
seed = 3

[initial]
rates = [2.0, 2.0]
"#;

/// The peak resident memory (bytes) of `spacearm ensemble` with `runs` runs.
fn peak_of(runs: u32) -> u64 {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("three.toml");
    std::fs::write(&scenario, THREE).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_spacearm"))
        .args(["ensemble", scenario.to_str().unwrap(), "--runs"])
        .arg(runs.to_string())
        .args(["--seed", "7", "-j", "2", "--out"])
        .arg(dir.path().join("out"))
        .env("SPACEARM_TEST_PHASES", "1")
        .env("SPACEARM_TEST_HOLD", "done")
        .stderr(Stdio::piped())
        .spawn()
        .expect("the spacearm binary starts");
    let stderr = BufReader::new(child.stderr.take().unwrap());
    let mut seen = Vec::new();
    for line in stderr.lines() {
        let line = line.unwrap();
        if line == "spacearm: phase done" {
            break;
        }
        seen.push(line);
    }
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id()))
        .unwrap_or_else(|e| panic!("no /proc status ({e}); stderr: {seen:?}"));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(dir.path().join("out/ensemble.csv").is_file(), "{seen:?}");
    let kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().strip_suffix("kB"))
        .and_then(|v| v.trim().parse().ok())
        .expect("VmHWM in /proc/PID/status");
    kb * 1024
}

#[test]
fn ensemble_memory_does_not_grow_with_the_run_count() {
    // both beyond the 2²¹ / 8001 = 262 runs held exactly, so both hold the same state
    let (few, many) = (300u32, 1200u32);
    let (small, large) = (peak_of(few), peak_of(many));
    eprintln!("peak: {few} runs {small} B, {many} runs {large} B");
    // 1200 runs held as before would add 900 × 8001 × 16 B = 115 MB; allow 8 MB for allocator
    // and thread noise
    let allowed = 8 << 20;
    assert!(
        large.saturating_sub(small) <= allowed,
        "{few} runs: {small} B, {many} runs: {large} B; growth {} B > {allowed} B",
        large.saturating_sub(small)
    );
    assert!(large < 100 << 20, "{many} runs: {large} B");
}
