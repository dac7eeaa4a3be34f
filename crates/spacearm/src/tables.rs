//! Measured inputs given as tables: reading them from CSV text, and the two interpolants they
//! use — piecewise-linear (ender loads, drive torques) and the not-a-knot cubic spline (base
//! motion). The core reads no file: the caller (the CLI, Python) reads the file named in the
//! scenario and hands its text to [`parse_csv`] through [`crate::scenario::load_str_with`].
//!
//! ## CSV format
//!
//! ```text
//! # comment lines and blank lines are skipped anywhere
//! t, fx, fy, mz          <- the header: the first other line, column names in any order
//! 0.0, 0.0, 0.0, 0.0
//! 0.01, 12.5, -3.0, 0.1
//! ```
//!
//! Fields are separated by commas, surrounding spaces and a trailing `\r` are ignored. Every
//! column the table needs must be named once; other names are refused (as unknown keys of a
//! scenario are). Every row has one finite number per column; `t` is strictly increasing; a table
//! has at least [`parse_csv`]'s `min_rows` rows. A mistake is a [`TableError`] naming the file,
//! the line and the column (1-based, in characters) of the offending field.
//!
//! ## Events
//!
//! Both interpolants are evaluated segment by segment, and the simulator cuts the run at every
//! knot inside it (an interpolant's derivative jumps there), so no integration step spans a
//! knot. A linear table is zero outside [t₀, t_last): it switches on and off like a pulse, by the
//! piece being integrated ([`LinearTable::value`]'s `inside`).

/// A table file could not be used: where, and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}:{column}: {message}")]
pub struct TableError {
    /// The file as the caller names it (relative to the working directory, say).
    pub file: String,
    /// 1-based line (0: the file as a whole).
    pub line: usize,
    /// 1-based column in characters (0: the line as a whole).
    pub column: usize,
    /// What is wrong and what was expected.
    pub message: String,
}

/// Read a table with the columns `columns` (the first one the time, strictly increasing) from
/// CSV `text` (module docs); `file` names it in errors. Returns one vector per column of
/// `columns`, in that order, each with one value per row.
///
/// # Errors
/// A [`TableError`] for a missing header, a missing, repeated or unknown column, a row with too
/// few or too many fields, a field that is not a finite number, a time that does not increase,
/// or fewer than `min_rows` rows.
pub fn parse_csv(
    text: &str,
    file: &str,
    columns: &[&str],
    min_rows: usize,
) -> Result<Vec<Vec<f64>>, TableError> {
    let err = |line: usize, column: usize, message: String| TableError {
        file: file.to_string(),
        line,
        column,
        message,
    };
    let expected = columns.join(", ");
    let mut lines = text
        .split('\n')
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    // the header: each needed column exactly once, nothing else
    let Some((header_line, header)) = lines.next() else {
        return Err(err(
            0,
            0,
            format!("no header line: expected the column names {expected} on the first line"),
        ));
    };
    let position = header_positions(header_line, header, columns, &err)?;
    // the rows: one finite number per column, time strictly increasing
    let mut out: Vec<Vec<f64>> = vec![Vec::new(); columns.len()];
    let mut rows = 0;
    let mut last_line = header_line;
    for (line, text) in lines {
        read_row(line, text, &position, columns, &mut out, &err)?;
        rows += 1;
        last_line = line;
    }
    if rows < min_rows {
        return Err(err(
            last_line,
            0,
            format!("{rows} rows; the table needs at least {min_rows}"),
        ));
    }
    Ok(out)
}

/// An error at a line and character column of the table's file (see [`parse_csv`]).
type Located<'a> = dyn Fn(usize, usize, String) -> TableError + 'a;

/// The header at line `header_line`: the field index of each of `columns`, each named exactly
/// once and nothing else named.
fn header_positions(
    header_line: usize,
    header: &str,
    columns: &[&str],
    err: &Located<'_>,
) -> Result<Vec<usize>, TableError> {
    let expected = columns.join(", ");
    let fields = split_fields(header);
    let mut position = vec![usize::MAX; columns.len()];
    for (k, (col, name)) in fields.iter().enumerate() {
        match columns.iter().position(|c| c == name) {
            Some(j) if position[j] != usize::MAX => {
                return Err(err(
                    header_line,
                    *col,
                    format!("column \"{name}\" is named twice"),
                ));
            }
            Some(j) => position[j] = k,
            None => {
                return Err(err(
                    header_line,
                    *col,
                    format!("unknown column \"{name}\"; expected the columns {expected}"),
                ));
            }
        }
    }
    if let Some(j) = position.iter().position(|&p| p == usize::MAX) {
        return Err(err(
            header_line,
            0,
            format!(
                "missing column \"{}\": the header must name the columns {expected}",
                columns[j]
            ),
        ));
    }
    Ok(position)
}

