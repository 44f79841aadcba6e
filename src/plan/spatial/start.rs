//! A start for the interior-point method that meets the time windows.
//!
//! The default start, the greatest profile scaled by c² = T_min/T_f, passes every node at the
//! same fraction of its earliest time, which can lie far outside a window (a signal's green
//! a minute later than the uniform slowdown reaches it); from there the method stalls on
//! routes that must be driven slowly between two windows. This start instead:
//!
//! 1. places a target time T_i in every window: with lo_i the earliest time it can be passed
//!    (forward: lo_i = max(earliest_i, lo_{i−1} + t^min_i − t^min_{i−1})) and hi_i the latest
//!    from which the rest can still be met (backward from T_f with latest_i), T_i is their
//!    midpoint — consecutive targets are then at least the fastest travel time apart;
//! 2. drives each leg between consecutive targets (and the last one to the end) slower by a
//!    factor c_i: the node caps of the leg become c_i² E_lim (the lower at a leg's ends), the
//!    greatest profile under those caps is the start, and c_i is corrected (c_i ← c_i ·
//!    τ_i / Δ_i, a fixed-point on the leg times τ_i against the target gaps Δ_i) until every
//!    window is passed inside [lo_i, hi_i] by [`LEG_TOLERANCE`] of its width, at most
//!    [`MAX_PASSES`] times.
//!
//! The result respects every limit (it is a greatest profile under lower caps) and passes
//! each window near its target; `None` when the windows leave no room (lo_i > hi_i), the
//! passes fail, or the profile misses a window by more than half its width (the caller then
//! keeps the default start).

use super::greatest::greatest;
use super::node_times;
use super::rows::{NodeWindow, Rows};
use super::Setup;
use crate::plan::Grid;

/// Greatest-profile passes the leg-time correction may take.
pub const MAX_PASSES: usize = 200;
/// A window is met when it is passed inside [lo, hi] by this share of hi − lo.
pub const LEG_TOLERANCE: f64 = 0.05;

/// A window on the grid for the start: (node, earliest, latest), open ends infinite.
type At = (usize, f64, f64);

/// The start of the module doc, or `None`.
pub(crate) fn window_start(
    grid: &Grid,
    setup: &Setup,
    rows: &Rows,
    wins: &[NodeWindow],
    tf: f64,
) -> Option<Vec<f64>> {
    let t = &setup.tmin_nodes;
    let at = merged_windows(wins, grid.segments(), tf)?;
    let (lo, hi) = reachable_ranges(&at, t)?;
    let m = at.len();
    let target: Vec<f64> = (0..m).map(|i| 0.5 * (lo[i] + hi[i])).collect();
    // legs: from node a (target ta) to node b (target tb)
    let legs: Vec<(usize, usize, f64)> = (0..m)
        .map(|i| {
            let (a, ta) = if i == 0 {
                (0, 0.0)
            } else {
                (at[i - 1].0, target[i - 1])
            };
            (a, at[i].0, target[i] - ta)
        })
        .collect();
    let mut c: Vec<f64> = legs
        .iter()
        .map(|&(a, b, gap)| {
            if gap > 0.0 {
                ((t[b] - t[a]) / gap).clamp(1e-3, 1.0)
            } else {
                1.0
            }
        })
        .collect();
    let mut caps = setup.cap.clone();
    for _ in 0..MAX_PASSES {
        leg_caps(&mut caps, &setup.cap, &legs, &c);
        let e = greatest(grid, &setup.ph, rows, &caps, &setup.fixed).ok()?;
        let times = node_times(grid, &e);
        // inside every window by a share of its slack: done
        let inside = at.iter().enumerate().all(|(i, w)| {
            let (l, h) = (lo[i].max(w.1), hi[i].min(w.2));
            let margin = LEG_TOLERANCE * (h - l);
            let tt = times[w.0];
            tt >= l + margin - 1e-9 && tt <= h - margin + 1e-9
        });
        if inside {
            return Some(e);
        }
        for (i, &(a, b, gap)) in legs.iter().enumerate() {
            let took = times[b] - times[a];
            if gap > 0.0 && took > 0.0 {
                c[i] = (c[i] * took / gap).clamp(1e-4, 1.0);
            }
        }
    }
    None
}

/// The windows in node order, merged at a node, with the end (node `n`) as a last window
/// [−∞, T_f].
fn merged_windows(wins: &[NodeWindow], n: usize, tf: f64) -> Option<Vec<At>> {
    let mut at: Vec<At> = Vec::with_capacity(wins.len() + 1);
    for w in wins {
        let (e, l) = (
            w.earliest.unwrap_or(f64::NEG_INFINITY),
            w.latest.unwrap_or(f64::INFINITY),
        );
        match at.last_mut() {
            Some(last) if last.0 == w.node => {
                last.1 = last.1.max(e);
                last.2 = last.2.min(l);
            }
            _ => at.push((w.node, e, l)),
        }
    }
    if at.last().is_some_and(|w| w.0 == n) {
        let last = at.last_mut()?;
        last.2 = last.2.min(tf);
    } else {
        at.push((n, f64::NEG_INFINITY, tf));
    }
    Some(at)
}

/// Step 1 of the module doc: lo_i forward, hi_i backward over the fastest travel times `t`
/// between the windows; `None` when a range is empty or unbounded.
fn reachable_ranges(at: &[At], t: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
    let m = at.len();
    let (mut lo, mut hi) = (vec![0.0; m], vec![0.0; m]);
    let (mut prev_node, mut prev_lo) = (0, 0.0);
    for i in 0..m {
        lo[i] = at[i].1.max(prev_lo + t[at[i].0] - t[prev_node]);
        (prev_node, prev_lo) = (at[i].0, lo[i]);
    }
    hi[m - 1] = at[m - 1].2;
    for i in (0..m - 1).rev() {
        hi[i] = at[i].2.min(hi[i + 1] - (t[at[i + 1].0] - t[at[i].0]));
    }
    if (0..m).any(|i| lo[i].is_nan() || lo[i] > hi[i] || !hi[i].is_finite()) {
        return None;
    }
    Some((lo, hi))
}

/// The node caps of step 2: c_i² E_lim on leg i (a leg's first node keeps the lower of its two
/// legs' caps).
fn leg_caps(caps: &mut [f64], cap: &[f64], legs: &[(usize, usize, f64)], c: &[f64]) {
    caps.copy_from_slice(cap);
    for (i, &(a, b, _)) in legs.iter().enumerate() {
        let f = c[i] * c[i];
        for (j, slot) in caps.iter_mut().enumerate().take(b + 1).skip(a) {
            let own = cap[j] * f;
            *slot = if j == a && i > 0 { slot.min(own) } else { own };
        }
    }
}
