//! Cross-validation over a set of logs (the real BEV logs of `data/logs/`): fit the EV preset on each log, validate on
//! every log (the diagonal is the training fit itself, simulated from measured initial speeds).
//!
//! For each pair (train i, test j) the table holds the simulated-speed fit % and the battery
//! energy prediction error 100 (Ê − E)/|E| of [`super::validate`]. The energy prediction
//! differentiates the test log's speed with the training fit's window
//! ([`super::EvFit::derivative_window`], so model and prediction see v̇ at the same bandwidth);
//! `opts.derivativeWindow` is not used. Nothing of the test log but its speed, slope and
//! (for the error) its measured power enters. A training log whose fit
//! fails is reported with its error message and no cells; a test that fails (e.g. a test log
//! without `power`) has `error` set in its cell. Nothing here panics on bad logs: the error is
//! data in the table, and the caller decides.

use super::ev_preset::{fit_ev, EvPhysics, EvPresetOptions};
use super::validate::{validate, ValidationOptions};
use super::FitStatus;
use crate::data::Log;
use crate::{Error, ErrorCode, Result};
use serde::{Deserialize, Serialize};

/// A log with a name for the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct NamedLog {
    /// Name shown in the table.
    pub name: String,
    /// The log (battery-power input, with `power`).
    pub log: Log,
}

/// One (train, test) cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct CrossValidationCell {
    /// Training log name.
    pub train: String,
    /// Test log name.
    pub test: String,
    /// Simulated-speed fit % on the test log.
    pub fit_percent: Option<f64>,
    /// Energy prediction error [%].
    pub energy_error_percent: Option<f64>,
    /// Predicted battery energy [kWh].
    pub predicted_kwh: Option<f64>,
    /// Measured battery energy [kWh].
    pub measured_kwh: Option<f64>,
    /// Whether the residuals pass the whiteness test.
    pub residuals_white: Option<bool>,
    /// Why the validation failed, if it did.
    pub error: Option<String>,
    /// The code of that error.
    pub error_code: Option<ErrorCode>,
}

/// The fit on one training log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct TrainingFit {
    /// Training log name.
    pub name: String,
    /// Fit % of the PEM fit on its own log.
    pub fit_percent: Option<f64>,
    /// How the fit ended.
    pub status: Option<FitStatus>,
    /// Implied physical quantities.
    pub physics: Option<EvPhysics>,
    /// Half-width [s] of the v̇ window of the fit and of its energy predictions.
    pub derivative_window: Option<f64>,
    /// Why the fit failed, if it did.
    pub error: Option<String>,
    /// The code of that error.
    pub error_code: Option<ErrorCode>,
}

/// The cross-validation table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct CrossValidation {
    /// Log names, in the given order.
    pub names: Vec<String>,
    /// One entry per training log.
    pub fits: Vec<TrainingFit>,
    /// Cells, train-major (train 0 on tests 0…n−1, then train 1, …).
    pub cells: Vec<CrossValidationCell>,
}

impl CrossValidation {
    /// The cell for (train, test), by name.
    pub fn cell(&self, train: &str, test: &str) -> Option<&CrossValidationCell> {
        self.cells
            .iter()
            .find(|c| c.train == train && c.test == test)
    }

    /// The table as text: one row per training log, one column per test log,
    /// "fit % / energy error %" in each cell.
    pub fn to_text(&self) -> String {
        let mut s = format!("{:<14}", "train \\ test");
        for n in &self.names {
            s.push_str(&format!(" | {n:>20}"));
        }
        s.push('\n');
        for tr in &self.names {
            s.push_str(&format!("{tr:<14}"));
            for te in &self.names {
                let txt = match self.cell(tr, te) {
                    Some(CrossValidationCell {
                        fit_percent: Some(f),
                        energy_error_percent: Some(e),
                        ..
                    }) => format!("{f:6.1} % / {e:+6.2} %"),
                    Some(c) if c.error.is_some() => "error".into(),
                    _ => "-".into(),
                };
                s.push_str(&format!(" | {txt:>20}"));
            }
            s.push('\n');
        }
        s
    }
}

/// Fits the EV preset on each log and validates it on every log.
///
/// Errors: fewer than 2 logs ([`Error::TooFewRows`]) or repeated names
/// ([`Error::InvalidOption`]); invalid `preset` options ([`Error::InvalidOption`]). Failures of
/// single fits or validations are data in the table.
pub fn cross_validate(
    logs: &[NamedLog],
    preset: &EvPresetOptions,
    opts: &ValidationOptions,
) -> Result<CrossValidation> {
    if logs.len() < 2 {
        return Err(Error::TooFewRows {
            what: "cross-validation logs".into(),
            rows: logs.len(),
            needed: 2,
        });
    }
    for (i, l) in logs.iter().enumerate() {
        if logs[..i].iter().any(|m| m.name == l.name) {
            return Err(Error::option(
                format!("logs[{i}].name"),
                format!("`{}` is used twice", l.name),
            ));
        }
    }
    preset.check()?;
    let mut fits = Vec::new();
    let mut cells = Vec::new();
    for tr in logs {
        let f = match fit_ev(&tr.log, preset) {
            Ok(f) => f,
            Err(e) => {
                fits.push(TrainingFit {
                    name: tr.name.clone(),
                    fit_percent: None,
                    status: None,
                    physics: None,
                    derivative_window: None,
                    error: Some(e.to_string()),
                    error_code: Some(e.kind()),
                });
                continue;
            }
        };
        let vopts = ValidationOptions {
            derivative_window: f.derivative_window,
            ..opts.clone()
        };
        for te in logs {
            let cell = match validate(&f.model, &te.log, &vopts) {
                Ok(r) => CrossValidationCell {
                    train: tr.name.clone(),
                    test: te.name.clone(),
                    fit_percent: Some(r.fit_percent),
                    energy_error_percent: r.energy.error_percent,
                    predicted_kwh: Some(r.energy.predicted_kwh),
                    measured_kwh: r.energy.measured_kwh,
                    residuals_white: Some(r.residual_autocorrelation.passes),
                    error: None,
                    error_code: None,
                },
                Err(e) => CrossValidationCell {
                    train: tr.name.clone(),
                    test: te.name.clone(),
                    fit_percent: None,
                    energy_error_percent: None,
                    predicted_kwh: None,
                    measured_kwh: None,
                    residuals_white: None,
                    error: Some(e.to_string()),
                    error_code: Some(e.kind()),
                },
            };
            cells.push(cell);
        }
        fits.push(TrainingFit {
            name: tr.name.clone(),
            fit_percent: Some(f.report.fit_percent),
            status: Some(f.report.status),
            physics: Some(f.physics),
            derivative_window: Some(f.derivative_window),
            error: None,
            error_code: None,
        });
    }
    Ok(CrossValidation {
        names: logs.iter().map(|l| l.name.clone()).collect(),
        fits,
        cells,
    })
}