/// One row at line `line`: a finite number per column (at the header's `position`s), the time
/// (column 0) after the previous row's, pushed onto `out`.
fn read_row(
    line: usize,
    text: &str,
    position: &[usize],
    columns: &[&str],
    out: &mut [Vec<f64>],
    err: &Located<'_>,
) -> Result<(), TableError> {
    let fields = split_fields(text);
    if fields.len() != position.len() {
        let column = fields.get(position.len()).map_or(0, |f| f.0);
        return Err(err(
            line,
            column,
            format!(
                "{} fields, expected {} ({})",
                fields.len(),
                position.len(),
                columns.join(", ")
            ),
        ));
    }
    for (j, &k) in position.iter().enumerate() {
        let (col, field) = fields[k];
        let x: f64 = field.parse().map_err(|_| {
            err(
                line,
                col,
                format!("column \"{}\": not a number: \"{field}\"", columns[j]),
            )
        })?;
        if !x.is_finite() {
            return Err(err(
                line,
                col,
                format!(
                    "column \"{}\": must be a finite number, got {field}",
                    columns[j]
                ),
            ));
        }
        if j == 0
            && let Some(&prev) = out[0].last()
            && x <= prev
        {
            return Err(err(
                line,
                col,
                format!(
                    "column \"{}\": times must increase strictly, got {x} after {prev}",
                    columns[0]
                ),
            ));
        }
        out[j].push(x);
    }
    Ok(())
}

/// The fields of one CSV line with the 1-based character column where each starts (after the
/// spaces before it).
fn split_fields(line: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start = 0;
    for part in line.split(',') {
        let lead = part.len() - part.trim_start().len();
        let column = line[..start + lead].chars().count() + 1;
        out.push((column, part.trim()));
        start += part.len() + 1;
    }
    out
}

/// Index j of the segment [t_j, t_{j+1}] of `knots` that holds `t`, clamped to the first and
/// last segments (`knots` has ≥ 2 strictly increasing values).
#[inline]
fn segment(knots: &[f64], t: f64) -> usize {
    // the number of knots ≤ t, minus one, within 0..=len−2
    let above = knots.partition_point(|&k| k <= t);
    above.saturating_sub(1).min(knots.len() - 2)
}

/// Channels sampled at common times, linear between them and zero outside [t₀, t_last).
///
/// ```text
/// y(t) = y_j + (y_{j+1} − y_j)·(t − t_j)/(t_{j+1} − t_j)   on [t_j, t_{j+1}],   0 outside [t₀, t_last)
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LinearTable {
    /// t_j (s): ≥ 2 strictly increasing times.
    pub times: Vec<f64>,
    /// One vector of values per channel, each as long as `times`.
    pub channels: Vec<Vec<f64>>,
}

impl LinearTable {
    /// The first and last time (s).
    pub fn span(&self) -> (f64, f64) {
        (self.times[0], self.times[self.times.len() - 1])
    }

    /// Channel `c` at time `t` (s), on or off, and on which segment, by the time `inside`: a time
    /// inside the event-free piece being integrated (`inside = t` for one instant).
    ///
    /// The segment holding `inside` is used for every `t` of its piece (the knots are events, so
    /// `t` lies in it up to its ends).
    #[inline]
    pub fn value(&self, c: usize, t: f64, inside: f64) -> f64 {
        let (t0, t1) = self.span();
        if inside < t0 || inside >= t1 {
            return 0.0;
        }
        let j = segment(&self.times, inside);
        let (ta, tb) = (self.times[j], self.times[j + 1]);
        let y = &self.channels[c];
        y[j] + (y[j + 1] - y[j]) * (t - ta) / (tb - ta)
    }
}

