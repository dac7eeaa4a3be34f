//! `spacearm paper --out DIR`: simulate every case of a scenario directory, in parallel.
//!
//! Every case is loaded and validated before anything is simulated — its name too, which
//! becomes a folder name (see [`check_case_name`]) — so a bad scenario costs no simulation time.
//! Cases then run on `--jobs` threads of the one runner ([`crate::runner`]); each case is
//! computed and written independently, so the output does not depend on the number of threads
//! or the order in which cases finish. When a case fails, the others are cancelled and the
//! failure of the first failing case (in file-name order) is reported.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The command's name in the output manifest.
const COMMAND: &str = "paper";

use anyhow::{Context, anyhow};
use indicatif::ProgressBar;
use serde::Serialize;
use spacearm::{Model, SimError};

use crate::cli::PaperArgs;
use crate::error::{CliError, CliResult, ResultExt};
use crate::input::escape;
use crate::output::{self, write_case};
use crate::report::FREE_DIR;
use crate::runner::{self, TaskError};
use crate::staging::Staging;
use crate::view::Nav;
use crate::{interrupt, progress};
use spacearm_study::summary::{PeakFinal, SPACEARM_VERSION, Summary};

/// Name of the index file of a `paper` output.
pub const INDEX: &str = "index.json";

/// The paper's cases shipped with the source.
const SHIPPED_SCENARIOS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper");

/// The paper's cases on a free-floating spacecraft, shipped with the source (`--free`).
const SHIPPED_FREE_SCENARIOS: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/free-floating");

/// One case to simulate.
struct Case {
    /// The scenario file.
    file: PathBuf,
    /// Its validated model; `model.name` is the case's directory name.
    model: Model,
    /// Seconds spent reading the file and building the model.
    building_s: f64,
}

/// A finished case: its summary and its displacement for the overview and the report.
type Finished = crate::report::CaseData;

/// `index.json`.
#[derive(Debug, Serialize)]
struct Index {
    spacearm_version: &'static str,
    cases: Vec<IndexEntry>,
}

/// One case of `index.json`.
#[derive(Debug, Serialize)]
struct IndexEntry {
    /// Case name, also its directory.
    name: String,
    /// File name of the scenario it was run from.
    scenario: String,
    samples: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    ender_dx: Option<PeakFinal>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ender_dy: Option<PeakFinal>,
}

/// `index.json` with `--free`: the free-floating cases too (in `free/<name>/`).
#[derive(Debug, Serialize)]
struct IndexWithFree {
    #[serde(flatten)]
    index: Index,
    free_cases: Vec<IndexEntry>,
}

/// Run every case of the scenario directory into `args.out`, atomically as a whole.
pub fn paper(args: &PaperArgs) -> CliResult<()> {
    let scenarios = args.scenarios.clone().unwrap_or_else(default_scenarios);
    let cases = load_cases(&scenarios)?;
    let free_cases = if args.free {
        let dir = args
            .free_scenarios
            .clone()
            .unwrap_or_else(default_free_scenarios);
        load_free_cases(&dir, &cases, &scenarios)?
    } else {
        Vec::new()
    };
    if !args.quiet {
        for c in cases.iter().chain(&free_cases) {
            for w in super::sampling_warnings(&c.model) {
                super::note(&w);
            }
        }
    }
    interrupt::phase("building");
    interrupt::check()?;
    let staging = Staging::begin(&args.out, COMMAND)?;

    let (summaries, free_summaries) = run_with_bar(&cases, &free_cases, staging.path(), args)?;

    interrupt::check()?;
    overview_and_report(
        staging.path(),
        (&cases, &summaries),
        (&free_cases, &free_summaries),
    )?;
    let index_cases: Vec<_> = summaries
        .iter()
        .zip(&cases)
        .map(|(f, c)| crate::view::index::IndexCase {
            summary: &f.summary,
            t: &f.t,
            dx_mm: &f.dx_mm,
            dy_mm: &f.dy_mm,
            timeseries: crate::timeseries::file_name(c.model.output.format),
        })
        .collect();
    crate::view::index::write(staging.path(), &index_cases).failure()?;
    let summaries: Vec<Summary> = summaries.into_iter().map(|f| f.summary).collect();
    let free_summaries: Vec<Summary> = free_summaries.into_iter().map(|f| f.summary).collect();

    // the index, then put the whole directory in place
    let index = index(&cases, &summaries);
    let path = staging.path().join(INDEX);
    if args.free {
        let free_cases = index_entries(&free_cases, &free_summaries);
        output::write_json(&path, &IndexWithFree { index, free_cases }).failure()?;
    } else {
        output::write_json(&path, &index).failure()?;
    }
    let shown = staging.target().display().to_string();
    staging.commit()?;

    if !args.quiet {
        print_table(&summaries).failure()?;
        if !free_summaries.is_empty() {
            println!("free-floating base ({FREE_DIR}/):");
            print_table(&free_summaries).failure()?;
        }
        super::note(&format!(
            "paper: {} cases -> {}",
            summaries.len(),
            escape(&shown)
        ));
    }
    Ok(())
}

