//! The event-free pieces of a run: [0, T] cut at every event (load edges and table times, a free
//! base's thruster pulses, drive profile ends and table times, the knots of a measured base
//! motion, captures), with the output samples each piece writes.

use std::ops::Range;

use crate::model::Model;

/// One event-free piece [start, end] and the indices of the output samples it writes: those in
/// [start, end), and `end` itself on the last piece (a sample on an event time shows the state
/// just after the event, so it belongs to the piece that starts there).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Piece {
    pub(super) start: f64,
    pub(super) end: f64,
    pub(super) samples: Range<usize>,
}

/// Relative resolution of event times: events closer than this × max(1 s, T) are one.
pub const EVENT_RESOLUTION: f64 = 1e-12;

/// The distance (s) below which two event times are one.
pub(super) fn event_tolerance(model: &Model) -> f64 {
    EVENT_RESOLUTION * model.duration.max(1.0)
}

/// The event times in [0, T], sorted, those closer than [`EVENT_RESOLUTION`]·max(1 s, T) merged
/// into the first (T stays the last): 0, T, every load's edges (and a table's times), every
/// thruster pulse's edges, every drive profile's start and end and drive table's times, every knot of a measured base motion,
/// every capture.
pub fn event_times(model: &Model) -> Vec<f64> {
    let mut events = vec![0.0, model.duration];
    for l in &model.loads {
        events.extend(l.events());
    }
    for p in model.free_base.iter().flat_map(|fb| &fb.loads) {
        events.extend([p.start, p.end()]);
    }
    for d in model.joints.iter().filter_map(|j| j.drive.as_ref()) {
        events.extend(d.events());
    }
    if let Some(m) = &model.base.motion {
        events.extend_from_slice(m.samples()[0]);
    }
    events.extend(model.captures.iter().map(|c| c.time));
    events.retain(|&t| (0.0..=model.duration).contains(&t));
    events.sort_by(f64::total_cmp);
    let tol = event_tolerance(model);
    let mut merged: Vec<f64> = Vec::with_capacity(events.len());
    for t in events {
        match merged.last_mut() {
            Some(last) if t - *last <= tol => {
                if t == model.duration {
                    *last = t;
                }
            }
            _ => merged.push(t),
        }
    }
    if merged.len() == 1 {
        merged.push(model.duration);
    }
    merged
}

/// The pieces of `model`'s run, in order, for the output sample times `times`.
pub(super) fn pieces(model: &Model, times: &[f64]) -> Vec<Piece> {
    let events = event_times(model);
    // the samples of each piece follow those of the one before
    let mut k = 0;
    let count = events.len() - 1;
    events
        .windows(2)
        .enumerate()
        .map(|(i, w)| {
            let (start, end) = (w[0], w[1]);
            let last = i + 1 == count;
            let k_end = k + times[k..]
                .iter()
                .take_while(|&&t| t < end || (last && t <= end))
                .count();
            let samples = k..k_end;
            k = k_end;
            Piece {
                start,
                end,
                samples,
            }
        })
        .collect()
}
