//! Options of the gain-scheduled LQ PI design ([`super::design_controller`]).

use serde::{Deserialize, Serialize};

/// Options of [`super::design_controller`] (paper sections 5.3–5.4).
///
/// Defaults (`ControllerOptions::default()`):
/// * `h` = 0.1 s — sampling interval of the controller;
/// * `rhoI` = 1e-4 — weight ρ_I on the integral state Δv_I = Σ Δv (Δv_I counts samples, so
///   with h = 0.1 s this weighs (∫Δv dt)² by 1e-2 s⁻²; T_I ≈ 14 s results); must be > 0, else
///   the integral state is not detectable and the DARE has no stabilising solution;
/// * `rhoU` = 25 s² — weight on the *feedback acceleration* b(v^r)·Δu: the LQ weight on
///   Δu² is ρ_u = rhoU · b(v^r)² (b = ∂v̇/∂u). This scaling makes the design independent of the
///   unit of u (torque 4000 N·m vs power 75 kW) and of the speed dependence of b for power
///   input: the dominant closed-loop pole is ≈ e^{−0.14 h} (time constant ≈ 7 s, K_P·b ≈
///   0.28 s⁻¹) for the truck at every speed and within 25 % of that for the BMW's power input,
///   whose own damping −F/(m v) differs. This bandwidth keeps ≈ 10 % feedback share under the
///   truck's 1 s motor lag and stays stable with a 10 s lag (see `tests/tracking.rs`);
/// * `speedMin` = 0.5 m/s, `speedMax` = 30 m/s, `gridPoints` = 20 — the gain-schedule grid
///   of reference speeds, equidistant, unless `grid` gives the speeds explicitly;
/// * `inputMin` / `inputMax` = `None` — no input limit (give u_lim of the vehicle, e.g.
///   ±4000 N·m for case A, −50 kW / 75 kW for case B);
/// * `antiWindup` = true — the paper's F_s anti-windup (false: plain PI, clamped output);
/// * `useSlope` = true — feed the reference slope α into the feedforward π(v^r, v̇^r, α, θ̂).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct ControllerOptions {
    /// Sampling interval h [s] (> 0).
    pub h: f64,
    /// ρ_I, weight on Δv_I² (> 0).
    pub rho_i: f64,
    /// Weight on (b Δu)² [s²] (> 0); ρ_u = rhoU · b².
    pub rho_u: f64,
    /// Lowest grid speed [m/s] (≥ 0).
    pub speed_min: f64,
    /// Highest grid speed [m/s] (> speedMin).
    pub speed_max: f64,
    /// Number of grid speeds (2 … 1000).
    pub grid_points: usize,
    /// Explicit grid of reference speeds [m/s], strictly increasing (overrides the three above).
    pub grid: Option<Vec<f64>>,
    /// Least input u_min (unit of u); `None`: unbounded.
    pub input_min: Option<f64>,
    /// Largest input u_max (unit of u); `None`: unbounded.
    pub input_max: Option<f64>,
    /// Use the anti-windup of paper section 5.4.
    pub anti_windup: bool,
    /// Use the reference slope in the feedforward.
    pub use_slope: bool,
}

impl Default for ControllerOptions {
    fn default() -> Self {
        ControllerOptions {
            h: 0.1,
            rho_i: 1e-4,
            rho_u: 25.0,
            speed_min: 0.5,
            speed_max: 30.0,
            grid_points: 20,
            grid: None,
            input_min: None,
            input_max: None,
            anti_windup: true,
            use_slope: true,
        }
    }
}
