//! The QP of one SQP step (see the module documentation of [`super`]): the quadratic model,
//! the screened and (where violated) elastic constraint rows, the time row and the box of
//! speed bounds and trust region.

use super::linearise::Linearisation;
use super::relations::{viol, KINDS};
use super::sqp::Sqp;
use crate::plan::conic::{Conic, ConicStatus};

/// A row (j, c) of the QP: transition j, constraint kind c, and the QP rows of its upper and
/// lower bound.
#[derive(Clone, Copy)]
pub(super) struct Row {
    pub j: usize,
    pub c: usize,
    pub hi: Option<usize>,
    pub lo: Option<usize>,
}

/// A built QP and where its rows are.
pub(super) struct StepQp {
    pub qp: Conic,
    pub rows: Vec<Row>,
    /// The QP row of the time constraint.
    pub t_row: Option<usize>,
    /// Variables: the N speed steps, then the elastic slacks.
    pub nv: usize,
}

/// A row kept by the screening: transition, constraint kind and its elastic slack, if any.
type Kept = (usize, usize, Option<usize>);

/// A solved step QP: its variables (step d, then slacks) and the multipliers of its rows.
pub(super) struct StepSolution {
    /// The step d (first N entries) and the elastic slacks.
    pub x: Vec<f64>,
    /// Constraint multipliers λ[j·KINDS + c] (z_hi − z_lo, zero below `multiplier_zero`).
    pub lambda: Vec<f64>,
    /// Multiplier of the time row.
    pub lambda_t: f64,
}

impl StepQp {
    /// Solves the QP to `qp_tolerance`; `None` when Clarabel does not solve it.
    pub(super) fn solve(self, sqp: &Sqp) -> Option<StepSolution> {
        let sol = self.qp.solve_to(sqp.settings.qp_tolerance);
        if sol.status != ConicStatus::Solved || sol.x.len() != self.nv {
            return None;
        }
        let mut lambda = vec![0.0; sqp.problem.transitions() * KINDS];
        for r in &self.rows {
            let zh = r.hi.map_or(0.0, |i| sol.z[i].max(0.0));
            let zl = r.lo.map_or(0.0, |i| sol.z[i].max(0.0));
            lambda[r.j * KINDS + r.c] = sqp.settings.active_multiplier(zh - zl);
        }
        let lambda_t = self.t_row.map_or(0.0, |i| sol.z[i].max(0.0));
        Some(StepSolution {
            x: sol.x,
            lambda,
            lambda_t,
        })
    }
}

impl Sqp<'_, '_> {
    /// The QP in the step d at the current iterate, with constant terms `gv[j·KINDS + c]`
    /// of the constraint rows (their values at v, or second-order-corrected values) and `tv`
    /// of the time row.
    pub(super) fn build_qp(&self, lin: &Linearisation, gv: &[f64], tv: f64) -> StepQp {
        let n = self.problem.n();
        let (kept, mut nv) = self.screen(lin, gv);
        let t_var = self.problem.final_time.filter(|_| tv > 0.0).map(|_| {
            nv += 1;
            nv - 1
        });
        let mut qp = Conic::new(nv);
        for k in 0..n {
            qp.add_p(k, k, lin.hd[k] + lin.reg);
            if k + 1 < n {
                qp.add_p(k, k + 1, lin.ho[k]);
            }
            qp.q[k] = lin.grad[k];
        }
        let rows = kept
            .iter()
            .map(|&row| self.add_row(&mut qp, lin, gv, row))
            .collect();
        let t_row = self.add_time_row(&mut qp, lin, tv, t_var);
        for k in 0..n {
            let (v, vmax, rho) = (self.v[k], self.vmax[k], self.rho);
            let up = (vmax - v).min(rho * vmax).max(0.0);
            let dn = (v - self.problem.floor(k)).min(rho * vmax).max(0.0);
            qp.le(&[(k, 1.0)], up);
            qp.le(&[(k, -1.0)], dn);
        }
        StepQp {
            qp,
            rows,
            t_row,
            nv,
        }
    }

