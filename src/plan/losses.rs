//! The drive-train losses of a split-power (EV preset) model in a plan's reported energy.
//!
//! The planners minimise the lossless battery energy Σ max(θ7 W_k, θ8 W_k) (spatial, paper
//! section 6 with the split power input): the losses of [`crate::model::PowerLosses`] — the
//! regeneration fade φ(v) = min(1, v/v_r) and the ohmic loss κ R² — are not convex in the node
//! energies and are left out of the objective. The battery still pays them, so a plan's
//! `power` and `energy` book them afterwards: per segment k, with mean speed v̄_k = Δx_k/τ_k,
//! acceleration a_k and slope α_k,
//!
//! ```text
//! ΔP(v) = P(v, a_k, α_k; with losses) − P(v, a_k, α_k; without)   [W]
//! E_k = ∫_0^τ_k ΔP(w_k + a_k t) dt ≈ τ_k Σ_i c_i ΔP(w_k + a_k τ_k s_i)   (3-point Gauss–Legendre)
//! power_k += E_k/τ_k,   energy += Σ_k E_k,   lossEnergy = Σ_k E_k
//! ```
//!
//! with P the model's battery power for a motion
//! ([`crate::estimate::energy::battery_power_for_motion`]) and w_k the node speed (the speed
//! is linear in time on a segment of constant acceleration; without node speeds, the temporal
//! plans, at the segment's mean speed). The lossless part stays the exact one of the
//! formulation. The plan is optimal for the lossless energy; how far it is from the optimum
//! with losses is not bounded here.

use super::Plan;
use crate::estimate::energy::battery_power_for_motion;
use crate::model::Model;

/// Adds the drive-train losses of `model` to `plan`'s segment power, energy and peak power,
/// and records their total in `plan.loss_energy` (see the module docs). No-op for a model
/// without losses or without the split power input, and for a plan with no segments.
pub(crate) fn book_drive_losses(plan: &mut Plan, model: &Model, slope: &[f64]) {
    let Some(losses) = model.losses.filter(|_| model.is_split_power()) else {
        return;
    };
    if losses.ohmic == 0.0 && losses.regen_fade_speed == 0.0 {
        return;
    }
    let mut lossless = model.clone();
    lossless.losses = None;
    let mut extra = 0.0;
    let dp = |v: f64, a: f64, al: f64| {
        battery_power_for_motion(model, v, a, al) - battery_power_for_motion(&lossless, v, a, al)
    };
    // Gauss–Legendre nodes on [0, 1] and their weights.
    let r = 0.5 * libm::sqrt(0.6);
    let gauss = [
        (0.5 - r, 5.0 / 18.0),
        (0.5, 8.0 / 18.0),
        (0.5 + r, 5.0 / 18.0),
    ];
    let nodes = plan.node_speed.clone();
    let segments = plan.t.windows(2).zip(&plan.v).zip(&plan.vdot).zip(slope);
    for (k, (((t, &v), &a), &al)) in segments.enumerate() {
        let tau = t[1] - t[0];
        let mean = match nodes.as_deref().and_then(|w| w.get(k)) {
            Some(&w0) => gauss
                .iter()
                .map(|&(s, c)| c * dp((w0 + a * tau * s).max(0.0), a, al))
                .sum(),
            None => dp(v, a, al),
        };
        if mean.is_finite() && tau.is_finite() {
            plan.power[k] += mean;
            extra += mean * tau;
        }
    }
    plan.energy += extra;
    if !plan.power.is_empty() {
        plan.peak_power = plan.power.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    }
    plan.loss_energy = Some(extra);
}
