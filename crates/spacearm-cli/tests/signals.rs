//! SIGINT and SIGTERM at every phase of every writing command: the exit code is 128 + the
//! signal, nothing is left behind, a previous output is unchanged (a sweep keeps its finished
//! rows and resumes).
//!
//! Phases are reached deterministically, not by sleeping: with `SPACEARM_TEST_PHASES` the
//! binary prints `spacearm: phase NAME` at `building` (input validated, nothing created yet),
//! `integrating` (inside the first progress callback of a simulation) and `writing` (the first
//! output file is written), and with `SPACEARM_TEST_HOLD=NAME` it waits there for the signal.
//! One more test sends the signal during a long real integration without holding.
#![cfg(unix)]

use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::Receiver;
use std::time::Duration;

const CASE: &str = r#"name = "case"
duration = 2.0
output_rate = 200.0

[[base.disturbance]]
channel = "rotation_rate"
spectrum = "band"
high = 5.0
rms = 0.1
seed = 3

[[load]]
start = 0.0
duration = 0.1
force = [0.0, 100.0]
"#;

fn spacearm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_spacearm"))
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            if e.path().is_dir() {
                stack.push(e.path());
            } else {
                out.push((e.path(), std::fs::read(e.path()).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// Spawn `args` in `dir` with phase markers (holding at `hold` if given); stderr lines go to
/// the receiver.
fn spawn(dir: &Path, args: &[String], hold: Option<&str>) -> (Child, Receiver<String>) {
    let mut cmd = spacearm();
    cmd.current_dir(dir)
        .args(args)
        .env("SPACEARM_TEST_PHASES", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    if let Some(h) = hold {
        cmd.env("SPACEARM_TEST_HOLD", h);
    }
    let mut child = cmd.spawn().expect("spacearm starts");
    let (tx, rx) = std::sync::mpsc::channel();
    let err = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for l in std::io::BufReader::new(err).lines().map_while(Result::ok) {
            let _ = tx.send(l);
        }
    });
    (child, rx)
}

/// Wait for `spacearm: phase NAME`; the lines seen so far.
fn wait_for(rx: &Receiver<String>, phase: &str, what: &str) -> Vec<String> {
    let marker = format!("spacearm: phase {phase}");
    let mut seen = Vec::new();
    loop {
        match rx.recv_timeout(Duration::from_secs(300)) {
            Ok(l) if l == marker => return seen,
            Ok(l) => seen.push(l),
            Err(e) => panic!("{what}: phase {phase} never came ({e}); stderr: {seen:?}"),
        }
    }
}

fn kill(child: &Child, signal: &str) {
    let ok = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .expect("kill runs");
    assert!(ok.success());
}

/// The rest of stderr after the process ended.
fn rest(rx: &Receiver<String>) -> String {
    rx.try_iter().collect::<Vec<_>>().join("\n")
}

fn assert_clean(dir: &Path, what: &str) {
    let left: Vec<String> = names(dir)
        .into_iter()
        .filter(|n| n.contains(".tmp-") || n.contains(".old-") || n.ends_with(".spacearm-lock"))
        .collect();
    assert!(left.is_empty(), "{what}: left behind {left:?}");
}

/// One command, prepared in its own folder: its arguments and a previous complete output.
fn setup(command: &str) -> (tempfile::TempDir, Vec<String>) {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("case.toml"), CASE).unwrap();
    let cases = tmp.path().join("cases");
    std::fs::create_dir(&cases).unwrap();
    std::fs::write(cases.join("c1.toml"), CASE.replace("\"case\"", "\"c1\"")).unwrap();
    std::fs::write(cases.join("c2.toml"), CASE.replace("\"case\"", "\"c2\"")).unwrap();
    std::fs::write(
        tmp.path().join("sweep.toml"),
        "scenario = \"case.toml\"\n[[parameter]]\nkey = \"joint[0].stiffness\"\nvalues = [200.0, 250.0, 300.0]\n",
    )
    .unwrap();
    let args: Vec<&str> = match command {
        "run" => vec!["run", "case.toml", "--out", "out", "--figures"],
        "paper" => vec![
            "paper",
            "--scenarios",
            "cases",
            "--out",
            "out",
            "--jobs",
            "1",
        ],
        "ensemble" => vec![
            "ensemble",
            "case.toml",
            "--runs",
            "3",
            "--out",
            "out",
            "--jobs",
            "1",
        ],
        "sweep" => vec!["sweep", "sweep.toml", "--out", "out", "--jobs", "1"],
        "fit" => vec![
            "fit",
            "case.toml",
            "--parameter",
            "joint[0].stiffness",
            "--target",
            "metrics.ender_dy.peak_abs=0.06",
            "--out",
            "out",
            "--jobs",
            "1",
        ],
        _ => unreachable!(),
    };
    let args: Vec<String> = args.into_iter().map(String::from).collect();
    (tmp, args)
}

#[test]
fn int_and_term_at_every_phase_of_every_command_leave_nothing_behind() {
    for command in ["run", "paper", "ensemble", "sweep", "fit"] {
        for (phase, signal, code) in [
            ("building", "INT", 130),
            ("integrating", "TERM", 143),
            ("writing", "INT", 130),
            ("integrating", "INT", 130),
            ("writing", "TERM", 143),
        ] {
            let what = format!("{command} at {phase} by SIG{signal}");
            let (tmp, args) = setup(command);
            // a previous complete output (a sweep's: none, it starts empty)
            if command != "sweep" {
                let o = spacearm()
                    .current_dir(tmp.path())
                    .args(&args)
                    .arg("-q")
                    .output()
                    .unwrap();
                assert!(
                    o.status.success(),
                    "{what}: {}",
                    String::from_utf8_lossy(&o.stderr)
                );
            }
            let before = if command == "sweep" {
                vec![]
            } else {
                tree(&tmp.path().join("out"))
            };
            let (mut child, rx) = spawn(tmp.path(), &args, Some(phase));
            wait_for(&rx, phase, &what);
            kill(&child, signal);
            let status = child.wait().unwrap();
            std::thread::sleep(Duration::from_millis(20));
            let err = rest(&rx);
            assert_eq!(status.code(), Some(code), "{what}: {err}");
            assert!(
                err.contains(&format!("interrupted by SIG{signal}")),
                "{what}: {err}"
            );
            assert!(!err.contains("cancelled"), "{what}: {err}");
            assert_clean(tmp.path(), &what);
            if command == "sweep" {
                // finished rows stay; the rerun completes the sweep
                let o = spacearm()
                    .current_dir(tmp.path())
                    .args(&args)
                    .arg("-q")
                    .output()
                    .unwrap();
                assert!(o.status.success(), "{what}: rerun");
                let csv = std::fs::read_to_string(tmp.path().join("out/results.csv")).unwrap();
                assert_eq!(csv.lines().count(), 4, "{what}: {csv}");
            } else {
                assert_eq!(
                    tree(&tmp.path().join("out")),
                    before,
                    "{what}: the old output changed"
                );
            }
        }
    }
}

#[test]
fn a_signal_during_a_long_real_integration_stops_it() {
    let tmp = tempfile::tempdir().unwrap();
    // about a minute of integration in a debug build if it were not stopped
    std::fs::write(
        tmp.path().join("long.toml"),
        "duration = 20000.0\noutput_rate = 1.0\n[initial]\nrates = [2.0, 2.0]\n",
    )
    .unwrap();
    let args: Vec<String> = ["run", "long.toml", "--out", "out"]
        .map(String::from)
        .to_vec();
    let (mut child, rx) = spawn(tmp.path(), &args, None);
    wait_for(&rx, "integrating", "run");
    let start = std::time::Instant::now();
    kill(&child, "TERM");
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(143), "{}", rest(&rx));
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "took {:?}",
        start.elapsed()
    );
    assert_eq!(names(tmp.path()), ["long.toml"]);
}

#[test]
fn ctrl_c_in_an_ensemble_says_interrupted() {
    let (tmp, args) = setup("ensemble");
    let (mut child, rx) = spawn(tmp.path(), &args, Some("integrating"));
    wait_for(&rx, "integrating", "ensemble");
    kill(&child, "INT");
    assert_eq!(child.wait().unwrap().code(), Some(130));
    std::thread::sleep(Duration::from_millis(20));
    let err = rest(&rx);
    assert!(err.contains("error: interrupted by SIGINT"), "{err}");
    assert!(!err.contains("simulation failed"), "{err}");
}

#[test]
fn sighup_in_check_exits_129_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("case.toml"), CASE).unwrap();
    // `building` in check is not a phase; modes and check write nothing, so a signal ends them
    let args: Vec<String> = ["run", "case.toml", "--out", "o"]
        .map(String::from)
        .to_vec();
    let (mut child, rx) = spawn(tmp.path(), &args, Some("building"));
    wait_for(&rx, "building", "run");
    kill(&child, "HUP");
    assert_eq!(child.wait().unwrap().code(), Some(129));
    assert_eq!(names(tmp.path()), ["case.toml"]);
}
