//! Time–frequency heat maps with a colour bar.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::PlotError;
use crate::axis::{Axis, Scale, finite_range, padded};
use crate::chart::{
    AxisData, Margins, TICK_MARK, Ticked, draw_title, right_label_area_width, text_size, xy_chart,
};
use crate::render::{DrawFailure, Figure, Surface, check_path, render};
use crate::style::{self, AXIS, FIGURE, FIGURE_SIZE, viridis};

/// How cell values map to colours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ColourScale {
    /// The value itself, from the smallest to the largest visible cell.
    Linear,
    /// 10·log10 of the value (power-like cells: PSD, power; square amplitudes first), from
    /// the largest visible cell down to `floor_db` below it. Cells ≤ 0 or below the floor
    /// get the lowest colour.
    Decibel {
        /// Bottom of the colour range relative to the largest cell, dB, < 0 (e.g. −60).
        floor_db: f64,
    },
}

/// Width of the area right of the heat map holding the colour bar and its labels, px.
const BAR_AREA: u32 = 150;

/// Width of the colour bar itself, px.
const BAR_WIDTH: i32 = 22;

/// Colour of cells without a finite value.
const NO_VALUE: RGBColor = RGBColor(0xff, 0xff, 0xff);

/// The cell edges of an axis of cell centres: midpoints between neighbours, the ends half a
/// spacing beyond the first and last centre (±0.5 for a single centre).
fn edges(centres: &[f64]) -> Vec<f64> {
    let n = centres.len();
    if n == 1 {
        return vec![centres[0] - 0.5, centres[0] + 0.5];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(centres[0] - 0.5 * (centres[1] - centres[0]));
    e.extend(centres.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(centres[n - 1] + 0.5 * (centres[n - 1] - centres[n - 2]));
    e
}

/// The cell of `edges` holding v, if any.
fn cell_of(edges: &[f64], v: f64) -> Option<usize> {
    let i = edges.partition_point(|e| *e <= v);
    (i >= 1 && i < edges.len()).then(|| i - 1)
}

/// Checks that `v` is finite and strictly increasing.
fn check_increasing(what: &str, v: &[f64]) -> Result<(), PlotError> {
    let bad = v
        .iter()
        .enumerate()
        .position(|(i, x)| !x.is_finite() || (i > 0 && *x <= v[i - 1]));
    match bad {
        Some(index) => Err(PlotError::NotIncreasing {
            what: what.into(),
            index,
        }),
        None => Ok(()),
    }
}

struct Spectrogram<'s> {
    title: &'s str,
    colourbar_label: &'s str,
    time_edges: Vec<f64>,
    freq_edges: Vec<f64>,
    n_freqs: usize,
    /// Cell values after the colour scale (dB for Decibel), row-major [time][freq].
    shown: Vec<f64>,
    x_range: (f64, f64),
    y_range: (f64, f64),
    /// Values at the bottom and top of the colour map.
    colour_range: (f64, f64),
}

impl Spectrogram<'_> {
    /// The colour of a shown value.
    fn colour(&self, v: f64) -> (u8, u8, u8) {
        let (lo, hi) = self.colour_range;
        if v.is_nan() {
            return (NO_VALUE.0, NO_VALUE.1, NO_VALUE.2);
        }
        viridis((v - lo) / (hi - lo))
    }
}

