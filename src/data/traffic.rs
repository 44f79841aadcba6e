//! What a route carries besides its limits and slope: stops with dwell and timetable, and
//! traffic signals with fixed timing.
//!
//! Times are seconds after departure (t = 0 at x = 0). A stop is held for `dwell` seconds:
//! the vehicle arrives at `x` at t_a, stands still until t_a + dwell and leaves. A signal
//! with cycle c, first green start g and green duration d is green on
//! [g + k c, g + k c + d] for every integer k (negative k too: a signal whose first listed
//! green starts at 111 s is also green just after departure when its previous green still
//! runs), red otherwise; a yellow phase counts as red.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A stop: the vehicle comes to rest at `x`, stands `dwell` seconds, and optionally obeys a
/// timetable (`arriveAfter` ≤ arrival, departure = arrival + dwell ≤ `departBy`).
///
/// Read from JSON as a plain number (a stop without dwell or timetable, the older form) or as
/// `{x, dwell?, arriveAfter?, departBy?}`; written back as a number when it has neither.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Position [m], strictly inside the route.
    pub x: f64,
    /// Dwell [s] (≥ 0; default 0).
    pub dwell: f64,
    /// Earliest arrival [s] (timetable), if any.
    pub arrive_after: Option<f64>,
    /// Latest departure [s] (timetable), if any.
    pub depart_by: Option<f64>,
}

impl Stop {
    /// A stop at `x` with no dwell and no timetable.
    pub fn at(x: f64) -> Stop {
        Stop {
            x,
            dwell: 0.0,
            arrive_after: None,
            depart_by: None,
        }
    }

    /// Whether the stop is a plain position (no dwell, no timetable).
    pub fn is_plain(&self) -> bool {
        self.dwell == 0.0 && self.arrive_after.is_none() && self.depart_by.is_none()
    }
}

#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct StopObject {
    x: f64,
    #[serde(default)]
    dwell: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    arrive_after: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    depart_by: Option<f64>,
}

impl<'de> Deserialize<'de> for Stop {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Stop, D::Error> {
        // A number or an object; read a value first so that a bad object's error says why.
        let v = serde_json::Value::deserialize(d)?;
        if let Some(x) = v.as_f64() {
            return Ok(Stop::at(x));
        }
        if !v.is_object() {
            return Err(serde::de::Error::custom(format!(
                "a stop is a position [m] or {{x, dwell?, arriveAfter?, departBy?}}, got {v}"
            )));
        }
        serde_json::from_value::<StopObject>(v)
            .map(|o| Stop {
                x: o.x,
                dwell: o.dwell,
                arrive_after: o.arrive_after,
                depart_by: o.depart_by,
            })
            .map_err(|e| serde::de::Error::custom(format!("stop: {e}")))
    }
}

impl Serialize for Stop {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        if self.is_plain() {
            return s.serialize_f64(self.x);
        }
        StopObject {
            x: self.x,
            dwell: self.dwell,
            arrive_after: self.arrive_after,
            depart_by: self.depart_by,
        }
        .serialize(s)
    }
}

/// A traffic signal with fixed timing at position `x`: green on
/// [greenStart + k·cycle, greenStart + k·cycle + greenDuration] for every integer k.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Signal {
    /// Position [m] of the stop line, strictly inside the route.
    pub x: f64,
    /// Cycle length [s] (> 0).
    pub cycle: f64,
    /// Start [s] of a green phase (any one; the timing repeats every cycle).
    pub green_start: f64,
    /// Green duration [s] (0 < greenDuration ≤ cycle; = cycle: always green).
    pub green_duration: f64,
}

impl Signal {
    /// The green phase [start, end] [s] with index k (k = 0 starts at `greenStart`).
    pub fn green(&self, k: i64) -> (f64, f64) {
        let s = self.green_start + k as f64 * self.cycle;
        (s, s + self.green_duration)
    }

    /// Index of the last green phase starting at or before `t`.
    pub fn phase_index(&self, t: f64) -> i64 {
        ((t - self.green_start) / self.cycle).floor() as i64
    }

    /// Whether the signal is green at time `t` [s] (the ends of a green count as green).
    pub fn is_green(&self, t: f64) -> bool {
        let (s, e) = self.green(self.phase_index(t));
        t >= s && t <= e
    }

    /// The start of the first green at or after `t` (t itself when green).
    pub fn next_green(&self, t: f64) -> f64 {
        if self.is_green(t) {
            t
        } else {
            self.green(self.phase_index(t) + 1).0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stops_read_as_numbers_or_objects_and_write_back_the_same_way() {
        let s: Vec<Stop> = serde_json::from_str(r#"[40, {"x": 50, "dwell": 20}]"#).unwrap();
        assert_eq!(s[0], Stop::at(40.0));
        assert_eq!(s[1].dwell, 20.0);
        let back = serde_json::to_string(&s).unwrap();
        assert_eq!(back, r#"[40.0,{"x":50.0,"dwell":20.0}]"#);
        let e = serde_json::from_str::<Vec<Stop>>(r#"[{"x": 5, "dwel": 2}]"#).unwrap_err();
        assert!(e.to_string().contains("dwel"), "{e}");
        let e = serde_json::from_str::<Vec<Stop>>(r#"["5"]"#).unwrap_err();
        assert!(e.to_string().contains("a stop is a position"), "{e}");
    }

    #[test]
    fn signal_phases_repeat_in_both_directions() {
        // the bus data's first signal: first green at 111 s for 45 s, red 95 s
        let s = Signal {
            x: 52.0,
            cycle: 140.0,
            green_start: 111.0,
            green_duration: 45.0,
        };
        assert!(s.is_green(0.0) && s.is_green(16.0) && !s.is_green(16.5));
        assert!(!s.is_green(110.9) && s.is_green(111.0) && s.is_green(156.0));
        assert_eq!(s.next_green(20.0), 111.0);
        assert_eq!(s.next_green(200.0), 251.0);
        assert_eq!(s.next_green(120.0), 120.0);
    }
}
