//! Route discretisation: the fixed positions x_0 … x_N of temporal optimisation (paper
//! section 6.3: "the sampled positions stay the same throughout the optimization").

use crate::data::Route;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Nodes closer than this fraction of the spacing are merged.
const MERGE: f64 = 1e-6;

/// The discretised route.
///
/// Nodes are x_k = k·spacing plus every route position where the speed limit changes (a sign),
/// plus the route end; segment k is [x_k, x_{k+1}] with length Δx_k > 0, k = 0 … N−1.
///
/// * Segment speed limit `limit[k]` = the least limit in force on the closed interval
///   [x_k, x_{k+1}] and on the previous segment: a segment that ends at a sign where the limit
///   drops, and the segment that starts at a sign where it rises, both obey the lower limit.
///   The segment speed is the speed at the segment midpoint and the speed varies between
///   midpoints ([`super::resample`]); with both segments next to a sign at the lower limit,
///   the speed passing the sign stays within the limit in force on either side.
/// * Segment slope `slope[k]` = α((x_k + x_{k+1})/2), the route slope at the segment midpoint
///   (the paper writes α(x_k); the midpoint is the second-order accurate choice for a
///   segment-average force and equals α(x_k) to O(Δx)).
/// * Boundary speeds `start_speed`, `end_speed` [m/s] come from the route (default 0: at rest).
/// * Every route stop is a node (`stops`, node indices) where the speed is 0: the segment
///   before it decelerates to rest like the last segment, the segment after it starts from
///   rest like the first.
///
/// Failure modes ([`Error::InvalidRoute`] naming the route point, [`Error::InvalidOption`]
/// naming the field): fewer than 2 route points, arrays of different lengths, x not starting
/// at 0 or not strictly increasing, non-finite values, a limit ≤ 0, a start (end) speed below 0
/// or above the first (last) limit, a stop not strictly inside the route, not increasing or
/// closer than 1 mm to another, spacing ≤ 0 (`spacing`), or a grid of a single segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Grid {
    /// Node positions x_0 = 0 < … < x_N [m].
    pub x: Vec<f64>,
    /// Segment lengths Δx_k = x_{k+1} − x_k [m].
    pub dx: Vec<f64>,
    /// Segment speed limits [m/s].
    pub limit: Vec<f64>,
    /// Segment slopes [rad].
    pub slope: Vec<f64>,
    /// Speed at x_0 [m/s].
    pub start_speed: f64,
    /// Speed at x_N [m/s].
    pub end_speed: f64,
    /// Interior nodes where the speed is 0 (the route's stops), increasing.
    pub stops: Vec<usize>,
    /// Node of each route time window, in the route's order (`None`: the window's position is
    /// outside (0, L], which the planner reports as infeasible).
    #[serde(default)]
    pub windows: Vec<Option<usize>>,
}

/// Checks a route for the planners: [`Route::validate`], the one route check.
pub fn validate_route(route: &Route) -> Result<()> {
    route.validate()
}

/// Node flags of `x` (N + 1 positions of a plan or grid): true at the nodes of `route.stops`.
/// Errors: a stop that is not a node of `x` (within 10⁻⁹ of the route length).
pub(crate) fn stop_nodes(route: &Route, x: &[f64]) -> Result<Vec<bool>> {
    let mut rest = vec![false; x.len()];
    let tol = 1e-9 * route.length().max(1.0);
    for (i, p) in route.stops.iter().map(|s| s.x).enumerate() {
        let k = x.partition_point(|&xk| xk < p - tol);
        if k == 0 || k + 1 >= x.len() || (x[k] - p).abs() > tol {
            return Err(Error::InvalidRoute {
                index: route.x.partition_point(|&xi| xi <= p).saturating_sub(1),
                message: format!("stop {i} at x = {p} m is not an interior node of the plan"),
            });
        }
        rest[k] = true;
    }
    Ok(rest)
}

/// `spacing` finite and > 0, the route valid, and at most 10⁷ segments.
fn check_spacing(route: &Route, spacing: f64) -> Result<()> {
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(Error::option(
            "spacing",
            format!("must be a finite number > 0 m, got {spacing}"),
        ));
    }
    validate_route(route)?;
    let length = route.length();
    let count = (length / spacing).ceil();
    if count > 1e7 {
        return Err(Error::option(
            "spacing",
            format!(
                "{spacing} m gives {count} segments on {length} m; use at least {} m",
                length / 1e7
            ),
        ));
    }
    Ok(())
}

/// The node positions: every `spacing` metres, each sign, the end, the stops, signals and
/// time windows inside the route, sorted; nodes closer than `MERGE`·spacing merged into the
/// later one (never moving x_0 = 0 or a stop), the last one at the route's length.
fn node_positions(route: &Route, spacing: f64) -> Vec<f64> {
    let length = route.length();
    let count = (length / spacing).ceil();
    let mut xs: Vec<f64> = (0..count as usize)
        .map(|i| i as f64 * spacing)
        .filter(|&x| x < length)
        .collect();
    for i in 1..route.x.len() {
        if route.speed_limit[i] != route.speed_limit[i - 1] {
            xs.push(route.x[i]);
        }
    }
    xs.push(length);
    xs.extend(route.stops.iter().map(|s| s.x));
    xs.extend(route.signals.iter().map(|s| s.x));
    let inside = |p: f64| p > 0.0 && p <= length;
    xs.extend(
        route
            .time_windows
            .iter()
            .map(|w| w.x)
            .filter(|&p| inside(p)),
    );
    xs.sort_by(f64::total_cmp);
    let tol = MERGE * spacing;
    let is_stop = |p: f64| route.stops.iter().any(|s| s.x == p);
    let mut x: Vec<f64> = Vec::with_capacity(xs.len());
    for p in xs {
        let len = x.len();
        match x.last_mut() {
            Some(l) if p - *l < tol => {
                // keep the later (sign / end) position, but never move x_0 = 0 or a stop
                if len > 1 && (!is_stop(*l) || is_stop(p)) {
                    *l = p;
                }
            }
            _ => x.push(p),
        }
    }
    if let Some(l) = x.last_mut() {
        *l = length;
    }
    x
}

