//! Model feedforward u^r = π(v^r, v̇^r, α, θ̂) (paper section 5.2, eq. uref).

use crate::model::Model;

/// Feedforward input u^r = π(v^r, v̇^r, α, θ̂) = (v̇^r − Σ_{i∉input} θ̂_i φ_i(v^r, α)) / (∂v̇/∂u)
/// (paper eq. uBalance / uref), in the model's input unit (N, N·m or W).
///
/// With `use_slope` false the slope is replaced by α = 0 (the slope is then an unknown load
/// disturbance left to the feedback); a model without slope terms ignores α anyway.
/// The result is clamped to `[u_min, u_max]`: a feedforward beyond the input limits cannot be
/// applied, and clamping it keeps the anti-windup state u^s − u^r within the reachable range.
/// Pass ±∞ for no limit. A validated model gives a finite result for finite inputs.
#[inline]
pub fn feedforward(
    model: &Model,
    v_ref: f64,
    vdot_ref: f64,
    alpha: f64,
    use_slope: bool,
    u_min: f64,
    u_max: f64,
) -> f64 {
    let a = if use_slope { alpha } else { 0.0 };
    model.inverse(v_ref, vdot_ref, a).clamp(u_min, u_max)
}
