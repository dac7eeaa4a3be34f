//! Reliability under abuse (issue 9): one regression test per finding, each named after what
//! broke. Every reproducer must end in a clean refusal (exit code 2, a message naming what to
//! change) or a correct result, and never lose, delete or leave behind a file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SMALL: &str = r#"name = "small"
duration = 0.5
output_rate = 100.0

[[load]]
start = 0.0
duration = 0.1
force = [0.0, 100.0]
"#;

fn spacearm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_spacearm"))
}

fn run(args: &[&str]) -> Output {
    spacearm().args(args).output().expect("spacearm starts")
}

fn run_in(dir: &Path, args: &[&str]) -> Output {
    spacearm()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("spacearm starts")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Names in `dir`, sorted (hidden ones too).
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// No staging folder, old output, lock or manifest temporary is left in `parent`.
fn assert_no_leftovers(parent: &Path) {
    let left: Vec<String> = names(parent)
        .into_iter()
        .filter(|n| n.contains(".tmp-") || n.contains(".old-") || n.ends_with(".spacearm-lock"))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// Every file under `dir` with its bytes.
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().flatten().collect();
        entries.sort_by_key(|e| e.file_name());
        for e in entries {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out
}

fn sweep_file(dir: &Path, params: &str) -> PathBuf {
    write(dir, "small.toml", SMALL);
    write(
        dir,
        "sweep.toml",
        &format!("scenario = \"small.toml\"\n{params}"),
    )
}

// ---------------------------------------------------------------------------------------------
// 1. sweep sizes

#[test]
fn a_sweep_count_of_a_trillion_is_refused_before_allocating() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"link[0].mass\"\nrange = [1, 2]\ncount = 1000000000000\n",
    );
    let o = run(&["sweep", s(&sweep), "--out", s(&tmp.path().join("o"))]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("sweep.toml:5:9: parameter[0].count") && e.contains("1000000000000"),
        "{e}"
    );
    assert!(!tmp.path().join("o").exists());
}

#[test]
fn random_samples_of_a_hundred_billion_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = sweep_file(
        tmp.path(),
        "mode = \"random\"\nsamples = 100000000000\n[[parameter]]\nkey = \"link[0].mass\"\nrange = [1, 2]\n",
    );
    let o = run(&["sweep", s(&sweep), "--out", s(&tmp.path().join("o"))]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("samples: must be 1 to 1000000 runs, got 100000000000"));
}

#[test]
fn three_grids_of_ten_thousand_are_refused_up_front_naming_the_product() {
    let tmp = tempfile::tempdir().unwrap();
    let p = |k: &str| format!("[[parameter]]\nkey = \"{k}\"\nrange = [1, 2]\ncount = 10000\n");
    let sweep = sweep_file(
        tmp.path(),
        &(p("link[0].mass") + &p("link[1].mass") + &p("joint[0].stiffness")),
    );
    let start = std::time::Instant::now();
    let o = run(&["sweep", s(&sweep), "--out", s(&tmp.path().join("o"))]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("1000000000000 runs (10000 × 10000 × 10000)"),
        "{e}"
    );
    // refused from the counts, not after enumerating: well under the time to plan 10¹² runs
    assert!(start.elapsed().as_secs() < 30);
}

// ---------------------------------------------------------------------------------------------
// 2. the swap

#[test]
fn out_through_dot_dot_replaces_the_existing_output_instead_of_losing_it() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "small.toml", SMALL);
    for cmd in [
        ["run", "small.toml", "--out", "a"],
        ["run", "small.toml", "--out", "a/../a"],
    ] {
        let o = run_in(tmp.path(), &cmd);
        assert!(o.status.success(), "{cmd:?}: {}", stderr(&o));
    }
    assert!(tmp.path().join("a/summary.json").is_file());
    assert_eq!(names(tmp.path()), ["a", "small.toml"]);
}

