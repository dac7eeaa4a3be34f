//! A Bode diagram: magnitude (log–log) above phase (lin–log) on a shared log frequency axis,
//! with labelled vertical markers (e.g. the modes).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::PlotError;
use crate::axis::{Scale, finite_range, padded};
use crate::chart::{AxisData, Margins, draw_title, text_size, xy_chart};
use crate::polyline::finite_runs;
use crate::render::{DrawFailure, Figure, Surface, check_path, render};
use crate::spectrum::Marker;
use crate::style::{self, FIGURE};

/// Size of a Bode figure, px (two panels).
const BODE_SIZE: (u32, u32) = (1000, 800);

struct Bode<'s> {
    title: &'s str,
    magnitude_label: &'s str,
    /// (log10 f, log10 |H|) runs.
    magnitude: Vec<Vec<(f64, f64)>>,
    /// (log10 f, phase in degrees) runs.
    phase: Vec<Vec<(f64, f64)>>,
    /// log10 of the frequency range.
    x_range: (f64, f64),
    mag_range: (f64, f64),
    phase_range: (f64, f64),
    /// Written across the empty magnitude panel when no |H| is drawable (a zero response).
    magnitude_note: Option<&'static str>,
    /// Visible markers, sorted by frequency.
    markers: Vec<&'s Marker>,
}

impl Figure for Bode<'_> {
    fn size(&self) -> (u32, u32) {
        BODE_SIZE
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        surface: Surface,
    ) -> Result<(), DrawFailure> {
        let theme = FIGURE;
        let top = draw_title(root, self.title, theme.title, 14)? + 10;
        let label_style = style::anchored(theme.legend, HPos::Left, VPos::Top);
        let row_h = (theme.legend * 1.35).ceil() as i32;
        // marker labels listed in a row band under the title, in x order
        let mut x_cursor = 70;
        let mut row = 0;
        let (w, _) = root.dim_in_pixel();
        for (i, m) in self.markers.iter().enumerate() {
            let width = text_size(root, &m.label, &label_style)?.0;
            if x_cursor + width > w as i32 - 20 {
                row += 1;
                x_cursor = 70;
            }
            root.draw(&Text::new(
                m.label.clone(),
                (x_cursor, top + row * row_h),
                label_style.color(&style::series_colour(i + 1)),
            ))?;
            x_cursor += width + 24;
        }
        let rows = if self.markers.is_empty() { 0 } else { row + 1 };
        let band_bottom = top + rows * row_h + 6;
        let (_, h) = root.dim_in_pixel();
        let split = band_bottom + (h as i32 - band_bottom) / 2;
        let (upper, lower) = root.split_vertically(split);
        let panels = [
            (
                &upper,
                &self.magnitude,
                self.mag_range,
                Scale::Log10,
                self.magnitude_label,
                band_bottom,
                self.magnitude_note,
            ),
            (
                &lower,
                &self.phase,
                self.phase_range,
                Scale::Linear,
                "Phase (°)",
                4,
                None,
            ),
        ];
        for (area, runs, y_range, scale, y_title, margin_top, note) in panels {
            let x = AxisData {
                range: self.x_range,
                scale: Scale::Log10,
                title: "Frequency (Hz)",
            };
            let y = AxisData {
                range: y_range,
                scale,
                title: y_title,
            };
            let margins = Margins {
                top: margin_top,
                right: 36,
                bottom: 8,
                left: 14,
            };
            let mut framed = xy_chart(area, x, y, &theme, margins, surface)?;
            for (i, m) in self.markers.iter().enumerate() {
                let fx = m.frequency_hz.log10();
                let line = DashedLineSeries::new(
                    [(fx, framed.y.lo), (fx, framed.y.hi)],
                    7,
                    5,
                    style::series_colour(i + 1).stroke_width(2),
                );
                framed.chart.draw_series(line)?;
            }
            let line = style::series_colour(0).stroke_width(theme.line_width);
            for run in runs.iter() {
                framed.line(run, line)?;
            }
            if let Some(note) = note {
                framed.note(note, &theme)?;
            }
            framed.frame()?;
        }
        Ok(())
    }
}

/// Writes a Bode diagram (1000 × 800 px) of a frequency response: |H| (`magnitude_label`,
/// log axis) above its phase in degrees, against frequency on a shared log axis, with each
/// marker a dashed vertical line in both panels and its label listed under the title.
///
/// Frequencies ≤ 0 and magnitudes ≤ 0 are skipped (no logarithm). When no magnitude is left
/// (a response that is zero at every frequency), the magnitude panel shows empty axes from
/// 0.1 to 10 and "|H| = 0 (or not finite) at every frequency", and the phase is drawn.
///
/// # Errors
/// [`PlotError::LengthMismatch`] if the slices differ in length, [`PlotError::NoFiniteData`]
/// when no phase point is drawable, and the output errors.
pub fn bode(
    path: &Path,
    title: &str,
    freqs_hz: &[f64],
    magnitude: &[f64],
    phase_deg: &[f64],
    magnitude_label: &str,
    markers: &[Marker],
) -> Result<(), PlotError> {
    check_path(path)?;
    for (what, v) in [("Bode magnitudes", magnitude), ("Bode phases", phase_deg)] {
        if v.len() != freqs_hz.len() {
            return Err(PlotError::LengthMismatch {
                what: what.into(),
                expected: freqs_hz.len(),
                found: v.len(),
            });
        }
    }
    let no_data = || PlotError::NoFiniteData {
        what: format!("Bode diagram \"{title}\""),
    };
    let log = |v: f64| if v > 0.0 { v.log10() } else { f64::NAN };
    let lf: Vec<f64> = freqs_hz.iter().map(|&f| log(f)).collect();
    let lm: Vec<f64> = magnitude.iter().map(|&m| log(m)).collect();
    let magnitude_runs = finite_runs(&lf, &lm);
    let phase_runs = finite_runs(&lf, phase_deg);
    // the frequencies of the magnitude's points, or of the phase's for a zero response
    let x = finite_range(magnitude_runs.iter().flatten().map(|p| p.0))
        .or_else(|| finite_range(phase_runs.iter().flatten().map(|p| p.0)))
        .ok_or_else(no_data)?;
    let x_range = if x.1 > x.0 { x } else { padded(x, 0.0, 0.0) };
    let mag = finite_range(magnitude_runs.iter().flatten().map(|p| p.1));
    let (mag_range, magnitude_note) = match mag {
        Some(mag) => (padded(mag, 0.05, 0.05), None),
        None => (
            (-1.0, 1.0),
            Some("|H| = 0 (or not finite) at every frequency"),
        ),
    };
    let phase = finite_range(phase_runs.iter().flatten().map(|p| p.1)).ok_or_else(no_data)?;
    let mut visible: Vec<&Marker> = markers
        .iter()
        .filter(|m| {
            m.frequency_hz > 0.0
                && m.frequency_hz.log10() >= x_range.0
                && m.frequency_hz.log10() <= x_range.1
        })
        .collect();
    visible.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    let figure = Bode {
        title,
        magnitude_label,
        magnitude: magnitude_runs,
        phase: phase_runs,
        x_range,
        mag_range,
        magnitude_note,
        phase_range: padded(phase, 0.05, 0.05),
        markers: visible,
    };
    render(path, &figure)
}
