//! Temporal optimisation (paper section 6.3, eq. TO) by sequential quadratic programming.
//!
//! **Variables.** Segment speeds v_k = Δx_k/h_k (see [`super::discretise`]), bounded by
//! v_floor,k ≤ v_k ≤ v_lim,k with v_floor,k = 0.01 v_lim,k, and ≥ 1 m/s for a power-input
//! model (see [`speed_floor`]); a positive floor keeps every h_k finite (the paper's 0 ≤ v_k).
//!
//! **Problem.** min f(v) = Σ_k η_γ(u_k) P_mech(u_k, v_k) h_k (or the pseudo-power
//! Σ η_γ(v̇_k) v̇_k Δx_k, or the time Σ h_k) subject to, per transition (start and segments),
//! |v̇| ≤ v̇_lim, u_min ≤ u ≤ u_max, P_min ≤ P_mech ≤ P_max, and Σ_k Δx_k/v_k ≤ T_f. Every
//! constraint is normalised by its limit, so violations are relative.
//!
//! **Efficiency smoothing.** η_γ(u) = ½(θ7+θ8) + ½(θ7−θ8) tanh(γu) with, by default,
//! γ = 10/u_scale, u_scale = max(|u_min|, |u_max|) when input limits are given, otherwise
//! max(|P_min|, |P_max|) for a power-input model with power limits, otherwise the input that
//! accelerates at v̇_lim on the flat at the largest speed limit; for the pseudo-power objective
//! (η of v̇) u_scale = v̇_lim. tanh(10) ≈ 1 − 4·10⁻⁹: the step is sharp at the limit and smooth
//! within 10 % of it.
//!
//! **SQP (Sℓ1QP).** At iterate v the QP in the step d is
//!
//! ```text
//! min ½ dᵀB d + ∇f·d + μ Σ_i t_i
//! s.t. lo_i − t_i ≤ g_i + ∇g_i·d ≤ hi_i + t_i,  t_i ≥ 0     (elastic slack, violated rows)
//!      v_floor ≤ v + d ≤ v_lim,   |d_k| ≤ ρ v_lim,k            (bounds and trust region)
//! ```
//!
//! B is the Hessian of the Lagrangian (objective plus the previous QP's multipliers times the
//! constraint Hessians), assembled from 2×2 blocks per transition, each projected onto the
//! positive semidefinite cone (a global diagonal shift was tried: the tanh of η makes the raw
//! Hessian strongly indefinite and the shift stalls the steps), so B is tridiagonal and PSD,
//! plus a small multiple of its mean diagonal; derivatives are central finite differences of
//! the exact local relations (any model form, including the power-input kink at 1 m/s). The QP
//! is solved by Clarabel (sparse LDLᵀ: the KKT matrix is banded) to a loose tolerance (the
//! step needs only the local model's accuracy). Rows are screened: a constraint whose value
//! cannot come within a margin plus a multiple of its linear reach Σ|∂g/∂v_i| ρ v_lim,i of a
//! bound, and had no multiplier, is left out of the QP (the merit and the stop still check
//! every constraint exactly); only rows violated at d = 0 get an elastic slack, the others
//! (and the time row when it holds) are hard, so d = 0 is always feasible and the QP shrinks
//! to the speeds plus the near-active rows once the iterate is feasible. The merit is the
//! exact ℓ1 penalty φ = f + μ Σ violations; a step is accepted when the actual merit
//! reduction is at least a share of the QP's predicted reduction; otherwise a **second-order
//! correction** is tried once (the QP re-solved with the constraint offsets g(v + d) − ∇g·d,
//! against the Maratos effect of the bilinear accelerations) under the same test. ρ grows
//! after a very good step on the trust-region boundary and shrinks to a share of ‖d‖ after a
//! rejection; μ grows when a QP cannot remove most of the current violation, up to a cap.
//! Every such number is a field of [`SqpSettings`], with its default documented there.
//!
//! **Stop.** `optimal` when the iterate violates no constraint by more than `tolerance`
//! (relative), the step is inside the trust region and either the predicted reduction is
//! below tolerance·max(1, |φ|) (φ is scaled so that f ≈ 1 at the start: the remaining
//! first-order energy improvement is below `tolerance` relative) or the step is below
//! `small_step`·tolerance·v_lim; `iterationLimit` after `maxIterations` QPs;
//! `numericalError` when `max_qp_failures` QPs in a row fail or the trust region collapses at
//! an infeasible point. The start point must be given by the caller (a scaled minimum-time
//! profile is feasible, see [`super::min_time`]).

