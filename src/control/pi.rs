//! The discrete PI controller with the paper's anti-windup (section 5.4 and its figure).

use serde::{Deserialize, Serialize};

/// State of the velocity-dependent PI controller Δu = F_PI(q, v^r) e (paper eq. PI),
/// e = v^r − v.
///
/// **With anti-windup** (paper section 5.4, figure antiwindup) the controller output is
///
/// ```text
/// Δu_k   = K_P e_k + y_k,                 u_k = u^r_k + Δu_k,   u^s_k = clamp(u_k, u_min, u_max)
/// y_k    = F_s(q) (u^s_k − u^r_k),        F_s(q) = 1 / (1 + (q − 1) T_I)
///   ⇔ y_{k+1} = y_k + (u^s_k − u^r_k − y_k) / T_I
/// ```
///
/// with T_I = K_P/K_I in samples. Unsaturated, u^s − u^r = Δu and
/// y_{k+1} = y_k + K_I e_k: the loop reduces exactly to F_PI = K_P/(1 − F_s) =
/// K_P(1 + 1/((q − 1) T_I)). Saturated, y follows the *applied* feedback through the low-pass
/// F_s instead of integrating the error, so it cannot wind up.
///
/// **Without anti-windup** (`anti_windup = false`) it is the plain PI in the same incremental
/// form, y_{k+1} = y_k + K_I e_k, with only the output clamped (this winds up).
///
/// The incremental form keeps the output continuous when the scheduled gains change.
/// Failure mode: T_I < ½ sample makes F_s unstable; [`PiState::step`] then falls back to the
/// plain integral update (K_I e), which is the unsaturated limit anyway.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct PiState {
    /// Integral part y_k of Δu (same unit as u).
    pub integral: f64,
}

/// What one PI step produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiOutput {
    /// Controller feedback Δu_k = K_P e_k + y_k (before saturation).
    pub du: f64,
    /// u_k = u^r_k + Δu_k (before saturation).
    pub u_unsat: f64,
    /// Applied u^s_k = clamp(u_k, u_min, u_max).
    pub u_sat: f64,
}

impl PiState {
    /// One controller step at error e = v^r − v with gains (K_P, K_I) (K_I per sample),
    /// feedforward u^r and limits [u_min, u_max]; updates the integral state.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        e: f64,
        kp: f64,
        ki: f64,
        u_ref: f64,
        u_min: f64,
        u_max: f64,
        anti_windup: bool,
    ) -> PiOutput {
        let du = kp * e + self.integral;
        let u_unsat = u_ref + du;
        let u_sat = u_unsat.clamp(u_min, u_max);
        let ti = if ki != 0.0 { kp / ki } else { f64::INFINITY };
        if anti_windup && ti >= 0.5 {
            self.integral += (u_sat - u_ref - self.integral) / ti;
        } else {
            self.integral += ki * e;
        }
        PiOutput { du, u_unsat, u_sat }
    }
}
