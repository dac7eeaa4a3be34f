//! An overview of several small line charts in a grid (e.g. nine cases in 3 × 3).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::PlotError;
use crate::chart::{Entry, Key, Margins, draw_legend, draw_title};
use crate::render::{DrawFailure, Figure, Surface, check_path, render};
use crate::style::{self, GRID_CELL, GRID_HEADER, GRID_HEADER_NO_LEGEND, GRID_TITLE, PANEL};
use crate::time_series::{Event, Extras, Labels, Lines, Series, draw_lines, prepare};

/// One small chart of a [`grid`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Written above the panel, e.g. the case name.
    pub title: String,
    /// x axis title with unit.
    pub x_label: String,
    /// y axis title with unit.
    pub y_label: String,
    /// The lines; a name gets the same colour in every panel.
    pub series: Vec<Series>,
    /// Instants marked by vertical lines (pulses, captures; their labels are not written in a
    /// grid's small panels).
    pub events: Vec<Event>,
}

/// How a [`grid`] lays out its panels' axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GridStyle {
    /// Every panel of a row shares the row's y range (the union of its panels'), so the
    /// panels of a row compare by eye.
    pub share_y_per_row: bool,
}

struct Grid<'s> {
    title: &'s str,
    panels: &'s [Panel],
    prepared: Vec<Lines>,
    names: Vec<String>,
    rows: usize,
    columns: usize,
    style: GridStyle,
}

impl Grid<'_> {
    /// The y range of panel `k`: its own, or its row's with [`GridStyle::share_y_per_row`].
    fn y_range(&self, k: usize) -> Option<(f64, f64)> {
        if !self.style.share_y_per_row {
            return None;
        }
        let row = k / self.columns;
        let members = row * self.columns..((row + 1) * self.columns).min(self.prepared.len());
        self.prepared[members]
            .iter()
            .filter_map(|p| p.ranges.map(|r| r.1))
            .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
    }

    /// Height of the title (and legend) above the panels, px.
    fn header(&self) -> u32 {
        if self.names.len() > 1 {
            GRID_HEADER
        } else {
            GRID_HEADER_NO_LEGEND
        }
    }
}

impl Figure for Grid<'_> {
    fn size(&self) -> (u32, u32) {
        (
            GRID_CELL.0 * self.columns as u32,
            self.header() + GRID_CELL.1 * self.rows as u32,
        )
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        surface: Surface,
    ) -> Result<(), DrawFailure> {
        let mut top = draw_title(root, self.title, GRID_TITLE, 14)? + 10;
        if self.names.len() > 1 {
            let entries: Vec<Entry> = self
                .names
                .iter()
                .enumerate()
                .map(|(i, n)| Entry {
                    key: Key::Line(style::series_colour(i)),
                    label: n.clone(),
                })
                .collect();
            top += draw_legend(root, &entries, PANEL.legend, top)?;
        }
        let body = root.margin(top.max(self.header() as i32), 0, 0, 0);
        let cells = body.split_evenly((self.rows, self.columns));
        for (k, ((cell, panel), prepared)) in cells
            .iter()
            .zip(self.panels)
            .zip(&self.prepared)
            .enumerate()
        {
            let below_title = draw_title(cell, &panel.title, PANEL.title, 6)?;
            let margins = Margins {
                top: below_title + 8,
                right: 28,
                bottom: 14,
                left: 10,
            };
            let labels = Labels {
                x: &panel.x_label,
                y: &panel.y_label,
            };
            let extras = Extras {
                y_range: self.y_range(k),
                events: &panel.events,
                event_labels: false,
            };
            draw_lines(cell, prepared, labels, &PANEL, margins, surface, extras)?;
        }
        Ok(())
    }
}

/// Writes a grid of small line charts, `columns` wide (fewer if there are fewer panels),
/// 600 × 370 px per panel under a header with `title` and, for more than one series name, a
/// shared legend (90 px; 58 px without legend); 3 × 3 with a legend is 1800 × 1200 px. A series name has the same colour in every panel. A panel without any
/// finite point shows empty axes and "no finite data".
///
/// # Errors
/// [`PlotError::InvalidArgument`] for `columns` = 0, [`PlotError::Empty`] for no panels,
/// [`PlotError::LengthMismatch`] for a series whose x and y differ in length,
/// [`PlotError::NoFiniteData`] when no panel has a finite point, and the output errors.
pub fn grid(path: &Path, title: &str, panels: &[Panel], columns: usize) -> Result<(), PlotError> {
    grid_with_style(path, title, panels, columns, GridStyle::default())
}

/// [`grid`] with a [`GridStyle`] (e.g. y axes shared per row).
///
/// # Errors
/// As [`grid`].
pub fn grid_with_style(
    path: &Path,
    title: &str,
    panels: &[Panel],
    columns: usize,
    style: GridStyle,
) -> Result<(), PlotError> {
    check_path(path)?;
    if columns == 0 {
        return Err(PlotError::InvalidArgument {
            name: "columns",
            value: "0".into(),
            expected: "at least 1",
        });
    }
    if panels.is_empty() {
        return Err(PlotError::Empty {
            what: "panels".into(),
        });
    }
    // colours by name, in order of first appearance over all panels
    let mut names: Vec<String> = Vec::new();
    let mut prepared = Vec::with_capacity(panels.len());
    for p in panels {
        prepared.push(prepare(&p.series, |_, name| {
            let i = names.iter().position(|n| n == name).unwrap_or_else(|| {
                names.push(name.to_string());
                names.len() - 1
            });
            style::series_colour(i)
        })?);
    }
    if prepared.iter().all(|p| p.ranges.is_none()) {
        return Err(PlotError::NoFiniteData {
            what: format!("grid \"{title}\""),
        });
    }
    let columns = columns.min(panels.len());
    let rows = panels.len().div_ceil(columns);
    render(
        path,
        &Grid {
            title,
            panels,
            prepared,
            names,
            rows,
            columns,
            style,
        },
    )
}
