//! The planner's entry points and result type.

#[cfg(not(target_arch = "wasm32"))]
use super::evaluate::evaluate;
use super::grid::Grid;
#[cfg(not(target_arch = "wasm32"))]
use super::min_time;
use super::options::{Method, Objective, PlanOptions};
#[cfg(not(target_arch = "wasm32"))]
use super::reference;
#[cfg(not(target_arch = "wasm32"))]
use super::temporal::{default_gamma, Goal, Problem, SqpResult, SqpSettings, SqpStatus};
use super::traffic::{self, SignalCrossing, SignalSearch};
use super::{spatial, Limits};
use crate::data::Route;
use crate::model::{Model, PayloadNote};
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
    /// The formulation that computed the plan.
    pub method: Method,
    /// Requested final time T_f [s] (the minimum time when none was given).
    pub final_time: f64,
    /// Minimum time T_min [s] of this route, model and limits.
    pub min_time: Option<f64>,
    /// Node positions [m].
    pub x: Vec<f64>,
    /// Node times [s], t_0 = 0.
    pub t: Vec<f64>,
    /// Node speeds w_j [m/s] (N + 1 values) of a spatial plan, in which each segment has
    /// constant acceleration between them; `None` for the temporal method (segment speeds).
    pub node_speed: Option<Vec<f64>>,
    /// Segment speeds Δx_k/h_k [m/s].
    pub v: Vec<f64>,
    /// Segment accelerations [m/s²].
    pub vdot: Vec<f64>,
    /// Segment inputs u = π(v, v̇, α) (unit of the model input).
    pub u: Vec<f64>,
    /// Segment battery power η(P) P [W] (exact efficiency step).
    pub power: Vec<f64>,
    /// Battery energy Σ η(P) P h [J], with the drive-train losses of an EV preset model
    /// (see `loss_energy`).
    pub energy: f64,
    /// The part of `energy` [J] that the drive-train losses of a split-power model
    /// (`model.losses`: regeneration fade, ohmic loss) add; they are booked after the
    /// optimisation, which minimises the lossless energy. `None`: the model has no losses.
    #[serde(default)]
    pub loss_energy: Option<f64>,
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
    /// Why the plan is `infeasible` (or why the solver stopped), in words; `None` otherwise.
    pub reason: Option<String>,
    /// Dwell [s] at each node (N + 1 values: the vehicle arrives at node j at `t[j]` and
    /// leaves at `t[j] + dwell[j]`); empty when the route's stops have no dwell.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dwell: Vec<f64>,
    /// Each traffic signal's crossing and the green it falls in (route order); empty without
    /// signals.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub signals: Vec<SignalCrossing>,
    /// How the greens were chosen (routes with signals).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub signal_search: Option<SignalSearch>,
    /// The payload the plan was made for (`PlanOptions::payload`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload: Option<PayloadNote>,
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

#[cfg(not(target_arch = "wasm32"))]
fn status_of(s: SqpStatus) -> PlanStatus {
    match s {
        SqpStatus::Optimal => PlanStatus::Optimal,
        SqpStatus::IterationLimit => PlanStatus::IterationLimit,
        SqpStatus::NumericalError => PlanStatus::NumericalError,
    }
}

#[cfg(not(target_arch = "wasm32"))]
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
    let base = Plan::base(status, Method::Temporal, final_time, min_time);
    Ok(Plan {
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
        ..base.timed(started)
    })
}

#[cfg(not(target_arch = "wasm32"))]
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

impl Plan {
    /// An `infeasible` plan (empty arrays) with its minimum time and reason.
    /// A plan with its outcome and times and nothing else: no trajectory, zero energy, no
    /// annotations (the trajectory's fields are filled by whoever solved it).
    pub(crate) fn base(status: PlanStatus, method: Method, final_time: f64, min_time: f64) -> Plan {
        Plan {
            status,
            method,
            final_time,
            min_time: Some(min_time),
            x: vec![],
            t: vec![],
            node_speed: None,
            v: vec![],
            vdot: vec![],
            u: vec![],
            power: vec![],
            energy: 0.0,
            peak_power: 0.0,
            iterations: 0,
            constraint_violation: 0.0,
            solve_time_ms: 0.0,
            reference: None,
            loss_energy: None,
            reason: None,
            dwell: Vec::new(),
            signals: Vec::new(),
            signal_search: None,
            payload: None,
        }
    }

