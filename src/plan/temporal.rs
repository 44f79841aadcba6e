//! Temporal optimisation (paper section 6.3, eq. TO) by sequential quadratic programming.
//!
//! **Variables.** Segment speeds v_k = Δx_k/h_k (see [`super::discretise`]), bounded by
//! v_floor,k ≤ v_k ≤ v_lim,k with v_floor,k = 0.01 v_lim,k, and ≥ 1 m/s for a power-input
//! model (see [`speed_floor`]); a positive floor keeps every h_k finite (the paper's 0 ≤ v_k).
//!
//! **Problem.** min f(v) = Σ_k η_γ(u_k) P_mech(u_k, v_k) h_k (or the pseudo-power
//! Σ η_γ(v̇_k) v̇_k Δx_k, or the time Σ h_k) subject to, per transition (start and segments),
//! |v̇| ≤ v̇_lim, u_min ≤ u ≤ u_max, P_min ≤ P_mech ≤ P_max, and Σ_k Δx_k/v_k ≤ T_f. Every
//! constraint is normalised by its limit, so violations are relative.
//!
//! **Efficiency smoothing.** η_γ(u) = ½(θ7+θ8) + ½(θ7−θ8) tanh(γu) with, by default,
//! γ = 10/u_scale, u_scale = max(|u_min|, |u_max|) when input limits are given, otherwise
//! max(|P_min|, |P_max|) for a power-input model with power limits, otherwise the input that
//! accelerates at v̇_lim on the flat at the largest speed limit; for the pseudo-power objective
//! (η of v̇) u_scale = v̇_lim. tanh(10) ≈ 1 − 4·10⁻⁹: the step is sharp at the limit and smooth
//! within 10 % of it.
//!
//! **SQP (Sℓ1QP).** At iterate v the QP in the step d is
//!
//! ```text
//! min ½ dᵀB d + ∇f·d + μ Σ_i t_i
//! s.t. lo_i − t_i ≤ g_i + ∇g_i·d ≤ hi_i + t_i,  t_i ≥ 0     (elastic slack, violated rows)
//!      v_floor ≤ v + d ≤ v_lim,   |d_k| ≤ ρ v_lim,k            (bounds and trust region)
//! ```
//!
//! B is the Hessian of the Lagrangian (objective plus the previous QP's multipliers times the
//! constraint Hessians), assembled from 2×2 blocks per transition, each projected onto the
//! positive semidefinite cone (a global diagonal shift was tried: the tanh of η makes the raw
//! Hessian strongly indefinite and the shift stalls the steps), so B is tridiagonal and PSD,
//! plus 10⁻⁸·mean diag; derivatives are central finite
//! differences of the exact local relations (any model form, including the power-input kink
//! at 1 m/s). The QP is solved by Clarabel (sparse LDLᵀ: the KKT matrix is banded) to a gap
//! and feasibility tolerance of 10⁻⁶ (the step needs only the local model's accuracy). Rows
//! are screened: a constraint whose value cannot come within 1 % + twice its linear reach
//! Σ|∂g/∂v_i| ρ v_lim,i of a bound, and had no multiplier (|λ| < 10⁻⁷, `MULTIPLIER_ZERO`), is
//! left out of the QP (the merit and the stop still check every constraint exactly); only rows
//! violated at d = 0 get an elastic slack, the others (and the time row when it holds) are
//! hard, so d = 0 is always feasible and the QP shrinks to the speeds plus the near-active rows
//! once the iterate is feasible. The merit is the exact ℓ1 penalty
//! φ = f + μ Σ violations; a step is accepted when the actual merit reduction is ≥ 1 % of the
//! QP's predicted reduction; otherwise a **second-order correction** is tried once (the QP
//! re-solved with the constraint offsets g(v + d) − ∇g·d, against the Maratos effect of the
//! bilinear accelerations) under the same test. ρ doubles after a good step on the
//! trust-region boundary and shrinks to ¼‖d‖ after a rejection. μ (start 10) grows ×10 when a
//! QP cannot remove most of the current violation (up to 10⁴).
//!
//! **Stop.** `optimal` when the iterate violates no constraint by more than `tolerance`
//! (relative), the step is inside the trust region and either the predicted reduction is
//! below tolerance·max(1, |φ|) (φ is scaled so that f ≈ 1 at the start: the remaining
//! first-order energy improvement is below `tolerance` relative) or the step is below
//! 10⁻²·tolerance·v_lim; `iterationLimit` after `maxIterations` QPs;
//! `numericalError` when three QPs in a row fail or the trust region collapses at an
//! infeasible point. The start point must be given by the caller (a scaled minimum-time
//! profile is feasible, see [`super::min_time`]).

