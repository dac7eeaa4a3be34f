//! Axis ranges, tick positions and tick labels.
//!
//! Ticks sit at "nice" multiples (1, 2, 2.5 or 5 × 10^k) and every label of one axis has the
//! same number of decimals, so "0.0 0.5 1.0" rather than "0 0.5 1". Values of 10⁵ and above
//! or below 10⁻³ are labelled by their mantissa and the axis title gets the factor
//! ("Amplitude (m) ×10⁻⁶"). A log axis is drawn in log10 space: its range and ticks are
//! exponents, labelled 10ⁿ.

/// The finite minimum and maximum of `values`, or `None` when there is none.
pub(crate) fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Widens `(lo, hi)` by `pad_lo`·span below and `pad_hi`·span above. A constant signal
/// (span ≈ 0) gets ±10 % of its value, or ±1 around zero, so it is drawn as a level line in
/// the middle of the plot.
pub(crate) fn padded((lo, hi): (f64, f64), pad_lo: f64, pad_hi: f64) -> (f64, f64) {
    let scale = lo.abs().max(hi.abs());
    let span = hi - lo;
    if span.is_nan() || span <= 1e-12 * scale {
        let half = if scale > 0.0 { 0.1 * scale } else { 1.0 };
        let mid = 0.5 * (lo + hi);
        return (mid - half, mid + half);
    }
    let (lo, hi) = (lo - pad_lo * span, hi + pad_hi * span);
    if (hi - lo).is_finite() {
        (lo, hi)
    } else {
        (f64::MIN / 2.0, f64::MAX / 2.0)
    }
}

/// How the values of an axis map to the plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scale {
    /// The value itself.
    Linear,
    /// log10 of the value; the axis range and ticks are exponents.
    Log10,
}

/// One axis: its range in plot coordinates, tick positions, their labels and the title.
#[derive(Debug, Clone)]
pub(crate) struct Axis {
    /// Lower end, in plot coordinates (the exponent on a log axis).
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Tick positions in plot coordinates, inside [lo, hi].
    pub ticks: Vec<f64>,
    /// One label per tick.
    pub labels: Vec<String>,
    /// Axis description, with the unit and any ×10ⁿ factor.
    pub title: String,
}

impl Axis {
    /// An axis over `(lo, hi)` (plot coordinates) with about `target` ticks.
    pub(crate) fn new((lo, hi): (f64, f64), scale: Scale, target: usize, title: &str) -> Self {
        match scale {
            Scale::Linear => Self::linear(lo, hi, target, title),
            Scale::Log10 => Self::log10(lo, hi, target, title),
        }
    }

    fn linear(lo: f64, hi: f64, target: usize, title: &str) -> Self {
        let step = nice_step(hi - lo, target.max(2));
        let ticks = multiples(lo, hi, step);
        let max_abs = ticks.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut title = title.to_string();
        let labels = if max_abs >= 1e5 || (max_abs > 0.0 && max_abs < 1e-3) {
            // mantissa · 10^e, with e shared by the axis and written in the title
            let e = max_abs.log10().floor() as i32;
            let f = 10f64.powi(e);
            let d = decimals(step / f);
            title.push_str(&format!(" ×10{}", superscript(e)));
            ticks.iter().map(|v| fixed(v / f, d)).collect()
        } else {
            let d = decimals(step);
            ticks.iter().map(|v| fixed(*v, d)).collect()
        };
        Self {
            lo,
            hi,
            ticks,
            labels,
            title,
        }
    }

    fn log10(lo: f64, hi: f64, target: usize, title: &str) -> Self {
        let (ticks, labels): (Vec<f64>, Vec<String>) = if hi - lo >= 2.0 {
            // whole decades: every one while they are not much more than the target count,
            // else every 2, 5, 10, …
            let step = if hi - lo <= 1.6 * target as f64 {
                1.0
            } else {
                nice_step(hi - lo, target.max(2)).max(1.0).round()
            };
            multiples(lo, hi, step)
                .into_iter()
                .map(|e| (e, format!("10{}", superscript(e.round() as i32))))
                .unzip()
        } else {
            // 1, 2, 5 × 10^k, or every digit when the range is narrow
            let mut picked = mantissa_ticks(lo, hi, &[1.0, 2.0, 5.0]);
            if picked.len() < 3 {
                picked = mantissa_ticks(lo, hi, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
            }
            picked
                .into_iter()
                .map(|(v, k)| (v.log10(), fixed(v, (-k).max(0) as usize)))
                .unzip()
        };
        Self {
            lo,
            hi,
            ticks,
            labels,
            title: title.to_string(),
        }
    }

    /// The label of the tick at `v` (the exact value plotters passes back).
    pub(crate) fn label(&self, v: f64) -> String {
        self.ticks
            .iter()
            .position(|t| *t == v)
            .map(|i| self.labels[i].clone())
            .unwrap_or_default()
    }
}

/// The step of about `target` intervals over `span`: 1, 2, 2.5 or 5 × 10^k.
fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return f64::NAN;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let nice = match norm {
        n if n <= 1.0 => 1.0,
        n if n <= 2.0 => 2.0,
        n if n <= 2.5 => 2.5,
        n if n <= 5.0 => 5.0,
        _ => 10.0,
    };
    nice * mag
}

