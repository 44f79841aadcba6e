//! The planner's entry points and result type.

use super::evaluate::evaluate;
use super::grid::Grid;
use super::options::{Method, Objective, PlanOptions};
use super::temporal::{default_gamma, Goal, Problem, SqpResult, SqpStatus};
use super::{min_time, reference, Limits};
use crate::data::Route;
use crate::model::Model;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use web_time::Instant;

/// Solver outcome of a plan (data, not an error).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum PlanStatus {
    /// Converged to the tolerance; every constraint holds within it.
    Optimal,
    /// The requested final time is below the minimum time: no trajectory.
    Infeasible,
    /// The iteration limit was reached; the trajectory is the last accepted (feasible) iterate.
    IterationLimit,
    /// The QP solver failed repeatedly; the trajectory is the last accepted iterate.
    NumericalError,
}

/// Energy of the global reference and the gap of the plan against it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ReferenceGap {
    /// Reference battery energy [J].
    pub energy: f64,
    /// Final time the reference was solved at [s] (the same slowdown over its own minimum time).
    pub final_time: f64,
    /// gap = (E_plan − E_ref)/|E_ref|.
    pub gap: f64,
}

/// A planned speed profile on the fixed positions x_0 … x_N.
///
/// Node arrays (`x`, `t`) have N + 1 entries, segment arrays (`v`, `vdot`, `u`, `power`) N.
/// All numbers are recomputed from (x, t) by [`super::evaluate::evaluate`]. When `status` is
/// `infeasible` the arrays are empty and `energy`, `peakPower` are 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Plan {
    /// Solver outcome.
    pub status: PlanStatus,
    /// Requested final time T_f [s] (the minimum time when none was given).
    pub final_time: f64,
    /// Minimum time T_min [s] of this route, model and limits.
    pub min_time: Option<f64>,
    /// Node positions [m].
    pub x: Vec<f64>,
    /// Node times [s], t_0 = 0.
    pub t: Vec<f64>,
    /// Segment speeds Δx_k/h_k [m/s].
    pub v: Vec<f64>,
    /// Segment accelerations [m/s²].
    pub vdot: Vec<f64>,
    /// Segment inputs u = π(v, v̇, α) (unit of the model input).
    pub u: Vec<f64>,
    /// Segment battery power η(P) P [W] (exact efficiency step).
    pub power: Vec<f64>,
    /// Battery energy Σ η(P) P h [J].
    pub energy: f64,
    /// Largest battery power [W].
    pub peak_power: f64,
    /// SQP iterations (QPs solved), including the minimum-time refinement.
    pub iterations: usize,
    /// Largest relative constraint violation (0 when all hold).
    pub constraint_violation: f64,
    /// Wall-clock solve time [ms].
    pub solve_time_ms: f64,
    /// The global reference and the gap to it (force/torque models, when requested).
    pub reference: Option<ReferenceGap>,
}

/// Minimum time and the plan that achieves it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct MinTime {
    /// T_min [s].
    pub time: f64,
    /// The minimum-time plan (status `optimal` unless the refinement stopped early).
    pub plan: Plan,
}

pub(crate) fn check_common(model: &Model, limits: &Limits) -> Result<()> {
    model.validate()?;
    limits.validate()
}

fn status_of(s: SqpStatus) -> PlanStatus {
    match s {
        SqpStatus::Optimal => PlanStatus::Optimal,
        SqpStatus::IterationLimit => PlanStatus::IterationLimit,
        SqpStatus::NumericalError => PlanStatus::NumericalError,
    }
}

/// Builds a [`Plan`] from segment speeds, recomputing everything from (x, t).
#[allow(clippy::too_many_arguments)]
pub(crate) fn assemble(
    route: &Route,
    grid: &Grid,
    model: &Model,
    limits: &Limits,
    final_time: f64,
    min_time: f64,
    t: Vec<f64>,
    status: PlanStatus,
    iterations: usize,
    started: Instant,
) -> Result<Plan> {
    let ev = evaluate(route, model, limits, Some(final_time), &grid.x, &t)?;
    Ok(Plan {
        status,
        final_time,
        min_time: Some(min_time),
        x: grid.x.clone(),
        t,
        v: ev.v,
        vdot: ev.vdot,
        u: ev.u,
        power: ev.battery_power,
        energy: ev.energy,
        peak_power: ev.peak_power,
        iterations,
        constraint_violation: ev.max_violation,
        solve_time_ms: started.elapsed().as_secs_f64() * 1e3,
        reference: None,
    })
}

