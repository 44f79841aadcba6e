//! ARX models and linear state-space models by least squares (paper section 3.1).
//!
//! An ARX model of order n with n_y outputs and n_u inputs is
//!
//! ```text
//! y_k + A_1 y_{k−1} + … + A_n y_{k−n} = B_1 u_{k−1} + … + B_n u_{k−n} + e_k
//! ```
//!
//! (A_i n_y×n_y, B_i n_y×n_u). Written as a regression y_kᵀ = φ_kᵀ Θ + e_kᵀ with
//! φ_k = [−y_{k−1}; …; −y_{k−n}; u_{k−1}; …; u_{k−n}] and Θ = [A_1ᵀ; …; A_nᵀ; B_1ᵀ; …; B_nᵀ],
//! the estimate minimises Σ‖e_k‖² (the normal equation of the paper), solved here by a
//! Householder QR of the column-scaled regressor matrix, which is better conditioned than
//! forming ΦᵀΦ. The residual covariance is Σ̂ = Σ ê_k ê_kᵀ / (N − p), p = n(n_y + n_u).
//!
//! With all states measured (y = x, C = I, D = 0) and n = 1 the model is the state-space
//! model x_{k+1} = A x_k + B u_k with A = −A_1, B = B_1 (paper eq. ss); [`fit_state_space`]
//! fits it directly from transitions (x_k, u_k, x_{k+1}), which also allows data made of
//! several experiments (resets).
//!
//! Failure modes (typed errors, never panics): mismatched row counts or widths
//! ([`Error::InvalidOption`]), NaN/∞ cells ([`Error::NonFinite`], 1-based row, column `y{j}` /
//! `u{j}` / `x{j}` / `xNext{j}`), fewer rows than parameters ([`Error::TooFewRows`]), and
//! regressors without excitation or collinear ([`Error::NotIdentifiable`]).

use crate::{Error, Result};
use nalgebra::DMatrix;

/// Relative size of a QR pivot below which the regressors are called collinear.
const RANK_TOLERANCE: f64 = 1e-10;

/// Least squares Θ̂ = argmin ‖Y − ΦΘ‖_F by QR with column scaling; rows are samples.
///
/// Errors: no rows, fewer rows than columns, non-finite entries, or rank deficiency
/// (a scaled pivot below 10⁻¹⁰ of the largest) give [`Error::NotIdentifiable`] /
/// [`Error::TooFewRows`].
pub fn least_squares(phi: &DMatrix<f64>, y: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let (rows, p) = phi.shape();
    if y.nrows() != rows {
        return Err(Error::option(
            "y",
            format!(
                "{} rows of outputs for {} rows of regressors",
                y.nrows(),
                rows
            ),
        ));
    }
    if rows < p.max(1) {
        return Err(Error::TooFewRows {
            what: "least-squares data".into(),
            rows,
            needed: p.max(1),
        });
    }
    if phi.iter().chain(y.iter()).any(|v| !v.is_finite()) {
        return Err(Error::NotIdentifiable {
            message: "regressor or output data contain NaN or infinite values".into(),
        });
    }
    let scale: Vec<f64> = (0..p).map(|j| phi.column(j).norm()).collect();
    if let Some(j) = scale.iter().position(|&s| s == 0.0) {
        return Err(Error::NotIdentifiable {
            message: format!("regressor column {j} is identically zero (no excitation)"),
        });
    }
    let mut scaled = phi.clone();
    for (j, s) in scale.iter().enumerate() {
        scaled.column_mut(j).scale_mut(1.0 / s);
    }
    let qr = scaled.qr();
    let r = qr.r();
    let q = qr.q();
    let rmax = (0..p).map(|i| r[(i, i)].abs()).fold(0.0, f64::max);
    if let Some(i) = (0..p).find(|&i| r[(i, i)].abs() <= RANK_TOLERANCE * rmax) {
        return Err(Error::NotIdentifiable {
            message: format!(
                "regressor column {i} is (nearly) a combination of the others; excite the system more"
            ),
        });
    }
    let qty = q.transpose() * y;
    let mut theta = r
        .solve_upper_triangular(&qty)
        .ok_or_else(|| Error::NotIdentifiable {
            message: "triangular factor is singular".into(),
        })?;
    for (j, s) in scale.iter().enumerate() {
        theta.row_mut(j).scale_mut(1.0 / s);
    }
    Ok(theta)
}

fn residual_covariance(phi: &DMatrix<f64>, y: &DMatrix<f64>, theta: &DMatrix<f64>) -> DMatrix<f64> {
    let e = y - phi * theta;
    let dof = phi.nrows().saturating_sub(phi.ncols()).max(1) as f64;
    (e.transpose() * &e) / dof
}

fn check_finite(m: &DMatrix<f64>, name: &str) -> Result<()> {
    for r in 0..m.nrows() {
        for c in 0..m.ncols() {
            if !m[(r, c)].is_finite() {
                return Err(Error::NonFinite {
                    row: r + 1,
                    column: format!("{name}{c}"),
                });
            }
        }
    }
    Ok(())
}

