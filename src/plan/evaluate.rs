//! An independent checker: recomputes speeds, accelerations, inputs, power, energy and every
//! constraint of a plan from its (x, t) table and the route, without the optimiser's
//! bookkeeping.
//!
//! With h_k = t_{k+1} − t_k and the conventions of [`super::discretise`]:
//! v_k = Δx_k/h_k, v̇_k = (v_{k+1} − v_k)/h_k (v_N := end speed), v̇_start = (v_0 − v_start)/h_0,
//! u_k = π(v_k, v̇_k, α((x_k + x_{k+1})/2)), P_k = P_mech(u_k, v_k), battery power
//! η(P_k) P_k with the exact efficiency step. Energy [J]: E = Σ_k η(W_k) W_k + η(W_s) W_s with
//! the segment work W_k = P_mech(u⁰_k, v_k) h_k + P_mech(u_k − u⁰_k, v_k) (v̄_k / v_k) h_k,
//! u⁰_k = π(v_k, 0, α_k) the coasting input and v̄_k = (v_k + v_{k+1})/2, and the start
//! work W_s = P_mech(u_s − u⁰_0, v_0) ((v_start + v_0)/2 / v_0) h_0: resistance work at the
//! segment speed, inertial work at the transition's mean speed, so kinetic energy telescopes
//! exactly (½ m Σ (v_{k+1}² − v_k²) for a force model). At a route stop x_s (a node) the
//! speed is 0: v_{s} := 0 in the segment before it, and the segment after it has a start
//! transition from rest like the first, with its own start work. The segment speed
//! limit is the least route limit on [x_k, x_{k+1}]. Violations are relative to each limit:
//! (v_k − v_lim)/v_lim, (|v̇| − v̇_lim)/v̇_lim, (u − u_max)/max(|u_min|, |u_max|), likewise for
//! power, and (Σh − T_f)/T_f. Failure modes: x and t of different lengths or fewer than 3
//! nodes ([`Error::TooFewRows`]), t not strictly increasing ([`Error::NonIncreasingTime`]),
//! a route stop that is not a node of x ([`Error::InvalidRoute`]).

use super::grid::stop_nodes;
use super::Limits;
use crate::data::Route;
use crate::model::Model;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Largest relative violation of each constraint family.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Violations {
    /// Speed limit.
    pub speed: f64,
    /// Acceleration limit (segments and the start transition).
    pub accel: f64,
    /// Input limits.
    pub input: f64,
    /// Power limits.
    pub power: f64,
    /// Final time.
    pub time: f64,
}

/// What [`evaluate`] recomputes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Evaluation {
    /// Segment speeds [m/s].
    pub v: Vec<f64>,
    /// Segment accelerations [m/s²].
    pub vdot: Vec<f64>,
    /// Start-transition acceleration [m/s²].
    pub start_accel: f64,
    /// Segment inputs u.
    pub u: Vec<f64>,
    /// Segment mechanical power [W].
    pub power: Vec<f64>,
    /// Segment battery power η(P) P [W].
    pub battery_power: Vec<f64>,
    /// Battery energy [J].
    pub energy: f64,
    /// Largest battery power [W].
    pub peak_power: f64,
    /// t_N − t_0 [s].
    pub duration: f64,
    /// Per-family violations (≤ 0 means satisfied).
    pub violations: Violations,
    /// Largest of `violations` (clipped at 0).
    pub max_violation: f64,
}

/// Recomputes a plan from its node positions `x` [m] and times `t` [s] (see the module doc).
pub fn evaluate(
    route: &Route,
    model: &Model,
    limits: &Limits,
    final_time: Option<f64>,
    x: &[f64],
    t: &[f64],
) -> Result<Evaluation> {
    let h = segment_durations(x, t)?;
    let n = h.len();
    let rest = stop_nodes(route, x)?;
    let v: Vec<f64> = (0..n).map(|k| (x[k + 1] - x[k]) / h[k]).collect();
    let next: Vec<f64> = (0..n)
        .map(|k| {
            if k + 1 == n {
                route.end_speed
            } else if rest[k + 1] {
                0.0
            } else {
                v[k + 1]
            }
        })
        .collect();
    let vdot: Vec<f64> = (0..n).map(|k| (next[k] - v[k]) / h[k]).collect();
    let alpha: Vec<f64> = (0..n)
        .map(|k| route.slope_at(0.5 * (x[k] + x[k + 1])))
        .collect();
    let u: Vec<f64> = (0..n)
        .map(|k| model.inverse(v[k], vdot[k], alpha[k]))
        .collect();
    // start transitions (segment, fixed speed before it, acceleration, input): the route
    // start and the segment after each stop
    let starts: Vec<Start> = (0..n)
        .filter(|&k| k == 0 || rest[k])
        .map(|k| {
            let vs = if k == 0 { route.start_speed } else { 0.0 };
            let a = (v[k] - vs) / h[k];
            (k, vs, a, model.inverse(v[k], a, alpha[k]))
        })
        .collect();
    let power: Vec<f64> = (0..n).map(|k| model.mech_power(u[k], v[k])).collect();
    let battery_power: Vec<f64> = power
        .iter()
        .map(|&p| model.efficiency.exact(p) * p)
        .collect();
    let seg = Segments {
        model,
        h: &h,
        v: &v,
        next: &next,
        alpha: &alpha,
        u: &u,
        starts: &starts,
    };
    let energy = seg.energy();
    let peak_power = battery_power
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let mut vi = seg.violations(limits, &vdot, &power);
    vi.time = final_time.map_or(f64::NEG_INFINITY, |tf| (t[n] - t[0]) / tf - 1.0);
    for k in 0..n {
        let lim = route.min_limit_on(x[k], x[k + 1]);
        vi.speed = vi.speed.max(v[k] / lim - 1.0);
    }
    let max_violation = [vi.speed, vi.accel, vi.input, vi.power, vi.time]
        .into_iter()
        .fold(0.0, f64::max);
    Ok(Evaluation {
        start_accel: starts[0].2,
        v,
        vdot,
        u,
        power,
        battery_power,
        energy,
        peak_power,
        duration: t[n] - t[0],
        violations: vi,
        max_violation,
    })
}