/// Segment speed limits: the least limit on each segment; a segment that starts at a sign
/// raising the limit keeps the lower one (see the type documentation).
fn segment_limits(route: &Route, x: &[f64]) -> Vec<f64> {
    let own: Vec<f64> = x
        .windows(2)
        .map(|w| route.min_limit_on(w[0], w[1]))
        .collect();
    (0..own.len())
        .map(|k| {
            if k > 0 {
                own[k].min(own[k - 1])
            } else {
                own[k]
            }
        })
        .collect()
}

impl Grid {
    /// Mean segment length Σ Δx_k / N [m].
    pub fn mean_spacing(&self) -> f64 {
        self.dx.iter().sum::<f64>() / self.dx.len().max(1) as f64
    }

    /// Discretises `route` at `spacing` [m] (see the type documentation).
    pub fn new(route: &Route, spacing: f64) -> Result<Grid> {
        check_spacing(route, spacing)?;
        let length = route.length();
        let x = node_positions(route, spacing);
        let n = x.len() - 1;
        if n < 2 {
            return Err(Error::InvalidRoute {
                index: route.x.len() - 1,
                message: format!(
                    "the route ({length} m) at spacing {spacing} m has {n} segment; \
                     temporal optimisation needs at least 2: reduce the spacing"
                ),
            });
        }
        let dx: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let slope = x
            .windows(2)
            .map(|w| route.slope_at(0.5 * (w[0] + w[1])))
            .collect();
        let rest = stop_nodes(route, &x)?;
        let stops = (0..x.len()).filter(|&k| rest[k]).collect();
        let inside = |p: f64| p > 0.0 && p <= length;
        let windows = route
            .time_windows
            .iter()
            .map(|w| {
                inside(w.x).then(|| {
                    let k = x.partition_point(|&xk| xk < w.x - MERGE * spacing);
                    k.min(x.len() - 1)
                })
            })
            .collect();
        Ok(Grid {
            limit: segment_limits(route, &x),
            x,
            dx,
            slope,
            start_speed: route.start_speed,
            end_speed: route.end_speed,
            stops,
            windows,
        })
    }

    /// The fixed speed before segment k, if any: the start speed for k = 0, 0 after a stop.
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))] // the temporal SQP's (not in wasm)
    pub(crate) fn prev_fixed(&self, k: usize) -> Option<f64> {
        if k == 0 {
            Some(self.start_speed)
        } else {
            self.stops.binary_search(&k).ok().map(|_| 0.0)
        }
    }

    /// The fixed speed after segment k, if any: the end speed for the last, 0 before a stop.
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))] // the temporal SQP's (not in wasm)
    pub(crate) fn next_fixed(&self, k: usize) -> Option<f64> {
        if k + 1 == self.segments() {
            Some(self.end_speed)
        } else {
            self.stops.binary_search(&(k + 1)).ok().map(|_| 0.0)
        }
    }

    /// Number of segments N.
    pub fn segments(&self) -> usize {
        self.dx.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn route() -> Route {
        Route::from_rest(
            vec![0.0, 25.0, 50.0],
            vec![10.0, 5.0, 5.0],
            vec![0.0, 0.02, 0.0],
        )
    }

    #[test]
    fn signs_become_nodes_and_drops_apply_early() {
        let g = Grid::new(&route(), 10.0).unwrap();
        assert_eq!(g.x, vec![0.0, 10.0, 20.0, 25.0, 30.0, 40.0, 50.0]);
        assert_eq!(g.limit, vec![10.0, 10.0, 5.0, 5.0, 5.0, 5.0]);
        assert!((g.slope[2] - 0.02 * 22.5 / 25.0).abs() < 1e-12);
    }

    #[test]
    fn the_segment_after_a_raise_keeps_the_lower_limit() {
        let r = Route {
            speed_limit: vec![5.0, 10.0, 10.0],
            ..route()
        };
        let g = Grid::new(&r, 10.0).unwrap();
        assert_eq!(g.x, vec![0.0, 10.0, 20.0, 25.0, 30.0, 40.0, 50.0]);
        assert_eq!(g.limit, vec![5.0, 5.0, 5.0, 5.0, 10.0, 10.0]);
    }

    #[test]
    fn bad_routes_are_typed_errors() {
        let mut r = route();
        r.x[2] = 25.0;
        assert!(matches!(
            Grid::new(&r, 10.0),
            Err(Error::InvalidRoute { index: 2, .. })
        ));
        let mut r = route();
        r.speed_limit[1] = 0.0;
        assert!(matches!(
            Grid::new(&r, 10.0),
            Err(Error::InvalidRoute { index: 1, .. })
        ));
        let mut r = route();
        r.start_speed = 11.0;
        assert!(matches!(
            Grid::new(&r, 10.0),
            Err(Error::OutOfRange { ref column, .. }) if column == "startSpeed"
        ));
        assert!(matches!(
            Grid::new(&route(), 0.0),
            Err(Error::InvalidOption { .. })
        ));
        let mut r = route();
        r.speed_limit = vec![10.0; 3];
        assert!(matches!(
            Grid::new(&r, 60.0),
            Err(Error::InvalidRoute { .. })
        ));
        let empty = Route::from_rest(vec![], vec![], vec![]);
        assert!(matches!(Grid::new(&empty, 10.0), Err(Error::Empty { .. })));
    }
}