use super::conic::{Conic, ConicStatus};
use super::discretise::{local, planning_inverse, Local, Transition};
use super::grid::Grid;
use super::limits::Limits;
use crate::model::{Model, POWER_INPUT_MIN_SPEED};

/// Interior-point duals of inactive rows are tiny but never zero; below this (the rows and the
/// objective are scaled to order one) a multiplier counts as zero, so that the row can be
/// screened out of the next QP and adds nothing to its Hessian.
const MULTIPLIER_ZERO: f64 = 1e-7;

/// `z`, or zero when |z| < [`MULTIPLIER_ZERO`].
fn active_multiplier(z: f64) -> f64 {
    if z.abs() < MULTIPLIER_ZERO {
        0.0
    } else {
        z
    }
}

/// What is minimised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Goal {
    /// Σ η_γ(u) P_mech h.
    Energy,
    /// Σ η_γ(v̇) v̇ Δx.
    PseudoPower,
    /// Σ h.
    Time,
}

/// Outcome of the SQP.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SqpStatus {
    /// Converged.
    Optimal,
    /// Iteration limit.
    IterationLimit,
    /// QP failures or trust-region collapse.
    NumericalError,
}

/// Result of the SQP.
#[derive(Debug, Clone)]
pub(crate) struct SqpResult {
    /// Segment speeds.
    pub v: Vec<f64>,
    /// Outcome.
    pub status: SqpStatus,
    /// QPs solved.
    pub iterations: usize,
    /// Largest relative violation at `v`.
    pub violation: f64,
}

/// A temporal-optimisation problem on a grid.
pub(crate) struct Problem<'a> {
    pub grid: &'a Grid,
    pub model: &'a Model,
    pub limits: Limits,
    pub goal: Goal,
    pub gamma: f64,
    pub final_time: Option<f64>,
    pub tolerance: f64,
    pub max_iterations: usize,
    /// Mean segment length Σ Δx_k / N [m] ([`Grid::mean_spacing`]), the "typical segment" of
    /// η's argument scale (kept here: every objective evaluation needs it).
    pub mean_dx: f64,
}

/// Clarabel gap/feasibility tolerance of the SQP's QPs: the step only needs the accuracy of
/// the local model (the merit test and the stop use the exact functions), and 10⁻⁶ saves
/// interior-point iterations against Clarabel's default 10⁻⁸.
const QP_TOLERANCE: f64 = 1e-6;

/// Number of constraint kinds per transition (acceleration, input, power).
const KINDS: usize = 3;

/// One normalised two-sided constraint: lo ≤ g ≤ hi (either side may be absent).
#[derive(Clone, Copy)]
struct Bounds {
    lo: Option<f64>,
    hi: Option<f64>,
    scale: f64,
}

/// Values and derivatives of objective and constraints on one transition, with respect to
/// its (up to) two local variables.
#[derive(Clone, Copy, Default)]
struct Jet {
    val: [f64; 1 + KINDS],
    grad: [[f64; 2]; 1 + KINDS],
    hess: [[f64; 3]; 1 + KINDS], // (pp, pq, qq)
}

/// The default γ rule (see the module documentation).
pub(crate) fn default_gamma(grid: &Grid, model: &Model, limits: &Limits, goal: Goal) -> f64 {
    if goal == Goal::PseudoPower {
        return 10.0 / limits.accel_max;
    }
    let scale = limits
        .input_scale()
        .or_else(|| {
            (model.input == crate::model::InputKind::Power)
                .then(|| limits.power_scale())
                .flatten()
        })
        .unwrap_or_else(|| {
            let vmax = grid.limit.iter().copied().fold(0.0, f64::max);
            model.inverse(vmax, limits.accel_max, 0.0).abs()
        });
    if scale.is_finite() && scale > 0.0 {
        10.0 / scale
    } else {
        1.0
    }
}