/// h_k = t_{k+1} − t_k [s]. Errors: fewer than 3 nodes or lengths that differ
/// (`TOO_FEW_ROWS`); a time or position that does not increase (`NON_INCREASING_TIME`).
fn segment_durations(x: &[f64], t: &[f64]) -> Result<Vec<f64>> {
    if x.len() != t.len() || x.len() < 3 {
        return Err(Error::TooFewRows {
            what: "plan (x, t)".into(),
            rows: x.len().min(t.len()),
            needed: 3,
        });
    }
    let n = x.len() - 1;
    let mut h = Vec::with_capacity(n);
    for k in 0..n {
        let hk = t[k + 1] - t[k];
        if !(hk > 0.0 && hk.is_finite() && x[k + 1] > x[k]) {
            return Err(Error::NonIncreasingTime {
                row: k + 1,
                column: "t".into(),
                value: t[k + 1],
                previous: t[k],
            });
        }
        h.push(hk);
    }
    Ok(h)
}

/// A start transition: (segment, fixed speed before it [m/s], acceleration [m/s²], input).
type Start = (usize, f64, f64, f64);

/// The recomputed segments of a plan.
struct Segments<'a> {
    model: &'a Model,
    /// Durations [s].
    h: &'a [f64],
    /// Segment speeds [m/s].
    v: &'a [f64],
    /// The speed after each segment [m/s] (the next segment's, 0 at a stop, the end speed).
    next: &'a [f64],
    /// Slope at each segment's midpoint [rad].
    alpha: &'a [f64],
    /// Inputs.
    u: &'a [f64],
    /// Start transitions.
    starts: &'a [Start],
}

impl Segments<'_> {
    /// Inertial work [J] of input `u` at speed `vk` over `hk` at the transition's mean speed
    /// (vk + vn)/2, plus (`with_resistance`) the resistance work at vk.
    fn work(&self, u: f64, vk: f64, vn: f64, alpha: f64, hk: f64, with_resistance: bool) -> f64 {
        let m = self.model;
        let u0 = m.inverse(vk, 0.0, alpha);
        let inertial = m.mech_power(u - u0, vk) * (0.5 * (vk + vn) / vk) * hk;
        inertial
            + if with_resistance {
                m.mech_power(u0, vk) * hk
            } else {
                0.0
            }
    }

    /// Battery energy [J]: η(W)·W summed over the segments and the start transitions.
    fn energy(&self) -> f64 {
        let eff = &self.model.efficiency;
        let mut energy = 0.0;
        for k in 0..self.v.len() {
            let w = self.work(
                self.u[k],
                self.v[k],
                self.next[k],
                self.alpha[k],
                self.h[k],
                true,
            );
            energy += eff.exact(w) * w;
        }
        for &(k, vs, _, us) in self.starts {
            let ws = self.work(us, self.v[k], vs, self.alpha[k], self.h[k], false);
            energy += eff.exact(ws) * ws;
        }
        energy
    }

    /// The acceleration, input and power violations of the start transitions and segments
    /// (relative to each limit; speed and time left at −∞ for the caller).
    fn violations(&self, limits: &Limits, vdot: &[f64], power: &[f64]) -> Violations {
        let mut vi = Violations {
            speed: f64::NEG_INFINITY,
            accel: f64::NEG_INFINITY,
            input: f64::NEG_INFINITY,
            power: f64::NEG_INFINITY,
            time: f64::NEG_INFINITY,
        };
        let us = limits.input_scale().unwrap_or(1.0);
        let ps = limits.power_scale().unwrap_or(1.0);
        let side = |val: f64, lo: Option<f64>, hi: Option<f64>, s: f64| {
            let a = hi.map_or(f64::NEG_INFINITY, |h| (val - h) / s);
            let b = lo.map_or(f64::NEG_INFINITY, |l| (l - val) / s);
            a.max(b)
        };
        let mut add = |a: f64, u: f64, p: f64| {
            vi.accel = vi.accel.max(a.abs() / limits.accel_max - 1.0);
            vi.input = vi
                .input
                .max(side(u, limits.input_min, limits.input_max, us));
            vi.power = vi
                .power
                .max(side(p, limits.power_min, limits.power_max, ps));
        };
        for &(k, _, a, u_s) in self.starts {
            add(a, u_s, self.model.mech_power(u_s, self.v[k]));
        }
        for k in 0..self.v.len() {
            add(vdot[k], self.u[k], power[k]);
        }
        vi
    }
}