/// The overview figure and the report (`report.md`, `report.html`) into `out`: the figure is
/// drawn while the report is built (its fits are the longer part), and the report is written
/// once the figure it embeds is there.
fn overview_and_report(
    out: &Path,
    (cases, finished): (&[Case], &[Finished]),
    (free_cases, free_finished): (&[Case], &[Finished]),
) -> CliResult<()> {
    let models: Vec<&Model> = cases.iter().map(|c| &c.model).collect();
    let free_models: Vec<&Model> = free_cases.iter().map(|c| &c.model).collect();
    let (overview, report) = std::thread::scope(|scope| {
        let overview = scope.spawn(|| draw_overview(out, cases, &models, finished));
        let report = crate::report::build(out, &models, finished, (&free_models, free_finished));
        (overview.join(), report)
    });
    // the overview's failure first, as when it was drawn first
    overview.unwrap_or_else(|panic| std::panic::resume_unwind(panic))?;
    interrupt::check()?;
    report.failure()?.write(out).failure()
}

/// Every case, then every free-floating case into `out/free/`, on the parallel runner under
/// one bar over the simulated time of all of them.
fn run_with_bar(
    cases: &[Case],
    free_cases: &[Case],
    out: &Path,
    args: &PaperArgs,
) -> CliResult<(Vec<Finished>, Vec<Finished>)> {
    let total_s: f64 = cases
        .iter()
        .chain(free_cases)
        .map(|c| c.model.duration)
        .sum();
    let bar = progress::bar(total_s, args.quiet, "paper");
    if let Some(bar) = &bar {
        bar.set_message(format!("0/{} cases", cases.len()));
    }
    let jobs = runner::threads(args.jobs, cases.len());
    let summaries = run_all(cases, out, jobs, bar.as_ref(), Nav::Paper)
        .map_err(|stop| stopped(stop, cases, bar.as_ref()))?;
    // the free-floating cases, into free/<name>/ (their viewers stand alone)
    let free_summaries = if free_cases.is_empty() {
        Vec::new()
    } else {
        let dir = out.join(FREE_DIR);
        std::fs::create_dir(&dir)
            .with_context(|| format!("cannot create `{}`", dir.display()))
            .failure()?;
        run_all(free_cases, &dir, jobs, bar.as_ref(), Nav::Alone)
            .map_err(|stop| stopped(stop, free_cases, bar.as_ref()))?
    };
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    Ok((summaries, free_summaries))
}

