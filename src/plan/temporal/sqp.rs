//! The SQP iteration: solve the step's QP, test for convergence, try the step (and once its
//! second-order correction) against the ℓ1 merit, update penalty and trust region.

use super::linearise::Linearisation;
use super::qp::StepSolution;
use super::relations::{Bounds, KINDS};
use super::settings::SqpSettings;
use super::{Problem, SqpResult, SqpStatus};

/// The state of the SQP between iterations.
pub(super) struct Sqp<'p, 'a> {
    /// The problem solved.
    pub problem: &'p Problem<'a>,
    /// Its settings.
    pub settings: SqpSettings,
    /// The normalised constraint bounds.
    pub bounds: [Bounds; KINDS],
    /// Segment speed limits v_lim,k [m/s].
    pub vmax: Vec<f64>,
    /// Objective scale: f/fscale ≈ 1 at the start.
    pub fscale: f64,
    /// The iterate (segment speeds [m/s]).
    pub v: Vec<f64>,
    /// Merit φ at v.
    pub phi: f64,
    /// Σ violations at v.
    pub vsum: f64,
    /// Constraint multipliers of the last accepted QP, λ[j·KINDS + c].
    pub lambda: Vec<f64>,
    /// Multiplier of the time row.
    pub lambda_t: f64,
    /// Penalty weight μ.
    pub mu: f64,
    /// Trust radius ρ (relative to v_lim).
    pub rho: f64,
    /// QP failures in a row.
    pub fails: usize,
}

/// A trial point with its merit and the multipliers of the QP it came from.
struct Trial {
    v: Vec<f64>,
    phi: f64,
    vsum: f64,
    /// Actual merit reduction φ(v) − φ(trial).
    ared: f64,
    /// ared over the predicted reduction (−1 when none was predicted).
    ratio: f64,
    lambda: Vec<f64>,
    lambda_t: f64,
}

impl Problem<'_> {
    /// Runs the SQP from `v0` (clamped to the bounds).
    pub(crate) fn solve(&self, v0: &[f64]) -> SqpResult {
        let mut sqp = Sqp::start(self, v0);
        let mut iterations = 0;
        let mut status = SqpStatus::IterationLimit;
        while iterations < self.max_iterations {
            iterations += 1;
            if let Some(stop) = sqp.iterate() {
                status = stop;
                break;
            }
        }
        let (_, violation) = self.objective_and_violation(&sqp.v);
        SqpResult {
            v: sqp.v,
            status,
            iterations,
            violation: violation.max(0.0),
        }
    }
}

impl<'p, 'a> Sqp<'p, 'a> {
    /// The start: `v0` clamped to [v_floor, v_lim] (v_lim where `v0` is short), the objective
    /// scale, the initial penalty and trust radius, no multipliers.
    fn start(problem: &'p Problem<'a>, v0: &[f64]) -> Self {
        let settings = problem.settings;
        let vmax = problem.grid.limit.clone();
        let v: Vec<f64> = (0..problem.n())
            .map(|k| {
                v0.get(k)
                    .copied()
                    .unwrap_or(vmax[k])
                    .clamp(problem.floor(k), vmax[k])
            })
            .collect();
        let (f0, _) = problem.objective_and_violation(&v);
        let fscale = f0.abs().max(1e-9 * problem.time(&v));
        let fscale = if fscale.is_finite() && fscale > 0.0 {
            fscale
        } else {
            1.0
        };
        let mu = settings.initial_penalty;
        let (phi, vsum) = problem.merit(&v, mu, fscale);
        Sqp {
            problem,
            settings,
            bounds: problem.bounds(),
            vmax,
            fscale,
            v,
            phi,
            vsum,
            lambda: vec![0.0; problem.transitions() * KINDS],
            lambda_t: 0.0,
            mu,
            rho: settings.initial_trust_radius,
            fails: 0,
        }
    }

    /// One SQP iteration; `Some` when the SQP stops with that status.
    fn iterate(&mut self) -> Option<SqpStatus> {
        let s = self.settings;
        let tol = self.problem.tolerance;
        let lin = self.linearise();
        let Some(StepSolution {
            x,
            lambda,
            lambda_t,
        }) = self.build_qp(&lin, &lin.gv, lin.tval).solve(self)
        else {
            return self.qp_failed();
        };
        self.fails = 0;
        let n = self.problem.n();
        let d = &x[..n];
        let (pred, lin_viol) = self.predicted_reduction(&lin, &x);
        let step = (0..n)
            .map(|k| d[k].abs() / self.vmax[k])
            .fold(0.0, f64::max);
        if self.vsum > s.penalty_violation_factor * tol
            && lin_viol > s.penalty_remaining_share * self.vsum
            && self.mu < s.penalty_max
        {
            // the QP could not remove most of the violation
            self.mu *= s.penalty_growth;
            (self.phi, self.vsum) = self.problem.merit(&self.v, self.mu, self.fscale);
            self.lambda = lambda;
            self.lambda_t = lambda_t;
            return None;
        }
        let (_, worst) = self.problem.objective_and_violation(&self.v);
        let interior = step < s.boundary_fraction * self.rho;
        if worst <= tol
            && interior
            && (pred <= tol * self.phi.abs().max(1.0) || step <= s.small_step * tol)
        {
            return Some(SqpStatus::Optimal);
        }
        let mut trial = self.trial(d, pred, lambda, lambda_t);
        if trial.ratio < s.acceptance_ratio && pred > 0.0 {
            if let Some(better) = self.second_order_correction(&lin, d, &trial.v, pred) {
                trial = better;
            }
        }
        self.accept_or_shrink(trial, pred, step, worst)
    }