/// The not-a-knot cubic spline through (t_j, y_j), as SciPy's `CubicSpline(t, y)` (its default
/// boundary condition) builds it: on each segment
///
/// ```text
/// s(t) = y_j + d_j·u + c_j·u² + b_j·u³,   u = t − t_j
/// ```
///
/// with the slopes d_j from the tridiagonal system of C² continuity and, at both ends, a
/// continuous third derivative across the second and the second-to-last knots (not-a-knot).
/// As in SciPy, two points give the straight line and three the parabola through them. The
/// system is solved by Gaussian elimination with partial pivoting (LAPACK's `dgtsv`; SciPy uses
/// the banded `gbsv`). Outside [t₀, t_last] the end segments' cubics extend (SciPy's
/// `extrapolate=True`); a base-motion table must cover the whole run, so they are never used
/// there.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    /// t_j (s): ≥ 2 strictly increasing knots.
    knots: Vec<f64>,
    /// Per segment (one fewer than the knots): [b_j, c_j, d_j, y_j], the coefficients of u³, u²,
    /// u, 1 (SciPy's `c[:, j]`).
    coefficients: Vec<[f64; 4]>,
}

impl CubicSpline {
    /// The spline through (`t[j]`, `y[j]`); `t` has ≥ 2 strictly increasing values and `y` as
    /// many (checked by [`parse_csv`] for a table read from a file; here by assertion).
    ///
    /// # Panics
    /// If `t` and `y` differ in length, or have fewer than 2 values.
    pub fn new(t: &[f64], y: &[f64]) -> CubicSpline {
        assert!(
            t.len() == y.len() && t.len() >= 2,
            "a spline needs ≥ 2 points"
        );
        let n = t.len();
        let dx: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let slope: Vec<f64> = (0..n - 1).map(|j| (y[j + 1] - y[j]) / dx[j]).collect();
        let s = match n {
            // the line
            2 => vec![slope[0], slope[0]],
            // the parabola through the three points
            3 => {
                let a = [
                    [1.0, 1.0, 0.0],
                    [dx[1], 2.0 * (dx[0] + dx[1]), dx[0]],
                    [0.0, 1.0, 1.0],
                ];
                let b = [
                    2.0 * slope[0],
                    3.0 * (dx[0] * slope[1] + dx[1] * slope[0]),
                    2.0 * slope[1],
                ];
                solve3(a, b).to_vec()
            }
            _ => not_a_knot_slopes(t, &dx, &slope),
        };
        // SciPy: tt = (s_j + s_{j+1} − 2 m_j)/dx_j, c0 = tt/dx_j, c1 = (m_j − s_j)/dx_j − tt
        let coefficients = (0..n - 1)
            .map(|j| {
                let tt = (s[j] + s[j + 1] - 2.0 * slope[j]) / dx[j];
                [tt / dx[j], (slope[j] - s[j]) / dx[j] - tt, s[j], y[j]]
            })
            .collect();
        CubicSpline {
            knots: t.to_vec(),
            coefficients,
        }
    }

    /// The knots t_j (s).
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// (s, s′, s″) at `t`, on the segment that holds `t` (the end segments beyond the knots).
    #[inline]
    pub fn eval(&self, t: f64) -> [f64; 3] {
        let j = segment(&self.knots, t);
        let [b, c, d, y] = self.coefficients[j];
        let u = t - self.knots[j];
        [
            ((b * u + c) * u + d) * u + y,
            (3.0 * b * u + 2.0 * c) * u + d,
            6.0 * b * u + 2.0 * c,
        ]
    }
}

/// The slopes s_j of the not-a-knot spline, n ≥ 4 (SciPy's `CubicSpline._cubic`, verbatim).
fn not_a_knot_slopes(x: &[f64], dx: &[f64], slope: &[f64]) -> Vec<f64> {
    let n = x.len();
    // rows i = 1..n−2: dx_i s_{i−1} + 2(dx_{i−1} + dx_i) s_i + dx_{i−1} s_{i+1} = 3(dx_i m_{i−1} + dx_{i−1} m_i)
    let mut lower = vec![0.0; n - 1]; // A[i][i−1], i = 1..n−1
    let mut diag = vec![0.0; n];
    let mut upper = vec![0.0; n - 1]; // A[i][i+1], i = 0..n−2
    let mut b = vec![0.0; n];
    for i in 1..n - 1 {
        lower[i - 1] = dx[i];
        diag[i] = 2.0 * (dx[i - 1] + dx[i]);
        upper[i] = dx[i - 1];
        b[i] = 3.0 * (dx[i] * slope[i - 1] + dx[i - 1] * slope[i]);
    }
    // not-a-knot at the start: the third derivative continuous at x_1
    let d = x[2] - x[0];
    diag[0] = dx[1];
    upper[0] = d;
    b[0] = ((dx[0] + 2.0 * d) * dx[1] * slope[0] + dx[0] * dx[0] * slope[1]) / d;
    // and at the end, at x_{n−2}
    let d = x[n - 1] - x[n - 3];
    diag[n - 1] = dx[n - 3];
    lower[n - 2] = d;
    b[n - 1] = (dx[n - 2] * dx[n - 2] * slope[n - 3]
        + (2.0 * d + dx[n - 2]) * dx[n - 3] * slope[n - 2])
        / d;
    solve_tridiagonal(lower, diag, upper, b)
}

