//! `spacearm view DIR`: write `DIR/view.html` for a run folder (the output of `run`, or one case
//! folder of `paper`), from its `scenario.toml` and `timeseries.csv`.
//!
//! The page is replaced atomically (written beside it, then renamed); nothing else in DIR is
//! touched but its manifest (`.spacearm-output`, when DIR is a spacearm output), which then
//! lists `view.html`, and DIR is locked against other writers meanwhile. A missing or malformed input file is bad input (exit code 2), naming the file, and
//! for the time series the line and column.

use std::path::Path;

use anyhow::{Context, anyhow};
use spacearm::Model;
use spacearm::Trajectory;

use crate::cli::ViewArgs;
use crate::error::{CliError, CliResult, ResultExt};
use crate::output::{SCENARIO, TIMESERIES};
use crate::view::{self, Nav, VIEW};

/// Read the run folder and write its view.
pub fn view(args: &ViewArgs) -> CliResult<()> {
    let dir = &args.dir;
    if !dir.is_dir() {
        return Err(CliError::bad_input(anyhow!(
            "`{}` is not a directory; give a run folder (the --out of `spacearm run`)",
            dir.display()
        )));
    }
    if dir.join(crate::commands::paper::INDEX).is_file() {
        return Err(CliError::bad_input(anyhow!(
            "`{}` is a `paper` output, which already has a view per case and an index.html; \
             give one case folder, such as `{}`",
            dir.display(),
            dir.join("E1-I1").display()
        )));
    }
    let (model, traj) = read_run(dir)?;
    let frames = view::scene::frame_samples(traj.len()).len();
    let page = view::render(&model, &traj, Nav::Alone)
        .map_err(|e| CliError::bad_input(e).context(format!("`{}`", dir.display())))?;
    // a spacearm output keeps its manifest true (and is locked while the page is written)
    let _output = match crate::staging::Manifest::read(dir)? {
        Some(m) => Some(crate::staging::InPlace::open(dir, &m.command, &[VIEW])?),
        None => None,
    };
    write_atomically(&dir.join(VIEW), page.as_bytes())?;
    if !args.quiet {
        super::note(&format!(
            "{}: {} samples, {frames} frames -> {}",
            model.name,
            traj.len(),
            dir.join(VIEW).display()
        ));
    }
    Ok(())
}

/// The model of `dir/scenario.toml` and the trajectory of `dir/timeseries.csv`.
pub fn read_run(dir: &Path) -> CliResult<(Model, Trajectory)> {
    let scenario = dir.join(SCENARIO);
    if !scenario.is_file() {
        return Err(CliError::bad_input(anyhow!(
            "`{}` is not a run folder: it has no {SCENARIO} (a run folder is the --out of \
             `spacearm run`, holding {SCENARIO} and {TIMESERIES})",
            dir.display()
        )));
    }
    let model = super::load_scenario(&scenario)?;
    let csv_path = dir.join(TIMESERIES);
    let format = model.output.format;
    if format != spacearm::columns::Format::Csv && !csv_path.exists() {
        return Err(CliError::bad_input(anyhow!(
            "`{}` holds {} (`[output] format = \"{}\"`); `spacearm view` reads {TIMESERIES}: \
             draw the view while running (`spacearm run --view`) or run with --format csv",
            dir.display(),
            crate::timeseries::file_name(format),
            format.name()
        )));
    }
    let text = std::fs::read_to_string(&csv_path)
        .with_context(|| format!("cannot read `{}`", csv_path.display()))
        .bad_input()?;
    let traj = parse_timeseries(&text).map_err(|e| {
        CliError::bad_input(anyhow!("{}:{}: {}", csv_path.display(), e.line, e.message))
    })?;
    // the columns the view cannot do without
    for name in std::iter::once("t".to_string()).chain((1..=model.n()).map(|i| format!("theta{i}")))
    {
        if traj.column(&name).is_none() {
            return Err(CliError::bad_input(anyhow!(
                "{}:1: no column `{name}` (the scenario has {} links; the view needs t and \
                 theta1..theta{})",
                csv_path.display(),
                model.n(),
                model.n()
            )));
        }
    }
    Ok((model, traj))
}

/// A located error of the time series.
#[derive(Debug)]
pub struct CsvError {
    /// 1-based line.
    pub line: usize,
    pub message: String,
}

/// Parse a `timeseries.csv`: a header of names, then rows of as many numbers.
pub fn parse_timeseries(text: &str) -> Result<Trajectory, CsvError> {
    let err = |line, message: String| CsvError { line, message };
    let mut lines = text.lines();
    let header = lines
        .next()
        .filter(|h| !h.trim().is_empty())
        .ok_or_else(|| err(1, "empty file: expected a header of column names".into()))?;
    let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
    for (i, name) in names.iter().enumerate() {
        if name.is_empty() {
            return Err(err(1, format!("column {} has an empty name", i + 1)));
        }
        if names[..i].contains(name) {
            return Err(err(1, format!("column `{name}` appears twice")));
        }
    }
    let mut columns = vec![Vec::new(); names.len()];
    for (k, row) in lines.enumerate() {
        let line = k + 2;
        if row.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = row.split(',').collect();
        if cells.len() != names.len() {
            return Err(err(
                line,
                format!(
                    "{} values, expected {} (one per column of the header)",
                    cells.len(),
                    names.len()
                ),
            ));
        }
        for ((cell, name), column) in cells.iter().zip(&names).zip(&mut columns) {
            let value: f64 = cell
                .trim()
                .parse()
                .map_err(|_| err(line, format!("column `{name}`: `{cell}` is not a number")))?;
            column.push(value);
        }
    }
    if columns.first().is_none_or(Vec::is_empty) {
        return Err(err(
            2,
            "no samples: expected rows of numbers after the header".into(),
        ));
    }
    Ok(Trajectory { names, columns })
}

/// Write `path` by writing a sibling and renaming it over `path`, so a reader sees the old page
/// or the new one, never half of one.
fn write_atomically(path: &Path, bytes: &[u8]) -> CliResult<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp-{}", std::process::id()));
    let tmp = std::path::PathBuf::from(tmp);
    let result = std::fs::write(&tmp, bytes)
        .and_then(|()| std::fs::rename(&tmp, path))
        .with_context(|| format!("cannot write `{}`", path.display()))
        .failure();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::parse_timeseries;

    #[test]
    fn a_time_series_reads_back_exactly() {
        let t = parse_timeseries("t,theta1\n0,0.1\n0.5,1.4617991701357344e-30\n").unwrap();
        assert_eq!(t.names, ["t", "theta1"]);
        assert_eq!(
            t.columns,
            [vec![0.0, 0.5], vec![0.1, 1.4617991701357344e-30]]
        );
    }

    #[test]
    fn bad_time_series_name_the_line_and_column() {
        let e = parse_timeseries("t,theta1\n0,0\n0.1,x\n").unwrap_err();
        assert_eq!(
            (e.line, e.message.as_str()),
            (3, "column `theta1`: `x` is not a number")
        );
        let e = parse_timeseries("t,theta1\n0\n").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.message.contains("1 values, expected 2"), "{}", e.message);
        let e = parse_timeseries("").unwrap_err();
        assert_eq!(e.line, 1);
        let e = parse_timeseries("t,t\n0,0\n").unwrap_err();
        assert!(e.message.contains("twice"));
        let e = parse_timeseries("t,theta1\n").unwrap_err();
        assert!(e.message.contains("no samples"));
    }
}
