//! `index.html` of a `paper` output: one row per case with a thumbnail of its ender
//! displacement (an inline SVG), its key metrics, and links to its view, summary and time series,
//! and links to the report. Like the views it loads nothing: its links are relative paths into
//! the output folder.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

use super::{VIEW, escape};
use spacearm_study::summary::Summary;

/// File name of the page.
pub const INDEX_HTML: &str = "index.html";

/// Width and height of a thumbnail (px).
const THUMB: (usize, usize) = (220, 64);

/// One case of the page.
pub struct IndexCase<'a> {
    pub summary: &'a Summary,
    /// Sample times (s) and the ender displacement (mm), for the thumbnail.
    pub t: &'a [f64],
    pub dx_mm: &'a [f64],
    pub dy_mm: &'a [f64],
    /// The file name of its time series (`timeseries.csv`, `.parquet` or `.npz`).
    pub timeseries: &'a str,
}

/// Write `dir/index.html`.
pub fn write(dir: &Path, cases: &[IndexCase]) -> Result<()> {
    let path = dir.join(INDEX_HTML);
    std::fs::write(&path, render(cases))
        .with_context(|| format!("cannot write `{}`", path.display()))
}

/// The page.
pub fn render(cases: &[IndexCase]) -> String {
    let mut rows = String::new();
    for c in cases {
        let s = c.summary;
        let name = escape(&s.name);
        let href = format!("{}/{VIEW}", escape(&s.name));
        // a case whose [output] lacks the ender columns has no metrics: dashes
        let dash = || "–".to_string();
        let mm = |p: Option<spacearm_study::summary::PeakFinal>| {
            p.map_or_else(dash, |p| fixed(p.peak_abs * 1e3, 3))
        };
        let dy = s.metrics.as_ref().map(|m| &m.ender_dy);
        let mode = s.modes.first().map(|m| m.frequency_hz);
        let file = escape(c.timeseries);
        let kind = escape(c.timeseries.rsplit('.').next().unwrap_or("data"));
        let _ = writeln!(
            rows,
            "<tr data-case=\"{name}\"><td><a class=\"view\" href=\"{href}\">{name}</a></td>\
             <td><a href=\"{href}\" title=\"open the view\">{thumb}</a></td>\
             <td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td><a href=\"{name}/summary.json\">summary</a> · <a href=\"{name}/{file}\">{kind}</a></td></tr>",
            mm(s.ender_dx),
            mm(s.ender_dy),
            dy.map_or_else(dash, |dy| fixed(dy.final_offset * 1e3, 3)),
            dy.map_or_else(dash, |dy| dy
                .settling_time
                .map_or("not settled".into(), |t| fixed(t, 2))),
            dy.map_or_else(dash, |dy| fixed(dy.main_frequency_hz(), 2)),
            mode.map_or("–".into(), |f| fixed(f, 2)),
            thumb = thumbnail(c),
        );
    }
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'\">\n\
         <title>spacearm paper: {count} cases</title>\n<style>\n{style}</style>\n</head>\n<body>\n\
         <header><h1>spacearm paper: {count} cases</h1>\n\
         <p class=\"subtitle\">Open a case to watch its arm move beside its signals. \
         The reproduction report: <a href=\"report.html\">report.html</a> \
         (<a href=\"report.md\">Markdown</a>); all cases in one figure: \
         <a href=\"overview.png\">overview.png</a>; the same list as data: \
         <a href=\"index.json\">index.json</a>.</p></header>\n<main>\n<table>\n\
         <thead><tr><th>case</th><th>ender dx (blue), dy (red)</th><th>peak |dx| mm</th>\
         <th>peak |dy| mm</th><th>final dy mm</th><th>dy settles s</th><th>dy main Hz</th>\
         <th>1st mode Hz</th><th>data</th></tr></thead>\n<tbody>\n{rows}</tbody>\n</table>\n</main>\n\
         <footer><p>Thumbnails: the ender displacement over the whole run, each on its own scale. \
         Final dy: the mean over the tail window; settles: the last time dy leaves its settling \
         band; main: the strongest spectral peak above 0.5 Hz; 1st mode: the undamped first mode \
         about rest (summary.json has them all).</p></footer>\n</body>\n</html>\n",
        count = cases.len(),
        style = super::STYLE,
    )
}

/// `x` with `digits` decimals (no sign on a value that rounds to zero), or a dash for NaN.
fn fixed(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    let text = format!("{x:.digits$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

/// An inline SVG of dx and dy over time, on a common scale symmetric about zero; each pixel
/// column draws the minimum and maximum of the samples it covers, so no peak is lost.
fn thumbnail(c: &IndexCase) -> String {
    let (w, h) = THUMB;
    let peak = c
        .dx_mm
        .iter()
        .chain(c.dy_mm)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let peak = if peak > 0.0 { peak } else { 1.0 };
    let y = |v: f64| (h as f64 / 2.0) * (1.0 - 0.92 * v / peak);
    let mut svg = format!(
        "<svg width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" role=\"img\" \
         aria-label=\"ender displacement\"><rect width=\"{w}\" height=\"{h}\" fill=\"#fbfcfd\" \
         stroke=\"#d8dde5\"/><line x1=\"0\" y1=\"{m}\" x2=\"{w}\" y2=\"{m}\" stroke=\"#d8dde5\"/>",
        m = h / 2
    );
    let n = c.t.len();
    for (values, color) in [(c.dx_mm, "#1f77b4"), (c.dy_mm, "#d62728")] {
        let mut points = String::new();
        for px in 0..w {
            let (a, b) = (px * n / w, ((px + 1) * n / w).max(px * n / w + 1).min(n));
            if a >= n {
                break;
            }
            let (lo, hi) = values[a..b]
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, u), &v| {
                    (l.min(v), u.max(v))
                });
            let _ = write!(points, "{px},{:.1} {px},{:.1} ", y(lo), y(hi));
        }
        let _ = write!(
            svg,
            "<polyline fill=\"none\" stroke=\"{color}\" stroke-width=\"1\" points=\"{}\"/>",
            points.trim_end()
        );
    }
    svg.push_str("</svg>");
    svg
}

#[cfg(test)]
mod tests {
    use super::fixed;

    #[test]
    fn fixed_drops_the_sign_of_a_rounded_zero() {
        assert_eq!(fixed(-1e-9, 3), "0.000");
        assert_eq!(fixed(-0.0, 2), "0.00");
        assert_eq!(fixed(-0.0005, 3), "-0.001");
        assert_eq!(fixed(-2.5, 1), "-2.5");
        assert_eq!(fixed(f64::NAN, 1), "–");
    }
}
