//! A driving log in SI units.

use crate::model::InputKind;
use serde::{Deserialize, Serialize};

/// A driving log: samples (t_k, v_k, u_k[, α_k][, P_k]) in SI units, time strictly increasing
/// (sampling may be irregular).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Log {
    /// Time [s], strictly increasing.
    pub t: Vec<f64>,
    /// Speed [m/s], ≥ 0.
    pub v: Vec<f64>,
    /// Input (force [N], torque [N·m] or power [W], see `input`).
    pub u: Vec<f64>,
    /// Road slope [rad], positive uphill; `None` when the log has none (flat assumed).
    #[serde(default)]
    pub alpha: Option<Vec<f64>>,
    /// Measured (battery) power [W], for the efficiency fit.
    #[serde(default)]
    pub power: Option<Vec<f64>>,
    /// What u is.
    pub input: InputKind,
    /// Things the reader repaired or noticed (clipped negative speeds, merged rows, …).
    #[serde(default)]
    pub warnings: Vec<String>,
}

impl Log {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the log has no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Slope at sample k (0 when the log has none).
    #[inline]
    pub fn alpha_at(&self, k: usize) -> f64 {
        self.alpha.as_ref().map_or(0.0, |a| a[k])
    }
}