impl Problem<'_> {
    fn n(&self) -> usize {
        self.grid.segments()
    }

    fn floor(&self, k: usize) -> f64 {
        speed_floor(self.model, self.grid.limit[k])
    }

    fn bounds(&self) -> [Bounds; KINDS] {
        let l = &self.limits;
        let us = l.input_scale().unwrap_or(1.0);
        let ps = l.power_scale().unwrap_or(1.0);
        [
            Bounds {
                lo: Some(-1.0),
                hi: Some(1.0),
                scale: l.accel_max,
            },
            Bounds {
                lo: l.input_min.map(|x| x / us),
                hi: l.input_max.map(|x| x / us),
                scale: us,
            },
            Bounds {
                lo: l.power_min.map(|x| x / ps),
                hi: l.power_max.map(|x| x / ps),
                scale: ps,
            },
        ]
    }

    /// Number of transitions: one per segment plus one per start from a fixed speed (the
    /// route start and each stop).
    fn transitions(&self) -> usize {
        self.n() + 1 + self.grid.stops.len()
    }

    /// Transition j: j < S are the starts (segment 0, then the segment after each stop),
    /// j = S + k is segment k. Returns (kind, var of prev, var of next) with `None` for a
    /// fixed speed (start, end or stop).
    fn transition(&self, j: usize) -> (Transition, Option<usize>, Option<usize>) {
        let starts = 1 + self.grid.stops.len();
        if j < starts {
            let k = if j == 0 { 0 } else { self.grid.stops[j - 1] };
            (Transition::Start(k), None, Some(k))
        } else {
            let k = j - starts;
            let next = self.grid.next_fixed(k).is_none().then_some(k + 1);
            (Transition::Segment(k), Some(k), next)
        }
    }

    fn eval_local(&self, kind: Transition, p: f64, q: f64) -> (Local, f64) {
        let g = self.grid;
        let e = &self.model.efficiency;
        match kind {
            Transition::Start(k) => {
                let l = local(self.model, p, q, q, g.dx[k], g.slope[k]);
                let obj = match self.goal {
                    Goal::Energy => {
                        let w = inertial_work(self.model, &l, q, 0.5 * (p + q), g.slope[k]);
                        e.smooth(w, self.gamma * self.work_to_input(q)) * w
                    }
                    Goal::PseudoPower => {
                        e.smooth(l.vdot, self.gamma) * l.vdot * 0.5 * (p + q) * l.h
                    }
                    Goal::Time => 0.0,
                };
                (l, obj)
            }
            Transition::Segment(k) => {
                let l = local(self.model, p, q, p, g.dx[k], g.slope[k]);
                let obj = match self.goal {
                    Goal::Energy => {
                        let w = segment_work(self.model, &l, p, 0.5 * (p + q), g.slope[k]);
                        e.smooth(w, self.gamma * self.work_to_input(p)) * w
                    }
                    Goal::PseudoPower => {
                        e.smooth(l.vdot, self.gamma) * l.vdot * 0.5 * (p + q) * l.h
                    }
                    Goal::Time => l.h,
                };
                (l, obj)
            }
        }
    }

    /// Factor turning a segment work [J] into the input unit at speed v (for η's argument):
    /// u ≈ W / (P_mech(1, v) h) — the sign is what matters, the scale keeps γ matched to u.
    fn work_to_input(&self, v: f64) -> f64 {
        let per_unit = self.model.mech_power(1.0, v).abs().max(1e-12);
        // W = P h; over a typical segment h = Δx/v
        v / (per_unit * self.mean_dx)
    }

    fn values(&self, kind: Transition, p: f64, q: f64, b: &[Bounds; KINDS]) -> [f64; 1 + KINDS] {
        let (l, obj) = self.eval_local(kind, p, q);
        [
            obj,
            l.vdot / b[0].scale,
            l.u / b[1].scale,
            l.power / b[2].scale,
        ]
    }

    fn speeds(&self, j: usize, v: &[f64]) -> (Transition, f64, f64) {
        let (kind, _, iq) = self.transition(j);
        match kind {
            Transition::Start(k) => (kind, self.grid.prev_fixed(k).unwrap_or(0.0), v[k]),
            Transition::Segment(k) => {
                let q = iq.map_or_else(|| self.grid.next_fixed(k).unwrap_or(0.0), |i| v[i]);
                (kind, v[k], q)
            }
        }
    }

    fn jet(&self, j: usize, v: &[f64], b: &[Bounds; KINDS]) -> Jet {
        let (kind, p, q) = self.speeds(j, v);
        let hp = 1e-4 * p.abs().max(0.1);
        let hq = 1e-4 * q.abs().max(0.1);
        let f = |i: i32, k: i32| self.values(kind, p + i as f64 * hp, q + k as f64 * hq, b);
        let c = f(0, 0);
        let (pp, pm, qp, qm) = (f(1, 0), f(-1, 0), f(0, 1), f(0, -1));
        let (a, bb, cc, d) = (f(1, 1), f(1, -1), f(-1, 1), f(-1, -1));
        let mut jet = Jet {
            val: c,
            ..Jet::default()
        };
        for i in 0..1 + KINDS {
            jet.grad[i] = [(pp[i] - pm[i]) / (2.0 * hp), (qp[i] - qm[i]) / (2.0 * hq)];
            jet.hess[i] = [
                (pp[i] - 2.0 * c[i] + pm[i]) / (hp * hp),
                (a[i] - bb[i] - cc[i] + d[i]) / (4.0 * hp * hq),
                (qp[i] - 2.0 * c[i] + qm[i]) / (hq * hq),
            ];
        }
        jet
    }

    /// Objective (unscaled) and the largest relative violation at v.
    pub fn objective_and_violation(&self, v: &[f64]) -> (f64, f64) {
        let b = self.bounds();
        let mut f = 0.0;
        let mut worst: f64 = 0.0;
        for j in 0..self.transitions() {
            let (kind, p, q) = self.speeds(j, v);
            let vals = self.values(kind, p, q, &b);
            f += vals[0];
            for (c, bd) in b.iter().enumerate() {
                worst = worst.max(viol(vals[1 + c], bd));
            }
        }
        if let Some(tf) = self.final_time {
            worst = worst.max(self.time(v) / tf - 1.0);
        }
        for (k, &vk) in v.iter().enumerate() {
            worst = worst.max(vk / self.grid.limit[k] - 1.0);
        }
        (f, worst)
    }

    /// Normalised constraint values g[j·KINDS + c] of every transition j at v.
    fn row_values(&self, v: &[f64], b: &[Bounds; KINDS]) -> Vec<f64> {
        let mut out = Vec::with_capacity((self.n() + 1) * KINDS);
        for j in 0..self.transitions() {
            let (kind, p, q) = self.speeds(j, v);
            let vals = self.values(kind, p, q, b);
            out.extend_from_slice(&vals[1..]);
        }
        out
    }

    /// Σ Δx_k / v_k [s].
    pub fn time(&self, v: &[f64]) -> f64 {
        self.grid.dx.iter().zip(v).map(|(dx, vk)| dx / vk).sum()
    }

    fn merit(&self, v: &[f64], mu: f64, fscale: f64) -> (f64, f64) {
        let b = self.bounds();
        let mut f = 0.0;
        let mut sum = 0.0;
        for j in 0..self.transitions() {
            let (kind, p, q) = self.speeds(j, v);
            let vals = self.values(kind, p, q, &b);
            f += vals[0];
            for (c, bd) in b.iter().enumerate() {
                sum += viol(vals[1 + c], bd);
            }
        }
        if let Some(tf) = self.final_time {
            sum += (self.time(v) / tf - 1.0).max(0.0);
        }
        (f / fscale + mu * sum, sum)
    }

    /// Runs the SQP from `v0` (clamped to the bounds).
    pub fn solve(&self, v0: &[f64]) -> SqpResult {
        let n = self.n();
        let b = self.bounds();
        let vmax: Vec<f64> = self.grid.limit.clone();
        let mut v: Vec<f64> = (0..n)
            .map(|k| {
                v0.get(k)
                    .copied()
                    .unwrap_or(vmax[k])
                    .clamp(self.floor(k), vmax[k])
            })
            .collect();
        let (f0, _) = self.objective_and_violation(&v);
        let fscale = f0.abs().max(1e-9 * self.time(&v));
        let fscale = if fscale.is_finite() && fscale > 0.0 {
            fscale
        } else {
            1.0
        };
        let mut mu = 10.0;
        let mut rho = 0.2;
        let mut lambda: Vec<f64> = vec![0.0; self.transitions() * KINDS];
        let mut lambda_t = 0.0;
        let mut fails = 0;
        let mut iterations = 0;
        let (mut phi, mut vsum) = self.merit(&v, mu, fscale);
        let tol = self.tolerance;
        let mut status = SqpStatus::IterationLimit;
        while iterations < self.max_iterations {
            iterations += 1;
            // --- linearise ---
            let jets: Vec<Jet> = (0..self.transitions())
                .map(|j| self.jet(j, &v, &b))
                .collect();
            let mut grad = vec![0.0; n];
            let mut hd = vec![0.0; n]; // B diagonal
            let mut ho = vec![0.0; n]; // B(k, k+1)
            for (j, jet) in jets.iter().enumerate() {
                let (_, ip, iq) = self.transition(j);
                let mut h = [
                    jet.hess[0][0] / fscale,
                    jet.hess[0][1] / fscale,
                    jet.hess[0][2] / fscale,
                ];
                for c in 0..KINDS {
                    let l = lambda[j * KINDS + c];
                    for (ht, jt) in h.iter_mut().zip(&jet.hess[1 + c]) {
                        *ht += l * jt;
                    }
                }
                if let Some(i) = ip {
                    grad[i] += jet.grad[0][0] / fscale;
                }
                if let Some(i) = iq {
                    grad[i] += jet.grad[0][1] / fscale;
                }
                match (ip, iq) {
                    (Some(i), Some(k)) => {
                        let [a, bq, c] = psd2(h[0], h[1], h[2]);
                        hd[i] += a;
                        ho[i] += bq;
                        hd[k] += c;
                    }
                    (Some(i), None) => hd[i] += h[0].max(0.0),
                    (None, Some(k)) => hd[k] += h[2].max(0.0),
                    (None, None) => {}
                }
            }
            let tgrad: Vec<f64>;
            let mut tval = 0.0;
            if let Some(tf) = self.final_time {
                tgrad = (0..n)
                    .map(|k| -self.grid.dx[k] / (v[k] * v[k] * tf))
                    .collect();
                tval = self.time(&v) / tf - 1.0;
                for k in 0..n {
                    hd[k] += lambda_t * 2.0 * self.grid.dx[k] / (v[k].powi(3) * tf);
                }
            } else {
                tgrad = Vec::new();
            }
            let mean_diag = hd.iter().sum::<f64>() / n as f64;
            let reg = 1e-8 * mean_diag.abs() + 1e-14;
            // --- build the QP ---
            // `gv[j·KINDS + c]` is the constant term of row (j, c) (the constraint value at v,
            // or the second-order-corrected value), `tv` that of the time row.
            let build = |rho: f64, mu: f64, gv: &[f64], tv: f64| {
                // (j, c, elastic slack): only rows violated at d = 0 get a slack, so d = 0 is
                // always feasible and the QP stays small once the iterate is feasible
                let mut slack_of: Vec<(usize, usize, Option<usize>)> = Vec::new();
                let mut nv = n;
                for j in 0..self.transitions() {
                    let (_, ip, iq) = self.transition(j);
                    let reach_of = |c: usize| {
                        let gr = &jets[j].grad[1 + c];
                        ip.map_or(0.0, |i| gr[0].abs() * rho * vmax[i])
                            + iq.map_or(0.0, |i| gr[1].abs() * rho * vmax[i])
                    };
                    for (c, bd) in b.iter().enumerate() {
                        if bd.lo.is_none() && bd.hi.is_none() {
                            continue;
                        }
                        // screening: a row the step cannot bring near its bound (twice the
                        // linear reach, plus 1 % of the limit) is left out of the QP
                        let g = gv[j * KINDS + c];
                        let reach = 2.0 * reach_of(c) + 0.01;
                        let near = bd.hi.is_some_and(|hi| g + reach >= hi)
                            || bd.lo.is_some_and(|lo| g - reach <= lo)
                            || lambda[j * KINDS + c] != 0.0;
                        if near {
                            if viol(g, bd) > 0.0 {
                                slack_of.push((j, c, Some(nv)));
                                nv += 1;
                            } else {
                                slack_of.push((j, c, None));
                            }
                        }
                    }
                }
                let t_elastic = tv > 0.0;
                let t_var = self.final_time.filter(|_| t_elastic).map(|_| {
                    nv += 1;
                    nv - 1
                });
                let mut qp = Conic::new(nv);
                for k in 0..n {
                    qp.add_p(k, k, hd[k] + reg);
                    if k + 1 < n {
                        qp.add_p(k, k + 1, ho[k]);
                    }
                    qp.q[k] = grad[k];
                }
                let mut rows = Vec::with_capacity(slack_of.len());
                for &(j, c, s) in &slack_of {
                    if let Some(s) = s {
                        qp.q[s] = mu;
                    }
                    let (_, ip, iq) = self.transition(j);
                    let jet = &jets[j];
                    let g = gv[j * KINDS + c];
                    let mut co: Vec<(usize, f64)> = Vec::with_capacity(3);
                    if let Some(i) = ip {
                        co.push((i, jet.grad[1 + c][0]));
                    }
                    if let Some(i) = iq {
                        co.push((i, jet.grad[1 + c][1]));
                    }
                    let hi_row = b[c].hi.map(|hi| {
                        let mut r = co.clone();
                        if let Some(s) = s {
                            r.push((s, -1.0));
                        }
                        qp.le(&r, hi - g)
                    });
                    let lo_row = b[c].lo.map(|lo| {
                        let mut r: Vec<(usize, f64)> = co.iter().map(|&(i, a)| (i, -a)).collect();
                        if let Some(s) = s {
                            r.push((s, -1.0));
                        }
                        qp.le(&r, g - lo)
                    });
                    if let Some(s) = s {
                        qp.le(&[(s, -1.0)], 0.0);
                    }
                    rows.push((j, c, hi_row, lo_row));
                }
                let mut t_row = None;
                if self.final_time.is_some() {
                    let mut co: Vec<(usize, f64)> = tgrad.iter().copied().enumerate().collect();
                    if let Some(tvar) = t_var {
                        qp.q[tvar] = mu;
                        co.push((tvar, -1.0));
                    }
                    t_row = Some(qp.le(&co, -tv));
                    if let Some(tvar) = t_var {
                        qp.le(&[(tvar, -1.0)], 0.0);
                    }
                }
                for k in 0..n {
                    let up = (vmax[k] - v[k]).min(rho * vmax[k]).max(0.0);
                    let dn = (v[k] - self.floor(k)).min(rho * vmax[k]).max(0.0);
                    qp.le(&[(k, 1.0)], up);
                    qp.le(&[(k, -1.0)], dn);
                }
                (qp, rows, t_row, nv)
            };
            let gv0: Vec<f64> = jets
                .iter()
                .flat_map(|jet| (0..KINDS).map(move |c| jet.val[1 + c]))
                .collect();
            let (qp, rows, t_row, nv) = build(rho, mu, &gv0, tval);
            let sol = qp.solve_to(QP_TOLERANCE);
            if sol.status != ConicStatus::Solved || sol.x.len() != nv {
                fails += 1;
                rho *= 0.25;
                if fails >= 3 || rho < 1e-12 {
                    status = SqpStatus::NumericalError;
                    break;
                }
                continue;
            }
            fails = 0;
            let d = &sol.x[..n];
            // model value: ½dBd + ∇f·d + μ Σ t
            let mut m = 0.0;
            for k in 0..n {
                m += grad[k] * d[k] + 0.5 * (hd[k] + reg) * d[k] * d[k];
                if k + 1 < n {
                    m += ho[k] * d[k] * d[k + 1];
                }
            }
            // slacks below 1e-10 are interior-point noise, not violation
            let lin_viol: f64 = sol.x[n..].iter().filter(|t| **t > 1e-10).sum();
            m += mu * lin_viol;
            let pred = mu * vsum - m;
            let step = (0..n).map(|k| d[k].abs() / vmax[k]).fold(0.0, f64::max);
            // multipliers for the next Hessian
            let mut new_lambda = vec![0.0; self.transitions() * KINDS];
            for &(j, c, hi, lo) in &rows {
                let zh = hi.map_or(0.0, |r| sol.z[r].max(0.0));
                let zl = lo.map_or(0.0, |r| sol.z[r].max(0.0));
                new_lambda[j * KINDS + c] = active_multiplier(zh - zl);
            }
            let mut new_lambda_t = t_row.map_or(0.0, |r| sol.z[r].max(0.0));
            // penalty update: the QP could not remove most of the violation
            if vsum > 10.0 * tol && lin_viol > 0.1 * vsum && mu < 1e4 {
                mu *= 10.0;
                (phi, vsum) = self.merit(&v, mu, fscale);
                lambda = new_lambda;
                lambda_t = new_lambda_t;
                continue;
            }
            let (_, worst) = self.objective_and_violation(&v);
            let interior = step < 0.9 * rho;
            if worst <= tol && interior && (pred <= tol * phi.abs().max(1.0) || step <= 1e-2 * tol)
            {
                status = SqpStatus::Optimal;
                break;
            }
            let trial: Vec<f64> = (0..n)
                .map(|k| (v[k] + d[k]).clamp(self.floor(k), vmax[k]))
                .collect();
            let (phi_t, vsum_t) = self.merit(&trial, mu, fscale);
            let mut ared = phi - phi_t;
            let mut ratio = if pred > 0.0 { ared / pred } else { -1.0 };
            let (mut trial, mut phi_t, mut vsum_t) = (trial, phi_t, vsum_t);
            if ratio < 0.01 && pred > 0.0 {
                // second-order correction (Maratos effect): re-solve with the constraint
                // offsets g(v + d) − ∇g·d, so the linearisation matches the constraints at the
                // trial point; judged against the original predicted reduction
                let gt = self.row_values(&trial, &b);
                let mut gsoc = gv0.clone();
                for j in 0..self.transitions() {
                    let (_, ip, iq) = self.transition(j);
                    for c in 0..KINDS {
                        let gr = &jets[j].grad[1 + c];
                        let lin =
                            ip.map_or(0.0, |i| gr[0] * d[i]) + iq.map_or(0.0, |i| gr[1] * d[i]);
                        gsoc[j * KINDS + c] = gt[j * KINDS + c] - lin;
                    }
                }
                let tsoc = self.final_time.map_or(0.0, |tf| {
                    self.time(&trial) / tf
                        - 1.0
                        - tgrad.iter().zip(d).map(|(a, b)| a * b).sum::<f64>()
                });
                let (qp2, rows2, t_row2, nv2) = build(rho, mu, &gsoc, tsoc);
                let sol2 = qp2.solve_to(QP_TOLERANCE);
                if sol2.status == ConicStatus::Solved && sol2.x.len() == nv2 {
                    let d2 = &sol2.x[..n];
                    let trial2: Vec<f64> = (0..n)
                        .map(|k| (v[k] + d2[k]).clamp(self.floor(k), vmax[k]))
                        .collect();
                    let (phi2, vsum2) = self.merit(&trial2, mu, fscale);
                    let ared2 = phi - phi2;
                    if ared2 / pred >= 0.01 {
                        trial = trial2;
                        phi_t = phi2;
                        vsum_t = vsum2;
                        ared = ared2;
                        ratio = ared2 / pred;
                        new_lambda = vec![0.0; self.transitions() * KINDS];
                        for &(j, c, hi, lo) in &rows2 {
                            let zh = hi.map_or(0.0, |r| sol2.z[r].max(0.0));
                            let zl = lo.map_or(0.0, |r| sol2.z[r].max(0.0));
                            new_lambda[j * KINDS + c] = active_multiplier(zh - zl);
                        }
                        new_lambda_t = t_row2.map_or(0.0, |r| sol2.z[r].max(0.0));
                    }
                }
            }
            if ratio >= 0.01 || (pred <= 0.0 && ared >= 0.0 && ared.is_finite()) {
                v = trial;
                phi = phi_t;
                vsum = vsum_t;
                lambda = new_lambda;
                lambda_t = new_lambda_t;
                if ratio > 0.75 && step >= 0.9 * rho {
                    rho = (2.0 * rho).min(1.0);
                }
            } else {
                rho = 0.25 * step.max(1e-16);
                if rho < 1e-12 {
                    status = if worst <= tol {
                        SqpStatus::Optimal
                    } else {
                        SqpStatus::NumericalError
                    };
                    break;
                }
            }
        }
        let (_, violation) = self.objective_and_violation(&v);
        SqpResult {
            v,
            status,
            iterations,
            violation: violation.max(0.0),
        }
    }
}

