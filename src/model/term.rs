//! Regressors φ_i(u, v, α) of the model v̇ = Σ θ_i φ_i.

use serde::{Deserialize, Serialize};

/// One regressor of v̇ = Σ θ_i φ_i(u, v, α).
///
/// Serialised as the strings `"u"`, `"u/v"`, `"1"`, `"v"`, `"v2"`, `"alpha"`, `"alpha2"`.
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

    /// The name used in files and in JS (`"u"`, `"u/v"`, `"1"`, `"v"`, `"v2"`, `"alpha"`, `"alpha2"`).
    pub fn name(self) -> &'static str {
        match self {
            Term::U => "u",
            Term::UOverV => "u/v",
            Term::One => "1",
            Term::V => "v",
            Term::V2 => "v2",
            Term::Alpha => "alpha",
            Term::Alpha2 => "alpha2",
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
            _ => return None,
        })
    }

    /// Whether the term carries the input u (exactly one input term makes the model invertible).
    pub fn is_input(self) -> bool {
        matches!(self, Term::U | Term::UOverV)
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
        assert_eq!(Term::parse("v^3"), None);
    }

    #[test]
    fn derivative_matches_finite_difference() {
        for t in Term::ALL {
            let (u, v, a) = (1234.0, 7.3, 0.02);
            let h = 1e-6;
            let fd = (t.eval(u, v + h, a) - t.eval(u, v - h, a)) / (2.0 * h);
            assert!(
                (fd - t.d_dv(u, v, a)).abs() < 1e-4 * (1.0 + fd.abs()),
                "{t}"
            );
        }
    }
}
