//! The global reference: a convex space-domain formulation solved as an SOCP on Clarabel.
//!
//! Variables per node j = 0 … N: E_j = w_j²/2 (kinetic energy per mass [m²/s²]) and the node
//! speed w_j [m/s]; per segment k: the duration τ_k [s] and the energy epigraph e_k [J].
//! Each segment has constant acceleration a_k = (E_{k+1} − E_k)/Δx_k, so for a force or
//! torque model (input term `u`, θ_u ≠ 0) the input
//!
//! ```text
//! u_k = (a_k − θ_1 − θ_v (w_k + w_{k+1})/2 − θ_v² (E_k + E_{k+1}) − θ_α α_k − θ_α² α_k²) / θ_u
//! ```
//!
//! is affine in (E, w), and so is the work W_k = c_P u_k Δx_k (c_P = 1 for a force, 1/R for a
//! torque). The battery energy max(θ7 W_k, θ8 W_k) = η(W_k) W_k is convex because θ7 ≥ θ8
//! (the exact efficiency step, no smoothing): e_k ≥ θ7 W_k, e_k ≥ θ8 W_k. Time is
//! τ_k (w_k + w_{k+1}) ≥ 2Δx_k (a rotated second-order cone), Σ τ_k ≤ T, and w_j² ≤ 2E_j (a
//! rotated cone, tight at the optimum because higher w only shortens time). Speed limits:
//! w_j ≤ min of the adjacent segment limits, E_j = w_j = 0 at a stop; |a_k| ≤ v̇_lim; u_min ≤ u_k ≤ u_max.
//!
//! This is a relaxation of the same physical problem in another discretisation (node speeds,
//! constant acceleration per segment), solved to global optimality: a reference for the
//! temporal plan. Power limits are not affine here and are omitted (the reference is then a
//! further relaxation). Models with a power input (`u/v`) are not supported (`None`).
//! Minimum time of this formulation: the same SOCP minimising Σ τ_k.

use super::conic::{Conic, ConicSolution, ConicStatus};
use super::grid::Grid;
use super::Limits;
use crate::model::{InputKind, Model, Term};

/// A solved reference.
#[derive(Debug, Clone)]
pub(crate) struct RefSolution {
    /// Conic outcome.
    pub status: ConicStatus,
    /// Battery energy Σ max(θ7 W, θ8 W) [J].
    pub energy: f64,
    /// Σ τ_k [s].
    pub time: f64,
    /// Segment durations τ_k [s].
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))] // the temporal SQP's (not in wasm)
    pub tau: Vec<f64>,
    /// Node kinetic energies per mass E_j [m²/s²].
    pub e: Vec<f64>,
}

/// Solves the reference: minimum energy with Σ τ ≤ `final_time`, or minimum time when `None`.
/// Returns `None` for models the formulation does not cover.
pub(crate) fn solve(
    grid: &Grid,
    model: &Model,
    limits: &Limits,
    final_time: Option<f64>,
) -> Option<RefSolution> {
    if model.input_term() != Term::U {
        return None;
    }
    let cp = match model.input {
        InputKind::Force => 1.0,
        InputKind::Torque { radius } => 1.0 / radius,
        InputKind::Power => return None,
    };
    let n = grid.segments();
    let th_u = model.input_coefficient();
    let dxm = grid.dx.iter().sum::<f64>() / n as f64;
    let p = Layout {
        grid,
        model,
        limits,
        n,
        ie: 0,
        iw: n + 1,
        it: 2 * n + 2,
        ien: 3 * n + 2,
        cp,
        th_u,
        escale: (cp / th_u.abs()) * dxm, // work of 1 m/s² over a mean segment [J]
        uscale: limits.input_scale().unwrap_or(1.0),
    };
    let mut c = Conic::new(4 * n + 2);
    match final_time {
        Some(_) => (0..n).for_each(|k| c.q[p.ien + k] = 1.0),
        None => (0..n).for_each(|k| c.q[p.it + k] = 1.0 / dxm),
    }
    p.node_rows(&mut c);
    if let Some(tf) = final_time {
        let co: Vec<(usize, f64)> = (0..n).map(|k| (p.it + k, 1.0)).collect();
        c.le(&co, tf);
    }
    for k in 0..n {
        p.segment_rows(&mut c, k);
    }
    for j in 1..n {
        // w² ≤ 2E:  ‖(2w, 2E − 1)‖ ≤ 2E + 1
        c.soc(&[
            (&[(p.ie + j, -2.0)], 1.0),
            (&[(p.iw + j, -2.0)], 0.0),
            (&[(p.ie + j, -2.0)], -1.0),
        ]);
    }
    Some(p.solution(c.solve()))
}

/// The reference problem's variables: node energies E (at `ie`), node speeds w (`iw`),
/// segment durations τ (`it`) and segment energies e (`ien`), with the model's constants.
struct Layout<'a> {
    grid: &'a Grid,
    model: &'a Model,
    limits: &'a Limits,
    n: usize,
    ie: usize,
    iw: usize,
    it: usize,
    ien: usize,
    /// Force per unit input (1, or 1/R for torque).
    cp: f64,
    /// θ_u.
    th_u: f64,
    /// Work of 1 m/s² over a mean segment [J] (scale of the energy rows).
    escale: f64,
    /// Scale of the input rows.
    uscale: f64,
}