/// A fitted ARX model (module docs give the equation and sign convention).
#[derive(Debug, Clone, PartialEq)]
pub struct ArxFit {
    /// Order n.
    pub order: usize,
    /// A_1 … A_n (each n_y×n_y), with 𝒜(q) = I + A_1 q⁻¹ + … + A_n q⁻ⁿ.
    pub a: Vec<DMatrix<f64>>,
    /// B_1 … B_n (each n_y×n_u), with ℬ(q) = B_1 q⁻¹ + … + B_n q⁻ⁿ.
    pub b: Vec<DMatrix<f64>>,
    /// Residual covariance Σ̂ (n_y×n_y).
    pub residual_covariance: DMatrix<f64>,
    /// Number of equations used (N − n).
    pub equations: usize,
}

impl ArxFit {
    /// For n = 1 with y = x: the state-space pair (A, B) = (−A_1, B_1); `None` for n ≠ 1.
    pub fn to_state_space(&self) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        if self.order != 1 {
            return None;
        }
        Some((-&self.a[0], self.b[0].clone()))
    }

    /// One-step prediction ŷ_k from past data (rows = samples, k ≥ n); `None` if k < n or
    /// out of range.
    pub fn predict(&self, y: &DMatrix<f64>, u: &DMatrix<f64>, k: usize) -> Option<DMatrix<f64>> {
        if k < self.order || k >= y.nrows() || k >= u.nrows() {
            return None;
        }
        let ny = self.a.first()?.nrows();
        let mut out = DMatrix::zeros(ny, 1);
        for i in 0..self.order {
            out -= &self.a[i] * y.row(k - 1 - i).transpose();
            out += &self.b[i] * u.row(k - 1 - i).transpose();
        }
        Some(out)
    }
}

/// Fits an ARX model of order `n` to outputs `y` (N×n_y) and inputs `u` (N×n_u); rows are
/// consecutive samples of one experiment.
pub fn fit_arx(y: &DMatrix<f64>, u: &DMatrix<f64>, n: usize) -> Result<ArxFit> {
    if n == 0 {
        return Err(Error::option("order", "ARX order must be at least 1"));
    }
    let (rows, ny) = y.shape();
    let nu = u.ncols();
    if ny == 0 || nu == 0 {
        return Err(Error::option(
            "y",
            "need at least one output and one input column",
        ));
    }
    if u.nrows() != rows {
        return Err(Error::option(
            "u",
            format!("{} input rows but {} output rows", u.nrows(), rows),
        ));
    }
    check_finite(y, "y")?;
    check_finite(u, "u")?;
    let p = n * (ny + nu);
    if rows < n + p {
        return Err(Error::TooFewRows {
            what: "ARX data".into(),
            rows,
            needed: n + p,
        });
    }
    let eqs = rows - n;
    let mut phi = DMatrix::zeros(eqs, p);
    let mut target = DMatrix::zeros(eqs, ny);
    for (r, k) in (n..rows).enumerate() {
        for i in 0..n {
            for j in 0..ny {
                phi[(r, i * ny + j)] = -y[(k - 1 - i, j)];
            }
            for j in 0..nu {
                phi[(r, n * ny + i * nu + j)] = u[(k - 1 - i, j)];
            }
        }
        target.row_mut(r).copy_from(&y.row(k));
    }
    let theta = least_squares(&phi, &target)?;
    let a = (0..n).map(|i| theta.rows(i * ny, ny).transpose()).collect();
    let b = (0..n)
        .map(|i| theta.rows(n * ny + i * nu, nu).transpose())
        .collect();
    Ok(ArxFit {
        order: n,
        a,
        b,
        residual_covariance: residual_covariance(&phi, &target, &theta),
        equations: eqs,
    })
}

/// A state-space model x_{k+1} = A x_k + B u_k fitted by least squares.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpaceFit {
    /// Â (n_x×n_x).
    pub a: DMatrix<f64>,
    /// B̂ (n_x×n_u).
    pub b: DMatrix<f64>,
    /// Residual covariance of x_{k+1} − Â x_k − B̂ u_k (n_x×n_x).
    pub residual_covariance: DMatrix<f64>,
}

