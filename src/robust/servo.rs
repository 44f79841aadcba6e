//! The servo of paper section 4: G(s) = 1/(s(1+s)(1+τs)), sampled with a zero-order hold.
//!
//! Realisation (continuous time, input u, output y = x1):
//!
//! ```text
//! ẋ1 = x2                 x1: angle
//! ẋ2 = −x2 + x3           x2: angular speed (unit time constant)
//! τ ẋ3 = −x3 + u          x3: the neglected electrical state (x3 = u when τ = 0)
//! ```
//!
//! For τ = 0 the third state is removed and ẋ2 = −x2 + u (the 2-state plant 1/(s(1+s))).
//! The sampled plant x_{k+1} = A x_k + B u_k is exact for a piecewise-constant input: with
//! M = [[A_c, B_c], [0, 0]], exp(M h) = [[A, B], [0, I]] (zero-order hold).
//!
//! Controllers feed back (x1, x2) only; [`ServoPlant::pad_gain`] puts a zero on x3.
//!
//! Failure modes: τ < 0, τ or h not finite, or h ≤ 0 give [`Error::InvalidOption`].

use crate::{Error, Result};
use nalgebra::DMatrix;

/// Exact zero-order-hold discretisation (A, B) of ẋ = A_c x + B_c u over one step h,
/// through the matrix exponential of the augmented matrix [[A_c, B_c], [0, 0]]·h ([`expm`]).
pub fn zoh(ac: &DMatrix<f64>, bc: &DMatrix<f64>, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = ac.nrows();
    let m = bc.ncols();
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(ac);
    aug.view_mut((0, n), (n, m)).copy_from(bc);
    let e = expm(&(aug * h));
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    )
}

/// e^M for a small square matrix, by scaling and squaring of the Taylor series: with
/// s the least integer such that ‖M‖₁ / 2^s ≤ 1/2, the series of e^{M/2^s} is summed until a
/// term is below machine precision relative to the sum (at most 40 terms; the truncation
/// error is then below 2^{-k}/k! ≈ 1e-16 relative), and squared s times.
///
/// The servo's augmented matrices have ‖M‖₁ ≤ 2h/τ (at most 20 for the paper's τ ≥ 0.01 at
/// h = 0.1), so s ≤ 6 squarings, which keep the result within a few ulps of nalgebra's Padé
/// expm (a unit test checks 1e-13). It is written here rather than taken from nalgebra
/// (`Matrix::exp`, Padé degree 3–13 with its norm estimates) because that code is ~15 KB of the
/// wasm binary (the npm package's gzipped size limit, `tests/js/pack.test.mjs`) for a 4×4
/// matrix.
/// Failure mode: a non-finite entry gives a non-finite result (callers check their inputs).
pub fn expm(m: &DMatrix<f64>) -> DMatrix<f64> {
    let n = m.nrows();
    let norm = m
        .column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, |a: f64, b| if b > a { b } else { a });
    let (mut scale, mut squarings) = (1.0, 0);
    while norm * scale > 0.5 && squarings < 1000 {
        scale *= 0.5;
        squarings += 1;
    }
    let a = m * scale;
    let mut sum = DMatrix::<f64>::identity(n, n);
    let mut term = DMatrix::<f64>::identity(n, n);
    for k in 1..=40 {
        term = &term * &a / k as f64;
        sum += &term;
        if term.amax() <= f64::EPSILON * sum.amax() {
            break;
        }
    }
    for _ in 0..squarings {
        sum = &sum * &sum;
    }
    sum
}

/// The sampled servo plant G(s) = 1/(s(1+s)(1+τs)) (module docs give the realisation).
#[derive(Debug, Clone, PartialEq)]
pub struct ServoPlant {
    /// Neglected time constant τ [s] (0 removes the third state).
    pub tau: f64,
    /// Sampling interval h [s].
    pub h: f64,
    /// Sampled state matrix A (3×3, or 2×2 when τ = 0).
    pub a: DMatrix<f64>,
    /// Sampled input matrix B (3×1, or 2×1 when τ = 0).
    pub b: DMatrix<f64>,
}

impl ServoPlant {
    /// Builds and discretises the plant for time constant `tau` [s] and sample time `h` [s].
    pub fn new(tau: f64, h: f64) -> Result<Self> {
        if !tau.is_finite() || tau < 0.0 {
            return Err(Error::option(
                "tau",
                format!("neglected time constant must be finite and ≥ 0, got {tau}"),
            ));
        }
        if !h.is_finite() || h <= 0.0 {
            return Err(Error::option(
                "h",
                format!("sampling interval must be finite and > 0, got {h}"),
            ));
        }
        let (ac, bc) = Self::continuous(tau);
        let (a, b) = zoh(&ac, &bc, h);
        Ok(ServoPlant { tau, h, a, b })
    }

