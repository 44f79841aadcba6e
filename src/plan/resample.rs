//! Resampling a plan equidistantly in time (end of paper section 6.3), for the controller and
//! for export.
//!
//! **Spatial plans** (`nodeSpeed` given) already have constant acceleration between their
//! nodes: the knots are the nodes with their speeds, and the resampling is exact (the
//! duration is the plan's).
//!
//! **Interpretation of a temporal plan.** The plan's segment speed v_k = Δx_k/h_k is taken as the speed at the
//! segment midpoint m_k = x_k + Δx_k/2; the boundary speeds sit at x_0 (start) and x_N (end),
//! and a knot of speed 0 at each route stop.
//! Between consecutive knots (s_i, w_i) the acceleration is constant, i.e. w² is linear in x
//! (the kinetic-energy form of the global reference, [`super::reference`]):
//!
//! ```text
//! a_i = (w_{i+1}² − w_i²) / (2 (s_{i+1} − s_i)),   T_i = 2 (s_{i+1} − s_i) / (w_i + w_{i+1})
//! v(t) = w_i + a_i τ,   x(t) = s_i + w_i τ + ½ a_i τ²,   τ = t − Σ_{j<i} T_j
//! ```
//!
//! so speed is continuous, the position ends exactly at x_N, and u(t) = π(v(t), a_i, α(x(t))).
//! The paper's finite difference v̇_k = (v_{k+1} − v_k)/h_k is first order: accelerating, the
//! constant acceleration between midpoints exceeds it by the factor (1 + v_{k+1}/v_k)/2. A
//! forward and a backward pass therefore lower knot speeds until |a_i| ≤ a_max, the largest
//! |v̇_k| of the plan (= v̇_lim when the acceleration limit is active anywhere): the reference
//! never asks for more acceleration than the plan was allowed. At the start from rest the
//! paper's v̇ = v_0/h_0 = v_0²/Δx_0 is exactly the constant acceleration from x_0 to m_0, so the
//! pass changes nothing there.
//!
//! Speed limits hold between knots when both knots obey the lower of two adjacent limits,
//! which the grid enforces ([`super::Grid`]: a segment next to a sign obeys the lower limit).
//!
//! **Time.** The resampled duration Σ T_i differs from the plan's Σ h_k: the first and last
//! half segments take h_0 and h_{N−1} instead of half of them when the vehicle starts or ends
//! at rest (the paper's segment-mean speed cannot be driven from rest), and interior pieces
//! are shorter by O(Δv²). The last sample is at the resampled duration.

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

/// Samples `plan` every `dt` [s] (the last sample at the end of the plan, in place of the last
/// regular sample: the last interval is dt … 2 dt), holding speed 0 for each stop's `dwell`,
/// with the
/// boundary speeds of `route`. Errors: dt not finite or ≤ 0 or giving more than 10⁷ samples
/// (`dt`); an infeasible or malformed plan (`plan`); an invalid route
/// ([`super::grid::validate_route`]) or model ([`Model::validate`]).
pub fn resample(plan: &Plan, route: &Route, model: &Model, dt: f64) -> Result<TimePlan> {
    super::grid::validate_route(route)?;
    model.validate()?;
    check_plan(plan)?;
    let rest = super::grid::stop_nodes(route, &plan.x)?;
    let (s, w) = match &plan.node_speed {
        Some(ns) if ns.len() == plan.x.len() && ns.iter().all(|v| v.is_finite() && *v >= 0.0) => {
            (plan.x.clone(), ns.clone())
        }
        _ => knots(plan, route.start_speed, route.end_speed, &rest),
    };
    let pieces = pieces(plan, &s, &w)?;
    sample(&pieces, s[s.len() - 1], route, model, dt)
}

/// A plan with a trajectory: not infeasible, matching lengths, finite speeds > 0.
fn check_plan(plan: &Plan) -> Result<()> {
    let n = plan.v.len();
    if plan.status == PlanStatus::Infeasible
        || plan.t.len() < 2
        || plan.x.len() != plan.t.len()
        || n + 1 != plan.t.len()
        || plan.vdot.len() != n
        || plan.v.iter().any(|v| !(v.is_finite() && *v > 0.0))
    {
        return Err(Error::option(
            "plan",
            "has no trajectory to resample (infeasible or malformed)",
        ));
    }
    Ok(())
}

/// A piece of constant acceleration: (start position [m], start speed [m/s], acceleration
/// [m/s²], duration [s]).
type Piece = (f64, f64, f64, f64);

