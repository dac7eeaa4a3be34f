//! Pieces every figure is made of: the title, a legend row, a framed x–y chart with ticks,
//! and polylines drawn through [`crate::polyline`].

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::axis::{Axis, Scale};
use crate::polyline::{clip, crop_x, decimate_min_max};
use crate::render::{DrawFailure, Surface};
use crate::style::{self, AXIS, GRID_LINE, MUTED, Theme};

/// One axis of plot coordinates with the tick positions of an [`Axis`] (plotters' own
/// `WithKeyPoints` has no default label formatting, which its mesh needs).
#[derive(Debug, Clone)]
pub(crate) struct Ticked {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl From<&Axis> for Ticked {
    fn from(a: &Axis) -> Self {
        Self {
            lo: a.lo,
            hi: a.hi,
            ticks: a.ticks.clone(),
        }
    }
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    /// v ↦ limit.0 + ⌊(limit.1 − limit.0)·(v − lo)/(hi − lo)⌋, as plotters maps f64 ranges.
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let share = (v - self.lo) / (self.hi - self.lo);
        let length = f64::from(limit.1 - limit.0);
        if !share.is_finite() {
            return limit.0;
        }
        // `as` saturates, so far-away points land on the edge of i32, not wrap
        limit.0 + (length * share + 1e-3).floor() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// The coordinates of every chart: f64 × f64 with our own tick positions.
pub(crate) type Coords = Cartesian2d<Ticked, Ticked>;

/// A chart whose mesh is drawn.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Coords>;

/// Length of tick marks, px.
const TICK: i32 = 5;

/// What one axis shows.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AxisData<'s> {
    /// Range in plot coordinates (exponents on a log axis), already padded.
    pub range: (f64, f64),
    /// Linear or log10.
    pub scale: Scale,
    /// Description with unit, e.g. "Time (s)".
    pub title: &'s str,
}

/// Space around the chart inside its area, px. The bottom and left hold no labels: the tick
/// labels and axis titles get their own measured label areas.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Margins {
    pub top: i32,
    pub right: i32,
    pub bottom: i32,
    pub left: i32,
}

/// A chart drawn on an area: its context, axes and the plot's size in pixels.
pub(crate) struct Framed<'a, DB: DrawingBackend> {
    pub chart: Chart<'a, DB>,
    pub x: Axis,
    pub y: Axis,
    /// Width of the plotting area, px (the number of columns lines are decimated to).
    pub plot_width: usize,
    /// Height of the plotting area, px.
    pub plot_height: usize,
    /// How wide lines are drawn.
    pub surface: Surface,
}

/// Width and height of `text` in `style`, px.
pub(crate) fn text_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
) -> Result<(i32, i32), DrawFailure> {
    let (w, h) = area.estimate_text_size(text, style)?;
    Ok((w as i32, h as i32))
}

/// Draws `title` centred at the top of `area`, with its top at `top`; returns the y below it.
pub(crate) fn draw_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    size: f64,
    top: i32,
) -> Result<i32, DrawFailure> {
    let (w, _) = area.dim_in_pixel();
    let style = style::anchored(size, HPos::Center, VPos::Top);
    let (_, h) = text_size(area, title, &style)?;
    area.draw(&Text::new(title.to_string(), (w as i32 / 2, top), style))?;
    Ok(top + h)
}

/// How a legend entry is keyed.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Key {
    /// A line of the series colour.
    Line(RGBColor),
    /// A translucent patch, for a band.
    Patch(RGBColor),
}

/// One legend entry.
#[derive(Debug, Clone)]
pub(crate) struct Entry {
    pub key: Key,
    pub label: String,
}

/// Opacity of a shaded band.
pub(crate) const BAND_ALPHA: f64 = 0.28;

