//! Model-free LQ reinforcement learning by policy iteration on a quadratic Q-function
//! (paper section 2.1, after Bradtke 1994 / Lewis 2012).
//!
//! Stage cost ρ(x, u) = xᵀQ_x x + Q_u u² with x = (x1, x2) and Q_x = diag(1, 0), i.e.
//! ρ = x1² + Q_u u² (section 4). With z = (x1, x2, u) the Q-function is
//!
//! ```text
//! Q(x, u, θ) = zᵀ S z = φ(z)ᵀ θ,      S = [[S_xx, S_xu], [S_xuᵀ, S_uu]]   (eq. Qtheta)
//! φ(z) = [z1², 2z1z2, 2z1z3, z2², 2z2z3, z3²],  θ = [S11, S12, S13, S22, S23, S33]
//! ```
//!
//! Policy evaluation (iteration ℓ): with data (x_k, u_k, x_{k+1}) generated on the TRUE plant
//! by u_k = −K_{ℓ−1} x_k + e_k ([`super::experiment`]), θ_ℓ minimises Σ ε_k² of the TD
//! regression
//!
//! ```text
//! ρ(x_k, u_k) = (φ(x_k, u_k) − φ(x_{k+1}, −K_{ℓ−1} x_{k+1}))ᵀ θ + ε_k
//! ```
//!
//! (least squares by QR, [`crate::robust::arx::least_squares`]). Policy improvement
//! (eq. SFB): K_ℓ = S_uu⁻¹ S_xuᵀ. Iterate from the stabilising K_0 until
//! ‖K_ℓ − K_{ℓ−1}‖₂ < tol·max(1, ‖K_ℓ‖₂).
//!
//! When the plant really is x_{k+1} = A x_k + B u_k in (x1, x2) (τ = 0), the TD equation holds
//! exactly and the iteration is Hewer's algorithm: K_ℓ → the Riccati gain. With τ > 0 the
//! data come from a 3-state plant: x_{k+1} depends on the unmeasured x3, the Q-function of
//! the policy is not a quadratic form in (x1, x2, u), the TD least squares is biased and the
//! learned K can be destabilising unless Q_u is large.
//!
//! Outcomes are a [`LqrlStatus`], never an error: the iteration limit, a data set that
//! diverged under a destabilising gain, a learned S_uu ≤ 0 (no minimiser), or a singular TD
//! regression stop the iteration and return the last gain. Only invalid options are errors.

use super::experiment::{collect, seeded_rng, ExperimentOptions};
use super::servo::ServoPlant;
use crate::robust::arx::least_squares;
use crate::{Error, Result};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Options of the policy iteration.
///
/// Defaults: `experiment` = [`ExperimentOptions::default`] (5000 transitions per
/// evaluation, episodes of 200 steps, σ_e = 0.1, σ_0 = 1, seed 1), `initialGain` K_0 = [1, 1]
/// (stabilising for every τ ≥ 0 at h = 0.1), `maxIterations` 30, `tolerance` 1e-9.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct LqrlOptions {
    /// How each policy-evaluation data set is generated (fresh data every iteration).
    pub experiment: ExperimentOptions,
    /// Stabilising initial gain K_0 on (x1, x2), u = −K_0 x.
    pub initial_gain: [f64; 2],
    /// Most policy iterations.
    pub max_iterations: usize,
    /// Relative change of K that ends the iteration.
    pub tolerance: f64,
}

impl Default for LqrlOptions {
    fn default() -> Self {
        LqrlOptions {
            experiment: ExperimentOptions::default(),
            initial_gain: [1.0, 1.0],
            max_iterations: 30,
            tolerance: 1e-9,
        }
    }
}

impl LqrlOptions {
    /// Checks ranges; the error names the field.
    pub fn validate(&self) -> Result<()> {
        self.experiment.validate()?;
        if self.initial_gain.iter().any(|g| !g.is_finite()) {
            return Err(Error::option("initialGain", "entries must be finite"));
        }
        if self.max_iterations == 0 {
            return Err(Error::option("maxIterations", "must be at least 1"));
        }
        if !self.tolerance.is_finite() || self.tolerance <= 0.0 {
            return Err(Error::option(
                "tolerance",
                format!("must be finite and > 0, got {}", self.tolerance),
            ));
        }
        Ok(())
    }
}

/// How the policy iteration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum LqrlStatus {
    /// ‖K_ℓ − K_{ℓ−1}‖ fell below the tolerance.
    Converged,
    /// `maxIterations` reached without convergence.
    MaxIterations,
    /// The data under the current gain grew beyond 10⁸ (destabilising gain).
    Diverged,
    /// The learned S_uu ≤ 0: Q has no minimum in u.
    NonConvexQ,
    /// The TD regression was rank deficient or non-finite.
    Singular,
}

