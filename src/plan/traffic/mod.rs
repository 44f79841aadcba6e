//! Stops with dwell and timetable, and traffic signals: the planner's traffic layer.
//!
//! The spatial planner works in **motion time** τ: the time spent moving, Σ τ_k. A route's
//! stops add their dwell: the real time at which the vehicle passes x is
//!
//! ```text
//! t(x) = τ(x) + D(x),   D(x) = Σ dwell of the stops before x
//! ```
//!
//! (a stop at x itself counts for the departure, not the arrival), and the final time is
//! T_f = τ_N + Σ dwell. This layer turns every real-time condition into a time window of the
//! spatial planner in motion time ([`crate::data::TimeWindow`], [`super::spatial`]):
//!
//! * a user's window [e, l] at x → [e − D(x), l − D(x)];
//! * a stop's timetable: arrival ≥ `arriveAfter` → earliest `arriveAfter` − D(x); departure
//!   = arrival + dwell ≤ `departBy` → latest `departBy` − dwell − D(x);
//! * a signal crossed in its green k → [g_k − D⁺(x), g_k + d − D⁺(x)] with D⁺ counting a stop
//!   at the signal's own position too (the vehicle crosses after leaving it).
//!
//! Which green each signal is crossed in is a discrete choice: [`signals`] searches it by
//! branch and bound with the spatial planner inside. The least final time of the stops,
//! timetable and signals is an earliest-arrival pass ([`earliest`]): the greatest feasible
//! profile between consecutive conditions, waiting for the next green at a red signal (a
//! vehicle that arrives earlier can always arrive later by driving slower before, so the
//! earliest arrival at each condition is the earliest arrival at the next one's start).
//!
//! The returned plan is in real time: `t[j]` is the arrival at node j, `dwell[j]` the time
//! spent there (0 except at stops), `finalTime` and `minTime` include the dwell, and
//! `signals` lists each signal's crossing and the green it was crossed in.

mod choose;
mod earliest;
mod signals;

use super::grid::Grid;
use super::options::PlanOptions;
use super::planner::{Plan, PlanStatus};
use super::spatial::{self, Setup};
use crate::data::{Route, Signal, Stop, TimeWindow};
use crate::model::Model;
use crate::Result;
use serde::{Deserialize, Serialize};
use web_time::Instant;

/// Inward margin [s] of a green phase used as a time window (at most a quarter of the green):
/// the interior-point solution may sit on a window bound to within its tolerance (10⁻⁶ of the
/// final time, 4 ms at 4 000 s), and a crossing exactly at a phase change is no crossing on
/// green.
pub const GREEN_MARGIN: f64 = 0.05;

/// Interior-point iterations a traffic plan may take at least (its time windows make the
/// problem non-convex, and the run without their negative curvature converges linearly near
/// the end; measured on the bus route 185: 250–420).
pub const TRAFFIC_MIN_ITERATIONS: usize = 500;

/// A plan "at the least final time" is solved this share above it, so that the interior-point
/// method has an interior (at the least time itself the windows leave a single trajectory).
pub const LEAST_TIME_MARGIN: f64 = 1e-6;

/// A signal's crossing in a plan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SignalCrossing {
    /// Index of the signal in the route's `signals`.
    pub index: usize,
    /// Position [m].
    pub x: f64,
    /// Crossing time [s] after departure.
    pub time: f64,
    /// Start [s] of the green phase the crossing falls in (or the nearest one when the plan is
    /// not `optimal`).
    pub green_start: f64,
    /// End [s] of that green phase.
    pub green_end: f64,
    /// Whether the crossing is inside the green phase.
    pub on_green: bool,
    /// Speed [m/s] at the crossing.
    pub speed: f64,
}

/// How the green of each signal was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SignalSearch {
    /// Plans solved by the interior-point method (≤ `maxSignalPlans`).
    pub plans: usize,
    /// Branches closed without a solve (a green no plan can reach or leave in time).
    pub pruned: usize,
    /// Whether every branch was explored or bounded: the plan is then the best of all the
    /// green choices the search considers (the two greens around each red crossing), a global
    /// optimum over them when the spatial problem is convex.
    pub complete: bool,
    /// Energy [J] of the same route and final time planned without signals: a lower bound of
    /// the energy with them.
    pub lower_bound: f64,
}

/// The route as the spatial planner sees it, and the map back to real time.
pub(crate) struct Motion {
    /// The route without dwell, timetable or signals, with one time window per user window,
    /// per timetabled stop bound and per signal (the signals' last, unbounded until chosen).
    pub route: Route,
    /// Index in `route.time_windows` of the first signal window.
    pub first_signal_window: usize,
    /// For each window before the signals': what it is in words (naming the element of the
    /// user's route) and the offset [s] from its motion-time latest bound to real time.
    pub labels: Vec<(String, f64)>,
    /// Dwell [s] before the crossing of each signal (D⁺ of the module doc).
    pub signal_offset: Vec<f64>,
    /// Total dwell [s], with the departure hold.
    pub total_dwell: f64,
    /// Departure hold [s] (time waited at x = 0).
    pub start_hold: f64,
    /// The route this was made from.
    pub source: Route,
}

