//! The viewer pages (`spacearm view`, `run --view`, `paper`): produced, self-contained, within
//! their size budget, and their embedded frames are the time series decimated by the rule of
//! docs/viewer.md, with the arm's geometry checked against an independent computation.
//! (tools/browser-test opens the same pages in Chromium.)

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use base64::Engine as _;
use serde_json::Value;

/// The most a paper case's view may weigh (bytes): 15 of them make a few MB.
const PAPER_VIEW_BUDGET: usize = 400_000;

fn spacearm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spacearm"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn paper_scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/paper")
        .join(format!("{name}.toml"))
}

/// Run a scenario file with `--view` into `out`.
fn run_with_view(scenario: &Path, out: &Path) {
    let o = spacearm(&["run", s(scenario), "--out", s(out), "--view", "--quiet"]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
}

/// The CSV as named columns.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols = vec![Vec::new(); names.len()];
    for line in lines {
        for (c, v) in cols.iter_mut().zip(line.split(',')) {
            c.push(v.parse::<f64>().unwrap());
        }
    }
    (names, cols)
}

fn column<'a>(csv: &'a (Vec<String>, Vec<Vec<f64>>), name: &str) -> &'a [f64] {
    let i = csv.0.iter().position(|n| n == name).unwrap();
    &csv.1[i]
}

/// The decoded data of a view: its JSON, the frames' times and the columns by name.
struct Embedded {
    json: Value,
    times: Vec<f64>,
    columns: Vec<(String, Vec<f32>)>,
}

impl Embedded {
    fn of(html: &str) -> Embedded {
        let start_tag = "<script type=\"application/json\" id=\"spacearm-data\">";
        let start = html.find(start_tag).expect("the data element") + start_tag.len();
        let end = start + html[start..].find("</script>").unwrap();
        let json: Value = serde_json::from_str(&html[start..end]).unwrap();
        let b64 = |key: &str| {
            base64::engine::general_purpose::STANDARD
                .decode(json[key].as_str().unwrap())
                .unwrap()
        };
        let frames = json["frames"].as_u64().unwrap() as usize;
        let times: Vec<f64> = b64("times")
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
            .collect();
        assert_eq!(times.len(), frames);
        let data = b64("data");
        let names = json["columns"].as_array().unwrap();
        assert_eq!(data.len(), 4 * frames * names.len(), "frames × columns f32");
        let columns = names
            .iter()
            .zip(data.chunks_exact(4 * frames))
            .map(|(n, bytes)| {
                let values = bytes
                    .chunks_exact(4)
                    .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
                    .collect();
                (n.as_str().unwrap().to_string(), values)
            })
            .collect();
        Embedded {
            json,
            times,
            columns,
        }
    }

    fn column(&self, name: &str) -> &[f32] {
        &self
            .columns
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no embedded column {name}"))
            .1
    }
}

/// The page loads nothing: no URL with a scheme but `data:`, no external script, style or
/// image, no network call in the script. Links (`href`) may only be relative paths.
fn assert_self_contained(html: &str) {
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(!html.contains("http://") && !html.contains("https://"));
    assert!(
        html.contains("content=\"default-src 'none';"),
        "a CSP that loads nothing"
    );
    for word in [
        "<link",
        "@import",
        "url(",
        "fetch(",
        "XMLHttpRequest",
        "WebSocket",
        "import(",
        "<iframe",
        "<img",
        "src=",
    ] {
        assert!(!html.contains(word), "the page holds `{word}`");
    }
    for (i, _) in html.match_indices("href=\"") {
        let target = &html[i + 6..i + 6 + html[i + 6..].find('"').unwrap()];
        assert!(
            !target.contains(':') && !target.starts_with('/'),
            "href {target:?} is not a relative path"
        );
    }
}

