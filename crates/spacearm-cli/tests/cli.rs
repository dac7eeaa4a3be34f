//! End-to-end tests of the `spacearm` binary: output files, determinism, atomic replacement of
//! the output directory, and one test per class of bad input (exit code, file, line and key).
//!
//! Simulations are kept short (0.5 s at 100 Hz) so the whole file runs in a few seconds.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// A small valid 2-link scenario: a force pulse and a capture, so every part of the summary is
/// filled. Line numbers of the bad-input tests are found by text, not counted by hand.
const SMALL: &str = r#"name = "small"
duration = 0.5
output_rate = 100.0

[solver]
method = "dop853"
rtol = 1e-8
atol = 1e-10

[[link]]
length = 0.15
com = 0.075
mass = 2.0
inertia = 0.04

[[link]]
length = 0.15
com = 0.075
mass = 2.0
inertia = 0.04

[[joint]]
stiffness = 250.0

[joint.friction]
model = "stribeck-tanh"
viscous = 1.5
coulomb = 0.2

[[joint]]
stiffness = 250.0

[initial]
angles = [0.0, 0.0]
rates = [0.5, -0.5]

[[load]]
start = 0.0
duration = 0.1
force = [0.0, 100.0]

[[capture]]
time = 0.1
mass = 1.0
"#;

fn spacearm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_spacearm"))
}

fn run(args: &[&str]) -> Output {
    spacearm()
        .args(args)
        .output()
        .expect("the spacearm binary starts")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write test scenario");
    p
}

fn s(p: &Path) -> &str {
    p.to_str().expect("temp paths are UTF-8")
}

/// `SMALL` with `from` replaced by `to` (which must occur exactly once).
fn small_with(from: &str, to: &str) -> String {
    assert_eq!(SMALL.matches(from).count(), 1, "`{from}` must occur once");
    SMALL.replacen(from, to, 1)
}

/// 1-based number of the only line of `text` that contains `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    let lines: Vec<usize> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains(needle))
        .map(|(i, _)| i + 1)
        .collect();
    assert_eq!(lines.len(), 1, "`{needle}` must be on exactly one line");
    lines[0]
}

/// Names of the entries of `dir`, sorted.
/// The names in `dir`, sorted, without the output manifest `.spacearm-output` (which
/// tests/reliability.rs checks).
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n != ".spacearm-output")
        .collect();
    v.sort();
    v
}

/// The summary without its only run-dependent value, `timing`.
fn summary_without_wall_time(path: &Path) -> Value {
    let mut v: Value = serde_json::from_slice(&std::fs::read(path).expect("read summary"))
        .expect("summary.json is JSON");
    v.as_object_mut()
        .expect("summary is an object")
        .remove("timing")
        .expect("summary has timing");
    v
}

/// Every file under `dir`, relative path and bytes, sorted; summaries without `timing`.
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        for name in entries(dir) {
            let p = dir.join(&name);
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p
                    .strip_prefix(root)
                    .expect("under root")
                    .display()
                    .to_string();
                let bytes = if name == "summary.json" {
                    summary_without_wall_time(&p).to_string().into_bytes()
                } else {
                    std::fs::read(&p).expect("read file")
                };
                out.push((rel, bytes));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out
}

/// No `DIR.tmp-*`, `DIR.old-*` or lock file is left in `parent`.
fn assert_no_leftovers(parent: &Path) {
    let left: Vec<String> = entries(parent)
        .into_iter()
        .filter(|n| n.contains(".tmp-") || n.contains(".old-") || n.contains(".spacearm-lock"))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

// ---------------------------------------------------------------------------------------------
// run

#[test]
fn run_writes_timeseries_summary_and_resolved_scenario() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write(tmp.path(), "small.toml", SMALL);
    let out = tmp.path().join("out");
    let o = run(&["run", s(&scenario), "--out", s(&out)]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    assert_eq!(
        entries(&out),
        ["scenario.toml", "summary.json", "timeseries.csv"]
    );
    // the one-line final message names the case and the directory
    let err = stderr(&o);
    assert!(err.starts_with("small: 51 samples, "), "stderr: {err}");
    assert!(err.trim_end().ends_with(&format!("-> {}", out.display())));

    // CSV: the core's columns in order, one row per sample, every value a finite f64
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[..7],
        [
            "t",
            "theta1",
            "theta2",
            "theta1_dot",
            "theta2_dot",
            "ender_dx",
            "ender_dy"
        ]
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert!(rows.iter().flatten().all(|x| x.is_finite()));
    // t_k = k / output_rate
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows[50][0], 0.5);

    // summary.json: every documented key, and values that agree with the CSV
    let sum: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for k in [
        "name",
        "spacearm_version",
        "n_links",
        "duration",
        "output_rate",
        "samples",
        "ender_dx",
        "ender_dy",
        "solver",
        "captures",
        "energy",
        "timing",
    ] {
        assert!(sum.get(k).is_some(), "summary has no `{k}`");
    }
    assert!(
        sum.get("wall_time_s").is_none(),
        "timing replaced wall_time_s"
    );
    for k in [
        "building_s",
        "integrating_s",
        "metrics_s",
        "writing_s",
        "total_s",
    ] {
        let x = sum["timing"][k].as_f64().unwrap_or(-1.0);
        assert!(x >= 0.0, "timing.{k} = {}", sum["timing"][k]);
    }
    let t = &sum["timing"];
    let parts: f64 = ["building_s", "integrating_s", "metrics_s", "writing_s"]
        .iter()
        .map(|k| t[k].as_f64().unwrap())
        .sum();
    assert!(
        parts <= t["total_s"].as_f64().unwrap() * (1.0 + 1e-9),
        "the phases add up to at most the total: {t}"
    );
    for k in ["peak_abs", "final"] {
        assert!(sum["ender_dx"][k].is_f64() && sum["ender_dy"][k].is_f64());
    }
    for k in [
        "method",
        "rtol",
        "atol",
        "accepted_steps",
        "rejected_steps",
        "function_evaluations",
        "segments",
    ] {
        assert!(
            sum["solver"].get(k).is_some(),
            "summary.solver has no `{k}`"
        );
    }
    for k in [
        "max_abs_residual",
        "final_kinetic",
        "final_spring",
        "work_load",
        "work_base",
        "work_drive",
        "friction_dissipation",
        "capture_energy",
    ] {
        assert!(sum["energy"][k].is_f64(), "summary.energy has no `{k}`");
    }
    let captures = sum["captures"].as_array().unwrap();
    assert_eq!(captures.len(), 1);
    for k in [
        "time",
        "rates_before",
        "rates_after",
        "kinetic_before",
        "kinetic_after",
        "target_impulse",
    ] {
        assert!(
            captures[0].get(k).is_some(),
            "summary.captures[0] has no `{k}`"
        );
    }
    assert_eq!(sum["name"], "small");
    assert_eq!(sum["n_links"], 2);
    assert_eq!(sum["samples"].as_u64(), Some(rows.len() as u64));
    assert_eq!(sum["solver"]["method"], "dop853");
    let dy = header.iter().position(|&h| h == "ender_dy").unwrap();
    let peak_dy = rows.iter().map(|r| r[dy].abs()).fold(0.0, f64::max);
    assert_eq!(sum["ender_dy"]["peak_abs"].as_f64(), Some(peak_dy));
    assert_eq!(sum["ender_dy"]["final"].as_f64(), Some(rows[50][dy]));

    // scenario.toml: a comment naming the input, then a scenario that validates
    let resolved = std::fs::read_to_string(out.join("scenario.toml")).unwrap();
    let first = resolved.lines().next().unwrap();
    assert!(
        first.starts_with("# ") && first.contains(s(&scenario)),
        "{first}"
    );
    let o = run(&["check", s(&out.join("scenario.toml"))]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    assert_eq!(stdout(&o), "ok: small (2 links, 0.5 s, 51 samples)\n");
}

#[test]
fn rerunning_the_resolved_scenario_gives_the_same_timeseries() {
    // scenario.toml fills every default, so it reproduces the run bit for bit
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write(tmp.path(), "small.toml", SMALL);
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    assert!(
        run(&["run", "-q", s(&scenario), "--out", s(&a)])
            .status
            .success()
    );
    let resolved = a.join("scenario.toml");
    assert!(
        run(&["run", "-q", s(&resolved), "--out", s(&b)])
            .status
            .success()
    );
    assert_eq!(
        std::fs::read(a.join("timeseries.csv")).unwrap(),
        std::fs::read(b.join("timeseries.csv")).unwrap()
    );
}

#[test]
fn run_twice_gives_byte_identical_output() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write(tmp.path(), "small.toml", SMALL);
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    assert!(
        run(&["run", "-q", s(&scenario), "--out", s(&a)])
            .status
            .success()
    );
    assert!(
        run(&["run", "-q", s(&scenario), "--out", s(&b)])
            .status
            .success()
    );
    assert_eq!(
        std::fs::read(a.join("timeseries.csv")).unwrap(),
        std::fs::read(b.join("timeseries.csv")).unwrap()
    );
    assert_eq!(
        summary_without_wall_time(&a.join("summary.json")),
        summary_without_wall_time(&b.join("summary.json"))
    );
}

