//! A recorded trip as a route ([`trip_from_log`]): the distance driven (∫v dt), the slope the log
//! carries along it, where the vehicle came to rest, speed-limit segments that enclose the
//! recorded speed, and the battery energy the trip took, so that a plan over the same route and
//! time can be set beside the recorded drive.

use super::{Log, STANDSTILL_SPEED, STOP_GAP};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Options of [`trip_from_log`] (all optional; defaults on each field).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct TripOptions {
    /// Length [m] of the speed-limit segments (default 250 m; neighbours with equal limits merge).
    pub segment_length: f64,
    /// Limits are the segment's highest recorded speed rounded up to this step [km/h] (default 10).
    pub limit_step_kmh: f64,
    /// Least limit [km/h] (default 20).
    pub min_limit_kmh: f64,
    /// Spacing [m] of the slope points (default 25 m).
    pub slope_spacing: f64,
    /// Plan a stop wherever the vehicle stood still inside the trip (default true).
    pub stops: bool,
    /// Shortest standstill [s] that counts as a stop (default 2 s).
    pub min_stop_time: f64,
    /// Stops closer than this [m] to the previous one or to either end are dropped (default 20 m).
    pub min_stop_gap: f64,
}

impl Default for TripOptions {
    fn default() -> Self {
        TripOptions {
            segment_length: 250.0,
            limit_step_kmh: 10.0,
            min_limit_kmh: 20.0,
            slope_spacing: 25.0,
            stops: true,
            min_stop_time: 2.0,
            min_stop_gap: 20.0,
        }
    }
}

/// A speed-limit segment of a trip's route.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct TripSegment {
    /// Start [m].
    pub from: f64,
    /// End [m].
    pub to: f64,
    /// Limit [km/h].
    pub limit_kmh: f64,
}

/// The result of [`trip_from_log`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Trip {
    /// Speed-limit segments, contiguous from 0 to `distance`.
    pub segments: Vec<TripSegment>,
    /// Slope points (x [m], α [rad]); empty when the log has no slope.
    pub slope: Vec<(f64, f64)>,
    /// Positions [m] where the vehicle came to rest inside the trip.
    pub stops: Vec<f64>,
    /// Distance driven ∫v dt [m].
    pub distance: f64,
    /// Recorded duration [s].
    pub duration: f64,
    /// Time at rest [s] (v < the reader's standstill speed), at the ends and at the stops.
    pub dwell_time: f64,
    /// Recorded time in motion [s] = duration − dwell: the final time of a plan over the trip
    /// (a plan does not include dwell time).
    pub moving_time: f64,
    /// Recorded battery energy ∫P dt [J] over the whole log; `None` without a power column.
    pub recorded_energy: Option<f64>,
    /// Recorded battery energy [J] while moving (the part a plan over the trip replaces).
    pub recorded_moving_energy: Option<f64>,
    /// Position [m] at every sample, for drawing the recorded speed against position.
    pub observed_x: Vec<f64>,
    /// Recorded speed [m/s] at every sample.
    pub observed_v: Vec<f64>,
}

