//! A route: speed limits and slope along position.

use super::{Signal, Stop};
use serde::{de::IgnoredAny, Deserialize, Serialize};

/// A route in SI units.
///
/// Read from JS or JSON it also accepts, and drops, the drawing fields that
/// [`crate::data::ImportedRoute`] adds (`format`, `lat`, `lon`, `elevation`, `warnings`,
/// `track`), so that an imported route can be planned as it is; any other unknown field is
/// an error.
///
/// `x` are strictly increasing positions [m] starting at 0. `speed_limit[i]` [m/s] applies from
/// its sign at `x[i]` up to `x[i+1]` (piecewise constant, the last value applying at the end);
/// `slope[i]` [rad, positive uphill] is the slope at `x[i]`, linearly interpolated between points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, from = "RouteWire")]
pub struct Route {
    /// Positions [m], strictly increasing, first 0.
    pub x: Vec<f64>,
    /// Speed limit from each position on [m/s], > 0.
    pub speed_limit: Vec<f64>,
    /// Slope at each position [rad].
    pub slope: Vec<f64>,
    /// Speed at x = 0 [m/s] (default 0: start at rest).
    #[serde(default)]
    pub start_speed: f64,
    /// Speed at the end [m/s] (default 0: stop at the end).
    #[serde(default)]
    pub end_speed: f64,
    /// Stops strictly inside the route where the vehicle must come to rest (bus stops, stop
    /// signs), increasing in x; each becomes a grid node with speed 0 (default none). A stop's
    /// dwell is part of the final time; its timetable is a time window ([`Stop`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stops: Vec<Stop>,
    /// Traffic signals with fixed timing, increasing in x (default none): a plan crosses each
    /// inside a green phase ([`Signal`], [`crate::plan::plan_speed`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub signals: Vec<Signal>,
    /// Time windows: positions [m] the plan must pass within [earliest, latest] seconds after
    /// departure (default none). Each becomes a grid node; a window outside the route, with
    /// latest < earliest or that no plan can meet is a plan status `infeasible` with the
    /// reason (see [`crate::plan::plan_speed`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub time_windows: Vec<TimeWindow>,
}

/// A time window at a position of a route: the time t(x) at which the vehicle passes `x` obeys
/// `earliest ≤ t(x) ≤ latest` (either bound may be absent).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct TimeWindow {
    /// Position [m].
    pub x: f64,
    /// Earliest passing time [s] (none: no lower bound).
    #[serde(default)]
    pub earliest: Option<f64>,
    /// Latest passing time [s] (none: no upper bound).
    #[serde(default)]
    pub latest: Option<f64>,
}

/// The serde form of [`Route`]: its fields plus the drawing fields of an imported route, which
/// are type-checked where they are numbers and otherwise ignored. Keep in step with `Route`.
#[derive(Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct RouteWire {
    x: Vec<f64>,
    speed_limit: Vec<f64>,
    slope: Vec<f64>,
    #[serde(default)]
    start_speed: f64,
    #[serde(default)]
    end_speed: f64,
    #[serde(default)]
    stops: Vec<Stop>,
    #[serde(default)]
    signals: Vec<Signal>,
    #[serde(default)]
    time_windows: Vec<TimeWindow>,
    #[serde(default, rename = "lat")]
    _lat: Option<Vec<f64>>,
    #[serde(default, rename = "lon")]
    _lon: Option<Vec<f64>>,
    #[serde(default, rename = "elevation")]
    _elevation: Option<Vec<f64>>,
    #[serde(default, rename = "format")]
    _format: Option<IgnoredAny>,
    #[serde(default, rename = "warnings")]
    _warnings: Option<IgnoredAny>,
    #[serde(default, rename = "track")]
    _track: Option<IgnoredAny>,
}

impl From<RouteWire> for Route {
    fn from(w: RouteWire) -> Route {
        Route {
            x: w.x,
            speed_limit: w.speed_limit,
            slope: w.slope,
            start_speed: w.start_speed,
            end_speed: w.end_speed,
            stops: w.stops,
            signals: w.signals,
            time_windows: w.time_windows,
        }
    }
}

impl Route {
    /// A route driven from rest to rest with no stops, signals or time windows: limits and
    /// slopes per point of `x` (not validated; see [`Route::validate`]).
    pub fn from_rest(x: Vec<f64>, speed_limit: Vec<f64>, slope: Vec<f64>) -> Route {
        Route {
            x,
            speed_limit,
            slope,
            start_speed: 0.0,
            end_speed: 0.0,
            stops: Vec::new(),
            signals: Vec::new(),
            time_windows: Vec::new(),
        }
    }

    /// Route length [m].
    pub fn length(&self) -> f64 {
        self.x.last().copied().unwrap_or(0.0)
    }

    /// Positions [m] of the stops.
    pub fn stop_positions(&self) -> Vec<f64> {
        self.stops.iter().map(|s| s.x).collect()
    }

    /// Whether the route needs the traffic layer of the planner: signals, or stops with dwell
    /// or a timetable.
    pub fn has_traffic(&self) -> bool {
        !self.signals.is_empty() || self.stops.iter().any(|s| !s.is_plain())
    }

    /// Index of the last route point at or before position `p` (0 before the start).
    fn segment(&self, p: f64) -> usize {
        match self.x.partition_point(|&xi| xi <= p) {
            0 => 0,
            i => i - 1,
        }
    }

    /// Speed limit in force at position `p` [m/s] (the sign at `x[i]` applies from `x[i]` on).
    pub fn limit_at(&self, p: f64) -> f64 {
        self.speed_limit[self.segment(p)]
    }

    /// Lowest speed limit on the closed interval [a, b] [m/s].
    pub fn min_limit_on(&self, a: f64, b: f64) -> f64 {
        let (i, j) = (self.segment(a), self.segment(b));
        self.speed_limit[i..=j]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// Slope at position `p` [rad], linear between points, constant beyond the ends.
    pub fn slope_at(&self, p: f64) -> f64 {
        let i = self.segment(p);
        if i + 1 >= self.x.len() || p <= self.x[0] {
            return self.slope[i];
        }
        let w = (p - self.x[i]) / (self.x[i + 1] - self.x[i]);
        self.slope[i] + w * (self.slope[i + 1] - self.slope[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limit_applies_from_its_sign_and_slope_interpolates() {
        let r = Route::from_rest(
            vec![0.0, 100.0, 200.0],
            vec![10.0, 5.0, 5.0],
            vec![0.0, 0.02, 0.0],
        );
        assert_eq!(r.limit_at(99.9), 10.0);
        assert_eq!(r.limit_at(100.0), 5.0);
        assert_eq!(r.min_limit_on(50.0, 100.0), 5.0);
        assert!((r.slope_at(50.0) - 0.01).abs() < 1e-15);
        assert_eq!(r.slope_at(500.0), 0.0);
    }
}
