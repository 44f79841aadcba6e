//! Automatic structure selection: candidate structures (terms, and the input lag) compared on
//! held-out data (the default: blocked folds in time, [`super::heldout`]), or by the
//! in-sample AIC.
//!
//! 1. **Excitation.** The input must vary over the used samples (else θ_u cannot be told from
//!    the constant term) and so must the speed; otherwise [`Error::NotIdentifiable`]. Each other
//!    candidate regressor (in the order input, `1`, `v2`, `alpha`, `v`, `alpha2`) whose smoothed
//!    column is collinear with those before it (relative residual after projection below
//!    [`COLLINEAR`]) is dropped, e.g. `alpha` on a flat log.
//! 2. **Candidates** (`selection: "heldOut"`, the default). For each lag choice (`inputLag`
//!    `"auto"`: without and with the lag; `true`/`false`: that one), fit all remaining terms
//!    by PEM, then remove one term at a time, refitting from the previous estimate: the free
//!    non-input term that violates its physical rule ([`super::physics`]) with the smallest
//!    |θ̂|/se, else the one with the smallest |θ̂|/se. Each fit is a candidate, evaluated on
//!    K blocked folds in time ([`super::heldout`]): held-out squared errors e²_{c,k} per
//!    sample, H_c = Σ_k e²_{c,k}. A path's first fit starts from the equation-error estimate;
//!    the lag path's also from the no-lag fit of the same terms (with the T of its own first
//!    fit), keeping the lower cost (the simulation-error cost has local minima: a cold lag fit
//!    of all terms can end at a wrong T, measured on the fit-family logs). The descent on a
//!    path stops after a candidate that is worse than the best so far by more than 3 standard
//!    errors or by a ratio [`WORSE_RATIO`] (removing more terms does not bring it back), or at
//!    the input term alone.
//! 3. **Choice.** Let b be the candidate with the least H. The difference D_c = H_c − H_b is
//!    summed over [`SE_BLOCKS`] contiguous blocks of used samples (the errors of neighbouring
//!    samples are correlated; blocks of N/30 samples are nearly independent), giving
//!    SE_c = √(B · var(block sums)). Candidates with D_c ≤ [`TOLERANCE_SE`]·SE_c (or
//!    D_c ≤ [`NEGLIGIBLE`]·H_b) and H_c ≤ [`WORSE_RATIO`]·H_b are as good as the best (a standard-error rule; the ratio
//!    guards against the inflated SE of a poor candidate whose errors are uneven). With
//!    `physicsChecks`, the physical ones among them are preferred (when there are any), and
//!    then those whose every free non-input θ has a 95 % interval excluding 0. Among those,
//!    the fewest free parameters win (then the least H): a term or a lag is kept only when it
//!    improves the held-out fit by more than the noise of the comparison.
//! 4. **Sub-log.** The candidates of a log with more than [`SELECTION_SAMPLES`] used samples
//!    are fitted on a sub-log of that many ([`Data::sub_log`]: K contiguous pieces spread over
//!    the log, one per fold, so the folds stay blocked in time and the selection's cost does
//!    not grow with N), each with at most [`SELECTION_ITERATIONS`] LM iterations (the ranking
//!    needs the held-out errors to about 1 %, not the optimum to 1e-9). The chosen structure is
//!    then refitted on all samples by PEM to convergence, starting from its sub-log estimate
//!    (θ, T; initial speeds from the measured speed at each segment start): its θ, intervals
//!    and fit are those of all the data; the candidate table is the sub-log's. A candidate
//!    chosen on the whole log that stopped at the cap is refitted the same way.
//!
//! `selection: "aic"` keeps the previous rule for each lag choice: fit all remaining terms;
//! take the free non-input term with the smallest |θ̂|/se; if its 95 % interval contains 0,
//! drop it; otherwise refit without it and drop it if the AIC (N ln(S/N) + 2p) is lower
//! without it; repeat until neither holds; between the lag choices the lower AIC wins.
//!
//! With user-given `terms`, step 1 turns collinearity into an error and no term is removed
//! (under `inputLag: "auto"` the two lag choices are still compared). Fixed parameters are
//! never dropped.

use super::heldout::{held_out, Folds, HeldOut};
use super::lm::FitStatus;
use super::lsq::Regression;
use super::pem::{estimate, Estimate};
use super::physics;
use super::prepare::Data;
use super::progress::Progress;
use super::report::{fit_percent, t_quantile_975, Candidate, DroppedTerm};
use super::spec::{FitSpec, InputLag, Method, Selection};
use crate::model::Term;
use crate::{Error, Result};

