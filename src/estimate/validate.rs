//! Validation of a fitted model on a log it was not fitted on (Ljung 1999 ch. 16).
//!
//! * **Simulated-speed fit %**: the model is simulated from the test log's measured input and
//!   slope (RK4, ZOH input, [`super::simulate`]), each run from the *measured* speed at its
//!   start (nothing is re-estimated), and fit % = 100 (1 − ‖v − v̂‖/‖v − mean v‖) over the
//!   used samples (power form: v ≥ 1 m/s, as in the fit). A model with drive-train losses
//!   ([`crate::model::PowerLosses`]) is simulated through the inverse of its battery-power
//!   model, the one the energy prediction uses (`simulate` module docs).
//! * **Energy prediction**: the inverse model and efficiency driven by the measured speed and
//!   slope ([`super::energy::log_energy`]), against ∫ P dt of the log's `power`.
//! * **Residual analysis** on e_k = v_k − v̂_k: the normalised autocorrelation
//!   r_e(τ) = Σ e_k e_{k+τ} / Σ e_k², τ = 1…M, and the input cross-correlation
//!   r_eu(τ) = Σ e_{k+τ} ũ_k / √(Σ e_k² Σ ũ_k²) (ũ = u − mean u), τ = −M…M, summed over pairs in
//!   the same simulated run. Under the hypothesis that e is white and independent of u, each
//!   is approximately N(0, 1/N), so the 95 % band is ±1.96/√N (Ljung 1999, sections 16.5–16.6).
//!   A simulation-error residual of a real vehicle is rarely white (it integrates the
//!   equation error); the test says how far from it it is.
//!
//! Failure modes: an invalid log or model is an error; a test log with fewer than 3 used
//! samples is [`Error::TooFewRows`]; a log without `power` has no energy error (`None`).

use super::energy::{log_energy, EnergyPrediction};
use super::prepare::{validate_log, Data};
use super::report::fit_percent;
use super::simulate::{simulate, Layout};
use super::spec::FitSpec;
use crate::data::Log;
use crate::model::{InputKind, Model};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Options of [`validate`].
///
/// Defaults: `maxLag` 20 samples, `derivativeWindow` 1 s (the energy metric's v̇ smoothing),
/// `minSpeedPowerForm` 1 m/s (samples below it are outside the power-form simulation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct ValidationOptions {
    /// Largest lag M of the correlation tests [samples] (1…1000).
    pub max_lag: usize,
    /// Half-width [s] of the local quadratic fit that differentiates v for the energy metric.
    pub derivative_window: f64,
    /// Power form: measured speeds below this [m/s] split the simulation into runs.
    pub min_speed_power_form: f64,
}

impl Default for ValidationOptions {
    fn default() -> Self {
        ValidationOptions {
            max_lag: 20,
            derivative_window: 1.0,
            min_speed_power_form: crate::model::POWER_INPUT_MIN_SPEED,
        }
    }
}

/// A correlation test: values per lag and the 95 % band of the whiteness hypothesis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct CorrelationTest {
    /// Lags τ [samples].
    pub lags: Vec<i64>,
    /// Normalised correlation at each lag.
    pub values: Vec<f64>,
    /// Half-width of the 95 % band, 1.96/√N.
    pub band: f64,
    /// Lags whose |value| exceeds the band.
    pub outside: usize,
    /// Largest |value|.
    pub max_abs: f64,
    /// Whether at most 5 % of the lags are outside the band.
    pub passes: bool,
}

/// The validation of one model on one log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ValidationReport {
    /// Simulated-speed fit % on the used samples.
    pub fit_percent: f64,
    /// RMS of v − v̂ on the used samples [m/s].
    pub rmse: f64,
    /// Samples in the fit % and correlations.
    pub samples_used: usize,
    /// Simulated runs.
    pub segments: usize,
    /// Battery-energy prediction over the whole trip.
    pub energy: EnergyPrediction,
    /// Residual autocorrelation, τ = 1…M.
    pub residual_autocorrelation: CorrelationTest,
    /// Input–residual cross-correlation, τ = −M…M.
    pub input_cross_correlation: CorrelationTest,
    /// The simulated speed at every sample [m/s] (measured v outside the runs).
    pub simulated: Vec<f64>,
    /// The test log's reader warnings.
    pub warnings: Vec<String>,
}

fn corr_test(lags: Vec<i64>, values: Vec<f64>, n: usize) -> CorrelationTest {
    let band = 1.96 / (n.max(1) as f64).sqrt();
    let outside = values.iter().filter(|r| r.abs() > band).count();
    let max_abs = values.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    let passes = (outside as f64) <= 0.05 * values.len() as f64;
    CorrelationTest {
        lags,
        values,
        band,
        outside,
        max_abs,
        passes,
    }
}