/// Draws the entries in centred rows (wrapped to the width of `area`) starting at `top`;
/// returns the height used.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    size: f64,
    top: i32,
) -> Result<i32, DrawFailure> {
    const KEY_W: i32 = 30;
    const KEY_GAP: i32 = 8;
    const ITEM_GAP: i32 = 32;
    let (w, _) = area.dim_in_pixel();
    let max_w = w as i32 - 40;
    let style = style::anchored(size, HPos::Left, VPos::Center);
    let row_h = (size * 1.5).ceil() as i32;

    // rows of (entry, width), greedily filled
    let mut rows: Vec<Vec<(usize, i32)>> = Vec::new();
    let mut row: Vec<(usize, i32)> = Vec::new();
    let mut row_w = 0;
    for (i, e) in entries.iter().enumerate() {
        let item_w = KEY_W + KEY_GAP + text_size(area, &e.label, &style)?.0;
        let needed = if row.is_empty() {
            item_w
        } else {
            row_w + ITEM_GAP + item_w
        };
        if !row.is_empty() && needed > max_w {
            rows.push(std::mem::take(&mut row));
            row_w = item_w;
        } else {
            row_w = needed;
        }
        row.push((i, item_w));
    }
    if !row.is_empty() {
        rows.push(row);
    }

    for (r, row) in rows.iter().enumerate() {
        let total: i32 =
            row.iter().map(|(_, iw)| iw).sum::<i32>() + ITEM_GAP * (row.len() as i32 - 1);
        let mut x = (w as i32 - total) / 2;
        let yc = top + r as i32 * row_h + row_h / 2;
        for &(i, item_w) in row {
            let e = &entries[i];
            match e.key {
                Key::Line(c) => {
                    area.draw(&PathElement::new(
                        vec![(x, yc), (x + KEY_W, yc)],
                        c.stroke_width(3),
                    ))?;
                }
                Key::Patch(c) => {
                    area.draw(&Rectangle::new(
                        [(x, yc - 7), (x + KEY_W, yc + 7)],
                        c.mix(BAND_ALPHA).filled(),
                    ))?;
                }
            }
            area.draw(&Text::new(
                e.label.clone(),
                (x + KEY_W + KEY_GAP, yc),
                style.clone(),
            ))?;
            x += item_w + ITEM_GAP;
        }
    }
    Ok(rows.len() as i32 * row_h)
}

/// Height below the plot for the x tick labels and the x axis title: gap, tick labels, gap,
/// title.
pub(crate) fn x_label_area_height<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    theme: &Theme,
) -> Result<i32, DrawFailure> {
    let tick_h = text_size(area, "0123456789", &style::text(theme.tick))?.1;
    let desc_h = text_size(area, "Ag(Hz)", &style::text(theme.desc))?.1;
    Ok(2 * TICK + tick_h + 8 + desc_h + 4)
}

/// Width right of a colour bar for its tick labels and title.
pub(crate) fn right_label_area_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    axis: &Axis,
    theme: &Theme,
) -> Result<i32, DrawFailure> {
    let tick_style = style::text(theme.tick);
    let mut widest = 0;
    for l in &axis.labels {
        widest = widest.max(text_size(area, l, &tick_style)?.0);
    }
    let desc_h = text_size(area, "Ag(Hz)", &style::text(theme.desc))?.1;
    Ok(2 * TICK + widest + 12 + desc_h + 2)
}

/// Length of tick marks, px (for charts built outside [`xy_chart`]).
pub(crate) const TICK_MARK: i32 = TICK;

/// Builds a chart on `area` with measured label areas, draws its grid lines, ticks, labels
/// and axis titles, and returns it with its axes.
pub(crate) fn xy_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x: AxisData,
    y: AxisData,
    theme: &Theme,
    m: Margins,
    surface: Surface,
) -> Result<Framed<'a, DB>, DrawFailure> {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let tick_style = style::text(theme.tick);
    let desc_style = style::text(theme.desc);
    let desc_h = text_size(area, "Ag(Hz)", &desc_style)?.1;
    let x_area_h = x_label_area_height(area, theme)?;
    let plot_h = (h - m.top - m.bottom - x_area_h).max(10);
    let y_axis = Axis::new(
        y.range,
        y.scale,
        (plot_h as f64 / theme.y_tick_spacing).round() as usize,
        y.title,
    );

    // y label area: title, gap, widest tick label, gap, tick mark
    let mut widest = 0;
    for l in &y_axis.labels {
        widest = widest.max(text_size(area, l, &tick_style)?.0);
    }
    let y_area_w = desc_h + 10 + widest + 2 * TICK + 2;
    let plot_w = (w - m.left - m.right - y_area_w).max(10);

    // fewer x ticks while their labels would crowd (labels need 1.6× their width)
    let mut target = (plot_w as f64 / theme.x_tick_spacing).round().max(2.0) as usize;
    let x_axis = loop {
        let axis = Axis::new(x.range, x.scale, target, x.title);
        let mut widest = 0;
        for l in &axis.labels {
            widest = widest.max(text_size(area, l, &tick_style)?.0);
        }
        let fits = (widest as f64 * 1.6) * axis.ticks.len() as f64 <= plot_w as f64;
        if fits || target <= 2 {
            break axis;
        }
        target -= 1;
    };

    let mut chart = ChartBuilder::on(area)
        .margin_top(m.top)
        .margin_right(m.right)
        .margin_bottom(m.bottom)
        .margin_left(m.left)
        .x_label_area_size(x_area_h)
        .y_label_area_size(y_area_w)
        .build_cartesian_2d(Ticked::from(&x_axis), Ticked::from(&y_axis))?;
    let x_fmt = |v: &f64| x_axis.label(*v);
    let y_fmt = |v: &f64| y_axis.label(*v);
    chart
        .configure_mesh()
        .x_labels(x_axis.ticks.len().max(1))
        .y_labels(y_axis.ticks.len().max(1))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_desc(x_axis.title.as_str())
        .y_desc(y_axis.title.as_str())
        .label_style(tick_style.clone())
        .axis_desc_style(desc_style.clone())
        .bold_line_style(GRID_LINE.stroke_width(1))
        .light_line_style(TRANSPARENT)
        .axis_style(AXIS.stroke_width(1))
        .set_all_tick_mark_size(TICK)
        .draw()?;
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let (plot_width, plot_height) = (xs.len(), ys.len());
    Ok(Framed {
        chart,
        x: x_axis,
        y: y_axis,
        plot_width,
        plot_height,
        surface,
    })
}