impl Motion {
    /// The route's signals, in route order.
    pub fn signals(&self) -> &[Signal] {
        &self.source.signals
    }

    /// The route's stops, in route order.
    pub fn stops(&self) -> &[Stop] {
        &self.source.stops
    }

    /// Splits a route with traffic into its motion route and offsets (module doc).
    pub fn of(route: &Route) -> Motion {
        Motion::held(route, 0.0)
    }

    /// [`Motion::of`] with the departure held `start_hold` seconds (the vehicle waits at
    /// x = 0 before it starts; a stop's extra hold is its dwell in `route`).
    pub fn held(route: &Route, start_hold: f64) -> Motion {
        // the hold and the dwell of the stops before x, or up to and at x (`through`)
        let held_by = |x: f64, through: bool| -> f64 {
            start_hold
                + route
                    .stops
                    .iter()
                    .filter(|s| s.x < x || (through && s.x == x))
                    .map(|s| s.dwell)
                    .sum::<f64>()
        };
        let before = |x: f64| held_by(x, false);
        let shift = |v: Option<f64>, by: f64| v.map(|t| t - by);
        let mut labels: Vec<(String, f64)> = route
            .time_windows
            .iter()
            .enumerate()
            .map(|(i, w)| {
                let label = format!("time window {i} at x = {} m: latest", w.x);
                (label, before(w.x))
            })
            .collect();
        let mut windows: Vec<TimeWindow> = route
            .time_windows
            .iter()
            .map(|w| TimeWindow {
                x: w.x,
                earliest: shift(w.earliest, before(w.x)),
                latest: shift(w.latest, before(w.x)),
            })
            .collect();
        for (i, s) in route.stops.iter().enumerate() {
            if s.arrive_after.is_some() || s.depart_by.is_some() {
                let d = before(s.x);
                let label = format!("stop {i} at x = {} m: departBy", s.x);
                labels.push((label, d + s.dwell));
                windows.push(TimeWindow {
                    x: s.x,
                    earliest: shift(s.arrive_after, d),
                    latest: shift(s.depart_by, d + s.dwell),
                });
            }
        }
        let first_signal_window = windows.len();
        windows.extend(route.signals.iter().map(|g| TimeWindow {
            x: g.x,
            earliest: None,
            latest: None,
        }));
        Motion {
            route: Route {
                stops: route.stops.iter().map(|s| Stop::at(s.x)).collect(),
                signals: Vec::new(),
                time_windows: windows,
                ..route.clone()
            },
            first_signal_window,
            labels,
            signal_offset: route.signals.iter().map(|g| held_by(g.x, true)).collect(),
            total_dwell: start_hold + route.stops.iter().map(|s| s.dwell).sum::<f64>(),
            start_hold,
            source: route.clone(),
        }
    }

    /// The motion route with the signal windows set to `greens` (motion-time bounds, `None`:
    /// unbounded).
    pub fn with_greens(&self, greens: &[Option<(f64, f64)>]) -> Route {
        let mut r = self.route.clone();
        for (i, g) in greens.iter().enumerate() {
            let w = &mut r.time_windows[self.first_signal_window + i];
            (w.earliest, w.latest) = match g {
                Some((lo, hi)) => (Some(*lo), Some(*hi)),
                None => (None, None),
            };
        }
        r
    }

    /// The window of green phase k of signal i in motion time, shrunk by [`GREEN_MARGIN`].
    pub fn green_window(&self, i: usize, k: i64) -> (f64, f64) {
        let (s, e) = self.signals()[i].green(k);
        let m = GREEN_MARGIN.min(0.25 * (e - s));
        let d = self.signal_offset[i];
        (s + m - d, e - m - d)
    }
}

