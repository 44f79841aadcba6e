//! Model-based LQ design (paper sections 3.1 and 4): estimate a 2-state model, then solve
//! the Riccati equation.
//!
//! 1. Data (x_k, u_k, x_{k+1}), x = (x1, x2), from the TRUE plant under u = −K_0 x + e
//!    (the same kind of experiment as the model-free learning, [`super::experiment`]).
//! 2. Least squares (the n = 1, y = x ARX model, [`crate::robust::arx::fit_state_space`]):
//!    x_{k+1} = Â x_k + B̂ u_k + ε_k. With τ > 0 the neglected x3 makes (Â, B̂) a biased
//!    2-state approximation whose bias depends on the data.
//! 3. K = dlqr(Â, B̂, Q_x = diag(1, 0), R = Q_u) via SDA ([`crate::control::dare::dlqr`]),
//!    the same stage cost x1² + Q_u u² as the model-free design.
//!
//! Outcomes: a failed Riccati solution (no stabilising solution for the estimated model) is
//! `riccatiOk = false` with the solver's message; only bad options or unidentifiable data
//! are errors.

use super::experiment::{collect, seeded_rng};
use super::lqrl::LqrlOptions;
use super::servo::ServoPlant;
use crate::control::dare::dlqr;
use crate::robust::arx::fit_state_space;
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Result of [`model_based_design`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ModelBasedResult {
    /// LQ gain K on (x1, x2), u = −K x (zeros when the Riccati solution failed).
    pub gain: [f64; 2],
    /// Estimated Â, row-major 2×2.
    pub a_hat: [f64; 4],
    /// Estimated B̂ (2×1).
    pub b_hat: [f64; 2],
    /// Residual covariance of the fit, row-major 2×2.
    pub residual_covariance: [f64; 4],
    /// Whether the Riccati solution passed every check.
    pub riccati_ok: bool,
    /// The solver's message when it did not.
    pub message: String,
}

/// An estimated model (Â, B̂) from one experiment on the true plant (step 1–2 above).
pub fn estimate_model(
    plant: &ServoPlant,
    opts: &LqrlOptions,
) -> Result<crate::robust::arx::StateSpaceFit> {
    opts.validate()?;
    let mut rng = seeded_rng(&opts.experiment);
    let d = collect(plant, opts.initial_gain, &opts.experiment, &mut rng)?;
    if d.diverged {
        return Err(Error::option(
            "initialGain",
            "the initial gain does not stabilise the plant: the experiment data diverged",
        ));
    }
    let n = d.u.len();
    let x = DMatrix::from_fn(n, 2, |i, j| d.x[i][j]);
    let xn = DMatrix::from_fn(n, 2, |i, j| d.x_next[i][j]);
    let u = DMatrix::from_fn(n, 1, |i, _| d.u[i]);
    fit_state_space(&x, &u, &xn)
}

/// LQ gain for weight `qu` > 0 on an already estimated model.
pub fn lq_gain(
    a_hat: &DMatrix<f64>,
    b_hat: &DMatrix<f64>,
    qu: f64,
) -> Result<([f64; 2], bool, String)> {
    if !qu.is_finite() || qu <= 0.0 {
        return Err(Error::option(
            "qu",
            format!("must be finite and > 0, got {qu}"),
        ));
    }
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 0.0]));
    let r = DMatrix::from_element(1, 1, qu);
    let rep = dlqr(a_hat, b_hat, &q, &r)?;
    if rep.ok() {
        Ok(([rep.k[0], rep.k[1]], true, String::new()))
    } else {
        Ok(([0.0, 0.0], false, rep.message))
    }
}

/// The whole model-based design (steps 1–3) for weight `qu`.
pub fn model_based_design(
    plant: &ServoPlant,
    qu: f64,
    opts: &LqrlOptions,
) -> Result<ModelBasedResult> {
    let fit = estimate_model(plant, opts)?;
    let (gain, riccati_ok, message) = lq_gain(&fit.a, &fit.b, qu)?;
    let m = |x: &DMatrix<f64>| [x[(0, 0)], x[(0, 1)], x[(1, 0)], x[(1, 1)]];
    Ok(ModelBasedResult {
        gain,
        a_hat: m(&fit.a),
        b_hat: [fit.b[0], fit.b[1]],
        residual_covariance: m(&fit.residual_covariance),
        riccati_ok,
        message,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tau_zero_estimate_is_the_true_plant() {
        let p = ServoPlant::new(0.0, 0.1).unwrap();
        let r = model_based_design(&p, 1e-2, &LqrlOptions::default()).unwrap();
        assert!(r.riccati_ok);
        for (i, v) in p.a.iter().enumerate() {
            // nalgebra is column-major: a_hat is row-major.
            let (row, col) = (i % 2, i / 2);
            assert!((r.a_hat[row * 2 + col] - v).abs() < 1e-10);
        }
        assert!((r.b_hat[0] - p.b[0]).abs() < 1e-10 && (r.b_hat[1] - p.b[1]).abs() < 1e-10);
    }

    #[test]
    fn neglected_state_biases_the_estimate() {
        let p0 = ServoPlant::new(0.0, 0.1).unwrap();
        let p = ServoPlant::new(0.2, 0.1).unwrap();
        let r = model_based_design(&p, 1e-2, &LqrlOptions::default()).unwrap();
        // The input gain on x2 is reduced by the lag (x3 has not caught up with u in one step).
        assert!(r.b_hat[1] < 0.8 * p0.b[1], "{:?}", r.b_hat);
        assert!(r.residual_covariance[3] > 1e-8);
    }
}
