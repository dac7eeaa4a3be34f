//! Line charts of one or more series against a shared x axis.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::PlotError;
use crate::axis::{Scale, padded};
use crate::chart::{AxisData, Entry, Key, Margins, draw_legend, draw_title, xy_chart};
use crate::polyline::finite_runs;
use crate::render::{DrawFailure, Figure, Surface, check_path, render};
use crate::style::{self, FIGURE, FIGURE_SIZE, Theme};

/// One named line: y against x, in the units of the axis titles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Abscissae, e.g. time in s. Sorted ascending for decimation (unsorted data is drawn
    /// as given, without decimation).
    pub x: Vec<f64>,
    /// Ordinates, same length as `x`. Non-finite values leave gaps.
    pub y: Vec<f64>,
}

impl Series {
    /// A series named `name`.
    pub fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            x,
            y,
        }
    }
}

/// A labelled instant on the x axis of a chart of lines (a pulse's start or end, a capture),
/// drawn as a thin dashed grey vertical line with its label at the top of the plot.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Event {
    /// Where, in x units (s).
    pub x: f64,
    /// A short label, e.g. "pulse", "capture"; empty for none.
    pub label: String,
}

impl Event {
    /// An event at `x`.
    pub fn new(x: f64, label: impl Into<String>) -> Self {
        Self {
            x,
            label: label.into(),
        }
    }
}

/// What a chart of lines draws besides its series.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Extras<'a> {
    /// A y range (plot coordinates, padded) to use instead of the data's own (shared axes).
    pub y_range: Option<(f64, f64)>,
    /// Vertical event lines.
    pub events: &'a [Event],
    /// Whether the events' labels are written (not in the small panels of a grid).
    pub event_labels: bool,
}

/// A series checked and split into runs of finite points, with its colour.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    pub name: String,
    pub colour: RGBColor,
    pub runs: Vec<Vec<(f64, f64)>>,
}

/// The series of one chart, prepared, with their ranges ([`ranges`]) found once: a figure
/// draws them twice or more (PNG and SVG; a grid's shared rows).
#[derive(Debug, Clone)]
pub(crate) struct Lines {
    pub series: Vec<Prepared>,
    /// The x range (exact) and y range (padded 5 %) of all runs, if any point is finite.
    pub ranges: Option<((f64, f64), (f64, f64))>,
}

/// Checks lengths and splits each series into finite runs; `colour_of(i, name)` picks colours.
pub(crate) fn prepare(
    series: &[Series],
    mut colour_of: impl FnMut(usize, &str) -> RGBColor,
) -> Result<Lines, PlotError> {
    let series = series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            if s.x.len() != s.y.len() {
                return Err(PlotError::LengthMismatch {
                    what: format!("series \"{}\" y", s.name),
                    expected: s.x.len(),
                    found: s.y.len(),
                });
            }
            Ok(Prepared {
                name: s.name.clone(),
                colour: colour_of(i, &s.name),
                runs: finite_runs(&s.x, &s.y),
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let ranges = ranges(&series);
    Ok(Lines { series, ranges })
}

/// The x range (exact) and y range (padded 5 %) of all runs, if any point is finite.
fn ranges(prepared: &[Prepared]) -> Option<((f64, f64), (f64, f64))> {
    // one pass over the points in order, the fold of `finite_range` on each coordinate
    let mut xr: Option<(f64, f64)> = None;
    let mut yr = xr;
    for run in prepared.iter().flat_map(|p| &p.runs) {
        for &(x, y) in run {
            if x.is_finite() {
                xr = Some(xr.map_or((x, x), |(lo, hi)| (lo.min(x), hi.max(x))));
            }
            if y.is_finite() {
                yr = Some(yr.map_or((y, y), |(lo, hi)| (lo.min(y), hi.max(y))));
            }
        }
    }
    let (xr, yr) = (xr?, yr?);
    let xr = if xr.1 > xr.0 {
        xr
    } else {
        padded(xr, 0.0, 0.0)
    };
    Some((xr, padded(yr, 0.05, 0.05)))
}

/// The labels of a chart of lines.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Labels<'s> {
    pub x: &'s str,
    pub y: &'s str,
}

/// Draws the axes and lines of `lines` on `area`; with no finite point, empty axes and a
/// note.
pub(crate) fn draw_lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    lines: &Lines,
    labels: Labels,
    theme: &Theme,
    margins: Margins,
    surface: Surface,
    extras: Extras<'_>,
) -> Result<(), DrawFailure> {
    let found = lines.ranges;
    let (xr, yr) = found.unwrap_or(((0.0, 1.0), (0.0, 1.0)));
    let yr = extras.y_range.unwrap_or(yr);
    let x = AxisData {
        range: xr,
        scale: Scale::Linear,
        title: labels.x,
    };
    let y = AxisData {
        range: yr,
        scale: Scale::Linear,
        title: labels.y,
    };
    let mut framed = xy_chart(area, x, y, theme, margins, surface)?;
    // events under the data: dashed grey lines, labels stacked under the top of the frame
    let label_style = style::anchored(theme.tick, HPos::Left, VPos::Top).color(&style::MUTED);
    let row_h = (theme.tick * 1.2).ceil() as i32;
    let mut last_right: Vec<i32> = Vec::new();
    for e in extras.events {
        if !(e.x.is_finite() && e.x >= framed.x.lo && e.x <= framed.x.hi) {
            continue;
        }
        let line = DashedLineSeries::new(
            [(e.x, framed.y.lo), (e.x, framed.y.hi)],
            5,
            4,
            style::MUTED.stroke_width(1),
        );
        framed.chart.draw_series(line)?;
        if e.label.is_empty() || !extras.event_labels {
            continue;
        }
        // rows in pixels (backend coordinates), placed in plot coordinates
        let (px, _) = framed.pixel((e.x, framed.y.hi));
        let width = crate::chart::text_size(area, &e.label, &label_style)?.0;
        let x0 = px + 3;
        let row = last_right
            .iter()
            .position(|&r| x0 > r + 4)
            .unwrap_or_else(|| {
                last_right.push(i32::MIN);
                last_right.len() - 1
            });
        last_right[row] = x0 + width;
        let per_px_x = (framed.x.hi - framed.x.lo) / framed.plot_width.max(1) as f64;
        let per_px_y = (framed.y.hi - framed.y.lo) / framed.plot_height.max(1) as f64;
        let at = (
            e.x + 3.0 * per_px_x,
            framed.y.hi - f64::from(3 + row as i32 * row_h) * per_px_y,
        );
        framed
            .chart
            .plotting_area()
            .draw(&Text::new(e.label.clone(), at, label_style.clone()))?;
    }
    for p in &lines.series {
        let style = p.colour.stroke_width(theme.line_width);
        for run in &p.runs {
            framed.line(run, style)?;
        }
    }
    if found.is_none() {
        framed.note("no finite data", theme)?;
    }
    framed.frame()
}