impl<DB: DrawingBackend> Framed<'_, DB> {
    /// Draws one run of finite points (sorted by x for decimation) as a clipped line.
    pub(crate) fn line(
        &mut self,
        run: &[(f64, f64)],
        style: ShapeStyle,
    ) -> Result<(), DrawFailure> {
        let (xr, yr) = ((self.x.lo, self.x.hi), (self.y.lo, self.y.hi));
        let cropped = crop_x(run, xr.0, xr.1);
        let (Some(first), Some(last)) = (cropped.first(), cropped.last()) else {
            return Ok(());
        };
        // columns in proportion to the part of the x axis the run covers
        let share = ((last.0 - first.0) / (xr.1 - xr.0)).abs();
        let columns = (share.min(1.0) * self.plot_width as f64).ceil().max(1.0) as usize;
        let decimated = decimate_min_max(cropped, columns);
        for piece in clip(&decimated, xr, yr) {
            if piece.len() == 1 {
                self.chart.draw_series(std::iter::once(Circle::new(
                    piece[0],
                    2,
                    style.filled(),
                )))?;
            } else {
                self.stroke(&piece, style)?;
            }
        }
        Ok(())
    }

    /// Strokes a polyline already inside the plot.
    ///
    /// On a raster a line of width w is w×w one-pixel lines shifted by whole pixels (a square
    /// brush); see [`Surface::Raster`].
    pub(crate) fn stroke(
        &mut self,
        piece: &[(f64, f64)],
        style: ShapeStyle,
    ) -> Result<(), DrawFailure> {
        let w = style.stroke_width;
        if self.surface == Surface::Vector || w <= 1 {
            self.chart
                .draw_series(std::iter::once(PathElement::new(piece.to_vec(), style)))?;
            return Ok(());
        }
        // one pixel in plot units; the brush grows right and up from the line, so a line
        // along the bottom of the plot stays visible above the frame
        let px = (self.x.hi - self.x.lo) / self.plot_width.max(1) as f64;
        let py = (self.y.hi - self.y.lo) / self.plot_height.max(1) as f64;
        let thin = style.stroke_width(1);
        let first = -((w as i32 - 1) / 2);
        for i in first..first + w as i32 {
            for j in first..first + w as i32 {
                let (dx, dy) = (f64::from(i) * px, f64::from(j) * py);
                let shifted: Vec<(f64, f64)> = piece.iter().map(|p| (p.0 + dx, p.1 + dy)).collect();
                self.chart
                    .draw_series(std::iter::once(PathElement::new(shifted, thin)))?;
            }
        }
        Ok(())
    }

    /// Draws the frame around the plot (after the data, so lines do not cover it).
    pub(crate) fn frame(&mut self) -> Result<(), DrawFailure> {
        let r = Rectangle::new(
            [(self.x.lo, self.y.hi), (self.x.hi, self.y.lo)],
            AXIS.stroke_width(1),
        );
        self.chart.plotting_area().draw(&r)?;
        Ok(())
    }

    /// Writes `note` in the middle of the plot, e.g. "no finite data".
    pub(crate) fn note(&mut self, note: &str, theme: &Theme) -> Result<(), DrawFailure> {
        let style = style::anchored(theme.desc, HPos::Center, VPos::Center).color(&MUTED);
        let centre = (0.5 * (self.x.lo + self.x.hi), 0.5 * (self.y.lo + self.y.hi));
        self.chart
            .plotting_area()
            .draw(&Text::new(note.to_string(), centre, style))?;
        Ok(())
    }

    /// The backend pixel of a point in plot coordinates.
    pub(crate) fn pixel(&self, p: (f64, f64)) -> (i32, i32) {
        self.chart.backend_coord(&p)
    }
}
