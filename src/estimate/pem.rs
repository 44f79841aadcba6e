//! Estimation of one model structure: equation-error start, then the prediction-error method.
//!
//! PEM (paper section 5.1; Ljung 1999 ch. 7; MATLAB `nlgreyest` with `idnlgrey`): with v̂(t; p)
//! the simulation of the model from the measured input (see [`super::simulate`]),
//!
//! ```text
//! p̂ = argmin_{lo ≤ p ≤ hi} Σ_{k used} (v_k − v̂(t_k; p))²,   p = (θ_free, T, v̂_0 per segment)
//! ```
//!
//! solved by [`super::lm`] from the least-squares start of [`super::lsq`] (T: the value of
//! {0.1, 0.3, 1, 2, 4, 10, 30 s, `inputLagGuess`} whose lag-filtered input gives the least
//! equation error; v̂_0 from the smoothed speed at each segment start; u_m(t_0) = u_0).
//! T is kept in [[`LAG_MIN`], [`LAG_MAX`]] s and v̂_0 ≥ 0.

use super::lm::{minimise, spd_inverse, Evaluation, FitStatus};
use super::lsq::{lag_filter, Regression};
use super::prepare::Data;
use super::simulate::{simulate, Layout};
use super::spec::{FitSpec, Method};
use crate::model::Term;
use crate::{Error, Result};
use nalgebra::DMatrix;

/// Smallest input lag the estimator considers [s].
pub const LAG_MIN: f64 = 0.01;
/// Largest input lag the estimator considers [s].
pub const LAG_MAX: f64 = 1000.0;

/// Lags [s] tried for the initial guess (with `inputLagGuess`).
const LAG_GRID: [f64; 7] = [0.1, 0.3, 1.0, 2.0, 4.0, 10.0, 30.0];

/// A fitted structure, before it becomes a report.
#[derive(Debug, Clone)]
pub(crate) struct Estimate {
    pub terms: Vec<Term>,
    pub theta: Vec<f64>,
    pub fixed: Vec<bool>,
    /// Covariance of θ over all terms (zero rows/columns for fixed ones).
    pub cov: DMatrix<f64>,
    pub lag: Option<(f64, f64)>,
    pub ssr: f64,
    pub n_used: usize,
    pub n_params: usize,
    pub iterations: usize,
    pub status: FitStatus,
    pub vhat: Vec<f64>,
    pub ue: Vec<f64>,
    /// Estimated initial speed of each simulated segment (PEM; the smoothed speed for LSQ).
    pub v0: Vec<f64>,
}

impl Estimate {
    /// N ln(S/N) + 2p.
    pub fn aic(&self) -> f64 {
        let n = self.n_used as f64;
        n * libm::log(self.ssr.max(1e-300) / n) + 2.0 * self.n_params as f64
    }

    /// Standard error of θ_i.
    pub fn se(&self, i: usize) -> f64 {
        self.cov[(i, i)].max(0.0).sqrt()
    }
}

