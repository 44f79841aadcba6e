//! The same vehicle with a payload: the mass implied by θ, and θ for a heavier vehicle.
//!
//! In the acceleration form v̇ = Σ θ_i φ_i every force divided by the mass m enters: a
//! vehicle of mass m' = m + payload has, for the same forces, θ'_i = θ_i m/m' for the input
//! (`u`, `u/v`, `u+/v`, `u-/v`), the linear and quadratic drag (`v`, `v2`) and the loss power
//! (`1/v`), while the per-mass terms stay: rolling resistance g·c_r (`1`) and gravity (`alpha`,
//! `alpha2`). The ohmic loss of the EV preset is per squared acceleration budget, κ = κ_F m²,
//! so it grows by (m'/m)². Assumptions, stated in [`PayloadNote::assumption`]: the rolling
//! coefficient does not change with load, the drag area does not, and the drive train's
//! efficiency does not.
//!
//! The mass m [kg] comes from the model ([`Model::implied_mass`]) or is given:
//! * force input: m = 1/θ_u;
//! * torque input: m = 1/(θ_u R) with the torque radius R;
//! * power input (`u/v`): m/η = 1/θ_{u/v}; the efficiency η from the logged power to the wheel
//!   is not separable from m, so the implied figure is m/η (η = 1 assumed);
//! * the EV preset's split power: m = 1/√(θ⁺θ⁻) (drive and regen efficiency assumed equal,
//!   as its implied physics).

use super::{InputKind, Model, Term};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// What a payload did to a model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct PayloadNote {
    /// Payload [kg] (negative: unloaded).
    pub payload: f64,
    /// Mass [kg] of the vehicle without it.
    pub vehicle_mass: f64,
    /// (mass + payload) / mass.
    pub mass_factor: f64,
    /// Where the mass came from and what is assumed, in words.
    pub assumption: String,
}

/// (m + payload)/m for a vehicle of mass `mass` [kg]. Errors (`INVALID_OPTION` naming
/// `payload`): a non-finite payload or one that leaves no mass.
pub fn mass_factor(payload: f64, mass: f64) -> Result<f64> {
    if !payload.is_finite() {
        return Err(Error::option(
            "payload",
            format!("must be a finite mass [kg], got {payload}"),
        ));
    }
    if !(mass.is_finite() && mass > 0.0) || mass + payload <= 0.0 {
        return Err(Error::option(
            "payload",
            format!("{payload} kg on a vehicle of {mass} kg leaves no mass"),
        ));
    }
    Ok((mass + payload) / mass)
}

impl Model {
    /// The vehicle mass implied by θ and where it comes from (module doc); `None` without a
    /// positive input coefficient.
    pub fn implied_mass(&self) -> Option<(f64, String)> {
        let c = |t| self.coefficient(t);
        if self.is_split_power() {
            let (p, n) = self.split_coefficients();
            return (p > 0.0 && n > 0.0).then(|| {
                (
                    1.0 / (p * n).sqrt(),
                    "m = 1/√(θ⁺θ⁻) (EV preset: drive and regen efficiency assumed equal)".into(),
                )
            });
        }
        let thu = c(Term::U).or_else(|| c(Term::UOverV))?;
        if !(thu > 0.0 && thu.is_finite()) {
            return None;
        }
        Some(match self.input {
            InputKind::Force => (1.0 / thu, "m = 1/θ_u (force input)".into()),
            InputKind::Torque { radius } => (
                1.0 / (thu * radius),
                format!("m = 1/(θ_u R) with the torque radius R = {radius} m"),
            ),
            InputKind::Power => (
                1.0 / thu,
                "m/η = 1/θ_u (power input: the drive efficiency η is not separable; η = 1 \
                 assumed, so a payload's effect is overstated by the factor 1/η)"
                    .into(),
            ),
        })
    }

    /// The model of the same vehicle with its mass multiplied by `factor` (> 0; module doc).
    pub fn with_mass_factor(&self, factor: f64) -> Model {
        let mut m = self.clone();
        for (t, th) in m.terms.iter().zip(m.theta.iter_mut()) {
            if !matches!(t, Term::One | Term::Alpha | Term::Alpha2) {
                *th /= factor;
            }
        }
        if let Some(l) = m.losses.as_mut() {
            l.ohmic *= factor * factor;
        }
        m
    }

    /// The model carrying `payload` kg more (module doc), with the vehicle's mass `mass` [kg]
    /// or, when `None`, the mass implied by θ.
    ///
    /// Errors (`INVALID_OPTION`): a non-finite payload, a mass that is not finite and > 0, a
    /// total mass ≤ 0, or no mass given for a model that implies none.
    pub fn with_payload(&self, payload: f64, mass: Option<f64>) -> Result<(Model, PayloadNote)> {
        let (m, how) = match mass {
            Some(m) if m.is_finite() && m > 0.0 => (m, format!("vehicle mass given: {m} kg")),
            Some(m) => {
                return Err(Error::option(
                    "vehicleMass",
                    format!("must be a finite mass > 0 kg, got {m}"),
                ))
            }
            None => self.implied_mass().ok_or_else(|| {
                Error::option(
                    "vehicleMass",
                    "the model implies no mass (no positive input coefficient): give vehicleMass",
                )
            })?,
        };
        let factor = mass_factor(payload, m)?;
        let note = PayloadNote {
            payload,
            vehicle_mass: m,
            mass_factor: factor,
            assumption: format!(
                "{how}; the input, drag and loss-power coefficients scale by m/(m + payload), \
                 rolling resistance and gravity per mass stay, the efficiency does not change"
            ),
        };
        Ok((self.with_mass_factor(factor), note))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_force_model_with_a_payload_is_the_heavier_vehicle() {
        // 1000 kg, c_r 0.01, ρ A c_d / 2 = 0.4 kg/m; then 500 kg more
        let (m, g) = (1000.0, 9.81);
        let model = |mass: f64| {
            Model::new(
                vec![Term::U, Term::One, Term::V2, Term::Alpha],
                vec![1.0 / mass, -g * 0.01, -0.4 / mass, -g],
                InputKind::Force,
            )
            .unwrap()
        };
        let (heavy, note) = model(m).with_payload(500.0, None).unwrap();
        assert!((note.vehicle_mass - m).abs() < 1e-9 && (note.mass_factor - 1.5).abs() < 1e-12);
        let truth = model(1500.0);
        for (a, b) in heavy.theta.iter().zip(&truth.theta) {
            assert!((a - b).abs() < 1e-15 * b.abs().max(1.0), "{a} vs {b}");
        }
        assert!(model(m).with_payload(-1000.0, None).is_err());
        assert!(model(m).with_payload(f64::NAN, None).is_err());
        assert!(model(m).with_payload(10.0, Some(0.0)).is_err());
    }
}
