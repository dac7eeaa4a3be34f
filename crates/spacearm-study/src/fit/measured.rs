//! A measured response: a column `t` and any output columns, NaN for a missing sample.
//!
//! [`Measured::parse_csv`] reads the text of a CSV file (a header line of names, then one line
//! of numbers per sample; `NaN`, `nan` or an empty cell is a missing sample); [`Measured::new`]
//! takes the columns directly (Python's DataFrame). Both check what does not depend on the
//! scenario: equal lengths, `t` present, finite and strictly increasing, no duplicate name.
//! Which names are output columns and whether the times lie inside the run is checked by
//! `fit::Problem::new`, which knows the model.

use super::FitError;

/// The measured table.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// Sample times (s), strictly increasing.
    pub t: Vec<f64>,
    /// (name, values) for every column but `t`, in the file's order; NaN = missing.
    pub columns: Vec<(String, Vec<f64>)>,
    /// The 1-based line of sample k in the file (0 when not from a file), for messages.
    pub lines: Vec<usize>,
}

fn data_error(line: usize, column: Option<&str>, message: String) -> FitError {
    FitError::Data {
        line,
        column: column.map(str::to_string),
        message,
    }
}

impl Measured {
    /// The table from columns (`t` among them); sample k is called "row k" in messages.
    pub fn new(columns: Vec<(String, Vec<f64>)>) -> Result<Measured, FitError> {
        let n = columns.first().map_or(0, |c| c.1.len());
        for (name, v) in &columns {
            if v.len() != n {
                return Err(data_error(
                    0,
                    Some(name),
                    format!("has {} values, the first column {n}", v.len()),
                ));
            }
        }
        Measured::from_parts(columns, vec![0; n])
    }

    /// Parse the text of a CSV file.
    pub fn parse_csv(text: &str) -> Result<Measured, FitError> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or_else(|| {
            data_error(
                1,
                None,
                "the file is empty: expected a header line with a column `t`".into(),
            )
        })?;
        let names: Vec<String> = header
            .trim_start_matches('\u{feff}')
            .split(',')
            .map(|s| s.trim().trim_matches('"').to_string())
            .collect();
        let mut values: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        let mut line_numbers = Vec::new();
        for (i, line) in lines {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != names.len() {
                return Err(data_error(
                    i + 1,
                    None,
                    format!("{} cells, the header has {}", cells.len(), names.len()),
                ));
            }
            for ((cell, name), col) in cells.iter().zip(&names).zip(&mut values) {
                let cell = cell.trim();
                let x = if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
                    f64::NAN
                } else {
                    cell.parse::<f64>().map_err(|_| {
                        data_error(
                            i + 1,
                            Some(name),
                            format!("expected a number, got {cell:?}"),
                        )
                    })?
                };
                col.push(x);
            }
            line_numbers.push(i + 1);
        }
        Measured::from_parts(names.into_iter().zip(values).collect(), line_numbers)
    }

    fn from_parts(
        columns: Vec<(String, Vec<f64>)>,
        lines: Vec<usize>,
    ) -> Result<Measured, FitError> {
        let at = |k: usize| lines.get(k).copied().unwrap_or(0);
        for (i, (name, _)) in columns.iter().enumerate() {
            if name.is_empty() {
                return Err(data_error(1, None, format!("column {} has no name", i + 1)));
            }
            if columns[..i].iter().any(|(n, _)| n == name) {
                return Err(data_error(
                    1,
                    Some(name),
                    "appears twice in the header".into(),
                ));
            }
        }
        let Some(ti) = columns.iter().position(|(n, _)| n == "t") else {
            return Err(data_error(
                1,
                None,
                format!(
                    "no column `t` (the sample times, s); the columns are {}",
                    columns
                        .iter()
                        .map(|(n, _)| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        };
        let mut columns = columns;
        let (_, t) = columns.remove(ti);
        if t.is_empty() {
            return Err(data_error(1, None, "the table has no samples".into()));
        }
        for (k, &x) in t.iter().enumerate() {
            if !x.is_finite() {
                return Err(data_error(
                    at(k),
                    Some("t"),
                    format!("row {k}: every sample needs a finite time, got {x}"),
                ));
            }
            if k > 0 && x <= t[k - 1] {
                return Err(data_error(
                    at(k),
                    Some("t"),
                    format!(
                        "row {k}: times must increase strictly, got {x} after {}",
                        t[k - 1]
                    ),
                ));
            }
        }
        for (name, v) in &columns {
            if let Some(k) = v.iter().position(|x| x.is_infinite()) {
                return Err(data_error(
                    at(k),
                    Some(name),
                    format!(
                        "row {k}: {} is not a measurement (use NaN for a missing sample)",
                        v[k]
                    ),
                ));
            }
        }
        Ok(Measured { t, columns, lines })
    }

    /// The column `name`, if present.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_numbers_and_missing_cells() {
        let m = Measured::parse_csv("t,ender_dy,theta1\n0,1e-3,NaN\n0.5,,2\n1.0,nan,3\n").unwrap();
        assert_eq!(m.t, vec![0.0, 0.5, 1.0]);
        let dy = m.column("ender_dy").unwrap();
        assert_eq!(dy[0], 1e-3);
        assert!(dy[1].is_nan() && dy[2].is_nan());
        assert_eq!(m.column("theta1").unwrap()[1], 2.0);
        assert_eq!(m.lines, vec![2, 3, 4]);
    }

    #[test]
    fn mistakes_name_the_line_and_column() {
        let msg = |text: &str| Measured::parse_csv(text).unwrap_err().to_string();
        assert_eq!(
            msg("t,ender_dy\n0,1\n0.1,x\n"),
            "line 3: column `ender_dy`: expected a number, got \"x\""
        );
        assert!(msg("ender_dy\n1\n").contains("no column `t`"));
        assert!(
            msg("t,a\n0,1\n0,2\n")
                .starts_with("line 3: column `t`: row 1: times must increase strictly")
        );
        assert!(msg("t,a\n0,1,2\n").starts_with("line 2: 3 cells, the header has 2"));
        assert!(msg("t,a,a\n0,1,2\n").contains("appears twice"));
        assert!(msg("").contains("empty"));
        assert!(msg("t,a\n").contains("no samples"));
        assert!(msg("t,a\nnan,1\n").contains("finite time"));
    }
}