/// Inertial work [J] of a transition with acceleration `l.vdot` at segment speed `speed`,
/// counted at the transition's mean speed `mean` (trapezoid): the input increment over the
/// coasting input, π(v, v̇, α) − π(v, 0, α), delivers P_mech(·, v)·mean/v over the duration.
/// For a force model this is m v̇ (v_prev + v_next)/2 · h = ½ m (v_next² − v_prev²): kinetic
/// energy telescopes exactly along the route.
pub(crate) fn inertial_work(model: &Model, l: &Local, speed: f64, mean: f64, alpha: f64) -> f64 {
    let u0 = planning_inverse(model, speed, 0.0, alpha);
    model.mech_power(l.u - u0, speed) * (mean / speed) * l.h
}

/// Work [J] of segment k: resistance work at the segment speed plus the inertial work of the
/// transition to the next segment at the mean of the two speeds (see [`inertial_work`]).
pub(crate) fn segment_work(model: &Model, l: &Local, speed: f64, mean: f64, alpha: f64) -> f64 {
    let u0 = planning_inverse(model, speed, 0.0, alpha);
    model.mech_power(u0, speed) * l.h + inertial_work(model, l, speed, mean, alpha)
}

/// Least segment speed [m/s]: 1 % of the segment limit, and for a power-input model at least
/// [`POWER_INPUT_MIN_SPEED`] (below it the model's force cap u/1 m/s makes P_mech ≠ F·v and
/// the energy meaningless), unless the limit itself is lower.
pub(crate) fn speed_floor(model: &Model, limit: f64) -> f64 {
    let f = 0.01 * limit;
    if model.input_term() == crate::model::Term::UOverV {
        f.max(POWER_INPUT_MIN_SPEED.min(0.5 * limit))
    } else {
        f
    }
}