#[test]
fn run_quiet_prints_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write(tmp.path(), "small.toml", SMALL);
    let o = run(&[
        "run",
        "--quiet",
        s(&scenario),
        "--out",
        s(&tmp.path().join("o")),
    ]);
    assert!(o.status.success());
    assert!(o.stdout.is_empty() && o.stderr.is_empty(), "{}", stderr(&o));
}

#[test]
fn run_replaces_a_previous_output() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let first = write(tmp.path(), "first.toml", SMALL);
    let second = write(
        tmp.path(),
        "second.toml",
        &small_with("name = \"small\"", "name = \"other\""),
    );
    assert!(
        run(&["run", "-q", s(&first), "--out", s(&out)])
            .status
            .success()
    );
    assert!(
        run(&["run", "-q", s(&second), "--out", s(&out)])
            .status
            .success()
    );
    let sum = summary_without_wall_time(&out.join("summary.json"));
    assert_eq!(sum["name"], "other");
    assert_no_leftovers(tmp.path());
}

#[test]
fn run_into_an_empty_directory_or_a_new_nested_one() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write(tmp.path(), "small.toml", SMALL);
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    assert!(
        run(&["run", "-q", s(&scenario), "--out", s(&empty)])
            .status
            .success()
    );
    assert!(empty.join("summary.json").is_file());
    let nested = tmp.path().join("a").join("b");
    assert!(
        run(&["run", "-q", s(&scenario), "--out", s(&nested)])
            .status
            .success()
    );
    assert!(nested.join("summary.json").is_file());
}

// ---------------------------------------------------------------------------------------------
// atomic output

#[test]
fn invalid_scenario_leaves_a_previous_output_unchanged() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let good = write(tmp.path(), "good.toml", SMALL);
    assert!(
        run(&["run", "-q", s(&good), "--out", s(&out)])
            .status
            .success()
    );
    let before = tree(&out);
    let summary_before = std::fs::read(out.join("summary.json")).unwrap();

    let bad = write(
        tmp.path(),
        "bad.toml",
        &small_with("mass = 1.0", "mass = -1.0"),
    );
    let o = run(&["run", s(&bad), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(&o));
    assert_eq!(
        std::fs::read(out.join("summary.json")).unwrap(),
        summary_before
    );
    assert_eq!(tree(&out), before);
    assert_no_leftovers(tmp.path());
}

#[test]
fn simulation_failure_exits_1_and_leaves_a_previous_output_unchanged() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let good = write(tmp.path(), "good.toml", SMALL);
    assert!(
        run(&["run", "-q", s(&good), "--out", s(&out)])
            .status
            .success()
    );
    let summary_before = std::fs::read(out.join("summary.json")).unwrap();
    let before = tree(&out);

    // one step cannot cover a segment
    let failing = write(
        tmp.path(),
        "failing.toml",
        &small_with("atol = 1e-10", "atol = 1e-10\nmax_steps = 1"),
    );
    let o = run(&["run", s(&failing), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(1), "stderr: {}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.starts_with("error: small: simulation failed: "),
        "{err}"
    );
    assert!(err.contains("max_steps"), "{err}");
    assert_eq!(
        std::fs::read(out.join("summary.json")).unwrap(),
        summary_before
    );
    assert_eq!(tree(&out), before);
    assert_no_leftovers(tmp.path());
}

#[test]
fn a_directory_that_is_not_ours_is_not_replaced() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write(tmp.path(), "small.toml", SMALL);
    let out = tmp.path().join("mine");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "keep me").unwrap();
    let o = run(&["run", s(&scenario), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("is not a spacearm output"),
        "{}",
        stderr(&o)
    );
    assert_eq!(entries(&out), ["notes.txt"]);
    assert_no_leftovers(tmp.path());

    // nor is a file
    let file = write(tmp.path(), "file.txt", "data");
    let o = run(&["run", s(&scenario), "--out", s(&file)]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "data");
}

// ---------------------------------------------------------------------------------------------
// paper

/// A scenario directory with two small cases, written in reverse order of their names.
fn two_cases(dir: &Path) -> PathBuf {
    let scenarios = dir.join("scenarios");
    std::fs::create_dir(&scenarios).unwrap();
    write(
        &scenarios,
        "b.toml",
        &small_with("name = \"small\"", "name = \"case-b\""),
    );
    write(
        &scenarios,
        "a.toml",
        &small_with("name = \"small\"", "name = \"case-a\"").replacen(
            "force = [0.0, 100.0]",
            "force = [50.0, 0.0]",
            1,
        ),
    );
    // not a scenario: ignored
    write(&scenarios, "README.md", "not toml");
    scenarios
}