/// `overview.{png,svg}`: every case's ender displacement with its events.
fn draw_overview(
    out: &Path,
    cases: &[Case],
    models: &[&Model],
    finished: &[Finished],
) -> CliResult<()> {
    let overview: Vec<_> = finished
        .iter()
        .zip(cases)
        .map(|(f, c)| {
            (
                f.summary.name.clone(),
                f.t.clone(),
                f.dx_mm.clone(),
                f.dy_mm.clone(),
                crate::figures::events(&c.model),
            )
        })
        .collect();
    crate::figures::overview(out, crate::report::overview_title(models), &overview).failure()
}

/// `index.json`: one entry per case, in the cases' order.
fn index(cases: &[Case], summaries: &[Summary]) -> Index {
    Index {
        spacearm_version: SPACEARM_VERSION,
        cases: index_entries(cases, summaries),
    }
}

/// The entries of `index.json` for `cases` and their summaries.
fn index_entries(cases: &[Case], summaries: &[Summary]) -> Vec<IndexEntry> {
    cases
        .iter()
        .zip(summaries)
        .map(|(c, s)| IndexEntry {
            name: s.name.clone(),
            scenario: c
                .file
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            samples: s.samples,
            ender_dx: s.ender_dx,
            ender_dy: s.ender_dy,
        })
        .collect()
}

/// The error of a stopped run of `cases`, naming the case that failed.
fn stopped(stop: runner::Stopped<CliError>, cases: &[Case], bar: Option<&ProgressBar>) -> CliError {
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    super::stopped(stop, |i| {
        format!(
            "case {} ({})",
            escape(&cases[i].model.name),
            escape(&cases[i].file.display().to_string())
        )
    })
}

/// `./scenarios/free-floating` if it exists, else the free-floating cases shipped with the
/// source.
fn default_free_scenarios() -> PathBuf {
    let local = Path::new("scenarios").join("free-floating");
    if local.is_dir() {
        local
    } else {
        PathBuf::from(SHIPPED_FREE_SCENARIOS)
    }
}

/// Load the free-floating cases of `dir` (as [`load_cases`]) and pair them with `cases`: each
/// has a free base and the name of one case of `cases`, and each case of `cases` has one.
fn load_free_cases(dir: &Path, cases: &[Case], scenarios: &Path) -> CliResult<Vec<Case>> {
    // the free cases go to free/: no prescribed case may be called so
    if let Some(c) = cases
        .iter()
        .find(|c| c.model.name.eq_ignore_ascii_case(FREE_DIR))
    {
        return Err(CliError::bad_input(anyhow!(
            "{}: name: {:?} is the folder of the free-floating cases with --free; rename the case",
            escape(&c.file.display().to_string()),
            escape(&c.model.name)
        )));
    }
    let free = load_cases(dir)?;
    for f in &free {
        let shown = f.file.display().to_string();
        let file = escape(&shown);
        if f.model.free_base.is_none() {
            return Err(CliError::bad_input(anyhow!(
                "{file}: base.free: a case of the free-floating directory `{}` needs a free-floating base ([base] free = true)",
                escape(&dir.display().to_string())
            )));
        }
        if !cases.iter().any(|c| c.model.name == f.model.name) {
            return Err(CliError::bad_input(anyhow!(
                "{file}: name: {:?} is the name of no case of `{}`; each free-floating case is compared with the prescribed-base case of its name",
                escape(&f.model.name),
                escape(&scenarios.display().to_string())
            )));
        }
    }
    if let Some(c) = cases
        .iter()
        .find(|c| !free.iter().any(|f| f.model.name == c.model.name))
    {
        return Err(CliError::bad_input(anyhow!(
            "{}: name: the case {:?} has no free-floating case of that name in `{}`",
            escape(&c.file.display().to_string()),
            escape(&c.model.name),
            escape(&dir.display().to_string())
        )));
    }
    Ok(free)
}

/// `./scenarios/paper` if it exists, else the cases shipped with the source.
fn default_scenarios() -> PathBuf {
    let local = Path::new("scenarios").join("paper");
    if local.is_dir() {
        local
    } else {
        PathBuf::from(SHIPPED_SCENARIOS)
    }
}