/// Violation of lo ≤ g ≤ hi (0 when satisfied).
#[inline]
fn viol(g: f64, b: &Bounds) -> f64 {
    let mut s = 0.0;
    if let Some(hi) = b.hi {
        s += (g - hi).max(0.0);
    }
    if let Some(lo) = b.lo {
        s += (lo - g).max(0.0);
    }
    if g.is_nan() {
        f64::INFINITY
    } else {
        s
    }
}

/// Projects the symmetric 2×2 matrix [[a, b], [b, c]] onto the PSD cone (eigenvalues clipped
/// at 0); returns (a, b, c) of the projection.
fn psd2(a: f64, b: f64, c: f64) -> [f64; 3] {
    let tr = 0.5 * (a + c);
    let r = (0.25 * (a - c) * (a - c) + b * b).sqrt();
    let (l1, l2) = (tr + r, tr - r);
    if l2 >= 0.0 {
        return [a, b, c];
    }
    if l1 <= 0.0 {
        return [0.0, 0.0, 0.0];
    }
    // eigenvector of l1: (b, l1 − a) or (l1 − c, b)
    let (mut x, mut y) = (b, l1 - a);
    if x.abs() + y.abs() < 1e-300 {
        (x, y) = (l1 - c, b);
    }
    let nrm = (x * x + y * y).sqrt();
    if nrm == 0.0 || !nrm.is_finite() {
        return [a.max(0.0), 0.0, c.max(0.0)];
    }
    let (x, y) = (x / nrm, y / nrm);
    [l1 * x * x, l1 * x * y, l1 * y * y]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psd_projection_clips_negative_eigenvalues() {
        let [a, b, c] = psd2(1.0, 2.0, 1.0); // eigenvalues 3, −1
        assert!((a - 1.5).abs() < 1e-12 && (b - 1.5).abs() < 1e-12 && (c - 1.5).abs() < 1e-12);
        assert_eq!(psd2(2.0, 0.0, 3.0), [2.0, 0.0, 3.0]);
        assert_eq!(psd2(-1.0, 0.0, -3.0), [0.0, 0.0, 0.0]);
    }
}
