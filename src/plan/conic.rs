//! A small builder for Clarabel conic programs
//! `min ½ xᵀPx + qᵀx  s.t.  A x + s = b,  s ∈ K` (K a product of zero, nonnegative and
//! second-order cones, in the order the rows are added).
//!
//! Rows are added in blocks of one cone each; consecutive blocks of the same kind (zero or
//! nonnegative) are merged so Clarabel sees few cones. Failure modes: Clarabel reports a
//! status other than solved (returned as [`ConicStatus`], never a panic); a setup error
//! (inconsistent dimensions, which would be a bug here) is reported as `NumericalError`.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// Outcome of one conic solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ConicStatus {
    /// Solved (or solved to reduced accuracy).
    Solved,
    /// Primal infeasible.
    Infeasible,
    /// Anything else (iteration limit, numerical trouble, setup failure).
    Failed,
}

/// Solution of a conic program.
#[derive(Debug, Clone)]
pub(crate) struct ConicSolution {
    /// Outcome.
    pub status: ConicStatus,
    /// Primal solution x.
    pub x: Vec<f64>,
    /// Dual variables z, one per row (≥ 0 on nonnegative rows).
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))] // the temporal SQP's (not in wasm)
    pub z: Vec<f64>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Zero,
    Nonneg,
    Soc,
}

/// Incrementally built conic program.
pub(crate) struct Conic {
    n: usize,
    p_i: Vec<usize>,
    p_j: Vec<usize>,
    p_v: Vec<f64>,
    /// Linear cost q.
    pub q: Vec<f64>,
    a_i: Vec<usize>,
    a_j: Vec<usize>,
    a_v: Vec<f64>,
    b: Vec<f64>,
    cones: Vec<(Kind, usize)>,
}

impl Conic {
    /// An empty program in `n` variables.
    pub fn new(n: usize) -> Self {
        Conic {
            n,
            p_i: Vec::new(),
            p_j: Vec::new(),
            p_v: Vec::new(),
            q: vec![0.0; n],
            a_i: Vec::new(),
            a_j: Vec::new(),
            a_v: Vec::new(),
            b: Vec::new(),
            cones: Vec::new(),
        }
    }

    /// Adds `v` to P[i, j] (and its mirror); only the upper triangle is stored.
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))] // the temporal SQP's (not in wasm)
    pub fn add_p(&mut self, i: usize, j: usize, v: f64) {
        if v == 0.0 {
            return;
        }
        let (r, c) = if i <= j { (i, j) } else { (j, i) };
        self.p_i.push(r);
        self.p_j.push(c);
        self.p_v.push(v);
    }

    fn push_row(&mut self, coeffs: &[(usize, f64)], b: f64) -> usize {
        let r = self.b.len();
        for &(j, v) in coeffs {
            if v != 0.0 {
                self.a_i.push(r);
                self.a_j.push(j);
                self.a_v.push(v);
            }
        }
        self.b.push(b);
        r
    }

    fn open(&mut self, kind: Kind, len: usize) {
        match self.cones.last_mut() {
            Some((k, l)) if *k == kind && kind != Kind::Soc => *l += len,
            _ => self.cones.push((kind, len)),
        }
    }

    /// Adds the row `Σ a_j x_j ≤ b`; returns the row index.
    pub fn le(&mut self, coeffs: &[(usize, f64)], b: f64) -> usize {
        self.open(Kind::Nonneg, 1);
        self.push_row(coeffs, b)
    }

    /// Adds the row `Σ a_j x_j = b`; returns the row index.
    pub fn eq(&mut self, coeffs: &[(usize, f64)], b: f64) -> usize {
        self.open(Kind::Zero, 1);
        self.push_row(coeffs, b)
    }

    /// Adds a second-order cone `s_0 ≥ ‖(s_1, …)‖` with `s_i = b_i − a_iᵀx`, one row per entry.
    pub fn soc(&mut self, rows: &[(&[(usize, f64)], f64)]) {
        self.open(Kind::Soc, rows.len());
        for (c, b) in rows {
            self.push_row(c, *b);
        }
    }

    /// Solves with Clarabel (quiet, default tolerances 10⁻⁸).
    pub fn solve(self) -> ConicSolution {
        self.solve_to(1e-8)
    }

    /// Solves with Clarabel (quiet) to the absolute/relative gap and feasibility tolerance
    /// `tol` (Clarabel's `tol_gap_abs`, `tol_gap_rel`, `tol_feas`).
    pub fn solve_to(self, tol: f64) -> ConicSolution {
        let m = self.b.len();
        let fail = |n: usize, m: usize| ConicSolution {
            status: ConicStatus::Failed,
            x: vec![0.0; n],
            z: vec![0.0; m],
        };
        let p = CscMatrix::new_from_triplets(self.n, self.n, self.p_i, self.p_j, self.p_v);
        let a = CscMatrix::new_from_triplets(m, self.n, self.a_i, self.a_j, self.a_v);
        let cones: Vec<SupportedConeT<f64>> = self
            .cones
            .iter()
            .map(|&(k, l)| match k {
                Kind::Zero => SupportedConeT::ZeroConeT(l),
                Kind::Nonneg => SupportedConeT::NonnegativeConeT(l),
                Kind::Soc => SupportedConeT::SecondOrderConeT(l),
            })
            .collect();
        let settings = DefaultSettings {
            verbose: false,
            max_iter: 200,
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            ..DefaultSettings::default()
        };
        let Ok(mut solver) = DefaultSolver::new(&p, &self.q, &a, &self.b, &cones, settings) else {
            return fail(self.n, m);
        };
        solver.solve();
        let sol = &solver.solution;
        let status = match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => ConicStatus::Solved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                ConicStatus::Infeasible
            }
            _ => ConicStatus::Failed,
        };
        if sol.x.iter().any(|v| !v.is_finite()) {
            return fail(self.n, m);
        }
        ConicSolution {
            status,
            x: sol.x.clone(),
            z: sol.z.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_small_qp_and_an_socp() {
        // min ½(x0² + x1²) − x0 − x1  s.t. x0 + x1 ≤ 1  →  x = (½, ½), z = ½.
        let mut c = Conic::new(2);
        c.add_p(0, 0, 1.0);
        c.add_p(1, 1, 1.0);
        c.q = vec![-1.0, -1.0];
        c.le(&[(0, 1.0), (1, 1.0)], 1.0);
        let s = c.solve();
        assert_eq!(s.status, ConicStatus::Solved);
        assert!((s.x[0] - 0.5).abs() < 1e-7 && (s.x[1] - 0.5).abs() < 1e-7);
        assert!((s.z[0] - 0.5).abs() < 1e-6);
        // min t s.t. t ≥ ‖(x0 − 3, 4)‖ → t = 4 at x0 = 3.
        let mut c = Conic::new(2);
        c.q = vec![0.0, 1.0];
        c.soc(&[(&[(1, -1.0)], 0.0), (&[(0, -1.0)], -3.0), (&[], 4.0)]);
        let s = c.solve();
        assert_eq!(s.status, ConicStatus::Solved);
        assert!((s.x[1] - 4.0).abs() < 1e-6 && (s.x[0] - 3.0).abs() < 1e-4);
    }
}