/// Fits `terms` to `data` by the method of `spec`, with the input lag T free when `lag` (PEM
/// only). `warm`: a previous estimate (a larger structure, or the same one without the lag, or
/// the same one on a sub-log of `data`) whose θ, T and initial speeds start LM instead of the
/// equation-error fit; terms it lacks start from the equation-error fit, and initial speeds of
/// a fit on other segments from the measured speed at each segment start.
pub(crate) fn estimate(
    data: &Data,
    terms: &[Term],
    spec: &FitSpec,
    lag: bool,
    warm: Option<&Estimate>,
) -> Result<Estimate> {
    let nt = terms.len();
    let mut fixed_vals: Vec<Option<f64>> = vec![None; nt];
    for f in &spec.fixed {
        if let Some(i) = terms.iter().position(|&t| t == f.term) {
            fixed_vals[i] = Some(f.value);
        }
    }
    let free: Vec<usize> = (0..nt).filter(|&i| fixed_vals[i].is_none()).collect();
    let fixed_pairs: Vec<(usize, f64)> = (0..nt)
        .filter_map(|i| fixed_vals[i].map(|v| (i, v)))
        .collect();
    let lag_free = lag && spec.method == Method::Pem;
    let warm = warm.filter(|_| spec.method == Method::Pem);
    // The warm start's initial speeds when it was fitted on these segments; otherwise (a fit
    // on a sub-log) the measured speed at each segment start.
    let warm_v0: Option<Vec<f64>> = warm.map(|w| {
        if w.v0.len() == data.segments.len() {
            w.v0.clone()
        } else {
            data.segments.iter().map(|&(s, _)| data.v[s]).collect()
        }
    });
    let warm_theta: Vec<Option<f64>> = terms
        .iter()
        .map(|t| {
            warm.and_then(|w| w.terms.iter().position(|x| x == t))
                .map(|i| warm.map_or(0.0, |w| w.theta[i]))
        })
        .collect();
    let warm_lag = warm.and_then(|w| w.lag.map(|l| l.0));
    let fully_warm = warm.is_some()
        && warm_theta.iter().all(Option::is_some)
        && (!lag_free || warm_lag.is_some());
    let nseg = data.segments.len();
    let n_params = match spec.method {
        Method::Pem => free.len() + usize::from(lag_free) + nseg,
        Method::Lsq => free.len(),
    };
    let needed = n_params + 2;
    if data.n_used < needed {
        return Err(Error::TooFewRows {
            what: "log (used samples)".into(),
            rows: data.n_used,
            needed,
        });
    }
    if let (true, Some(v0)) = (fully_warm, warm_v0.clone()) {
        let theta0: Vec<f64> = (0..nt)
            .map(|i| fixed_vals[i].or(warm_theta[i]).unwrap_or(0.0))
            .collect();
        return pem_from(
            data, terms, spec, &free, theta0, fixed_vals, warm_lag, lag_free, v0, n_params,
        );
    }
    // Initial T: the lag whose filtered input gives the smallest equation error, from a grid
    // (or the warm start's T).
    let (lag0, reg) = if let (true, Some(t)) = (lag_free, warm_lag) {
        let um = lag_filter(data, t);
        (
            t,
            Regression::new(data, terms, spec.derivative_window, Some(&um)),
        )
    } else if lag_free {
        let mut best: Option<(f64, f64, Regression)> = None;
        let base = Regression::new(data, terms, spec.derivative_window, None);
        for t in LAG_GRID.iter().copied().chain([spec.input_lag_guess]) {
            let t = t.clamp(LAG_MIN, LAG_MAX);
            let um = lag_filter(data, t);
            let reg = base.with_input(data, terms, spec.derivative_window, &um);
            if let Ok((_, _, ssr)) = reg.solve(&free, &fixed_pairs) {
                if best.as_ref().is_none_or(|b| ssr < b.1) {
                    best = Some((t, ssr, reg));
                }
            }
        }
        match best {
            Some((t, _, reg)) => (t, reg),
            None => (
                spec.input_lag_guess,
                Regression::new(data, terms, spec.derivative_window, None),
            ),
        }
    } else {
        (
            spec.input_lag_guess,
            Regression::new(data, terms, spec.derivative_window, None),
        )
    };
    if reg.rows() < free.len() + 2 {
        return Err(Error::TooFewRows {
            what: format!(
                "log (samples with ≥ 5 neighbours within the {} s derivative window)",
                spec.derivative_window
            ),
            rows: reg.rows(),
            needed: free.len() + 2,
        });
    }
    let (mut theta0, cov_lsq, _) = reg.solve(&free, &fixed_pairs)?;
    // A partial warm start: its θ where it has them (and its initial speeds), the
    // equation-error fit for the rest.
    for i in 0..nt {
        if let (None, Some(w)) = (fixed_vals[i], warm_theta[i]) {
            theta0[i] = w;
        }
    }
    let theta0 = clamp_theta(terms, spec, theta0);
    let v0s: Vec<f64> = match warm_v0 {
        Some(v0) => v0,
        None => data
            .segments
            .iter()
            .map(|&(s, _)| reg.v_smooth[s].max(0.0))
            .collect(),
    };
    if spec.method == Method::Lsq {
        let lay0 = Layout {
            terms: terms.to_vec(),
            theta: theta0.clone(),
            free: free.clone(),
            lag: None,
            lag_free: false,
            losses: None,
        };
        let fixed: Vec<bool> = fixed_vals.iter().map(|v| v.is_some()).collect();
        let mut p: Vec<f64> = free.iter().map(|&i| theta0[i]).collect();
        p.extend(&v0s);
        let e = simulate(data, &lay0, &p, false);
        let mut cov = DMatrix::zeros(nt, nt);
        for (r, &ir) in free.iter().enumerate() {
            for (c, &ic) in free.iter().enumerate() {
                cov[(ir, ic)] = cov_lsq[(r, c)];
            }
        }
        return Ok(Estimate {
            terms: terms.to_vec(),
            theta: theta0,
            fixed,
            cov,
            lag: None,
            ssr: e.ssr,
            n_used: data.n_used,
            n_params,
            iterations: 0,
            status: FitStatus::Converged,
            vhat: e.vhat,
            ue: e.ue,
            v0: v0s,
        });
    }
    pem_from(
        data,
        terms,
        spec,
        &free,
        theta0,
        fixed_vals,
        lag_free.then_some(lag0),
        lag_free,
        v0s,
        n_params,
    )
}

/// A simulation kept by [`pem_from`]: its cost, v̂ and driving input.
type Simulated = (f64, Vec<f64>, Vec<f64>);

/// Box bounds (lo, hi) per term from `spec.bounds` (±∞ where none).
fn theta_bounds(terms: &[Term], spec: &FitSpec) -> (Vec<f64>, Vec<f64>) {
    let nt = terms.len();
    let mut lo = vec![f64::NEG_INFINITY; nt];
    let mut hi = vec![f64::INFINITY; nt];
    for b in &spec.bounds {
        if let Some(i) = terms.iter().position(|&t| t == b.term) {
            lo[i] = b.min;
            hi[i] = b.max;
        }
    }
    (lo, hi)
}