#[test]
fn paper_runs_every_case_into_its_folder_with_an_index() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = two_cases(tmp.path());
    let out = tmp.path().join("paper");
    let o = run(&["paper", "--scenarios", s(&scenarios), "--out", s(&out)]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    assert_eq!(
        entries(&out),
        [
            "case-a",
            "case-b",
            "index.html",
            "index.json",
            "overview.png",
            "overview.svg",
            "report.html",
            "report.md"
        ]
    );
    for case in ["case-a", "case-b"] {
        assert_eq!(
            entries(&out.join(case)),
            [
                "angles.png",
                "angles.svg",
                "displacement.png",
                "displacement.svg",
                "scenario.toml",
                "spectrogram_dy.png",
                "spectrogram_dy.svg",
                "spectrum_dy.png",
                "spectrum_dy.svg",
                "summary.json",
                "timeseries.csv",
                "torques.png",
                "torques.svg",
                "view.html"
            ]
        );
        for f in [
            "displacement.png",
            "angles.png",
            "torques.png",
            "spectrogram_dy.png",
            "spectrum_dy.png",
        ] {
            let bytes = std::fs::read(out.join(case).join(f)).unwrap();
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{case}/{f} is a PNG");
        }
    }
    // the report: Markdown linking the figures, and HTML that embeds them (no external files)
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("![case-a: ender displacement](case-a/displacement.png)"),
        "{md}"
    );
    assert!(md.contains("overview.png"));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    let images = html.matches("<img ").count();
    assert_eq!(images, 1 + 2 * 5, "overview + 5 figures per case");
    assert_eq!(
        html.matches("src=\"data:image/png;base64,").count(),
        images,
        "every image embedded"
    );
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "no network references"
    );
    // index: the cases in file order, with the summaries' peak and final values
    let index: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("index.json")).unwrap()).unwrap();
    let cases = index["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    for (entry, (name, file)) in cases
        .iter()
        .zip([("case-a", "a.toml"), ("case-b", "b.toml")])
    {
        assert_eq!(entry["name"], name);
        assert_eq!(entry["scenario"], file);
        let sum = summary_without_wall_time(&out.join(name).join("summary.json"));
        assert_eq!(entry["ender_dx"], sum["ender_dx"]);
        assert_eq!(entry["ender_dy"], sum["ender_dy"]);
        assert_eq!(entry["samples"], sum["samples"]);
    }
    // the table: a header and one line per case, on stdout
    let table = stdout(&o);
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 3, "{table}");
    assert!(lines[0].starts_with("case") && lines[0].contains("peak |dy| mm"));
    assert!(lines[1].starts_with("case-a") && lines[2].starts_with("case-b"));
    assert_no_leftovers(tmp.path());
}

/// `SMALL` named `name` on a light free-floating spacecraft (20 kg: the two bases differ
/// clearly).
fn small_free(name: &str) -> String {
    format!(
        "{}\n[base]\nfree = true\nmass = 20.0\ninertia = 1.0\nmount = [0.2, 0.0]\n",
        small_with("name = \"small\"", &format!("name = \"{name}\""))
    )
}

/// The cells of the Markdown table rows of `md` that start with `| name |`, after `heading`.
fn table_row(md: &str, heading: &str, name: &str) -> Vec<String> {
    let after = &md[md.find(heading).expect("the section")..];
    let line = after
        .lines()
        .find(|l| l.starts_with(&format!("| {name} |")))
        .unwrap_or_else(|| panic!("a row for {name} in {after}"));
    line.trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_string())
        .collect()
}

#[test]
fn paper_free_compares_each_case_with_its_free_floating_case() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = two_cases(tmp.path());
    let free = tmp.path().join("free-scenarios");
    std::fs::create_dir(&free).unwrap();
    write(&free, "a.toml", &small_free("case-a"));
    write(&free, "b.toml", &small_free("case-b"));
    let out = tmp.path().join("paper");
    let args = |free: &Path, out: &Path| -> Output {
        run(&[
            "paper",
            "--scenarios",
            s(&scenarios),
            "--free",
            "--free-scenarios",
            s(free),
            "--out",
            s(out),
        ])
    };
    let o = args(&free, &out);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    let top = entries(&out);
    for e in ["free", "free_vs_prescribed.png", "free_vs_prescribed.svg"] {
        assert!(top.contains(&e.to_string()), "{top:?}");
    }
    assert_eq!(entries(&out.join("free")), ["case-a", "case-b"]);
    // the free cases are complete runs of a free base
    let csv = std::fs::read_to_string(out.join("free/case-a/timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for c in ["base_x", "base_vx", "momentum_x", "angular_momentum"] {
        assert!(header.split(',').any(|h| h == c), "{header}");
    }
    let summary: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("free/case-a/summary.json")).unwrap(),
    )
    .unwrap();
    assert!(summary["free_base"].is_object(), "{summary}");
    // index.json lists them
    let index: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("index.json")).unwrap()).unwrap();
    let names: Vec<&str> = index["free_cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["case-a", "case-b"]);
    // the report's section: one row per case whose numbers are the two summaries', and the
    // first flexible mode of the light free base above the prescribed base's (the base's
    // recoil shortens the arm's effective lever)
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let heading = "## The prescribed base against a free-floating spacecraft";
    assert!(md.contains("![ender y displacement on the prescribed base and on the free-floating spacecraft](free_vs_prescribed.png)"), "{md}");
    for case in ["case-a", "case-b"] {
        let row = table_row(&md, heading, case);
        assert_eq!(row.len(), 12, "{row:?}");
        let (fixed_hz, free_hz): (f64, f64) = (row[1].parse().unwrap(), row[2].parse().unwrap());
        assert!(free_hz > fixed_hz, "{row:?}");
        let peak = |dir: &str| -> String {
            let v: Value = serde_json::from_str(
                &std::fs::read_to_string(out.join(dir).join("summary.json")).unwrap(),
            )
            .unwrap();
            format!(
                "{:.3} mm",
                v["metrics"]["ender_dy"]["peak_abs"].as_f64().unwrap() * 1e3
            )
        };
        assert_eq!(row[5], peak(case));
        assert_eq!(row[6], peak(&format!("free/{case}")));
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(
        html.matches("<img ").count(),
        1 + 2 * 5 + 1,
        "and the comparison"
    );

    // a case without its free-floating case, a free case of no case, a case that is not free,
    // and --free-scenarios without --free: bad input, nothing written
    let refused = |files: &[(&str, String)], needle: &str| {
        let dir = tempfile::tempdir_in(tmp.path()).unwrap();
        for (f, text) in files {
            write(dir.path(), f, text);
        }
        let out = tmp.path().join("refused");
        let o = args(dir.path(), &out);
        assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{needle}: {}", stderr(&o));
        assert!(!out.exists());
    };
    refused(
        &[("a.toml", small_free("case-a"))],
        "\"case-b\" has no free-floating case",
    );
    refused(
        &[
            ("a.toml", small_free("case-a")),
            ("b.toml", small_free("case-b")),
            ("c.toml", small_free("case-c")),
        ],
        "\"case-c\" is the name of no case",
    );
    refused(
        &[
            ("a.toml", small_free("case-a")),
            (
                "b.toml",
                small_with("name = \"small\"", "name = \"case-b\""),
            ),
        ],
        "base.free: a case of the free-floating directory",
    );
    let o = run(&[
        "paper",
        "--scenarios",
        s(&scenarios),
        "--free-scenarios",
        s(&free),
        "--out",
        s(&tmp.path().join("no-free")),
    ]);
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(&o));
}

