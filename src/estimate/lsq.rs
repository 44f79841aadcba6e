//! Equation-error least squares on a smoothed numerical derivative (the initial guess of PEM).
//!
//! For each used sample k a quadratic v ≈ c₀ + c₁τ + c₂τ² (τ = t_j − t_k) is fitted by least
//! squares to the samples of the same segment with |τ| ≤ w (the derivative window; a
//! Savitzky–Golay filter that also works for irregular sampling), giving v̇_k ≈ c₁. For a
//! symmetric window c₁ = Σ τ_j v_j / Σ τ_j², the average of v̇ under the kernel K(τ) ∝ w² − τ²;
//! each regressor is smoothed with the same kernel, φ̄_{i,k} = Σ K_j φ_i(u_j, v_j, α_j) / Σ K_j,
//! so that both sides of v̇ = Σ θ_i φ_i see the same averaging. Then
//!
//! ```text
//! θ̂ = argmin Σ_k (v̇_k − Σ_i θ_i φ̄_{i,k})²       (normal equations, Jacobi-scaled Cholesky)
//! ```
//!
//! With an input lag T the regressors use the lag-filtered input u_m (exact under the ZOH:
//! u_m,k+1 = u_k + (u_m,k − u_k) e^{−(t_{k+1}−t_k)/T}, see [`lag_filter`]).
//!
//! Samples with fewer than 5 neighbours in their window are skipped. The equation errors are
//! correlated by the smoothing, so the covariance σ̂²(ΦᵀΦ)⁻¹ reported for `method: "lsq"` is
//! optimistic; the noise in φ̄ (errors in variables) biases θ̂ slightly towards zero.

use super::lm::spd_inverse;
use super::prepare::Data;
use crate::model::Term;
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// Regressors and regressand of the equation-error problem.
pub(crate) struct Regression {
    /// φ̄ per term (same order as the terms given to [`Regression::new`]), per row.
    pub phi: Vec<Vec<f64>>,
    /// v̇ estimate per row.
    pub y: Vec<f64>,
    /// Smoothed speed at every sample (measured v where it could not be smoothed).
    pub v_smooth: Vec<f64>,
    /// Per row: its sample k and the window [lo, hi) of samples it averages over.
    windows: Vec<(usize, usize, usize)>,
}

impl Regression {
    /// Builds the regression for `terms` with derivative half-window `w` [s], using `input`
    /// (e.g. a lag-filtered u_m) instead of the logged u when given.
    pub(crate) fn new(data: &Data, terms: &[Term], w: f64, input: Option<&[f64]>) -> Regression {
        let uu = input.unwrap_or(&data.u);
        let mut phi = vec![Vec::new(); terms.len()];
        let mut y = Vec::new();
        let mut v_smooth = data.v.clone();
        let mut windows = Vec::new();
        let power = terms.iter().any(|t| t.needs_min_speed());
        for &(s0, s1) in &data.segments {
            let mut lo = s0;
            let mut hi = s0;
            for k in s0..s1 {
                let tk = data.t[k];
                while data.t[lo] < tk - w {
                    lo += 1;
                }
                while hi < s1 && data.t[hi] <= tk + w {
                    hi += 1;
                }
                if hi - lo < 5 || !data.used[k] {
                    continue;
                }
                // Local quadratic fit: normal equations in (1, τ, τ²), M = Σ z zᵀ with the moments
                // Σ τ^i (i = 0…4), solved for c₀, c₁ by the cofactor formula (written out: in
                // the size-optimised wasm build nalgebra's 3×3 inverse is a slow call per sample).
                let (mut s0, mut s1, mut s2, mut s3, mut s4) = (0.0f64, 0.0, 0.0, 0.0, 0.0);
                let (mut b0, mut b1, mut b2) = (0.0f64, 0.0, 0.0);
                for j in lo..hi {
                    let tau = data.t[j] - tk;
                    let t2 = tau * tau;
                    let vj = data.v[j];
                    s0 += 1.0;
                    s1 += tau;
                    s2 += t2;
                    s3 += tau * t2;
                    s4 += t2 * t2;
                    b0 += vj;
                    b1 += tau * vj;
                    b2 += t2 * vj;
                }
                // M = [[s0, s1, s2], [s1, s2, s3], [s2, s3, s4]].
                let c00 = s2 * s4 - s3 * s3;
                let c01 = s1 * s4 - s2 * s3;
                let c02 = s1 * s3 - s2 * s2;
                let det = s0 * c00 - s1 * c01 + s2 * c02;
                if det == 0.0 {
                    continue;
                }
                let c11 = s0 * s4 - s2 * s2;
                let c12 = s0 * s3 - s1 * s2;
                let sol = [
                    (c00 * b0 - c01 * b1 + c02 * b2) / det,
                    (-c01 * b0 + c11 * b1 - c12 * b2) / det,
                ];
                if !sol.iter().all(|x| x.is_finite()) {
                    continue;
                }
                v_smooth[k] = sol[0];
                windows.push((k, lo, hi));
                let mut means = vec![0.0; terms.len()];
                window_means(data, (k, lo, hi), w, power, uu, terms, &mut means);
                for (col, m) in phi.iter_mut().zip(means) {
                    col.push(m);
                }
                y.push(sol[1]);
            }
        }
        Regression {
            phi,
            y,
            v_smooth,
            windows,
        }
    }

