//! Held-out evaluation of a fitted structure on blocked folds in time (the default structure
//! selection's criterion, [`super::select`]).
//!
//! The used samples are split into K contiguous blocks B_1 … B_K of (nearly) equal count, in
//! time order, so that a block's neighbours, whose errors are correlated with its own, are not
//! in it only at its two ends. For fold j the structure is refitted on the samples outside B_j
//! and simulated on B_j:
//!
//! * **Refit.** Starting from the full-data PEM estimate p̂ (θ, T, v̂_0), one Levenberg–Marquardt
//!   step on the training cost S_{−j}(p) = Σ_{k ∉ B_j} (v_k − v̂_k(p))²:
//!   p_{−j} = p̂ + (J_{−j}ᵀJ_{−j} + λD)⁻¹ J_{−j}ᵀ r_{−j}, with λ raised (1e-9, 1e-3, 1e-1, 1 in
//!   Jacobi-scaled units) until S_{−j} does not rise (none: p̂ is kept). One simulation with
//!   sensitivities gives JᵀJ and Jᵀr summed per block; fold j's are the total minus block j's. p̂ minimises
//!   S = S_{−j} + S_j, so the step removes the pull of B_j's speeds: it is the one-step
//!   approximation of the refit (exact for a model linear in p; the PEM cost is nearly
//!   quadratic near its minimum, and the step moves p by O(1/√N)). The simulation runs through
//!   B_j as before (its input and slope are known), but B_j's speeds enter neither the cost
//!   nor the step.
//! * **Held-out simulation.** Each run of B_j (its intersection with a simulated segment) is
//!   simulated with p_{−j} from its own initial speed, estimated on the run by one Gauss–Newton
//!   step from the measured speed (MATLAB `compare` estimates initial states the same way);
//!   the lagged input u_m starts from the lag filter of the whole log's input. The squared
//!   errors e_k² of the used samples are kept per sample, so that two candidates can be
//!   compared sample by sample (see [`super::select`]).
//!
//! Held-out fit % = 100 (1 − √(Σ e_k²) / ‖v − mean v‖) over all used samples (each held out
//! once). Failure mode: a fold whose refit or simulation fails keeps p̂ (the fit is then
//! in-sample on that block); `None` only when there are fewer used samples than 2K.

use super::lm::scaled_step;
use super::lsq::lag_filter;
use super::pem::{Estimate, LAG_MAX, LAG_MIN};
use super::prepare::Data;
use super::progress::Progress;
use super::report::fit_percent;
use super::simulate::{simulate, simulate_folds, Layout};
use super::spec::FitSpec;

/// The K blocks: sample index ranges [start, end) that partition the log.
#[derive(Debug, Clone)]
pub(crate) struct Folds {
    pub ranges: Vec<(usize, usize)>,
}

impl Folds {
    /// K blocks with (nearly) equal numbers of used samples; `None` when fewer than 2K are used.
    pub(crate) fn new(data: &Data, k: usize) -> Option<Folds> {
        let n = data.len();
        if k < 2 || data.n_used < 2 * k {
            return None;
        }
        let mut ranges = Vec::with_capacity(k);
        let mut start = 0;
        let mut seen = 0;
        let mut j = 1;
        for i in 0..n {
            if data.used[i] {
                seen += 1;
            }
            if j < k && seen * k >= j * data.n_used {
                ranges.push((start, i + 1));
                start = i + 1;
                j += 1;
            }
        }
        ranges.push((start, n));
        Some(Folds { ranges })
    }
}

/// A candidate's held-out errors.
#[derive(Debug, Clone)]
pub(crate) struct HeldOut {
    /// e_k² per sample (0 where unused).
    pub sq: Vec<f64>,
    /// Σ e_k².
    pub sse: f64,
    /// Held-out fit % (module docs).
    pub fit_percent: f64,
}

fn layout(est: &Estimate) -> (Layout, Vec<f64>) {
    let free: Vec<usize> = (0..est.terms.len()).filter(|&i| !est.fixed[i]).collect();
    let lag_free = est.lag.is_some();
    let mut p: Vec<f64> = free.iter().map(|&i| est.theta[i]).collect();
    if let Some((t, _)) = est.lag {
        p.push(t);
    }
    p.extend(&est.v0);
    (
        Layout {
            terms: est.terms.clone(),
            theta: est.theta.clone(),
            free,
            lag: est.lag.map(|l| l.0),
            lag_free,
            losses: None,
        },
        p,
    )
}

