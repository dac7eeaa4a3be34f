//! `[output]`: the columns and the format of the time series (`--columns`, `--format`), and the
//! phase timings of `summary.json`.
//!
//! The values of every format are compared bit for bit with the CSV of the same run; the
//! Parquet file is read back with the `parquet` crate's reader and the NPZ archive with the
//! small ZIP/NPY reader below (crates/spacearm-py/tests also reads it with `numpy.load`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// A 2-link arm with a load pulse and a rotating base: every group of columns is non-trivial.
const CASE: &str = r#"name = "out"
duration = 0.5
output_rate = 200.0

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

[[joint]]
stiffness = 250.0

[base.rotation]
rate_amplitude = 0.2
frequency = 1.0

[initial]
rates = [0.5, -0.5]

[[load]]
start = 0.1
duration = 0.1
force = [0.0, 50.0]
"#;

fn spacearm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spacearm"))
        .args(args)
        .output()
        .expect("the spacearm binary starts")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `spacearm run` of `scenario` into `dir/out_name` with `extra` arguments; must succeed.
fn run_ok(scenario: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec!["run", s(scenario), "--out", s(out), "--quiet"];
    args.extend_from_slice(extra);
    let o = spacearm(&args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
}

/// The names and columns of a `timeseries.csv`.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols = vec![Vec::new(); names.len()];
    for line in lines {
        for (j, x) in line.split(',').enumerate() {
            cols[j].push(x.parse::<f64>().unwrap());
        }
    }
    (names, cols)
}

/// The arrays of a stored `.npz` (names without `.npy`), from its central directory; checks
/// that each member is a 1-D little-endian f64 array of NumPy's format 1.0.
fn read_npz(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let b = std::fs::read(path).unwrap();
    let u16_at = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]) as usize;
    let u32_at = |i: usize| u32::from_le_bytes(b[i..i + 4].try_into().unwrap()) as usize;
    let end = b.len() - 22;
    assert_eq!(u32_at(end), 0x0605_4b50, "end of central directory");
    let (count, mut p) = (u16_at(end + 10), u32_at(end + 16));
    let (mut names, mut cols) = (Vec::new(), Vec::new());
    for _ in 0..count {
        assert_eq!(u32_at(p), 0x0201_4b50);
        assert_eq!(u16_at(p + 10), 0, "stored, not compressed");
        let (size, name_len, local) = (u32_at(p + 20), u16_at(p + 28), u32_at(p + 42));
        let name = std::str::from_utf8(&b[p + 46..p + 46 + name_len]).unwrap();
        let start = local + 30 + u16_at(local + 26) + u16_at(local + 28);
        let npy = &b[start..start + size];
        assert_eq!(&npy[..8], b"\x93NUMPY\x01\x00");
        let hlen = u16::from_le_bytes([npy[8], npy[9]]) as usize;
        let header = std::str::from_utf8(&npy[10..10 + hlen]).unwrap();
        let data = &npy[10 + hlen..];
        assert!(header.contains("'descr': '<f8'"), "{header}");
        assert!(
            header.contains(&format!("'shape': ({},)", data.len() / 8)),
            "{header}"
        );
        names.push(name.strip_suffix(".npy").unwrap().to_string());
        cols.push(
            data.chunks(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                .collect(),
        );
        p += 46 + name_len;
    }
    (names, cols)
}

/// The columns of a `timeseries.parquet`, read with the `parquet` crate.
fn read_parquet(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let r = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    let names: Vec<String> = r
        .metadata()
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    for g in r.metadata().row_groups() {
        for c in g.columns() {
            assert!(
                matches!(c.compression(), parquet::basic::Compression::ZSTD(_)),
                "{:?}",
                c.compression()
            );
        }
    }
    let mut cols = vec![Vec::new(); names.len()];
    for row in r.get_row_iter(None).unwrap() {
        for (j, (_, v)) in row.unwrap().get_column_iter().enumerate() {
            match v {
                parquet::record::Field::Double(x) => cols[j].push(*x),
                other => panic!("column {j}: {other:?}"),
            }
        }
    }
    (names, cols)
}