pub(crate) fn times_of(grid: &Grid, v: &[f64]) -> Vec<f64> {
    let mut t = Vec::with_capacity(v.len() + 1);
    t.push(0.0);
    let mut acc = 0.0;
    for (dx, vk) in grid.dx.iter().zip(v) {
        acc += dx / vk;
        t.push(acc);
    }
    t
}

fn infeasible(final_time: f64, min_time: f64, iterations: usize, started: Instant) -> Plan {
    Plan {
        status: PlanStatus::Infeasible,
        final_time,
        min_time: Some(min_time),
        x: vec![],
        t: vec![],
        v: vec![],
        vdot: vec![],
        u: vec![],
        power: vec![],
        energy: 0.0,
        peak_power: 0.0,
        iterations,
        constraint_violation: 0.0,
        solve_time_ms: started.elapsed().as_secs_f64() * 1e3,
        reference: None,
    }
}

fn check_options(o: &PlanOptions) -> Result<()> {
    if let Some(tf) = o.final_time {
        if !(tf.is_finite() && tf > 0.0) {
            return Err(Error::option(
                "finalTime",
                format!("must be a finite number > 0 s, got {tf}"),
            ));
        }
    }
    if !(o.tolerance.is_finite() && o.tolerance > 0.0 && o.tolerance < 1.0) {
        return Err(Error::option(
            "tolerance",
            format!("must be in (0, 1), got {}", o.tolerance),
        ));
    }
    if o.max_iterations == 0 {
        return Err(Error::option("maxIterations", "must be at least 1"));
    }
    if let Some(g) = o.gamma {
        if !(g.is_finite() && g > 0.0) {
            return Err(Error::option(
                "gamma",
                format!("must be a finite number > 0, got {g}"),
            ));
        }
    }
    Ok(())
}

/// Minimum time T_min of `route` for `model` under `limits` at grid `spacing` [m]
/// (see [`super::min_time`]). Errors: bad route, model, limits or spacing (typed, naming the
/// field), or limits no profile can meet.
pub fn minimum_time(
    route: &Route,
    model: &Model,
    limits: &Limits,
    spacing: f64,
) -> Result<MinTime> {
    let started = Instant::now();
    check_common(model, limits)?;
    let grid = Grid::new(route, spacing)?;
    let r = min_time::solve(&grid, model, limits, 1e-6, 100)?;
    let t = times_of(&grid, &r.v);
    let tmin = t[t.len() - 1];
    let plan = assemble(
        route,
        &grid,
        model,
        limits,
        tmin,
        tmin,
        t,
        status_of(r.status),
        r.iterations,
        started,
    )?;
    Ok(MinTime { time: tmin, plan })
}

/// Plans an energy-optimal speed profile (paper eq. TO; see [`super::temporal`]).
///
/// Steps: validate, discretise ([`Grid`]), compute T_min ([`super::min_time`]); if
/// T_f < T_min return status `infeasible` with `minTime`; otherwise run the SQP from the
/// convex reference's speeds (energy objective, force/torque model; see [`super::reference`]),
/// else from the minimum-time profile scaled by T_min/T_f (feasible: scaling speeds by c < 1
/// scales accelerations by c² and keeps inputs between their value and the static grade
/// load). With
/// `method: "reference"` the convex SOCP of [`super::reference`] is returned instead.
/// Errors are bad inputs only (typed, naming the field); solver outcomes are `status`.
pub fn plan_speed(route: &Route, model: &Model, opts: &PlanOptions) -> Result<Plan> {
    check_options(opts)?;
    check_common(model, &opts.limits)?;
    let grid = Grid::new(route, opts.spacing)?;
    plan_on_grid(route, &grid, model, opts, None, None)
}

