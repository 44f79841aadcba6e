//! Final-time sweep (paper table TruckEnergy): plans at T_f = (1 + s_i) T_min.

use super::grid::Grid;
#[cfg(not(target_arch = "wasm32"))]
use super::options::Objective;
use super::options::{Method, PlanOptions, SweepOptions};
#[cfg(not(target_arch = "wasm32"))]
use super::planner::plan_on_grid;
use super::planner::{
    check_common, check_objective, plan_reference, plan_spatial_from, Plan, PlanStatus,
};
use super::spatial;
#[cfg(not(target_arch = "wasm32"))]
use super::temporal::SqpResult;
#[cfg(not(target_arch = "wasm32"))]
use super::{min_time, reference};
use crate::data::Route;
use crate::model::Model;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// J → kWh.
const KWH: f64 = 1.0 / 3.6e6;

/// One row of the sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SweepRow {
    /// Slowdown s.
    pub slowdown: f64,
    /// T_f = (1 + s) T_min [s].
    pub final_time: f64,
    /// Solver outcome.
    pub status: PlanStatus,
    /// Battery energy [J].
    pub energy: f64,
    /// Battery energy [kWh].
    pub energy_kwh: f64,
    /// Energy over the energy of the first row (the T_min row when s_0 = 0).
    pub relative_energy: f64,
    /// Peak battery power [W].
    pub peak_power: f64,
    /// 1 − peak / peak of the first row.
    pub peak_power_reduction: f64,
    /// SQP iterations of this row.
    pub iterations: usize,
    /// Solve time of this row [ms].
    pub solve_time_ms: f64,
    /// Gap to the global reference, when computed.
    pub gap: Option<f64>,
    /// The plan itself.
    pub plan: Plan,
}

/// The sweep result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Sweep {
    /// T_min [s].
    pub min_time: f64,
    /// One row per slowdown, in the given order.
    pub rows: Vec<SweepRow>,
}

/// Plans at each T_f = (1 + s_i) T_min, warm-starting each row from the previous plan (scaled
/// to the new final time), and calls `progress(done, total)` after T_min and after each row.
/// Errors: bad route/model/limits/spacing, or a slowdown that is negative or not finite
/// (`slowdowns[i]`).
pub fn sweep_final_time(
    route: &Route,
    model: &Model,
    opts: &SweepOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Sweep> {
    check_common(model, &opts.limits)?;
    for (i, s) in opts.slowdowns.iter().enumerate() {
        if !(s.is_finite() && *s >= 0.0) {
            return Err(Error::option(
                format!("slowdowns[{i}]"),
                format!("must be a finite number ≥ 0, got {s}"),
            ));
        }
    }
    let grid = Grid::new(route, opts.spacing)?;
    let total = opts.slowdowns.len() + 1;
    let base = PlanOptions {
        limits: opts.limits,
        objective: opts.objective,
        spacing: opts.spacing,
        reference: opts.reference,
        method: opts.method,
        ..PlanOptions::default()
    };
    check_objective(&base)?;
    #[cfg(target_arch = "wasm32")]
    if base.reference {
        return Err(super::planner::reference_unavailable("reference"));
    }
    let mut rows: Vec<SweepRow> = Vec::with_capacity(opts.slowdowns.len());
    let (mut solver, tmin) = RowSolver::new(route, &grid, model, &base)?;
    progress(1, total);
    for (i, &s) in opts.slowdowns.iter().enumerate() {
        let p = solver.solve((1.0 + s) * tmin)?;
        let (e0, p0) = rows
            .first()
            .map_or((p.energy, p.peak_power), |r| (r.energy, r.peak_power));
        rows.push(SweepRow {
            slowdown: s,
            final_time: p.final_time,
            status: p.status,
            energy: p.energy,
            energy_kwh: p.energy * KWH,
            relative_energy: if e0 != 0.0 { p.energy / e0 } else { 1.0 },
            peak_power: p.peak_power,
            peak_power_reduction: if p0 != 0.0 {
                1.0 - p.peak_power / p0
            } else {
                0.0
            },
            iterations: p.iterations,
            solve_time_ms: p.solve_time_ms,
            gap: p.reference.map(|r| r.gap),
            plan: p,
        });
        progress(i + 2, total);
    }
    Ok(Sweep {
        min_time: tmin,
        rows,
    })
}

/// What every row of a sweep shares: the route, its grid, the model and the options without
/// a final time.
struct Problem<'a> {
    route: &'a Route,
    grid: &'a Grid,
    model: &'a Model,
    base: &'a PlanOptions,
}

