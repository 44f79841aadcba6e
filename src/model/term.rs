//! Regressors φ_i(u, v, α) of the model v̇ = Σ θ_i φ_i.

use serde::{Deserialize, Serialize};

/// One regressor of v̇ = Σ θ_i φ_i(u, v, α).
///
/// Serialised as the strings `"u"`, `"u/v"`, `"1"`, `"v"`, `"v2"`, `"alpha"`, `"alpha2"`, and for
/// the electric-vehicle preset (beyond the paper's eq. NLdiff: split drive/regen power) `"u+/v"`, `"u-/v"`,
/// `"1/v"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Term {
    /// φ = u (force or torque input; θ = 1/(m R) for a wheel torque).
    #[serde(rename = "u")]
    U,
    /// φ = u / v (power input; θ = 1/m). Singular at standstill: see
    /// [`crate::model::POWER_INPUT_MIN_SPEED`].
    #[serde(rename = "u/v")]
    UOverV,
    /// φ = 1 (rolling resistance, θ = −c_r g).
    #[serde(rename = "1")]
    One,
    /// φ = v (linear damping).
    #[serde(rename = "v")]
    V,
    /// φ = v² (aerodynamic drag, θ = −ρ c_d A_f / (2m)).
    #[serde(rename = "v2")]
    V2,
    /// φ = α (grade, θ ≈ −g for small angles).
    #[serde(rename = "alpha")]
    Alpha,
    /// φ = α².
    #[serde(rename = "alpha2")]
    Alpha2,
    /// φ = u⁺ / v with u⁺ = max(u, 0): battery power while discharging (traction); θ⁺ = η_d/m_eq.
    /// Used together with [`Term::UNegOverV`] (the split power input of the EV preset,
    /// [`crate::estimate::ev_preset`]); singular at standstill like `u/v`.
    #[serde(rename = "u+/v")]
    UPosOverV,
    /// φ = u⁻ / v with u⁻ = min(u, 0): battery power while charging (regeneration);
    /// θ⁻ = 1/(η_r m_eq).
    #[serde(rename = "u-/v")]
    UNegOverV,
    /// φ = 1 / v: a constant power drawn from the battery (auxiliaries), θ_aux = −P_aux η_d/m_eq.
    /// Evaluated at max(v, [`crate::model::POWER_INPUT_MIN_SPEED`]) by the model.
    #[serde(rename = "1/v")]
    InvV,
}

impl Term {
    /// All terms, in the paper's order (θ1 … θ6 of eq. NLdiff, with `u/v` after `u`).
    pub const ALL: [Term; 7] = [
        Term::U,
        Term::UOverV,
        Term::One,
        Term::V,
        Term::V2,
        Term::Alpha,
        Term::Alpha2,
    ];

    /// The extra terms of the electric-vehicle preset: `u+/v`, `u-/v`, `1/v`.
    pub const EV: [Term; 3] = [Term::UPosOverV, Term::UNegOverV, Term::InvV];