impl Layout<'_> {
    /// θ of `t` (0 when the model has no such term).
    fn th(&self, t: Term) -> f64 {
        self.model.coefficient(t).unwrap_or(0.0)
    }

    /// Boundary and stop speeds, node speed limits.
    fn node_rows(&self, c: &mut Conic) {
        let (g, n, ie, iw) = (self.grid, self.n, self.ie, self.iw);
        let (vs, ve) = (g.start_speed, g.end_speed);
        c.eq(&[(ie, 1.0)], 0.5 * vs * vs);
        c.eq(&[(ie + n, 1.0)], 0.5 * ve * ve);
        c.eq(&[(iw, 1.0)], vs);
        c.eq(&[(iw + n, 1.0)], ve);
        for &j in &g.stops {
            c.eq(&[(ie + j, 1.0)], 0.0);
            c.eq(&[(iw + j, 1.0)], 0.0);
        }
        for j in 1..n {
            let lim = g.limit[j - 1].min(g.limit[j]);
            c.le(&[(iw + j, 1.0)], lim);
            c.le(&[(iw + j, -1.0)], 0.0);
            c.le(&[(ie + j, 1.0)], 0.5 * lim * lim);
        }
    }

    /// Segment k: acceleration and input limits, the energy epigraph e_k ≥ η W_k and the
    /// duration cone τ (w_k + w_{k+1}) ≥ 2 dx.
    fn segment_rows(&self, c: &mut Conic, k: usize) {
        let (ie, iw, it, ien) = (self.ie, self.iw, self.it, self.ien);
        let (limits, th_u) = (self.limits, self.th_u);
        let th = |t: Term| self.th(t);
        let dx = self.grid.dx[k];
        let al = self.grid.slope[k];
        // a_k = (E_{k+1} − E_k)/dx
        let acc = [(ie + k + 1, 1.0 / dx), (ie + k, -1.0 / dx)];
        c.le(&acc, limits.accel_max);
        c.le(
            &[(acc[0].0, -acc[0].1), (acc[1].0, -acc[1].1)],
            limits.accel_max,
        );
        // u_k = (a − r)/θ_u: coefficients on E_k, E_{k+1}, w_k, w_{k+1} and a constant
        let r0 = th(Term::One) + th(Term::Alpha) * al + th(Term::Alpha2) * al * al;
        let cu = [
            (ie + k, (-1.0 / dx - th(Term::V2)) / th_u),
            (ie + k + 1, (1.0 / dx - th(Term::V2)) / th_u),
            (iw + k, -0.5 * th(Term::V) / th_u),
            (iw + k + 1, -0.5 * th(Term::V) / th_u),
        ];
        let u0 = -r0 / th_u;
        if let Some(hi) = limits.input_max {
            let r: Vec<_> = cu.iter().map(|&(i, a)| (i, a / self.uscale)).collect();
            c.le(&r, (hi - u0) / self.uscale);
        }
        if let Some(lo) = limits.input_min {
            let r: Vec<_> = cu.iter().map(|&(i, a)| (i, -a / self.uscale)).collect();
            c.le(&r, (u0 - lo) / self.uscale);
        }
        // e_k ≥ η W_k, W = cp dx u (scaled by escale): η W − e ≤ 0
        for eta in [self.model.efficiency.drive, self.model.efficiency.regen] {
            let f = eta * self.cp * dx / self.escale;
            let mut r: Vec<_> = cu.iter().map(|&(i, a)| (i, a * f)).collect();
            r.push((ien + k, -1.0));
            c.le(&r, -u0 * f);
        }
        // τ (w_k + w_{k+1}) ≥ 2 dx:  ‖(2√(2dx), τ − σ)‖ ≤ τ + σ
        let z = 2.0 * (2.0 * dx).sqrt();
        c.soc(&[
            (&[(it + k, -1.0), (iw + k, -1.0), (iw + k + 1, -1.0)], 0.0),
            (&[], z),
            (&[(it + k, -1.0), (iw + k, 1.0), (iw + k + 1, 1.0)], 0.0),
        ]);
    }

    /// The energy η(W)·W of the solution's node energies and speeds, and the durations they
    /// imply.
    fn solution(&self, s: ConicSolution) -> RefSolution {
        let (g, n, ie, iw) = (self.grid, self.n, self.ie, self.iw);
        let th = |t: Term| self.th(t);
        let x = &s.x;
        let mut energy = 0.0;
        let mut tau = Vec::with_capacity(n);
        for k in 0..n {
            let dx = g.dx[k];
            let (e0, e1, w0, w1) = (x[ie + k], x[ie + k + 1], x[iw + k], x[iw + k + 1]);
            let a = (e1 - e0) / dx;
            let r = th(Term::One)
                + th(Term::V) * 0.5 * (w0 + w1)
                + th(Term::V2) * (e0 + e1)
                + th(Term::Alpha) * g.slope[k]
                + th(Term::Alpha2) * g.slope[k].powi(2);
            let w = self.cp * dx * (a - r) / self.th_u;
            energy += self.model.efficiency.exact(w) * w;
            // the duration implied by the node speeds (≥ τ up to solver accuracy)
            let sig = (w0 + w1).max(1e-12);
            tau.push(2.0 * dx / sig);
        }
        let time = tau.iter().sum();
        RefSolution {
            status: s.status,
            energy,
            time,
            tau,
            e: x[ie..=ie + n].iter().map(|v| v.max(0.0)).collect(),
        }
    }
}