#[test]
fn run_view_embeds_the_time_series_decimated_by_the_documented_rule() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("e2i3");
    run_with_view(&paper_scenario("E2-I3"), &out);
    let html = std::fs::read_to_string(out.join("view.html")).unwrap();
    assert_self_contained(&html);
    assert!(
        html.len() <= PAPER_VIEW_BUDGET,
        "{} bytes > {PAPER_VIEW_BUDGET}",
        html.len()
    );
    for id in [
        "id=\"arm\"",
        "id=\"play\"",
        "id=\"scrub\" type=\"range\"",
        "id=\"time\"",
        "id=\"plots\"",
    ] {
        assert_eq!(html.matches(id).count(), 1, "{id}");
    }

    let csv = read_csv(&out.join("timeseries.csv"));
    let e = Embedded::of(&html);
    let n = column(&csv, "t").len();
    assert_eq!(n, 8001);
    // every 5th sample: s = ⌈8000/1999⌉ = 5, frames 0, 5, …, 8000
    assert_eq!(e.json["stride"], 5);
    assert_eq!(e.json["frames"], 1601);
    assert_eq!(e.json["samples"], 8001);
    let frames: Vec<usize> = (0..n).step_by(5).collect();
    assert_eq!(e.times.len(), frames.len());
    for (j, &k) in frames.iter().enumerate() {
        assert_eq!(
            e.times[j].to_bits(),
            column(&csv, "t")[k].to_bits(),
            "t at frame {j}"
        );
    }

    // the plotted columns: the sample's own value as f32
    let plotted: Vec<&str> = e.json["plots"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|g| g["series"].as_array().unwrap())
        .map(|s| s["column"].as_str().unwrap())
        .collect();
    for name in [
        "ender_dx",
        "theta2",
        "tau_friction1",
        "tau_coriolis2",
        "kinetic_energy",
    ] {
        assert!(plotted.contains(&name), "{name} is plotted");
    }
    for name in &plotted {
        let (want, got) = (column(&csv, name), e.column(name));
        for (j, &k) in frames.iter().enumerate() {
            assert_eq!(got[j], want[k] as f32, "{name} at frame {j}");
        }
    }

    // the geometry, recomputed here: o₂ = l₁ e(θ₁), p_E = o₂ + l₂ e(θ₁ + θ₂) (base frame)
    let (th1, th2) = (column(&csv, "theta1"), column(&csv, "theta2"));
    let (dx, dy) = (column(&csv, "ender_dx"), column(&csv, "ender_dy"));
    // f32 of values below 0.5 m: within 3e-8 m; the CSV's ender displacement agrees as well
    let tol = 1e-7;
    for (j, &k) in frames.iter().enumerate() {
        let o2 = [0.15 * th1[k].cos(), 0.15 * th1[k].sin()];
        let pe = [
            o2[0] + 0.15 * (th1[k] + th2[k]).cos(),
            o2[1] + 0.15 * (th1[k] + th2[k]).sin(),
        ];
        for (name, want) in [
            ("point1_x", o2[0]),
            ("point1_y", o2[1]),
            ("point2_x", pe[0]),
            ("point2_y", pe[1]),
        ] {
            let got = f64::from(e.column(name)[j]);
            assert!(
                (got - want).abs() < tol,
                "{name} at frame {j}: {got} vs {want}"
            );
        }
        let ender = [e.column("point2_x")[j], e.column("point2_y")[j]].map(f64::from);
        assert!((ender[0] - 0.3 - dx[k]).abs() < tol && (ender[1] - dy[k]).abs() < tol);
    }
    assert_eq!(
        e.json["rest_points"],
        serde_json::json!([[0.15, 0.0], [0.3, 0.0]])
    );

    // the base: θ₀ and O from their columns (O from a = (5, −5) m/s² from rest)
    assert_eq!(e.json["base_source"]["angle"], "columns");
    assert_eq!(e.json["base_source"]["position"], "columns");
    for (j, &t) in e.times.iter().enumerate() {
        let x = 0.5 * 5.0 * t * t;
        let (gx, gy) = (e.column("base_x")[j], e.column("base_y")[j]);
        assert!(
            (f64::from(gx) - x).abs() <= 1e-6 * (1.0 + x),
            "base_x at {t}: {gx} vs {x}"
        );
        assert!(
            (f64::from(gy) + x).abs() <= 1e-6 * (1.0 + x),
            "base_y at {t}"
        );
        assert_eq!(e.column("base_angle")[j], 0.0);
    }

    // the 100 N pulse acts on [0, 0.2): frames 0 … 0.195 s; the target from 0.2 s
    for (j, &t) in e.times.iter().enumerate() {
        let fy = if t < 0.2 { 100.0 } else { 0.0 };
        assert_eq!(e.column("load_fy")[j], fy, "load at {t}");
        assert_eq!(e.column("load_fx")[j], 0.0);
    }
    let captures = e.json["captures"].as_array().unwrap();
    assert_eq!(captures.len(), 1);
    assert_eq!(captures[0]["time"], 0.2);
    assert_eq!(captures[0]["mass"], 1.0);
}