#[test]
fn a_swap_cut_between_its_two_renames_is_undone_by_the_next_run() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "small.toml", SMALL);
    let o = run_in(tmp.path(), &["run", "small.toml", "--out", "a"]);
    assert!(o.status.success());
    let before = tree(&tmp.path().join("a"));
    // what a SIGKILL between `a -> a.old-PID` and `a.tmp-PID -> a` leaves
    std::fs::rename(tmp.path().join("a"), tmp.path().join("a.old-4000001")).unwrap();
    std::fs::create_dir(tmp.path().join("a.tmp-4000001")).unwrap();
    std::fs::copy(
        tmp.path().join("a.old-4000001/.spacearm-output"),
        tmp.path().join("a.tmp-4000001/.spacearm-output"),
    )
    .unwrap();
    // reading commands do not touch it
    let o = run_in(tmp.path(), &["check", "small.toml"]);
    assert!(o.status.success());
    assert!(tmp.path().join("a.old-4000001").is_dir());
    // the next writer of `a` repairs: the old output is back, then replaced by the new one
    let o = run_in(tmp.path(), &["run", "small.toml", "--out", "a"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_no_leftovers(tmp.path());
    assert_eq!(names(tmp.path()), ["a", "small.toml"]);
    let after = tree(&tmp.path().join("a"));
    let files = |t: &[(String, Vec<u8>)]| t.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(files(&before), files(&after));
}

// ---------------------------------------------------------------------------------------------
// 3. stale staging folders

#[test]
fn stale_staging_folders_of_dead_processes_are_removed_by_the_next_run() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "small.toml", SMALL);
    // a killed run's staging folder, half written
    let stale = tmp.path().join("a.tmp-4000002");
    std::fs::create_dir(&stale).unwrap();
    std::fs::write(stale.join(".spacearm-staging"), "").unwrap();
    std::fs::write(stale.join("timeseries.csv"), "t,half").unwrap();
    // a folder of the user's that merely looks like one is kept
    let users = tmp.path().join("a.tmp-4000003");
    std::fs::create_dir(&users).unwrap();
    std::fs::write(users.join("mine.txt"), "keep").unwrap();
    let o = run_in(tmp.path(), &["run", "small.toml", "--out", "a"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stale.exists());
    assert_eq!(
        std::fs::read_to_string(users.join("mine.txt")).unwrap(),
        "keep"
    );
}

// ---------------------------------------------------------------------------------------------
// 4. user files

#[test]
fn a_users_file_beside_a_summary_json_is_never_deleted() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "small.toml", SMALL);
    let d = tmp.path().join("d");
    // a folder that merely looks like an old output
    std::fs::create_dir(&d).unwrap();
    std::fs::write(d.join("summary.json"), "{}").unwrap();
    std::fs::write(d.join("notes.txt"), "my notes").unwrap();
    let o = run_in(tmp.path(), &["run", "small.toml", "--out", "d"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("not a spacearm output"),
        "{}",
        stderr(&o)
    );
    // a real output with a file the user added
    let o = run_in(tmp.path(), &["run", "small.toml", "--out", "e"]);
    assert!(o.status.success());
    std::fs::write(tmp.path().join("e/notes.txt"), "my notes").unwrap();
    let o = run_in(tmp.path(), &["run", "small.toml", "--out", "e"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`notes.txt`, which spacearm did not write"),
        "{}",
        stderr(&o)
    );
    for dir in ["d", "e"] {
        assert_eq!(
            std::fs::read_to_string(tmp.path().join(dir).join("notes.txt")).unwrap(),
            "my notes"
        );
    }
    assert_no_leftovers(tmp.path());
}

#[test]
fn paper_does_not_replace_a_folder_that_only_has_an_index_json() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = tmp.path().join("cases");
    std::fs::create_dir(&cases).unwrap();
    write(&cases, "c1.toml", &SMALL.replace("\"small\"", "\"c1\""));
    let d = tmp.path().join("d");
    std::fs::create_dir(&d).unwrap();
    std::fs::write(d.join("index.json"), "{}").unwrap();
    std::fs::write(d.join("thesis.tex"), "chapter 1").unwrap();
    let o = run(&["paper", "--scenarios", s(&cases), "--out", s(&d), "-q"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(names(&d), ["index.json", "thesis.tex"]);
}

#[test]
fn the_manifest_lists_every_file_and_the_command() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "small.toml", SMALL);
    let o = run_in(
        tmp.path(),
        &["run", "small.toml", "--out", "a", "--figures"],
    );
    assert!(o.status.success());
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(tmp.path().join("a/.spacearm-output")).unwrap())
            .unwrap();
    assert_eq!(m["command"], "run");
    let listed: Vec<String> = m["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    let mut present: Vec<String> = tree(&tmp.path().join("a"))
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    present.retain(|n| n != ".spacearm-output");
    assert_eq!(listed, present);
    assert!(listed.contains(&"displacement.png".to_string()));
}

