//! Automatic structure selection by backward elimination.
//!
//! 1. **Excitation.** The input must vary over the used samples (else θ_u cannot be told from
//!    the constant term) and so must the speed; otherwise [`Error::NotIdentifiable`]. Each other
//!    candidate regressor (in the order input, `1`, `v2`, `alpha`, `v`, `alpha2`) whose smoothed
//!    column is collinear with those before it (relative residual after projection below
//!    [`COLLINEAR`]) is dropped, e.g. `alpha` on a flat log.
//! 2. **Elimination.** Fit all remaining terms; take the free non-input term with the smallest
//!    |θ̂|/se. If its 95 % interval contains 0, drop it. Otherwise refit without it and drop it if
//!    the AIC (N ln(S/N) + 2p) is lower without it. Repeat until neither holds.
//!
//! With user-given `terms`, step 1 turns collinearity into an error and step 2 is skipped.
//! Fixed parameters are never dropped.

use super::lsq::Regression;
use super::pem::{estimate, Estimate};
use super::prepare::Data;
use super::report::{t_quantile_975, DroppedTerm};
use super::spec::FitSpec;
use crate::model::Term;
use crate::{Error, Result};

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

/// Step 2: backward elimination from `terms`; returns the final fit and the removed terms.
pub(crate) fn eliminate(
    data: &Data,
    terms: Vec<Term>,
    spec: &FitSpec,
) -> Result<(Estimate, Vec<DroppedTerm>)> {
    let mut cur = estimate(data, &terms, spec)?;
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
            cur = estimate(data, &rest, spec)?;
            dropped.push(DroppedTerm {
                term,
                reason: format!("95 % interval [{lo:.4e}, {hi:.4e}] contains 0"),
            });
            continue;
        }
        let without = estimate(data, &rest, spec)?;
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