/// Result of [`lqrl_policy_iteration`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct LqrlResult {
    /// The last gain K on (x1, x2), u = −K x.
    pub gain: [f64; 2],
    /// The learned S (row-major 3×3) of the last successful evaluation.
    pub s: [f64; 9],
    /// Policy iterations performed.
    pub iterations: usize,
    /// How the iteration ended.
    pub status: LqrlStatus,
    /// Gains K_0, K_1, … of every iteration.
    pub history: Vec<[f64; 2]>,
    /// Root-mean-square TD error ε of the last policy evaluation, relative to the RMS stage
    /// cost: 0 (to rounding) when the data fit a quadratic Q-function (τ = 0), clearly
    /// positive when the neglected state biases the regression.
    pub td_residual: f64,
}

fn phi(z: [f64; 3]) -> [f64; 6] {
    [
        z[0] * z[0],
        2.0 * z[0] * z[1],
        2.0 * z[0] * z[2],
        z[1] * z[1],
        2.0 * z[1] * z[2],
        z[2] * z[2],
    ]
}

/// Runs the policy iteration of the module docs on `plant` with control weight `qu` > 0.
pub fn lqrl_policy_iteration(
    plant: &ServoPlant,
    qu: f64,
    opts: &LqrlOptions,
) -> Result<LqrlResult> {
    if !qu.is_finite() || qu <= 0.0 {
        return Err(Error::option(
            "qu",
            format!("must be finite and > 0, got {qu}"),
        ));
    }
    opts.validate()?;
    let mut rng = seeded_rng(&opts.experiment);
    let mut k = opts.initial_gain;
    let mut s = [0.0; 9];
    let mut history = vec![k];
    let mut status = LqrlStatus::MaxIterations;
    let mut iterations = 0;
    let mut td_residual = 0.0;
    for it in 1..=opts.max_iterations {
        iterations = it;
        let data = collect(plant, k, &opts.experiment, &mut rng)?;
        if data.diverged {
            status = LqrlStatus::Diverged;
            break;
        }
        let n = data.u.len();
        let mut reg = DMatrix::zeros(n, 6);
        let mut cost = DMatrix::zeros(n, 1);
        for i in 0..n {
            let (x, u, xn) = (data.x[i], data.u[i], data.x_next[i]);
            let un = -k[0] * xn[0] - k[1] * xn[1];
            let p0 = phi([x[0], x[1], u]);
            let p1 = phi([xn[0], xn[1], un]);
            for j in 0..6 {
                reg[(i, j)] = p0[j] - p1[j];
            }
            cost[(i, 0)] = x[0] * x[0] + qu * u * u;
        }
        let theta = match least_squares(&reg, &cost) {
            Ok(t) => t,
            Err(_) => {
                status = LqrlStatus::Singular;
                break;
            }
        };
        let resid = &cost - &reg * &theta;
        td_residual = resid.norm() / cost.norm().max(f64::MIN_POSITIVE);
        let t: Vec<f64> = theta.iter().copied().collect();
        s = [t[0], t[1], t[2], t[1], t[3], t[4], t[2], t[4], t[5]];
        let suu = t[5];
        if suu.is_nan() || suu <= 0.0 || !suu.is_finite() {
            status = LqrlStatus::NonConvexQ;
            break;
        }
        let k_new = [t[2] / suu, t[4] / suu];
        if k_new.iter().any(|g| !g.is_finite()) {
            status = LqrlStatus::Singular;
            break;
        }
        let dk = ((k_new[0] - k[0]).powi(2) + (k_new[1] - k[1]).powi(2)).sqrt();
        let nk = (k_new[0].powi(2) + k_new[1].powi(2)).sqrt();
        k = k_new;
        history.push(k);
        if dk < opts.tolerance * nk.max(1.0) {
            status = LqrlStatus::Converged;
            break;
        }
    }
    Ok(LqrlResult {
        gain: k,
        s,
        iterations,
        status,
        history,
        td_residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::dare::dlqr;

    #[test]
    fn tau_zero_converges_to_the_riccati_gain() {
        let p = ServoPlant::new(0.0, 0.1).unwrap();
        for qu in [1.0, 1e-2, 1e-3] {
            let r = lqrl_policy_iteration(&p, qu, &LqrlOptions::default()).unwrap();
            assert_eq!(r.status, LqrlStatus::Converged, "{r:?}");
            let d = dlqr(
                &p.a,
                &p.b,
                &DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 0.0])),
                &DMatrix::from_element(1, 1, qu),
            )
            .unwrap();
            assert!(d.ok());
            let e =
                ((r.gain[0] - d.k[0]).powi(2) + (r.gain[1] - d.k[1]).powi(2)).sqrt() / d.k.norm();
            assert!(e < 1e-6, "qu {qu}: {:?} vs {}", r.gain, d.k);
        }
    }

    #[test]
    fn bad_weight_is_an_error() {
        let p = ServoPlant::new(0.0, 0.1).unwrap();
        assert!(lqrl_policy_iteration(&p, 0.0, &LqrlOptions::default()).is_err());
        let o = LqrlOptions {
            tolerance: -1.0,
            ..Default::default()
        };
        assert!(lqrl_policy_iteration(&p, 1.0, &o).is_err());
    }
}
