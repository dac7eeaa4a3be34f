//! Cleaning, decimating and clipping the polylines of a chart.
//!
//! A series goes through: [`finite_runs`] (a non-finite x or y ends a run, so a gap is drawn
//! as a gap), [`crop_x`] (only the samples near the visible x range), [`decimate_min_max`]
//! (at most two points per pixel column) and [`clip`] (the exact visible pieces).

/// Splits the points (x_i, y_i) into runs of consecutive finite points.
pub(crate) fn finite_runs(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    // the common case, every point finite: one run of all of them, built in one pass
    if x.iter().chain(y).all(|v| v.is_finite()) {
        return if x.is_empty() || y.is_empty() {
            Vec::new()
        } else {
            vec![x.iter().copied().zip(y.iter().copied()).collect()]
        };
    }
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for (&xi, &yi) in x.iter().zip(y) {
        if xi.is_finite() && yi.is_finite() {
            run.push((xi, yi));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// True when x never decreases along `points`.
fn sorted_by_x(points: &[(f64, f64)]) -> bool {
    points.windows(2).all(|w| w[0].0 <= w[1].0)
}

/// The part of a run sorted by x that can show in [lo, hi]: the points inside plus one
/// neighbour on each side, so lines reach the edges. An unsorted run is returned whole.
pub(crate) fn crop_x(points: &[(f64, f64)], lo: f64, hi: f64) -> &[(f64, f64)] {
    if !sorted_by_x(points) {
        return points;
    }
    let first = points.partition_point(|p| p.0 < lo).saturating_sub(1);
    let last = (points.partition_point(|p| p.0 <= hi) + 1).min(points.len());
    if first >= last {
        &[]
    } else {
        &points[first..last]
    }
}

/// Reduces a polyline to at most two points per pixel column, keeping its shape.
///
/// The x range of `points` is cut into `columns` equal columns; of the points in a column
/// only the one with the smallest and the one with the largest y are kept, in their original
/// order, so every peak and trough survives (the global minimum and maximum in particular)
/// and the drawn line covers the same pixels as the full one, up to one pixel. The first
/// and last points are always kept, so at most 2·`columns` + 2 points remain.
///
/// `points` must be finite and sorted by x; otherwise, or when there are at most
/// 2·`columns` points, they are returned unchanged.
///
/// ```
/// let points: Vec<(f64, f64)> = (0..8001).map(|i| (i as f64 * 1e-3, (i as f64).sin())).collect();
/// let fewer = spacearm_plot::decimate_min_max(&points, 800);
/// assert!(fewer.len() <= 2 * 800 + 2);
/// ```
pub fn decimate_min_max(points: &[(f64, f64)], columns: usize) -> Vec<(f64, f64)> {
    let n = points.len();
    if columns == 0 || n <= 2 * columns || !sorted_by_x(points) {
        return points.to_vec();
    }
    let (x0, x1) = (points[0].0, points[n - 1].0);
    if x1 <= x0 || !(x1 - x0).is_finite() {
        return points.to_vec();
    }
    let scale = columns as f64 / (x1 - x0);
    let column_of = |x: f64| (((x - x0) * scale) as usize).min(columns - 1);

    let mut out = Vec::with_capacity(2 * columns);
    let mut flush = |i_min: usize, i_max: usize| {
        out.push(points[i_min.min(i_max)]);
        if i_min != i_max {
            out.push(points[i_min.max(i_max)]);
        }
    };
    let (mut column, mut i_min, mut i_max) = (column_of(x0), 0, 0);
    for (i, p) in points.iter().enumerate().skip(1) {
        let c = column_of(p.0);
        if c != column {
            flush(i_min, i_max);
            (column, i_min, i_max) = (c, i, i);
        } else if p.1 < points[i_min].1 {
            i_min = i;
        } else if p.1 > points[i_max].1 {
            i_max = i;
        }
    }
    flush(i_min, i_max);
    // the ends, so the line spans the same x range
    if out.first() != Some(&points[0]) {
        out.insert(0, points[0]);
    }
    if out.last() != Some(&points[n - 1]) {
        out.push(points[n - 1]);
    }
    out
}

/// The pieces of a polyline inside the rectangle [x0, x1] × [y0, y1] (Liang–Barsky per
/// segment). A lone point inside is kept as a one-point piece.
pub(crate) fn clip(
    points: &[(f64, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut piece: Vec<(f64, f64)> = Vec::new();
    if points.len() == 1 && inside(points[0]) {
        return vec![points.to_vec()];
    }
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let Some((ca, cb)) = clip_segment(a, b, (x0, x1), (y0, y1)) else {
            if !piece.is_empty() {
                pieces.push(std::mem::take(&mut piece));
            }
            continue;
        };
        if piece.last() != Some(&ca) {
            if !piece.is_empty() {
                pieces.push(std::mem::take(&mut piece));
            }
            piece.push(ca);
        }
        piece.push(cb);
        if cb != b {
            pieces.push(std::mem::take(&mut piece));
        }
    }
    if !piece.is_empty() {
        pieces.push(piece);
    }
    pieces
}

/// The part of segment a→b inside the rectangle, if any.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    // p·t ≤ q for each of the four edges
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            (a.0 + t * dx, a.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nan_splits_a_series_into_two_runs() {
        let runs = finite_runs(&[0.0, 1.0, 2.0, 3.0], &[1.0, f64::NAN, 2.0, 3.0]);
        assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }

    #[test]
    fn crop_keeps_one_neighbour_outside_each_edge() {
        let p: Vec<(f64, f64)> = (0..10).map(|i| (i as f64, 0.0)).collect();
        let c = crop_x(&p, 2.5, 5.5);
        assert_eq!((c[0].0, c[c.len() - 1].0), (2.0, 6.0));
    }

    #[test]
    fn a_segment_leaving_the_box_is_cut_at_the_edge() {
        let pieces = clip(&[(0.0, 0.0), (2.0, 2.0)], (0.0, 1.0), (0.0, 10.0));
        assert_eq!(pieces, vec![vec![(0.0, 0.0), (1.0, 1.0)]]);
    }

    #[test]
    fn a_line_crossing_the_box_twice_gives_two_pieces() {
        let p = [(0.0, 0.0), (1.0, 5.0), (2.0, 0.0), (3.0, 5.0)];
        let pieces = clip(&p, (0.0, 3.0), (0.0, 2.5));
        assert_eq!(pieces.len(), 2);
    }
}