impl Problem<'_> {
    /// The base options at final time `tf`.
    fn at(&self, tf: f64) -> PlanOptions {
        PlanOptions {
            final_time: Some(tf),
            ..self.base.clone()
        }
    }
}

/// Solves the rows of a sweep by one method, each warm-started from the previous one: the
/// spatial method from its node speeds, or from the previous row's whole interior-point state
/// (E, ŝ, every slack and multiplier, [`spatial::IpmState`]) when it ended optimal (one
/// greatest-profile pass for all rows), the temporal
/// one from its segment speeds (one minimum-time solve and one reference minimum time).
enum RowSolver<'a> {
    /// A route with signals or dwell: each row is a full traffic plan (the search of greens
    /// starts afresh at each final time).
    Traffic(Problem<'a>),
    Spatial {
        p: Problem<'a>,
        setup: Box<spatial::Setup>,
        warm: Option<Vec<f64>>,
        state: Option<Box<spatial::IpmState>>,
    },
    #[cfg(not(target_arch = "wasm32"))]
    Temporal {
        p: Problem<'a>,
        mt: SqpResult,
        ref_min: Option<f64>,
        warm: Option<Vec<f64>>,
    },
}

impl<'a> RowSolver<'a> {
    fn new(
        route: &'a Route,
        grid: &'a Grid,
        model: &'a Model,
        base: &'a PlanOptions,
    ) -> Result<(RowSolver<'a>, f64)> {
        let p = Problem {
            route,
            grid,
            model,
            base,
        };
        #[cfg(target_arch = "wasm32")]
        if base.method == Method::Temporal {
            return Err(super::planner::temporal_unavailable());
        }
        #[cfg(not(target_arch = "wasm32"))]
        if base.method == Method::Temporal {
            let (lim, tol, max_it) = (&base.limits, base.tolerance, base.max_iterations);
            let mt = min_time::solve(grid, model, lim, tol, max_it)?;
            let tmin = grid.dx.iter().zip(&mt.v).map(|(d, v)| d / v).sum();
            // the reference's own minimum time, solved once for every row
            let ref_min = (base.objective == Objective::Energy || base.reference)
                .then(|| reference::solve(grid, model, lim, None))
                .flatten()
                .map(|r| r.time);
            let warm = None;
            return Ok((
                RowSolver::Temporal {
                    p,
                    mt,
                    ref_min,
                    warm,
                },
                tmin,
            ));
        }
        if route.has_traffic() {
            let (lim, dx, method) = (&base.limits, base.spacing, base.method);
            let tmin = super::minimum_time_by(route, model, lim, dx, method)?.time;
            return Ok((RowSolver::Traffic(p), tmin));
        }
        let setup = Box::new(spatial::Setup::new(grid, model, &base.limits)?);
        let tmin = setup.min_time();
        let (warm, state) = (None, None);
        Ok((
            RowSolver::Spatial {
                p,
                setup,
                warm,
                state,
            },
            tmin,
        ))
    }

    fn solve(&mut self, final_time: f64) -> Result<Plan> {
        match self {
            RowSolver::Traffic(p) => super::plan_speed(p.route, p.model, &p.at(final_time)),
            RowSolver::Spatial {
                p,
                setup,
                warm,
                state,
            } => {
                let o = PlanOptions {
                    warm_start: warm.take(),
                    ..p.at(final_time)
                };
                let plan = if o.method == Method::Reference {
                    plan_reference(p.route, p.grid, p.model, &o)?
                } else {
                    let from = state.as_deref();
                    let (plan, next) =
                        plan_spatial_from(p.route, p.grid, p.model, setup, &o, from)?;
                    *state = next.map(Box::new);
                    plan
                };
                // the minimum-time plan (no iterations: the greatest profile) sits on every
                // bound, a worse start than a cold one (case A at 10 m, the 1 % row: 21
                // iterations from it, 13 cold)
                *warm = (plan.iterations > 0)
                    .then(|| plan.node_speed.clone())
                    .flatten();
                Ok(plan)
            }
            #[cfg(not(target_arch = "wasm32"))]
            RowSolver::Temporal {
                p,
                mt,
                ref_min,
                warm,
            } => {
                let o = p.at(final_time);
                let start = Some((&*mt, warm.as_deref()));
                let plan = plan_on_grid(p.route, p.grid, p.model, &o, start, *ref_min)?;
                if plan.status != PlanStatus::Infeasible {
                    *warm = Some(plan.v.clone());
                }
                Ok(plan)
            }
        }
    }
}
