//! Levenberg–Marquardt with Marquardt scaling and box bounds by projection.
//!
//! Minimises S(p) = Σ r_k(p)², r = y − ŷ(p), from the normal equations A = JᵀJ, g = Jᵀr
//! (J = ∂ŷ/∂p). Each iteration solves, in the scaled variables y = D^{1/2} δ with
//! D = diag(A) (so parameters of very different size, e.g. θ_u = 2.5e-4 beside θ_α = −9.81,
//! are treated alike),
//!
//! ```text
//! (D^{-1/2} A D^{-1/2} + λ I) y = D^{-1/2} g,     δ = D^{-1/2} y,     p⁺ = clamp(p + δ, lo, hi)
//! ```
//!
//! accepts p⁺ when S falls (λ ← λ/3) and otherwise raises λ ← 4λ. It stops with
//! * `converged` when the undamped Gauss–Newton step would lower S by less than `tol · S`
//!   (gᵀA⁻¹g ≤ tol·S), or an accepted step lowered S by less than tol²·S;
//! * `iterationLimit` after `max_iter` Jacobian evaluations;
//! * `stalled` when no step lowers S even at λ = 10¹².

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// How an iterative fit ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum FitStatus {
    /// The convergence test passed.
    Converged,
    /// `maxIterations` was reached first.
    IterationLimit,
    /// No step lowered the cost (a local minimum at a bound, or a flat direction).
    Stalled,
}

/// Cost and normal equations at a point; `None` from `normal` when not requested.
pub(crate) type Evaluation = (f64, Option<(DMatrix<f64>, DVector<f64>)>);

/// Outcome of [`minimise`].
pub(crate) struct LmResult {
    pub p: Vec<f64>,
    pub ssr: f64,
    pub jtj: DMatrix<f64>,
    pub iterations: usize,
    pub status: FitStatus,
}

/// Solves (Â + λI) y = ĝ in Jacobi-scaled variables; `None` when not positive definite.
/// A parameter with a zero column (A_ii = 0: the data do not see it, e.g. an initial speed
/// forgotten during a standstill) gets a zero step.
pub(crate) fn scaled_step(a: &DMatrix<f64>, g: &DVector<f64>, lambda: f64) -> Option<DVector<f64>> {
    let n = g.len();
    let dead: Vec<bool> = (0..n)
        .map(|i| a[(i, i)].is_nan() || a[(i, i)] <= 0.0)
        .collect();
    let d: Vec<f64> = (0..n)
        .map(|i| if dead[i] { 1.0 } else { a[(i, i)].sqrt() })
        .collect();
    let mut m = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            m[(i, j)] = if dead[i] || dead[j] {
                0.0
            } else {
                a[(i, j)] / (d[i] * d[j])
            };
        }
        m[(i, i)] += if dead[i] { 1.0 } else { lambda };
    }
    let rhs = DVector::from_iterator(n, (0..n).map(|i| if dead[i] { 0.0 } else { g[i] / d[i] }));
    let y = m.cholesky()?.solve(&rhs);
    let step = DVector::from_iterator(n, (0..n).map(|i| y[i] / d[i]));
    step.iter().all(|x| x.is_finite()).then_some(step)
}

