//! End-to-end tests of the analysis commands: `modes`, `frf`, `linearize`.

use std::process::{Command, Output};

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

/// The issue's arm: viscous-coulomb friction (F_c = 0.5, v_ε = 1e-3) on the paper's links.
const COULOMB: &str = r#"duration = 1.0
output_rate = 1000.0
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
friction = { model = "viscous-coulomb", viscous = 0.3, coulomb = 0.5, smoothing = 1e-3 }
[[joint]]
stiffness = 250.0
friction = { model = "viscous-coulomb", viscous = 0.3, coulomb = 0.5, smoothing = 1e-3 }
"#;

fn modes_json(args: &[&str]) -> Value {
    let o = run(args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

#[test]
fn modes_json_has_the_linearization_the_poles_and_the_modes() {
    let v = modes_json(&["modes", "--json", &paper("E1-I3")]);
    assert_eq!(v["linearization"], "tangent");
    for (poles, modes) in [("poles", "modes"), ("poles_captured", "modes_captured")] {
        let poles = v[poles].as_array().unwrap();
        assert_eq!(poles.len(), 4);
        let mags: Vec<f64> = poles
            .iter()
            .map(|p| {
                p["real"]
                    .as_f64()
                    .unwrap()
                    .hypot(p["imag"].as_f64().unwrap())
            })
            .collect();
        assert!(
            mags.windows(2).all(|w| w[0] <= w[1]),
            "sorted by |λ|: {mags:?}"
        );
        let list = v[modes].as_array().unwrap();
        assert_eq!(list.len(), 2);
        for m in list {
            let mut keys: Vec<&str> = m.as_object().unwrap().keys().map(|k| k.as_str()).collect();
            keys.sort_unstable();
            assert_eq!(
                keys,
                [
                    "damped_frequency_hz",
                    "damping_ratio",
                    "frequency_hz",
                    "shape"
                ]
            );
            let (f, fd) = (
                m["frequency_hz"].as_f64().unwrap(),
                m["damped_frequency_hz"].as_f64().unwrap(),
            );
            assert!(fd > 0.0 && fd < f);
            // f_d is |Im λ|/2π of one of the poles
            assert!(poles.iter().any(|p| {
                (p["imag"].as_f64().unwrap().abs() / (2.0 * std::f64::consts::PI) - fd).abs()
                    < 1e-12 * fd
            }));
        }
    }
    // no capture: no captured keys
    let v = modes_json(&["modes", "--json", &paper("E1-I1")]);
    assert!(v.get("modes_captured").is_none() && v.get("poles_captured").is_none());
}

#[test]
fn modes_of_coulomb_friction_are_overdamped_by_tangent_and_ring_by_equivalent() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("coulomb.toml");
    std::fs::write(&file, COULOMB).unwrap();
    let f = file.to_str().unwrap();
    let v = modes_json(&["modes", "--json", f]);
    for m in v["modes"].as_array().unwrap() {
        // ζ is never clamped: two real poles give (|λ₁| + |λ₂|)/(2√(λ₁λ₂)) > 1
        assert!(m["damping_ratio"].as_f64().unwrap() > 2.0, "{m}");
        assert_eq!(m["damped_frequency_hz"], 0.0);
    }
    let v = modes_json(&[
        "modes",
        "--json",
        f,
        "--linearization",
        "equivalent",
        "--amplitude",
        "1",
    ]);
    assert_eq!(v["linearization"], "equivalent");
    assert_eq!(v["amplitude"], 1.0);
    let first = &v["modes"][0];
    assert!(first["damping_ratio"].as_f64().unwrap() < 0.1, "{first}");
    let v = modes_json(&["modes", "--json", f, "--linearization", "viscous"]);
    assert_eq!(v["linearization"], "viscous");
    assert!(v["modes"][0]["damping_ratio"].as_f64().unwrap() < 0.05);
}

#[test]
fn modes_refuses_a_bad_linearization_with_exit_2() {
    let e1 = paper("E1-I1");
    for (args, says) in [
        (vec!["--linearization", "equivalent"], "--amplitude"),
        (
            vec!["--linearization", "equivalent", "--amplitude", "-1"],
            "positive",
        ),
        (
            vec!["--amplitude", "1"],
            "only to `--linearization equivalent`",
        ),
        (vec!["--linearization", "secant"], "secant"),
    ] {
        let mut all = vec!["modes", e1.as_str()];
        all.extend(args);
        let o = run(&all);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{all:?}: {}", stderr(&o));
    }
}

fn summary_of(case: &str) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = run(&[
        "run",
        &paper(case),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn e1_cases_report_the_first_damped_mode_first_and_nothing_below_two_bins() {
    for case in ["E1-I1", "E1-I2", "E1-I3", "E3-I1"] {
        let v = summary_of(case);
        let (duration, rate) = (
            v["duration"].as_f64().unwrap(),
            v["output_rate"].as_f64().unwrap(),
        );
        let samples = v["samples"].as_f64().unwrap();
        let two_bins = 2.0 * rate / samples;
        for signal in ["ender_dx", "ender_dy"] {
            for p in v["metrics"][signal]["dominant_frequencies"]
                .as_array()
                .unwrap()
            {
                let f = p["frequency_hz"].as_f64().unwrap();
                assert!(
                    f >= two_bins,
                    "{case} {signal}: {f} Hz below 2 bins ({two_bins} Hz)"
                );
            }
        }
        if case.starts_with("E1") {
            // the arm after its captures (E1-I3 captures at 0.2 s)
            let modes = if v["modes_captured"].is_null() {
                &v["modes"]
            } else {
                &v["modes_captured"]
            };
            let fd = modes[0]["damped_frequency_hz"].as_f64().unwrap();
            let first = v["metrics"]["ender_dy"]["dominant_frequencies"][0]["frequency_hz"]
                .as_f64()
                .unwrap();
            // within one bin of the record (1/duration)
            assert!(
                (first - fd).abs() < 1.0 / duration,
                "{case}: {first} Hz vs f_d = {fd} Hz"
            );
        }
    }
}

#[test]
fn an_unsettled_signal_has_a_null_settling_time() {
    // E3: the base keeps rotating, so y never settles into a ±2 % band
    let v = summary_of("E3-I1");
    let dy = &v["metrics"]["ender_dy"];
    assert!(dy["settling_time"].is_null(), "{dy}");
    assert_eq!(dy["settled"], false);
    // E1-I1 settles
    let v = summary_of("E1-I1");
    let dy = &v["metrics"]["ender_dy"];
    let t = dy["settling_time"].as_f64().unwrap();
    assert!(t > 0.0 && t < v["duration"].as_f64().unwrap() - 1.0);
    assert_eq!(dy["settled"], true);
}

#[test]
fn frf_json_has_the_specified_fields_and_defaults() {
    let v = modes_json(&[
        "frf",
        &paper("E1-I1"),
        "--input",
        "base.acceleration_y",
        "--output",
        "ender_dy",
        "--json",
    ]);
    assert_eq!(v["input"], "base.acceleration_y");
    assert_eq!(v["output"], "ender_dy");
    assert_eq!(v["linearization"], "tangent");
    let f: Vec<f64> = v["frequency_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(f.len(), 400);
    // 0.1 Hz to 5× the highest undamped mode, log-spaced
    let top = modes_json(&["modes", "--json", &paper("E1-I1")])["modes"][1]["frequency_hz"]
        .as_f64()
        .unwrap();
    assert!((f[0] - 0.1).abs() < 1e-15 && (f[399] - 5.0 * top).abs() < 1e-9 * top);
    let ratio = f[1] / f[0];
    assert!(f.windows(2).all(|w| (w[1] / w[0] - ratio).abs() < 1e-9));
    for k in ["magnitude", "phase_deg", "real", "imag"] {
        assert_eq!(v[k].as_array().unwrap().len(), 400, "{k}");
    }
    // |H| and the phase are those of real + j·imag
    for i in [0, 57, 399] {
        let (re, im) = (
            v["real"][i].as_f64().unwrap(),
            v["imag"][i].as_f64().unwrap(),
        );
        assert!((v["magnitude"][i].as_f64().unwrap() - re.hypot(im)).abs() < 1e-15);
        let p = v["phase_deg"][i].as_f64().unwrap().to_radians();
        assert!((p.cos() * re.hypot(im) - re).abs() < 1e-12 * re.hypot(im));
    }
    // the static gain: E2's a_y = −5 m/s² deflects the ender by ≈ 4.05 mm (docs/model.md §7)
    let g0 = v["real"][0].as_f64().unwrap();
    assert!((-5.0 * g0 - 4.05e-3).abs() < 0.03e-3, "{g0}");
}

#[test]
fn frf_out_writes_the_csv_and_the_bode_diagram() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frf");
    let args = [
        "frf",
        &paper("E1-I3"),
        "--input",
        "base.rotation_rate",
        "--output",
        "theta2",
        "--from",
        "1",
        "--to",
        "30",
        "--points",
        "50",
        "--captured",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ];
    let v = modes_json(&args);
    let csv = std::fs::read_to_string(out.join("frf.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "frequency_hz,magnitude,phase_deg,real,imag"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 50);
    for (i, r) in rows.iter().enumerate() {
        for (k, key) in ["frequency_hz", "magnitude", "phase_deg", "real", "imag"]
            .iter()
            .enumerate()
        {
            assert_eq!(
                r[k],
                v[*key][i].as_f64().unwrap(),
                "{key}[{i}]: the CSV is exact"
            );
        }
    }
    for f in ["bode.png", "bode.svg"] {
        assert!(std::fs::metadata(out.join(f)).unwrap().len() > 1000, "{f}");
    }
}

/// An input that cannot reach the output: on E1-I1's arm, straight along x at rest, a base
/// acceleration along x pushes every link along its own length, so H = 0 exactly. The zero
/// response is written and drawn (it used to fail with "no finite data point", exit 1).
#[test]
fn frf_writes_and_draws_a_response_that_is_zero_at_every_frequency() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frf");
    let args = [
        "frf",
        &paper("E1-I1"),
        "--input",
        "base.acceleration_x",
        "--output",
        "theta1",
        "--points",
        "20",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("H = 0 at every frequency: base.acceleration_x does not reach theta1"),
        "{}",
        stderr(&o)
    );
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in ["magnitude", "phase_deg", "real", "imag"] {
        let col = v[key].as_array().unwrap();
        assert_eq!(col.len(), 20, "{key}");
        assert!(
            col.iter().all(|x| x.as_f64() == Some(0.0)),
            "{key}: {col:?}"
        );
    }
    let csv = std::fs::read_to_string(out.join("frf.csv")).unwrap();
    assert_eq!(csv.lines().count(), 21);
    for f in ["bode.png", "bode.svg"] {
        assert!(std::fs::metadata(out.join(f)).unwrap().len() > 1000, "{f}");
    }
    let svg = std::fs::read_to_string(out.join("bode.svg")).unwrap();
    assert!(svg.contains("at every frequency"), "the note is drawn");
    // a response that reaches the output prints no such note
    let o = run(&[
        "frf",
        &paper("E1-I1"),
        "--input",
        "base.acceleration_y",
        "--output",
        "theta1",
    ]);
    assert!(
        o.status.success() && !stderr(&o).contains("H = 0"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn frf_peaks_at_the_damped_frequency_of_a_lightly_damped_arm() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("light.toml");
    std::fs::write(
        &file,
        COULOMB.replace(
            "viscous = 0.3, coulomb = 0.5, smoothing = 1e-3",
            "viscous = 0.1",
        ),
    )
    .unwrap();
    let f = file.to_str().unwrap();
    let fd = modes_json(&["modes", "--json", f])["modes"][0]["damped_frequency_hz"]
        .as_f64()
        .unwrap();
    let v = modes_json(&[
        "frf",
        f,
        "--input",
        "load.moment",
        "--output",
        "theta1",
        "--from",
        "1",
        "--to",
        "10",
        "--points",
        "4000",
        "--json",
    ]);
    let mags = v["magnitude"].as_array().unwrap();
    let (i, _) = mags
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.as_f64().unwrap().total_cmp(&b.1.as_f64().unwrap()))
        .unwrap();
    let peak = v["frequency_hz"][i].as_f64().unwrap();
    // grid spacing 0.06 %; ζ ≈ 0.5 %: the peak of a displacement response is at f_d·√(1 − ζ²)/…,
    // within ζ² of f_d
    assert!(
        (peak - fd).abs() < 2e-3 * fd,
        "peak {peak} Hz vs f_d {fd} Hz"
    );
}

#[test]
fn frf_and_linearize_refuse_bad_input_with_exit_2() {
    let e1 = paper("E1-I1");
    for (args, says) in [
        (
            vec!["frf", &e1, "--input", "base.jerk", "--output", "theta1"],
            "base.rotation_rate",
        ),
        (
            vec!["frf", &e1, "--input", "load.moment", "--output", "theta9"],
            "ender_dy",
        ),
        (
            vec![
                "frf",
                &e1,
                "--input",
                "load.moment",
                "--output",
                "theta1",
                "--from",
                "0",
            ],
            "--from",
        ),
        (
            vec![
                "frf",
                &e1,
                "--input",
                "load.moment",
                "--output",
                "theta1",
                "--from",
                "5",
                "--to",
                "2",
            ],
            "--to",
        ),
        (
            vec![
                "frf",
                &e1,
                "--input",
                "load.moment",
                "--output",
                "theta1",
                "--captured",
            ],
            "no capture",
        ),
        (
            vec!["linearize", &e1, "--linearization", "equivalent"],
            "--amplitude",
        ),
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn linearize_json_is_a_state_space_model() {
    let v = modes_json(&["linearize", &paper("E1-I3"), "--json", "--captured"]);
    assert_eq!(
        v["state"],
        serde_json::json!(["theta1", "theta2", "theta1_dot", "theta2_dot"])
    );
    assert_eq!(
        v["inputs"],
        serde_json::json!([
            "base.angular_acceleration",
            "base.acceleration_x",
            "base.acceleration_y",
            "load.force_x",
            "load.force_y",
            "load.moment"
        ])
    );
    assert_eq!(
        v["outputs"],
        serde_json::json!(["theta1", "theta2", "ender_dx", "ender_dy"])
    );
    let dims = |k: &str| {
        let m = v[k].as_array().unwrap();
        (m.len(), m[0].as_array().unwrap().len())
    };
    assert_eq!(
        (dims("A"), dims("B"), dims("C"), dims("D")),
        ((4, 4), (4, 6), (4, 4), (4, 6))
    );
    // A = [[0, I], [·, ·]]
    assert_eq!(v["A"][0], serde_json::json!([0.0, 0.0, 1.0, 0.0]));
    // the captured arm's poles are the modes_captured poles
    let m = modes_json(&["modes", "--json", &paper("E1-I3")]);
    let a: Vec<f64> = v["A"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
        .collect();
    // trace(A) = Σ λ (the real parts of the captured poles)
    let trace = a[0] + a[5] + a[10] + a[15];
    let sum: f64 = m["poles_captured"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["real"].as_f64().unwrap())
        .sum();
    assert!((trace - sum).abs() < 1e-9 * sum.abs(), "{trace} vs {sum}");
}

/// A minimal reader of the archive `spacearm linearize --npz` writes: the stored ZIP members
/// by their local headers, each CRC checked (a table-driven CRC-32, independent of the
/// writer's bitwise one), and the `.npy` headers and data.
fn read_npz(bytes: &[u8]) -> std::collections::BTreeMap<String, (String, Vec<usize>, Vec<u8>)> {
    let table: Vec<u32> = (0..256u32)
        .map(|i| {
            (0..8).fold(i, |c, _| {
                if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                }
            })
        })
        .collect();
    let crc = |b: &[u8]| {
        !b.iter().fold(!0u32, |c, &x| {
            table[((c ^ u32::from(x)) & 0xff) as usize] ^ (c >> 8)
        })
    };
    let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]) as usize;
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap());
    let mut out = std::collections::BTreeMap::new();
    let mut i = 0;
    while u32_at(i) == 0x0403_4b50 {
        assert_eq!(u16_at(i + 8), 0, "stored, no compression");
        let (sum, size, name_len, extra) = (
            u32_at(i + 14),
            u32_at(i + 18) as usize,
            u16_at(i + 26),
            u16_at(i + 28),
        );
        let name = String::from_utf8(bytes[i + 30..i + 30 + name_len].to_vec()).unwrap();
        let start = i + 30 + name_len + extra;
        let data = &bytes[start..start + size];
        assert_eq!(crc(data), sum, "{name}: CRC");
        assert_eq!(&data[..8], b"\x93NUMPY\x01\x00");
        let hlen = u16::from_le_bytes([data[8], data[9]]) as usize;
        let header = std::str::from_utf8(&data[10..10 + hlen]).unwrap();
        let descr = header
            .split("'descr': '")
            .nth(1)
            .unwrap()
            .split('\'')
            .next()
            .unwrap()
            .to_string();
        let shape: Vec<usize> = header
            .split("'shape': (")
            .nth(1)
            .unwrap()
            .split(')')
            .next()
            .unwrap()
            .split(',')
            .filter(|s| !s.trim().is_empty())
            .map(|s| s.trim().parse().unwrap())
            .collect();
        assert!(header.contains("'fortran_order': False"));
        out.insert(name, (descr, shape, data[10 + hlen..].to_vec()));
        i = start + size;
    }
    assert_eq!(
        u32_at(i),
        0x0201_4b50,
        "central directory after the members"
    );
    out
}

#[test]
fn linearize_npz_holds_the_json_matrices() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("lin.npz");
    let e2 = paper("E2-I1");
    let v = modes_json(&["linearize", &e2, "--json", "--npz", file.to_str().unwrap()]);
    let npz = read_npz(&std::fs::read(&file).unwrap());
    assert_eq!(
        npz.keys().collect::<Vec<_>>(),
        [
            "A.npy",
            "B.npy",
            "C.npy",
            "D.npy",
            "inputs.npy",
            "outputs.npy",
            "state.npy"
        ]
    );
    for k in ["A", "B", "C", "D"] {
        let (descr, shape, data) = &npz[&format!("{k}.npy")];
        assert_eq!(descr, "<f8");
        let rows = v[k].as_array().unwrap();
        assert_eq!(shape, &vec![rows.len(), rows[0].as_array().unwrap().len()]);
        let values: Vec<f64> = data
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        let json: Vec<f64> = rows
            .iter()
            .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
            .collect();
        assert_eq!(values, json, "{k}");
    }
    let (descr, shape, data) = &npz["outputs.npy"];
    assert_eq!((descr.as_str(), shape.as_slice()), ("<U8", &[4usize][..]));
    let text: String = data
        .chunks_exact(4)
        .map(|c| char::from_u32(u32::from_le_bytes(c.try_into().unwrap())).unwrap())
        .collect();
    assert_eq!(text, "theta1\0\0theta2\0\0ender_dxender_dy");
}

#[test]
fn paper_with_other_cases_writes_a_general_report_with_names_escaped() {
    let dir = tempfile::tempdir().unwrap();
    let scen = dir.path().join("cases");
    std::fs::create_dir(&scen).unwrap();
    // a copy of a paper case (content equal to the paper's, another path) and a case of our own
    // whose name holds Markdown emphasis (names are limited to letters, digits, `-`, `_`)
    std::fs::copy(paper("E1-I1"), scen.join("a.toml")).unwrap();
    let odd = "x__my_arm__";
    let own = COULOMB.replace(
        "duration = 1.0",
        &format!("name = \"{odd}\"\nduration = 1.0"),
    );
    std::fs::write(scen.join("b.toml"), own).unwrap();
    let out = dir.path().join("out");
    let o = run(&[
        "paper",
        "--scenarios",
        scen.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.starts_with("# spacearm: 2 cases"),
        "{}",
        &md[..200.min(md.len())]
    );
    assert!(!md.contains("Every number the paper states"));
    // modes per case, metrics, figures
    assert!(md.contains("undamped (Hz)") && md.contains("dominant frequencies"));
    assert!(md.contains("E1-I1/angles.png") && md.contains("E1-I1/torques.png"));
    // the name is escaped wherever it appears: never raw in the Markdown, shown as text in HTML
    assert!(md.contains(r"### x\_\_my\_arm\_\_"), "{md}");
    assert!(!md.contains(&format!("### {odd}")));
    assert!(md.contains("x__my_arm__/displacement.png"));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<h3>x__my_arm__</h3>"));
    assert!(!html.contains("<em>") && !html.contains("<strong>"));
}

#[test]
fn paper_files_at_another_path_still_get_the_reproduction_report() {
    let dir = tempfile::tempdir().unwrap();
    let scen = dir.path().join("copy");
    std::fs::create_dir(&scen).unwrap();
    // the paper's E1-I1 and E2-I1, comments stripped: the same models
    for case in ["E1-I1", "E2-I1"] {
        let text = std::fs::read_to_string(paper(case)).unwrap();
        let stripped: String = text
            .lines()
            .map(|l| l.split('#').next().unwrap_or(""))
            .collect::<Vec<_>>()
            .join("\n");
        std::fs::write(scen.join(format!("{case}.toml")), stripped).unwrap();
    }
    let out = dir.path().join("out");
    let o = run(&[
        "paper",
        "--scenarios",
        scen.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.starts_with("# spacearm: reproduction of Han"),
        "{}",
        &md[..100]
    );
    assert!(md.contains("Every number the paper states"));
}

#[test]
fn modes_and_frf_take_a_free_base_with_two_mass_joints() {
    let example = format!(
        "{}/../../scenarios/examples/two-mass-slew.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(example).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("free-two-mass.toml");
    std::fs::write(
        &file,
        format!(
            "{text}\n[base]\nfree = true\nmass = 180.0\ninertia = 21.56\nmount = [0.4826, 0.0]\n"
        ),
    )
    .unwrap();
    let file = file.to_str().unwrap();
    let v = modes_json(&["modes", "--json", file]);
    let modes = v["modes"].as_array().unwrap();
    // two links and two motors: four flexible modes, each shape over θ₁, θ₂, θ_m1, θ_m2
    assert_eq!(modes.len(), 4, "{v}");
    assert!(
        modes
            .iter()
            .all(|m| m["shape"].as_array().unwrap().len() == 4)
    );
    let text = stdout(&run(&["modes", file]));
    assert!(
        text.contains("shapes over base_x, base_y, base_angle, theta1, theta2, theta_m1, theta_m2"),
        "{text}"
    );
    let out = dir.path().join("frf");
    let o = run(&[
        "frf",
        file,
        "--input",
        "base.torque",
        "--output",
        "ender_dy",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}