    /// Screening: the rows a step within the trust region can bring near a bound (value
    /// within `screening_reach` times the linear reach plus `screening_margin`) or that had a
    /// multiplier; a row violated at d = 0 gets an elastic slack, so d = 0 is always feasible.
    /// Returns the kept rows and the variable count with their slacks.
    fn screen(&self, lin: &Linearisation, gv: &[f64]) -> (Vec<Kept>, usize) {
        let p = self.problem;
        let s = &self.settings;
        let mut kept = Vec::new();
        let mut nv = p.n();
        for j in 0..p.transitions() {
            let (_, ip, iq) = p.transition(j);
            let reach_of = |c: usize| {
                let gr = &lin.jets[j].grad[1 + c];
                ip.map_or(0.0, |i| gr[0].abs() * self.rho * self.vmax[i])
                    + iq.map_or(0.0, |i| gr[1].abs() * self.rho * self.vmax[i])
            };
            for (c, bd) in self.bounds.iter().enumerate() {
                if bd.lo.is_none() && bd.hi.is_none() {
                    continue;
                }
                let g = gv[j * KINDS + c];
                let reach = s.screening_reach * reach_of(c) + s.screening_margin;
                let near = bd.hi.is_some_and(|hi| g + reach >= hi)
                    || bd.lo.is_some_and(|lo| g - reach <= lo)
                    || self.lambda[j * KINDS + c] != 0.0;
                if near {
                    if viol(g, bd) > 0.0 {
                        kept.push((j, c, Some(nv)));
                        nv += 1;
                    } else {
                        kept.push((j, c, None));
                    }
                }
            }
        }
        (kept, nv)
    }

    /// Adds the linearised row lo − t ≤ g + ∇g·d ≤ hi + t (t ≥ 0 when the row has a slack,
    /// weighted μ in the objective).
    fn add_row(&self, qp: &mut Conic, lin: &Linearisation, gv: &[f64], kept: Kept) -> Row {
        let (j, c, s) = kept;
        if let Some(s) = s {
            qp.q[s] = self.mu;
        }
        let (_, ip, iq) = self.problem.transition(j);
        let jet = &lin.jets[j];
        let g = gv[j * KINDS + c];
        let mut co: Vec<(usize, f64)> = Vec::with_capacity(3);
        if let Some(i) = ip {
            co.push((i, jet.grad[1 + c][0]));
        }
        if let Some(i) = iq {
            co.push((i, jet.grad[1 + c][1]));
        }
        let hi = self.bounds[c].hi.map(|hi| {
            let mut r = co.clone();
            if let Some(s) = s {
                r.push((s, -1.0));
            }
            qp.le(&r, hi - g)
        });
        let lo = self.bounds[c].lo.map(|lo| {
            let mut r: Vec<(usize, f64)> = co.iter().map(|&(i, a)| (i, -a)).collect();
            if let Some(s) = s {
                r.push((s, -1.0));
            }
            qp.le(&r, g - lo)
        });
        if let Some(s) = s {
            qp.le(&[(s, -1.0)], 0.0);
        }
        Row { j, c, hi, lo }
    }

    /// Adds the linearised time row tv + ∇t·d ≤ t_var (the elastic slack `t_var` when the
    /// time constraint is violated at v, else hard); none without a final time.
    fn add_time_row(
        &self,
        qp: &mut Conic,
        lin: &Linearisation,
        tv: f64,
        t_var: Option<usize>,
    ) -> Option<usize> {
        self.problem.final_time?;
        let mut co: Vec<(usize, f64)> = lin.tgrad.iter().copied().enumerate().collect();
        if let Some(tvar) = t_var {
            qp.q[tvar] = self.mu;
            co.push((tvar, -1.0));
        }
        let row = qp.le(&co, -tv);
        if let Some(tvar) = t_var {
            qp.le(&[(tvar, -1.0)], 0.0);
        }
        Some(row)
    }
}
