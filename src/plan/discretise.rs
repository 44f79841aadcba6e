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
//! η is applied to each segment's total work. Constraints use the paper's u_k and P_k.

use crate::model::Model;

/// What one transition is: the start (v_start → v_0) or segment k (v_k → v_{k+1}).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Transition {
    /// From the start speed to v_0 (constraint only).
    Start,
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
    let u = model.inverse(speed, vdot, alpha);
    Local {
        vdot,
        u,
        power: model.mech_power(u, speed),
        h: dx / speed,
    }
}
