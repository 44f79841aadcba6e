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

/// Whether the fit estimates a first-order input lag T u̇_m = u − u_m (JSON `true`, `false` or
/// `"auto"`).
///
/// * `Off` (`false`): no lag, u drives the model directly.
/// * `On` (`true`): T is estimated with θ (and stays in the model whatever its value).
/// * `Auto` (`"auto"`, the default): both are candidates of the structure selection; the lag
///   is kept when it improves the held-out fit (see [`crate::estimate::select`]). With
///   `selection: "aic"` it is kept when it lowers the AIC.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InputLag {
    /// No lag (`false`).
    Off,
    /// Always estimate the lag (`true`).
    On,
    /// The lag is a candidate (`"auto"`).
    #[default]
    Auto,
}

impl From<bool> for InputLag {
    fn from(b: bool) -> Self {
        if b {
            InputLag::On
        } else {
            InputLag::Off
        }
    }
}

impl Serialize for InputLag {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            InputLag::Off => s.serialize_bool(false),
            InputLag::On => s.serialize_bool(true),
            InputLag::Auto => s.serialize_str("auto"),
        }
    }
}

impl<'de> Deserialize<'de> for InputLag {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        // A visitor, not an untagged enum: serde's untagged machinery costs kilobytes of wasm.
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = InputLag;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("true, false or \"auto\"")
            }
            fn visit_bool<E: serde::de::Error>(self, b: bool) -> std::result::Result<InputLag, E> {
                Ok(b.into())
            }
            fn visit_str<E: serde::de::Error>(self, w: &str) -> std::result::Result<InputLag, E> {
                if w == "auto" {
                    Ok(InputLag::Auto)
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(w), &self))
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// How the automatic structure selection compares candidate structures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Selection {
    /// By the simulated-speed error on data the candidate was not fitted on (blocked folds in
    /// time), preferring physical and smaller structures within one standard error of the best
    /// (see [`crate::estimate::select`]). The default.
    #[default]
    HeldOut,
    /// The previous rule: backward elimination by the 95 % interval and the in-sample AIC.
    Aic,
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
/// applicable to the log's input kind), no `fixed`, no `bounds`, `inputLag` `"auto"` (the lag
/// is a candidate), `selection` `heldOut`, `folds` 3, `physicsChecks` true,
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
    /// Estimate a first-order input lag T [s] (T u̇_m = u − u_m, and u_m drives the model):
    /// `true`, `false` or `"auto"` (a candidate kept when it improves the held-out fit).
    pub input_lag: InputLag,
    /// How candidate structures (terms, and the lag under `"auto"`) are compared: `heldOut`
    /// (default) or `aic`.
    pub selection: Selection,
    /// Number K of blocked folds in time for the held-out comparison (2…10).
    pub folds: usize,
    /// Check each coefficient against its physical sign or range (input accelerates, rolling
    /// and drag decelerate, grade near −g): the selection prefers structures that obey them,
    /// and the report warns about a coefficient that does not. `false`: no preference (the
    /// checks are still reported).
    pub physics_checks: bool,
    /// Initial guess of T [s] when the lag is estimated (> 0).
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
            input_lag: InputLag::Auto,
            selection: Selection::HeldOut,
            folds: 3,
            physics_checks: true,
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