/// The legend entries of `prepared`, or none for a single series.
pub(crate) fn legend_entries(prepared: &[Prepared]) -> Vec<Entry> {
    if prepared.len() < 2 {
        return Vec::new();
    }
    prepared
        .iter()
        .map(|p| Entry {
            key: Key::Line(p.colour),
            label: p.name.clone(),
        })
        .collect()
}

struct TimeSeries<'s> {
    title: &'s str,
    labels: Labels<'s>,
    lines: Lines,
    events: &'s [Event],
}

impl Figure for TimeSeries<'_> {
    fn size(&self) -> (u32, u32) {
        FIGURE_SIZE
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        surface: Surface,
    ) -> Result<(), DrawFailure> {
        let mut top = draw_title(root, self.title, FIGURE.title, 14)? + 8;
        let entries = legend_entries(&self.lines.series);
        if !entries.is_empty() {
            top += draw_legend(root, &entries, FIGURE.legend, top)? + 4;
        }
        let margins = Margins {
            top: top + 8,
            right: 36,
            bottom: 8,
            left: 14,
        };
        let extras = Extras {
            y_range: None,
            events: self.events,
            event_labels: true,
        };
        draw_lines(
            root,
            &self.lines,
            self.labels,
            &FIGURE,
            margins,
            surface,
            extras,
        )
    }
}

/// Writes a line chart of `series` (1000 × 600 px) to `path`, PNG or SVG by its extension.
///
/// Used for the ender displacement x and y (mm) against time (s). Each series gets the next
/// colour of the palette; a legend above the plot names them when there are two or more.
/// Long series are decimated to two points per pixel column ([`crate::decimate_min_max`]),
/// so peaks are kept.
///
/// # Errors
/// [`PlotError::Empty`] for no series, [`PlotError::LengthMismatch`] when x and y of a
/// series differ in length, [`PlotError::NoFiniteData`] when no point is finite, and the
/// output errors of every figure (see [`PlotError`]: `UnsupportedExtension`, `Render`, `Io`).
pub fn time_series(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<(), PlotError> {
    time_series_with_events(path, title, x_label, y_label, series, &[])
}

/// [`time_series`] with `events` marked: a thin dashed grey vertical line at each, its label
/// at the top of the plot (labels that would overlap go one row lower).
///
/// # Errors
/// As [`time_series`].
pub fn time_series_with_events(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    events: &[Event],
) -> Result<(), PlotError> {
    check_path(path)?;
    if series.is_empty() {
        return Err(PlotError::Empty {
            what: "series".into(),
        });
    }
    let lines = prepare(series, |i, _| style::series_colour(i))?;
    if lines.ranges.is_none() {
        return Err(PlotError::NoFiniteData {
            what: format!("time series \"{title}\""),
        });
    }
    let figure = TimeSeries {
        title,
        labels: Labels {
            x: x_label,
            y: y_label,
        },
        lines,
        events,
    };
    render(path, &figure)
}