/// Held-out SSE ratio to the best beyond which a candidate is never as good as the best (the
/// blocked standard error of a poor candidate is inflated by its uneven errors).
pub const WORSE_RATIO: f64 = 1.25;
/// Relative held-out SSE difference below which a candidate is as good as the best whatever
/// the standard error (a difference of no practical consequence).
pub const NEGLIGIBLE: f64 = 0.01;
/// Standard errors within which a candidate is as good as the best held-out candidate.
pub const TOLERANCE_SE: f64 = 2.0;

/// Most used samples the held-out candidates are fitted on: a longer log is represented by a
/// sub-log of this many used samples (module docs, step 4).
pub const SELECTION_SAMPLES: usize = 10_000;
/// Most LM iterations of a candidate during the held-out selection (the chosen structure is
/// then refitted to convergence).
pub const SELECTION_ITERATIONS: usize = 20;

/// Number of contiguous blocks of the standard error of a held-out difference.
pub const SE_BLOCKS: usize = 30;

/// Relative residual below which a regressor counts as collinear with the others.
pub const COLLINEAR: f64 = 1e-6;

/// Priority order for the excitation check.
fn rank(t: Term) -> usize {
    match t {
        Term::U | Term::UOverV | Term::UPosOverV | Term::UNegOverV => 0,
        Term::One => 1,
        Term::V2 => 2,
        Term::Alpha => 3,
        Term::V => 4,
        Term::Alpha2 => 5,
        Term::InvV => 6,
    }
}

fn rel_std(x: impl Iterator<Item = f64> + Clone) -> f64 {
    let n = x.clone().count() as f64;
    if n == 0.0 {
        return 0.0;
    }
    let mean = x.clone().sum::<f64>() / n;
    let var = x.clone().map(|a| (a - mean).powi(2)).sum::<f64>() / n;
    let rms = (x.map(|a| a * a).sum::<f64>() / n).sqrt();
    if rms == 0.0 {
        0.0
    } else {
        var.sqrt() / rms
    }
}

/// Step 1: checks excitation and removes collinear candidates.
pub(crate) fn check_excitation(
    data: &Data,
    terms: &[Term],
    auto: bool,
    spec: &FitSpec,
) -> Result<(Vec<Term>, Vec<DroppedTerm>)> {
    let used = |x: &[f64]| -> Vec<f64> {
        x.iter()
            .zip(&data.used)
            .filter(|(_, &b)| b)
            .map(|(a, _)| *a)
            .collect()
    };
    let u = used(&data.u);
    if rel_std(u.iter().copied()) < COLLINEAR {
        return Err(Error::NotIdentifiable {
            message: "the input u is constant over the used samples: its effect cannot be \
                      separated from the constant resistance; log a drive with varying input"
                .into(),
        });
    }
    let v = used(&data.v);
    if rel_std(v.iter().copied()) < COLLINEAR {
        return Err(Error::NotIdentifiable {
            message: "the speed is constant over the used samples: nothing to fit; log a drive \
                      with accelerations and decelerations"
                .into(),
        });
    }
    let mut order: Vec<Term> = terms.to_vec();
    order.sort_by_key(|&t| rank(t));
    let reg = Regression::new(data, &order, spec.derivative_window, None);
    if reg.rows() < order.len() + 2 {
        return Err(Error::TooFewRows {
            what: format!(
                "log (samples with ≥ 5 neighbours within the {} s derivative window)",
                spec.derivative_window
            ),
            rows: reg.rows(),
            needed: order.len() + 2,
        });
    }
    let mut kept_idx: Vec<usize> = Vec::new();
    let mut dropped = Vec::new();
    for (i, &t) in order.iter().enumerate() {
        let frac = reg.residual_fraction(i, &kept_idx);
        if frac < COLLINEAR {
            let with: Vec<&str> = kept_idx.iter().map(|&j| order[j].name()).collect();
            let what = if with.is_empty() {
                format!("regressor `{t}` is zero on every used sample")
            } else {
                format!(
                    "regressor `{t}` is collinear with [{}] (relative residual {frac:.1e})",
                    with.join(", ")
                )
            };
            let is_fixed = spec.fixed.iter().any(|f| f.term == t);
            if auto && !t.is_input() && !is_fixed {
                dropped.push(DroppedTerm {
                    term: t,
                    reason: format!("not excited: {what}"),
                });
                continue;
            }
            return Err(Error::NotIdentifiable { message: what });
        }
        kept_idx.push(i);
    }
    let kept: Vec<Term> = terms
        .iter()
        .copied()
        .filter(|t| !dropped.iter().any(|d| d.term == *t))
        .collect();
    Ok((kept, dropped))
}

