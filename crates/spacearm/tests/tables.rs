//! Measured inputs: the not-a-knot spline against SciPy's `CubicSpline`, and tables read from
//! files through the scenario reader (located errors, the resolved file reads no file).
//!
//! The SciPy values come from `tools/scipy/generate_spline_reference.py` (committed as
//! `tests/data/scipy_spline.json`); these tests need no Python.

use serde_json::Value;
use spacearm::scenario::{TableFile, load_str, load_str_with};
use spacearm::tables::CubicSpline;
use spacearm::{Load, Model};

fn vecf(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn splines_match_scipy_cubic_spline_not_a_knot() {
    let path = format!(
        "{}/tests/data/scipy_spline.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let data: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let cases = data["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 5);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let (t, y, x) = (vecf(&c["t"]), vecf(&c["y"]), vecf(&c["x"]));
        let s = CubicSpline::new(&t, &y);
        let (v, d1, d2) = (vecf(&c["value"]), vecf(&c["first"]), vecf(&c["second"]));
        // The two solve the same (well-conditioned) tridiagonal system with different
        // eliminations, so they agree to rounding of the slopes, amplified by 1/Δt in the
        // derivatives: scale each derivative's error by the largest |value| of that order.
        let scale = |r: &[f64]| r.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        let (s0, s1, s2) = (scale(&v), scale(&d1), scale(&d2));
        let mut worst = [0.0f64; 3];
        for k in 0..x.len() {
            let [a, b, cc] = s.eval(x[k]);
            worst[0] = worst[0].max((a - v[k]).abs() / s0);
            worst[1] = worst[1].max((b - d1[k]).abs() / s1);
            worst[2] = worst[2].max((cc - d2[k]).abs() / s2);
        }
        eprintln!(
            "{name}: worst scaled errors {:.1e} {:.1e} {:.1e}",
            worst[0], worst[1], worst[2]
        );
        for k in 0..x.len() {
            let [a, b, cc] = s.eval(x[k]);
            assert!(
                (a - v[k]).abs() <= 1e-12 * s0,
                "{name}: value at {}: {a} vs {}",
                x[k],
                v[k]
            );
            assert!(
                (b - d1[k]).abs() <= 1e-11 * s1,
                "{name}: s' at {}: {b} vs {}",
                x[k],
                d1[k]
            );
            assert!(
                (cc - d2[k]).abs() <= 1e-10 * s2,
                "{name}: s'' at {}: {cc} vs {}",
                x[k],
                d2[k]
            );
        }
    }
}

const LOAD_FILE: &str =
    "# a measured load\nt, fx, fy, mz\n0.1, 0, 0, 0\n0.2, 10, -5, 0.5\n0.3, 0, 0, 0\n";

fn scenario_with_load(table_key: &str) -> String {
    format!("duration = 1.0\noutput_rate = 100.0\n[[load]]\n{table_key}\n")
}

fn reader(
    files: &'static [(&'static str, &'static str)],
) -> impl FnMut(&str) -> Result<TableFile, String> {
    move |name: &str| {
        files
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(n, text)| TableFile {
                path: format!("dir/{n}"),
                text: text.to_string(),
            })
            .ok_or_else(|| {
                format!("cannot read table file `dir/{name}`: No such file or directory")
            })
    }
}

#[test]
fn a_load_file_becomes_a_table_written_out_in_the_resolved_scenario() {
    let text = scenario_with_load("file = \"force.csv\"");
    let m = load_str_with(
        &text,
        "dir/case.toml",
        &mut reader(&[("force.csv", LOAD_FILE)]),
    )
    .unwrap();
    let Load::Table(t) = &m.loads[0] else {
        panic!("a table load")
    };
    assert_eq!(t.table.times, vec![0.1, 0.2, 0.3]);
    assert_eq!(t.table.channels[1], vec![0.0, -5.0, 0.0]);
    // the resolved scenario has the table written out and gives the same model without files
    let resolved = m.to_toml();
    assert!(
        resolved.contains("[load.table]") && !resolved.contains("force.csv"),
        "{resolved}"
    );
    let again = load_str(&resolved, "resolved.toml").unwrap();
    assert_eq!(again.loads, m.loads);
    assert_eq!(Model::new(&m.to_scenario()).unwrap(), m);
}