/// Plans a route with traffic (signals, or stops with dwell or timetable) by the spatial
/// formulation: see the module doc. Errors are bad inputs only; an unreachable timetable or
/// signal is a plan status `infeasible` naming it.
pub(crate) fn plan(route: &Route, model: &Model, opts: &PlanOptions) -> Result<Plan> {
    let started = Instant::now();
    let motion = Motion::of(route);
    let grid = Grid::new(&motion.route, opts.spacing)?;
    let setup = Setup::new(&grid, model, &opts.limits)?;
    let least = earliest::pass(&motion, &grid, &setup);
    let tmin_real = match &least {
        Ok(l) => l.time + motion.total_dwell,
        Err(_) => setup.min_time() + motion.total_dwell,
    };
    let tf_real = opts
        .final_time
        .unwrap_or(tmin_real + LEAST_TIME_MARGIN * tmin_real);
    let least = match least {
        Ok(l) => l,
        Err(reason) => {
            let p = Plan::infeasible(tf_real, tmin_real, Some(reason), opts.method, started);
            return Ok(p);
        }
    };
    if tf_real < tmin_real * (1.0 - 1e-9) {
        let reason = if motion.signals().is_empty() && motion.first_signal_window == 0 {
            format!(
                "the final time {tf_real} s is below the minimum time {tmin_real:.3} s \
                 ({:.3} s moving, {:.3} s of dwell at stops)",
                least.time, motion.total_dwell
            )
        } else {
            format!(
                "the final time {tf_real} s is below the least time the stops, timetable and \
                 signals allow, {tmin_real:.3} s ({:.3} s of it dwell at stops)",
                motion.total_dwell
            )
        };
        return Ok(Plan::infeasible(
            tf_real,
            tmin_real,
            Some(reason),
            opts.method,
            started,
        ));
    }
    let tf = tf_real - motion.total_dwell;
    let (mut plan, search, used) = if motion.signals().is_empty() {
        (solve(&motion, &grid, &setup, opts, &[], tf)?, None, None)
    } else {
        let (p, s, m) = signals::search(&motion, &grid, &setup, opts, &least, tf)?;
        (p, Some(s), m)
    };
    super::losses::book_drive_losses(&mut plan, model, &grid.slope);
    to_real_time(
        &mut plan,
        used.as_ref().unwrap_or(&motion),
        &grid,
        tf_real,
        tmin_real,
    );
    plan.signal_search = search;
    plan.solve_time_ms = started.elapsed().as_secs_f64() * 1e3;
    Ok(plan)
}

/// One spatial plan of the motion route with the given signal windows, at motion time `tf`.
pub(crate) fn solve(
    motion: &Motion,
    grid: &Grid,
    setup: &Setup,
    opts: &PlanOptions,
    greens: &[Option<(f64, f64)>],
    tf: f64,
) -> Result<Plan> {
    let route = motion.with_greens(greens);
    let mut settings = opts.ipm;
    settings.max_iterations = settings.max_iterations.max(TRAFFIC_MIN_ITERATIONS);
    let req = spatial::Request {
        route: &route,
        final_time: Some(tf),
        settings,
        warm: opts.warm_start.as_deref(),
        state: None,
    };
    spatial::plan(grid, setup, &req)
}

/// Real crossing time [s] of each signal in a motion-time plan.
pub(crate) fn crossing_times(motion: &Motion, grid: &Grid, plan: &Plan) -> Vec<f64> {
    (0..motion.signals().len())
        .map(|i| {
            let node = grid.windows[motion.first_signal_window + i].unwrap_or(0);
            plan.t[node] + motion.signal_offset[i]
        })
        .collect()
}

/// Shifts a motion-time plan to real time (module doc) and lists its signal crossings.
fn to_real_time(plan: &mut Plan, motion: &Motion, grid: &Grid, tf: f64, tmin: f64) {
    plan.final_time = tf;
    plan.min_time = Some(tmin);
    if plan.status == PlanStatus::Infeasible || plan.t.is_empty() {
        return;
    }
    let crossings = crossing_times(motion, grid, plan);
    let n = plan.x.len();
    let mut dwell = vec![0.0; n];
    for s in motion.stops() {
        let k = plan
            .x
            .partition_point(|&x| x < s.x - 1e-9 * grid.x[n - 1].max(1.0));
        if k < n {
            dwell[k] += s.dwell;
        }
    }
    dwell[0] += motion.start_hold;
    let mut held = 0.0;
    for (t, d) in plan.t.iter_mut().zip(&dwell) {
        *t += held;
        held += d;
    }
    if dwell.iter().any(|&d| d > 0.0) {
        plan.dwell = dwell;
    }
    let speeds = plan.node_speed.clone().unwrap_or_default();
    plan.signals = motion
        .signals()
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let t = crossings[i];
            let k = g.phase_index(t);
            let on = g.is_green(t);
            // the green it is in, else the nearer of the two around it
            let (s, e) = if on || t - g.green(k).1 <= g.green(k + 1).0 - t {
                g.green(k)
            } else {
                g.green(k + 1)
            };
            let node = grid.windows[motion.first_signal_window + i].unwrap_or(0);
            SignalCrossing {
                index: i,
                x: g.x,
                time: t,
                green_start: s,
                green_end: e,
                on_green: on,
                speed: speeds.get(node).copied().unwrap_or(0.0),
            }
        })
        .collect();
}
