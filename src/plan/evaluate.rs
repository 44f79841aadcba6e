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
    let rest = stop_nodes(route, x)?;
    let v: Vec<f64> = (0..n).map(|k| (x[k + 1] - x[k]) / h[k]).collect();
    let next = |k: usize| {
        if k + 1 == n {
            route.end_speed
        } else if rest[k + 1] {
            0.0
        } else {
            v[k + 1]
        }
    };
    let vdot: Vec<f64> = (0..n).map(|k| (next(k) - v[k]) / h[k]).collect();
    let mid = |k: usize| 0.5 * (x[k] + x[k + 1]);
    let u: Vec<f64> = (0..n)
        .map(|k| model.inverse(v[k], vdot[k], route.slope_at(mid(k))))
        .collect();
    // start transitions (segment, fixed speed before it, acceleration, input): the route
    // start and the segment after each stop
    let starts: Vec<(usize, f64, f64, f64)> = (0..n)
        .filter(|&k| k == 0 || rest[k])
        .map(|k| {
            let vs = if k == 0 { route.start_speed } else { 0.0 };
            let a = (v[k] - vs) / h[k];
            (k, vs, a, model.inverse(v[k], a, route.slope_at(mid(k))))
        })
        .collect();
    let start_accel = starts[0].2;
    let power: Vec<f64> = (0..n).map(|k| model.mech_power(u[k], v[k])).collect();
    let battery_power: Vec<f64> = power
        .iter()
        .map(|&p| model.efficiency.exact(p) * p)
        .collect();
    // work: resistance at v_k plus inertial work at the transition's mean speed
    let work = |u: f64, vk: f64, vn: f64, a: f64, alpha: f64, hk: f64, with_res: bool| {
        let u0 = model.inverse(vk, 0.0, alpha);
        let inertial = model.mech_power(u - u0, vk) * (0.5 * (vk + vn) / vk) * hk;
        let _ = a;
        inertial
            + if with_res {
                model.mech_power(u0, vk) * hk
            } else {
                0.0
            }
    };
    let mut energy = 0.0;
    for k in 0..n {
        let w = work(
            u[k],
            v[k],
            next(k),
            vdot[k],
            route.slope_at(mid(k)),
            h[k],
            true,
        );
        energy += model.efficiency.exact(w) * w;
    }
    for &(k, vs, a, us) in &starts {
        let ws = work(us, v[k], vs, a, route.slope_at(mid(k)), h[k], false);
        energy += model.efficiency.exact(ws) * ws;
    }
    let peak_power = battery_power
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let mut vi = Violations {
        speed: f64::NEG_INFINITY,
        accel: f64::NEG_INFINITY,
        input: f64::NEG_INFINITY,
        power: f64::NEG_INFINITY,
        time: final_time.map_or(f64::NEG_INFINITY, |tf| (t[n] - t[0]) / tf - 1.0),
    };
    let us = limits.input_scale().unwrap_or(1.0);
    let ps = limits.power_scale().unwrap_or(1.0);
    let side = |val: f64, lo: Option<f64>, hi: Option<f64>, s: f64| {
        let a = hi.map_or(f64::NEG_INFINITY, |h| (val - h) / s);
        let b = lo.map_or(f64::NEG_INFINITY, |l| (l - val) / s);
        a.max(b)
    };
    for &(k, _, a, u_s) in &starts {
        let p_s = model.mech_power(u_s, v[k]);
        vi.accel = vi.accel.max(a.abs() / limits.accel_max - 1.0);
        vi.input = vi
            .input
            .max(side(u_s, limits.input_min, limits.input_max, us));
        vi.power = vi
            .power
            .max(side(p_s, limits.power_min, limits.power_max, ps));
    }
    for k in 0..n {
        let lim = route.min_limit_on(x[k], x[k + 1]);
        vi.speed = vi.speed.max(v[k] / lim - 1.0);
        vi.accel = vi.accel.max(vdot[k].abs() / limits.accel_max - 1.0);
        vi.input = vi
            .input
            .max(side(u[k], limits.input_min, limits.input_max, us));
        vi.power = vi
            .power
            .max(side(power[k], limits.power_min, limits.power_max, ps));
    }
    let max_violation = [vi.speed, vi.accel, vi.input, vi.power, vi.time]
        .into_iter()
        .fold(0.0, f64::max);
    Ok(Evaluation {
        v,
        vdot,
        start_accel,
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