impl Figure for Spectrogram<'_> {
    fn size(&self) -> (u32, u32) {
        FIGURE_SIZE
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        surface: Surface,
    ) -> Result<(), DrawFailure> {
        let theme = FIGURE;
        let top = draw_title(root, self.title, theme.title, 14)? + 14;
        let (w, _) = root.dim_in_pixel();
        let (main, bar) = root.split_horizontally(w - BAR_AREA);

        let margins = Margins {
            top,
            right: 16,
            bottom: 8,
            left: 14,
        };
        let x = AxisData {
            range: self.x_range,
            scale: Scale::Linear,
            title: "Time (s)",
        };
        let y = AxisData {
            range: self.y_range,
            scale: Scale::Linear,
            title: "Frequency (Hz)",
        };
        let mut framed = xy_chart(&main, x, y, &theme, margins, surface)?;

        // heat map: one colour per plot pixel, from the cell under the pixel centre
        let (xs, ys) = framed.chart.plotting_area().get_pixel_range();
        let (pw, ph) = (xs.len(), ys.len());
        let (fx, fy) = (&framed.x, &framed.y);
        let column_cell: Vec<Option<usize>> = (0..pw)
            .map(|i| {
                cell_of(
                    &self.time_edges,
                    fx.lo + (i as f64 + 0.5) / pw as f64 * (fx.hi - fx.lo),
                )
            })
            .collect();
        let row_cell: Vec<Option<usize>> = (0..ph)
            .map(|j| {
                cell_of(
                    &self.freq_edges,
                    fy.hi - (j as f64 + 0.5) / ph as f64 * (fy.hi - fy.lo),
                )
            })
            .collect();
        let mut image = vec![255u8; pw * ph * 3];
        for (j, rc) in row_cell.iter().enumerate() {
            // a row over the same frequency cell as the row above is that row again; along a
            // row, neighbouring pixels over the same time cell share its colour
            if j > 0 && row_cell[j - 1] == *rc {
                image.copy_within(3 * (j - 1) * pw..3 * j * pw, 3 * j * pw);
                continue;
            }
            let mut last: Option<(usize, (u8, u8, u8))> = None;
            for (i, cc) in column_cell.iter().enumerate() {
                let (Some(t), Some(f)) = (cc, rc) else {
                    continue;
                };
                let (r, g, b) = match last {
                    Some((lt, c)) if lt == *t => c,
                    _ => {
                        let c = self.colour(self.shown[t * self.n_freqs + f]);
                        last = Some((*t, c));
                        c
                    }
                };
                let k = 3 * (j * pw + i);
                image[k..k + 3].copy_from_slice(&[r, g, b]);
            }
        }
        blit(root, (xs.start, ys.start), (pw, ph), image)?;
        framed.frame()?;

        // colour bar, aligned with the plot vertically
        let (_, bar_h) = bar.dim_in_pixel();
        let bottom = bar_h as i32 - (ys.end - root_top(&main));
        let bar_plot_h = (ys.end - ys.start).max(10);
        let axis = Axis::new(
            self.colour_range,
            Scale::Linear,
            (f64::from(bar_plot_h) / theme.y_tick_spacing).round() as usize,
            self.colourbar_label,
        );
        let right = right_label_area_width(&bar, &axis, &theme)?;
        let (bar_w, _) = bar.dim_in_pixel();
        let left = 18;
        let mut chart = ChartBuilder::on(&bar)
            .margin_top(ys.start - root_top(&main))
            .margin_bottom(bottom)
            .margin_left(left)
            .margin_right((bar_w as i32 - left - BAR_WIDTH - right).max(0))
            .set_label_area_size(LabelAreaPosition::Right, right)
            .build_cartesian_2d(
                Ticked::from(&Axis::new((0.0, 1.0), Scale::Linear, 1, "")),
                Ticked::from(&axis),
            )?;
        let fmt = |v: &f64| axis.label(*v);
        chart
            .configure_mesh()
            .disable_x_mesh()
            .disable_y_mesh()
            .disable_x_axis()
            .y_labels(axis.ticks.len().max(1))
            .y_label_formatter(&fmt)
            .label_style(style::text(theme.tick))
            .axis_style(AXIS.stroke_width(1))
            .set_all_tick_mark_size(TICK_MARK)
            .draw()?;
        let (bxs, bys) = chart.plotting_area().get_pixel_range();
        let (bw, bh) = (bxs.len(), bys.len());
        let mut gradient = vec![0u8; bw * bh * 3];
        for j in 0..bh {
            let v = axis.hi - (j as f64 + 0.5) / bh as f64 * (axis.hi - axis.lo);
            let (r, g, b) = self.colour(v);
            for i in 0..bw {
                let k = 3 * (j * bw + i);
                gradient[k..k + 3].copy_from_slice(&[r, g, b]);
            }
        }
        blit(root, (bxs.start, bys.start), (bw, bh), gradient)?;
        chart.plotting_area().draw(&Rectangle::new(
            [(0.0, axis.hi), (1.0, axis.lo)],
            AXIS.stroke_width(1),
        ))?;

        // colour bar title, reading upwards, at the right edge
        let desc = style::anchored(theme.desc, HPos::Center, VPos::Top)
            .transform(FontTransform::Rotate270);
        let (_, desc_h) = text_size(root, "Ag", &style::text(theme.desc))?;
        let cx = bxs.end + right - desc_h - 2;
        let cy = (bys.start + bys.end) / 2;
        root.draw(&Text::new(axis.title.clone(), (cx, cy), desc))?;
        Ok(())
    }
}

/// The y of the top edge of `area` on the backend.
fn root_top<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> i32 {
    area.get_base_pixel().1
}

/// Copies an RGB image to the backend at pixel `pos` (top-left).
fn blit<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pos: (i32, i32),
    (w, h): (usize, usize),
    image: Vec<u8>,
) -> Result<(), DrawFailure> {
    if w == 0 || h == 0 {
        return Ok(());
    }
    let element = BitMapElement::with_owned_buffer(pos, (w as u32, h as u32), image)
        .ok_or_else(|| DrawFailure("heat map buffer has the wrong size".into()))?;
    root.draw(&element)?;
    Ok(())
}

/// How a spectrogram is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrogramStyle<'a> {
    /// Cut of the frequency axis (Hz); `None`: the largest frequency.
    pub max_freq_hz: Option<f64>,
    /// How cell values map to colours.
    pub colour_scale: ColourScale,
    /// Title of the colour bar.
    pub colourbar_label: &'a str,
}

