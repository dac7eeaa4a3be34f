//! End-to-end tests of `spacearm fit`: the issue's flags, fields, files and exit codes.

use std::path::PathBuf;
use std::process::{Command, Output};

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use serde_json::Value;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spacearm"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn paper(case: &str) -> String {
    format!(
        "{}/../../scenarios/paper/{case}.toml",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// A short case of the paper's arm with joint stiffness `k`: locked while moving, then a load
/// pulse.
fn arm(k: f64) -> String {
    let link = "[[link]]\nlength = 0.15\ncom = 0.075\nmass = 2.0\ninertia = 0.04\n";
    let joint = format!(
        "[[joint]]\nstiffness = {k:?}\n[joint.friction]\nmodel = \"stribeck-tanh\"\nviscous = 1.5\ncoulomb = 0.2\nstribeck = 0.2\n"
    );
    format!(
        "name = \"synthetic\"\nduration = 1.0\noutput_rate = 200.0\n[initial]\nrates = [2.0, 2.0]\n[[load]]\nstart = 0.4\nduration = 0.1\nforce = [0.0, 50.0]\n{link}{link}{joint}{joint}"
    )
}

/// A standard normal draw (Box–Muller on two uniform (0, 1] numbers).
fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u = |r: &mut ChaCha8Rng| ((r.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
    let (a, b) = (u(rng), u(rng));
    (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
}

/// The folder of one test: the arm at stiffness `k` (the truth) as `truth.toml`, the arm at
/// the paper's 250 N·m/rad as `guess.toml`, and `measured.csv`: every 3rd sample of the
/// truth's `theta1` and `ender_dy` with Gaussian noise of 2 % of each one's spread, a few
/// cells missing.
fn setup(k: f64) -> (tempfile::TempDir, PathBuf, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let truth = dir.path().join("truth.toml");
    let guess = dir.path().join("guess.toml");
    std::fs::write(&truth, arm(k)).unwrap();
    std::fs::write(&guess, arm(250.0)).unwrap();
    let out = dir.path().join("truth");
    let o = run(&[
        "run",
        "-q",
        truth.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (ct, c1, cy) = (col("t"), col("theta1"), col("ender_dy"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .step_by(3)
        .collect();
    let spread = |c: usize| {
        let v: Vec<f64> = rows.iter().map(|r| r[c]).collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let (s1, sy) = (spread(c1), spread(cy));
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut csv = String::from("t,theta1,ender_dy\n");
    for (k, r) in rows.iter().enumerate() {
        let a = r[c1] + 0.02 * s1 * gauss(&mut rng);
        let b = r[cy] + 0.02 * sy * gauss(&mut rng);
        let b = if k % 11 == 4 {
            "NaN".to_string()
        } else {
            b.to_string()
        };
        csv.push_str(&format!("{},{a},{b}\n", r[ct]));
    }
    let data = dir.path().join("measured.csv");
    std::fs::write(&data, csv).unwrap();
    (dir, guess, data)
}

fn json_of(o: &Output) -> Value {
    serde_json::from_str(&stdout(o)).unwrap_or_else(|e| panic!("{e}: {}", stdout(o)))
}

#[test]
fn fit_recovers_a_stiffness_from_noisy_data_with_the_specified_fields() {
    let (dir, guess, data) = setup(310.0);
    let o = run(&[
        "fit",
        guess.to_str().unwrap(),
        "--data",
        data.to_str().unwrap(),
        "--parameter",
        "joint[*].stiffness=50:2000",
        "--parameter",
        "joint[0].friction.viscous",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json_of(&o);
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "converged",
            "correlation",
            "cost",
            "evaluations",
            "iterations",
            "parameters",
            "rms_residual",
            "warnings"
        ]
    );
    assert_eq!(v["converged"], true);
    let names: Vec<&str> = v["parameters"]
        .as_object()
        .unwrap()
        .keys()
        .map(|k| k.as_str())
        .collect();
    assert_eq!(names, ["joint[*].stiffness", "joint[0].friction.viscous"]);
    for (key, truth, initial) in [
        ("joint[*].stiffness", 310.0, 250.0),
        ("joint[0].friction.viscous", 1.5, 1.5),
    ] {
        let p = &v["parameters"][key];
        let mut fields: Vec<&str> = p.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        fields.sort_unstable();
        assert_eq!(fields, ["ci95", "initial", "stderr", "value"]);
        assert_eq!(p["initial"].as_f64().unwrap(), initial);
        let (lo, hi) = (
            p["ci95"][0].as_f64().unwrap(),
            p["ci95"][1].as_f64().unwrap(),
        );
        let (x, se) = (p["value"].as_f64().unwrap(), p["stderr"].as_f64().unwrap());
        // one seeded draw: the 95 % interval holds the truth (the coverage rate over seeds is
        // spacearm-study's tests/fit.rs); it is x ± t·se with t ≈ 1.97 for ~130 residuals
        assert!(
            lo < truth && truth < hi,
            "{key}: {truth} not in [{lo}, {hi}]"
        );
        assert!(
            ((hi - x) / se - 1.97).abs() < 0.02,
            "{key}: {lo} {x} {hi} {se}"
        );
        assert!(((x - lo) / se - 1.97).abs() < 0.02);
    }
    let c = &v["correlation"];
    assert_eq!(c[0][0].as_f64().unwrap(), 1.0);
    assert_eq!(c[0][1], c[1][0]);
    assert!(c[0][1].as_f64().unwrap().abs() < 1.0);
    // residuals scaled by each signal's measured spread: rms ≈ the 2 % noise
    let rms = v["rms_residual"].as_f64().unwrap();
    assert!((0.015..0.025).contains(&rms), "{rms}");
    assert!(v["iterations"].as_u64().unwrap() >= 1);
    assert!(v["evaluations"].as_u64().unwrap() > v["iterations"].as_u64().unwrap());
    drop(dir);
}

#[test]
fn fit_out_writes_the_fitted_scenario_fit_json_and_the_figures() {
    let (dir, guess, data) = setup(310.0);
    let out = dir.path().join("fitted");
    let o = run(&[
        "fit",
        guess.to_str().unwrap(),
        "--data",
        data.to_str().unwrap(),
        "--parameter",
        "joint[*].stiffness",
        "--signals",
        "ender_dy",
        "--json",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o), "", "-q prints nothing but errors");
    let printed = json_of(&o);
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fit.json")).unwrap()).unwrap();
    assert_eq!(printed, written);
    let mut files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort_unstable();
    assert_eq!(
        files,
        [
            ".spacearm-output",
            "fit.json",
            "fit.png",
            "fit.svg",
            "scenario.toml"
        ]
    );
    // the fitted scenario is a scenario, with the fitted value at both joints
    let k = written["parameters"]["joint[*].stiffness"]["value"]
        .as_f64()
        .unwrap();
    let text = std::fs::read_to_string(out.join("scenario.toml")).unwrap();
    let scenario: toml::Table = text.parse().unwrap();
    for j in scenario["joint"].as_array().unwrap() {
        assert_eq!(j["stiffness"].as_float().unwrap(), k);
    }
    let o = run(&["check", out.join("scenario.toml").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    // a second fit replaces its own output
    let o = run(&[
        "fit",
        guess.to_str().unwrap(),
        "--data",
        data.to_str().unwrap(),
        "--parameter",
        "joint[*].stiffness",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("joint[*].stiffness"), "{}", stdout(&o));
}

#[test]
fn targets_alone_fit_the_papers_frequency_without_data() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fitted");
    let o = run(&[
        "fit",
        &paper("E2-I1"),
        "--parameter",
        "joint[*].stiffness=20:2000",
        "--target",
        "modes[0].damped_frequency_hz=4.3",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json_of(&o);
    assert_eq!(v["converged"], true);
    // one target, one parameter: no degrees of freedom, so no standard error, and it says so
    assert!(v["parameters"]["joint[*].stiffness"]["stderr"].is_null());
    assert!(
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("no degrees of freedom")),
        "{v}"
    );
    // the fitted scenario's first damped mode is the target, by `modes --json` itself
    let o = run(&[
        "modes",
        "--json",
        out.join("scenario.toml").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let f = json_of(&o)["modes"][0]["damped_frequency_hz"]
        .as_f64()
        .unwrap();
    assert!((f - 4.3).abs() < 1e-6, "{f}");
    assert!(!out.join("fit.png").exists(), "no signals, no figure");
}

#[test]
fn a_fit_that_does_not_converge_exits_1_with_its_last_state() {
    let (dir, guess, data) = setup(310.0);
    let out = dir.path().join("fitted");
    let o = run(&[
        "fit",
        guess.to_str().unwrap(),
        "--data",
        data.to_str().unwrap(),
        "--parameter",
        "joint[*].stiffness",
        "--max-iterations",
        "1",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v = json_of(&o);
    assert_eq!(v["converged"], false);
    assert_eq!(v["iterations"], 1);
    assert!(v["parameters"]["joint[*].stiffness"]["value"].is_f64());
    assert!(
        v["warnings"][0]
            .as_str()
            .unwrap()
            .contains("did not converge")
    );
    assert!(stderr(&o).contains("did not converge"), "{}", stderr(&o));
    assert!(!out.exists(), "a failed fit writes no output");
}

#[test]
fn bad_input_is_exit_2_with_a_clear_message() {
    let (dir, guess, data) = setup(300.0);
    let d = dir.path();
    let write = |name: &str, text: &str| -> String {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    let g = guess.to_str().unwrap();
    let data = data.to_str().unwrap();
    let outside = write("outside.csv", "t,ender_dy\n0.5,0.001\n1.5,0.002\n");
    let unknown = write("unknown.csv", "t,ender_dz\n0.1,0.0\n0.2,1.0\n");
    let short = write("short.csv", "t,ender_dy\n0.1,0.001\n");
    let unordered = write("unordered.csv", "t,ender_dy\n0.2,0.001\n0.1,0.002\n");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--data", data, "--parameter", "joint[0].stiffnes"],
            "joint[0].stiffnes",
        ),
        (
            vec!["--data", data, "--parameter", "joint[0].friction.model"],
            "joint[0].friction.model",
        ),
        (
            vec!["--data", data, "--parameter", "joint[5].stiffness"],
            "joint[5].stiffness",
        ),
        (
            vec!["--data", &unknown, "--parameter", "joint[0].stiffness"],
            "ender_dz",
        ),
        (
            vec!["--data", &outside, "--parameter", "joint[0].stiffness"],
            "outside the run",
        ),
        (
            vec!["--data", &unordered, "--parameter", "joint[0].stiffness"],
            "unordered.csv",
        ),
        (
            vec![
                "--data",
                &short,
                "--parameter",
                "joint[0].stiffness",
                "--parameter",
                "joint[1].stiffness",
                "--weights",
                "ender_dy=1",
            ],
            "at least as many residuals as parameters",
        ),
        (
            vec![
                "--data",
                data,
                "--parameter",
                "joint[0].stiffness",
                "--signals",
                "theta2",
            ],
            "theta2",
        ),
        (
            vec![
                "--parameter",
                "joint[0].stiffness",
                "--target",
                "modes[9].frequency_hz=4",
            ],
            "modes[9].frequency_hz",
        ),
        (
            vec![
                "--parameter",
                "joint[0].stiffness",
                "--target",
                "modes[0].frequency_hz=abc",
            ],
            "finite number",
        ),
        (vec!["--parameter", "joint[0].stiffness=300:400"], "inside"),
        (vec!["--parameter", "joint[0].stiffness"], "nothing to fit"),
        (
            vec![
                "--data",
                data,
                "--parameter",
                "joint[0].stiffness",
                "--weights",
                "ender_dx=2",
            ],
            "ender_dx",
        ),
        (
            vec![
                "--data",
                "/nonexistent/m.csv",
                "--parameter",
                "joint[0].stiffness",
            ],
            "m.csv",
        ),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["fit", g];
        args.extend(&extra);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.starts_with("error: "), "{extra:?}: {e}");
        assert!(e.contains(needle), "{extra:?}: expected {needle:?} in {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
}

#[test]
fn the_result_does_not_depend_on_the_number_of_threads() {
    let (_dir, guess, data) = setup(280.0);
    let fit = |jobs: &str| {
        let o = run(&[
            "fit",
            guess.to_str().unwrap(),
            "--data",
            data.to_str().unwrap(),
            "--parameter",
            "joint[0].stiffness",
            "--parameter",
            "joint[1].stiffness",
            "--json",
            "-j",
            jobs,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        stdout(&o)
    };
    assert_eq!(fit("1"), fit("2"));
}

/// The words of a shell command line: blanks split, '…' quotes, `\` newline continues.
fn shell_words(command: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut word: Option<String> = None;
    let mut quoted = false;
    for c in command.replace("\\\n", " ").chars() {
        match c {
            '\'' => {
                quoted = !quoted;
                word.get_or_insert_with(String::new);
            }
            c if c.is_whitespace() && !quoted => words.extend(word.take()),
            c => word.get_or_insert_with(String::new).push(c),
        }
    }
    words.extend(word);
    words
}

#[test]
fn the_worked_example_is_what_the_docs_show() {
    // every `spacearm fit` command of docs/identification.md followed by a text block, run
    // from the repository root: each line shown is a line it prints
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let doc = std::fs::read_to_string(format!("{root}/docs/identification.md")).unwrap();
    let blocks: Vec<&str> = doc.split("```").collect();
    let mut checked = 0;
    for pair in blocks.windows(3) {
        let (Some(command), Some(shown)) =
            (pair[0].strip_prefix("sh\n"), pair[2].strip_prefix("text\n"))
        else {
            continue;
        };
        if !command.starts_with("spacearm fit ") || pair[1].trim() != "" {
            continue;
        }
        let words = shell_words(command);
        let out = tempfile::tempdir().unwrap();
        let mut args: Vec<String> = words[1..].to_vec();
        // `--out out/fit` goes to a temporary folder
        if let Some(i) = args.iter().position(|a| a == "--out") {
            args[i + 1] = out.path().join("fit").to_string_lossy().into_owned();
        }
        let o = Command::new(env!("CARGO_BIN_EXE_spacearm"))
            .args(&args)
            .current_dir(root)
            .output()
            .unwrap();
        assert!(o.status.success(), "{command}: {}", stderr(&o));
        let printed = stdout(&o);
        for line in shown.lines() {
            assert!(
                printed.lines().any(|l| l == line),
                "{command}\nshows\n{line}\nbut prints\n{printed}"
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 4, "the page's four examples");
}
