//! Minimum time T_min: the least T_f for which eq. TO is feasible.
//!
//! Computed directly, in two stages:
//! 1. **Forward/backward pass** over the segment speeds (start at the segment limits): the
//!    backward pass lowers v_k until segment k can decelerate to v_{k+1} within the lower
//!    limits (v̇ ≥ −v̇_lim, u ≥ u_min, P ≥ P_min); the forward pass lowers v_{k+1} until
//!    segment k (and each start transition, from the start speed or from rest after a stop)
//!    accelerates within the upper limits; a segment before a stop decelerates to 0; each lowering
//!    is a bisection on the exact local relations (the upper-side constraints are monotone in
//!    v_{k+1}). Passes repeat until nothing changes. The result is feasible but not exactly
//!    time-optimal: v̇_k = (v_{k+1} − v_k)v_k/Δx_k is not monotone in v_k below √(v̇_lim Δx_k).
//! 2. **Refinement**: the SQP of [`super::temporal`] minimising Σ_k h_k from the pass, without
//!    a final-time constraint. T_min = Σ_k Δx_k / v_k of its solution.
//!
//! Failure mode: limits that no speed profile can meet (e.g. a grade steeper than the input
//! limit can hold) give [`Error::InvalidRoute`] naming the first segment in violation.

use super::discretise::local;
use super::grid::Grid;
use super::temporal::{Goal, Problem, SqpResult, SqpSettings};
use super::Limits;
use crate::model::Model;
use crate::{Error, Result};

fn within(val: f64, lo: Option<f64>, hi: Option<f64>, upper: bool) -> bool {
    let margin = 1e-12 * val.abs().max(1.0);
    if upper {
        hi.is_none_or(|h| val <= h + margin)
    } else {
        lo.is_none_or(|l| val >= l - margin)
    }
}

#[allow(clippy::too_many_arguments)]
fn side_ok(
    model: &Model,
    l: &Limits,
    prev: f64,
    next: f64,
    speed: f64,
    dx: f64,
    alpha: f64,
    upper: bool,
) -> bool {
    let s = local(model, prev, next, speed, dx, alpha);
    within(s.vdot, Some(-l.accel_max), Some(l.accel_max), upper)
        && within(s.u, l.input_min, l.input_max, upper)
        && within(s.power, l.power_min, l.power_max, upper)
}

/// Largest x in [lo, hi] with ok(x), assuming ok holds on an interval starting at lo.
fn bisect(lo: f64, hi: f64, ok: impl Fn(f64) -> bool) -> f64 {
    if ok(hi) {
        return hi;
    }
    let (mut a, mut b) = (lo, hi);
    for _ in 0..80 {
        let m = 0.5 * (a + b);
        if ok(m) {
            a = m;
        } else {
            b = m;
        }
    }
    a
}

/// The forward/backward pass (stage 1); returns segment speeds.
pub(crate) fn pass(grid: &Grid, model: &Model, limits: &Limits) -> Vec<f64> {
    let n = grid.segments();
    let mut v = grid.limit.clone();
    let floor = |k: usize| super::temporal::speed_floor(model, grid.limit[k]);
    for _ in 0..100 {
        let before = v.clone();
        for k in (0..n).rev() {
            let next = grid.next_fixed(k).unwrap_or_else(|| v[k + 1]);
            let (dx, a) = (grid.dx[k], grid.slope[k]);
            v[k] = bisect(floor(k), v[k], |p| {
                side_ok(model, limits, p, next, p, dx, a, false)
            });
        }
        for k in 0..n {
            let (dx, a) = (grid.dx[k], grid.slope[k]);
            if let Some(vs) = grid.prev_fixed(k) {
                v[k] = bisect(floor(k), v[k], |q| {
                    side_ok(model, limits, vs, q, q, dx, a, true)
                });
            }
            if k + 1 < n && grid.next_fixed(k).is_none() {
                let p = v[k];
                v[k + 1] = bisect(floor(k + 1), v[k + 1], |q| {
                    side_ok(model, limits, p, q, p, dx, a, true)
                });
            }
        }
        if v == before {
            break;
        }
    }
    v
}

/// Stage 1 + 2: returns the refined SQP result (segment speeds of minimum time).
pub(crate) fn solve(
    grid: &Grid,
    model: &Model,
    limits: &Limits,
    tolerance: f64,
    max_iterations: usize,
) -> Result<SqpResult> {
    let v0 = pass(grid, model, limits);
    let prob = Problem {
        grid,
        model,
        limits: *limits,
        goal: Goal::Time,
        gamma: 1.0,
        final_time: None,
        tolerance,
        max_iterations,
        mean_dx: grid.mean_spacing(),
        settings: SqpSettings::default(),
    };
    let (_, worst) = prob.objective_and_violation(&v0);
    if worst > 1e-9 {
        let k = first_violation(grid, model, limits, &v0);
        return Err(Error::InvalidRoute {
            index: k,
            message: format!(
                "no speed profile meets the limits near x = {:.1} m (segment {k}): the \
                 acceleration, input or power limits cannot hold the vehicle on this grade \
                 or reach the boundary speed; relax the limits",
                grid.x[k]
            ),
        });
    }
    let r = prob.solve(&v0);
    // keep the pass if the refinement did not help (it only ever should)
    if prob.time(&r.v) <= prob.time(&v0) && r.violation <= tolerance.max(1e-9) {
        Ok(r)
    } else {
        Ok(SqpResult {
            violation: worst.max(0.0),
            v: v0,
            ..r
        })
    }
}

fn first_violation(grid: &Grid, model: &Model, limits: &Limits, v: &[f64]) -> usize {
    let n = grid.segments();
    for k in 0..n {
        let next = grid.next_fixed(k).unwrap_or_else(|| v[k + 1]);
        let (dx, a) = (grid.dx[k], grid.slope[k]);
        if let Some(vs) = grid.prev_fixed(k) {
            if !side_ok(model, limits, vs, v[k], v[k], dx, a, true) {
                return k;
            }
        }
        if !(side_ok(model, limits, v[k], next, v[k], dx, a, true)
            && side_ok(model, limits, v[k], next, v[k], dx, a, false))
        {
            return k;
        }
    }
    0
}