fn bits(cols: &[Vec<f64>]) -> Vec<Vec<u64>> {
    cols.iter()
        .map(|c| c.iter().map(|x| x.to_bits()).collect())
        .collect()
}

fn summary(dir: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap()
}

/// Every entry of `dir` but the manifest, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != ".spacearm-output")
        .collect();
    v.sort();
    v
}

#[test]
fn every_format_holds_the_same_columns_and_values_as_the_csv() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "case.toml", CASE);
    for f in ["csv", "parquet", "npz"] {
        run_ok(&scenario, &dir.path().join(f), &["--format", f]);
    }
    let (names, csv) = read_csv(&dir.path().join("csv/timeseries.csv"));
    assert!(
        names.len() > 30 && names[0] == "t",
        "every column of a 2-link arm: {names:?}"
    );
    let (pq_names, pq) = read_parquet(&dir.path().join("parquet/timeseries.parquet"));
    let (npz_names, npz) = read_npz(&dir.path().join("npz/timeseries.npz"));
    assert_eq!(pq_names, names);
    assert_eq!(npz_names, names);
    assert_eq!(bits(&pq), bits(&csv));
    assert_eq!(bits(&npz), bits(&csv));
    // each folder holds its own time series only, and the same summary but for the timing
    assert_eq!(
        entries(&dir.path().join("npz")),
        ["scenario.toml", "summary.json", "timeseries.npz"]
    );
    let mut a = summary(&dir.path().join("csv"));
    let mut b = summary(&dir.path().join("parquet"));
    a.as_object_mut().unwrap().remove("timing");
    b.as_object_mut().unwrap().remove("timing");
    assert_eq!(a, b);
    // the resolved scenario records the format
    let resolved = std::fs::read_to_string(dir.path().join("parquet/scenario.toml")).unwrap();
    assert!(
        resolved.contains("[output]\nformat = \"parquet\""),
        "{resolved}"
    );
}

#[test]
fn columns_name_groups_and_single_columns_in_table_order() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "case.toml", CASE);
    let out = dir.path().join("sel");
    run_ok(&scenario, &out, &["--columns", "tau_spring2,ender,theta1"]);
    let (names, _) = read_csv(&out.join("timeseries.csv"));
    assert_eq!(
        names,
        [
            "t",
            "theta1",
            "ender_dx",
            "ender_dy",
            "ender_vx",
            "ender_vy",
            "ender_ax",
            "ender_ay",
            "tau_spring2"
        ]
    );
    // without the energy columns the summary has no energy group; metrics are there
    let sum = summary(&out);
    assert!(sum.get("energy").is_none(), "{sum}");
    assert!(sum["metrics"]["ender_dy"]["peak_abs"].is_f64());
    // a per-joint column by its table name is every joint's; groups expand to their columns
    let out = dir.path().join("joints");
    run_ok(&scenario, &out, &["--columns", "joints,tau_friction{i}"]);
    let (names, _) = read_csv(&out.join("timeseries.csv"));
    assert_eq!(
        names,
        [
            "t",
            "theta1",
            "theta2",
            "theta1_dot",
            "theta2_dot",
            "theta1_ddot",
            "theta2_ddot",
            "tau_friction1",
            "tau_friction2"
        ]
    );
    // no ender columns: no peaks and no metrics in the summary
    let sum = summary(&out);
    for k in ["ender_dx", "ender_dy", "metrics", "energy"] {
        assert!(sum.get(k).is_none(), "{k}: {sum}");
    }
}

