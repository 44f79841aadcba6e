//! The spatial formulation, solved by a structured interior-point method (the default plan).
//!
//! Per node j the kinetic energy per mass E_j = w_j²/2, per segment constant acceleration
//! a_k = (E_{k+1} − E_k)/Δx_k and duration τ_k = 2Δx_k/(w_k + w_{k+1}) ([`physics`]): the
//! kinetic energy is exact (it telescopes) and there is no smoothing anywhere. The battery
//! energy Σ_k max(drive·N_k, regen·N_k) of the input work N_k is written with one epigraph
//! variable per segment ([`rows`]), so the efficiency step is exact. The same problem is the
//! convex reference of [`crate::plan::reference`] when the model has no `v` or `1/v` term and
//! no power limit applies; there the interior-point solution is the global optimum. With a
//! `v` term, power limits, or input limits on a power input the problem is non-convex and the
//! solution is a local optimum (see [`ipm`]).
//!
//! Steps: the greatest feasible profile gives T_min and the earliest passing time of every
//! node ([`greatest`]); a final time below T_min, or time windows that no plan can meet, give
//! status `infeasible` with the reason; T_f = T_min returns the greatest profile itself (the
//! only plan that fast); otherwise the interior-point method starts from the greatest profile
//! scaled by c² = T_min/T_f (time ≈ √(T_min T_f) < T_f, every node strictly inside its limit)
//! or from a given warm start, and its node energies are turned into a [`Plan`].
//!
//! Conventions of the returned plan: `t` are the node times, `nodeSpeed` the node speeds w_j,
//! `v` the segment mean speeds Δx_k/τ_k, `vdot` the constant accelerations a_k, `u` the
//! segment input (the constant force or torque, or the mean power), `power` the mean battery
//! power e_k/τ_k, and `energy` Σ e_k. A power input is not clipped at
//! [`crate::model::POWER_INPUT_MIN_SPEED`] here: the spatial work N_k is the exact integral of
//! the input's share of the acceleration, at every speed.

mod f2;
mod greatest;
pub(crate) mod ipm;
pub(crate) mod physics;
mod presolve;
pub(crate) mod rows;
mod start;
mod tridiag;

use super::planner::{Plan, PlanStatus};
use super::{Grid, Limits, Method};
use crate::data::Route;
use crate::model::Model;
use crate::Result;
pub use ipm::IpmSettings;
pub(crate) use ipm::IpmState;
use ipm::{Ipm, IpmStatus, Start};
use physics::{duration, speed, Physics};
use rows::{NodeWindow, Rows};
use web_time::Instant;

/// The problem data shared by the minimum time and the plans of one grid and model.
pub(crate) struct Setup {
    /// Model relations.
    pub ph: Physics,
    /// The segment rows of the grid, model and limits (global rows for T_f = 1 s, none for
    /// windows; [`Rows::at`] retargets them).
    pub rows: Rows,
    /// The rows the interior-point method solves: `rows` without those no profile within the
    /// node limits can make active ([`presolve`]).
    pub solve_rows: Rows,
    /// Node caps E_lim,j (fixed nodes: their value).
    pub cap: Vec<f64>,
    /// Fixed node energies (start, end, stops).
    pub fixed: Vec<Option<f64>>,
    /// The greatest feasible profile E^max.
    pub emax: Vec<f64>,
    /// Its node times t^min_j.
    pub tmin_nodes: Vec<f64>,
}

impl Setup {
    /// Validates the model for the formulation and computes the greatest profile.
    pub fn new(grid: &Grid, model: &Model, limits: &Limits) -> Result<Setup> {
        let ph = Physics::of(model)?;
        let n = grid.segments();
        let mut fixed = vec![None; n + 1];
        fixed[0] = Some(0.5 * grid.start_speed * grid.start_speed);
        fixed[n] = Some(0.5 * grid.end_speed * grid.end_speed);
        for &j in &grid.stops {
            fixed[j] = Some(0.0);
        }
        let cap: Vec<f64> = (0..=n)
            .map(|j| {
                fixed[j].unwrap_or_else(|| {
                    let l = grid.limit[j - 1].min(grid.limit[j]);
                    0.5 * l * l
                })
            })
            .collect();
        let rows = Rows::new(grid, &ph, limits, 1.0, &[]);
        let emax = greatest::greatest(grid, &ph, &rows, &cap, &fixed)?;
        let tmin_nodes = node_times(grid, &emax);
        let solve_rows =
            presolve::without_inactive(grid, &ph, &rows, &cap, &fixed, limits.accel_max);
        Ok(Setup {
            ph,
            rows,
            solve_rows,
            cap,
            fixed,
            emax,
            tmin_nodes,
        })
    }