#[test]
fn paper_output_does_not_depend_on_the_number_of_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = two_cases(tmp.path());
    let (one, two) = (tmp.path().join("one"), tmp.path().join("two"));
    for (jobs, out) in [("1", &one), ("2", &two)] {
        let o = run(&[
            "paper",
            "-q",
            "--jobs",
            jobs,
            "--scenarios",
            s(&scenarios),
            "--out",
            s(out),
        ]);
        assert!(o.status.success(), "stderr: {}", stderr(&o));
        assert!(o.stdout.is_empty());
    }
    assert_eq!(tree(&one), tree(&two));
}

#[test]
fn paper_case_output_is_the_same_as_run_output() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = two_cases(tmp.path());
    let paper = tmp.path().join("paper");
    let single = tmp.path().join("single");
    assert!(
        run(&[
            "paper",
            "-q",
            "--scenarios",
            s(&scenarios),
            "--out",
            s(&paper)
        ])
        .status
        .success()
    );
    let b = scenarios.join("b.toml");
    assert!(
        run(&["run", "-q", s(&b), "--out", s(&single)])
            .status
            .success()
    );
    assert_eq!(
        std::fs::read(paper.join("case-b").join("timeseries.csv")).unwrap(),
        std::fs::read(single.join("timeseries.csv")).unwrap()
    );
}

#[test]
fn paper_with_a_bad_case_exits_2_naming_it_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = two_cases(tmp.path());
    let text =
        small_with("name = \"small\"", "name = \"case-c\"").replace("mass = 1.0", "mass = 0.0");
    write(&scenarios, "c.toml", &text);
    let out = tmp.path().join("paper");
    let o = run(&["paper", "--scenarios", s(&scenarios), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    let line = line_of(&text, "mass = 0.0");
    assert!(err.contains(&format!("c.toml:{line}:")), "{err}");
    assert!(err.contains("capture[0].mass"), "{err}");
    assert!(!out.exists());
    assert_no_leftovers(tmp.path());
}

#[test]
fn paper_with_a_failing_simulation_exits_1_naming_the_case_and_keeps_the_old_output() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = two_cases(tmp.path());
    let out = tmp.path().join("paper");
    assert!(
        run(&[
            "paper",
            "-q",
            "--scenarios",
            s(&scenarios),
            "--out",
            s(&out)
        ])
        .status
        .success()
    );
    let before = tree(&out);

    let text = small_with("name = \"small\"", "name = \"case-c\"")
        .replace("atol = 1e-10", "atol = 1e-10\nmax_steps = 1");
    write(&scenarios, "c.toml", &text);
    for jobs in ["1", "2"] {
        let o = run(&[
            "paper",
            "-j",
            jobs,
            "--scenarios",
            s(&scenarios),
            "--out",
            s(&out),
        ]);
        assert_eq!(o.status.code(), Some(1));
        let err = stderr(&o);
        assert!(err.starts_with("error: case case-c ("), "{err}");
        assert!(err.contains("simulation failed"), "{err}");
        assert_eq!(tree(&out), before);
        assert_no_leftovers(tmp.path());
    }
}

#[test]
fn paper_refuses_two_cases_with_the_same_name() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = two_cases(tmp.path());
    write(
        &scenarios,
        "c.toml",
        &small_with("name = \"small\"", "name = \"case-a\""),
    );
    let o = run(&[
        "paper",
        "--scenarios",
        s(&scenarios),
        "--out",
        s(&tmp.path().join("p")),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("c.toml") && err.contains("a.toml"), "{err}");
}

#[test]
fn paper_refuses_a_case_name_that_is_a_path() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = two_cases(tmp.path());
    write(
        &scenarios,
        "c.toml",
        &small_with("name = \"small\"", "name = \"../escape\""),
    );
    let o = run(&[
        "paper",
        "--scenarios",
        s(&scenarios),
        "--out",
        s(&tmp.path().join("p")),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("c.toml: name:"), "{}", stderr(&o));
    assert!(!tmp.path().join("escape").exists());
}

#[test]
fn paper_with_a_missing_scenario_directory_exits_2() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("nowhere");
    let o = run(&[
        "paper",
        "--scenarios",
        s(&missing),
        "--out",
        s(&tmp.path().join("p")),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(s(&missing)), "{}", stderr(&o));
}

#[test]
fn shipped_paper_scenarios_are_valid() {
    // the scenario files users copy are checked by the tests, so they never rot
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper");
    let files: Vec<String> = entries(&dir)
        .into_iter()
        .filter(|n| n.ends_with(".toml"))
        .collect();
    assert!(!files.is_empty());
    for f in files {
        let o = run(&["check", s(&dir.join(&f))]);
        assert!(o.status.success(), "{f}: {}", stderr(&o));
        assert!(stdout(&o).starts_with("ok: "), "{f}: {}", stdout(&o));
    }
}

// ---------------------------------------------------------------------------------------------
// bad input: one test per class of mistake

/// Run `text` (saved as `bad.toml`) through `run` and `check`: both exit 2 with
/// `error: …bad.toml:LINE:…` naming `key`, where LINE is the line holding `needle`; `run`
/// creates no output.
fn assert_rejected(text: &str, needle: &str, key: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let file = write(tmp.path(), "bad.toml", text);
    let line = line_of(text, needle);
    let out = tmp.path().join("out");
    for args in [
        vec!["run", s(&file), "--out", s(&out)],
        vec!["check", s(&file)],
    ] {
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        let located = format!("error: {}:{line}:", file.display());
        assert!(
            err.starts_with(&located),
            "{args:?}: expected `{located}`, got: {err}"
        );
        assert!(
            err.contains(&format!(": {key}: ")),
            "{args:?}: expected key `{key}`: {err}"
        );
        assert_eq!(err.lines().count(), 1, "one line, no backtrace: {err}");
        assert!(o.stdout.is_empty());
    }
    assert!(!out.exists());
    assert_no_leftovers(tmp.path());
}

