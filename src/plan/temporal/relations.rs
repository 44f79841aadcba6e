//! The SQP's functions: per transition (start or segment) the objective term and the
//! normalised constraint values, their central-difference derivatives, the objective with the
//! largest violation, the exact ℓ1 merit.

use super::{inertial_work, segment_work, speed_floor, Goal, Problem};
use crate::plan::discretise::{local, Local, Transition};

/// Number of constraint kinds per transition (acceleration, input, power).
pub(super) const KINDS: usize = 3;

/// One normalised two-sided constraint: lo ≤ g ≤ hi (either side may be absent).
#[derive(Clone, Copy)]
pub(super) struct Bounds {
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    pub scale: f64,
}

/// Values and derivatives of objective and constraints on one transition, with respect to
/// its (up to) two local variables.
#[derive(Clone, Copy, Default)]
pub(super) struct Jet {
    pub val: [f64; 1 + KINDS],
    pub grad: [[f64; 2]; 1 + KINDS],
    pub hess: [[f64; 3]; 1 + KINDS], // (pp, pq, qq)
}

impl Problem<'_> {
    /// Number of segments N (one speed variable each).
    pub(super) fn n(&self) -> usize {
        self.grid.segments()
    }

    /// Least speed of segment k ([`speed_floor`]).
    pub(super) fn floor(&self, k: usize) -> f64 {
        speed_floor(self.model, self.grid.limit[k])
    }

    /// The normalised bounds of the constraint kinds (acceleration, input, power).
    pub(super) fn bounds(&self) -> [Bounds; KINDS] {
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
    pub(super) fn transitions(&self) -> usize {
        self.n() + 1 + self.grid.stops.len()
    }

    /// Transition j: j < S are the starts (segment 0, then the segment after each stop),
    /// j = S + k is segment k. Returns (kind, var of prev, var of next) with `None` for a
    /// fixed speed (start, end or stop).
    pub(super) fn transition(&self, j: usize) -> (Transition, Option<usize>, Option<usize>) {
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

    /// The local relations and the objective term of a transition with speeds p (before) and q (after).
    pub(super) fn eval_local(&self, kind: Transition, p: f64, q: f64) -> (Local, f64) {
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
    pub(super) fn work_to_input(&self, v: f64) -> f64 {
        let per_unit = self.model.mech_power(1.0, v).abs().max(1e-12);
        // W = P h; over a typical segment h = Δx/v
        v / (per_unit * self.mean_dx)
    }

    /// Objective term and normalised constraint values of a transition.
    pub(super) fn values(
        &self,
        kind: Transition,
        p: f64,
        q: f64,
        b: &[Bounds; KINDS],
    ) -> [f64; 1 + KINDS] {
        let (l, obj) = self.eval_local(kind, p, q);
        [
            obj,
            l.vdot / b[0].scale,
            l.u / b[1].scale,
            l.power / b[2].scale,
        ]
    }

    /// Transition j and its speeds (p, q) at v (fixed speeds from the grid).
    pub(super) fn speeds(&self, j: usize, v: &[f64]) -> (Transition, f64, f64) {
        let (kind, _, iq) = self.transition(j);
        match kind {
            Transition::Start(k) => (kind, self.grid.prev_fixed(k).unwrap_or(0.0), v[k]),
            Transition::Segment(k) => {
                let q = iq.map_or_else(|| self.grid.next_fixed(k).unwrap_or(0.0), |i| v[i]);
                (kind, v[k], q)
            }
        }
    }

    /// Values, gradients and Hessians of transition j at v by central differences.
    pub(super) fn jet(&self, j: usize, v: &[f64], b: &[Bounds; KINDS]) -> Jet {
        let (kind, p, q) = self.speeds(j, v);
        let s = &self.settings;
        let hp = s.difference_step * p.abs().max(s.difference_speed_floor);
        let hq = s.difference_step * q.abs().max(s.difference_speed_floor);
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
    pub(crate) fn objective_and_violation(&self, v: &[f64]) -> (f64, f64) {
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
    pub(super) fn row_values(&self, v: &[f64], b: &[Bounds; KINDS]) -> Vec<f64> {
        let mut out = Vec::with_capacity((self.n() + 1) * KINDS);
        for j in 0..self.transitions() {
            let (kind, p, q) = self.speeds(j, v);
            let vals = self.values(kind, p, q, b);
            out.extend_from_slice(&vals[1..]);
        }
        out
    }

    /// Σ Δx_k / v_k [s].
    pub(crate) fn time(&self, v: &[f64]) -> f64 {
        self.grid.dx.iter().zip(v).map(|(dx, vk)| dx / vk).sum()
    }

    /// The scaled ℓ1 merit φ = f/fscale + μ Σ violations at v, and Σ violations.
    pub(super) fn merit(&self, v: &[f64], mu: f64, fscale: f64) -> (f64, f64) {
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
}

/// Violation of lo ≤ g ≤ hi (0 when satisfied).
#[inline]
pub(super) fn viol(g: f64, b: &Bounds) -> f64 {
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
