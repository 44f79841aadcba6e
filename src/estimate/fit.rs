//! The entry point [`fit`]: validation, structure selection, estimation, report.

use super::efficiency::fit_efficiency;
use super::pem::Estimate;
use super::physics;
use super::prepare::{candidate_terms, validate_log, Data};
use super::progress::Progress;
use super::report::{fit_percent, t_quantile_975, FitReport, InverseCoefficient, ParamEstimate};
use super::select::check_excitation;
use super::select::{select, selection_sub_log, Selected};
use super::spec::{FitSpec, InputLag};
use crate::data::Log;
use crate::model::{Efficiency, Model};
use crate::{Error, Result};

fn check_spec(spec: &FitSpec) -> Result<()> {
    if spec.max_iterations == 0 {
        return Err(Error::option("maxIterations", "must be ≥ 1"));
    }
    if !(spec.tolerance.is_finite() && spec.tolerance > 0.0 && spec.tolerance < 1.0) {
        return Err(Error::option(
            "tolerance",
            format!("must be in (0, 1), got {}", spec.tolerance),
        ));
    }
    if !(spec.derivative_window.is_finite() && spec.derivative_window > 0.0) {
        return Err(Error::option(
            "derivativeWindow",
            format!("must be > 0 s, got {}", spec.derivative_window),
        ));
    }
    if !(2..=10).contains(&spec.folds) {
        return Err(Error::option(
            "folds",
            format!("must be in 2…10, got {}", spec.folds),
        ));
    }
    if spec.input_lag != InputLag::Off
        && !(spec.input_lag_guess.is_finite() && spec.input_lag_guess > 0.0)
    {
        return Err(Error::option(
            "inputLagGuess",
            format!("must be > 0 s, got {}", spec.input_lag_guess),
        ));
    }
    for (i, f) in spec.fixed.iter().enumerate() {
        if !f.value.is_finite() {
            return Err(Error::option(
                format!("fixed[{i}].value"),
                "must be a finite number",
            ));
        }
        if spec.fixed[..i].iter().any(|g| g.term == f.term) {
            return Err(Error::option(
                format!("fixed[{i}]"),
                format!("term `{}` is fixed twice", f.term),
            ));
        }
    }
    for (i, b) in spec.bounds.iter().enumerate() {
        if b.min.is_nan() || b.max.is_nan() || b.min > b.max {
            return Err(Error::option(
                format!("bounds[{i}]"),
                format!("need min ≤ max, got [{}, {}]", b.min, b.max),
            ));
        }
        if spec.fixed.iter().any(|f| f.term == b.term) {
            return Err(Error::option(
                format!("bounds[{i}]"),
                format!("term `{}` is both fixed and bounded", b.term),
            ));
        }
    }
    Ok(())
}

/// Fits a gray-box model v̇ = Σ θ_i φ_i(u, v, α) to a log (paper section 5.1).
///
/// Steps: validate the log and spec; apply the exclusion rule (power form: samples with
/// v_k < `minSpeedPowerForm`); choose the terms (user's, or automatic selection, see
/// [`super::select`]); estimate by PEM ([`super::pem`]) or equation-error LSQ ([`super::lsq`]);
/// fit the efficiency from `power` ([`super::efficiency`]); report statistics
/// ([`super::report`]).
///
/// Errors (bad input only): [`Error::Empty`], [`Error::NonFinite`] (row, column),
/// [`Error::NonIncreasingTime`], [`Error::OutOfRange`] (negative v, |α| > 0.5 rad),
/// [`Error::InvalidOption`] (duplicate or wrong-kind terms, bad fixed/bounds/tolerances,
/// `fitEfficiency` without `power`), [`Error::TooFewRows`] (fewer used samples than free
/// parameters + 2), [`Error::NotIdentifiable`] (constant input or speed, collinear user terms,
/// singular Jacobian). An iteration limit or a stalled LM is *not* an error: see `status`.
pub fn fit(log: &Log, spec: &FitSpec) -> Result<FitReport> {
    fit_with_progress(log, spec, None)
}