    /// A failed QP: the trust region shrinks; the SQP stops (`numericalError`) after
    /// `max_qp_failures` in a row or when the trust region has collapsed.
    fn qp_failed(&mut self) -> Option<SqpStatus> {
        self.fails += 1;
        self.rho *= self.settings.trust_shrink;
        (self.fails >= self.settings.max_qp_failures || self.rho < self.settings.trust_radius_min)
            .then_some(SqpStatus::NumericalError)
    }

    /// The predicted merit reduction μ Σ violations − (½dᵀBd + ∇f·d + μ Σ t) of the QP's step
    /// and the slack sum Σ t (slacks below `slack_noise` are interior-point noise).
    fn predicted_reduction(&self, lin: &Linearisation, x: &[f64]) -> (f64, f64) {
        let n = self.problem.n();
        let d = &x[..n];
        let mut m = 0.0;
        for k in 0..n {
            m += lin.grad[k] * d[k] + 0.5 * (lin.hd[k] + lin.reg) * d[k] * d[k];
            if k + 1 < n {
                m += lin.ho[k] * d[k] * d[k + 1];
            }
        }
        let noise = self.settings.slack_noise;
        let lin_viol: f64 = x[n..].iter().filter(|t| **t > noise).sum();
        m += self.mu * lin_viol;
        (self.mu * self.vsum - m, lin_viol)
    }

    /// The trial point v + d (clamped to the speed bounds) with its merit.
    fn trial(&self, d: &[f64], pred: f64, lambda: Vec<f64>, lambda_t: f64) -> Trial {
        let v: Vec<f64> = (0..self.problem.n())
            .map(|k| (self.v[k] + d[k]).clamp(self.problem.floor(k), self.vmax[k]))
            .collect();
        let (phi, vsum) = self.problem.merit(&v, self.mu, self.fscale);
        let ared = self.phi - phi;
        let ratio = if pred > 0.0 { ared / pred } else { -1.0 };
        Trial {
            v,
            phi,
            vsum,
            ared,
            ratio,
            lambda,
            lambda_t,
        }
    }

    /// Second-order correction (against the Maratos effect of the bilinear accelerations):
    /// the QP re-solved with the constraint offsets g(v + d) − ∇g·d, so that the
    /// linearisation matches the constraints at the trial point. Its trial, when the QP is
    /// solved and it passes the acceptance test against the original predicted reduction.
    fn second_order_correction(
        &self,
        lin: &Linearisation,
        d: &[f64],
        first: &[f64],
        pred: f64,
    ) -> Option<Trial> {
        let p = self.problem;
        let gt = p.row_values(first, &self.bounds);
        let mut gsoc = lin.gv.clone();
        for j in 0..p.transitions() {
            let (_, ip, iq) = p.transition(j);
            for c in 0..KINDS {
                let gr = &lin.jets[j].grad[1 + c];
                let linear = ip.map_or(0.0, |i| gr[0] * d[i]) + iq.map_or(0.0, |i| gr[1] * d[i]);
                gsoc[j * KINDS + c] = gt[j * KINDS + c] - linear;
            }
        }
        let tsoc = p.final_time.map_or(0.0, |tf| {
            p.time(first) / tf - 1.0 - lin.tgrad.iter().zip(d).map(|(a, b)| a * b).sum::<f64>()
        });
        let sol = self.build_qp(lin, &gsoc, tsoc).solve(self)?;
        let trial = self.trial(&sol.x[..p.n()], pred, sol.lambda, sol.lambda_t);
        (trial.ared / pred >= self.settings.acceptance_ratio).then_some(trial)
    }

    /// Accepts the trial when its ratio passes (or nothing was predicted and the merit did not
    /// rise), enlarging ρ after a very good step on the boundary; otherwise shrinks ρ to a
    /// share of the step and stops when the trust region has collapsed (`optimal` if the
    /// iterate is feasible, else `numericalError`).
    fn accept_or_shrink(
        &mut self,
        t: Trial,
        pred: f64,
        step: f64,
        worst: f64,
    ) -> Option<SqpStatus> {
        let s = self.settings;
        if t.ratio >= s.acceptance_ratio || (pred <= 0.0 && t.ared >= 0.0 && t.ared.is_finite()) {
            self.v = t.v;
            self.phi = t.phi;
            self.vsum = t.vsum;
            self.lambda = t.lambda;
            self.lambda_t = t.lambda_t;
            if t.ratio > s.expansion_ratio && step >= s.boundary_fraction * self.rho {
                self.rho = (s.trust_growth * self.rho).min(s.trust_radius_max);
            }
            return None;
        }
        self.rho = s.trust_shrink * step.max(1e-16);
        if self.rho >= s.trust_radius_min {
            return None;
        }
        Some(if worst <= self.problem.tolerance {
            SqpStatus::Optimal
        } else {
            SqpStatus::NumericalError
        })
    }
}