/// A one-link scenario, cheap to simulate: 10 001 samples and a 2 ms pulse between frames (samples 502 and 503).
const LONG: &str = r#"name = "long"
duration = 10.0
output_rate = 1000.0

[[link]]
length = 0.5
com = 0.25
mass = 1.0
inertia = 0.02

[[joint]]
stiffness = 100.0
rest_angle = 0.1

[initial]
angles = [0.1]

[[load]]
start = 0.5015
duration = 0.002
force = [0.0, 10.0]
"#;

#[test]
fn a_long_run_keeps_at_most_2000_frames_and_a_short_pulse() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("long.toml");
    std::fs::write(&file, LONG).unwrap();
    let out = tmp.path().join("long");
    run_with_view(&file, &out);
    let html = std::fs::read_to_string(out.join("view.html")).unwrap();
    assert_self_contained(&html);
    let e = Embedded::of(&html);
    let csv = read_csv(&out.join("timeseries.csv"));
    let t = column(&csv, "t");
    assert_eq!(t.len(), 10_001);
    // s = ⌈10000/1999⌉ = 6: samples 0, 6, …, 9996 and the last, 10000
    assert_eq!(e.json["stride"], 6);
    let mut frames: Vec<usize> = (0..10_001).step_by(6).collect();
    frames.push(10_000);
    assert_eq!(e.json["frames"], frames.len());
    assert!(frames.len() <= 2000);
    for (j, &k) in frames.iter().enumerate() {
        assert_eq!(e.times[j], t[k]);
        assert_eq!(e.column("theta1")[j], column(&csv, "theta1")[k] as f32);
    }
    // the pulse acts on samples 502 and 503; it shows on the frame of sample 498 only
    let shown: Vec<f64> = e
        .times
        .iter()
        .zip(e.column("load_fy"))
        .filter(|(_, f)| **f != 0.0)
        .map(|(t, _)| *t)
        .collect();
    assert_eq!(shown, [0.498]);
    // the rest pose is at θ_rest = 0.1 rad, the arm starts there
    let rest = &e.json["rest_points"][0];
    let rest = [rest[0].as_f64().unwrap(), rest[1].as_f64().unwrap()];
    assert!((rest[0] - 0.5 * 0.1f64.cos()).abs() < 1e-15);
    assert!((rest[1] - 0.5 * 0.1f64.sin()).abs() < 1e-15);
    // the drawn deflection of the ender (k = 1) is the time series' ender_dx, ender_dy, which
    // are measured from the rest pose too (f32 of values below 0.5 m: within 3e-8 m)
    let (dx, dy) = (column(&csv, "ender_dx"), column(&csv, "ender_dy"));
    for (j, &k) in frames.iter().enumerate() {
        let p = [e.column("point1_x")[j], e.column("point1_y")[j]].map(f64::from);
        assert!((p[0] - rest[0] - dx[k]).abs() < 1e-7, "dx at frame {j}");
        assert!((p[1] - rest[1] - dy[k]).abs() < 1e-7, "dy at frame {j}");
    }
    // the largest deflection is the pulse's small kick: the default exaggeration enlarges it
    assert!(e.json["exaggeration"].as_f64().unwrap() > 1.0);
}

#[test]
fn view_writes_the_same_page_as_run_view_and_changes_nothing_else() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    run_with_view(&paper_scenario("E3-I3"), &a);
    let b = tmp.path().join("b");
    std::fs::create_dir(&b).unwrap();
    for f in ["scenario.toml", "timeseries.csv", "summary.json"] {
        std::fs::copy(a.join(f), b.join(f)).unwrap();
    }
    let o = spacearm(&["view", s(&b)]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    assert!(stderr(&o).contains("view.html"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(a.join("view.html")).unwrap(),
        std::fs::read(b.join("view.html")).unwrap()
    );
    let mut names: Vec<String> = std::fs::read_dir(&b)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "scenario.toml",
            "summary.json",
            "timeseries.csv",
            "view.html"
        ]
    );
    for f in ["scenario.toml", "timeseries.csv", "summary.json"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap()
        );
    }
    // the rotating base: θ₀ embedded from its column
    let e = Embedded::of(&std::fs::read_to_string(b.join("view.html")).unwrap());
    let csv = read_csv(&b.join("timeseries.csv"));
    let theta0 = column(&csv, "base_angle");
    assert!(theta0.iter().any(|&x| x.abs() > 0.05));
    for (j, k) in (0..theta0.len()).step_by(5).enumerate() {
        assert_eq!(e.column("base_angle")[j], theta0[k] as f32);
    }
}

