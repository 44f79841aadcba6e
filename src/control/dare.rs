//! Discrete algebraic Riccati equation by the structure-preserving doubling algorithm (SDA).
//!
//! Solves for the stabilising X = Xᵀ ⪰ 0 of
//!
//! ```text
//! X = AᵀXA − AᵀXB (R + BᵀXB)⁻¹ BᵀXA + Q
//! ```
//!
//! SDA (Chu, Fan, Lin & Wang 2004): with A₀ = A, G₀ = B R⁻¹ Bᵀ, H₀ = Q, iterate
//!
//! ```text
//! W_k = I + G_k H_k
//! A_{k+1} = A_k W_k⁻¹ A_k
//! G_{k+1} = G_k + A_k W_k⁻¹ G_k A_kᵀ
//! H_{k+1} = H_k + A_kᵀ H_k W_k⁻¹ A_k
//! ```
//!
//! H_k → X quadratically when (A, B) is stabilisable and (A, Q^½) detectable. Each step
//! doubles the horizon of the underlying finite-horizon problem, so 2⁶⁰ steps of horizon
//! are reached in 60 iterations. The LQ gain is K = (R + BᵀXB)⁻¹ BᵀXA, u = −Kx.
//!
//! Failure modes (reported in [`DareReport`], never panicking): R not positive definite,
//! a singular W_k (no stabilising solution), no convergence within the iteration limit, or a
//! closed loop A − BK that is not Schur stable.

use crate::{Error, Result};
use nalgebra::DMatrix;

/// How [`dare`] ended: solved, or which check failed (`DareReport::message` says more).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DareStatus {
    /// Converged, residual < 1e-8, X ⪰ 0 and A − BK Schur: X and K are valid.
    Solved,
    /// R is not positive definite.
    RNotPositiveDefinite,
    /// I + G H became singular during the doubling: no stabilising solution.
    SingularDoubling,
    /// The doubling iterates overflowed (is (A, B) stabilisable?).
    Diverged,
    /// The doubling did not converge in 100 iterations.
    NotConverged,
    /// R + BᵀXB is singular: no gain.
    SingularGain,
    /// The Riccati residual is above 1e-8.
    LargeResidual,
    /// X is not positive semidefinite.
    NotPositiveSemidefinite,
    /// A − BK is not Schur (spectral radius ≥ 1).
    NotStabilising,
}

/// Outcome of [`dare`] / [`dlqr`].
#[derive(Debug, Clone)]
pub struct DareReport {
    /// The solution X (meaningful only when the status is [`DareStatus::Solved`]).
    pub x: DMatrix<f64>,
    /// LQ gain K = (R + BᵀXB)⁻¹BᵀXA.
    pub k: DMatrix<f64>,
    /// Doubling iterations used.
    pub iterations: usize,
    /// ‖AᵀXA − AᵀXB(R+BᵀXB)⁻¹BᵀXA + Q − X‖_F / max(1, ‖X‖_F).
    pub residual: f64,
    /// ‖X − Xᵀ‖_F / max(1, ‖X‖_F).
    pub asymmetry: f64,
    /// Least eigenvalue of the symmetric part of X (≥ −tol for a valid solution).
    pub min_eigenvalue: f64,
    /// Spectral radius of A − BK (< 1 for a stabilising solution).
    pub closed_loop_radius: f64,
    /// Whether every check passed, or which failed.
    pub status: DareStatus,
    /// Why the status is not `Solved`, in words with the figures (empty when solved).
    pub message: String,
}

impl DareReport {
    /// Whether every check passed ([`DareStatus::Solved`]).
    pub fn ok(&self) -> bool {
        self.status == DareStatus::Solved
    }
}