// ---------------------------------------------------------------------------------------------
// 5. duplicate keys

#[test]
fn a_key_swept_twice_is_refused_instead_of_mislabelling_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"joint[0].stiffness\"\nvalues = [1.0, 2.0]\n[[parameter]]\nkey = \"joint[0].stiffness\"\nvalues = [3.0]\n",
    );
    let o = run(&["sweep", s(&sweep), "--out", s(&tmp.path().join("o"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(
            "sweep.toml:6:7: parameter[1].key: `joint[0].stiffness` is also set by parameter[0]"
        ),
        "{}",
        stderr(&o)
    );
    // a key inside a swept table overlaps too
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"joint[0].friction\"\nvalues = [{ model = \"none\" }]\n[[parameter]]\nkey = \"joint[0].friction.viscous\"\nvalues = [3.0]\n",
    );
    let o = run(&["sweep", s(&sweep), "--out", s(&tmp.path().join("o"))]);
    assert_eq!(o.status.code(), Some(2));
}

// ---------------------------------------------------------------------------------------------
// 6. one writer per folder

/// Start `args` holding at `phase` and wait until it says it is there.
#[cfg(unix)]
fn start_held(
    dir: &Path,
    args: &[&str],
    phase: &str,
) -> (std::process::Child, std::sync::mpsc::Receiver<String>) {
    use std::io::BufRead;
    let mut child = spacearm()
        .current_dir(dir)
        .args(args)
        .env("SPACEARM_TEST_PHASES", "1")
        .env("SPACEARM_TEST_HOLD", phase)
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("spacearm starts");
    let (tx, rx) = std::sync::mpsc::channel();
    let err = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(err).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let marker = format!("spacearm: phase {phase}");
    loop {
        match rx.recv_timeout(std::time::Duration::from_secs(120)) {
            Ok(l) if l == marker => break,
            Ok(_) => {}
            Err(e) => panic!("{args:?} never reached phase {phase}: {e}"),
        }
    }
    (child, rx)
}

#[cfg(unix)]
#[test]
fn a_second_writer_of_the_same_folder_is_refused_while_the_first_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"joint[0].stiffness\"\nvalues = [100.0, 200.0]\n",
    );
    let (mut first, _rx) = start_held(
        tmp.path(),
        &["sweep", s(&sweep), "--out", "o"],
        "integrating",
    );
    let o = run_in(tmp.path(), &["sweep", s(&sweep), "--out", "o"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("is being written by another spacearm process (spacearm sweep, pid"),
        "{}",
        stderr(&o)
    );
    let o = run_in(tmp.path(), &["run", "small.toml", "--out", "o"]);
    assert_eq!(o.status.code(), Some(2));
    let _ = Command::new("kill")
        .arg("-INT")
        .arg(first.id().to_string())
        .status();
    assert_eq!(first.wait().unwrap().code(), Some(130));
    // the first sweep's folder is intact and resumable
    let o = run_in(tmp.path(), &["sweep", s(&sweep), "--out", "o", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(tmp.path().join("o/results.csv"))
            .unwrap()
            .lines()
            .count(),
        3
    );
    assert_no_leftovers(tmp.path());
}

// ---------------------------------------------------------------------------------------------
// 7. short and coarse output

#[test]
fn figures_of_a_one_sample_run_are_skipped_with_a_note_instead_of_panicking() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "one.toml", "duration = 0.5\noutput_rate = 1\n");
    let o = run_in(tmp.path(), &["run", "one.toml", "--out", "o", "--figures"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("1 output sample; figures need at least 4, so none were drawn"),
        "{e}"
    );
    assert!(
        e.contains("warning: one: duration × output_rate gives 1 output sample"),
        "{e}"
    );
    assert!(!tmp.path().join("o/displacement.png").exists());
}

