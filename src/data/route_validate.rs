//! [`Route::validate`]: the invariants every planner relies on.

use super::Route;
use crate::{Error, Result};

/// Largest |slope| [rad] accepted (≈ 27 °, 55 % grade): anything steeper is a unit mistake.
pub const MAX_SLOPE: f64 = 0.5;

/// Closest distance [m] between two stops, and between a stop and either route end.
pub const STOP_GAP: f64 = 1e-3;

impl Route {
    /// Checks the route: at least 2 points; `x`, `speedLimit`, `slope` of equal length; x
    /// finite, starting at 0 and strictly increasing; limits finite and > 0; |slope| < 0.5 rad;
    /// 0 ≤ startSpeed ≤ first limit and 0 ≤ endSpeed ≤ the limit in force at the end (the
    /// lower of the last segment's limit and the last point's; all speeds in m/s); stops
    /// increasing, inside the route ([`Route::check_stops`]). The one route check: the reader,
    /// the planners, the reference smoothing and the closed loop all use it.
    ///
    /// Errors: no points → `Empty`; a bad point or length mismatch → `InvalidRoute{index}`
    /// (0-based point); a slope beyond ±0.5 rad → `OutOfRange` (row = index + 1, column
    /// `slope`); a start or end speed out of range → `OutOfRange` (row 0, column `startSpeed` /
    /// `endSpeed`).
    pub fn validate(&self) -> Result<()> {
        let n = self.x.len();
        if n == 0 {
            return Err(Error::Empty {
                what: "route".into(),
            });
        }
        let bad = |index: usize, message: String| Err(Error::InvalidRoute { index, message });
        for (name, len) in [
            ("speedLimit", self.speed_limit.len()),
            ("slope", self.slope.len()),
        ] {
            if len != n {
                return bad(
                    len.min(n),
                    format!("`{name}` has {len} values but `x` has {n}"),
                );
            }
        }
        if n < 2 {
            return bad(0, "a route needs at least 2 points (start and end)".into());
        }
        for i in 0..n {
            let (x, lim, a) = (self.x[i], self.speed_limit[i], self.slope[i]);
            if !x.is_finite() {
                return bad(i, format!("position {x} is not finite"));
            }
            if i == 0 && x != 0.0 {
                return bad(
                    0,
                    format!("the route starts at x = {x} m; positions must start at 0"),
                );
            }
            if i > 0 && x <= self.x[i - 1] {
                return bad(
                    i,
                    format!(
                        "position {x} m is not after the previous point's {} m; positions must strictly increase",
                        self.x[i - 1]
                    ),
                );
            }
            if !(lim.is_finite() && lim > 0.0) {
                return bad(i, format!("speed limit {lim} m/s must be finite and > 0"));
            }
            if !a.is_finite() {
                return bad(i, format!("slope {a} is not finite"));
            }
            if a.abs() >= MAX_SLOPE {
                return Err(Error::OutOfRange {
                    row: i + 1,
                    column: "slope".into(),
                    value: a,
                    min: -MAX_SLOPE,
                    max: MAX_SLOPE,
                    unit: "rad".into(),
                    hint: "is the slope in percent or degrees? set slopeUnit".into(),
                });
            }
        }
        for (field, speed, limit) in [
            ("startSpeed", self.start_speed, self.speed_limit[0]),
            (
                "endSpeed",
                self.end_speed,
                self.speed_limit[n - 1].min(self.speed_limit[n - 2]),
            ),
        ] {
            if !(speed.is_finite() && (0.0..=limit).contains(&speed)) {
                return Err(Error::OutOfRange {
                    row: 0,
                    column: field.into(),
                    value: speed,
                    min: 0.0,
                    max: limit,
                    unit: "m/s".into(),
                    hint: format!("`{field}` must lie between 0 and the speed limit there"),
                });
            }
        }
        self.check_stops()
    }

    /// Checks `stops` (each finite, at least [`STOP_GAP`] inside the route and after the
    /// previous stop; dwell finite ≥ 0; timetable times finite), `signals` (inside the route,
    /// cycle > 0, 0 < greenDuration ≤ cycle, greenStart finite) and the time windows (finite).
    /// Error: `InvalidRoute` at the route point before the element, naming it (0-based index
    /// in its list). A timetable that cannot be kept is not an error but a plan status.
    pub(crate) fn check_stops(&self) -> Result<()> {
        let n = self.x.len();
        let length = self.length();
        let point = |p: f64| {
            self.x
                .partition_point(|&xi| xi <= p)
                .saturating_sub(1)
                .min(n.saturating_sub(1))
        };
        let finite = |v: Option<f64>| v.is_none_or(f64::is_finite);
        for (i, s) in self.stops.iter().enumerate() {
            let p = s.x;
            let prev = if i > 0 { self.stops[i - 1].x } else { 0.0 };
            if !(p.is_finite() && p >= prev + STOP_GAP && p <= length - STOP_GAP) {
                return Err(Error::InvalidRoute {
                    index: point(p),
                    message: format!(
                        "stop {i} at x = {p} m must lie inside (0, {length}) m and after the \
                         previous stop, by 1 mm at least"
                    ),
                });
            }
            if !(s.dwell.is_finite() && s.dwell >= 0.0) {
                return Err(Error::InvalidRoute {
                    index: point(p),
                    message: format!(
                        "stop {i} at x = {p} m: dwell {} s must be a finite number ≥ 0",
                        s.dwell
                    ),
                });
            }
            if !(finite(s.arrive_after) && finite(s.depart_by)) {
                return Err(Error::InvalidRoute {
                    index: point(p),
                    message: format!(
                        "stop {i} at x = {p} m: arriveAfter and departBy must be finite \
                         numbers [s] (or absent)"
                    ),
                });
            }
        }
        for (i, g) in self.signals.iter().enumerate() {
            let fail = |what: String| {
                Err(Error::InvalidRoute {
                    index: point(g.x),
                    message: format!("signal {i} at x = {} m: {what}", g.x),
                })
            };
            if !(g.x.is_finite() && g.x > 0.0 && g.x < length) {
                return fail(format!("must lie inside the route (0, {length}) m"));
            }
            if !(g.cycle.is_finite() && g.cycle > 0.0) {
                return fail(format!("cycle {} s must be a finite number > 0", g.cycle));
            }
            if !(g.green_duration.is_finite()
                && g.green_duration > 0.0
                && g.green_duration <= g.cycle)
            {
                return fail(format!(
                    "greenDuration {} s must be > 0 and at most the cycle ({} s)",
                    g.green_duration, g.cycle
                ));
            }
            if !(g.green_start.is_finite() && g.green_start.abs() <= 1e9) {
                return fail(format!(
                    "greenStart {} s must be a finite number of seconds",
                    g.green_start
                ));
            }
        }
        for (i, w) in self.time_windows.iter().enumerate() {
            if !(w.x.is_finite() && finite(w.earliest) && finite(w.latest)) {
                return Err(Error::InvalidRoute {
                    index: self.x.partition_point(|&xi| xi <= w.x).saturating_sub(1),
                    message: format!(
                        "time window {i}: x, earliest and latest must be finite numbers \
                         (or null for an absent bound)"
                    ),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn built_in_case_routes_validate() {
        crate::presets::case_a_route().validate().unwrap();
        crate::presets::case_b_route().validate().unwrap();
    }
}
