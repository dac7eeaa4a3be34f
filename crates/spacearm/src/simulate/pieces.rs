//! The event-free pieces of a run: [0, T] cut at every pulse edge (ender pulses and a free
//! base's thruster pulses) and capture, with the output samples each piece writes.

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

/// The pieces of `model`'s run, in order, for the output sample times `times`.
pub(super) fn pieces(model: &Model, times: &[f64]) -> Vec<Piece> {
    // event times: 0, T, every pulse edge (ender and base loads), every capture, sorted and unique
    let mut events = vec![0.0, model.duration];
    let base_loads = model.free_base.iter().flat_map(|fb| &fb.loads);
    for p in model.loads.iter().chain(base_loads) {
        events.push(p.start);
        events.push(p.end());
    }
    events.extend(model.captures.iter().map(|c| c.time));
    events.retain(|&t| (0.0..=model.duration).contains(&t));
    events.sort_by(f64::total_cmp);
    events.dedup();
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