#[test]
fn view_draws_the_base_from_base_x_and_base_y_columns_when_present() {
    // every run writes O's position (a free base: its state); the view takes it from the columns
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run_with_view(&paper_scenario("E1-I1"), &dir);
    let path = dir.join("timeseries.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let names: Vec<&str> = header.split(',').collect();
    let (ix, iy) = (
        names.iter().position(|n| *n == "base_x").unwrap(),
        names.iter().position(|n| *n == "base_y").unwrap(),
    );
    let mut edited = format!("{header}\n");
    for (k, line) in lines.enumerate() {
        let mut cells: Vec<String> = line.split(',').map(String::from).collect();
        cells[ix] = format!("{}", 0.01 * k as f64);
        cells[iy] = "-0.5".into();
        edited.push_str(&format!("{}\n", cells.join(",")));
    }
    std::fs::write(&path, edited).unwrap();
    let o = spacearm(&["view", s(&dir), "--quiet"]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    assert!(o.stderr.is_empty());
    let e = Embedded::of(&std::fs::read_to_string(dir.join("view.html")).unwrap());
    assert_eq!(e.json["base_source"]["position"], "columns");
    for (j, k) in (0..8001).step_by(5).enumerate() {
        assert_eq!(e.column("base_x")[j], (0.01 * k as f64) as f32);
        assert_eq!(e.column("base_y")[j], -0.5);
    }
}

#[test]
fn view_of_a_bad_folder_exits_2_naming_what_is_wrong_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let good = tmp.path().join("good");
    run_with_view(&paper_scenario("E1-I1"), &good);
    std::fs::remove_file(good.join("view.html")).unwrap();
    let csv = std::fs::read_to_string(good.join("timeseries.csv")).unwrap();
    let case = |name: &str, edit: &dyn Fn(&Path)| {
        let dir = tmp.path().join(name);
        std::fs::create_dir(&dir).unwrap();
        for f in ["scenario.toml", "timeseries.csv"] {
            std::fs::copy(good.join(f), dir.join(f)).unwrap();
        }
        edit(&dir);
        dir
    };
    let expect = |dir: &Path, needles: &[&str]| {
        let o = spacearm(&["view", s(dir)]);
        assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(&o));
        for needle in needles {
            assert!(stderr(&o).contains(needle), "{needle:?} in {}", stderr(&o));
        }
        if dir.is_dir() {
            let leftovers: Vec<_> = std::fs::read_dir(dir)
                .unwrap()
                .map(|e| e.unwrap().file_name())
                .filter(|n| n.to_string_lossy().contains("view.html"))
                .collect();
            assert!(leftovers.is_empty(), "{leftovers:?}");
        }
    };

    expect(
        &tmp.path().join("missing"),
        &["missing", "is not a directory"],
    );
    let empty = case("empty", &|d| {
        std::fs::remove_file(d.join("scenario.toml")).unwrap();
        std::fs::remove_file(d.join("timeseries.csv")).unwrap();
    });
    expect(&empty, &["is not a run folder", "scenario.toml"]);
    let no_csv = case("no-csv", &|d| {
        std::fs::remove_file(d.join("timeseries.csv")).unwrap()
    });
    expect(&no_csv, &["cannot read", "timeseries.csv"]);
    let not_a_number = case("nan", &|d| {
        let mut lines: Vec<String> = csv.lines().map(String::from).collect();
        let mut cells: Vec<&str> = lines[2].split(',').collect();
        cells[1] = "oops";
        lines[2] = cells.join(",");
        std::fs::write(d.join("timeseries.csv"), lines.join("\n")).unwrap();
    });
    expect(
        &not_a_number,
        &[
            "timeseries.csv:3:",
            "column `theta1`",
            "`oops` is not a number",
        ],
    );
    let short_row = case("short", &|d| {
        std::fs::write(d.join("timeseries.csv"), format!("{csv}1,2\n")).unwrap();
    });
    let columns = csv.lines().next().unwrap().split(',').count();
    expect(
        &short_row,
        &[
            "timeseries.csv:8003:",
            &format!("2 values, expected {columns}"),
        ],
    );
    let no_theta2 = case("no-theta2", &|d| {
        let text = csv.replacen("theta2,", "thetaX,", 1);
        std::fs::write(d.join("timeseries.csv"), text).unwrap();
    });
    expect(&no_theta2, &["timeseries.csv:1:", "no column `theta2`"]);
    let bad_scenario = case("bad-scenario", &|d| {
        std::fs::write(d.join("scenario.toml"), "duration = -1\n").unwrap();
    });
    expect(&bad_scenario, &["scenario.toml"]);
}