    /// The continuous realisation (A_c, B_c) of the module docs.
    pub fn continuous(tau: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        if tau == 0.0 {
            (
                DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -1.0]),
                DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            )
        } else {
            (
                DMatrix::from_row_slice(
                    3,
                    3,
                    &[0.0, 1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, -1.0 / tau],
                ),
                DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 1.0 / tau]),
            )
        }
    }

    /// Number of states (3, or 2 when τ = 0).
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Output matrix C = [1 0 (0)]: the angle x1.
    pub fn c(&self) -> DMatrix<f64> {
        let mut c = DMatrix::zeros(1, self.order());
        c[(0, 0)] = 1.0;
        c
    }

    /// The full-state gain (1×n) of a feedback on (x1, x2): [k1, k2, 0].
    pub fn pad_gain(&self, k: [f64; 2]) -> DMatrix<f64> {
        let mut kk = DMatrix::zeros(1, self.order());
        kk[(0, 0)] = k[0];
        kk[(0, 1)] = k[1];
        kk
    }

    /// One sampled step x_{k+1} = A x_k + B u_k (x has [`ServoPlant::order`] entries).
    pub fn step(&self, x: &[f64], u: f64) -> Vec<f64> {
        let n = self.order();
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| self.a[(i, j)] * x.get(j).copied().unwrap_or(0.0))
                    .sum::<f64>()
                    + self.b[(i, 0)] * u
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm_agrees_with_nalgebras_pade_on_the_servo_matrices() {
        for &tau in &[0.2, 0.1, 0.05, 0.02, 0.01, 0.001, 1.0] {
            let (ac, bc) = ServoPlant::continuous(tau);
            let mut aug = DMatrix::<f64>::zeros(4, 4);
            aug.view_mut((0, 0), (3, 3)).copy_from(&ac);
            aug.view_mut((0, 3), (3, 1)).copy_from(&bc);
            for &h in &[0.01, 0.1, 1.0] {
                let m = &aug * h;
                let (ours, pade) = (expm(&m), m.clone().exp());
                let err = (&ours - &pade).amax() / pade.amax();
                assert!(err < 1e-13, "τ = {tau}, h = {h}: relative error {err:e}");
            }
        }
        assert_eq!(expm(&DMatrix::zeros(3, 3)), DMatrix::identity(3, 3));
    }

    #[test]
    fn tau_zero_matches_closed_form() {
        // 1/(s(s+1)) with ZOH: A = [[1, 1−e^{−h}], [0, e^{−h}]], B = [h − 1 + e^{−h}, 1 − e^{−h}].
        let p = ServoPlant::new(0.0, 0.1).unwrap();
        let e = libm::exp(-0.1f64);
        let a = [1.0, 1.0 - e, 0.0, e];
        let b = [0.1 - 1.0 + e, 1.0 - e];
        for (x, y) in p.a.iter().zip(DMatrix::from_row_slice(2, 2, &a).iter()) {
            assert!((x - y).abs() < 1e-14);
        }
        assert!((p.b[0] - b[0]).abs() < 1e-14 && (p.b[1] - b[1]).abs() < 1e-14);
    }

    #[test]
    fn small_tau_tends_to_two_state_plant() {
        let p0 = ServoPlant::new(0.0, 0.1).unwrap();
        let p = ServoPlant::new(1e-6, 0.1).unwrap();
        // x3 settles to u within a step: the (x1, x2) response to u approaches B of τ = 0.
        for i in 0..2 {
            assert!((p.b[i] - p0.b[i]).abs() < 1e-6, "{} vs {}", p.b[i], p0.b[i]);
            for j in 0..2 {
                assert!((p.a[(i, j)] - p0.a[(i, j)]).abs() < 1e-9);
            }
        }
        // DC: the angle integrates: A[0,0] = 1, and x3 decays as e^{−h/τ} ≈ 0.
        assert!((p.a[(0, 0)] - 1.0).abs() < 1e-15 && p.a[(2, 2)].abs() < 1e-12);
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(ServoPlant::new(-0.1, 0.1).is_err());
        assert!(ServoPlant::new(0.1, 0.0).is_err());
        assert!(ServoPlant::new(f64::NAN, 0.1).is_err());
    }
}