/// Load every `*.toml` of `dir`, sorted by file name, and check that their names can be
/// directory names and are distinct.
fn load_cases(dir: &Path) -> CliResult<Vec<Case>> {
    let entries = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read the scenario directory `{}`", dir.display()))
        .bad_input()?;
    let mut files = Vec::new();
    for entry in entries {
        let entry = entry
            .with_context(|| format!("cannot read the scenario directory `{}`", dir.display()))
            .bad_input()?;
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "toml") && path.is_file() {
            files.push(path);
        }
    }
    files.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
    if files.is_empty() {
        return Err(CliError::bad_input(anyhow!(
            "the scenario directory `{}` holds no *.toml file",
            dir.display()
        )));
    }

    let mut cases: Vec<Case> = Vec::with_capacity(files.len());
    for file in files {
        let start = std::time::Instant::now();
        let model = super::load_scenario(&file)?;
        let building_s = start.elapsed().as_secs_f64();
        let name = &model.name;
        check_case_name(name).map_err(|why| {
            CliError::bad_input(anyhow!(
                "{}: name: {:?} cannot be a case folder name: {why}",
                escape(&file.display().to_string()),
                escape(name)
            ))
        })?;
        if !crate::timeseries::available(model.output.format) {
            return Err(CliError::bad_input(anyhow!(
                "{}: output.format: \"parquet\" needs a build with the cargo feature `parquet` (on by default)",
                escape(&file.display().to_string())
            )));
        }
        // paper draws every case's figures and embeds them in the report
        if model.sample_count() < output::MIN_FIGURE_SAMPLES {
            return Err(CliError::bad_input(anyhow!(
                "{}: output_rate: {} output sample(s); `paper` draws every case's figures, which need at least {} (raise output_rate or duration)",
                escape(&file.display().to_string()),
                model.sample_count(),
                output::MIN_FIGURE_SAMPLES
            )));
        }
        // case-insensitive: the folders must differ on macOS and Windows too
        if let Some(other) = cases
            .iter()
            .find(|c| c.model.name.eq_ignore_ascii_case(name))
        {
            return Err(CliError::bad_input(anyhow!(
                "{}: name: {:?} is also the name of {} (names are compared ignoring case); every case needs its own name",
                escape(&file.display().to_string()),
                escape(name),
                escape(&other.file.display().to_string())
            )));
        }
        cases.push(Case {
            file,
            model,
            building_s,
        });
    }
    Ok(cases)
}

/// Longest case name (bytes): a folder name everywhere, with room for the paths below it.
pub const MAX_CASE_NAME: usize = 64;

/// Names a case may not have: the files and folders `paper` (and the viewer) write beside the
/// case folders, compared ignoring case. With the character rule below, a case name can never
/// be the name of a file with an extension; this list covers the rest.
pub const RESERVED_CASE_NAMES: [&str; 4] = ["index", "overview", "report", "view"];

/// Why `name` cannot be a case folder name, if it cannot: 1 to [`MAX_CASE_NAME`] characters
/// from `A–Z a–z 0–9 - _`, starting with a letter or digit, and none of
/// [`RESERVED_CASE_NAMES`]. (So no `.`, no path separator, no control character, no `..`.)
pub fn check_case_name(name: &str) -> Result<(), String> {
    if name.is_empty() {
        return Err("it is empty".into());
    }
    if name.len() > MAX_CASE_NAME {
        return Err(format!(
            "it is {} characters long; at most {MAX_CASE_NAME}",
            name.chars().count()
        ));
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '-' || *c == '_'))
    {
        return Err(format!(
            "it holds {:?}; a case name may hold only letters A–Z and a–z, digits, `-` and `_`",
            c.escape_default().to_string()
        ));
    }
    if !name.starts_with(|c: char| c.is_ascii_alphanumeric()) {
        return Err("it must start with a letter or a digit".into());
    }
    if RESERVED_CASE_NAMES
        .iter()
        .any(|r| r.eq_ignore_ascii_case(name))
    {
        return Err(format!(
            "it is reserved for the files beside the case folders ({})",
            RESERVED_CASE_NAMES.join(", ")
        ));
    }
    Ok(())
}