    /// T_min = Σ τ_k(E^max) [s].
    pub fn min_time(&self) -> f64 {
        self.tmin_nodes[self.tmin_nodes.len() - 1]
    }
}

/// Node times of node energies `e`: t_0 = 0, t_{k+1} = t_k + τ_k.
pub(crate) fn node_times(grid: &Grid, e: &[f64]) -> Vec<f64> {
    let mut t = Vec::with_capacity(e.len());
    t.push(0.0);
    for k in 0..grid.segments() {
        let tau = duration(grid.dx[k], e[k], e[k + 1]).v;
        t.push(t[k] + tau);
    }
    t
}

/// The route's windows on the grid, and the least final time they allow, or the reason they
/// cannot be met.
fn windows(
    route: &Route,
    grid: &Grid,
    setup: &Setup,
) -> std::result::Result<(Vec<NodeWindow>, f64), String> {
    let mut out = Vec::new();
    for (i, w) in route.time_windows.iter().enumerate() {
        let Some(node) = grid.windows.get(i).copied().flatten() else {
            return Err(format!(
                "time window {} at x = {} m is outside the route (0, {}] m",
                i + 1,
                w.x,
                route.length()
            ));
        };
        if let (Some(e), Some(l)) = (w.earliest, w.latest) {
            if l < e {
                return Err(format!(
                    "time window {} at x = {} m closes (latest {l} s) before it opens \
                     (earliest {e} s)",
                    i + 1,
                    w.x
                ));
            }
        }
        out.push((
            i,
            NodeWindow {
                node,
                earliest: w.earliest,
                latest: w.latest,
            },
        ));
    }
    out.sort_by_key(|(_, w)| w.node);
    // earliest possible passing time, window by window (the greatest profile is fastest on
    // every stretch, and any later passing is reachable by driving slower before it)
    let t = &setup.tmin_nodes;
    let (mut at, mut node) = (0.0, 0);
    for (i, w) in &out {
        at = (at + t[w.node] - t[node]).max(w.earliest.unwrap_or(0.0));
        node = w.node;
        if let Some(l) = w.latest {
            if l < at * (1.0 - 1e-12) {
                return Err(format!(
                    "time window {} at x = {} m: its latest time {l} s is before the earliest \
                     the vehicle can pass there, {at:.3} s",
                    i + 1,
                    grid.x[w.node]
                ));
            }
        }
    }
    let least = at + t[t.len() - 1] - t[node];
    Ok((out.into_iter().map(|(_, w)| w).collect(), least))
}

/// Everything a spatial plan request needs beyond the grid.
pub(crate) struct Request<'a> {
    /// The route (for windows and the assembly).
    pub route: &'a Route,
    /// T_f; `None` = the minimum time.
    pub final_time: Option<f64>,
    /// Interior-point settings.
    pub settings: IpmSettings,
    /// Node speeds to start from (N + 1 values), if any.
    pub warm: Option<&'a [f64]>,
    /// The interior-point state of a nearby plan (same grid and limits, another final time) to
    /// start from, if any (it takes precedence over `warm`; ignored when its sizes differ).
    pub state: Option<&'a IpmState>,
}

/// Plans on `grid` by the spatial formulation (see the module doc).
pub(crate) fn plan(grid: &Grid, setup: &Setup, req: &Request) -> Result<Plan> {
    plan_state(grid, setup, req).map(|(p, _)| p)
}