/// The shapes the DARE needs (A n×n, B n×m, Q n×n, R m×m) and finite entries; errors name
/// the matrix (`INVALID_OPTION`).
fn check_inputs(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<()> {
    let (n, m) = (a.nrows(), b.ncols());
    let shape = |x: &DMatrix<f64>| format!("{}×{}", x.nrows(), x.ncols());
    let wants = [
        ("A", a, (n, n)),
        ("B", b, (n, m)),
        ("Q", q, (n, n)),
        ("R", r, (m, m)),
    ];
    for (name, x, want) in wants {
        if x.shape() != want {
            return Err(Error::option(
                name,
                format!(
                    "is {}, needs {}×{} (A {}, B {}, Q {}, R {}: A n×n, B n×m, Q n×n, R m×m)",
                    shape(x),
                    want.0,
                    want.1,
                    shape(a),
                    shape(b),
                    shape(q),
                    shape(r)
                ),
            ));
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(Error::option(name, "has a NaN or infinite entry"));
        }
    }
    Ok(())
}

fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// Solves the DARE for (A, B, Q, R); see the module docs. Dimensions: A n×n, B n×m, Q n×n,
/// R m×m. A wrong shape or a non-finite entry is an error (`INVALID_OPTION` naming the
/// matrix); a DARE without a valid solution is a report whose status says which check failed.
pub fn dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DareReport> {
    check_inputs(a, b, q, r)?;
    let n = a.nrows();
    let fail = |status: DareStatus, msg: &str| DareReport {
        x: DMatrix::zeros(n, n),
        k: DMatrix::zeros(b.ncols(), n),
        iterations: 0,
        residual: f64::INFINITY,
        asymmetry: f64::INFINITY,
        min_eigenvalue: f64::NAN,
        closed_loop_radius: f64::INFINITY,
        status,
        message: msg.to_string(),
    };
    let rinv = match r.clone().cholesky() {
        Some(c) => c.inverse(),
        None => {
            return Ok(fail(
                DareStatus::RNotPositiveDefinite,
                "R is not positive definite",
            ))
        }
    };
    let eye = DMatrix::<f64>::identity(n, n);
    let mut ak = a.clone();
    let mut gk = b * &rinv * b.transpose();
    let mut hk = 0.5 * (q + q.transpose());
    let mut iterations = 0;
    let mut converged = false;
    for it in 1..=100 {
        iterations = it;
        let w = &eye + &gk * &hk;
        let lu = w.lu();
        let (winv_a, winv_g) = match (lu.solve(&ak), lu.solve(&gk)) {
            (Some(x), Some(y)) => (x, y),
            _ => {
                return Ok(fail(
                    DareStatus::SingularDoubling,
                    "I + G H is singular: no stabilising solution",
                ))
            }
        };
        let a_next = &ak * &winv_a;
        let g_next = &gk + &ak * &winv_g * ak.transpose();
        let h_next = &hk + ak.transpose() * &hk * &winv_a;
        let dh = (&h_next - &hk).norm();
        let scale = h_next.norm().max(1.0);
        ak = a_next;
        gk = 0.5 * (&g_next + g_next.transpose());
        hk = 0.5 * (&h_next + h_next.transpose());
        if !hk.iter().all(|x| x.is_finite()) {
            return Ok(fail(
                DareStatus::Diverged,
                "iteration diverged (is (A, B) stabilisable?)",
            ));
        }
        if dh <= 1e-13 * scale {
            converged = true;
            break;
        }
    }
    let x = hk;
    let btx = b.transpose() * &x;
    let s = r + &btx * b;
    let k = match s.clone().lu().solve(&(&btx * a)) {
        Some(k) => k,
        None => return Ok(fail(DareStatus::SingularGain, "R + BᵀXB is singular")),
    };
    let res = a.transpose() * &x * a - a.transpose() * &x * b * &k + q - &x;
    let scale = x.norm().max(1.0);
    let residual = res.norm() / scale;
    let asymmetry = (&x - x.transpose()).norm() / scale;
    let min_eigenvalue = (0.5 * (&x + x.transpose()))
        .symmetric_eigenvalues()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let closed_loop_radius = spectral_radius(&(a - b * &k));
    let (status, message) = if !converged {
        (
            DareStatus::NotConverged,
            "doubling did not converge in 100 iterations".into(),
        )
    } else if residual > 1e-8 {
        (
            DareStatus::LargeResidual,
            format!("residual {residual:.2e} above 1e-8"),
        )
    } else if min_eigenvalue < -1e-9 * scale {
        (
            DareStatus::NotPositiveSemidefinite,
            format!("X is not positive semidefinite (λ_min = {min_eigenvalue:.3e})"),
        )
    } else if closed_loop_radius >= 1.0 {
        (
            DareStatus::NotStabilising,
            format!("closed loop not stable (spectral radius {closed_loop_radius:.6})"),
        )
    } else {
        (DareStatus::Solved, String::new())
    };
    Ok(DareReport {
        status,
        x,
        k,
        iterations,
        residual,
        asymmetry,
        min_eigenvalue,
        closed_loop_radius,
        message,
    })
}

/// Discrete LQ regulator: minimises Σ xᵀQx + uᵀRu for x⁺ = Ax + Bu; returns the report whose
/// `k` is the gain of u = −Kx (same as [`dare`], errors as there).
pub fn dlqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DareReport> {
    dare(a, b, q, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_closed_form() {
        // x = a²x − a²b²x²/(r + b²x) + q  ⇒  b²x² + (r − a²r − qb²)x − qr = 0
        for &(a, b, q, r) in &[
            (1.2, 1.0, 1.0, 1.0),
            (0.5, 2.0, 3.0, 0.1),
            (1.0, 0.1, 1.0, 10.0),
        ] {
            let rep = dare(
                &DMatrix::from_element(1, 1, a),
                &DMatrix::from_element(1, 1, b),
                &DMatrix::from_element(1, 1, q),
                &DMatrix::from_element(1, 1, r),
            )
            .unwrap();
            let (qa, qb, qc) = (b * b, r - a * a * r - q * b * b, -q * r);
            let x = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
            assert!(rep.ok(), "{}", rep.message);
            assert!((rep.x[(0, 0)] - x).abs() < 1e-10 * x.max(1.0));
            assert!((rep.k[(0, 0)] - a * b * x / (r + b * b * x)).abs() < 1e-10);
        }
    }

    #[test]
    fn double_integrator_identity_weights() {
        // Discrete double integrator h = 1, Q = I, R = 1: the textbook solution has
        // K ≈ [0.4345, 1.0285] (e.g. MATLAB dlqr).
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.5, 1.0]);
        let rep = dare(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
        assert!(rep.ok(), "{}", rep.message);
        assert!(rep.residual < 1e-12 && rep.asymmetry < 1e-14);
        assert!(rep.closed_loop_radius < 1.0);
        // Bellman check of optimality: the residual is tiny, K from X.
        assert!((rep.k[(0, 0)] - 0.4345).abs() < 1e-3, "{}", rep.k);
        assert!((rep.k[(0, 1)] - 1.0285).abs() < 1e-3, "{}", rep.k);
    }

    #[test]
    fn unstabilisable_is_reported_not_panicking() {
        let a = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 0.5]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let rep = dare(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
        assert_eq!(rep.status, DareStatus::NotStabilising, "{}", rep.message);
        let rep = dare(
            &a,
            &b,
            &DMatrix::identity(2, 2),
            &DMatrix::from_element(1, 1, -1.0),
        )
        .unwrap();
        assert_eq!(rep.status, DareStatus::RNotPositiveDefinite);
        assert!(rep.message.contains("positive definite"));
    }

    #[test]
    fn wrong_shapes_and_non_finite_entries_are_errors_naming_the_matrix() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.5, 1.0]);
        let (q, r) = (DMatrix::identity(2, 2), DMatrix::identity(1, 1));
        let field = |e: crate::Error| match e {
            crate::Error::InvalidOption { field, .. } => field,
            other => panic!("{other}"),
        };
        let b3 = DMatrix::from_row_slice(3, 1, &[0.5, 1.0, 0.0]);
        assert_eq!(field(dare(&a, &b3, &q, &r).unwrap_err()), "B");
        assert_eq!(
            field(dare(&a, &b, &DMatrix::identity(3, 3), &r).unwrap_err()),
            "Q"
        );
        assert_eq!(
            field(dare(&a, &b, &q, &DMatrix::identity(2, 2)).unwrap_err()),
            "R"
        );
        let mut an = a.clone();
        an[(0, 1)] = f64::NAN;
        assert_eq!(field(dare(&an, &b, &q, &r).unwrap_err()), "A");
    }
}
