//! What a fit returns: [`FitReport`] and the statistics behind it.
//!
//! With N used samples, residuals r_k = v_k − v̂_k, S = Σ r_k², p free parameters (free θ, the
//! input lag T when estimated, and one initial speed per simulated segment) and J = ∂v̂/∂p at θ̂:
//!
//! ```text
//! σ̂² = S / (N − p)                       noise variance
//! Cov(θ̂) = σ̂² (JᵀJ)⁻¹                    (Ljung 1999, eq. 9.18; the asymptotic PEM covariance)
//! CI95 = θ̂ ± t_{0.975, N−p} · se(θ̂)
//! fit % = 100 (1 − ‖v − v̂‖ / ‖v − mean v‖)     (MATLAB `compare` / NRMSE fit)
//! RMSE = √(S/N)
//! AIC = N ln(S/N) + 2p                   (Gaussian log-likelihood up to a constant; only
//!                                          differences between fits of the same samples matter)
//! ```
//!
//! The covariance assumes white measurement noise and a correct model structure; with
//! neglected dynamics (motor lag) the intervals are too narrow for the bias they do not see.

use super::efficiency::EfficiencyFit;
use super::lm::FitStatus;
use super::physics::{ImpliedPhysics, PhysicsCheck};
use super::spec::Method;
use crate::model::{Model, Term};
use serde::{Deserialize, Serialize};

/// A scalar estimate with its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ParamEstimate {
    /// Estimated value.
    pub value: f64,
    /// Standard error (same unit).
    pub stderr: f64,
}

/// A term removed by structure selection, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct DroppedTerm {
    /// The removed term.
    pub term: Term,
    /// Why, e.g. "95 % interval [-0.002, 0.003] contains 0".
    pub reason: String,
}

/// One candidate structure of the selection: the row of the table a System Identification
/// Toolbox user expects (in-sample fit, AIC, held-out fit).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Candidate {
    /// Terms of the candidate.
    pub terms: Vec<Term>,
    /// Its estimated input lag T [s] (`None`: the candidate has no lag).
    pub input_lag: Option<f64>,
    /// Free parameters (θ, T, initial speeds).
    pub free_parameters: usize,
    /// In-sample simulated-speed fit % on all used samples.
    pub fit_percent: f64,
    /// In-sample AIC N ln(S/N) + 2p.
    pub aic: f64,
    /// Held-out fit % (blocked folds; `None` under `selection: "aic"`).
    pub held_out_fit_percent: Option<f64>,
    /// Held-out RMS error [m/s].
    pub held_out_rmse: Option<f64>,
    /// (H − H_best)/SE: how many standard errors worse than the best held-out candidate.
    pub held_out_excess: Option<f64>,
    /// Whether every coefficient obeys its physical rule.
    pub physical: bool,
    /// Terms whose coefficients violate their rule.
    pub violations: Vec<String>,
    /// Whether this is the structure of the report.
    pub selected: bool,
}

/// One coefficient of the paper's inverse form u = c_v̇ v̇ + Σ c_i φ_i (section 7.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct InverseCoefficient {
    /// `"vdot"` or a term name.
    pub name: String,
    /// c = 1/θ_u for v̇, −θ_i/θ_u otherwise [unit of u per unit of the regressor].
    pub value: f64,
    /// Standard error by the delta method from Cov(θ̂).
    pub stderr: f64,
}