/// Two small cases, for `paper`.
fn two_cases(dir: &Path) -> PathBuf {
    let scenarios = dir.join("scenarios");
    std::fs::create_dir(&scenarios).unwrap();
    for (file, name, force) in [
        ("a.toml", "case-a", "[50.0, 0.0]"),
        ("b.toml", "case-b", "[0.0, 100.0]"),
    ] {
        std::fs::write(
            scenarios.join(file),
            format!(
                "name = \"{name}\"\nduration = 0.5\noutput_rate = 100.0\n\
                 [[load]]\nstart = 0.0\nduration = 0.1\nforce = {force}\n\
                 [[capture]]\ntime = 0.1\nmass = 1.0\n"
            ),
        )
        .unwrap();
    }
    scenarios
}

#[test]
fn paper_writes_a_view_per_case_and_an_index_linking_them() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = two_cases(tmp.path());
    let out = tmp.path().join("paper");
    let o = spacearm(&[
        "paper",
        "--scenarios",
        s(&scenarios),
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    let index = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert_self_contained(&index);
    // every link leads to a file of the output
    let hrefs: Vec<&str> = index
        .match_indices("href=\"")
        .map(|(i, _)| &index[i + 6..i + 6 + index[i + 6..].find('"').unwrap()])
        .collect();
    for href in &hrefs {
        assert!(out.join(href).is_file(), "{href}");
    }
    for case in ["case-a", "case-b"] {
        assert!(hrefs.contains(&format!("{case}/view.html").as_str()));
        assert_eq!(index.matches(&format!("data-case=\"{case}\"")).count(), 1);
        let view = std::fs::read_to_string(out.join(case).join("view.html")).unwrap();
        assert_self_contained(&view);
        assert!(
            view.contains("href=\"../index.html\"") && view.contains("href=\"../report.html\"")
        );
        let e = Embedded::of(&view);
        assert_eq!(e.json["name"], case);
        assert_eq!(e.json["frames"], 51, "0.5 s at 100 Hz: every sample");
    }
    assert!(hrefs.contains(&"report.html"));
    assert_eq!(
        index.matches("<polyline").count(),
        4,
        "a thumbnail (dx, dy) per case"
    );
    // the paper's summary numbers, as shown: case-b's peak |dy| in mm
    let summary: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("case-b").join("summary.json")).unwrap(),
    )
    .unwrap();
    let peak_mm = summary["ender_dy"]["peak_abs"].as_f64().unwrap() * 1e3;
    assert!(
        index.contains(&format!("<td>{peak_mm:.3}</td>")),
        "peak |dy| {peak_mm:.3}"
    );
}

#[test]
fn a_six_link_arm_at_2000_frames_stays_under_1_mb() {
    // 1.999 s at 1000 Hz: 2000 samples, every one a frame
    let link = "[[link]]\nlength = 0.1\ncom = 0.05\nmass = 1.0\ninertia = 0.001\n";
    let joint = "[[joint]]\nstiffness = 50.0\n";
    let text = format!(
        "name = \"six\"\nduration = 1.999\noutput_rate = 1000.0\n{}{}\
         [initial]\nrates = [1.0, 0.0, 0.0, 0.0, 0.0, -1.0]\n",
        link.repeat(6),
        joint.repeat(6)
    );
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("six.toml");
    std::fs::write(&file, text).unwrap();
    let out = tmp.path().join("six");
    run_with_view(&file, &out);
    let html = std::fs::read_to_string(out.join("view.html")).unwrap();
    assert_self_contained(&html);
    let e = Embedded::of(&html);
    assert_eq!(e.json["frames"], 2000);
    assert_eq!(e.json["stride"], 1);
    // 9 columns per link (its end's x, y, θ, θ̇, 5 torques) and 10 others
    assert_eq!(e.columns.len(), 9 * 6 + 10);
    assert!(html.len() < 1_000_000, "{} bytes", html.len());
    assert_eq!(e.json["plots"].as_array().unwrap().len(), 3 + 6 + 2);
}