/// [`plan`], with the interior-point method's final state when it ended `optimal` (for the
/// next row of a sweep, [`Request::state`]).
pub(crate) fn plan_state(
    grid: &Grid,
    setup: &Setup,
    req: &Request,
) -> Result<(Plan, Option<IpmState>)> {
    let started = Instant::now();
    let tmin = setup.min_time();
    let (wins, least, tf) = match feasible_final_time(req, grid, setup, started) {
        Ok(w) => w,
        Err(p) => return Ok((*p, None)),
    };
    let (rows, all) = (setup.solve_rows.at(tf, &wins), setup.rows.at(tf, &wins));
    if wins.is_empty() && tf <= tmin * (1.0 + 1e-9) {
        let (e, st) = (&setup.emax, PlanStatus::Optimal);
        let p = assemble(grid, &setup.ph, &all, e, tf, tmin, st, 0, started);
        return Ok((p, None));
    }
    let solve = Solve {
        grid,
        setup,
        req,
        rows: &rows,
        wins: &wins,
        tf,
    };
    let r = solve.run();
    let status = match r.status {
        IpmStatus::Optimal => PlanStatus::Optimal,
        IpmStatus::IterationLimit => PlanStatus::IterationLimit,
        IpmStatus::NumericalError => PlanStatus::NumericalError,
    };
    if r.e.iter().any(|v| !v.is_finite()) {
        let reason = Some("the interior-point iterates became non-finite".to_string());
        let mut p = Plan::infeasible(tf, least, reason, Method::Spatial, started);
        p.status = PlanStatus::NumericalError;
        return Ok((p, None));
    }
    let (e, it) = (&r.e, r.iterations);
    let mut plan = assemble(grid, &setup.ph, &all, e, tf, least, status, it, started);
    plan.reason = stop_reason(status, &req.settings, plan.constraint_violation);
    let state = (status == PlanStatus::Optimal).then_some(r.state);
    Ok((plan, state))
}

/// The grid's windows, the least final time they allow and the final time asked for (the least
/// one when none is given), or the `infeasible` plan saying why there is none.
fn feasible_final_time(
    req: &Request,
    grid: &Grid,
    setup: &Setup,
    started: Instant,
) -> std::result::Result<(Vec<NodeWindow>, f64, f64), Box<Plan>> {
    let tmin = setup.min_time();
    let (wins, least) = match windows(req.route, grid, setup) {
        Ok(w) => w,
        Err(reason) => {
            let tf = req.final_time.unwrap_or(tmin);
            let p = Plan::infeasible(tf, tmin, Some(reason), Method::Spatial, started);
            return Err(Box::new(p));
        }
    };
    let tf = req.final_time.unwrap_or(least);
    if tf < least * (1.0 - 1e-9) {
        let reason = if least > tmin * (1.0 + 1e-12) {
            format!("the time windows need at least {least:.3} s; the final time is {tf} s")
        } else {
            format!("the final time {tf} s is below the minimum time {tmin:.3} s")
        };
        let mut p = Plan::infeasible(tf, least, Some(reason), Method::Spatial, started);
        p.min_time = Some(least);
        return Err(Box::new(p));
    }
    Ok((wins, least, tf))
}

/// One solve of the rows of a request at final time `tf`.
struct Solve<'a> {
    grid: &'a Grid,
    setup: &'a Setup,
    req: &'a Request<'a>,
    rows: &'a Rows,
    wins: &'a [NodeWindow],
    tf: f64,
}

impl Solve<'_> {
    /// The start of the interior-point method when no state is given: the warm node speeds
    /// of the request, else one that passes each window inside it ([`start`]), else the
    /// greatest profile scaled to the final time; and which kind of start it is.
    fn start_point(&self) -> (Vec<f64>, Start) {
        let (grid, setup) = (self.grid, self.setup);
        let warm = self
            .req
            .warm
            .filter(|w| w.len() == grid.x.len() && w.iter().all(|v| v.is_finite() && *v >= 0.0));
        if let Some(w) = warm {
            return (w.iter().map(|v| 0.5 * v * v).collect(), Start::Speeds);
        }
        let within = (!self.wins.is_empty())
            .then(|| start::window_start(grid, setup, self.rows, self.wins, self.tf))
            .flatten();
        let start = within.unwrap_or_else(|| {
            let c2 = setup.min_time() / self.tf;
            setup.emax.iter().map(|e| e * c2).collect()
        });
        (start, Start::Cold)
    }

    /// The interior-point method on the rows, from the request's state or
    /// [`Solve::start_point`], and the convex–concave rounds after it when lower time bounds
    /// kept it from `optimal`.
    fn run(&self) -> ipm::IpmResult {
        let (grid, setup, rows, settings) = (self.grid, self.setup, self.rows, self.req.settings);
        let mut ipm = Ipm::new(grid, &setup.ph, rows, &setup.cap, &setup.fixed, settings);
        if !self.req.state.is_some_and(|st| ipm.start_from(st)) {
            let (start, kind) = self.start_point();
            ipm.start(&start, kind);
        }
        let mut r = ipm.run();
        // lower time bounds (non-convex): the run above drops their negative curvature and may
        // end near, not at, the optimum; the convex-concave rounds from its point finish it
        if rows.has_lower_time_bounds()
            && r.status != IpmStatus::Optimal
            && r.e.iter().all(|v| v.is_finite())
        {
            let polished = convex_concave(grid, setup, rows, settings, r.e.clone());
            if polished.status == IpmStatus::Optimal {
                let it = r.iterations + polished.iterations;
                r = polished;
                r.iterations = it;
            }
        }
        r
    }
}