/// The multiples of `step` in [lo, hi] (at most 200; none for a non-finite step).
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let drawable = step.is_finite() && step > 0.0 && (hi - lo) / step <= 200.0;
    if !drawable {
        return Vec::new();
    }
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    // k·step, with −0 written as 0
    (first..=last).map(|k| k as f64 * step + 0.0).collect()
}

/// Values m·10^k inside the exponent range [lo, hi], with their k.
fn mantissa_ticks(lo: f64, hi: f64, mantissas: &[f64]) -> Vec<(f64, i32)> {
    let (k0, k1) = (lo.floor() as i32, hi.ceil() as i32);
    let mut out = Vec::new();
    for k in k0..=k1 {
        for m in mantissas {
            let v = m * 10f64.powi(k);
            let e = v.log10();
            if e >= lo - 1e-9 && e <= hi + 1e-9 {
                out.push((v, k));
            }
        }
    }
    out
}

/// The fewest decimals that write multiples of `step` exactly (at most 12).
fn decimals(step: f64) -> usize {
    (0..=12)
        .find(|d| {
            let s = step * 10f64.powi(*d as i32);
            (s - s.round()).abs() < 1e-6 * s.abs().max(1.0)
        })
        .unwrap_or(12)
}

/// `v` with `d` decimals, with a typographic minus sign.
fn fixed(v: f64, d: usize) -> String {
    let s = format!("{:.*}", d, v + 0.0);
    let s = if s.trim_start_matches(['-', '0', '.']).is_empty() {
        s.replace('-', "")
    } else {
        s
    };
    s.replace('-', "\u{2212}")
}

/// `e` in Unicode superscript digits, e.g. −3 → "⁻³".
pub(crate) fn superscript(e: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if e < 0 {
        s.push('⁻');
    }
    for c in e.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c as usize - '0' as usize]);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_of_eight_seconds_are_whole_seconds() {
        let a = Axis::new((0.0, 8.0), Scale::Linear, 9, "t");
        assert_eq!(a.ticks, (0..=8).map(f64::from).collect::<Vec<_>>());
        assert_eq!(a.labels[3], "3");
    }

    #[test]
    fn labels_of_one_axis_share_their_decimals() {
        let a = Axis::new((-1.2, 1.2), Scale::Linear, 6, "y");
        assert_eq!(a.labels, ["−1.0", "−0.5", "0.0", "0.5", "1.0"]);
    }

    #[test]
    fn tiny_values_put_the_factor_in_the_title() {
        let a = Axis::new((0.0, 3e-6), Scale::Linear, 4, "x (m)");
        assert_eq!(a.title, "x (m) ×10⁻⁶");
        assert_eq!(a.labels.last().map(String::as_str), Some("3"));
    }

    #[test]
    fn log_axis_over_decades_is_labelled_in_powers_of_ten() {
        let a = Axis::new((-6.2, 0.3), Scale::Log10, 6, "A");
        assert_eq!(a.labels.first().map(String::as_str), Some("10⁻⁶"));
        assert_eq!(a.labels.last().map(String::as_str), Some("10⁰"));
    }

    #[test]
    fn constant_range_is_padded_around_its_value() {
        assert_eq!(padded((0.0, 0.0), 0.05, 0.05), (-1.0, 1.0));
        let (lo, hi) = padded((5.0, 5.0), 0.05, 0.05);
        assert!(lo < 5.0 && hi > 5.0);
    }

    #[test]
    fn huge_range_gives_no_ticks_rather_than_hanging() {
        let a = Axis::new(padded((-1e308, 1e308), 0.05, 0.05), Scale::Linear, 6, "y");
        assert!(a.ticks.len() <= 201);
    }
}