    /// The name used in files and in JS (`"u"`, `"u/v"`, `"1"`, `"v"`, `"v2"`, `"alpha"`,
    /// `"alpha2"`, `"u+/v"`, `"u-/v"`, `"1/v"`).
    pub fn name(self) -> &'static str {
        match self {
            Term::U => "u",
            Term::UOverV => "u/v",
            Term::One => "1",
            Term::V => "v",
            Term::V2 => "v2",
            Term::Alpha => "alpha",
            Term::Alpha2 => "alpha2",
            Term::UPosOverV => "u+/v",
            Term::UNegOverV => "u-/v",
            Term::InvV => "1/v",
        }
    }

    /// Parses a term name as written by [`Term::name`] (also accepts `"v^2"`, `"alpha^2"`).
    pub fn parse(s: &str) -> Option<Term> {
        Some(match s.trim() {
            "u" => Term::U,
            "u/v" => Term::UOverV,
            "1" => Term::One,
            "v" => Term::V,
            "v2" | "v^2" => Term::V2,
            "alpha" | "a" => Term::Alpha,
            "alpha2" | "alpha^2" => Term::Alpha2,
            "u+/v" => Term::UPosOverV,
            "u-/v" => Term::UNegOverV,
            "1/v" => Term::InvV,
            _ => return None,
        })
    }

    /// Whether the term carries the input u (one input term, or the pair `u+/v`, `u-/v`, makes
    /// the model invertible).
    pub fn is_input(self) -> bool {
        matches!(
            self,
            Term::U | Term::UOverV | Term::UPosOverV | Term::UNegOverV
        )
    }

    /// Whether the term is a power input divided by speed (`u/v`, `u+/v`, `u-/v`).
    pub fn is_power_input(self) -> bool {
        matches!(self, Term::UOverV | Term::UPosOverV | Term::UNegOverV)
    }

    /// Whether the term is singular at v = 0 and is evaluated at
    /// max(v, [`crate::model::POWER_INPUT_MIN_SPEED`]) (`u/v`, `u+/v`, `u-/v`, `1/v`).
    pub fn needs_min_speed(self) -> bool {
        self.is_power_input() || self == Term::InvV
    }

    /// φ(u, v, α). For `u/v` the caller must keep v away from zero (no clamping is done here).
    #[inline]
    pub fn eval(self, u: f64, v: f64, alpha: f64) -> f64 {
        match self {
            Term::U => u,
            Term::UOverV => u / v,
            Term::One => 1.0,
            Term::V => v,
            Term::V2 => v * v,
            Term::Alpha => alpha,
            Term::Alpha2 => alpha * alpha,
            Term::UPosOverV => u.max(0.0) / v,
            Term::UNegOverV => u.min(0.0) / v,
            Term::InvV => 1.0 / v,
        }
    }

    /// ∂φ/∂v at (u, v, α).
    #[inline]
    pub fn d_dv(self, u: f64, v: f64, _alpha: f64) -> f64 {
        match self {
            Term::U | Term::One | Term::Alpha | Term::Alpha2 => 0.0,
            Term::UOverV => -u / (v * v),
            Term::V => 1.0,
            Term::V2 => 2.0 * v,
            Term::UPosOverV => -u.max(0.0) / (v * v),
            Term::UNegOverV => -u.min(0.0) / (v * v),
            Term::InvV => -1.0 / (v * v),
        }
    }
}

impl std::fmt::Display for Term {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for t in Term::ALL {
            assert_eq!(Term::parse(t.name()), Some(t));
            let js = serde_json::to_string(&t).unwrap();
            assert_eq!(serde_json::from_str::<Term>(&js).unwrap(), t);
        }
        for t in Term::EV {
            assert_eq!(Term::parse(t.name()), Some(t));
            let js = serde_json::to_string(&t).unwrap();
            assert_eq!(serde_json::from_str::<Term>(&js).unwrap(), t);
        }
        assert_eq!(Term::parse("v^3"), None);
    }

    #[test]
    fn derivative_matches_finite_difference() {
        for t in Term::ALL.into_iter().chain(Term::EV) {
            let (u, v, a) = (1234.0, 7.3, 0.02);
            let h = 1e-6;
            let fd = (t.eval(u, v + h, a) - t.eval(u, v - h, a)) / (2.0 * h);
            assert!(
                (fd - t.d_dv(u, v, a)).abs() < 1e-4 * (1.0 + fd.abs()),
                "{t}"
            );
        }
        let fd = (Term::UNegOverV.eval(-500.0, 7.3 + 1e-6, 0.0)
            - Term::UNegOverV.eval(-500.0, 7.3 - 1e-6, 0.0))
            / 2e-6;
        assert!((fd - Term::UNegOverV.d_dv(-500.0, 7.3, 0.0)).abs() < 1e-4);
        assert_eq!(Term::UPosOverV.eval(-500.0, 2.0, 0.0), 0.0);
        assert_eq!(Term::UNegOverV.eval(500.0, 2.0, 0.0), 0.0);
    }
}