/// The outcome of the structure selection.
pub(crate) struct Selected {
    pub est: Estimate,
    pub candidates: Vec<Candidate>,
    pub dropped: Vec<DroppedTerm>,
    pub rule: String,
}

/// A fitted candidate with its held-out errors.
struct Fitted {
    est: Estimate,
    held: Option<HeldOut>,
    physical: bool,
    violations: Vec<String>,
    /// Every free non-input θ has a 95 % interval that excludes 0.
    significant: bool,
}

/// `est` with its held-out errors on `folds` (one `progress` step for the fit, one per fold).
fn fitted(
    data: &Data,
    est: Estimate,
    spec: &FitSpec,
    folds: Option<&Folds>,
    mut progress: Option<&mut Progress>,
) -> Fitted {
    if let Some(p) = progress.as_deref_mut() {
        p.step();
    }
    let held = folds.map(|f| held_out(data, &est, spec, f, progress));
    let checks = physics::check(&est.terms, &est.theta);
    let violations: Vec<String> = checks
        .iter()
        .filter(|c| !c.ok)
        .map(|c| c.term.name().to_string())
        .collect();
    let dof = est.n_used.saturating_sub(est.n_params).max(1);
    let tq = t_quantile_975(dof);
    let significant = (0..est.terms.len())
        .filter(|&i| !est.terms[i].is_input() && !est.fixed[i])
        .all(|i| est.theta[i].abs() > tq * est.se(i));
    Fitted {
        est,
        held,
        physical: violations.is_empty(),
        violations,
        significant,
    }
}

/// (D, SE) of candidate `c` against `b` (module docs, step 3).
fn excess(data: &Data, c: &HeldOut, b: &HeldOut) -> (f64, f64) {
    let idx: Vec<usize> = (0..data.len()).filter(|&k| data.used[k]).collect();
    let nb = SE_BLOCKS.min(idx.len()).max(1);
    let mut sums = vec![0.0; nb];
    for (r, &k) in idx.iter().enumerate() {
        sums[r * nb / idx.len()] += c.sq[k] - b.sq[k];
    }
    let d: f64 = sums.iter().sum();
    if nb < 2 {
        return (d, 0.0);
    }
    let mean = d / nb as f64;
    let var = sums.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (nb - 1) as f64;
    (d, (nb as f64 * var).sqrt())
}

/// Whether `c` is worse than the best held-out candidate of `all` by more than 3 standard
/// errors (the descent stops there).
fn clearly_worse(data: &Data, all: &[Fitted], c: &Fitted) -> bool {
    let best = all
        .iter()
        .filter_map(|f| f.held.as_ref())
        .min_by(|a, b| a.sse.total_cmp(&b.sse));
    match (best, c.held.as_ref()) {
        (Some(b), Some(h)) => {
            let (d, se) = excess(data, h, b);
            d > 0.0 && (d > 3.0 * se || h.sse > WORSE_RATIO * b.sse)
        }
        _ => false,
    }
}

/// The term to remove next from `cur` (module docs, step 2), if any.
fn weakest(cur: &Estimate, spec: &FitSpec) -> Option<usize> {
    let tstat = |i: usize| cur.theta[i].abs() / cur.se(i).max(1e-300);
    let removable: Vec<usize> = (0..cur.terms.len())
        .filter(|&i| !cur.terms[i].is_input() && !cur.fixed[i])
        .collect();
    let bad: Vec<usize> = if spec.physics_checks {
        let checks = physics::check(&cur.terms, &cur.theta);
        removable
            .iter()
            .copied()
            .filter(|&i| checks.iter().any(|c| c.term == cur.terms[i] && !c.ok))
            .collect()
    } else {
        vec![]
    };
    let pool = if bad.is_empty() { removable } else { bad };
    pool.into_iter()
        .min_by(|&a, &b| tstat(a).total_cmp(&tstat(b)))
}

/// Whether candidates are compared on held-out data (otherwise by the AIC, or not at all).
fn held_out_selection(auto: bool, spec: &FitSpec) -> bool {
    spec.selection == Selection::HeldOut && (auto || lag_choices(spec).len() > 1)
}