/// Solve the tridiagonal system (sub-diagonal `dl`, diagonal `d`, super-diagonal `du`) · x = `b`
/// by Gaussian elimination with partial pivoting, as LAPACK's `dgtsv` (a row swap fills a
/// second super-diagonal). The spline's systems are non-singular for strictly increasing knots.
fn solve_tridiagonal(
    mut dl: Vec<f64>,
    mut d: Vec<f64>,
    mut du: Vec<f64>,
    mut b: Vec<f64>,
) -> Vec<f64> {
    let n = d.len();
    let mut du2 = vec![0.0; n.saturating_sub(2)];
    for i in 0..n - 1 {
        if d[i].abs() >= dl[i].abs() {
            // no interchange: eliminate the sub-diagonal with row i
            let fact = dl[i] / d[i];
            d[i + 1] -= fact * du[i];
            b[i + 1] -= fact * b[i];
            dl[i] = 0.0;
        } else {
            // interchange rows i and i+1, then eliminate
            let fact = d[i] / dl[i];
            d[i] = dl[i];
            let temp = d[i + 1];
            d[i + 1] = du[i] - fact * temp;
            if i + 2 < n {
                du2[i] = du[i + 1];
                du[i + 1] = -fact * du2[i];
            }
            du[i] = temp;
            b.swap(i, i + 1);
            b[i + 1] -= fact * b[i];
        }
    }
    // back substitution with the two super-diagonals
    b[n - 1] /= d[n - 1];
    if n > 1 {
        b[n - 2] = (b[n - 2] - du[n - 2] * b[n - 1]) / d[n - 2];
    }
    for i in (0..n.saturating_sub(2)).rev() {
        b[i] = (b[i] - du[i] * b[i + 1] - du2[i] * b[i + 2]) / d[i];
    }
    b
}

