//! The reference trajectory a controller tracks, sampled equidistantly in time.

use crate::data::Route;
use crate::model::Model;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// A reference trajectory sampled in time: t_k [s], position x_k [m], speed v^r_k [m/s],
/// acceleration v̇^r_k [m/s²] and road slope α_k [rad, positive uphill].
///
/// The planner's resampler produces it at (about) the control step h; any strictly increasing
/// time grid is accepted and the closed loop interpolates linearly between samples.
/// `vdot` is the planned acceleration, used for the planned energy
/// ([`Reference::planned_energy`]); the closed loop forms its feedforward acceleration by the
/// paper's forward Euler difference of v^r over the control step (section 5.2).
///
/// Failure modes ([`Reference::validate`]): fewer than 2 samples, ragged vectors, non-finite
/// values, non-increasing time, or a value outside its range (0 ≤ v ≤ [`MAX_SPEED`],
/// |v̇| ≤ [`MAX_ACCEL`], |α| ≤ [`MAX_SLOPE`], |x| ≤ [`MAX_POSITION`]) give a typed [`Error`]
/// naming the field and the 1-based sample (row).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Reference {
    /// Time [s], strictly increasing.
    pub t: Vec<f64>,
    /// Position along the route [m].
    pub x: Vec<f64>,
    /// Reference speed v^r [m/s], ≥ 0.
    pub v: Vec<f64>,
    /// Reference acceleration v̇^r [m/s²].
    pub vdot: Vec<f64>,
    /// Road slope α at the reference position [rad].
    pub alpha: Vec<f64>,
}

/// Largest accepted reference speed [m/s].
pub const MAX_SPEED: f64 = 1000.0;
/// Largest accepted |v̇^r| [m/s²] (steps in v^r are allowed: 1000 m/s over 0.1 s).
pub const MAX_ACCEL: f64 = 1e4;
/// Largest accepted |α| [rad].
pub const MAX_SLOPE: f64 = 1.0;
/// Largest accepted |x| [m].
pub const MAX_POSITION: f64 = 1e9;

/// (field, values, min, max, unit, hint) for [`Reference::validate`].
type RangeCheck<'a> = (&'a str, &'a Vec<f64>, f64, f64, &'a str, &'a str);

/// One interpolated reference point (see [`Reference::sample`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePoint {
    /// Position [m].
    pub x: f64,
    /// Speed [m/s].
    pub v: f64,
    /// Acceleration [m/s²].
    pub vdot: f64,
    /// Slope [rad].
    pub alpha: f64,
}

