//! A first choice of greens, and of holds at stops, by dynamic programming over the signals.
//!
//! The crossing time t_i of signal i (in x order) must lie in one of its green windows, and
//! consecutive signals must be reachable from each other: the travel time between two nodes is
//! at least the greatest profile's t^min_b − t^min_a and, so that no leg has to creep, at most
//! (x_b − x_a)/[`CREEP_SPEED`] — unless a stop (or the start, from rest) lies between them,
//! where the vehicle may wait longer than its dwell (a **hold**, as a bus holds at a stop
//! rather than stopping at a red light). The program keeps, for each signal and green, the
//! interval [a, b] of crossing times reachable through the best choice of greens before it,
//! and the cost Σ (t_j − t*_j)² of the crossings nearest to the times t*_j of the plan without
//! signals; the last crossing must leave the fastest time to the end before T_f. The chosen
//! crossings give the holds: a leg with a stop takes its time without signals and waits the
//! rest at its last stop. Work: S signals × K greens × K predecessors, K ≤ [`MAX_GREENS`].
//! Timetables are not part of the choice (the plan checks them).

use super::Motion;
use crate::plan::grid::Grid;
use crate::plan::spatial::Setup;

/// The least mean speed [m/s] between two consecutive conditions the choice allows (a slower
/// leg would have the vehicle creep, which the interior-point method solves poorly and no
/// driver does).
pub const CREEP_SPEED: f64 = 1.0;
/// Greens considered per signal at most (the ones nearest to its crossing without signals).
pub const MAX_GREENS: usize = 12;

#[derive(Clone, Copy)]
struct State {
    k: i64,
    a: f64,
    b: f64,
    cost: f64,
    from: usize,
}

/// The choice: a green per signal (phase index, route order), the departure hold and a hold
/// per stop (route order) [s].
pub(crate) struct Choice {
    /// Phase index of the green of each signal.
    pub greens: Vec<i64>,
    /// Hold at the start [s].
    pub start_hold: f64,
    /// Hold at each stop [s] (on top of its dwell).
    pub stop_holds: Vec<f64>,
}

/// The choice of the module doc (motion time `tf`, nominal crossings `nominal` in real time),
/// or `None` when none reaches the end by `tf`.
pub(crate) fn choose(
    motion: &Motion,
    grid: &Grid,
    setup: &Setup,
    nominal: &[f64],
    tf: f64,
) -> Option<Choice> {
    let t = &setup.tmin_nodes;
    let n_sig = motion.signals().len();
    let nodes: Vec<usize> = (0..n_sig)
        .map(|i| grid.windows[motion.first_signal_window + i])
        .collect::<Option<Vec<_>>>()?;
    let mut order: Vec<usize> = (0..n_sig).collect();
    order.sort_by_key(|&i| nodes[i]);
    let n = grid.segments();
    let from_rest = motion.source.start_speed == 0.0;
    // the last stop in [x_a, x_b), or the start (usize::MAX) when holdable there
    let hold_at = |a: usize, b: usize| -> Option<usize> {
        let (xa, xb) = (grid.x[a], grid.x[b]);
        let stop = motion.stops().iter().rposition(|s| s.x >= xa && s.x < xb);
        stop.or((a == 0 && from_rest).then_some(usize::MAX))
    };
    let reach = |from: usize, to: usize| -> (f64, f64) {
        let dt_min = t[to] - t[from];
        let dt_max = if hold_at(from, to).is_some() {
            f64::INFINITY
        } else {
            ((grid.x[to] - grid.x[from]) / CREEP_SPEED).max(dt_min)
        };
        (dt_min, dt_max)
    };
    let mut layers: Vec<Vec<State>> = Vec::with_capacity(n_sig);
    let mut prev: Vec<State> = vec![State {
        k: 0,
        a: 0.0,
        b: 0.0,
        cost: 0.0,
        from: 0,
    }];
    let mut prev_node = 0;
    for &i in &order {
        let g = &motion.signals()[i];
        let off = motion.signal_offset[i];
        let (lo, hi) = reach(prev_node, nodes[i]);
        let latest = tf - (t[n] - t[nodes[i]]);
        let a_all = prev.iter().map(|s| s.a + lo).fold(f64::INFINITY, f64::min);
        let b_all = prev
            .iter()
            .map(|s| s.b + hi)
            .fold(f64::NEG_INFINITY, f64::max)
            .min(latest);
        if a_all.is_nan() || b_all.is_nan() || a_all > b_all {
            return None;
        }
        let star = nominal[i] - off;
        let k_mid = g.phase_index(star + off);
        let half = (MAX_GREENS / 2) as i64;
        let mut layer: Vec<State> = Vec::new();
        for k in k_mid - half..=k_mid + half {
            let (wl, wh) = motion.green_window(i, k);
            let mut best: Option<State> = None;
            for (p, s) in prev.iter().enumerate() {
                let (a, b) = ((s.a + lo).max(wl), (s.b + hi).min(wh).min(latest));
                if a > b {
                    continue;
                }
                let at = star.clamp(a, b);
                let cost = s.cost + (at - star) * (at - star);
                if best.is_none_or(|q| cost < q.cost) {
                    best = Some(State {
                        k,
                        a,
                        b,
                        cost,
                        from: p,
                    });
                }
            }
            layer.extend(best);
        }
        if layer.is_empty() {
            return None;
        }
        layers.push(layer.clone());
        prev = layer;
        prev_node = nodes[i];
    }
    let mut at = (0..prev.len()).min_by(|&a, &b| prev[a].cost.total_cmp(&prev[b].cost))?;
    let mut chain = vec![
        State {
            k: 0,
            a: 0.0,
            b: 0.0,
            cost: 0.0,
            from: 0,
        };
        order.len()
    ];
    for depth in (0..order.len()).rev() {
        chain[depth] = layers[depth][at];
        at = chain[depth].from;
    }
    // crossing times forward, and the holds
    let mut choice = Choice {
        greens: vec![0; n_sig],
        start_hold: 0.0,
        stop_holds: vec![0.0; motion.stops().len()],
    };
    let (mut tp, mut star_p, mut node_p) = (0.0, 0.0, 0);
    for (depth, &i) in order.iter().enumerate() {
        let s = chain[depth];
        let (lo, hi) = reach(node_p, nodes[i]);
        let star = nominal[i] - motion.signal_offset[i];
        let (a, b) = (s.a.max(tp + lo), s.b.min(tp + hi));
        let ti = if a <= b { star.clamp(a, b) } else { a };
        if let Some(h) = hold_at(node_p, nodes[i]) {
            let natural = (star - star_p).max(lo);
            let hold = (ti - tp - natural).max(0.0);
            if h == usize::MAX {
                choice.start_hold += hold;
            } else {
                choice.stop_holds[h] += hold;
            }
        }
        choice.greens[i] = s.k;
        (tp, star_p, node_p) = (ti, star, nodes[i]);
    }
    Some(choice)
}
