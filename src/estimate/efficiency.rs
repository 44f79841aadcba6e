//! Drive/regen efficiency θ7, θ8 from measured power (paper section 6.1, eq. efficiency).
//!
//! With the model's mechanical power P_mech,k = mech_power(u_e,k, v_k) (u_e the input that drives
//! the model: u_m when an input lag is estimated, else u; [`crate::model::InputKind::mech_power`])
//! split by sign, P⁺ = max(P_mech, 0), P⁻ = min(P_mech, 0), the measured battery power obeys the
//! linear regression
//!
//! ```text
//! P_k = θ7 P⁺_k + θ8 P⁻_k + e_k
//! ```
//!
//! whose two columns are orthogonal, so θ7 = Σ P_k P⁺_k / Σ (P⁺_k)², θ8 likewise, with
//! se(θ7) = σ̂ / √Σ(P⁺)², σ̂² = Σ e² / (N − 2). A side with fewer than [`MIN_SIDE_SAMPLES`]
//! samples (e.g. a log that never regenerates) keeps the default (1.1 or 0.9), has no standard
//! error, and `note` says so; so does a side whose estimate is not positive (a power column
//! that falls as the mechanical power rises: a wrong sign or channel).

use crate::data::Log;
use crate::model::{Efficiency, InputKind};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Fewest samples of one sign of P_mech for that side's efficiency to be estimated.
pub const MIN_SIDE_SAMPLES: usize = 10;

/// Estimated efficiency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct EfficiencyFit {
    /// θ7 (traction): battery power per mechanical power when P_mech ≥ 0.
    pub drive: f64,
    /// θ8 (regeneration): battery power per mechanical power when P_mech < 0.
    pub regen: f64,
    /// Standard error of θ7 (`None` when not estimated).
    pub drive_stderr: Option<f64>,
    /// Standard error of θ8 (`None` when not estimated).
    pub regen_stderr: Option<f64>,
    /// Samples with P_mech ≥ 0 / < 0 used.
    pub samples_drive: usize,
    /// Samples with P_mech < 0 used.
    pub samples_regen: usize,
    /// RMS of the power residual [W].
    pub rmse: f64,
    /// What was not estimated, if anything.
    pub note: Option<String>,
}

impl EfficiencyFit {
    /// As the model's [`Efficiency`].
    pub fn efficiency(&self) -> Efficiency {
        Efficiency {
            drive: self.drive,
            regen: self.regen,
        }
    }
}

/// Fits θ7, θ8 from `log.power`, using as input `ue` (or `log.u` when `None`) and only the
/// samples with `used[k]` (all when `None`).
///
/// Errors: an invalid log (see [`super::validate_log`]); no `power` column
/// ([`Error::MissingColumn`]); `ue`/`used` lengths that differ from the log's;
/// no sample with non-zero mechanical power ([`Error::NotIdentifiable`]).
pub fn fit_efficiency(
    log: &Log,
    input: InputKind,
    ue: Option<&[f64]>,
    used: Option<&[bool]>,
) -> Result<EfficiencyFit> {
    super::validate_log(log)?;
    let power = log.power.as_ref().ok_or_else(|| Error::MissingColumn {
        column: "power".into(),
        available: "t, v, u".into(),
    })?;
    let n = log.len();
    let u = ue.unwrap_or(&log.u);
    if u.len() != n || power.len() != n || used.is_some_and(|m| m.len() != n) {
        return Err(Error::option("power", "length differs from the log's"));
    }
    let (mut spp, mut sp_p, mut snn, mut sn_p) = (0.0, 0.0, 0.0, 0.0);
    let (mut np, mut nn) = (0usize, 0usize);
    let mut rows = Vec::new();
    for k in 0..n {
        if used.is_some_and(|m| !m[k]) {
            continue;
        }
        let pm = input.mech_power(u[k], log.v[k]);
        if !(pm.is_finite() && power[k].is_finite()) || pm == 0.0 {
            continue;
        }
        if pm > 0.0 {
            spp += pm * pm;
            sp_p += pm * power[k];
            np += 1;
        } else {
            snn += pm * pm;
            sn_p += pm * power[k];
            nn += 1;
        }
        rows.push((pm, power[k]));
    }
    if rows.is_empty() {
        return Err(Error::NotIdentifiable {
            message: "efficiency: the mechanical power is zero on every sample".into(),
        });
    }
    let def = Efficiency::default();
    let mut notes = Vec::new();
    let drive = if np >= MIN_SIDE_SAMPLES && spp > 0.0 {
        sp_p / spp
    } else {
        notes.push(format!(
            "drive efficiency kept at {} ({np} traction samples, need {MIN_SIDE_SAMPLES})",
            def.drive
        ));
        def.drive
    };
    let regen = if nn >= MIN_SIDE_SAMPLES && snn > 0.0 {
        sn_p / snn
    } else {
        notes.push(format!(
            "regen efficiency kept at {} ({nn} regeneration samples, need {MIN_SIDE_SAMPLES})",
            def.regen
        ));
        def.regen
    };
    // A power column that does not rise with the mechanical power (the wrong `currentSign`,
    // another channel) gives θ ≤ 0, which no model may carry (found by the fuzz target `fit`:
    // the fitted model failed its own check): keep the default and say so.
    let kept = |name: &str, est: f64, dflt: f64, notes: &mut Vec<String>| {
        if est.is_finite() && est > 0.0 {
            return (est, true);
        }
        notes.push(format!(
            "{name} efficiency estimate {est} is not positive: kept at {dflt}; check the power \
             column and its sign (currentSign)"
        ));
        (dflt, false)
    };
    let (drive, drive_fitted) = kept("drive", drive, def.drive, &mut notes);
    let (regen, regen_fitted) = kept("regen", regen, def.regen, &mut notes);
    let mut sse = 0.0;
    for &(pm, p) in &rows {
        let e = p - if pm > 0.0 { drive * pm } else { regen * pm };
        sse += e * e;
    }
    let dof = rows.len().saturating_sub(2).max(1) as f64;
    let sigma = (sse / dof).sqrt();
    Ok(EfficiencyFit {
        drive,
        regen,
        drive_stderr: (drive_fitted && np >= MIN_SIDE_SAMPLES && spp > 0.0)
            .then(|| sigma / spp.sqrt()),
        regen_stderr: (regen_fitted && nn >= MIN_SIDE_SAMPLES && snn > 0.0)
            .then(|| sigma / snn.sqrt()),
        samples_drive: np,
        samples_regen: nn,
        rmse: (sse / rows.len() as f64).sqrt(),
        note: (!notes.is_empty()).then(|| notes.join("; ")),
    })
}