    /// The plan with its solve time: the time since `started` [ms].
    pub(crate) fn timed(self, started: Instant) -> Plan {
        Plan {
            solve_time_ms: started.elapsed().as_secs_f64() * 1e3,
            ..self
        }
    }

    pub(crate) fn infeasible(
        final_time: f64,
        min_time: f64,
        reason: Option<String>,
        method: Method,
        started: Instant,
    ) -> Plan {
        Plan {
            reason,
            method,
            ..infeasible(final_time, min_time, 0, started)
        }
    }
}

fn infeasible(final_time: f64, min_time: f64, iterations: usize, started: Instant) -> Plan {
    let base = Plan::base(
        PlanStatus::Infeasible,
        Method::Temporal,
        final_time,
        min_time,
    );
    Plan {
        iterations,
        reason: Some(format!(
            "the final time {final_time} s is below the minimum time {min_time:.3} s"
        )),
        ..base.timed(started)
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
    if o.max_signal_plans == 0 {
        return Err(Error::option("maxSignalPlans", "must be at least 1"));
    }
    o.ipm.validate()?;
    check_objective(o)?;
    #[cfg(target_arch = "wasm32")]
    if o.reference {
        return Err(reference_unavailable("reference"));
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

/// The pseudo-power objective is the temporal method's (paper section 6.4).
pub(crate) fn check_objective(o: &PlanOptions) -> Result<()> {
    if o.objective == Objective::PseudoPower && o.method != Method::Temporal {
        return Err(Error::option(
            "objective",
            "\"pseudoPower\" is an objective of method \"temporal\" (paper section 6.4)",
        ));
    }
    Ok(())
}

/// Minimum time T_min of `route` for `model` under `limits` at grid `spacing` [m] by the
/// spatial formulation (the greatest feasible profile, [`super::spatial`]). Time windows are
/// not part of it (a plan reports the least final time they allow as its `minTime`).
/// Errors: bad route, model, limits or spacing (typed, naming the field), or limits no
/// profile can meet.
pub fn minimum_time(
    route: &Route,
    model: &Model,
    limits: &Limits,
    spacing: f64,
) -> Result<MinTime> {
    minimum_time_by(route, model, limits, spacing, Method::Spatial)
}

/// [`minimum_time`] by a given formulation: `temporal` is the paper's (passes and an SQP
/// refinement, [`super::min_time`]); `reference` is the spatial one.
pub fn minimum_time_by(
    route: &Route,
    model: &Model,
    limits: &Limits,
    spacing: f64,
    method: Method,
) -> Result<MinTime> {
    let started = Instant::now();
    check_common(model, limits)?;
    if route.has_traffic() {
        // the traffic layer's plan at the least final time (plan_speed's own branch)
        let opts = PlanOptions {
            limits: *limits,
            spacing,
            method,
            ..PlanOptions::default()
        };
        let plan = plan_speed(route, model, &opts)?;
        let time = plan.min_time.unwrap_or(plan.final_time);
        return Ok(MinTime { time, plan });
    }
    let grid = Grid::new(route, spacing)?;
    if method != Method::Temporal {
        let setup = spatial::Setup::new(&grid, model, limits)?;
        let req = spatial::Request {
            route: &Route {
                time_windows: Vec::new(),
                ..route.clone()
            },
            final_time: None,
            settings: spatial::IpmSettings::default(),
            warm: None,
            state: None,
        };
        let plan = spatial::plan(&grid, &setup, &req)?;
        return Ok(MinTime {
            time: setup.min_time(),
            plan,
        });
    }
    temporal_minimum_time(route, &grid, model, limits, started)
}

/// The temporal method's minimum time ([`super::min_time`]: passes and an SQP refinement).
#[cfg(not(target_arch = "wasm32"))]
fn temporal_minimum_time(
    route: &Route,
    grid: &Grid,
    model: &Model,
    limits: &Limits,
    started: Instant,
) -> Result<MinTime> {
    let r = min_time::solve(grid, model, limits, 1e-6, 100)?;
    let t = times_of(grid, &r.v);
    let tmin = t[t.len() - 1];
    let plan = assemble(
        route,
        grid,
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

#[cfg(target_arch = "wasm32")]
fn temporal_minimum_time(
    _: &Route,
    _: &Grid,
    _: &Model,
    _: &Limits,
    _: Instant,
) -> Result<MinTime> {
    Err(temporal_unavailable())
}

/// `method: "temporal"` is not compiled into the npm package (see [`super`]).
#[cfg(target_arch = "wasm32")]
pub(crate) fn temporal_unavailable() -> Error {
    Error::option(
        "method",
        "\"temporal\" (the paper's SQP) is not in the npm package: it reproduces the paper in \
         Rust (cargo run --example paper); use \"spatial\" (the default) or \"reference\"",
    )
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
    if let Some(payload) = opts.payload {
        let (loaded, note) = model.with_payload(payload, opts.vehicle_mass)?;
        let o = PlanOptions {
            payload: None,
            vehicle_mass: None,
            ..opts.clone()
        };
        let mut plan = plan_speed(route, &loaded, &o)?;
        plan.payload = Some(note);
        return Ok(plan);
    }
    check_options(opts)?;
    check_common(model, &opts.limits)?;
    if route.has_traffic() {
        route.validate()?;
        check_traffic_method(opts.method)?;
        return traffic::plan(route, model, opts);
    }
    let grid = Grid::new(route, opts.spacing)?;
    match opts.method {
        Method::Spatial => {
            let setup = spatial::Setup::new(&grid, model, &opts.limits)?;
            plan_spatial(route, &grid, model, &setup, opts)
        }
        Method::Reference => plan_reference(route, &grid, model, opts),
        #[cfg(not(target_arch = "wasm32"))]
        Method::Temporal => plan_on_grid(route, &grid, model, opts, None, None),
        #[cfg(target_arch = "wasm32")]
        Method::Temporal => Err(temporal_unavailable()),
    }
}

/// Signals, dwell and timetables are planned by the spatial method only.
fn check_traffic_method(method: Method) -> Result<()> {
    if method == Method::Spatial {
        return Ok(());
    }
    Err(Error::option(
        "method",
        "a route with signals, or stops with dwell or a timetable, is planned by method \
         \"spatial\" (the default) only",
    ))
}

/// `method: "reference"` and `reference: true` (the Clarabel certificate) are not compiled
/// into the npm package (see [`super`]).
#[cfg(target_arch = "wasm32")]
pub(crate) fn reference_unavailable(field: &str) -> Error {
    Error::option(
        field,
        "the Clarabel certificate (method \"reference\", reference: true) is not in the npm \
         package, to keep it small: the spatial planner's agreement with it is tested in Rust \
         (cargo test); use method \"spatial\" (the default)",
    )
}

#[cfg(target_arch = "wasm32")]
pub(crate) fn plan_reference(_: &Route, _: &Grid, _: &Model, _: &PlanOptions) -> Result<Plan> {
    Err(reference_unavailable("method"))
}

/// The spatial problem as a conic program on Clarabel (`method: "reference"`): T_f as given
/// (its own minimum time when none), the plan assembled like a spatial one.
#[cfg(not(target_arch = "wasm32"))]
pub(crate) fn plan_reference(
    route: &Route,
    grid: &Grid,
    model: &Model,
    opts: &PlanOptions,
) -> Result<Plan> {
    let started = Instant::now();
    let unsupported = || Error::InvalidModel {
        message: "method `reference` needs a force or torque model (input term `u`)".into(),
    };
    if !route.time_windows.is_empty() {
        return Err(Error::option(
            "method",
            "`reference` does not take time windows; use `spatial`",
        ));
    }
    let limits = &opts.limits;
    let tmin = reference::solve(grid, model, limits, None)
        .ok_or_else(unsupported)?
        .time;
    let tf = opts.final_time.unwrap_or(tmin);
    if tf < tmin * (1.0 - 1e-7) {
        return Ok(Plan::infeasible(tf, tmin, None, Method::Reference, started));
    }
    let r = reference::solve(grid, model, limits, Some(tf.max(tmin))).ok_or_else(unsupported)?;
    let status = if r.status == super::conic::ConicStatus::Solved {
        PlanStatus::Optimal
    } else {
        PlanStatus::NumericalError
    };
    let mut p = spatial::assemble_energies(grid, model, limits, &r.e, tf, tmin, status)?;
    p.method = Method::Reference;
    p.solve_time_ms = started.elapsed().as_secs_f64() * 1e3;
    Ok(p)
}

/// A spatial plan on a prepared grid and setup, with the Clarabel certificate when asked.
pub(crate) fn plan_spatial(
    route: &Route,
    grid: &Grid,
    model: &Model,
    setup: &spatial::Setup,
    opts: &PlanOptions,
) -> Result<Plan> {
    plan_spatial_from(route, grid, model, setup, opts, None).map(|(p, _)| p)
}

/// [`plan_spatial`] started from the interior-point state of a nearby plan (a sweep's previous
/// row), returning its own final state for the next one.
pub(crate) fn plan_spatial_from(
    route: &Route,
    grid: &Grid,
    model: &Model,
    setup: &spatial::Setup,
    opts: &PlanOptions,
    state: Option<&spatial::IpmState>,
) -> Result<(Plan, Option<spatial::IpmState>)> {
    let started = Instant::now();
    let req = spatial::Request {
        route,
        final_time: opts.final_time,
        settings: opts.ipm,
        warm: opts.warm_start.as_deref(),
        state,
    };
    let (mut plan, state) = spatial::plan_state(grid, setup, &req)?;
    super::losses::book_drive_losses(&mut plan, model, &grid.slope);
    #[cfg(not(target_arch = "wasm32"))]
    if opts.reference && plan.status != PlanStatus::Infeasible && route.time_windows.is_empty() {
        if let Some(r) = reference::solve(grid, model, &opts.limits, Some(plan.final_time))
            .filter(|r| r.status == super::conic::ConicStatus::Solved && r.energy != 0.0)
        {
            plan.reference = Some(ReferenceGap {
                energy: r.energy,
                final_time: plan.final_time,
                gap: (plan.energy - r.energy) / r.energy.abs(),
            });
        }
    }
    plan.solve_time_ms = started.elapsed().as_secs_f64() * 1e3;
    Ok((plan, state))
}

#[cfg(not(target_arch = "wasm32"))]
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
        settings: SqpSettings::default(),
    };
    let refsol = (goal == Goal::Energy || opts.reference)
        .then(|| reference_at(grid, model, limits, tf, tmin, ref_min_time))
        .flatten();
    let start = start_speeds(
        grid,
        tf,
        tmin,
        mt,
        warm,
        refsol.as_ref().filter(|_| goal == Goal::Energy),
    );
    let r = prob.solve(&start);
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

#[cfg(not(target_arch = "wasm32"))]
/// The convex reference (force/torque models) at the final time matching `tf`: T_ref,min ·
/// tf/T_min with T_ref,min from `ref_min_time` or solved; with that final time. `None` when
/// the model has no reference or it is not solved.
fn reference_at(
    grid: &Grid,
    model: &Model,
    limits: &Limits,
    tf: f64,
    tmin: f64,
    ref_min_time: Option<f64>,
) -> Option<(reference::RefSolution, f64)> {
    ref_min_time
        .or_else(|| reference::solve(grid, model, limits, None).map(|r| r.time))
        .and_then(|rmin| {
            let tf_ref = rmin * tf / tmin;
            reference::solve(grid, model, limits, Some(tf_ref))
                .filter(|r| r.status == super::conic::ConicStatus::Solved)
                .map(|r| (r, tf_ref))
        })
}

#[cfg(not(target_arch = "wasm32"))]
/// The SQP's start: the reference's segment mean speeds (w_k + w_{k+1})/2 rescaled so that
/// Σ Δx/v = T_f, near the optimum; else the previous sweep row `warm` (slowed to T_f, never
/// sped up) or the minimum-time profile scaled by T_min/T_f.
fn start_speeds(
    grid: &Grid,
    tf: f64,
    tmin: f64,
    mt: &SqpResult,
    warm: Option<&[f64]>,
    refsol: Option<&(reference::RefSolution, f64)>,
) -> Vec<f64> {
    if let Some((r, _)) = refsol {
        let w: Vec<f64> = grid.dx.iter().zip(&r.tau).map(|(d, t)| d / t).collect();
        let tw: f64 = grid.dx.iter().zip(&w).map(|(d, v)| d / v).sum();
        let c = tw / tf;
        return w.iter().map(|v| v * c).collect();
    }
    match warm {
        Some(w) if w.len() == mt.v.len() => {
            let tw: f64 = grid.dx.iter().zip(w).map(|(d, v)| d / v).sum();
            let c = (tw / tf).min(1.0);
            w.iter().map(|v| v * c).collect()
        }
        _ => mt.v.iter().map(|v| v * tmin / tf).collect(),
    }
}