/// [`plan_speed`] on a prepared grid, optionally with a known minimum-time solution and a
/// warm start, and the reference's minimum time when already solved (used by the sweep: one
/// minimum-time SOCP for all rows).
pub(crate) fn plan_on_grid(
    route: &Route,
    grid: &Grid,
    model: &Model,
    opts: &PlanOptions,
    known: Option<(&SqpResult, Option<&[f64]>)>,
    ref_min_time: Option<f64>,
) -> Result<Plan> {
    let started = Instant::now();
    let limits = &opts.limits;
    let owned;
    let (mt, warm) = match known {
        Some((m, w)) => (m, w),
        None => {
            owned = min_time::solve(grid, model, limits, opts.tolerance, opts.max_iterations)?;
            (&owned, None)
        }
    };
    let base_it = if known.is_some() { 0 } else { mt.iterations };
    let tmin: f64 = grid.dx.iter().zip(&mt.v).map(|(d, v)| d / v).sum();
    let tf = opts.final_time.unwrap_or(tmin);
    if tf < tmin * (1.0 - 1e-9) {
        return Ok(infeasible(tf, tmin, base_it, started));
    }
    if opts.method == Method::Reference {
        let Some(tref_min) = reference::solve(grid, model, limits, None) else {
            return Err(Error::InvalidModel {
                message: "method `reference` needs a force or torque model (input term `u`)".into(),
            });
        };
        let tf_ref = tref_min.time * tf / tmin;
        let r = reference::solve(grid, model, limits, Some(tf_ref));
        let Some(r) = r else {
            return Err(Error::InvalidModel {
                message: "method `reference` needs a force or torque model (input term `u`)".into(),
            });
        };
        let mut t = vec![0.0];
        for tau in &r.tau {
            t.push(t[t.len() - 1] + tau);
        }
        let status = if r.status == super::conic::ConicStatus::Solved {
            PlanStatus::Optimal
        } else {
            PlanStatus::NumericalError
        };
        let mut p = assemble(
            route, grid, model, limits, tf_ref, tmin, t, status, 0, started,
        )?;
        p.energy = r.energy;
        return Ok(p);
    }
    let goal = match opts.objective {
        Objective::Energy => Goal::Energy,
        Objective::PseudoPower => Goal::PseudoPower,
    };
    let gamma = opts
        .gamma
        .unwrap_or_else(|| default_gamma(grid, model, limits, goal));
    let prob = Problem {
        grid,
        model,
        limits: *limits,
        goal,
        gamma,
        final_time: Some(tf),
        tolerance: opts.tolerance,
        max_iterations: opts.max_iterations,
        mean_dx: grid.mean_spacing(),
    };
    // The convex reference (force/torque models): for the gap, and as the warm start — its
    // segment mean speeds (w_k + w_{k+1})/2, rescaled so that Σ Δx/v = T_f, are near the
    // optimum; otherwise the previous sweep row or the minimum-time profile, scaled.
    let refsol = if goal == Goal::Energy || opts.reference {
        ref_min_time
            .or_else(|| reference::solve(grid, model, limits, None).map(|r| r.time))
            .and_then(|rmin| {
                let tf_ref = rmin * tf / tmin;
                reference::solve(grid, model, limits, Some(tf_ref))
                    .filter(|r| r.status == super::conic::ConicStatus::Solved)
                    .map(|r| (r, tf_ref))
            })
    } else {
        None
    };
    let scaled = |w: &[f64]| -> Vec<f64> {
        let tw: f64 = grid.dx.iter().zip(w).map(|(d, v)| d / v).sum();
        let c = tw / tf;
        w.iter().map(|v| v * c).collect()
    };
    let from_ref: Option<Vec<f64>> =
        refsol
            .as_ref()
            .filter(|_| goal == Goal::Energy)
            .map(|(r, _)| {
                let v: Vec<f64> = grid.dx.iter().zip(&r.tau).map(|(d, t)| d / t).collect();
                scaled(&v)
            });
    let fallback: Vec<f64> = match warm {
        Some(w) if w.len() == mt.v.len() => {
            let tw: f64 = grid.dx.iter().zip(w).map(|(d, v)| d / v).sum();
            let c = (tw / tf).min(1.0);
            w.iter().map(|v| v * c).collect()
        }
        _ => mt.v.iter().map(|v| v * tmin / tf).collect(),
    };
    let r = prob.solve(from_ref.as_deref().unwrap_or(&fallback));
    let t = times_of(grid, &r.v);
    let mut plan = assemble(
        route,
        grid,
        model,
        limits,
        tf,
        tmin,
        t,
        status_of(r.status),
        base_it + r.iterations,
        started,
    )?;
    if opts.reference {
        if let Some((r, tf_ref)) = refsol {
            if r.energy.abs() > 0.0 {
                plan.reference = Some(ReferenceGap {
                    energy: r.energy,
                    final_time: tf_ref,
                    gap: (plan.energy - r.energy) / r.energy.abs(),
                });
            }
        }
    }
    plan.solve_time_ms = started.elapsed().as_secs_f64() * 1e3;
    Ok(plan)
}
