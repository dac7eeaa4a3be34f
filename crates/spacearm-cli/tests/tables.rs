//! Table files named by a scenario (`[[load]] file`, `[base.motion] file`) through the binary:
//! found relative to the scenario, written out in the resolved scenario, and every class of bad
//! table (unsorted, NaN, missing column, unreadable, too short) is exit code 2 naming the table
//! file, its line and column.

use std::path::Path;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spacearm"))
        .args(args)
        .output()
        .expect("the spacearm binary starts")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A 2-link scenario with a load table and a measured base motion, both in `data/`.
const SCENARIO: &str = r#"duration = 1.0
output_rate = 100.0

[base.motion]
file = "data/telemetry.csv"

[[load]]
file = "data/force.csv"
"#;

const FORCE: &str = "t,fx,fy,mz\n0.1,0,0,0\n0.2,0,40,0\n0.3,0,0,0\n";

/// Telemetry of a base that drifts and turns slowly (t from −0.1 to 1.1 s every 0.05 s).
fn telemetry() -> String {
    let mut s = String::from("# recorded in flight\nt, x, y, angle\n");
    for k in 0..=24 {
        let t = -0.1 + 0.05 * k as f64;
        s += &format!(
            "{t}, {}, {}, {}\n",
            0.02 * t + 0.05 * (3.0 * t).sin(),
            -0.01 * t * t,
            0.1 * (2.0 * t).sin()
        );
    }
    s
}

fn setup(dir: &Path, force: &str) -> std::path::PathBuf {
    std::fs::create_dir_all(dir.join("data")).unwrap();
    std::fs::write(dir.join("data/force.csv"), force).unwrap();
    std::fs::write(dir.join("data/telemetry.csv"), telemetry()).unwrap();
    let file = dir.join("case.toml");
    std::fs::write(&file, SCENARIO).unwrap();
    file
}

#[test]
fn tables_are_read_beside_the_scenario_and_written_out_in_the_resolved_one() {
    let tmp = tempfile::tempdir().unwrap();
    let file = setup(tmp.path(), FORCE);
    let out = tmp.path().join("out");
    // run from another directory: the tables are found relative to the scenario
    let o = Command::new(env!("CARGO_BIN_EXE_spacearm"))
        .args([
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let resolved = std::fs::read_to_string(out.join("scenario.toml")).unwrap();
    assert!(resolved.contains("[base.motion.table]") && resolved.contains("[load.table]"));
    assert!(!resolved.contains("force.csv") && !resolved.contains("telemetry.csv"));
    // the resolved scenario alone (no table files beside it) repeats the run bit for bit
    let alone = tempfile::tempdir().unwrap();
    let copy = alone.path().join("scenario.toml");
    std::fs::write(&copy, &resolved).unwrap();
    let again = alone.path().join("out");
    let o = run(&[
        "run",
        copy.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(out.join("timeseries.csv")).unwrap(),
        std::fs::read(again.join("timeseries.csv")).unwrap()
    );
}

#[test]
fn every_class_of_bad_table_is_exit_2_with_its_file_line_and_column() {
    let cases = [
        (
            "unsorted",
            "t,fx,fy,mz\n0.1,0,0,0\n0.3,0,0,0\n0.2,0,0,0\n",
            "4:1",
            "times must increase strictly",
        ),
        (
            "NaN",
            "t,fx,fy,mz\n0.1,0,0,0\n0.2,0,nan,0\n",
            "3:7",
            "must be a finite number",
        ),
        (
            "missing column",
            "t,fx,mz\n0.1,0,0\n0.2,0,0\n",
            "1:0",
            "missing column \"fy\"",
        ),
        (
            "too short",
            "t,fx,fy,mz\n0.1,0,0,0\n",
            "2:0",
            "the table needs at least 2",
        ),
        (
            "not a number",
            "t,fx,fy,mz\n0.1,0,0,0\n0.2,0,0,1e\n",
            "3:9",
            "not a number",
        ),
    ];
    for (class, force, at, message) in cases {
        let tmp = tempfile::tempdir().unwrap();
        let file = setup(tmp.path(), force);
        let out = tmp.path().join("out");
        for args in [
            vec!["check", file.to_str().unwrap()],
            vec![
                "run",
                file.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
        ] {
            let o = run(&args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{class}: {err}");
            let table = tmp.path().join("data/force.csv");
            let located = format!("error: {}:{at}: load[0].file: ", table.display());
            assert!(
                err.starts_with(&located),
                "{class}: expected `{located}`: {err}"
            );
            assert!(err.contains(message), "{class}: {err}");
            assert_eq!(err.lines().count(), 1, "{class}: one line: {err}");
        }
        assert!(!out.exists(), "{class}: no output");
    }
    // unreadable: the scenario's `file` key, and the file the OS could not open
    let tmp = tempfile::tempdir().unwrap();
    let file = setup(tmp.path(), FORCE);
    std::fs::remove_file(tmp.path().join("data/force.csv")).unwrap();
    let o = run(&["check", file.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with(&format!("error: {}:8:", file.display())),
        "{err}"
    );
    assert!(
        err.contains("load[0].file: cannot read table file") && err.contains("force.csv"),
        "{err}"
    );
}