/// Minimises Σ r² with `eval(p, jacobian)`, starting from `p0`, within [lo, hi].
pub(crate) fn minimise(
    eval: &dyn Fn(&[f64], bool) -> Evaluation,
    p0: &[f64],
    lo: &[f64],
    hi: &[f64],
    max_iter: usize,
    tol: f64,
) -> LmResult {
    let clamp = |p: &mut [f64]| {
        for i in 0..p.len() {
            p[i] = p[i].clamp(lo[i], hi[i]);
        }
    };
    let mut p = p0.to_vec();
    clamp(&mut p);
    let (mut s, ne) = eval(&p, true);
    let (mut a, mut g) =
        ne.unwrap_or_else(|| (DMatrix::zeros(p.len(), p.len()), DVector::zeros(p.len())));
    let mut lambda = 1e-3;
    let mut status = FitStatus::IterationLimit;
    let mut iterations = 0;
    while iterations < max_iter {
        iterations += 1;
        if let Some(gn) = scaled_step(&a, &g, 1e-12) {
            if gn.dot(&g) <= tol * s {
                status = FitStatus::Converged;
                break;
            }
        }
        let mut accepted = false;
        // The first trial of an iteration is usually accepted: evaluate it with the Jacobian
        // at once (one simulation instead of two); later trials without, and the Jacobian
        // after acceptance. The accepted points and costs are the same either way.
        let mut first = true;
        while lambda <= 1e12 {
            if let Some(step) = scaled_step(&a, &g, lambda) {
                let mut pn: Vec<f64> = p.iter().zip(step.iter()).map(|(x, d)| x + d).collect();
                clamp(&mut pn);
                let (sn, ne0) = eval(&pn, first);
                first = false;
                if sn < s {
                    let (sn2, ne) = match ne0 {
                        Some(ne) => (sn, Some(ne)),
                        None => eval(&pn, true),
                    };
                    let decrease = s - sn2;
                    p = pn;
                    s = sn2;
                    if let Some((an, gnv)) = ne {
                        a = an;
                        g = gnv;
                    }
                    lambda = (lambda / 3.0).max(1e-12);
                    accepted = true;
                    if decrease <= tol * tol * s {
                        status = FitStatus::Converged;
                    }
                    break;
                }
            }
            lambda *= 4.0;
        }
        if !accepted {
            status = FitStatus::Stalled;
            break;
        }
        if status == FitStatus::Converged {
            break;
        }
    }
    LmResult {
        p,
        ssr: s,
        jtj: a,
        iterations,
        status,
    }
}

/// Inverse of a symmetric positive definite matrix via Jacobi-scaled Cholesky.
pub(crate) fn spd_inverse(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let d: Vec<f64> = (0..n).map(|i| a[(i, i)].max(0.0).sqrt()).collect();
    if d.iter().any(|&x| !(x > 0.0 && x.is_finite())) {
        return None;
    }
    let m = DMatrix::from_fn(n, n, |i, j| a[(i, j)] / (d[i] * d[j]));
    let inv = m.cholesky()?.inverse();
    let out = DMatrix::from_fn(n, n, |i, j| inv[(i, j)] / (d[i] * d[j]));
    out.iter().all(|x| x.is_finite()).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_a_badly_scaled_exponential() {
        // y = a e^{-b t} with a = 3e4, b = 2e-3 over t ∈ [0, 1000].
        let t: Vec<f64> = (0..200).map(|k| k as f64 * 5.0).collect();
        // Deterministic "noise" so the minimum has a non-zero residual.
        let y: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(k, &x)| 3e4 * libm::exp(-2e-3 * x) + 10.0 * libm::sin(k as f64 * 1.7))
            .collect();
        let eval = |p: &[f64], jac: bool| -> Evaluation {
            let mut s = 0.0;
            let mut a = DMatrix::zeros(2, 2);
            let mut g = DVector::zeros(2);
            for (ti, yi) in t.iter().zip(&y) {
                let e = libm::exp(-p[1] * ti);
                let r = yi - p[0] * e;
                s += r * r;
                let j = [e, -p[0] * ti * e];
                for i in 0..2 {
                    g[i] += j[i] * r;
                    for l in 0..2 {
                        a[(i, l)] += j[i] * j[l];
                    }
                }
            }
            (s, jac.then_some((a, g)))
        };
        let r = minimise(&eval, &[1e4, 1e-3], &[0.0, 0.0], &[1e9, 1.0], 100, 1e-12);
        assert_eq!(r.status, FitStatus::Converged);
        assert!((r.p[0] / 3e4 - 1.0).abs() < 2e-3, "{:?}", r.p);
        assert!((r.p[1] / 2e-3 - 1.0).abs() < 5e-3, "{:?}", r.p);
        // At the minimum the gradient vanishes: restarting from it does not move.
        let again = minimise(&eval, &r.p, &[0.0, 0.0], &[1e9, 1.0], 100, 1e-12);
        assert!((again.p[0] - r.p[0]).abs() < 1e-6 * r.p[0]);
        // A bound is respected.
        let r = minimise(&eval, &[1e4, 1e-3], &[0.0, 0.0], &[2e4, 1.0], 100, 1e-12);
        assert!(r.p[0] <= 2e4);
    }
}
