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

/// The legs between conditions: where a leg may hold, and its travel-time range.
struct Legs<'a> {
    motion: &'a Motion,
    grid: &'a Grid,
    /// t^min at every node.
    t: &'a [f64],
    from_rest: bool,
}

impl Legs<'_> {
    /// The last stop in [x_a, x_b), or the start (`usize::MAX`) when holdable there.
    fn hold_at(&self, a: usize, b: usize) -> Option<usize> {
        let (xa, xb) = (self.grid.x[a], self.grid.x[b]);
        let stop = self
            .motion
            .stops()
            .iter()
            .rposition(|s| s.x >= xa && s.x < xb);
        stop.or((a == 0 && self.from_rest).then_some(usize::MAX))
    }

    /// The least and greatest travel time from node `from` to node `to` (module docs).
    fn reach(&self, from: usize, to: usize) -> (f64, f64) {
        let dt_min = self.t[to] - self.t[from];
        let dt_max = if self.hold_at(from, to).is_some() {
            f64::INFINITY
        } else {
            ((self.grid.x[to] - self.grid.x[from]) / CREEP_SPEED).max(dt_min)
        };
        (dt_min, dt_max)
    }
}

/// The start of the program: crossing at time 0, no cost.
const ORIGIN: State = State {
    k: 0,
    a: 0.0,
    b: 0.0,
    cost: 0.0,
    from: 0,
};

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
    let legs = Legs {
        motion,
        grid,
        t,
        from_rest: motion.source.start_speed == 0.0,
    };
    let n = grid.segments();
    let mut layers: Vec<Vec<State>> = Vec::with_capacity(n_sig);
    let mut prev_node = 0;
    for &i in &order {
        let prev = layers.last().map_or(&[ORIGIN][..], |l| &l[..]);
        let latest = tf - (t[n] - t[nodes[i]]);
        let star = nominal[i] - motion.signal_offset[i];
        let reach = legs.reach(prev_node, nodes[i]);
        let layer = signal_layer(motion, i, prev, reach, star, latest)?;
        layers.push(layer);
        prev_node = nodes[i];
    }
    let chain = backtrack(&layers)?;
    Some(holds(&legs, &order, &nodes, &chain, nominal))
}

/// The program's layer of signal `i`: for each green near its nominal crossing `star` (motion
/// time), the best predecessor in `prev` that reaches it over a leg of travel time in
/// `reach`, crossing by `latest`; `None` when no green is reachable.
fn signal_layer(
    motion: &Motion,
    i: usize,
    prev: &[State],
    (lo, hi): (f64, f64),
    star: f64,
    latest: f64,
) -> Option<Vec<State>> {
    let a_all = prev.iter().map(|s| s.a + lo).fold(f64::INFINITY, f64::min);
    let b_all = prev
        .iter()
        .map(|s| s.b + hi)
        .fold(f64::NEG_INFINITY, f64::max)
        .min(latest);
    if a_all.is_nan() || b_all.is_nan() || a_all > b_all {
        return None;
    }
    let k_mid = motion.signals()[i].phase_index(star + motion.signal_offset[i]);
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
    (!layer.is_empty()).then_some(layer)
}

/// The chain of states of the least-cost end, one per layer (none without signals).
fn backtrack(layers: &[Vec<State>]) -> Option<Vec<State>> {
    let Some(last) = layers.last() else {
        return Some(Vec::new());
    };
    let mut at = (0..last.len()).min_by(|&a, &b| last[a].cost.total_cmp(&last[b].cost))?;
    let mut chain = vec![ORIGIN; layers.len()];
    for depth in (0..layers.len()).rev() {
        chain[depth] = layers[depth][at];
        at = chain[depth].from;
    }
    Some(chain)
}

/// The crossing times forward along `chain` and the holds they imply (module docs).
fn holds(
    legs: &Legs,
    order: &[usize],
    nodes: &[usize],
    chain: &[State],
    nominal: &[f64],
) -> Choice {
    let motion = legs.motion;
    let mut choice = Choice {
        greens: vec![0; order.len()],
        start_hold: 0.0,
        stop_holds: vec![0.0; motion.stops().len()],
    };
    let (mut tp, mut star_p, mut node_p) = (0.0, 0.0, 0);
    for (depth, &i) in order.iter().enumerate() {
        let s = chain[depth];
        let (lo, hi) = legs.reach(node_p, nodes[i]);
        let star = nominal[i] - motion.signal_offset[i];
        let (a, b) = (s.a.max(tp + lo), s.b.min(tp + hi));
        let ti = if a <= b { star.clamp(a, b) } else { a };
        if let Some(h) = legs.hold_at(node_p, nodes[i]) {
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
    choice
}