impl Reference {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Duration t_last − t_first [s] (0 when empty).
    pub fn duration(&self) -> f64 {
        match (self.t.first(), self.t.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// Checks lengths, finiteness, strictly increasing time and v ≥ 0.
    pub fn validate(&self) -> Result<()> {
        let n = self.t.len();
        if n == 0 {
            return Err(Error::Empty {
                what: "reference".into(),
            });
        }
        if n < 2 {
            return Err(Error::TooFewRows {
                what: "reference".into(),
                rows: n,
                needed: 2,
            });
        }
        let cols: [(&str, &Vec<f64>); 5] = [
            ("reference.t", &self.t),
            ("reference.x", &self.x),
            ("reference.v", &self.v),
            ("reference.vdot", &self.vdot),
            ("reference.alpha", &self.alpha),
        ];
        for (name, c) in cols {
            if c.len() != n {
                return Err(Error::option(
                    name,
                    format!("has {} values but reference.t has {n}", c.len()),
                ));
            }
        }
        // Time first: a repeated time stamp is the cause, a non-finite derived v̇ the symptom.
        for (k, &tk) in self.t.iter().enumerate() {
            if !tk.is_finite() {
                return Err(Error::NonFinite {
                    row: k + 1,
                    column: "reference.t".into(),
                });
            }
            if k > 0 && tk <= self.t[k - 1] {
                return Err(Error::NonIncreasingTime {
                    row: k + 1,
                    column: "reference.t".into(),
                    value: tk,
                    previous: self.t[k - 1],
                });
            }
        }
        for (name, c) in cols {
            if let Some(i) = c.iter().position(|x| !x.is_finite()) {
                return Err(Error::NonFinite {
                    row: i + 1,
                    column: name.into(),
                });
            }
        }
        let ranges: [RangeCheck; 4] = [
            (
                "reference.v",
                &self.v,
                0.0,
                MAX_SPEED,
                "m/s",
                "a reference speed is ≥ 0 and in m/s, not km/h·1000",
            ),
            (
                "reference.vdot",
                &self.vdot,
                -MAX_ACCEL,
                MAX_ACCEL,
                "m/s²",
                "check the time unit (s)",
            ),
            (
                "reference.alpha",
                &self.alpha,
                -MAX_SLOPE,
                MAX_SLOPE,
                "rad",
                "slope is in radians, not percent or degrees",
            ),
            (
                "reference.x",
                &self.x,
                -MAX_POSITION,
                MAX_POSITION,
                "m",
                "position is in metres",
            ),
        ];
        for (name, c, min, max, unit, hint) in ranges {
            if let Some(i) = c.iter().position(|&x| x < min || x > max) {
                return Err(Error::OutOfRange {
                    row: i + 1,
                    column: name.into(),
                    value: c[i],
                    min,
                    max,
                    unit: unit.into(),
                    hint: hint.into(),
                });
            }
        }
        Ok(())
    }

    /// Builds a reference from a speed profile v(t_k): x by the trapezoid rule from `x0`,
    /// v̇ by the forward difference (v_{k+1} − v_k)/(t_{k+1} − t_k) (the paper's Euler
    /// approximation, section 5.2; the last sample repeats the previous value), and α = α(x)
    /// from `route` (0 when `None`). Errors: `v` and `t` of different length, a non-finite
    /// `x0`, an invalid route, or the validation error of the result ([`Reference::validate`]).
    pub fn from_speed(t: Vec<f64>, v: Vec<f64>, x0: f64, route: Option<&Route>) -> Result<Self> {
        let n = t.len();
        if v.len() != n {
            return Err(Error::option(
                "reference.v",
                format!("has {} values but reference.t has {n}", v.len()),
            ));
        }
        if !x0.is_finite() {
            return Err(Error::option("x0", format!("must be finite, got {x0}")));
        }
        if let Some(r) = route {
            r.validate()?;
        }
        let mut x = Vec::with_capacity(n);
        let mut vdot = vec![0.0; n];
        if n == v.len() {
            let mut p = x0;
            for k in 0..n {
                if k > 0 {
                    p += 0.5 * (v[k] + v[k - 1]) * (t[k] - t[k - 1]);
                }
                x.push(p);
            }
            for k in 0..n.saturating_sub(1) {
                vdot[k] = (v[k + 1] - v[k]) / (t[k + 1] - t[k]);
            }
            if n >= 2 {
                vdot[n - 1] = vdot[n - 2];
            }
        }
        let alpha = x
            .iter()
            .map(|&p| route.map_or(0.0, |r| r.slope_at(p)))
            .collect();
        let r = Reference {
            t,
            x,
            v,
            vdot,
            alpha,
        };
        r.validate()?;
        Ok(r)
    }

    /// Linear interpolation at time `t`, held constant beyond the ends (v̇ = 0 after the end).
    /// `cursor` is a segment index that is advanced monotonically, so a forward sweep costs
    /// O(1) per call; any start value is valid. Call only on a validated reference.
    #[inline]
    pub fn sample(&self, t: f64, cursor: &mut usize) -> ReferencePoint {
        let n = self.t.len();
        let last = n.saturating_sub(1);
        if n == 0 {
            return ReferencePoint {
                x: 0.0,
                v: 0.0,
                vdot: 0.0,
                alpha: 0.0,
            };
        }
        if t >= self.t[last] {
            return ReferencePoint {
                x: self.x[last],
                v: self.v[last],
                vdot: 0.0,
                alpha: self.alpha[last],
            };
        }
        if t <= self.t[0] {
            *cursor = 0;
            return ReferencePoint {
                x: self.x[0],
                v: self.v[0],
                vdot: self.vdot[0],
                alpha: self.alpha[0],
            };
        }
        let mut i = (*cursor).min(last - 1);
        if self.t[i] > t {
            i = self.t.partition_point(|&s| s <= t).saturating_sub(1);
        }
        while i + 1 < last && self.t[i + 1] <= t {
            i += 1;
        }
        *cursor = i;
        let w = (t - self.t[i]) / (self.t[i + 1] - self.t[i]);
        let lerp = |c: &[f64]| c[i] + w * (c[i + 1] - c[i]);
        ReferencePoint {
            x: lerp(&self.x),
            v: lerp(&self.v),
            vdot: self.vdot[i],
            alpha: lerp(&self.alpha),
        }
    }

    /// Planned battery energy [J] of the reference under `model`: the left-rectangle sum
    /// Σ_k P_batt(u^r_k, v^r_k)(t_{k+1} − t_k), with the feedforward u^r_k = π(v^r_k, v̇^r_k, α_k, θ̂)
    /// (paper eq. uref; α_k replaced by 0 when `use_slope` is false) and the exact efficiency
    /// step of [`Model::battery_power`] (paper eq. efficiency). Negative energy is regenerated.
    /// Input limits are not applied. Call on a validated reference.
    pub fn planned_energy(&self, model: &Model, use_slope: bool) -> f64 {
        let n = self
            .t
            .len()
            .min(self.v.len())
            .min(self.vdot.len())
            .min(self.alpha.len());
        let mut e = 0.0;
        for k in 0..n.saturating_sub(1) {
            let a = if use_slope { self.alpha[k] } else { 0.0 };
            let u = model.inverse(self.v[k], self.vdot[k], a);
            e += model.battery_power(u, self.v[k]) * (self.t[k + 1] - self.t[k]);
        }
        e
    }
}

impl From<crate::plan::TimePlan> for Reference {
    /// The planner's equidistant resampling (paper end of section 6.3) as a tracking reference.
    fn from(p: crate::plan::TimePlan) -> Reference {
        Reference {
            t: p.t,
            x: p.x,
            v: p.v,
            vdot: p.vdot,
            alpha: p.alpha,
        }
    }
}

/// Default window [s] of the reference smoothing of [`Reference::from_plan`]: 2 s removes the
/// input spikes of the planner's segment-wise speed steps (see [`Reference::smoothed`]) at a
/// cost of a few metres of position.
pub const DEFAULT_SMOOTHING: f64 = 2.0;

impl Reference {
    /// The reference a closed loop tracks to drive `plan` on `route`: the plan resampled every
    /// `dt` seconds ([`crate::plan::resample`], paper end of section 6.3) and smoothed over
    /// `smoothing` seconds ([`Reference::smoothed`]; `None`: [`DEFAULT_SMOOTHING`], 0: none).
    /// `dt` is normally the controller's step h. Errors: those of both steps (a plan that is
    /// not a speed profile, a route that is not the plan's, dt ≤ 0, a bad window).
    pub fn from_plan(
        plan: &crate::plan::Plan,
        route: &Route,
        model: &Model,
        dt: f64,
        smoothing: Option<f64>,
    ) -> Result<Reference> {
        let r: Reference = crate::plan::resample(plan, route, model, dt)?.into();
        r.smoothed(smoothing.unwrap_or(DEFAULT_SMOOTHING), Some(route))
    }

    /// A smoothed copy for tracking: the speed averaged over a centred window of `window`
    /// seconds (a zero-phase moving average, shrinking at the ends and at the sample nearest
    /// each of the route's stops, so the stops stay at rest), capped at the limit in
    /// force at the sample's position, and x, v̇, α rebuilt by [`Reference::from_speed`] from
    /// the first position. The cap leaves a step only where the average passes a sign above
    /// the lower limit: the planner keeps both segments next to a sign at the lower limit
    /// (see [`crate::plan::Grid`]), so the step is at most v̇_lim·(w/2 − Δx/(2v))²/(2w) — under
    /// 0.1 m/s for w = 2 s and Δx ≥ 10 m.
    ///
    /// The planner's segment speeds change in steps from segment to segment; a feedforward
    /// that inverts the model (and its input lag) turns those steps into input spikes that
    /// saturate. A window of 1–3 s removes them at a cost of a few metres of position.
    /// `window ≤ 0` returns the reference unchanged. Errors: a non-finite window, an invalid
    /// route, or an invalid result (see [`Reference::validate`]).
    pub fn smoothed(&self, window: f64, route: Option<&Route>) -> Result<Reference> {
        if !window.is_finite() {
            return Err(Error::option(
                "smoothing",
                format!("must be finite, got {window}"),
            ));
        }
        if let Some(r) = route {
            r.validate()?;
        }
        let n = self.t.len();
        if window <= 0.0 || n < 3 {
            return Ok(self.clone());
        }
        let dt = (self.t[n - 1] - self.t[0]) / (n - 1) as f64;
        let half = ((0.5 * window / dt).round() as usize).max(1);
        let mut prefix = vec![0.0; n + 1];
        for k in 0..n {
            prefix[k + 1] = prefix[k] + self.v[k];
        }
        // Barriers the window never crosses: the ends and, at each route stop, the sample
        // nearest to it (where the reference is at rest), so the stops keep their speed 0.
        let mut barriers: Vec<usize> = vec![0];
        if let Some(r) = route {
            for stop in r.stops.iter().map(|s| s.x) {
                let i = self.x.partition_point(|&x| x < stop).min(n - 1);
                let j = if i > 0 && (self.x[i - 1] - stop).abs() <= (self.x[i] - stop).abs() {
                    i - 1
                } else {
                    i
                };
                barriers.push(j);
            }
        }
        barriers.push(n - 1); // increasing: the stops are, and x is monotone
        let mut v = Vec::with_capacity(n);
        let mut b = 0;
        for k in 0..n {
            while b + 1 < barriers.len() && barriers[b + 1] <= k {
                b += 1;
            }
            let (lo, hi) = (
                barriers[b],
                barriers[(b + 1).min(barriers.len() - 1)].max(k),
            );
            // Shrink the window symmetrically at the barriers so they keep their speeds.
            let h = half.min(k - lo).min(hi - k);
            let (a, b) = (k - h, k + h + 1);
            let mut s = (prefix[b] - prefix[a]) / (b - a) as f64;
            if let Some(r) = route {
                s = s.min(r.limit_at(self.x[k].clamp(0.0, r.length())));
            }
            v.push(s.max(0.0));
        }
        Reference::from_speed(self.t.clone(), v, self.x[0], route)
    }
}

#[cfg(test)]
mod smoothing_tests {
    use super::*;

    #[test]
    fn smoothing_removes_steps_and_keeps_the_limits() {
        // Speed in steps of 1 m/s every 2 s, on a route whose limit drops from 20 to 12 m/s.
        let route = crate::presets::route_from_signs(
            2000.0,
            &[(0.0, 20.0 * 3.6), (600.0, 12.0 * 3.6)],
            |_| 0.0,
            10.0,
        );
        let t: Vec<f64> = (0..600).map(|k| k as f64 * 0.1).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|&t| {
                if t < 25.0 {
                    (t / 2.0).floor().min(19.0)
                } else {
                    11.0
                }
            })
            .collect();
        let r = Reference::from_speed(t, v, 0.0, Some(&route)).unwrap();
        let s = r.smoothed(2.0, Some(&route)).unwrap();
        let peak = |x: &Reference| x.vdot.iter().map(|a| a.abs()).fold(0.0, f64::max);
        assert!(peak(&r) > 9.0, "the steps are sharp: {}", peak(&r));
        assert!(peak(&s) < 1.0, "smoothed peak {}", peak(&s));
        for k in 0..s.len() {
            assert!(s.v[k] <= route.limit_at(s.x[k]) + 1e-9, "sample {k}");
        }
        let dx = (s.x[s.len() - 1] - r.x[r.len() - 1]).abs();
        assert!(dx < 10.0, "end position moved {dx} m");
        assert_eq!(r.smoothed(0.0, None).unwrap(), r);
        assert!(r.smoothed(f64::NAN, None).is_err());
    }

    #[test]
    fn smoothing_keeps_a_stop_at_rest() {
        // v = |t − 10| for t in [0, 20]: 0 at t = 10 s, x = 50 m; the route stops there.
        let mut route = crate::presets::route_from_signs(200.0, &[(0.0, 72.0)], |_| 0.0, 10.0);
        let t: Vec<f64> = (0..=200).map(|k| k as f64 * 0.1).collect();
        let v: Vec<f64> = t.iter().map(|&t| (t - 10.0).abs()).collect();
        let r = Reference::from_speed(t, v, 0.0, Some(&route)).unwrap();
        let near_stop = |s: &Reference| {
            s.x.iter()
                .zip(&s.v)
                .filter(|(x, _)| (**x - 50.0).abs() < 1.0)
                .map(|(_, v)| *v)
                .fold(f64::INFINITY, f64::min)
        };
        // without the stop the 2 s average lifts the minimum to about 0.5 m/s ...
        assert!(near_stop(&r.smoothed(2.0, Some(&route)).unwrap()) > 0.3);
        // ... with it the window ends at the stop, which stays at rest
        route.stops = vec![crate::data::Stop::at(50.0)];
        let s = r.smoothed(2.0, Some(&route)).unwrap();
        assert!(near_stop(&s) < 1e-9, "{}", near_stop(&s));
    }
}
