//! LDLᵀ of a symmetric tridiagonal matrix, in place, O(n).
//!
//! K has diagonal `d[j]` and off-diagonal `o[j]` = K[j, j+1]. The factorisation
//! D_0 = d_0, l_j = o_j/D_j, D_{j+1} = d_{j+1} − l_j o_j fails (returns `false`) when a pivot
//! D_j ≤ ε·|d_j| (ε = 1e-13): K is then not positive definite to working precision, and the
//! caller regularises.

/// Factorisation workspace (sized once).
#[derive(Debug, Clone, Default)]
pub(crate) struct Tridiag {
    /// Reciprocal pivots 1/D_j.
    pub ipiv: Vec<f64>,
    /// Multipliers l_j.
    pub mult: Vec<f64>,
}

impl Tridiag {
    /// A workspace for n unknowns.
    pub fn new(n: usize) -> Tridiag {
        Tridiag {
            ipiv: vec![0.0; n],
            mult: vec![0.0; n],
        }
    }

    /// Factors K = tridiag(d, o); `false` on a non-positive pivot.
    pub fn factor(&mut self, d: &[f64], o: &[f64]) -> bool {
        let n = d.len();
        let mut prev = 0.0;
        for j in 0..n {
            let dj = if j == 0 {
                d[0]
            } else {
                d[j] - self.mult[j - 1] * o[j - 1]
            };
            if dj.is_nan() || dj <= 1e-13 * d[j].abs() || !dj.is_finite() {
                return false;
            }
            let inv = 1.0 / dj;
            self.ipiv[j] = inv;
            if j + 1 < n {
                self.mult[j] = o[j] * inv;
            }
            prev = dj;
        }
        prev > 0.0
    }

    /// Solves K x = b in place: L y = b and z = D⁻¹y in one forward sweep (y carried in a
    /// register), then Lᵀx = z backward.
    pub fn solve(&self, b: &mut [f64]) {
        let n = b.len();
        if n == 0 {
            return;
        }
        let mut y = b[0];
        b[0] = y * self.ipiv[0];
        let rest = b[1..].iter_mut().zip(&self.mult).zip(&self.ipiv[1..]);
        for ((bj, &l), &ip) in rest {
            y = *bj - l * y;
            *bj = y * ip;
        }
        for j in (0..n - 1).rev() {
            b[j] -= self.mult[j] * b[j + 1];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_tridiagonal_system_and_rejects_an_indefinite_one() {
        let d = [4.0, 5.0, 6.0, 3.0];
        let o = [1.0, -2.0, 0.5];
        let x = [1.0, -1.0, 2.0, 0.5];
        let mut b = [0.0; 4];
        for j in 0..4 {
            b[j] = d[j] * x[j];
            if j > 0 {
                b[j] += o[j - 1] * x[j - 1];
            }
            if j < 3 {
                b[j] += o[j] * x[j + 1];
            }
        }
        let mut t = Tridiag::new(4);
        assert!(t.factor(&d, &o));
        t.solve(&mut b);
        for j in 0..4 {
            assert!((b[j] - x[j]).abs() < 1e-14);
        }
        assert!(!t.factor(&[1.0, 1.0], &[2.0]));
    }
}