/// Simulate and write every case on `jobs` threads of the runner; the finished cases in
/// file-name order.
fn run_all(
    cases: &[Case],
    out: &Path,
    jobs: usize,
    bar: Option<&ProgressBar>,
    nav: Nav,
) -> Result<Vec<Finished>, runner::Stopped<CliError>> {
    let finished = AtomicUsize::new(0);
    let mut done = Vec::with_capacity(cases.len());
    runner::run(
        cases.len(),
        jobs,
        cases.len(),
        |i, stop| {
            let r = run_case(&cases[i], out, bar, stop, nav);
            let k = finished.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(bar) = bar {
                bar.set_message(format!("{k}/{} cases", cases.len()));
            }
            r
        },
        |_, f| {
            done.push(f);
            Ok(())
        },
    )?;
    Ok(done)
}

/// Simulate one case and write it into `out/<name>/`.
fn run_case(
    case: &Case,
    out: &Path,
    bar: Option<&ProgressBar>,
    stop: &runner::Stop<'_>,
    nav: Nav,
) -> Result<Finished, TaskError<CliError>> {
    let model = &case.model;
    let mut shown_ms = 0;
    let resumed = std::time::Instant::now();
    let result = super::simulate_timed(model, spacearm::Output::Full, &mut |t| {
        if let Some(bar) = bar {
            let ms = progress::to_ms(t);
            bar.inc(ms.saturating_sub(shown_ms));
            shown_ms = ms;
        }
        !stop.should_stop()
    });
    let (sim, integrating_s) = match result {
        Ok(r) => r,
        Err(SimError::Cancelled { .. }) if stop.should_stop() => {
            return Err(TaskError::Cancelled);
        }
        Err(e) => return Err(CliError::failure(e).context("simulation failed").into()),
    };
    let dir = out.join(&model.name);
    std::fs::create_dir(&dir)
        .with_context(|| format!("cannot create `{}`", dir.display()))
        .failure()?;
    let clock = output::Clock {
        building_s: case.building_s,
        resumed,
        integrating_s,
    };
    let extras = output::Extras {
        figures: true,
        view: Some(nav),
    };
    let summary = write_case(&dir, model, &case.file, &sim, clock, extras, &mut |_| {})?;
    let (t, dx_mm, dy_mm) = crate::figures::displacement_mm(&sim).failure()?;
    Ok(Finished {
        summary,
        t,
        dx_mm,
        dy_mm,
    })
}

/// The table of the cases on stdout: peaks and final value in mm, steps and wall time.
fn print_table(summaries: &[Summary]) -> std::io::Result<()> {
    let width = summaries
        .iter()
        .map(|s| s.name.len())
        .max()
        .unwrap_or(0)
        .max(4);
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "{:<width$}  {:>13}  {:>13}  {:>12}  {:>8}  {:>8}",
        "case", "peak |dx| mm", "peak |dy| mm", "final dy mm", "steps", "time s"
    )?;
    for s in summaries {
        writeln!(
            out,
            "{:<width$}  {:>13.4}  {:>13.4}  {:>12.4}  {:>8}  {:>8.3}",
            s.name,
            s.ender_dx.map_or(f64::NAN, |p| p.peak_abs) * 1e3,
            s.ender_dy.map_or(f64::NAN, |p| p.peak_abs) * 1e3,
            s.ender_dy.map_or(f64::NAN, |p| p.last) * 1e3,
            s.solver.accepted_steps,
            s.timing.integrating_s
        )?;
    }
    out.flush()
}