fn clamp_theta(terms: &[Term], spec: &FitSpec, theta: Vec<f64>) -> Vec<f64> {
    let (lo, hi) = theta_bounds(terms, spec);
    theta
        .iter()
        .enumerate()
        .map(|(i, x)| x.clamp(lo[i], hi[i]))
        .collect()
}

/// The PEM (LM on the simulation error) from a start θ0, T0 (when `lag_free`), v̂_0 per
/// segment; the covariance from JᵀJ at the optimum.
#[allow(clippy::too_many_arguments)]
fn pem_from(
    data: &Data,
    terms: &[Term],
    spec: &FitSpec,
    free: &[usize],
    theta0: Vec<f64>,
    fixed_vals: Vec<Option<f64>>,
    lag0: Option<f64>,
    lag_free: bool,
    v0s: Vec<f64>,
    n_params: usize,
) -> Result<Estimate> {
    let nt = terms.len();
    let nseg = data.segments.len();
    let (lo, hi) = theta_bounds(terms, spec);
    let theta0 = clamp_theta(terms, spec, theta0);
    let fixed: Vec<bool> = fixed_vals.iter().map(|v| v.is_some()).collect();
    let lay = Layout {
        terms: terms.to_vec(),
        theta: theta0.clone(),
        free: free.to_vec(),
        lag: if lag_free { lag0 } else { None },
        lag_free,
        losses: None,
    };
    let lag0 = lag0.unwrap_or(spec.input_lag_guess);
    let mut p0: Vec<f64> = free.iter().map(|&i| theta0[i]).collect();
    let mut plo: Vec<f64> = free.iter().map(|&i| lo[i]).collect();
    let mut phi: Vec<f64> = free.iter().map(|&i| hi[i]).collect();
    if lag_free {
        p0.push(lag0.clamp(LAG_MIN, LAG_MAX));
        plo.push(LAG_MIN);
        phi.push(LAG_MAX);
    }
    p0.extend(&v0s);
    plo.extend(std::iter::repeat_n(0.0, nseg));
    phi.extend(std::iter::repeat_n(f64::INFINITY, nseg));
    // The simulation of the least cost evaluated (the accepted point: LM accepts every trial
    // that lowers the cost), so that the optimum needs no simulation of its own.
    let best: std::cell::RefCell<Option<Simulated>> = Default::default();
    let eval = |p: &[f64], jac: bool| -> Evaluation {
        let e = simulate(data, &lay, p, jac);
        let mut b = best.borrow_mut();
        if b.as_ref().is_none_or(|x| e.ssr < x.0) {
            *b = Some((e.ssr, e.vhat, e.ue));
        }
        (e.ssr, e.normal)
    };
    let r = minimise(&eval, &p0, &plo, &phi, spec.max_iterations, spec.tolerance);
    let dof = data.n_used.saturating_sub(n_params).max(1);
    let sigma2 = r.ssr / dof as f64;
    // Initial speeds the data never see (forgotten during a standstill) are left out of the
    // covariance; a θ or T with a zero column is an identifiability failure below.
    let q = free.len() + usize::from(lag_free);
    let active: Vec<usize> = (0..r.p.len())
        .filter(|&i| i < q || r.jtj[(i, i)] > 0.0)
        .collect();
    let sub = DMatrix::from_fn(active.len(), active.len(), |i, j| {
        r.jtj[(active[i], active[j])]
    });
    let inv = spd_inverse(&sub).ok_or_else(|| Error::NotIdentifiable {
        message: format!(
            "the prediction-error Jacobian is singular for terms [{}]: the data do not excite \
             every term (or two terms are collinear)",
            terms
                .iter()
                .map(|t| t.name())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    })?;
    let mut cov = DMatrix::zeros(nt, nt);
    for (r_, &ir) in free.iter().enumerate() {
        for (c, &ic) in free.iter().enumerate() {
            cov[(ir, ic)] = sigma2 * inv[(r_, c)];
        }
    }
    let (theta, lag, _) = lay.unpack(&r.p);
    let lag = if lag_free {
        let j = free.len();
        lag.map(|t| (t, (sigma2 * inv[(j, j)]).max(0.0).sqrt()))
    } else {
        None
    };
    let (vhat, ue) = match best.into_inner() {
        Some((ssr, vhat, ue)) if ssr == r.ssr => (vhat, ue),
        _ => {
            let e = simulate(data, &lay, &r.p, false);
            (e.vhat, e.ue)
        }
    };
    Ok(Estimate {
        terms: terms.to_vec(),
        theta,
        fixed,
        cov,
        lag,
        ssr: r.ssr,
        n_used: data.n_used,
        n_params,
        iterations: r.iterations,
        status: r.status,
        vhat,
        ue,
        v0: r.p[q..].to_vec(),
    })
}