/// Clamps p to its box: θ within `spec.bounds`, T in [LAG_MIN, LAG_MAX], v̂_0 ≥ 0.
fn clamp(lay: &Layout, spec: &FitSpec, p: &mut [f64]) {
    for (j, &i) in lay.free.iter().enumerate() {
        if let Some(b) = spec.bounds.iter().find(|b| b.term == lay.terms[i]) {
            p[j] = p[j].clamp(b.min, b.max);
        }
    }
    let q = lay.q();
    if lay.lag_free {
        p[q - 1] = p[q - 1].clamp(LAG_MIN, LAG_MAX);
    }
    for x in &mut p[q..] {
        *x = x.max(0.0);
    }
}

/// The one-step refits without each block (module docs): one simulation gives the normal
/// equations per block; fold j's are the total minus block j's.
fn refits(data: &Data, lay: &Layout, spec: &FitSpec, p: &[f64], folds: &Folds) -> Vec<Vec<f64>> {
    let (e, per) = simulate_folds(data, lay, p, &folds.ranges);
    let Some((a, g)) = e.normal else {
        return vec![p.to_vec(); folds.ranges.len()];
    };
    folds
        .ranges
        .iter()
        .zip(&per)
        .map(|(&range, (aj, gj))| {
            let mut train = data.clone();
            for k in range.0..range.1 {
                train.used[k] = false;
            }
            train.n_used = train.used.iter().filter(|&&b| b).count();
            let s0: f64 = (0..data.len())
                .filter(|&k| train.used[k])
                .map(|k| (data.v[k] - e.vhat[k]).powi(2))
                .sum();
            let (at, gt) = (&a - aj, &g - gj);
            for lambda in [1e-9, 1e-3, 1e-1, 1.0] {
                let Some(step) = scaled_step(&at, &gt, lambda) else {
                    continue;
                };
                let mut pn: Vec<f64> = p.iter().zip(step.iter()).map(|(x, d)| x + d).collect();
                clamp(lay, spec, &mut pn);
                if simulate(&train, lay, &pn, false).ssr <= s0 {
                    return pn;
                }
            }
            p.to_vec()
        })
        .collect()
}

/// Simulates the runs of block `range` with parameters `p` (initial speeds estimated per run),
/// adding e_k² to `sq`.
fn simulate_block(data: &Data, lay: &Layout, p: &[f64], range: (usize, usize), sq: &mut [f64]) {
    let (theta, lag, _) = lay.unpack(p);
    let runs: Vec<(usize, usize)> = data
        .segments
        .iter()
        .map(|&(s0, s1)| (s0.max(range.0), s1.min(range.1)))
        .filter(|&(a, b)| a < b && data.used[a..b].iter().any(|&u| u))
        .collect();
    if runs.is_empty() {
        return;
    }
    let um = lag.map(|t| lag_filter(data, t));
    let mut block = data.clone();
    for k in 0..block.len() {
        block.used[k] = data.used[k] && k >= range.0 && k < range.1;
    }
    block.n_used = block.used.iter().filter(|&&b| b).count();
    block.um0 = runs
        .iter()
        .map(|&(s, _)| um.as_ref().map_or(data.u[s], |u| u[s]))
        .collect();
    block.segments = runs;
    let fixed = Layout {
        terms: lay.terms.clone(),
        theta,
        free: vec![],
        lag,
        lag_free: false,
        losses: None,
    };
    let mut v0: Vec<f64> = block.segments.iter().map(|&(s, _)| data.v[s]).collect();
    let e = simulate(&block, &fixed, &v0, true);
    if let Some((a, g)) = e.normal {
        if let Some(step) = scaled_step(&a, &g, 1e-9) {
            for (x, d) in v0.iter_mut().zip(step.iter()) {
                *x = (*x + d).max(0.0);
            }
        }
    }
    let e = simulate(&block, &fixed, &v0, false);
    for k in range.0..range.1 {
        if block.used[k] {
            sq[k] = (data.v[k] - e.vhat[k]).powi(2);
        }
    }
}

/// The held-out errors of `est` on `folds` (module docs); one `progress` step per fold.
pub(crate) fn held_out(
    data: &Data,
    est: &Estimate,
    spec: &FitSpec,
    folds: &Folds,
    mut progress: Option<&mut Progress>,
) -> HeldOut {
    let (lay, p) = layout(est);
    let mut sq = vec![0.0; data.len()];
    for (&range, pj) in folds.ranges.iter().zip(refits(data, &lay, spec, &p, folds)) {
        simulate_block(data, &lay, &pj, range, &mut sq);
        if let Some(pr) = progress.as_deref_mut() {
            pr.step();
        }
    }
    let sse: f64 = sq.iter().sum();
    let vhat: Vec<f64> = (0..data.len()).map(|k| data.v[k] - sq[k].sqrt()).collect();
    HeldOut {
        fit_percent: fit_percent(&data.v, &vhat, &data.used),
        sq,
        sse,
    }
}