/// Writes a spectrogram (1000 × 600 px): time (s) across, frequency (Hz) up, each cell
/// coloured by the viridis map, with a colour bar titled `style.colourbar_label` on the right.
///
/// `values` is row-major `[time][freq]` (`times_s.len()` × `freqs_hz.len()`), e.g. the
/// `Spectrogram` of spacearm-signal. `times_s` and `freqs_hz` are cell centres; each cell
/// reaches halfway to its neighbours, and the frequency axis starts at 0 Hz when the first
/// bin is at or above it. `max_freq_hz` cuts the frequency axis, and the colour range is
/// taken from the visible cells only. Non-finite cells are left white.
///
/// # Errors
/// [`PlotError::Empty`] for no times or frequencies, [`PlotError::LengthMismatch`] when
/// `values` is not n_times × n_freqs, [`PlotError::NotIncreasing`] for an axis that is not
/// finite and strictly increasing, [`PlotError::InvalidArgument`] for a bad `max_freq_hz`
/// or `floor_db`, [`PlotError::NoFiniteData`] when no visible cell is finite, and the output
/// errors.
pub fn spectrogram(
    path: &Path,
    title: &str,
    times_s: &[f64],
    freqs_hz: &[f64],
    values: &[f64],
    style: &SpectrogramStyle<'_>,
) -> Result<(), PlotError> {
    let &SpectrogramStyle {
        max_freq_hz,
        colour_scale,
        colourbar_label,
    } = style;
    check_path(path)?;
    for (what, v) in [("times_s", times_s), ("freqs_hz", freqs_hz)] {
        if v.is_empty() {
            return Err(PlotError::Empty { what: what.into() });
        }
        check_increasing(what, v)?;
    }
    let (nt, nf) = (times_s.len(), freqs_hz.len());
    if values.len() != nt * nf {
        return Err(PlotError::LengthMismatch {
            what: format!("spectrogram values ({nt} times × {nf} frequencies)"),
            expected: nt * nf,
            found: values.len(),
        });
    }
    let time_edges = edges(times_s);
    let mut freq_edges = edges(freqs_hz);
    if freqs_hz[0] >= 0.0 {
        freq_edges[0] = freq_edges[0].max(0.0);
    }
    let x_range = (time_edges[0], time_edges[nt]);
    let f_lo = freq_edges[0];
    let f_hi = match max_freq_hz {
        None => freq_edges[nf],
        Some(m) if m.is_finite() && m > f_lo => m.min(freq_edges[nf]),
        Some(m) => {
            return Err(PlotError::InvalidArgument {
                name: "max_freq_hz",
                value: m.to_string(),
                expected: "a finite frequency above the lowest frequency edge",
            });
        }
    };

    // shown value per cell, and the colour range over the visible frequency bins
    let visible_bins = freq_edges.partition_point(|e| *e < f_hi).min(nf);
    let shown: Vec<f64> = match colour_scale {
        ColourScale::Linear => values
            .iter()
            .map(|&v| if v.is_finite() { v } else { f64::NAN })
            .collect(),
        ColourScale::Decibel { floor_db } => {
            if !(floor_db.is_finite() && floor_db < 0.0) {
                return Err(PlotError::InvalidArgument {
                    name: "floor_db",
                    value: floor_db.to_string(),
                    expected: "a finite negative level in dB below the largest cell, e.g. -60",
                });
            }
            // 10·log10 v; v ≤ 0 is −∞ (drawn at the floor), non-finite v has no value; only
            // the visible bins (those above the frequency cut are never drawn)
            let db = |v: f64| match v {
                v if v > 0.0 && v.is_finite() => 10.0 * v.log10(),
                v if v.is_finite() => f64::NEG_INFINITY,
                _ => f64::NAN,
            };
            let mut shown = Vec::with_capacity(values.len());
            for row in values.chunks_exact(nf) {
                let (visible, hidden) = row.split_at(visible_bins);
                shown.extend(visible.iter().map(|&v| db(v)));
                shown.extend(hidden.iter().map(|_| f64::NAN));
            }
            shown
        }
    };
    let visible = (0..nt).flat_map(|t| shown[t * nf..t * nf + visible_bins].iter().copied());
    let no_data = || PlotError::NoFiniteData {
        what: format!("spectrogram \"{title}\""),
    };
    let (v_lo, v_hi) = finite_range(visible).ok_or_else(no_data)?;
    let colour_range = match colour_scale {
        ColourScale::Linear => padded((v_lo, v_hi), 0.0, 0.0),
        ColourScale::Decibel { floor_db } => (v_hi + floor_db, v_hi),
    };
    let figure = Spectrogram {
        title,
        colourbar_label,
        time_edges,
        freq_edges,
        n_freqs: nf,
        shown,
        x_range,
        y_range: (f_lo, f_hi),
        colour_range,
    };
    render(path, &figure)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_edges_lie_halfway_between_centres() {
        assert_eq!(edges(&[0.0, 1.0, 3.0]), [-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(cell_of(&[-0.5, 0.5, 2.0, 4.0], 1.9), Some(1));
        assert_eq!(cell_of(&[-0.5, 0.5, 2.0, 4.0], 4.5), None);
    }
}
