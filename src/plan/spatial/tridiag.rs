//! A twisted factorisation of a symmetric tridiagonal matrix, O(n), eliminating from both
//! ends towards the middle.
//!
//! K has diagonal `d[j]` and off-diagonal `o[j]` = K[j, j+1]; m = ⌊n/2⌋. From the top,
//! D⁺_0 = d_0, D⁺_j = d_j − o_{j−1}²/D⁺_{j−1} for j < m; from the bottom, D⁻_{n−1} = d_{n−1},
//! D⁻_j = d_j − o_j²/D⁻_{j+1} for j > m; at the twist γ = d_m − o_{m−1}²/D⁺_{m−1} −
//! o_m²/D⁻_{m+1} (the absent terms left out). K = N Δ Nᵀ with N unit lower bidiagonal above
//! the twist, unit upper below it, and Δ = diag(D⁺, γ, D⁻): K is positive definite exactly
//! when every pivot is positive. The two eliminations are independent, so each sweep runs two
//! dependency chains of half the length side by side (the LDLᵀ from one end is one chain of
//! divisions and products as long as the matrix: the solver's Newton systems are latency
//! bound, not throughput bound). The factorisation fails (returns `false`) when a pivot is
//! ≤ ε·|d_j| (ε = 1e-13): K is then not positive definite to working precision, and the
//! caller regularises.

/// Factorisation workspace (sized once).
#[derive(Debug, Clone, Default)]
pub(crate) struct Tridiag {
    /// Reciprocal pivots: 1/D⁺_j above the twist, 1/γ at it, 1/D⁻_j below.
    pub ipiv: Vec<f64>,
    /// Multipliers: o_j/D⁺_j above the twist, o_{j−1}/D⁻_j below (unused at it).
    pub mult: Vec<f64>,
}

/// A pivot of working precision: positive beyond ε·|d_j|, finite.
#[inline(always)]
fn pivot_ok(p: f64, d: f64) -> bool {
    p > 1e-13 * d.abs() && p.is_finite()
}

impl Tridiag {
    /// A workspace for n unknowns.
    pub fn new(n: usize) -> Tridiag {
        Tridiag {
            ipiv: vec![0.0; n],
            mult: vec![0.0; n],
        }
    }

    /// Factors K = tridiag(d, o); `false` on a pivot that is not positive.
    pub fn factor(&mut self, d: &[f64], o: &[f64]) -> bool {
        let n = d.len();
        if n == 0 {
            return true;
        }
        let m = n / 2;
        // top j = 0 .. m−1 and bottom j = n−1 .. m+1, side by side
        let mut ok = true;
        for i in 0..m.max(n - 1 - m) {
            if i < m {
                let p = if i == 0 {
                    d[0]
                } else {
                    d[i] - self.mult[i - 1] * o[i - 1]
                };
                ok &= pivot_ok(p, d[i]);
                let inv = 1.0 / p;
                self.ipiv[i] = inv;
                self.mult[i] = o[i] * inv;
            }
            let j = n - 1 - i;
            if j > m {
                let p = if i == 0 {
                    d[j]
                } else {
                    d[j] - self.mult[j + 1] * o[j]
                };
                ok &= pivot_ok(p, d[j]);
                let inv = 1.0 / p;
                self.ipiv[j] = inv;
                self.mult[j] = o[j - 1] * inv;
            }
        }
        let mut g = d[m];
        if m > 0 {
            g -= self.mult[m - 1] * o[m - 1];
        }
        if m + 1 < n {
            g -= self.mult[m + 1] * o[m];
        }
        self.ipiv[m] = 1.0 / g;
        ok && pivot_ok(g, d[m])
    }

    /// Solves K x = b in place: the two eliminations towards the twist, the twist, then the
    /// two back-substitutions outwards (each pair side by side).
    pub fn solve(&self, b: &mut [f64]) {
        let n = b.len();
        if n == 0 {
            return;
        }
        let m = n / 2;
        let (l, ip) = (&self.mult, &self.ipiv);
        let half = m.max(n - 1 - m);
        for i in 1..half {
            if i < m {
                b[i] -= l[i - 1] * b[i - 1];
            }
            let j = n - 1 - i;
            if j > m {
                b[j] -= l[j + 1] * b[j + 1];
            }
        }
        let mut x = b[m];
        if m > 0 {
            x -= l[m - 1] * b[m - 1];
        }
        if m + 1 < n {
            x -= l[m + 1] * b[m + 1];
        }
        b[m] = x * ip[m];
        for i in 1..=half {
            if i <= m {
                let j = m - i;
                b[j] = b[j] * ip[j] - l[j] * b[j + 1];
            }
            let j = m + i;
            if j < n {
                b[j] = b[j] * ip[j] - l[j] * b[j - 1];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// K x for K = tridiag(d, o).
    fn apply(d: &[f64], o: &[f64], x: &[f64]) -> Vec<f64> {
        (0..d.len())
            .map(|j| {
                let mut v = d[j] * x[j];
                if j > 0 {
                    v += o[j - 1] * x[j - 1];
                }
                if j + 1 < d.len() {
                    v += o[j] * x[j + 1];
                }
                v
            })
            .collect()
    }

    #[test]
    fn solves_every_size_and_finds_a_negative_pivot_wherever_it_is() {
        for n in 1usize..12 {
            // diagonally dominant: positive definite
            let d: Vec<f64> = (0..n).map(|j| 3.0 + (j as f64 * 0.7).sin()).collect();
            let o: Vec<f64> = (0..n.saturating_sub(1))
                .map(|j| 1.0 - 0.3 * j as f64 % 1.7)
                .collect();
            let x: Vec<f64> = (0..n).map(|j| (j as f64) - 2.5).collect();
            let mut b = apply(&d, &o, &x);
            let mut t = Tridiag::new(n);
            assert!(t.factor(&d, &o), "n = {n}");
            t.solve(&mut b);
            for j in 0..n {
                assert!(
                    (b[j] - x[j]).abs() < 1e-12,
                    "n = {n}, x[{j}] = {} not {}",
                    b[j],
                    x[j]
                );
            }
            // one negative diagonal entry makes K indefinite, at any position
            for bad in 0..n {
                let mut dd = d.clone();
                dd[bad] = -1.0;
                assert!(!t.factor(&dd, &o), "n = {n}, negative at {bad}");
            }
        }
    }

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