#[test]
fn toml_syntax_error() {
    let text = small_with("output_rate = 100.0", "output_rate = = 100.0");
    assert_rejected(&text, "output_rate", "output_rate");
}

#[test]
fn unknown_key() {
    let text = small_with("mass = 1.0", "masss = 1.0");
    assert_rejected(&text, "masss", "capture[0].masss");
    let text = SMALL.replacen("mass = 2.0", "masss = 2.0", 1);
    assert_rejected(&text, "masss", "link[0].masss");
}

#[test]
fn wrong_type() {
    let text = small_with("duration = 0.5", "duration = \"long\"");
    assert_rejected(&text, "\"long\"", "duration");
}

#[test]
fn more_links_than_joints() {
    let extra_link = "[[link]]\nlength = 0.1\ncom = 0.05\nmass = 1.0\ninertia = 0.01\n\n[[joint]]\nstiffness = 250.0\n\n[joint.friction]";
    let text = small_with(
        "[[joint]]\nstiffness = 250.0\n\n[joint.friction]",
        extra_link,
    );
    // the core points at the first [[joint]] table
    let first_joint = text.find("[[joint]]").unwrap();
    let line = text[..first_joint].lines().count() + 1;
    let tmp = tempfile::tempdir().unwrap();
    let file = write(tmp.path(), "bad.toml", &text);
    let o = run(&["check", s(&file)]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.starts_with(&format!("error: {}:{line}:", file.display())),
        "{err}"
    );
    assert!(
        err.contains(": joint: ") && err.contains("3 [[link]] tables but 2 [[joint]]"),
        "{err}"
    );
}

#[test]
fn initial_rates_of_the_wrong_length() {
    let text = small_with("rates = [0.5, -0.5]", "rates = [0.5, -0.5, 0.0]");
    assert_rejected(&text, "rates =", "initial.rates");
}

#[test]
fn non_positive_mass() {
    let text = SMALL.replacen("mass = 2.0", "mass = 0.0", 1);
    assert_rejected(&text, "mass = 0.0", "link[0].mass");
}

#[test]
fn negative_inertia() {
    let text = SMALL.replacen("inertia = 0.04", "inertia = -0.04", 1);
    assert_rejected(&text, "inertia = -0.04", "link[0].inertia");
}

#[test]
fn negative_stiffness() {
    let text = SMALL.replacen("stiffness = 250.0", "stiffness = -250.0", 1);
    assert_rejected(&text, "stiffness = -250.0", "joint[0].stiffness");
}

#[test]
fn negative_friction_coefficient() {
    let text = small_with("coulomb = 0.2", "coulomb = -0.2");
    assert_rejected(&text, "coulomb = -0.2", "joint[0].friction.coulomb");
}

#[test]
fn non_finite_numbers() {
    let text = small_with("duration = 0.5", "duration = inf");
    assert_rejected(&text, "duration = inf", "duration");
    let text = SMALL.replacen("stiffness = 250.0", "stiffness = nan", 1);
    assert_rejected(&text, "stiffness = nan", "joint[0].stiffness");
}

#[test]
fn non_positive_duration() {
    let text = small_with("duration = 0.5", "duration = 0.0");
    assert_rejected(&text, "duration = 0.0", "duration");
    let text = small_with("duration = 0.5", "duration = -1.0");
    assert_rejected(&text, "duration = -1.0", "duration");
}

#[test]
fn non_positive_output_rate() {
    let text = small_with("output_rate = 100.0", "output_rate = 0.0");
    assert_rejected(&text, "output_rate", "output_rate");
}

#[test]
fn output_grid_too_large() {
    let text = small_with("duration = 0.5", "duration = 1e6").replacen(
        "output_rate = 100.0",
        "output_rate = 1e6",
        1,
    );
    assert_rejected(&text, "output_rate", "output_rate");
}

#[test]
fn load_start_outside_the_interval() {
    let text = small_with("start = 0.0", "start = 0.6");
    assert_rejected(&text, "start = 0.6", "load[0].start");
    let text = small_with("start = 0.0", "start = -0.1");
    assert_rejected(&text, "start = -0.1", "load[0].start");
}

#[test]
fn capture_time_outside_the_interval() {
    let text = small_with("time = 0.1", "time = 2.0");
    assert_rejected(&text, "time = 2.0", "capture[0].time");
}

#[test]
fn non_positive_rtol() {
    let text = small_with("rtol = 1e-8", "rtol = 0.0");
    assert_rejected(&text, "rtol", "solver.rtol");
}

#[test]
fn non_positive_atol() {
    let text = small_with("atol = 1e-10", "atol = -1e-10");
    assert_rejected(&text, "atol", "solver.atol");
}

#[test]
fn unknown_friction_model() {
    let text = small_with("model = \"stribeck-tanh\"", "model = \"sticky\"");
    assert_rejected(&text, "sticky", "joint[0].friction.model");
}

#[test]
fn unknown_solver_method() {
    let text = small_with("method = \"dop853\"", "method = \"euler\"");
    assert_rejected(&text, "euler", "solver.method");
}

#[test]
fn missing_scenario_file() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("missing.toml");
    for args in [
        vec!["run", s(&missing), "--out", s(&tmp.path().join("out"))],
        vec!["check", s(&missing)],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2));
        let err = stderr(&o);
        assert!(err.starts_with("error: cannot read scenario file"), "{err}");
        assert!(err.contains(s(&missing)), "{err}");
    }
    assert!(!tmp.path().join("out").exists());
}

// ---------------------------------------------------------------------------------------------
// arguments and help

#[test]
fn help_of_every_subcommand_exits_0() {
    for args in [
        vec!["--help"],
        vec!["run", "--help"],
        vec!["paper", "--help"],
        vec!["check", "--help"],
        vec!["help", "run"],
    ] {
        let o = run(&args);
        assert!(o.status.success(), "{args:?}");
        assert!(stdout(&o).contains("Usage: spacearm"), "{args:?}");
    }
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        vec![],
        vec!["run"],
        vec!["run", "x.toml"],
        vec!["frobnicate"],
        vec!["paper", "--out", "x", "--jobs", "0"],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(!stderr(&o).contains("panicked"), "{args:?}");
    }
}