/// The pieces between the knots (s_i, w_i), with a hold of speed 0 for each stop's dwell
/// (spatial plans: the knots are the nodes, `plan.dwell` per node). Errors: a piece that
/// stands still (`plan`).
fn pieces(plan: &Plan, s: &[f64], w: &[f64]) -> Result<Vec<Piece>> {
    let hold = |i: usize| {
        plan.dwell
            .get(i)
            .copied()
            .filter(|_| s.len() == plan.x.len())
    };
    let mut pieces: Vec<Piece> = Vec::with_capacity(s.len());
    for i in 0..s.len() - 1 {
        if let Some(d) = hold(i).filter(|&d| d > 0.0) {
            pieces.push((s[i], 0.0, 0.0, d));
        }
        let ds = s[i + 1] - s[i];
        if !(w[i] + w[i + 1] > 0.0 && ds > 0.0) {
            return Err(Error::option(
                "plan",
                format!("stands still between x = {} m and {} m", s[i], s[i + 1]),
            ));
        }
        let a = (w[i + 1] * w[i + 1] - w[i] * w[i]) / (2.0 * ds);
        pieces.push((s[i], w[i], a, 2.0 * ds / (w[i] + w[i + 1])));
    }
    Ok(pieces)
}

/// Samples the pieces every `dt` (the plan's end `s_end` [m] closing the last piece).
fn sample(pieces: &[Piece], s_end: f64, route: &Route, model: &Model, dt: f64) -> Result<TimePlan> {
    let ends: Vec<f64> = pieces
        .iter()
        .skip(1)
        .map(|p| p.0)
        .chain(std::iter::once(s_end))
        .collect();
    let dur: Vec<f64> = pieces.iter().map(|p| p.3).collect();
    let total: f64 = dur.iter().sum();
    if !(dt.is_finite() && dt > 0.0) || total / dt > 1e7 {
        return Err(Error::option(
            "dt",
            format!("must be a finite number > 0 s giving ≤ 10⁷ samples, got {dt}"),
        ));
    }
    let count = (total / dt).floor() as usize;
    let mut out = TimePlan {
        t: Vec::with_capacity(count + 2),
        x: Vec::with_capacity(count + 2),
        v: Vec::with_capacity(count + 2),
        vdot: Vec::with_capacity(count + 2),
        u: Vec::with_capacity(count + 2),
        alpha: Vec::with_capacity(count + 2),
    };
    // The end of the plan is the last sample, in place of the last regular sample (the last
    // interval is then dt … 2 dt): a shorter one turns rounding into a large v̇ in the
    // smoothed reference (a 1e-7 s interval gave |v̇| = 1.6e5 m/s², 0.07 s 14 % over the
    // planned deceleration).
    let merge_end = count > 0;
    let (mut i, mut start) = (0, 0.0);
    for j in 0..=count + 1 {
        let t = match j {
            j if j == count && merge_end => total,
            j if j <= count => j as f64 * dt,
            _ => total,
        };
        if j == count + 1 && merge_end {
            break;
        }
        while i + 1 < dur.len() && start + dur[i] <= t {
            start += dur[i];
            i += 1;
        }
        let tau = (t - start).clamp(0.0, dur[i]);
        let (s0, w0, a, _) = pieces[i];
        let v = (w0 + a * tau).max(0.0);
        let x = (s0 + w0 * tau + 0.5 * a * tau * tau).min(ends[i]);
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

/// The knots (s_i, w_i): start, segment midpoints, each stop (speed 0), end; speeds lowered by
/// the forward and backward passes until every piece's constant acceleration is within the
/// plan's largest |v̇_k| (see the module doc).
fn knots(plan: &Plan, start_speed: f64, end_speed: f64, rest: &[bool]) -> (Vec<f64>, Vec<f64>) {
    let n = plan.v.len();
    let mut s = Vec::with_capacity(n + 2);
    let mut w = Vec::with_capacity(n + 2);
    s.push(plan.x[0]);
    w.push(start_speed);
    // the plan's largest acceleration, including the starts v_start → v_0 and 0 → v_k after
    // a stop (the decelerations into a stop are in `vdot`)
    let mut a = plan.vdot.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
    for (k, &at_rest) in rest.iter().enumerate().take(n) {
        let (vk, dx) = (plan.v[k], plan.x[k + 1] - plan.x[k]);
        if k == 0 || at_rest {
            let vs = if k == 0 { start_speed } else { 0.0 };
            a = a.max(((vk - vs) * vk / dx).abs());
        }
        if k > 0 && at_rest {
            s.push(plan.x[k]);
            w.push(0.0);
        }
        s.push(plan.x[k] + 0.5 * dx);
        w.push(vk);
    }
    s.push(plan.x[n]);
    w.push(end_speed);
    if a > 0.0 && a.is_finite() {
        let reach = |w: f64, ds: f64| (w * w + 2.0 * a * ds).sqrt();
        for i in 0..w.len() - 1 {
            w[i + 1] = w[i + 1].min(reach(w[i], s[i + 1] - s[i]));
        }
        for i in (0..w.len() - 1).rev() {
            w[i] = w[i].min(reach(w[i + 1], s[i + 1] - s[i]));
        }
    }
    (s, w)
}
