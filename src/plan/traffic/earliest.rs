//! The least final time of a route's stops, timetable and signals: an earliest-arrival pass
//! (see the module doc of [`super`]).

use super::Motion;
use crate::plan::grid::Grid;
use crate::plan::spatial::Setup;

/// The earliest-arrival pass: the least motion time, and the green each signal is crossed in
/// along the way.
pub(crate) struct Least {
    /// Least motion time τ_N [s] (the least final time less the total dwell).
    pub time: f64,
    /// The green phase index of each signal at the earliest arrival (waiting at red for the
    /// next one).
    pub greens: Vec<i64>,
}

enum Event {
    /// A time window of the motion route (index).
    Window(usize),
    /// A signal (index).
    Signal(usize),
}

/// The pass, or the condition no plan can meet, in words with real times.
pub(crate) fn pass(motion: &Motion, grid: &Grid, setup: &Setup) -> Result<Least, String> {
    let windows = &motion.route.time_windows;
    let mut events: Vec<(usize, Event)> = Vec::with_capacity(windows.len());
    for i in 0..motion.first_signal_window {
        if let Some(node) = grid.windows.get(i).copied().flatten() {
            events.push((node, Event::Window(i)));
        }
    }
    for i in 0..motion.signals().len() {
        if let Some(node) = grid.windows[motion.first_signal_window + i] {
            events.push((node, Event::Signal(i)));
        }
    }
    events.sort_by_key(|(node, _)| *node);
    let t = &setup.tmin_nodes;
    let mut greens = vec![0; motion.signals().len()];
    let (mut at, mut node) = (0.0, 0);
    for (nd, ev) in events {
        at += t[nd] - t[node];
        node = nd;
        match ev {
            Event::Window(i) => {
                let w = &windows[i];
                at = at.max(w.earliest.unwrap_or(f64::NEG_INFINITY));
                if let Some(l) = w.latest {
                    if l < at - 1e-9 * at.abs().max(1.0) {
                        let (label, offset) = &motion.labels[i];
                        return Err(format!(
                            "{label}: {:.3} s cannot be met; the earliest possible is {:.3} s",
                            l + offset,
                            at + offset
                        ));
                    }
                }
            }
            Event::Signal(i) => {
                let real = at + motion.signal_offset[i];
                let mut k = motion.signals()[i].phase_index(real);
                if at > motion.green_window(i, k).1 {
                    k += 1;
                }
                at = at.max(motion.green_window(i, k).0);
                greens[i] = k;
            }
        }
    }
    Ok(Least {
        time: at + t[t.len() - 1] - t[node],
        greens,
    })
}