/// [`fit`], telling `progress(done, total)` as the fit advances (see [`super::progress`]:
/// `done` never decreases and ends at `total` when the report is ready). The result is the
/// same as [`fit`]'s: the callback only observes.
pub fn fit_with_progress(
    log: &Log,
    spec: &FitSpec,
    progress: Option<&mut dyn FnMut(usize, usize)>,
) -> Result<FitReport> {
    let mut progress = Progress::new(progress);
    validate_log(log)?;
    check_spec(spec)?;
    let fit_eff = spec.fit_efficiency.unwrap_or(log.power.is_some());
    if fit_eff && log.power.is_none() {
        return Err(Error::option(
            "fitEfficiency",
            "is true but the log has no `power` column",
        ));
    }
    let (candidates, auto) = candidate_terms(log, spec)?;
    for (i, f) in spec.fixed.iter().enumerate() {
        if !candidates.contains(&f.term) {
            return Err(Error::option(
                format!("fixed[{i}]"),
                format!("term `{}` is not in the model's terms", f.term),
            ));
        }
        if f.term.is_input() && f.value == 0.0 {
            return Err(Error::option(
                format!("fixed[{i}]"),
                "the input coefficient cannot be fixed at 0",
            ));
        }
    }
    let power_form = candidates.iter().any(|t| t.needs_min_speed());
    let data = Data::new(log, power_form, spec)?;
    // The smallest model considered: the free candidate terms (user's list) or the input term
    // alone (automatic), plus one initial speed per run and two degrees of freedom.
    let n_fixed = spec.fixed.len();
    let smallest = if auto {
        1
    } else {
        candidates.len() - n_fixed.min(candidates.len())
    };
    let needed = smallest.max(1) + data.segments.len() + 2;
    if data.n_used < needed.max(candidates.len() + 2) {
        return Err(Error::TooFewRows {
            what: "log (used samples)".into(),
            rows: data.n_used,
            needed: needed.max(candidates.len() + 2),
        });
    }
    let sub = selection_sub_log(&data, auto, spec);
    let (terms, mut dropped) =
        check_excitation(sub.as_ref().unwrap_or(&data), &candidates, auto, spec)?;
    let Selected {
        est,
        candidates,
        dropped: d,
        rule,
    } = select(&data, sub.as_ref(), terms, auto, spec, &mut progress)?;
    dropped.extend(d);
    let mut r = build_report(log, spec, &data, est, dropped, fit_eff)?;
    r.candidates = candidates;
    r.selection_rule = rule;
    progress.finish();
    Ok(r)
}

fn build_report(
    log: &Log,
    spec: &FitSpec,
    data: &Data,
    est: Estimate,
    dropped: Vec<super::report::DroppedTerm>,
    fit_eff: bool,
) -> Result<FitReport> {
    let nt = est.terms.len();
    let mut model = Model::new(est.terms.clone(), est.theta.clone(), log.input).map_err(|e| {
        Error::NotIdentifiable {
            message: format!("the estimate is not a usable model ({e})"),
        }
    })?;
    model.input_lag = est.lag.map(|l| l.0);
    let efficiency = if fit_eff {
        let ue = est.lag.is_some().then_some(est.ue.as_slice());
        Some(fit_efficiency(log, log.input, ue, Some(&data.used))?)
    } else {
        None
    };
    model.efficiency = efficiency
        .as_ref()
        .map_or(Efficiency::default(), |e| e.efficiency());
    let stderr: Vec<f64> = (0..nt).map(|i| est.se(i)).collect();
    let dof = est.n_used.saturating_sub(est.n_params).max(1);
    let tq = t_quantile_975(dof);
    let ci95 = (0..nt)
        .map(|i| [est.theta[i] - tq * stderr[i], est.theta[i] + tq * stderr[i]])
        .collect();
    let correlation: Vec<Vec<f64>> = (0..nt)
        .map(|i| {
            (0..nt)
                .map(|j| {
                    if i == j {
                        1.0
                    } else if stderr[i] > 0.0 && stderr[j] > 0.0 {
                        (est.cov[(i, j)] / (stderr[i] * stderr[j])).clamp(-1.0, 1.0)
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let iu = est.terms.iter().position(|t| t.is_input()).unwrap_or(0);
    let thu = est.theta[iu];
    let mut inverse_form = vec![InverseCoefficient {
        name: "vdot".into(),
        value: 1.0 / thu,
        stderr: stderr[iu] / (thu * thu),
    }];
    for i in 0..nt {
        if i == iu {
            continue;
        }
        // c = −θ_i/θ_u: ∇c = (−1/θ_u at i, θ_i/θ_u² at u).
        let (gi, gu) = (-1.0 / thu, est.theta[i] / (thu * thu));
        let var = gi * gi * est.cov[(i, i)]
            + gu * gu * est.cov[(iu, iu)]
            + 2.0 * gi * gu * est.cov[(i, iu)];
        inverse_form.push(InverseCoefficient {
            name: est.terms[i].name().into(),
            value: -est.theta[i] / thu,
            stderr: var.max(0.0).sqrt(),
        });
    }
    let n = est.n_used as f64;
    let checks = physics::check(&est.terms, &est.theta);
    let mut warnings = log.warnings.clone();
    warnings.extend(physics::warnings(&checks));
    warnings.extend(physics::correlation_warnings(&est.terms, &correlation));
    let implied = physics::implied(&est.terms, &est.theta, log.input);
    Ok(FitReport {
        terms: est.terms.clone(),
        theta: est.theta.clone(),
        stderr,
        ci95,
        correlation,
        fixed: est.fixed.clone(),
        method: spec.method,
        fit_percent: fit_percent(&data.v, &est.vhat, &data.used),
        rmse: (est.ssr / n).sqrt(),
        aic: est.aic(),
        noise_variance: est.ssr / dof as f64,
        free_parameters: est.n_params,
        iterations: est.iterations,
        status: est.status,
        dropped,
        samples_used: data.n_used,
        samples_excluded: data.len() - data.n_used,
        exclusion_rule: data.rule.clone(),
        segments: data.segments.len(),
        input_lag: est
            .lag
            .map(|(value, stderr)| ParamEstimate { value, stderr }),
        efficiency,
        simulated: est.vhat,
        inverse_form,
        warnings,
        model,
        candidates: Vec::new(),
        selection_rule: String::new(),
        physics: checks,
        implied,
    })
}
