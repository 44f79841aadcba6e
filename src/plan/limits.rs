//! Limits on the planned motion (paper section 6.2: `|v̇| ≤ v̇_lim`, `|u| ≤ u_lim`, plus an
//! optional mechanical power window).

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Acceleration, input and power limits of a plan.
///
/// Constraints (SI units, u in the unit of the model's input):
///
/// ```text
/// |v̇_k| ≤ accelMax                      [m/s²]   (required, > 0)
/// inputMin ≤ u_k ≤ inputMax             [N, N·m or W]  (each optional)
/// powerMin ≤ P_mech(u_k, v_k) ≤ powerMax [W]      (each optional; P_mech < 0 is regeneration)
/// ```
///
/// Defaults: `accelMax = 1 m/s²`, all other limits absent. Failure modes: a non-finite value,
/// `accelMax ≤ 0`, a minimum not below its maximum, `inputMin`/`powerMin` > 0 or
/// `inputMax`/`powerMax` < 0 (standing still, u = P = 0, must be allowed) give
/// [`Error::InvalidOption`] naming the field (`limits.accelMax`, …).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct Limits {
    /// Largest |acceleration| [m/s²], > 0. Default 1.
    pub accel_max: f64,
    /// Least input u (e.g. −4000 N·m). Default none.
    pub input_min: Option<f64>,
    /// Largest input u (e.g. 4000 N·m). Default none.
    pub input_max: Option<f64>,
    /// Least mechanical power [W] (e.g. −50 000). Default none.
    pub power_min: Option<f64>,
    /// Largest mechanical power [W] (e.g. 75 000). Default none.
    pub power_max: Option<f64>,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            accel_max: 1.0,
            input_min: None,
            input_max: None,
            power_min: None,
            power_max: None,
        }
    }
}

impl Limits {
    /// Symmetric acceleration and input limits: |v̇| ≤ `accel_max`, |u| ≤ `input_max`.
    pub fn symmetric(accel_max: f64, input_max: f64) -> Limits {
        Limits {
            accel_max,
            input_min: Some(-input_max),
            input_max: Some(input_max),
            ..Limits::default()
        }
    }

    /// Checks the rules in the type's documentation.
    pub fn validate(&self) -> Result<()> {
        if !(self.accel_max.is_finite() && self.accel_max > 0.0) {
            return Err(Error::option(
                "limits.accelMax",
                format!("must be a finite number > 0 m/s², got {}", self.accel_max),
            ));
        }
        let pairs = [
            (
                "limits.inputMin",
                "limits.inputMax",
                self.input_min,
                self.input_max,
            ),
            (
                "limits.powerMin",
                "limits.powerMax",
                self.power_min,
                self.power_max,
            ),
        ];
        for (nlo, nhi, lo, hi) in pairs {
            if let Some(l) = lo {
                if !(l.is_finite() && l <= 0.0) {
                    return Err(Error::option(
                        nlo,
                        format!("must be finite and ≤ 0, got {l}"),
                    ));
                }
            }
            if let Some(h) = hi {
                if !(h.is_finite() && h >= 0.0) {
                    return Err(Error::option(
                        nhi,
                        format!("must be finite and ≥ 0, got {h}"),
                    ));
                }
            }
            if let (Some(l), Some(h)) = (lo, hi) {
                if l >= h {
                    return Err(Error::option(
                        nlo,
                        format!("must be below {nhi} ({l} ≥ {h})"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Scale of the input used to normalise input constraints and the efficiency smoothing:
    /// max(|inputMin|, |inputMax|), or `None` without input limits.
    #[cfg(not(target_arch = "wasm32"))]
    pub(crate) fn input_scale(&self) -> Option<f64> {
        let s = self
            .input_min
            .unwrap_or(0.0)
            .abs()
            .max(self.input_max.unwrap_or(0.0).abs());
        (s > 0.0).then_some(s)
    }

    /// Scale of the power window, as [`Limits::input_scale`].
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))] // the temporal SQP's (not in wasm)
    pub(crate) fn power_scale(&self) -> Option<f64> {
        let s = self
            .power_min
            .unwrap_or(0.0)
            .abs()
            .max(self.power_max.unwrap_or(0.0).abs());
        (s > 0.0).then_some(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_limits_name_the_field() {
        let bad = |l: Limits, f: &str| match l.validate() {
            Err(Error::InvalidOption { field, .. }) => assert_eq!(field, f),
            other => panic!("{other:?}"),
        };
        bad(
            Limits {
                accel_max: 0.0,
                ..Limits::default()
            },
            "limits.accelMax",
        );
        bad(
            Limits {
                accel_max: f64::NAN,
                ..Limits::default()
            },
            "limits.accelMax",
        );
        bad(
            Limits {
                input_min: Some(1.0),
                ..Limits::default()
            },
            "limits.inputMin",
        );
        bad(
            Limits {
                power_max: Some(-1.0),
                ..Limits::default()
            },
            "limits.powerMax",
        );
        assert!(Limits::symmetric(0.8, 4000.0).validate().is_ok());
    }
}