#[test]
fn selected_columns_equal_the_full_outputs_when_both_integrate_the_works() {
    // the energy columns integrate three works alongside the motion, which changes the steps;
    // two outputs that both have them (or both lack them) integrate the same state
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "case.toml", CASE);
    run_ok(&scenario, &dir.path().join("full"), &[]);
    run_ok(
        &scenario,
        &dir.path().join("some"),
        &["--columns", "energy,ender_dy,load_fy,theta2_ddot"],
    );
    let (full_names, full) = read_csv(&dir.path().join("full/timeseries.csv"));
    let (names, some) = read_csv(&dir.path().join("some/timeseries.csv"));
    for (name, col) in names.iter().zip(&some) {
        let j = full_names.iter().position(|n| n == name).unwrap();
        assert_eq!(
            bits(std::slice::from_ref(col)),
            bits(&full[j..=j]),
            "{name}"
        );
    }
}

#[test]
fn the_scenario_output_table_chooses_columns_and_format_and_flags_replace_it() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!("{CASE}\n[output]\ncolumns = [\"ender\"]\nformat = \"npz\"\n");
    let scenario = write(dir.path(), "case.toml", &text);
    let out = dir.path().join("table");
    run_ok(&scenario, &out, &[]);
    let (names, _) = read_npz(&out.join("timeseries.npz"));
    assert_eq!(names[..3], ["t", "ender_dx", "ender_dy"]);
    assert_eq!(names.len(), 7);
    // the flags win over the table
    let out = dir.path().join("flags");
    run_ok(&scenario, &out, &["--columns", "theta2", "--format", "csv"]);
    let (names, _) = read_csv(&out.join("timeseries.csv"));
    assert_eq!(names, ["t", "theta2"]);
    // figures and the viewer read every column, but only the chosen ones are written
    let out = dir.path().join("figures");
    run_ok(&scenario, &out, &["--figures", "--view"]);
    let (names, _) = read_npz(&out.join("timeseries.npz"));
    assert_eq!(names.len(), 7);
    assert!(out.join("view.html").is_file() && out.join("displacement.png").is_file());
}

#[test]
fn bad_output_settings_are_bad_input_at_their_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "[output]\ncolumns = [\"ender\", \"theta3\"]\n",
            "output.columns[1]",
            "unknown column or group \"theta3\"",
        ),
        (
            "[output]\nformat = \"xlsx\"\n",
            "output.format",
            "expected one of \"csv\", \"parquet\", \"npz\"",
        ),
        (
            "[output]\ncolumn = [\"ender\"]\n",
            "output.column",
            "unknown field",
        ),
    ];
    for (table, key, message) in cases {
        let text = format!("{CASE}\n{table}");
        let scenario = write(dir.path(), "bad.toml", &text);
        let key_line = table.lines().nth(1).unwrap();
        let line = text.lines().position(|l| l == key_line).unwrap() + 1;
        let o = spacearm(&["run", s(&scenario), "--out", s(&dir.path().join("o")), "-q"]);
        assert_eq!(o.status.code(), Some(2), "{table}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains(&format!("bad.toml:{line}:")) && e.contains(key) && e.contains(message),
            "{table}: {e}"
        );
        assert!(!dir.path().join("o").exists(), "nothing written");
    }
    let scenario = write(dir.path(), "case.toml", CASE);
    let o = spacearm(&[
        "run",
        s(&scenario),
        "--out",
        s(&dir.path().join("o")),
        "--columns",
        "ender,nope",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--columns: unknown column or group \"nope\""));
    let o = spacearm(&["run", s(&scenario), "--out", "x", "--format", "xlsx"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn summary_times_every_phase() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "case.toml", CASE);
    let out = dir.path().join("o");
    run_ok(&scenario, &out, &[]);
    let t = summary(&out)["timing"].clone();
    // (serde_json's map is sorted by key)
    let keys: Vec<&str> = t.as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(
        keys,
        [
            "building_s",
            "integrating_s",
            "metrics_s",
            "total_s",
            "writing_s"
        ]
    );
    let v = |k: &str| t[k].as_f64().unwrap();
    assert!(keys.iter().all(|k| v(k) > 0.0), "{t}");
    let parts = v("building_s") + v("integrating_s") + v("metrics_s") + v("writing_s");
    assert!(parts <= v("total_s"), "{t}");
}