mod linearise;
mod qp;
mod relations;
mod settings;
mod sqp;

pub(crate) use settings::SqpSettings;

use super::discretise::{planning_inverse, Local};
use super::grid::Grid;
use super::limits::Limits;
use crate::model::{Model, POWER_INPUT_MIN_SPEED};

/// What is minimised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Goal {
    /// Σ η_γ(u) P_mech h.
    Energy,
    /// Σ η_γ(v̇) v̇ Δx.
    PseudoPower,
    /// Σ h.
    Time,
}

/// Outcome of the SQP.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SqpStatus {
    /// Converged.
    Optimal,
    /// Iteration limit.
    IterationLimit,
    /// QP failures or trust-region collapse.
    NumericalError,
}

/// Result of the SQP.
#[derive(Debug, Clone)]
pub(crate) struct SqpResult {
    /// Segment speeds.
    pub v: Vec<f64>,
    /// Outcome.
    pub status: SqpStatus,
    /// QPs solved.
    pub iterations: usize,
    /// Largest relative violation at `v`.
    pub violation: f64,
}

/// A temporal-optimisation problem on a grid.
pub(crate) struct Problem<'a> {
    pub grid: &'a Grid,
    pub model: &'a Model,
    pub limits: Limits,
    pub goal: Goal,
    pub gamma: f64,
    pub final_time: Option<f64>,
    pub tolerance: f64,
    pub max_iterations: usize,
    /// Tuning of the SQP.
    pub settings: SqpSettings,
    /// Mean segment length Σ Δx_k / N [m] ([`Grid::mean_spacing`]), the "typical segment" of
    /// η's argument scale (kept here: every objective evaluation needs it).
    pub mean_dx: f64,
}

/// The default γ rule (see the module documentation).
pub(crate) fn default_gamma(grid: &Grid, model: &Model, limits: &Limits, goal: Goal) -> f64 {
    if goal == Goal::PseudoPower {
        return 10.0 / limits.accel_max;
    }
    let scale = limits
        .input_scale()
        .or_else(|| {
            (model.input == crate::model::InputKind::Power)
                .then(|| limits.power_scale())
                .flatten()
        })
        .unwrap_or_else(|| {
            let vmax = grid.limit.iter().copied().fold(0.0, f64::max);
            model.inverse(vmax, limits.accel_max, 0.0).abs()
        });
    if scale.is_finite() && scale > 0.0 {
        10.0 / scale
    } else {
        1.0
    }
}

/// Inertial work [J] of a transition with acceleration `l.vdot` at segment speed `speed`,
/// counted at the transition's mean speed `mean` (trapezoid): the input increment over the
/// coasting input, π(v, v̇, α) − π(v, 0, α), delivers P_mech(·, v)·mean/v over the duration.
/// For a force model this is m v̇ (v_prev + v_next)/2 · h = ½ m (v_next² − v_prev²): kinetic
/// energy telescopes exactly along the route.
pub(crate) fn inertial_work(model: &Model, l: &Local, speed: f64, mean: f64, alpha: f64) -> f64 {
    let u0 = planning_inverse(model, speed, 0.0, alpha);
    model.mech_power(l.u - u0, speed) * (mean / speed) * l.h
}

/// Work [J] of segment k: resistance work at the segment speed plus the inertial work of the
/// transition to the next segment at the mean of the two speeds (see [`inertial_work`]).
pub(crate) fn segment_work(model: &Model, l: &Local, speed: f64, mean: f64, alpha: f64) -> f64 {
    let u0 = planning_inverse(model, speed, 0.0, alpha);
    model.mech_power(u0, speed) * l.h + inertial_work(model, l, speed, mean, alpha)
}

/// Least segment speed [m/s]: 1 % of the segment limit, and for a power-input model at least
/// [`POWER_INPUT_MIN_SPEED`] (below it the model's force cap u/1 m/s makes P_mech ≠ F·v and
/// the energy meaningless), unless the limit itself is lower.
pub(crate) fn speed_floor(model: &Model, limit: f64) -> f64 {
    let f = 0.01 * limit;
    if model.input_term() == crate::model::Term::UOverV {
        f.max(POWER_INPUT_MIN_SPEED.min(0.5 * limit))
    } else {
        f
    }
}
