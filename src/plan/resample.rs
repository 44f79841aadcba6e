//! Resampling a plan equidistantly in time (end of paper section 6.3), for the controller and
//! for export.
//!
//! Within segment k (t_k ≤ t ≤ t_{k+1}) the acceleration is the constant v̇_k and the mean
//! speed is v_k, so with τ = t − t_k:
//!
//! ```text
//! v(t) = v_k + v̇_k (τ − h_k/2),   x(t) = x_k + (v_k − v̇_k h_k/2) τ + ½ v̇_k τ²
//! ```
//!
//! which reaches x_{k+1} exactly at t_{k+1}; u(t) = π(v(t), v̇_k, α(x(t))). v is clamped at ≥ 0
//! and at the speed limit in force at x(t) (the rise above v_k in the second half of a segment
//! driven at its limit would otherwise pass it before a sign that raises the limit).

use super::planner::{Plan, PlanStatus};
use crate::data::Route;
use crate::model::Model;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// A plan sampled every `dt` seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct TimePlan {
    /// Times 0, dt, 2dt, … and the final time [s].
    pub t: Vec<f64>,
    /// Positions [m].
    pub x: Vec<f64>,
    /// Reference speeds [m/s].
    pub v: Vec<f64>,
    /// Reference accelerations [m/s²].
    pub vdot: Vec<f64>,
    /// Feedforward inputs u = π(v, v̇, α).
    pub u: Vec<f64>,
    /// Slopes at x [rad].
    pub alpha: Vec<f64>,
}

/// Samples `plan` every `dt` [s] (last sample at the final time). Errors: dt not finite or
/// ≤ 0 or giving more than 10⁷ samples (`dt`); an infeasible or malformed plan (`plan`).
pub fn resample(plan: &Plan, route: &Route, model: &Model, dt: f64) -> Result<TimePlan> {
    if plan.status == PlanStatus::Infeasible
        || plan.t.len() < 2
        || plan.x.len() != plan.t.len()
        || plan.v.len() + 1 != plan.t.len()
        || plan.vdot.len() != plan.v.len()
    {
        return Err(Error::option(
            "plan",
            "has no trajectory to resample (infeasible or malformed)",
        ));
    }
    let tf = plan.t[plan.t.len() - 1];
    if !(dt.is_finite() && dt > 0.0) || tf / dt > 1e7 {
        return Err(Error::option(
            "dt",
            format!("must be a finite number > 0 s giving ≤ 10⁷ samples, got {dt}"),
        ));
    }
    let count = (tf / dt).floor() as usize;
    let mut out = TimePlan {
        t: vec![],
        x: vec![],
        v: vec![],
        vdot: vec![],
        u: vec![],
        alpha: vec![],
    };
    let mut k = 0;
    let n = plan.v.len();
    for i in 0..=count + 1 {
        let t = if i <= count { i as f64 * dt } else { tf };
        if i == count + 1 && (tf - count as f64 * dt) < 1e-9 * dt.max(1.0) {
            break;
        }
        while k + 1 < n && plan.t[k + 1] <= t {
            k += 1;
        }
        let h = plan.t[k + 1] - plan.t[k];
        let tau = (t - plan.t[k]).clamp(0.0, h);
        let mut a = plan.vdot[k];
        let mut v = (plan.v[k] + a * (tau - 0.5 * h)).max(0.0);
        let x = plan.x[k] + (plan.v[k] - 0.5 * a * h) * tau + 0.5 * a * tau * tau;
        // In the second half of a segment driven at its limit before a sign that raises it,
        // v_k + v̇_k (τ − h/2) passes the limit still in force: hold the limit there.
        let lim = route.limit_at(x.min(route.length()));
        if v > lim {
            v = lim;
            a = 0.0;
        }
        let alpha = route.slope_at(x);
        out.t.push(t);
        out.x.push(x);
        out.v.push(v);
        out.vdot.push(a);
        out.u.push(model.inverse(v, a, alpha));
        out.alpha.push(alpha);
    }
    Ok(out)
}