/// The result of [`crate::estimate::fit`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct FitReport {
    /// The fitted model (terms, θ, input kind, efficiency and input lag filled in).
    pub model: Model,
    /// Terms of the final structure, in the order of `theta`.
    pub terms: Vec<Term>,
    /// θ̂ per term.
    pub theta: Vec<f64>,
    /// Standard error per term (0 for fixed parameters).
    pub stderr: Vec<f64>,
    /// 95 % interval per term.
    pub ci95: Vec<[f64; 2]>,
    /// Correlation matrix of θ̂ (fixed parameters: 1 on the diagonal, 0 elsewhere).
    pub correlation: Vec<Vec<f64>>,
    /// Which parameters were fixed.
    pub fixed: Vec<bool>,
    /// Estimation method used.
    pub method: Method,
    /// 100 (1 − ‖v − v̂‖/‖v − mean v‖) over the used samples [%].
    pub fit_percent: f64,
    /// √(S/N) [m/s].
    pub rmse: f64,
    /// N ln(S/N) + 2p.
    pub aic: f64,
    /// Noise variance estimate σ̂² = S/(N − p) [m²/s²].
    pub noise_variance: f64,
    /// Number of free parameters p (θ, T, initial speeds).
    pub free_parameters: usize,
    /// Levenberg–Marquardt iterations of the final fit.
    pub iterations: usize,
    /// How the final fit ended.
    pub status: FitStatus,
    /// Terms removed by structure selection (in removal order).
    pub dropped: Vec<DroppedTerm>,
    /// Samples in the cost.
    pub samples_used: usize,
    /// Samples excluded by the rule in `exclusionRule`.
    pub samples_excluded: usize,
    /// The exclusion rule in words.
    pub exclusion_rule: String,
    /// Number of simulated segments (runs of used samples), each with its own initial speed.
    pub segments: usize,
    /// Estimated input lag T [s], when `inputLag` was set.
    pub input_lag: Option<ParamEstimate>,
    /// Efficiency fit, when done.
    pub efficiency: Option<EfficiencyFit>,
    /// v̂ at every log time [m/s]. Force/torque form: the model's simulation everywhere (also
    /// through standstill samples left out of the cost); power form: the measured v at the
    /// excluded samples between runs.
    pub simulated: Vec<f64>,
    /// The paper's inverse-form coefficients (u = c_v̇ v̇ + Σ c_i φ_i). With the split power
    /// input the first input term `u+/v` plays the role of u (traction side).
    pub inverse_form: Vec<InverseCoefficient>,
    /// The log's reader warnings (held speed, power probably in kW, time gaps, dropped
    /// all-zero power column), carried over so a fit on doubtful data says so, then the
    /// physics warnings (a coefficient against its physical rule, named with its value and
    /// the likely cause) and the identifiability warnings (|correlation| > 0.99, the pair
    /// named).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// The candidate structures tried by the selection, in the order fitted.
    #[serde(default)]
    pub candidates: Vec<Candidate>,
    /// How the structure was chosen, in words.
    #[serde(default)]
    pub selection_rule: String,
    /// Each coefficient against its physical rule ([`crate::estimate::physics`]).
    #[serde(default)]
    pub physics: Vec<PhysicsCheck>,
    /// Equivalent mass, road load and grade share implied by θ (`None` without a positive
    /// input coefficient).
    #[serde(default)]
    pub implied: Option<ImpliedPhysics>,
}

/// Two-sided 97.5 % quantile of Student's t with `dof` degrees of freedom.
///
/// Exact table for dof ≤ 5; Cornish–Fisher expansion (Abramowitz & Stegun 26.7.5) above,
/// accurate to < 1e-4 there.
pub fn t_quantile_975(dof: usize) -> f64 {
    const TABLE: [f64; 5] = [
        12.706_204_7,
        4.302_652_7,
        3.182_446_3,
        2.776_445_1,
        2.570_581_8,
    ];
    if dof == 0 {
        return f64::INFINITY;
    }
    if dof <= 5 {
        return TABLE[dof - 1];
    }
    let z: f64 = 1.959_963_984_540_054;
    let n = dof as f64;
    let z3 = z.powi(3);
    let z5 = z.powi(5);
    let z7 = z.powi(7);
    let z9 = z.powi(9);
    z + (z3 + z) / (4.0 * n)
        + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * n * n)
        + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * n.powi(3))
        + (79.0 * z9 + 776.0 * z7 + 1482.0 * z5 - 1920.0 * z3 - 945.0 * z) / (92160.0 * n.powi(4))
}

/// NRMSE fit % = 100 (1 − ‖v − v̂‖/‖v − mean v‖) over the samples where `used` is true.
pub fn fit_percent(v: &[f64], vhat: &[f64], used: &[bool]) -> f64 {
    let mut n = 0.0;
    let mut mean = 0.0;
    for k in 0..v.len() {
        if used[k] {
            n += 1.0;
            mean += v[k];
        }
    }
    if n == 0.0 {
        return 0.0;
    }
    mean /= n;
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..v.len() {
        if used[k] {
            num += (v[k] - vhat[k]).powi(2);
            den += (v[k] - mean).powi(2);
        }
    }
    if den == 0.0 {
        return 0.0;
    }
    100.0 * (1.0 - (num / den).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_tables() {
        assert!((t_quantile_975(10) - 2.228_138_9).abs() < 2e-4);
        assert!((t_quantile_975(30) - 2.042_272_5).abs() < 1e-5);
        assert!((t_quantile_975(1000) - 1.962_339_3).abs() < 1e-6);
        assert!((t_quantile_975(3) - 3.182_446_3).abs() < 1e-9);
    }

    #[test]
    fn fit_percent_is_100_for_a_perfect_fit_and_0_for_the_mean() {
        let v = [1.0, 2.0, 3.0];
        let used = [true; 3];
        assert!((fit_percent(&v, &v, &used) - 100.0).abs() < 1e-12);
        assert!(fit_percent(&v, &[2.0; 3], &used).abs() < 1e-12);
    }
}
