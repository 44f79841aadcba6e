//! What to fit: [`FitSpec`] and its parts.

use crate::model::{Term, POWER_INPUT_MIN_SPEED};
use serde::{Deserialize, Serialize};

/// Estimation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Method {
    /// Prediction-error (simulation-error) method: minimise Σ (v_k − v̂_k)² over θ, the initial
    /// speed(s) and optionally the input lag, by Levenberg–Marquardt (paper section 5.1,
    /// MATLAB `nlgreyest`). The default.
    #[default]
    Pem,
    /// Equation-error least squares on a smoothed numerical derivative v̇ (fast, biased by
    /// noise and smoothing; it is the initial guess of `pem`).
    Lsq,
}

/// A parameter held at a known value (it keeps its term in the model and is never dropped).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct FixedParam {
    /// The term whose θ is fixed.
    pub term: Term,
    /// Its value [m/s² per unit of φ].
    pub value: f64,
}

/// Box bounds min ≤ θ ≤ max for one term's parameter (enforced by projection in LM).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Bound {
    /// The term.
    pub term: Term,
    /// Least value (may be −∞ in Rust; use a large number from JS).
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

/// What to fit and how.
///
/// Defaults (`FitSpec::default()`): `terms` none (automatic structure selection from all terms
/// applicable to the log's input kind), no `fixed`, no `bounds`, `inputLag` false,
/// `inputLagGuess` 1 s, `fitEfficiency` none (= true when the log has `power`), `method` `pem`,
/// `maxIterations` 100, `tolerance` 1e-9 (stop when the Gauss–Newton step would lower the sum of
/// squares by less than this fraction), `minSpeedPowerForm` [`POWER_INPUT_MIN_SPEED`] = 1 m/s,
/// `minSpeedForceForm` 0.5 m/s, `derivativeWindow` 1 s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct FitSpec {
    /// Model terms. `None`: start from `u` (force/torque logs) or `u/v` (power logs) plus `1`,
    /// `v`, `v2`, `alpha`, `alpha2` (no slope terms when the log has no `alpha`) and remove
    /// terms by backward elimination (see [`crate::estimate::select`]).
    pub terms: Option<Vec<Term>>,
    /// Parameters held at known values.
    pub fixed: Vec<FixedParam>,
    /// Bounds on free parameters.
    pub bounds: Vec<Bound>,
    /// Also estimate a first-order input lag T [s]: T u̇_m = u − u_m, and u_m drives the model.
    pub input_lag: bool,
    /// Initial guess of T [s] when `inputLag` is set (> 0).
    pub input_lag_guess: f64,
    /// Fit the drive/regen efficiency θ7, θ8 from the log's `power` (paper section 6.1).
    /// `None`: fit when the log has `power`.
    pub fit_efficiency: Option<bool>,
    /// `pem` (default) or `lsq`.
    pub method: Method,
    /// Levenberg–Marquardt iteration limit (≥ 1).
    pub max_iterations: usize,
    /// Relative convergence tolerance (> 0, < 1).
    pub tolerance: f64,
    /// In power form (`u/v` term) samples with measured speed v_k below this [m/s] are excluded
    /// from the fit; the remaining runs of consecutive samples are simulated each from its own
    /// estimated initial speed.
    pub min_speed_power_form: f64,
    /// In force/torque form samples with measured speed v_k below this [m/s] are left out of
    /// the cost (≥ 0; 0 keeps all): at standstill the brakes hold the vehicle and the speed
    /// sensor clips its noise at 0, neither of which the model describes. The simulation runs
    /// through these samples (no re-initialisation).
    pub min_speed_force_form: f64,
    /// Half-width [s] of the local quadratic fit that smooths v and differentiates it for the
    /// equation-error step (> 0).
    pub derivative_window: f64,
}

impl Default for FitSpec {
    fn default() -> Self {
        FitSpec {
            terms: None,
            fixed: Vec::new(),
            bounds: Vec::new(),
            input_lag: false,
            input_lag_guess: 1.0,
            fit_efficiency: None,
            method: Method::Pem,
            max_iterations: 100,
            tolerance: 1e-9,
            min_speed_power_form: POWER_INPUT_MIN_SPEED,
            min_speed_force_form: 0.5,
            derivative_window: 1.0,
        }
    }
}