#[test]
fn table_file_mistakes_name_the_table_file_its_line_and_column() {
    let text = scenario_with_load("file = \"force.csv\"");
    let cases: [(&'static str, &str); 5] = [
        // unsorted, NaN, missing column, too short
        (
            "t,fx,fy,mz\n0,0,0,0\n0.2,1,1,1\n0.1,1,1,1\n",
            "dir/force.csv:4:1: load[0].file: column \"t\": times must increase strictly",
        ),
        (
            "t,fx,fy,mz\n0,0,NaN,0\n1,1,1,1\n",
            "dir/force.csv:2:5: load[0].file: column \"fy\": must be a finite number",
        ),
        (
            "t,fx,mz\n0,0,0\n",
            "dir/force.csv:1:0: load[0].file: missing column \"fy\"",
        ),
        (
            "t,fx,fy,mz\n0,0,0,0\n",
            "dir/force.csv:2:0: load[0].file: 1 rows; the table needs at least 2",
        ),
        (
            "t,fx,fy,mz\n0,0,0,0\n1,x,0,0\n",
            "dir/force.csv:3:3: load[0].file: column \"fx\": not a number: \"x\"",
        ),
    ];
    for (csv, expected) in cases {
        let files: &'static [(&'static str, &'static str)] =
            Box::leak(Box::new([("force.csv", csv)]));
        let e = load_str_with(&text, "dir/case.toml", &mut reader(files)).unwrap_err();
        assert!(
            e.to_string().starts_with(expected),
            "{e}\nexpected {expected}"
        );
    }
    // unreadable: located at the `file` key of the scenario
    let e = load_str_with(&text, "dir/case.toml", &mut reader(&[])).unwrap_err();
    assert_eq!(
        (e.file.as_str(), e.line, e.key.as_str()),
        ("dir/case.toml", 4, "load[0].file")
    );
    assert!(e.message.contains("No such file"), "{e}");
    // a scenario given as text reads no file
    let e = load_str(&text, "case.toml").unwrap_err();
    assert!(e.message.contains("load the scenario from its file"), "{e}");
}

#[test]
fn a_load_table_excludes_the_keys_of_a_pulse() {
    for key in [
        "start = 0.1",
        "duration = 0.1",
        "force = [1.0, 0.0]",
        "moment = 1.0",
        "shape = \"half-sine\"",
    ] {
        let text = scenario_with_load(&format!("file = \"force.csv\"\n{key}"));
        let e = load_str_with(
            &text,
            "dir/case.toml",
            &mut reader(&[("force.csv", LOAD_FILE)]),
        )
        .unwrap_err();
        let name = key.split(' ').next().unwrap();
        assert_eq!(e.key, format!("load[0].{name}"), "{e}");
        assert_eq!(e.line, 5, "{e}");
        assert!(e.message.contains("exclusive with `file`"), "{e}");
    }
    let e = load_str(&scenario_with_load("start = 0.1"), "c.toml").unwrap_err();
    assert!(
        e.key == "load[0].duration" && e.message.contains("missing"),
        "{e}"
    );
    let e = load_str(
        &scenario_with_load("start = 0.1\nduration = 0.1\nshape = \"square\""),
        "c.toml",
    )
    .unwrap_err();
    assert!(
        e.message
            .contains("expected one of \"rectangle\", \"half-sine\""),
        "{e}"
    );
}

const MOTION_FILE: &str = "t,x,y,angle\n-0.5,0,0,0\n0.0,0.01,0.0,0.001\n0.5,0.04,0.01,0.004\n1.0,0.09,0.0,0.009\n1.5,0.16,-0.01,0.016\n";

fn scenario_with_motion(extra: &str, duration: f64) -> String {
    format!(
        "duration = {duration}\noutput_rate = 100.0\n[base]\n{extra}\n[base.motion]\nfile = \"telemetry.csv\"\n"
    )
}

#[test]
fn a_measured_base_motion_is_exclusive_and_must_cover_the_run() {
    let files: &'static [(&str, &str)] = &[("telemetry.csv", MOTION_FILE)];
    let m = load_str_with(
        &scenario_with_motion("", 1.5),
        "dir/c.toml",
        &mut reader(files),
    )
    .unwrap();
    // x = 0.04 (t + ½)², θ₀ = 0.004 (t + ½)²: a not-a-knot spline reproduces parabolas
    let s = m.base.state(0.7);
    assert!((s.accel_w[0] - 0.08).abs() < 1e-12, "{:?}", s.accel_w);
    assert!(
        (s.velocity_w[0] - 0.096).abs() < 1e-12,
        "{:?}",
        s.velocity_w
    );
    assert!(
        (s.angle - 0.00576).abs() < 1e-15 && (s.rate - 0.0096).abs() < 1e-14,
        "{s:?}"
    );
    assert!((s.alpha - 0.008).abs() < 1e-13, "{s:?}");
    assert_eq!(Model::new(&m.to_scenario()).unwrap(), m);
    for extra in ["velocity = [1.0, 0.0]", "acceleration = [1.0, 0.0]"] {
        let e = load_str_with(
            &scenario_with_motion(extra, 1.0),
            "dir/c.toml",
            &mut reader(files),
        )
        .unwrap_err();
        assert!(e.message.contains("exclusive with [base.motion]"), "{e}");
    }
    let text =
        scenario_with_motion("", 1.0) + "[base.rotation]\nrate_amplitude = 0.1\nfrequency = 1.0\n";
    let e = load_str_with(&text, "dir/c.toml", &mut reader(files)).unwrap_err();
    assert_eq!(e.key, "base.rotation", "{e}");
    // the run [0, 2] is longer than the table [−0.5, 1.5]: named at the `file` key
    let e = load_str_with(
        &scenario_with_motion("", 2.0),
        "dir/c.toml",
        &mut reader(files),
    )
    .unwrap_err();
    assert_eq!((e.key.as_str(), e.line), ("base.motion.file", 6), "{e}");
    assert!(
        e.message.contains("the run must lie inside the table"),
        "{e}"
    );
}

/// Regression: with a measured base motion the `base_x`, `base_y` columns were 0 at every
/// sample (the prescribed base's position ignored the table, found by the Pinocchio reference of
/// `tests/pinocchio_inputs.rs`); they are the table's x and y, exactly so at its rows.
#[test]
fn base_position_columns_follow_a_measured_motion() {
    let files: &'static [(&str, &str)] = &[("telemetry.csv", MOTION_FILE)];
    let text = scenario_with_motion("", 1.5);
    let m = load_str_with(&text, "dir/c.toml", &mut reader(files)).unwrap();
    let sim = spacearm::simulate(&m).unwrap();
    let col = |k: &str| sim.trajectory.column(k).unwrap();
    // rows t = 0, 0.5, 1, 1.5 of MOTION_FILE are samples 0, 50, 100, 150
    for (k, x, y) in [
        (0, 0.01, 0.0),
        (50, 0.04, 0.01),
        (100, 0.09, 0.0),
        (150, 0.16, -0.01),
    ] {
        let (bx, by) = (col("base_x")[k], col("base_y")[k]);
        assert!(
            (bx - x).abs() < 1e-15 && (by - y).abs() < 1e-15,
            "{k}: ({bx}, {by})"
        );
    }
}