/// The plan's reason for a status short of `optimal`, in words.
fn stop_reason(status: PlanStatus, settings: &IpmSettings, violation: f64) -> Option<String> {
    match status {
        PlanStatus::IterationLimit => Some(format!(
            "the interior-point method stopped at its iteration limit ({}) before its \
             tolerance; the plan is its last iterate (largest violation {violation:.1e})",
            settings.max_iterations
        )),
        PlanStatus::NumericalError => Some(format!(
            "the interior-point method stalled above its reduced tolerance ({:.0e}); the plan \
             is its best iterate (largest violation {violation:.1e})",
            settings.tolerance_reduced
        )),
        _ => None,
    }
}

/// Outer iterations of the convex–concave procedure at most.
pub const CCP_MAX_ROUNDS: usize = 6;
/// The procedure stops when no node energy moves by more than this share of its cap.
pub const CCP_TOLERANCE: f64 = 1e-3;

/// The interior-point method on a problem with lower time bounds (an `earliest` of a time
/// window: earliest − Σ τ_k(E) ≤ 0 is concave, since τ is convex in E), by the convex–concave
/// procedure: each round replaces those rows by their tangents at the last solution (a convex
/// inner approximation: its solutions meet the true rows) and solves it from the last point
/// (a warm start: σ, λ recentred); the rounds' energies never increase, and the procedure
/// stops at a fixed point (a KKT point of the true problem), after [`CCP_MAX_ROUNDS`], or when
/// a round does not end `optimal`. The iterations of all rounds are summed. The first tangent
/// point is `start`, which should meet the windows for the first round to be feasible (it is
/// the last iterate of the run without the windows' negative curvature).
fn convex_concave(
    grid: &Grid,
    setup: &Setup,
    rows: &Rows,
    settings: IpmSettings,
    start: Vec<f64>,
) -> ipm::IpmResult {
    let mut point = start;
    let mut iterations = 0;
    let mut round = 0;
    loop {
        let tangent = rows.with_tangents(grid, &point);
        let mut ipm = Ipm::new(
            grid,
            &setup.ph,
            &tangent,
            &setup.cap,
            &setup.fixed,
            settings,
        );
        ipm.start(&point, Start::Near);
        let mut r = ipm.run();
        iterations += r.iterations;
        round += 1;
        let moved =
            r.e.iter()
                .zip(&point)
                .zip(&setup.cap)
                .fold(0.0_f64, |m, ((a, b), c)| {
                    m.max((a - b).abs() / c.max(1e-12))
                });
        let done = r.status != IpmStatus::Optimal
            || moved <= CCP_TOLERANCE
            || round >= CCP_MAX_ROUNDS
            || r.e.iter().any(|v| !v.is_finite());
        if done {
            r.iterations = iterations;
            return r;
        }
        point.copy_from_slice(&r.e);
    }
}

/// Largest row value max(0, c_i(E)) over every row but the energy pieces: the relative
/// violation of each limit, of the final time and of the windows.
fn violation(grid: &Grid, ph: &Physics, rows: &Rows, e: &[f64], t: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for k in 0..grid.segments() {
        let (dx, e0, e1) = (grid.dx[k], e[k], e[k + 1]);
        let tau = duration(dx, e0, e1);
        let n = ph.work(dx, grid.slope[k], e0, e1, &tau).v;
        for r in rows.segment(k).iter().filter(|r| r.cs == 0.0) {
            worst = worst.max(greatest::row_value_of(r, n, tau.v, e0, e1));
        }
    }
    for (j, &v) in e.iter().enumerate() {
        let lim = grid.limit[j.saturating_sub(1)].min(grid.limit[j.min(grid.segments() - 1)]);
        worst = worst.max(speed(v) / lim - 1.0);
    }
    for g in &rows.global {
        worst = worst.max(g.sign * t[g.end] / rows.time_scale + g.r);
    }
    worst.max(0.0)
}