/// Validates `model` on `log` (see the module docs).
///
/// Errors: [`validate_log`]'s; an invalid model ([`Error::InvalidModel`]); a model whose input
/// kind differs from the log's ([`Error::InvalidOption`] on `input`); `maxLag` outside 1…1000 or
/// a non-positive window ([`Error::InvalidOption`]); fewer than 3 used samples.
pub fn validate(model: &Model, log: &Log, opts: &ValidationOptions) -> Result<ValidationReport> {
    validate_log(log)?;
    model.validate()?;
    let same_kind = matches!(
        (model.input, log.input),
        (InputKind::Force, InputKind::Force)
            | (InputKind::Power, InputKind::Power)
            | (InputKind::Torque { .. }, InputKind::Torque { .. })
    );
    if !same_kind {
        return Err(Error::option(
            "input",
            format!(
                "the model's input is {:?} but the log's is {:?}",
                model.input, log.input
            ),
        ));
    }
    if !(1..=1000).contains(&opts.max_lag) {
        return Err(Error::option(
            "maxLag",
            format!("must be in 1…1000, got {}", opts.max_lag),
        ));
    }
    let power_form = model.terms.iter().any(|t| t.needs_min_speed());
    let spec = FitSpec {
        min_speed_power_form: opts.min_speed_power_form,
        ..FitSpec::default()
    };
    let data = Data::new(log, power_form, &spec)?;
    if data.n_used < 3 {
        return Err(Error::TooFewRows {
            what: "validation log (used samples)".into(),
            rows: data.n_used,
            needed: 3,
        });
    }
    let lay = Layout {
        terms: model.terms.clone(),
        theta: model.theta.clone(),
        free: vec![],
        lag: model.input_lag,
        lag_free: false,
        losses: model.losses,
    };
    let p: Vec<f64> = data.segments.iter().map(|&(s, _)| data.v[s]).collect();
    let sim = simulate(&data, &lay, &p, false);
    let fp = fit_percent(&data.v, &sim.vhat, &data.used);
    let e: Vec<f64> = (0..data.len()).map(|k| data.v[k] - sim.vhat[k]).collect();
    let n = data.n_used;
    let see: f64 = (0..data.len())
        .filter(|&k| data.used[k])
        .map(|k| e[k] * e[k])
        .sum();
    let rmse = (see / n as f64).sqrt();
    // Correlations within runs.
    let m = opts.max_lag.min(n.saturating_sub(2)).max(1);
    let umean = (0..data.len())
        .filter(|&k| data.used[k])
        .map(|k| data.u[k])
        .sum::<f64>()
        / n as f64;
    let ut: Vec<f64> = data.u.iter().map(|u| u - umean).collect();
    let suu: f64 = (0..data.len())
        .filter(|&k| data.used[k])
        .map(|k| ut[k] * ut[k])
        .sum();
    // Run index per sample: a pair (k, k + τ) counts only within one run.
    let mut seg_of = vec![usize::MAX; data.len()];
    for (si, &(s0, s1)) in data.segments.iter().enumerate() {
        for s in seg_of.iter_mut().take(s1).skip(s0) {
            *s = si;
        }
    }
    let same_run = |k: usize, j: i64| -> Option<usize> {
        let kj = k as i64 + j;
        if kj < 0 || kj as usize >= data.len() {
            return None;
        }
        let kj = kj as usize;
        (seg_of[k] != usize::MAX && seg_of[k] == seg_of[kj] && data.used[kj]).then_some(kj)
    };
    let mut auto_l = Vec::new();
    let mut auto_v = Vec::new();
    for tau in 1..=m as i64 {
        let mut s = 0.0;
        for k in 0..data.len() {
            if data.used[k] {
                if let Some(j) = same_run(k, tau) {
                    s += e[k] * e[j];
                }
            }
        }
        auto_l.push(tau);
        auto_v.push(if see > 0.0 { s / see } else { 0.0 });
    }
    let mut cross_l = Vec::new();
    let mut cross_v = Vec::new();
    let den = (see * suu).sqrt();
    for tau in -(m as i64)..=m as i64 {
        let mut s = 0.0;
        for k in 0..data.len() {
            if data.used[k] {
                if let Some(j) = same_run(k, tau) {
                    s += e[j] * ut[k];
                }
            }
        }
        cross_l.push(tau);
        cross_v.push(if den > 0.0 { s / den } else { 0.0 });
    }
    let energy = log_energy(model, log, opts.derivative_window)?;
    Ok(ValidationReport {
        fit_percent: fp,
        rmse,
        samples_used: n,
        segments: data.segments.len(),
        energy,
        residual_autocorrelation: corr_test(auto_l, auto_v, n),
        input_cross_correlation: corr_test(cross_l, cross_v, n),
        simulated: sim.vhat,
        warnings: log.warnings.clone(),
    })
}