/// The sub-log the held-out selection fits its candidates on (module docs, step 4): `None`
/// when the log has at most [`SELECTION_SAMPLES`] used samples or the selection is not
/// held-out. Excitation is checked on it too (it is what the candidates see).
pub(crate) fn selection_sub_log(data: &Data, auto: bool, spec: &FitSpec) -> Option<Data> {
    if held_out_selection(auto, spec) {
        data.sub_log(SELECTION_SAMPLES, spec.folds)
    } else {
        None
    }
}

/// The lag choices the spec asks to compare.
fn lag_choices(spec: &FitSpec) -> Vec<bool> {
    if spec.method == Method::Lsq {
        return vec![false];
    }
    match spec.input_lag {
        InputLag::Off => vec![false],
        InputLag::On => vec![true],
        InputLag::Auto => vec![false, true],
    }
}

/// Steps 2 and 3 (module docs): the candidates and the chosen one. `auto`: terms may be
/// removed; otherwise only the lag choices are compared.
///
/// Progress ([`Progress`]): held-out, each lag choice's path has room for one candidate per
/// removable term plus one, each candidate one step for its fit and one per fold, and one
/// step refits the chosen structure; otherwise one step per lag choice.
pub(crate) fn select(
    data: &Data,
    sub: Option<&Data>,
    terms: Vec<Term>,
    auto: bool,
    spec: &FitSpec,
    progress: &mut Progress,
) -> Result<Selected> {
    let lags = lag_choices(spec);
    if !held_out_selection(auto, spec) {
        return select_aic(data, terms, auto, spec, &lags, progress);
    }
    // The candidates are fitted on a sub-log of at most SELECTION_SAMPLES used samples (one
    // piece per fold) with at most SELECTION_ITERATIONS LM iterations each; the chosen one is
    // then refitted on all samples (module docs, step 4).
    let full = data;
    let data = sub.unwrap_or(full);
    let capped = FitSpec {
        max_iterations: spec.max_iterations.min(SELECTION_ITERATIONS),
        ..spec.clone()
    };
    let final_spec = spec;
    let spec = &capped;
    let Some(folds) = Folds::new(data, spec.folds) else {
        let mut s = select_aic(full, terms, auto, final_spec, &lags, progress)?;
        s.rule = format!(
            "in-sample AIC: too few used samples ({}) for {} held-out folds",
            data.n_used, spec.folds
        );
        return Ok(s);
    };
    let removable = terms
        .iter()
        .filter(|t| !t.is_input() && !spec.fixed.iter().any(|f| f.term == **t))
        .count();
    let per_path = (if auto { removable + 1 } else { 1 }) * (1 + folds.ranges.len());
    progress.plan(lags.len() * per_path + 1);
    let mut all: Vec<Fitted> = Vec::new();
    let mut first_err = None;
    for (path, &lag) in lags.iter().enumerate() {
        progress.advance_to(path * per_path);
        // Each path starts from the equation-error fit; the lag path also from the no-lag fit
        // of the same terms (T from the lag path's first fit, else the lag grid), keeping the
        // start that ends lower.
        let cold = estimate(data, &terms, spec, lag, None);
        let cold_lag = cold.as_ref().ok().and_then(|c| c.lag);
        let warm = all
            .iter()
            .find(|f| f.est.terms == terms && lag && f.est.lag.is_none())
            .map(|f| {
                let mut w = f.est.clone();
                w.lag = cold_lag;
                w
            })
            .and_then(|w| estimate(data, &terms, spec, lag, Some(&w)).ok());
        let first = match (cold, warm) {
            (Ok(c), Some(w)) => Ok(if w.ssr < c.ssr { w } else { c }),
            (Err(_), Some(w)) => Ok(w),
            (c, None) => c,
        };
        let mut cur = match first {
            Ok(e) => fitted(data, e, spec, Some(&folds), Some(progress)),
            Err(e) => {
                first_err.get_or_insert(e);
                continue;
            }
        };
        if clearly_worse(data, &all, &cur) {
            all.push(cur);
            continue;
        }
        loop {
            let next_drop = if auto { weakest(&cur.est, spec) } else { None };
            let est = cur.est.clone();
            all.push(cur);
            let Some(i) = next_drop else { break };
            let rest: Vec<Term> = est
                .terms
                .iter()
                .copied()
                .filter(|&t| t != est.terms[i])
                .collect();
            let next = match estimate(data, &rest, spec, lag, Some(&est)) {
                Ok(e) => fitted(data, e, spec, Some(&folds), Some(progress)),
                Err(_) => break,
            };
            if clearly_worse(data, &all, &next) {
                all.push(next);
                break;
            }
            cur = next;
        }
    }
    if all.is_empty() {
        return Err(first_err.unwrap_or_else(|| Error::NotIdentifiable {
            message: "no candidate structure could be fitted".into(),
        }));
    }
    progress.advance_to(lags.len() * per_path);
    let ib = (0..all.len())
        .min_by(|&a, &b| {
            let h = |i: usize| all[i].held.as_ref().map_or(f64::INFINITY, |h| h.sse);
            h(a).total_cmp(&h(b))
        })
        .unwrap_or(0);
    let best_held = all[ib].held.clone();
    let ex: Vec<(f64, f64)> = all
        .iter()
        .map(|f| match (&f.held, &best_held) {
            (Some(h), Some(b)) => excess(data, h, b),
            _ => (f64::INFINITY, 0.0),
        })
        .collect();
    let best_sse = best_held.as_ref().map_or(f64::INFINITY, |h| h.sse);
    let within = |i: usize, k: f64| {
        i == ib
            || ((ex[i].0 <= k * ex[i].1 || ex[i].0 <= NEGLIGIBLE * best_sse)
                && all[i]
                    .held
                    .as_ref()
                    .is_some_and(|h| h.sse <= WORSE_RATIO * best_sse))
    };
    let good: Vec<usize> = (0..all.len())
        .filter(|&i| within(i, TOLERANCE_SE))
        .collect();
    let prefer = |pool: Vec<usize>, keep: &dyn Fn(&Fitted) -> bool| -> Vec<usize> {
        let sub: Vec<usize> = pool.iter().copied().filter(|&i| keep(&all[i])).collect();
        if sub.is_empty() {
            pool
        } else {
            sub
        }
    };
    let pool = if spec.physics_checks {
        prefer(good, &|f| f.physical)
    } else {
        good
    };
    let pool = prefer(pool, &|f| f.significant);
    let chosen = pool
        .iter()
        .copied()
        .min_by(|&a, &b| {
            all[a].est.n_params.cmp(&all[b].est.n_params).then(
                all[a]
                    .held
                    .as_ref()
                    .map_or(f64::INFINITY, |h| h.sse)
                    .total_cmp(&all[b].held.as_ref().map_or(f64::INFINITY, |h| h.sse)),
            )
        })
        .unwrap_or(ib);
    let candidates: Vec<Candidate> = all
        .iter()
        .enumerate()
        .map(|(i, f)| candidate(data, f, i == chosen, Some(ex[i])))
        .collect();
    let mut est = all.swap_remove(chosen).est;
    let sub_note = if sub.is_some() || est.status != FitStatus::Converged {
        let on_all = estimate(full, &est.terms, final_spec, est.lag.is_some(), Some(&est))?;
        est = on_all;
        if sub.is_some() {
            format!(
                "; candidates fitted on a sub-log of {} used samples in {} pieces spread over \
                 the log ({} LM iterations at most), the chosen one refitted on all {}",
                data.n_used,
                folds.ranges.len(),
                SELECTION_ITERATIONS,
                full.n_used
            )
        } else {
            String::new()
        }
    } else {
        String::new()
    };
    let dropped = terms
        .iter()
        .filter(|t| !est.terms.contains(t))
        .map(|&t| DroppedTerm {
            term: t,
            reason: "held-out selection: the chosen structure without it is as good on held-out \
                     data (within the selection's tolerance of the best candidate), physical and smaller"
                .into(),
        })
        .collect();
    Ok(Selected {
        est,
        candidates,
        dropped,
        rule: format!(
            "held-out: {} blocked folds in time; the smallest physical candidate within {} \
             standard errors of the best held-out fit{sub_note}",
            folds.ranges.len(),
            TOLERANCE_SE
        ),
    })
}