    /// The same regression (rows, v̇, smoothed speed and input-free columns) with the input
    /// columns of `terms` recomputed from `input` (e.g. u_m for another lag): equal to
    /// [`Regression::new`] with that input, without refitting the local quadratics.
    pub(crate) fn with_input(
        &self,
        data: &Data,
        terms: &[Term],
        w: f64,
        input: &[f64],
    ) -> Regression {
        let power = terms.iter().any(|t| t.needs_min_speed());
        let mut phi = self.phi.clone();
        let cols: Vec<usize> = (0..terms.len()).filter(|&i| terms[i].is_input()).collect();
        let inputs: Vec<Term> = cols.iter().map(|&i| terms[i]).collect();
        let mut means = vec![0.0; cols.len()];
        for (row, &window) in self.windows.iter().enumerate() {
            window_means(data, window, w, power, input, &inputs, &mut means);
            for (m, &i) in means.iter().zip(&cols) {
                phi[i][row] = *m;
            }
        }
        Regression {
            phi,
            y: self.y.clone(),
            v_smooth: self.v_smooth.clone(),
            windows: self.windows.clone(),
        }
    }

    /// Number of rows.
    pub(crate) fn rows(&self) -> usize {
        self.y.len()
    }

    /// Relative residual ‖(I − P)φ_i‖/‖φ_i‖ of column `i` after projection on columns `on`.
    pub(crate) fn residual_fraction(&self, i: usize, on: &[usize]) -> f64 {
        let col = &self.phi[i];
        let norm2: f64 = col.iter().map(|x| x * x).sum();
        if norm2 == 0.0 || !norm2.is_finite() {
            return 0.0;
        }
        if on.is_empty() {
            return 1.0;
        }
        let p = on.len();
        let mut a = DMatrix::zeros(p, p);
        let mut b = DVector::zeros(p);
        for (r, &ir) in on.iter().enumerate() {
            for (c, &ic) in on.iter().enumerate() {
                a[(r, c)] = dot(&self.phi[ir], &self.phi[ic]);
            }
            b[r] = dot(&self.phi[ir], col);
        }
        let Some(inv) = spd_inverse(&a) else {
            return 0.0;
        };
        let coef = inv * b;
        let mut res2 = 0.0;
        for k in 0..col.len() {
            let mut fit = 0.0;
            for (r, &ir) in on.iter().enumerate() {
                fit += coef[r] * self.phi[ir][k];
            }
            res2 += (col[k] - fit).powi(2);
        }
        (res2 / norm2).max(0.0).sqrt()
    }

    /// Least squares for the free columns, with fixed ones (index, value) moved to the left.
    /// Returns θ for all columns (fixed at their values) and the covariance of the free ones.
    pub(crate) fn solve(
        &self,
        free: &[usize],
        fixed: &[(usize, f64)],
    ) -> Result<(Vec<f64>, DMatrix<f64>, f64)> {
        let n = self.rows();
        let p = free.len();
        let mut y = self.y.clone();
        for &(i, val) in fixed {
            for k in 0..n {
                y[k] -= val * self.phi[i][k];
            }
        }
        let mut a = DMatrix::zeros(p, p);
        let mut b = DVector::zeros(p);
        for (r, &ir) in free.iter().enumerate() {
            for (c, &ic) in free.iter().enumerate() {
                a[(r, c)] = dot(&self.phi[ir], &self.phi[ic]);
            }
            b[r] = dot(&self.phi[ir], &y);
        }
        let inv = spd_inverse(&a).ok_or_else(|| Error::NotIdentifiable {
            message: "the regressors are collinear in the equation-error fit".into(),
        })?;
        let coef = &inv * b;
        let mut theta = vec![0.0; self.phi.len()];
        for &(i, val) in fixed {
            theta[i] = val;
        }
        for (r, &ir) in free.iter().enumerate() {
            theta[ir] = coef[r];
        }
        let mut ssr = 0.0;
        for k in 0..n {
            let mut e = self.y[k];
            for (i, th) in theta.iter().enumerate() {
                e -= th * self.phi[i][k];
            }
            ssr += e * e;
        }
        let dof = n.saturating_sub(p).max(1) as f64;
        Ok((theta, inv * (ssr / dof), ssr))
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The input after a first-order lag T [s] under a zero-order hold, started at u_m = u at the
/// log's first sample (and at each piece of a sub-log) and run on through every sample (as the
/// simulation does): u_m,k+1 = u_k + (u_m,k − u_k) e^{−(t_{k+1}−t_k)/T}.
pub(crate) fn lag_filter(data: &Data, lag: f64) -> Vec<f64> {
    let mut um = data.u.clone();
    for k in 1..data.len() {
        if data.break_in(k - 1, k) {
            continue;
        }
        let e = libm::exp(-(data.t[k] - data.t[k - 1]) / lag);
        um[k] = data.u[k - 1] + (um[k - 1] - data.u[k - 1]) * e;
    }
    um
}

/// The kernel-weighted means over the samples lo..hi of the window at sample k of each term
/// of `terms`, written to `out`: Σ K_j φ(u_j, v_j, α_j) / Σ K_j with the Epanechnikov weight
/// K_j = max(w² − (t_j − t_k)², 0) + 10⁻¹² w² (never all zero) and v_j floored at v_min when
/// `power` (u/v-type terms).
fn window_means(
    data: &Data,
    (k, lo, hi): (usize, usize, usize),
    w: f64,
    power: bool,
    input: &[f64],
    terms: &[Term],
    out: &mut [f64],
) {
    let tk = data.t[k];
    let mut ksum = 0.0;
    out.fill(0.0);
    for j in lo..hi {
        let tau = data.t[j] - tk;
        let kw = (w * w - tau * tau).max(0.0) + 1e-12 * w * w;
        ksum += kw;
        let vj = if power {
            data.v[j].max(data.vmin)
        } else {
            data.v[j]
        };
        for (a, t) in out.iter_mut().zip(terms) {
            *a += kw * t.eval(input[j], vj, data.alpha[j]);
        }
    }
    for a in out.iter_mut() {
        *a /= ksum;
    }
}