/// Fits (Â, B̂) from transitions: row k of `x`, `u`, `x_next` holds x_k, u_k, x_{k+1}
/// (the n = 1, y = x ARX model; rows need not be consecutive).
pub fn fit_state_space(
    x: &DMatrix<f64>,
    u: &DMatrix<f64>,
    x_next: &DMatrix<f64>,
) -> Result<StateSpaceFit> {
    let (rows, nx) = x.shape();
    let nu = u.ncols();
    if nx == 0 || nu == 0 {
        return Err(Error::option(
            "x",
            "need at least one state and one input column",
        ));
    }
    if u.nrows() != rows || x_next.shape() != (rows, nx) {
        return Err(Error::option(
            "xNext",
            format!(
                "x is {rows}×{nx}, u is {}×{nu}, xNext is {}×{}: rows and state widths must agree",
                u.nrows(),
                x_next.nrows(),
                x_next.ncols()
            ),
        ));
    }
    check_finite(x, "x")?;
    check_finite(u, "u")?;
    check_finite(x_next, "xNext")?;
    let mut phi = DMatrix::zeros(rows, nx + nu);
    phi.columns_mut(0, nx).copy_from(x);
    phi.columns_mut(nx, nu).copy_from(u);
    let theta = least_squares(&phi, x_next)?;
    Ok(StateSpaceFit {
        a: theta.rows(0, nx).transpose(),
        b: theta.rows(nx, nu).transpose(),
        residual_covariance: residual_covariance(&phi, x_next, &theta),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha12Rng;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn second_order_siso_arx_recovers_parameters_and_noise_variance() {
        // y_k − 1.5 y_{k−1} + 0.7 y_{k−2} = 1.0 u_{k−1} + 0.5 u_{k−2} + e_k, σ_e = 0.1.
        let mut rng = ChaCha12Rng::seed_from_u64(7);
        let nrm = Normal::new(0.0, 1.0).unwrap();
        let n = 5000;
        let mut y = DMatrix::zeros(n, 1);
        let mut u = DMatrix::zeros(n, 1);
        for k in 0..n {
            u[(k, 0)] = nrm.sample(&mut rng);
            if k >= 2 {
                y[(k, 0)] = 1.5 * y[(k - 1, 0)] - 0.7 * y[(k - 2, 0)]
                    + u[(k - 1, 0)]
                    + 0.5 * u[(k - 2, 0)]
                    + 0.1 * nrm.sample(&mut rng);
            }
        }
        let f = fit_arx(&y, &u, 2).unwrap();
        assert!((f.a[0][(0, 0)] + 1.5).abs() < 0.01, "{}", f.a[0]);
        assert!((f.a[1][(0, 0)] - 0.7).abs() < 0.01);
        assert!((f.b[0][(0, 0)] - 1.0).abs() < 0.01);
        assert!((f.b[1][(0, 0)] - 0.5).abs() < 0.01);
        let var = f.residual_covariance[(0, 0)];
        assert!((var - 0.01).abs() < 0.001, "{var}");
        let p = f.predict(&y, &u, 10).unwrap();
        assert!((p[(0, 0)] - y[(10, 0)]).abs() < 0.5);
    }

    #[test]
    fn state_space_from_noise_free_transitions_is_exact() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, -0.2, 0.9]);
        let b = DMatrix::from_row_slice(2, 1, &[0.005, 0.1]);
        let mut rng = ChaCha12Rng::seed_from_u64(3);
        let nrm = Normal::new(0.0, 1.0).unwrap();
        let n = 50;
        let x = DMatrix::from_fn(n, 2, |_, _| nrm.sample(&mut rng));
        let u = DMatrix::from_fn(n, 1, |_, _| nrm.sample(&mut rng));
        let xn = (&a * x.transpose() + &b * u.transpose()).transpose();
        let f = fit_state_space(&x, &u, &xn).unwrap();
        assert!((&f.a - &a).norm() < 1e-12 && (&f.b - &b).norm() < 1e-12);
        assert!(f.residual_covariance.norm() < 1e-20);
        // Same through the ARX route on one trajectory with n = 1.
        let mut y = DMatrix::zeros(n, 2);
        for k in 1..n {
            let next = &a * y.row(k - 1).transpose() + &b * u[(k - 1, 0)];
            y.row_mut(k).copy_from(&next.transpose());
        }
        y.row_mut(0).fill(0.0);
        let arx = fit_arx(&y, &u, 1).unwrap();
        let (aa, bb) = arx.to_state_space().unwrap();
        assert!(
            (&aa - &a).norm() < 1e-9 && (&bb - &b).norm() < 1e-9,
            "{aa} {bb}"
        );
    }

    #[test]
    fn bad_data_are_typed_errors() {
        let y = DMatrix::from_element(10, 1, 1.0);
        let mut u = DMatrix::from_fn(10, 1, |i, _| i as f64);
        // Constant output: −y_{k−1} is constant, u has a trend: identifiable? The output
        // column equals a constant that u cannot reproduce, but with a zero-input column:
        let z = DMatrix::zeros(10, 1);
        assert!(matches!(
            fit_arx(&y, &z, 1),
            Err(Error::NotIdentifiable { .. })
        ));
        u[(4, 0)] = f64::NAN;
        match fit_arx(&y, &u, 1) {
            Err(Error::NonFinite { row, column }) => assert_eq!((row, column.as_str()), (5, "u0")),
            e => panic!("{e:?}"),
        }
        assert!(matches!(
            fit_arx(&y.rows(0, 2).into_owned(), &z.rows(0, 2).into_owned(), 1),
            Err(Error::TooFewRows { .. })
        ));
        assert!(matches!(
            fit_arx(&y, &z, 0),
            Err(Error::InvalidOption { .. })
        ));
        assert!(matches!(
            fit_state_space(&y, &z.rows(0, 5).into_owned(), &y),
            Err(Error::InvalidOption { .. })
        ));
    }
}