/// Builds the route of the trip a log recorded (see [`Trip`]). Errors: fewer than 2 samples
/// (`TooFewRows`), a trip shorter than 10 m (`InvalidRoute`), options that are not positive
/// (`InvalidOption`).
pub fn trip_from_log(log: &Log, o: &TripOptions) -> Result<Trip> {
    for (name, v) in [
        ("segmentLength", o.segment_length),
        ("limitStepKmh", o.limit_step_kmh),
        ("minLimitKmh", o.min_limit_kmh),
        ("slopeSpacing", o.slope_spacing),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::option(
                name,
                format!("must be a number > 0, got {v}"),
            ));
        }
    }
    let n = log.len();
    if n < 2 {
        return Err(Error::TooFewRows {
            what: "the log".into(),
            rows: n,
            needed: 2,
        });
    }
    let (t, v) = (&log.t, &log.v);
    let mut x = vec![0.0; n];
    let (mut dwell, mut e_all, mut e_moving) = (0.0, 0.0, 0.0);
    for k in 1..n {
        let dt = t[k] - t[k - 1];
        x[k] = x[k - 1] + 0.5 * (v[k] + v[k - 1]) * dt;
        let resting = v[k] < STANDSTILL_SPEED && v[k - 1] < STANDSTILL_SPEED;
        if resting {
            dwell += dt;
        }
        if let Some(p) = &log.power {
            let e = 0.5 * (p[k] + p[k - 1]) * dt;
            e_all += e;
            if !resting {
                e_moving += e;
            }
        }
    }
    let distance = x[n - 1];
    if distance < 10.0 {
        return Err(Error::InvalidRoute {
            index: 0,
            message: format!("the log drives {distance:.1} m: too short to plan a route on"),
        });
    }
    let duration = t[n - 1] - t[0];

    // Limits: the highest recorded speed in each segment, rounded up.
    let count = (distance / o.segment_length).ceil().max(1.0) as usize;
    let mut top = vec![0.0_f64; count];
    for k in 0..n {
        let i = ((x[k] / distance * count as f64) as usize).min(count - 1);
        top[i] = top[i].max(v[k]);
    }
    let mut segments: Vec<TripSegment> = Vec::new();
    for (i, &vm) in top.iter().enumerate() {
        let kmh = ((vm * 3.6 / o.limit_step_kmh).ceil() * o.limit_step_kmh).max(o.min_limit_kmh);
        let (from, to) = (
            distance * i as f64 / count as f64,
            distance * (i + 1) as f64 / count as f64,
        );
        match segments.last_mut() {
            Some(s) if s.limit_kmh == kmh => s.to = to,
            _ => segments.push(TripSegment {
                from,
                to,
                limit_kmh: kmh,
            }),
        }
    }
    if let Some(s) = segments.last_mut() {
        s.to = distance;
    }

    // Slope: the log's slope averaged over bins of `slope_spacing`, at the bins' centres.
    let mut slope = Vec::new();
    if let Some(a) = &log.alpha {
        let bins = (distance / o.slope_spacing).ceil().max(1.0) as usize;
        let mut sum = vec![(0.0, 0usize); bins];
        for k in 0..n {
            let i = ((x[k] / o.slope_spacing) as usize).min(bins - 1);
            sum[i].0 += a[k];
            sum[i].1 += 1;
        }
        let mut last = 0.0;
        for (i, &(s, c)) in sum.iter().enumerate() {
            let xc = ((i as f64 + 0.5) * o.slope_spacing).min(distance);
            if c > 0 {
                last = s / c as f64;
            }
            if slope.last().is_none_or(|p: &(f64, f64)| xc > p.0) {
                slope.push((xc, last));
            }
        }
    }

    // Stops: standstill episodes of at least `min_stop_time` inside the trip.
    let mut stops: Vec<f64> = Vec::new();
    if o.stops {
        let mut k = 0;
        while k < n {
            if v[k] >= STANDSTILL_SPEED {
                k += 1;
                continue;
            }
            let start = k;
            while k < n && v[k] < STANDSTILL_SPEED {
                k += 1;
            }
            let end = k - 1;
            let p = x[start];
            let gap = o.min_stop_gap.max(STOP_GAP);
            let inside = p > gap && p < distance - gap;
            let apart = stops.last().is_none_or(|&q| p - q > gap);
            if t[end] - t[start] >= o.min_stop_time && inside && apart {
                stops.push(p);
            }
        }
    }

    let power = log.power.is_some();
    Ok(Trip {
        segments,
        slope,
        stops,
        distance,
        duration,
        dwell_time: dwell,
        moving_time: duration - dwell,
        recorded_energy: power.then_some(e_all),
        recorded_moving_energy: power.then_some(e_moving),
        observed_x: x,
        observed_v: v.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::InputKind;

    /// 0 → 10 m/s, cruise, stop 10 s, cruise, stop at the end; 1 kW while moving, 0.5 kW at rest.
    fn log() -> Log {
        let mut t = Vec::new();
        let mut v = Vec::new();
        for k in 0..=400 {
            let tk = k as f64 * 0.5;
            let vk = if (100.0..110.0).contains(&tk) || !(1.0..=199.0).contains(&tk) {
                0.0
            } else {
                10.0
            };
            t.push(tk);
            v.push(vk);
        }
        let power = v
            .iter()
            .map(|&s| if s > 0.0 { 1000.0 } else { 500.0 })
            .collect();
        let alpha = (0..t.len())
            .map(|k| if k < 200 { 0.01 } else { -0.02 })
            .collect();
        Log {
            u: vec![0.0; t.len()],
            alpha: Some(alpha),
            power: Some(power),
            input: InputKind::Power,
            warnings: vec![],
            t,
            v,
        }
    }

    #[test]
    fn distance_stops_energy_and_limits_of_a_trip() {
        let trip = trip_from_log(&log(), &TripOptions::default()).unwrap();
        // 10 m/s for 198 s less the 10 s stop, plus the half-steps of the four speed edges.
        assert!((trip.distance - 1880.0).abs() < 10.0, "{}", trip.distance);
        assert_eq!(trip.stops.len(), 1);
        assert!((trip.stops[0] - 990.0).abs() < 10.0, "{:?}", trip.stops);
        assert!((trip.dwell_time - 11.0).abs() < 1.5, "{}", trip.dwell_time);
        assert!((trip.moving_time + trip.dwell_time - 200.0).abs() < 1e-9);
        // 36 km/h recorded → 40 km/h limits, merged into one segment over the whole trip.
        assert_eq!(trip.segments.len(), 1);
        assert_eq!(trip.segments[0].limit_kmh, 40.0);
        assert_eq!(trip.segments[0].to, trip.distance);
        let e = trip.recorded_energy.unwrap();
        let em = trip.recorded_moving_energy.unwrap();
        assert!(
            em < e && e > 1000.0 * 180.0 && e < 1000.0 * 200.0,
            "{e} {em}"
        );
        // Slope points follow the log: uphill first, downhill later.
        assert!(trip.slope.first().unwrap().1 > 0.0 && trip.slope.last().unwrap().1 < 0.0);
        assert!(trip.slope.windows(2).all(|w| w[1].0 > w[0].0));
        assert_eq!(trip.observed_x.len(), 401);
    }

    #[test]
    fn no_power_no_energy_and_bad_options_are_named() {
        let mut l = log();
        l.power = None;
        l.alpha = None;
        let trip = trip_from_log(
            &l,
            &TripOptions {
                stops: false,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(trip.recorded_energy, None);
        assert!(trip.slope.is_empty() && trip.stops.is_empty());
        let bad = TripOptions {
            segment_length: 0.0,
            ..Default::default()
        };
        let e = trip_from_log(&l, &bad).unwrap_err().to_string();
        assert!(e.contains("segmentLength"), "{e}");
    }
}