fn candidate(data: &Data, f: &Fitted, selected: bool, ex: Option<(f64, f64)>) -> Candidate {
    Candidate {
        terms: f.est.terms.clone(),
        input_lag: f.est.lag.map(|l| l.0),
        free_parameters: f.est.n_params,
        fit_percent: fit_percent(&data.v, &f.est.vhat, &data.used),
        aic: f.est.aic(),
        held_out_fit_percent: f.held.as_ref().map(|h| h.fit_percent),
        held_out_rmse: f
            .held
            .as_ref()
            .map(|h| (h.sse / data.n_used.max(1) as f64).sqrt()),
        held_out_excess: ex.and_then(|(d, se)| {
            if d.is_finite() && se > 0.0 {
                Some(d / se)
            } else if d == 0.0 {
                Some(0.0)
            } else {
                None
            }
        }),
        physical: f.physical,
        violations: f.violations.clone(),
        selected,
    }
}

/// The AIC rule (module docs) for each lag choice; the lower AIC wins.
fn select_aic(
    data: &Data,
    terms: Vec<Term>,
    auto: bool,
    spec: &FitSpec,
    lags: &[bool],
    progress: &mut Progress,
) -> Result<Selected> {
    let mut best: Option<(Estimate, Vec<DroppedTerm>)> = None;
    let mut cands: Vec<Fitted> = Vec::new();
    let mut first_err = None;
    let base = progress.done();
    progress.plan(base + lags.len() + 1);
    for (i, &lag) in lags.iter().enumerate() {
        progress.advance_to(base + i);
        let r = if auto {
            eliminate(data, terms.clone(), spec, lag, &mut cands)
        } else {
            estimate(data, &terms, spec, lag, None).map(|e| {
                cands.push(fitted(data, e.clone(), spec, None, None));
                (e, vec![])
            })
        };
        match r {
            Ok((e, d)) => {
                if best.as_ref().is_none_or(|b| e.aic() < b.0.aic()) {
                    best = Some((e, d));
                }
            }
            Err(e) => {
                first_err.get_or_insert(e);
            }
        }
    }
    let Some((est, dropped)) = best else {
        return Err(first_err.unwrap_or_else(|| Error::NotIdentifiable {
            message: "no candidate structure could be fitted".into(),
        }));
    };
    let candidates = cands
        .iter()
        .map(|f| {
            let sel = f.est.terms == est.terms && f.est.lag.is_some() == est.lag.is_some();
            candidate(data, f, sel, None)
        })
        .collect();
    Ok(Selected {
        est,
        candidates,
        dropped,
        rule: "in-sample: backward elimination by the 95 % interval and the AIC".into(),
    })
}