/// Solve the 3 × 3 system a·x = b by Gaussian elimination with partial pivoting.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> [f64; 3] {
    for k in 0..3 {
        let p = (k..3)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .unwrap_or(k);
        a.swap(k, p);
        b.swap(k, p);
        for i in k + 1..3 {
            let f = a[i][k] / a[k][k];
            for j in k..3 {
                a[i][j] -= f * a[k][j];
            }
            b[i] -= f * b[k];
        }
    }
    let mut x = [0.0; 3];
    for k in (0..3).rev() {
        let s: f64 = (k + 1..3).map(|j| a[k][j] * x[j]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Vec<Vec<f64>>, TableError> {
        parse_csv(text, "f.csv", &["t", "fx", "fy", "mz"], 2)
    }

    #[test]
    fn columns_may_come_in_any_order_with_comments_and_spaces() {
        let cols = parse("# a comment\n\n fy , t,mz,fx\r\n1, 0, 3, 4\n5,1,7,8\n").unwrap();
        assert_eq!(
            cols,
            vec![
                vec![0.0, 1.0],
                vec![4.0, 8.0],
                vec![1.0, 5.0],
                vec![3.0, 7.0]
            ]
        );
    }

    #[test]
    fn each_class_of_mistake_names_its_line_and_column() {
        let cases = [
            ("", 0, 0, "no header"),
            ("t,fx,fy\n0,1,2\n", 1, 0, "missing column \"mz\""),
            ("t,fx,fy,mz,extra\n", 1, 12, "unknown column \"extra\""),
            ("t,fx,fx,mz\n", 1, 6, "named twice"),
            ("t,fx,fy,mz\n0,1,2\n", 2, 0, "3 fields, expected 4"),
            ("t,fx,fy,mz\n0,1,2,3,4\n", 2, 9, "5 fields"),
            (
                "t,fx,fy,mz\n0,1,abc,3\n1,1,1,1\n",
                2,
                5,
                "column \"fy\": not a number",
            ),
            ("t,fx,fy,mz\n0,1,NaN,3\n", 2, 5, "finite"),
            ("t,fx,fy,mz\n0,1,2,3\n0,1,2,3\n", 3, 1, "increase strictly"),
            (
                "t,fx,fy,mz\n0,1,2,3\n",
                2,
                0,
                "1 rows; the table needs at least 2",
            ),
        ];
        for (text, line, column, needle) in cases {
            let e = parse(text).unwrap_err();
            assert_eq!((e.line, e.column), (line, column), "{text:?}: {e}");
            assert!(e.message.contains(needle), "{text:?}: {e}");
            assert!(
                e.to_string()
                    .starts_with(&format!("f.csv:{line}:{column}: "))
            );
        }
    }

    #[test]
    fn a_linear_table_interpolates_and_is_off_outside_its_span() {
        let tab = LinearTable {
            times: vec![1.0, 2.0, 4.0],
            channels: vec![vec![10.0, 20.0, 0.0]],
        };
        assert_eq!(tab.value(0, 0.5, 0.5), 0.0);
        assert_eq!(tab.value(0, 1.0, 1.0), 10.0);
        assert_eq!(tab.value(0, 1.5, 1.5), 15.0);
        assert_eq!(tab.value(0, 3.0, 3.0), 10.0);
        // the last time is off for one instant, on for the piece that ends there
        assert_eq!(tab.value(0, 4.0, 4.0), 0.0);
        assert_eq!(tab.value(0, 2.0, 2.0), 20.0);
        assert_eq!(tab.value(0, 4.0, 3.0), 0.0);
        let step = LinearTable {
            times: vec![1.0, 2.0],
            channels: vec![vec![5.0, 5.0]],
        };
        assert_eq!(step.value(0, 2.0, 1.0), 5.0);
        assert_eq!(step.value(0, 1.0, 0.0), 0.0);
    }

    #[test]
    fn a_spline_reproduces_cubics_exactly() {
        // not-a-knot reproduces any cubic; 2 and 3 points any line and parabola
        let p = |t: f64| 0.3 * t * t * t - 1.2 * t * t + 0.5 * t - 2.0;
        let dp = |t: f64| 0.9 * t * t - 2.4 * t + 0.5;
        let ddp = |t: f64| 1.8 * t - 2.4;
        let t = [-1.0, -0.2, 0.5, 0.7, 2.0, 3.5];
        let y: Vec<f64> = t.iter().map(|&x| p(x)).collect();
        let s = CubicSpline::new(&t, &y);
        for k in 0..=90 {
            let x = -1.0 + 4.5 * k as f64 / 90.0;
            let [v, d, dd] = s.eval(x);
            assert!(
                (v - p(x)).abs() < 1e-12
                    && (d - dp(x)).abs() < 1e-11
                    && (dd - ddp(x)).abs() < 1e-10,
                "{x}"
            );
        }
        let q = |t: f64| 2.0 * t * t - t + 1.0;
        let s = CubicSpline::new(&[0.0, 0.3, 1.0], &[q(0.0), q(0.3), q(1.0)]);
        let [v, d, dd] = s.eval(0.8);
        assert!((v - q(0.8)).abs() < 1e-13 && (d - 2.2).abs() < 1e-12 && (dd - 4.0).abs() < 1e-11);
        let s = CubicSpline::new(&[1.0, 3.0], &[2.0, 6.0]);
        assert_eq!(s.eval(2.0), [4.0, 2.0, 0.0]);
    }

    #[test]
    fn the_tridiagonal_solver_pivots() {
        // a zero first pivot needs an interchange
        let x = solve_tridiagonal(
            vec![1.0, 1.0],
            vec![0.0, 2.0, 3.0],
            vec![1.0, 1.0],
            vec![1.0, 4.0, 5.0],
        );
        let r = [
            x[1] - 1.0,
            x[0] + 2.0 * x[1] + x[2] - 4.0,
            x[1] + 3.0 * x[2] - 5.0,
        ];
        assert!(r.iter().all(|e| e.abs() < 1e-14), "{x:?}");
    }
}