#[test]
fn run_with_figures_draws_them_and_without_does_not() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = write(tmp.path(), "small.toml", SMALL);
    let (with, without) = (tmp.path().join("with"), tmp.path().join("without"));
    let o = run(&[
        "run",
        s(&scenario),
        "--out",
        s(&with),
        "--figures",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&["run", s(&scenario), "--out", s(&without), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        entries(&without),
        ["scenario.toml", "summary.json", "timeseries.csv"]
    );
    let listed = entries(&with);
    for f in ["displacement", "spectrogram_dy", "spectrum_dy"] {
        for ext in ["png", "svg"] {
            assert!(
                listed.contains(&format!("{f}.{ext}")),
                "{f}.{ext} in {listed:?}"
            );
        }
        let svg = std::fs::read_to_string(with.join(format!("{f}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("small"),
            "{f}.svg names the case"
        );
    }
}

#[test]
fn summary_has_metrics_and_modes() {
    let dir = tempfile::tempdir().unwrap();
    let e2 = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper/E2-I3.toml"
    );
    let out = dir.path().join("out");
    let o = run(&["run", e2, "--out", s(&out), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let m = &v["metrics"];
    assert_eq!(m["tail_s"], 1.0);
    assert_eq!(m["band_fraction"], 0.02);
    let dy = &m["ender_dy"];
    for k in [
        "peak_abs",
        "final_offset",
        "final_amplitude",
        "settling_time",
        "dominant_frequencies",
    ] {
        assert!(!dy[k].is_null(), "metrics.ender_dy.{k}");
    }
    // E2-I3 settles at the static deflection (≈ 6.4 mm, see the core's paper_cases test)
    let off = dy["final_offset"].as_f64().unwrap();
    assert!((off - 6.43e-3).abs() < 0.05e-3, "{off}");
    assert!(dy["final_amplitude"].as_f64().unwrap() < 1e-6);
    let settle = dy["settling_time"].as_f64().unwrap();
    assert!(settle > 0.5 && settle < 8.0, "{settle}");
    // modes before and after the capture: the 1 kg target lowers the first frequency
    let f0 = v["modes"][0]["frequency_hz"].as_f64().unwrap();
    let f1 = v["modes_captured"][0]["frequency_hz"].as_f64().unwrap();
    assert!(f1 < f0, "{f1} vs {f0}");
}

#[test]
fn modes_prints_a_table_and_json() {
    let e1 = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper/E1-I3.toml"
    );
    let o = run(&["modes", e1]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("with the captured target(s) attached"),
        "{}",
        stdout(&o)
    );
    let o = run(&["modes", "--json", e1]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in ["modes", "modes_captured"] {
        let list = v[key].as_array().unwrap();
        assert_eq!(list.len(), 2);
        for m in list {
            for k in [
                "frequency_hz",
                "damped_frequency_hz",
                "damping_ratio",
                "shape",
            ] {
                assert!(!m[k].is_null(), "{key}.{k}");
            }
            let (f, fd) = (
                m["frequency_hz"].as_f64().unwrap(),
                m["damped_frequency_hz"].as_f64().unwrap(),
            );
            assert!(fd < f && fd > 0.0);
        }
    }
    let o = run(&["modes", "/nonexistent.toml"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn paper_report_compares_every_statement_and_fits_the_parameters() {
    // the README's main command on the shipped cases
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper");
    let o = run(&["paper", "--scenarios", shipped, "--out", s(&out), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    // one row per statement of §3.4.1–3.4.3, each with our value and a reason
    for needle in [
        "| 3.4.1 | E1-I1 | stabilizes at 0 after | ≈ 2.5 s |",
        "| 3.4.1 | E1-I3 | frequency centre of y | 3.3 Hz |",
        "| 3.4.2 | E2-I1 | offset at 3 s: y / x | 7.5 mm / ≈ 0 mm |",
        "| 3.4.2 | E2-I3 | stabilizing time; offset y | ≈ 4 s; 11.5 mm |",
        "| 3.4.3 | E3-I1 | periodic amplitude |",
        "| 3.4.3 | E3-I3 | frequency centres of y | 2 Hz and 3.3 Hz |",
    ] {
        let line = md
            .lines()
            .find(|l| l.starts_with(needle))
            .unwrap_or_else(|| panic!("no row {needle}"));
        let cells: Vec<&str> = line.split(" | ").collect();
        assert_eq!(cells.len(), 6, "{line}");
        assert!(
            cells[4].chars().any(|c| c.is_ascii_digit()),
            "our value: {line}"
        );
        assert!(cells[5].len() > 20, "a reason: {line}");
    }
    // the fits: the stiffness that gives 4.3 Hz lies between 20 and 250 N·m/rad
    let fit = md
        .lines()
        .find(|l| l.contains("first damped mode of the bare arm = 4.3 Hz"))
        .unwrap();
    let k: f64 = fit
        .split("k = ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(k > 20.0 && k < 250.0, "{fit}");
    // the E2-I1 offset in the report is the one in its summary
    let sum = summary_without_wall_time(&out.join("E2-I1").join("summary.json"));
    let off = sum["metrics"]["ender_dy"]["final_offset"].as_f64().unwrap();
    assert!(
        md.contains(&format!("{:.3} mm / ", off * 1e3)),
        "offset {off} in the report"
    );
    // the joint fit: stiffness and viscous friction together, each fitted number checked by
    // `modes --json` and `run` of E2-I1 with the fitted joints
    assert!(md.contains("## Stiffness and damping at once: a joint fit"));
    let cell = |row: &str, i: usize| -> String {
        let line = md
            .lines()
            .find(|l| l.starts_with(row))
            .unwrap_or_else(|| panic!("no row {row}"));
        line.split(" | ").nth(i).unwrap().to_string()
    };
    let number = |text: String| -> f64 { text.split(' ').next().unwrap().parse().unwrap() };
    let k = number(cell("| `joint[*].stiffness` |", 2));
    let c = number(cell("| `joint[*].friction.viscous` |", 2));
    let f_fit = number(cell("| first damped mode 4.3 Hz (§3.4.1) |", 2));
    let y_fit = number(cell("| E2-I1 static offset 7.5 mm (§3.4.2) |", 2));
    let e2 = std::fs::read_to_string(format!("{shipped}/E2-I1.toml")).unwrap();
    let joint = format!(
        "[[joint]]\nstiffness = {k}\nfriction = {{ model = \"stribeck-tanh\", viscous = {c}, coulomb = 0.2, stribeck = 0.2 }}\n"
    );
    let link = "[[link]]\nlength = 0.15\ncom = 0.075\nmass = 2.0\ninertia = 0.04\n";
    let fitted = write(
        tmp.path(),
        "fitted.toml",
        &format!("{e2}{link}{link}{joint}{joint}"),
    );
    let o = run(&["modes", "--json", s(&fitted)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let modes: Value = serde_json::from_slice(&o.stdout).unwrap();
    let f = modes["modes"][0]["damped_frequency_hz"].as_f64().unwrap();
    // the table rounds k and B_v to 4 decimals and f to 3
    assert!((f - f_fit).abs() < 2e-3, "{f} vs {f_fit}");
    let o = run(&[
        "run",
        s(&fitted),
        "--out",
        s(&tmp.path().join("fitted")),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sum = summary_without_wall_time(&tmp.path().join("fitted").join("summary.json"));
    let y = sum["metrics"]["ender_dy"]["final_offset"].as_f64().unwrap();
    assert!((y * 1e3 - y_fit).abs() < 2e-3, "{y} vs {y_fit} mm");
    // a compromise: within 0.5 Hz and 0.5 mm of the paper's numbers (the stated joints give
    // 5.27 Hz and 4.10 mm), with softer joints and less friction than stated
    assert!(
        (f - 4.3).abs() < 0.5 && (y - 7.5e-3).abs() < 0.5e-3,
        "{f} Hz, {y} m"
    );
    assert!(
        k > 20.0 && k < 250.0 && c > 0.0 && c < 1.5,
        "k = {k}, B_v = {c}"
    );
}

/// A 4-run grid sweep over the small scenario, written next to it.
fn small_sweep(dir: &Path, extra: &str) -> PathBuf {
    write(dir, "small.toml", SMALL);
    write(
        dir,
        "sweep.toml",
        &format!(
            "scenario = \"small.toml\"\nmode = \"grid\"\n[[parameter]]\nkey = \"joint[0].stiffness\"\nvalues = [200.0, 300]\n[[parameter]]\nkey = \"link[1].mass\"\nrange = [1.0, 3.0]\ncount = 2\n{extra}"
        ),
    )
}

fn rows(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

#[test]
fn sweep_runs_every_combination_in_order() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = small_sweep(tmp.path(), "");
    let out = tmp.path().join("out");
    let o = run(&["sweep", s(&sweep), "--out", s(&out), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = rows(&out.join("results.csv"));
    assert!(
        r[0].starts_with("run,joint[0].stiffness,link[1].mass,ender_dx.peak_abs,"),
        "{}",
        r[0]
    );
    assert_eq!(r.len(), 5);
    let params: Vec<(String, String)> = r[1..]
        .iter()
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[1].to_string(), c[2].to_string())
        })
        .collect();
    assert_eq!(
        params,
        [
            ("200.0", "1.0"),
            ("200.0", "3.0"),
            ("300.0", "1.0"),
            ("300.0", "3.0")
        ]
        .map(|(a, b)| (a.to_string(), b.to_string()))
    );
    assert!(r[1..].iter().all(|l| l.ends_with(",ok")), "{r:?}");
    // a stiffer joint 1 raises the first mode
    let f = |l: &str| l.split(',').rev().nth(2).unwrap().parse::<f64>().unwrap();
    assert!(f(&r[3]) > f(&r[1]));
}

#[test]
fn sweeps_reach_the_motors_lugre_and_the_joint_states_initial_values() {
    // the examples leave initial.motor_angles and initial.bristle out (they default to the
    // links' angles and to 0): a key path into them creates them from those defaults
    let examples = format!("{}/../../scenarios/examples", env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    for (case, first, range, second, values) in [
        (
            "two-mass-slew",
            "joint[0].motor.inertia",
            "[0.01, 0.04]",
            "initial.motor_angles[0]",
            "[0.0, 0.1]",
        ),
        (
            "lugre-arm",
            "joint[0].friction.sigma0",
            "[1e3, 1e4]",
            "initial.bristle[1]",
            "[0.0, 1e-4]",
        ),
    ] {
        let sweep = write(
            tmp.path(),
            &format!("{case}-sweep.toml"),
            &format!(
                "scenario = \"{examples}/{case}.toml\"\nmode = \"grid\"\n\
                 [[parameter]]\nkey = \"{first}\"\nrange = {range}\ncount = 2\n\
                 [[parameter]]\nkey = \"{second}\"\nvalues = {values}\n"
            ),
        );
        let out = tmp.path().join(case);
        let o = run(&["sweep", s(&sweep), "--out", s(&out), "--quiet"]);
        assert!(o.status.success(), "{case}: {}", stderr(&o));
        let r = rows(&out.join("results.csv"));
        assert_eq!(r.len(), 5, "{r:?}");
        assert!(r[1..].iter().all(|l| l.ends_with(",ok")), "{r:?}");
        // the initial value changes the response
        let peak = |l: &str| l.split(',').nth(3).unwrap().parse::<f64>().unwrap();
        assert_ne!(peak(&r[1]), peak(&r[2]), "{case}: {r:?}");
    }
}

#[test]
fn sweep_shards_merge_to_the_unsharded_result_and_resume_after_a_crash() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = small_sweep(tmp.path(), "");
    let full = tmp.path().join("full");
    assert!(
        run(&["sweep", s(&sweep), "--out", s(&full), "-q"])
            .status
            .success()
    );
    let mut merged = Vec::new();
    for k in 1..=3 {
        let out = tmp.path().join(format!("shard{k}"));
        let o = run(&[
            "sweep",
            s(&sweep),
            "--out",
            s(&out),
            "--shard",
            &format!("{k}/3"),
            "-q",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        merged.extend(rows(&out.join("results.csv")).into_iter().skip(1));
    }
    merged.sort_by_key(|l| l.split(',').next().unwrap().parse::<usize>().unwrap());
    assert_eq!(merged, rows(&full.join("results.csv"))[1..]);
    // a crash after two rows and half a third: the rerun keeps two, repairs and completes
    let csv = std::fs::read_to_string(full.join("results.csv")).unwrap();
    let lines: Vec<&str> = csv.split_inclusive('\n').collect();
    let broken = tmp.path().join("broken");
    std::fs::create_dir(&broken).unwrap();
    let partial = format!(
        "{}{}{}",
        lines[0],
        lines[1],
        &lines[2][..lines[2].len() / 2]
    );
    std::fs::write(broken.join("results.csv"), partial).unwrap();
    std::fs::copy(full.join("sweep-plan.txt"), broken.join("sweep-plan.txt")).unwrap();
    std::fs::copy(
        full.join(".spacearm-output"),
        broken.join(".spacearm-output"),
    )
    .unwrap();
    let o = run(&["sweep", s(&sweep), "--out", s(&broken), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(broken.join("results.csv")).unwrap(),
        csv
    );
}

#[test]
fn sweep_refuses_a_bad_key_or_value_before_running() {
    let tmp = tempfile::tempdir().unwrap();
    for (extra, needle) in [
        (
            "[[parameter]]\nkey = \"joint[5].stiffness\"\nvalues = [1.0]\n",
            "joint[5].stiffness",
        ),
        (
            "[[parameter]]\nkey = \"link[0].masss\"\nvalues = [1.0]\n",
            "link[0].masss",
        ),
        (
            "[[parameter]]\nkey = \"link[0].mass\"\nvalues = [-1.0]\n",
            "link[0].mass",
        ),
        (
            "[[parameter]]\nkey = \"solver.method\"\nvalues = [1.0]\n",
            "solver.method",
        ),
    ] {
        let sweep = small_sweep(tmp.path(), extra);
        let out = tmp.path().join("bad");
        let o = run(&["sweep", s(&sweep), "--out", s(&out), "-q"]);
        assert_eq!(o.status.code(), Some(2), "{extra}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{}", stderr(&o));
        assert!(!out.exists(), "nothing ran");
    }
}

#[test]
fn random_sweeps_are_reproducible() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "small.toml", SMALL);
    let sweep = write(
        tmp.path(),
        "r.toml",
        "scenario = \"small.toml\"\nmode = \"random\"\nsamples = 3\nseed = 7\n[[parameter]]\nkey = \"joint[1].stiffness\"\nrange = [100.0, 400.0]\n",
    );
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    assert!(
        run(&["sweep", s(&sweep), "--out", s(&a), "-q"])
            .status
            .success()
    );
    assert!(
        run(&["sweep", s(&sweep), "--out", s(&b), "-q"])
            .status
            .success()
    );
    let (ra, rb) = (rows(&a.join("results.csv")), rows(&b.join("results.csv")));
    assert_eq!(ra, rb);
    let ks: Vec<f64> = ra[1..]
        .iter()
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert!(
        ks.iter().all(|k| (100.0..=400.0).contains(k)) && ks[0] != ks[1],
        "{ks:?}"
    );
}

/// A short scenario with a broad-band rotation-rate disturbance.
const NOISY: &str = r#"name = "noisy"
duration = 1.0
output_rate = 100.0
[initial]
rates = [0.5, 0.5]
[[base.disturbance]]
channel = "rotation_rate"
spectrum = "band"
low = 0.5
high = 10.0
rms = 0.2
seed = 1
"#;

#[test]
fn ensembles_do_not_depend_on_the_thread_count_and_follow_the_seed() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = write(tmp.path(), "noisy.toml", NOISY);
    let out = |name: &str, jobs: &str, seed: &str| {
        let dir = tmp.path().join(name);
        let o = run(&[
            "ensemble",
            s(&sc),
            "--runs",
            "6",
            "--seed",
            seed,
            "-j",
            jobs,
            "--out",
            s(&dir),
            "-q",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        dir
    };
    let (one, two, other) = (
        out("one", "1", "5"),
        out("two", "2", "5"),
        out("other", "2", "6"),
    );
    for f in [
        "ensemble.csv",
        "runs.csv",
        "psd.csv",
        "band.png",
        "psd.png",
        "band.svg",
    ] {
        assert_eq!(
            std::fs::read(one.join(f)).unwrap(),
            std::fs::read(two.join(f)).unwrap(),
            "{f}"
        );
    }
    assert_ne!(
        std::fs::read(one.join("runs.csv")).unwrap(),
        std::fs::read(other.join("runs.csv")).unwrap()
    );
    // the statistics are those of the runs: 6 rows of metrics, and a mean between p05 and p95
    let runs = rows(&one.join("runs.csv"));
    assert_eq!(runs.len(), 7);
    assert!(runs[0].starts_with("run,seed0,ender_dx.peak_abs"));
    let ens = rows(&one.join("ensemble.csv"));
    assert_eq!(ens.len(), 1 + 101);
    let last: Vec<f64> = ens[100].split(',').map(|x| x.parse().unwrap()).collect();
    let (mean, std, p05, p95) = (last[6], last[7], last[8], last[10]);
    assert!(p05 <= mean && mean <= p95 && std > 0.0, "{:?}", last);
}

#[test]
fn an_ensemble_without_disturbances_warns_and_runs_identical_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = write(tmp.path(), "small.toml", SMALL);
    let dir = tmp.path().join("e");
    let o = run(&["ensemble", s(&sc), "--runs", "3", "--out", s(&dir), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning:") && stderr(&o).contains("every run is the same"),
        "{}",
        stderr(&o)
    );
    let runs = rows(&dir.join("runs.csv"));
    assert_eq!(runs.len(), 4);
    assert!(runs[0].starts_with("run,ender_dx.peak_abs"), "{}", runs[0]);
    // run k differs from run 0 only in its index
    let metrics = |r: &str| r.split_once(',').unwrap().1.to_string();
    assert!(runs[2..].iter().all(|r| metrics(r) == metrics(&runs[1])));
    // the band has zero width: p05 == p95 for ender_dy at every sample
    for row in rows(&dir.join("ensemble.csv")).iter().skip(1) {
        let v: Vec<&str> = row.split(',').collect();
        assert_eq!(v[8], v[10], "{row}");
    }
}

#[test]
fn a_sweep_does_not_resume_a_different_sweep() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = small_sweep(tmp.path(), "");
    let out = tmp.path().join("out");
    assert!(
        run(&["sweep", s(&sweep), "--out", s(&out), "-q"])
            .status
            .success()
    );
    // the same keys, other values: same header, different plan
    let text = std::fs::read_to_string(&sweep)
        .unwrap()
        .replace("[200.0, 300]", "[150.0, 300]");
    std::fs::write(&sweep, text).unwrap();
    let before = std::fs::read(out.join("results.csv")).unwrap();
    let o = run(&["sweep", s(&sweep), "--out", s(&out), "-q"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("different sweep"), "{}", stderr(&o));
    assert_eq!(std::fs::read(out.join("results.csv")).unwrap(), before);
}

#[test]
fn one_command_does_not_replace_another_commands_output() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = two_cases(tmp.path());
    let out = tmp.path().join("paper");
    assert!(
        run(&[
            "paper",
            "--scenarios",
            s(&scenarios),
            "--out",
            s(&out),
            "-q"
        ])
        .status
        .success()
    );
    let sc = write(tmp.path(), "small.toml", SMALL);
    let o = run(&["run", s(&sc), "--out", s(&out), "-q"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(out.join("index.json").is_file(), "the paper output is kept");
}

#[test]
fn a_sweep_over_the_method_uses_each_methods_default_step() {
    // regression: the resolved scenario used to freeze the adaptive default step (the duration),
    // so switching to rk4 in a sweep ran RK4 with one step per piece
    let tmp = tempfile::tempdir().unwrap();
    write(
        tmp.path(),
        "small.toml",
        &SMALL.replace("[solver]\nmethod = \"dop853\"\n", "[solver]\n"),
    );
    let sweep = write(
        tmp.path(),
        "m.toml",
        "scenario = \"small.toml\"\n[[parameter]]\nkey = \"solver.method\"\nvalues = [\"dop853\", \"rk4\"]\n",
    );
    let out = tmp.path().join("m");
    let o = run(&["sweep", s(&sweep), "--out", s(&out), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = rows(&out.join("results.csv"));
    let peak = |l: &str| l.split(',').nth(7).unwrap().parse::<f64>().unwrap();
    let (a, b) = (peak(&r[1]), peak(&r[2]));
    assert!(
        (a - b).abs() < 1e-6 * a.abs().max(1e-3),
        "dop853 {a} vs rk4 {b}"
    );
}