/// Backward elimination from `terms` (module docs, `selection: "aic"`); returns the final
/// fit and the removed terms, and records every fit in `cands`.
fn eliminate(
    data: &Data,
    terms: Vec<Term>,
    spec: &FitSpec,
    lag: bool,
    cands: &mut Vec<Fitted>,
) -> Result<(Estimate, Vec<DroppedTerm>)> {
    let mut cur = estimate(data, &terms, spec, lag, None)?;
    cands.push(fitted(data, cur.clone(), spec, None, None));
    let mut dropped = Vec::new();
    loop {
        let cand = (0..cur.terms.len())
            .filter(|&i| !cur.terms[i].is_input() && !cur.fixed[i])
            .min_by(|&a, &b| {
                let ta = cur.theta[a].abs() / cur.se(a).max(1e-300);
                let tb = cur.theta[b].abs() / cur.se(b).max(1e-300);
                ta.total_cmp(&tb)
            });
        let Some(i) = cand else { break };
        let term = cur.terms[i];
        let dof = cur.n_used.saturating_sub(cur.n_params).max(1);
        let half = t_quantile_975(dof) * cur.se(i);
        let (lo, hi) = (cur.theta[i] - half, cur.theta[i] + half);
        let rest: Vec<Term> = cur.terms.iter().copied().filter(|&t| t != term).collect();
        if lo <= 0.0 && 0.0 <= hi {
            cur = estimate(data, &rest, spec, lag, None)?;
            cands.push(fitted(data, cur.clone(), spec, None, None));
            dropped.push(DroppedTerm {
                term,
                reason: format!("95 % interval [{lo:.4e}, {hi:.4e}] contains 0"),
            });
            continue;
        }
        let without = estimate(data, &rest, spec, lag, None)?;
        cands.push(fitted(data, without.clone(), spec, None, None));
        let d_aic = without.aic() - cur.aic();
        if d_aic < 0.0 {
            dropped.push(DroppedTerm {
                term,
                reason: format!(
                    "AIC changes by {d_aic:.1} when removed (lower is better); 95 % interval \
                     [{lo:.4e}, {hi:.4e}]"
                ),
            });
            cur = without;
            continue;
        }
        break;
    }
    Ok((cur, dropped))
}