#[test]
fn an_output_rate_below_the_highest_modes_nyquist_rate_warns() {
    let tmp = tempfile::tempdir().unwrap();
    // the paper's arm: modes near 5.3 and 17.9 Hz; 20 Hz samples alias the second
    write(
        tmp.path(),
        "coarse.toml",
        "duration = 1.0\noutput_rate = 20\n",
    );
    let o = run_in(tmp.path(), &["check", "coarse.toml"]);
    assert!(o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("output_rate = 20 Hz is below the Nyquist rate of the highest mode"),
        "{e}"
    );
    write(
        tmp.path(),
        "fine.toml",
        "duration = 1.0\noutput_rate = 100\n",
    );
    let o = run_in(tmp.path(), &["check", "fine.toml"]);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

// ---------------------------------------------------------------------------------------------
// 8. corrupted results

#[test]
fn a_results_csv_with_a_non_utf8_byte_is_refused_naming_the_line() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"joint[0].stiffness\"\nvalues = [100.0, 200.0]\n",
    );
    let out = tmp.path().join("o");
    let o = run(&["sweep", s(&sweep), "--out", s(&out), "-q"]);
    assert!(o.status.success());
    let csv = out.join("results.csv");
    let mut bytes = std::fs::read(&csv).unwrap();
    let second = bytes.iter().position(|&b| b == b'\n').unwrap() + 3;
    bytes[second] = 0xff;
    std::fs::write(&csv, &bytes).unwrap();
    let o = run(&["sweep", s(&sweep), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("results.csv:2: not UTF-8"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read(&csv).unwrap(),
        bytes,
        "the file is left as it was"
    );
    // a missing plan is said plainly
    std::fs::remove_file(out.join("sweep-plan.txt")).unwrap();
    let o = run(&["sweep", s(&sweep), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`sweep-plan.txt`, which says which sweep it belongs to, is missing"),
        "{}",
        stderr(&o)
    );
}

// ---------------------------------------------------------------------------------------------
// 9. case names

#[test]
fn paper_case_names_are_refused_before_simulating() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, why) in [
        ("report", "reserved"),
        ("report.md", "may hold only letters"),
        ("overview.png", "may hold only letters"),
        (&"x".repeat(300), "at most 64"),
        ("-x", "must start with a letter or a digit"),
        ("a b", "may hold only letters"),
    ] {
        let cases = tmp.path().join("cases");
        let _ = std::fs::remove_dir_all(&cases);
        std::fs::create_dir(&cases).unwrap();
        write(
            &cases,
            "c.toml",
            &SMALL.replace("\"small\"", &format!("{name:?}")),
        );
        let o = run(&[
            "paper",
            "--scenarios",
            s(&cases),
            "--out",
            s(&tmp.path().join("o")),
        ]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(why), "{name}: {}", stderr(&o));
    }
    // names that differ only in case would share a folder on macOS
    let cases = tmp.path().join("cases");
    write(&cases, "c.toml", &SMALL.replace("\"small\"", "\"E1\""));
    write(&cases, "d.toml", &SMALL.replace("\"small\"", "\"e1\""));
    let o = run(&[
        "paper",
        "--scenarios",
        s(&cases),
        "--out",
        s(&tmp.path().join("o")),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!tmp.path().join("o").exists());
}

// ---------------------------------------------------------------------------------------------
// 10. messages

#[test]
fn escape_sequences_from_the_file_never_reach_the_terminal() {
    let tmp = tempfile::tempdir().unwrap();
    write(
        tmp.path(),
        "esc.toml",
        "name = \"\\u001b[2Jevil\"\nduration = 0.5\noutput_rate = 100.0\n",
    );
    for args in [
        vec!["check", "esc.toml"],
        vec!["run", "esc.toml", "--out", "o"],
        vec!["modes", "esc.toml"],
    ] {
        let o = run_in(tmp.path(), &args);
        assert!(o.status.success(), "{args:?}");
        for out in [&o.stdout, &o.stderr] {
            assert!(
                !out.contains(&0x1b),
                "{args:?}: {}",
                String::from_utf8_lossy(out)
            );
        }
        let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
        assert!(all.contains("\\u{1b}[2Jevil"), "{args:?}: {all}");
    }
    // in an error message too
    write(
        tmp.path(),
        "bad.toml",
        "duration = 0.5\noutput_rate = 100.0\n\"k\u{1b}ey\" = 1\n",
    );
    let o = run_in(tmp.path(), &["check", "bad.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!o.stderr.contains(&0x1b), "{}", stderr(&o));
}

#[test]
fn invalid_utf8_is_refused_with_its_line_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("bad.toml"),
        b"duration = 0.5\nname = \"ab\xffc\"\n",
    )
    .unwrap();
    let o = run_in(tmp.path(), &["check", "bad.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("bad.toml:2:11: invalid UTF-8"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn sweep_file_syntax_errors_keep_their_line_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"link[0].mass\"\nvalues = [1.0,\n",
    );
    let o = run(&["sweep", s(&sweep), "--out", s(&tmp.path().join("o"))]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.starts_with(&format!("error: {}:", sweep.display())),
        "{e}"
    );
    assert!(
        e.contains("sweep.toml:4:15: (document): unclosed array"),
        "{e}"
    );
    // a bad value of a run names the run, its values and the parameter's line
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"link[0].mass\"\nvalues = [1.0, -2.0]\n",
    );
    let o = run(&["sweep", s(&sweep), "--out", s(&tmp.path().join("o"))]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("sweep.toml:2:1: run 1 (link[0].mass = -2.0): link[0].mass: must be positive"),
        "{e}"
    );
}

// ---------------------------------------------------------------------------------------------
// 11. input size

#[test]
fn inputs_over_64_mib_are_refused_without_reading_them() {
    let tmp = tempfile::tempdir().unwrap();
    let big = tmp.path().join("big.toml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(65 << 20)
        .unwrap();
    let o = run(&["check", s(&big)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("is 68157440 bytes; at most 67108864 (64 MiB) are read"),
        "{}",
        stderr(&o)
    );
    #[cfg(unix)]
    {
        // a stream of NUL bytes fails at its first chunk
        let o = run(&["check", "/dev/zero"]);
        assert_eq!(o.status.code(), Some(2));
        assert!(
            stderr(&o).contains("/dev/zero:1:1: a NUL byte"),
            "{}",
            stderr(&o)
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 12. paths

#[cfg(unix)]
#[test]
fn a_symlinked_out_is_followed_and_the_link_kept() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "small.toml", SMALL);
    std::fs::create_dir(tmp.path().join("real")).unwrap();
    std::os::unix::fs::symlink("real", tmp.path().join("link")).unwrap();
    for _ in 0..2 {
        let o = run_in(tmp.path(), &["run", "small.toml", "--out", "link"]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert!(
        std::fs::symlink_metadata(tmp.path().join("link"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(tmp.path().join("real/summary.json").is_file());
    std::os::unix::fs::symlink("nowhere", tmp.path().join("dangling")).unwrap();
    let o = run_in(tmp.path(), &["run", "small.toml", "--out", "dangling"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("is a link to nothing"));
    assert_no_leftovers(tmp.path());
}

#[test]
fn out_naming_a_file_is_bad_input_for_every_command() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"link[0].mass\"\nvalues = [1.0]\n",
    );
    write(
        tmp.path(),
        "noisy.toml",
        &format!(
            "{SMALL}[[base.disturbance]]\nchannel = \"rotation_rate\"\nspectrum = \"band\"\nhigh = 5.0\nrms = 0.1\nseed = 1\n"
        ),
    );
    let cases = tmp.path().join("cases");
    std::fs::create_dir(&cases).unwrap();
    write(&cases, "c.toml", SMALL);
    let file = write(tmp.path(), "file.txt", "data");
    for args in [
        vec!["run", "small.toml", "--out", "file.txt"],
        vec!["paper", "--scenarios", "cases", "--out", "file.txt"],
        vec!["ensemble", "noisy.toml", "--runs", "2", "--out", "file.txt"],
        vec!["sweep", s(&sweep), "--out", "file.txt"],
        vec![
            "fit",
            "small.toml",
            "--parameter",
            "joint[0].stiffness",
            "--target",
            "modes[0].frequency_hz=3",
            "--out",
            "file.txt",
        ],
    ] {
        let o = run_in(tmp.path(), &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("exists and is not a folder"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    assert_eq!(std::fs::read_to_string(file).unwrap(), "data");
    assert_no_leftovers(tmp.path());
}

#[test]
fn sweep_refuses_a_folder_that_is_not_a_sweep_output() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"link[0].mass\"\nvalues = [1.0]\n",
    );
    let o = run_in(tmp.path(), &["run", "small.toml", "--out", "r"]);
    assert!(o.status.success());
    let before = tree(&tmp.path().join("r"));
    for out in ["r", "."] {
        let o = run_in(tmp.path(), &["sweep", s(&sweep), "--out", out]);
        assert_eq!(o.status.code(), Some(2), "{out}: {}", stderr(&o));
    }
    assert_eq!(tree(&tmp.path().join("r")), before);
    assert!(!tmp.path().join("results.csv").exists());
}

// ---------------------------------------------------------------------------------------------
// 14. sweeps as a user met them

#[test]
fn sweep_jobs_and_shards_give_the_same_rows_and_count_only_the_shard() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"joint[0].stiffness\"\nvalues = [100.0, 200.0, 300.0]\n[[parameter]]\nkey = \"link[1].mass\"\nvalues = [1, 2, 3]\n",
    );
    let one = tmp.path().join("one");
    let o = run(&["sweep", s(&sweep), "--out", s(&one), "--jobs", "1", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let two = tmp.path().join("two");
    let o = run(&["sweep", s(&sweep), "--out", s(&two), "-j", "2", "-q"]);
    assert!(o.status.success());
    let a = std::fs::read(one.join("results.csv")).unwrap();
    assert_eq!(a, std::fs::read(two.join("results.csv")).unwrap());
    // two shards into one folder: each counts its own 5 and 4 runs
    let shared = tmp.path().join("shared");
    for (shard, n, before) in [("1/2", 5, 0), ("2/2", 4, 0), ("1/2", 5, 5)] {
        let o = run(&["sweep", s(&sweep), "--out", s(&shared), "--shard", shard]);
        assert!(o.status.success());
        let want = format!(
            "sweep: {n} runs in this shard ({before} already done, {} now), 0 failed",
            n - before
        );
        assert!(stderr(&o).contains(&want), "{shard}: {}", stderr(&o));
    }
    let mut rows: Vec<String> = std::fs::read_to_string(shared.join("results.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(String::from)
        .collect();
    rows.sort_by_key(|l| l.split(',').next().unwrap().parse::<u32>().unwrap());
    let full: Vec<String> = String::from_utf8(a)
        .unwrap()
        .lines()
        .skip(1)
        .map(String::from)
        .collect();
    assert_eq!(rows, full);
}

#[test]
fn sweeping_the_friction_law_swaps_the_whole_friction_table() {
    let tmp = tempfile::tempdir().unwrap();
    // the joints of the paper's arm have Stribeck–tanh coefficients that no other law has
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"joint[0].friction.model\"\nvalues = [\"none\", \"viscous-coulomb\", \"stribeck-tanh\"]\n",
    );
    let o = run(&["sweep", s(&sweep), "--out", s(&tmp.path().join("o")), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(tmp.path().join("o/results.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 3);
    assert!(rows.iter().all(|r| r.ends_with(",ok")), "{csv}");
    // "none" and "viscous-coulomb" with zero default coefficients give the same response; the
    // paper's law (its defaults are zero too, since the table was reset) as well
    let peak = |r: &str| r.split(',').nth(2).unwrap().to_string();
    assert_eq!(peak(rows[0]), peak(rows[1]));
}

#[test]
fn a_key_path_into_an_absent_optional_table_creates_it_with_its_defaults() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"base.rotation.rate_amplitude\"\nvalues = [0.0, 0.5]\n[[parameter]]\nkey = \"base.rotation.frequency\"\nvalues = [1.0, 2.0]\n",
    );
    let o = run(&["sweep", s(&sweep), "--out", s(&tmp.path().join("o"))]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o)
            .contains("the scenario has no `base.rotation`; every run gets it with its defaults"),
        "{}",
        stderr(&o)
    );
    let csv = std::fs::read_to_string(tmp.path().join("o/results.csv")).unwrap();
    let peaks: Vec<String> = csv
        .lines()
        .skip(1)
        .map(|r| r.split(',').nth(3).unwrap().to_string())
        .collect();
    // amplitude 0: the frequency changes nothing; amplitude 0.5: it does
    assert_eq!(peaks[0], peaks[1]);
    assert_ne!(peaks[2], peaks[3]);
}

#[test]
fn a_sweep_reports_how_many_runs_failed() {
    let tmp = tempfile::tempdir().unwrap();
    // a step limit of 10 makes every run fail in the integrator, which is a row, not an abort
    let sweep = sweep_file(
        tmp.path(),
        "[[parameter]]\nkey = \"solver.max_steps\"\nvalues = [10, 1000000]\n",
    );
    let o = run(&["sweep", s(&sweep), "--out", s(&tmp.path().join("o"))]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 now), 1 failed (see `status`)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_shipped_sweep_files_run() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/sweeps");
    let tmp = tempfile::tempdir().unwrap();
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap().flatten() {
        let o = run(&[
            "sweep",
            s(&e.path()),
            "--out",
            s(&tmp.path().join(e.file_name())),
            "-q",
        ]);
        assert!(o.status.success(), "{}: {}", e.path().display(), stderr(&o));
        let csv =
            std::fs::read_to_string(tmp.path().join(e.file_name()).join("results.csv")).unwrap();
        assert!(csv.lines().skip(1).all(|r| r.ends_with(",ok")), "{csv}");
        n += 1;
    }
    assert!(n >= 2);
}

#[test]
fn an_ensemble_too_large_to_hold_is_refused_up_front() {
    let tmp = tempfile::tempdir().unwrap();
    let noisy = |duration: &str, rate: &str| {
        SMALL
            .replace("duration = 0.5", &format!("duration = {duration}"))
            .replace("output_rate = 100.0", &format!("output_rate = {rate}"))
            + "[[base.disturbance]]\nchannel = \"rotation_rate\"\nspectrum = \"band\"\nhigh = 5.0\nrms = 0.1\nseed = 1\n"
    };
    // the statistics' memory is bounded by the samples, not the runs: 6·10⁶ samples × 2
    // signals × (9 held runs + 16 values of streaming state) = 3·10⁸ values > 2.5·10⁸
    write(tmp.path(), "long.toml", &noisy("6.0", "1e6"));
    let o = run_in(
        tmp.path(),
        &["ensemble", "long.toml", "--runs", "100", "--out", "o"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("6000001 samples per run are too many for an ensemble's statistics"),
        "{}",
        stderr(&o)
    );
    assert!(!tmp.path().join("o").exists());
}
