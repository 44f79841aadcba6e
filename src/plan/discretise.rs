//! The finite-difference relations of eq. TO, shared by the optimiser and the minimum-time pass.
//!
//! The decision variables of the paper are the segment durations h_k; the optimiser works in
//! the equivalent segment speeds v_k = Δx_k / h_k (a per-segment rescaling of the pace
//! s_k = 1/h_k: v_k = Δx_k s_k), in which the speed limits are simple bounds and the
//! accelerations are bilinear. With the extended sequence v_N := end speed:
//!
//! ```text
//! v̇_k = (v_{k+1} − v_k) / h_k = (v_{k+1} − v_k) v_k / Δx_k      k = 0 … N−1   (eq. TO)
//! u_k = π(v_k, v̇_k, α_k, θ̂)                                     (model inverse)
//! E   = Σ_k η_γ(u_k) P_mech(u_k, v_k) h_k                        (objective)
//! ```
//!
//! The boundary speed at the start enters as one more transition, from v_start to v_0 over
//! the first segment's duration: v̇_start = (v_0 − v_start)/h_0. It obeys the same
//! acceleration, input and power limits (evaluated at speed v_0) but carries no energy term:
//! at rest h = Δx/v is infinite, so the rest state cannot be a segment of its own. The last
//! segment decelerates to the end speed with the paper's formula (v_N := end speed).
//! **Energy (trapezoid for the inertial part).** Taken literally, Σ η u_k v_k h_k counts the
//! kinetic energy as Σ (v_{k+1} − v_k) v_k = ½(v_N² − v_0²) − ½ Σ (v_{k+1} − v_k)², under-counting
//! ½ m Δv² per transition (measured: −1.2 % of the case A energy at Δx = 10 m, −5 % at 40 m,
//! against the convex reference). The objective therefore splits the work of segment k into
//! the resistance work P_mech(π(v_k, 0, α_k), v_k) h_k at the segment speed and the inertial work
//! of the transition at its mean speed v̄_k = (v_k + v_{k+1})/2 (and likewise the start
//! transition, which carries only inertial work): kinetic energy then telescopes exactly.
//! η is applied to each segment's total work. Constraints use the paper's u_k and P_k. For the
//! split power input of the EV preset, u_k is [`planning_inverse`] (its kink at zero
//! acceleration budget smoothed); the plan's reported u and energy use the exact inverse.

use crate::model::Model;

/// What one transition is: the start (v_start → v_0) or segment k (v_k → v_{k+1}).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Transition {
    /// From a fixed speed (the start speed, or rest after a stop) to v_k (constraint only).
    Start(usize),
    /// Segment k.
    Segment(usize),
}

/// Values on one transition.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Local {
    /// Acceleration v̇ [m/s²].
    pub vdot: f64,
    /// Input u = π(v, v̇, α).
    pub u: f64,
    /// Mechanical power [W] at the segment speed.
    pub power: f64,
    /// Duration h [s].
    pub h: f64,
}

/// Evaluates a transition from `prev` to `next` over a segment of length `dx` and slope
/// `alpha`, at segment speed `speed` (= `prev` for segment k, = `next` for the start).
#[inline]
pub(crate) fn local(model: &Model, prev: f64, next: f64, speed: f64, dx: f64, alpha: f64) -> Local {
    let vdot = (next - prev) * speed / dx;
    let u = planning_inverse(model, speed, vdot, alpha);
    Local {
        vdot,
        u,
        power: model.mech_power(u, speed),
        h: dx / speed,
    }
}

/// δ [m/s²] of [`planning_inverse`]. Measured on the `carReal` route with the EV preset fitted
/// on expressway 027 (+2.56 … +10 %, 100 SQP iterations): the exact kink ends every plan at the
/// iteration limit; δ = 0.01 m/s² converges on 50 m and most 20 m grids, and its plans use
/// 1.0–3.5 % less energy (exact inverse) than the unsmoothed ones after 100 iterations; 0.02
/// converges more often but its u shifts reach 1e-6 of the power limit.
pub(crate) const SPLIT_KINK_WIDTH: f64 = 0.01;

/// u = π(v, v̇, α) as the optimiser sees it: the model's inverse, except that the kink of the
/// split power input (EV preset) at R = v̇ − resistance = 0 is smoothed over |R| ≲ δ,
///
/// ```text
/// u = v_e (c̄ R + Δc √(R² + δ²)),   c̄ = (1/θ⁺ + 1/θ⁻)/2,   Δc = (1/θ⁺ − 1/θ⁻)/2
/// ```
///
/// which is the exact u = v_e R/θ± for |R| ≫ δ (error v_e Δc δ²/(2|R|)) and v_e Δc δ instead
/// of 0 at R = 0 (about 20 W for the fitted BEV at 15 m/s). Without it the finite-difference Hessian of every transition that coasts
/// (R ≈ 0, common in an energy-optimal plan) straddles the kink and is huge, and the SQP
/// creeps. The plan's reported u and energy use the exact inverse.
#[inline]
pub(crate) fn planning_inverse(model: &Model, v: f64, vdot: f64, alpha: f64) -> f64 {
    if !model.is_split_power() {
        return model.inverse(v, vdot, alpha);
    }
    let r = vdot - model.resistance_accel(v, alpha);
    let (p, n) = model.split_coefficients();
    let ve = model.effective_speed(v);
    let (cp, cn) = (1.0 / p, 1.0 / n);
    let d = SPLIT_KINK_WIDTH;
    ve * (0.5 * (cp + cn) * r + 0.5 * (cp - cn) * (r * r + d * d).sqrt())
}