/// The plan of given node energies (the Clarabel reference's), assembled and checked like a
/// spatial plan at final time `tf` (the reference takes no time windows, so none are checked).
#[allow(clippy::too_many_arguments)]
#[cfg(not(target_arch = "wasm32"))]
pub(crate) fn assemble_energies(
    grid: &Grid,
    model: &Model,
    limits: &Limits,
    e: &[f64],
    tf: f64,
    tmin: f64,
    status: PlanStatus,
) -> Result<Plan> {
    let ph = Physics::of(model)?;
    let rows = Rows::new(grid, &ph, limits, tf, &[]);
    Ok(assemble(
        grid,
        &ph,
        &rows,
        e,
        tf,
        tmin,
        status,
        0,
        Instant::now(),
    ))
}

/// The plan of node energies `e` (see the module doc for its conventions).
#[allow(clippy::too_many_arguments)]
fn assemble(
    grid: &Grid,
    ph: &Physics,
    rows: &Rows,
    e: &[f64],
    final_time: f64,
    min_time: f64,
    status: PlanStatus,
    iterations: usize,
    started: Instant,
) -> Plan {
    let n = grid.segments();
    let t = node_times(grid, e);
    let constraint_violation = violation(grid, ph, rows, e, &t);
    let node_speed: Vec<f64> = e.iter().map(|&v| speed(v)).collect();
    let (mut v, mut vdot, mut u, mut power) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let mut energy = 0.0;
    for k in 0..n {
        let dx = grid.dx[k];
        let tau = duration(dx, e[k], e[k + 1]);
        let w = ph.work(dx, grid.slope[k], e[k], e[k + 1], &tau);
        let ek = ph.energy(w.v);
        energy += ek;
        v.push(dx / tau.v);
        vdot.push((e[k + 1] - e[k]) / dx);
        u.push(ph.input(dx, w.v, tau.v));
        power.push(ek / tau.v);
    }
    let base = Plan::base(status, Method::Spatial, final_time, min_time);
    Plan {
        x: grid.x.clone(),
        t,
        node_speed: Some(node_speed),
        v,
        vdot,
        u,
        peak_power: power
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
            .max(0.0),
        power,
        energy,
        iterations,
        constraint_violation,
        ..base.timed(started)
    }
}

/// Battery energy [J] of a driven trajectory by the planner's own energy function: the
/// samples (x_i, v_i) in time order, each stretch between two samples driven at constant
/// acceleration (w² linear in x), its energy max(drive·N, regen·N) of the input work N
/// exactly as a plan's segment ([`physics`]). Stretches without movement (x_{i+1} ≤ x_i,
/// standing still) cost nothing; the slope is the route's at each stretch's midpoint. For
/// comparing a recorded run with a plan on one energy function.
///
/// Errors: arrays of unequal length or with a non-finite value or a negative speed
/// (`INVALID_OPTION` naming `x`/`v`), a model the spatial formulation does not take.
pub fn trajectory_energy(route: &Route, model: &Model, x: &[f64], v: &[f64]) -> Result<f64> {
    if x.len() != v.len() {
        return Err(crate::Error::option(
            "v",
            format!("has {} values but x has {}", v.len(), x.len()),
        ));
    }
    if let Some(i) = (0..x.len()).find(|&i| !(x[i].is_finite() && v[i].is_finite() && v[i] >= 0.0))
    {
        return Err(crate::Error::option(
            "x",
            format!("sample {i}: x and v must be finite and v ≥ 0"),
        ));
    }
    let ph = Physics::of(model)?;
    let mut energy = 0.0;
    for i in 1..x.len() {
        let dx = x[i] - x[i - 1];
        if dx <= 0.0 {
            continue;
        }
        let (e0, e1) = (0.5 * v[i - 1] * v[i - 1], 0.5 * v[i] * v[i]);
        let alpha = route.slope_at(x[i - 1] + 0.5 * dx);
        let tau = duration(dx, e0, e1);
        energy += ph.energy(ph.work(dx, alpha, e0, e1, &tau).v);
    }
    Ok(energy)
}
