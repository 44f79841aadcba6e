//! The fitted (or known) longitudinal model: forward dynamics, inverse π, power.

use super::{Efficiency, Term};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Below this speed [m/s] the power-input regressor u/v is evaluated at this speed instead
/// (v_eff = max(v, 1 m/s)), in simulation and in the inverse model, and samples below it are
/// excluded from estimation. At standstill u/v is singular: a motor cannot deliver finite power
/// at zero speed with finite force, so the force is capped at u / (1 m/s).
pub const POWER_INPUT_MIN_SPEED: f64 = 1.0;

/// What the input u of a log or model is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", tag = "kind", deny_unknown_fields)]
pub enum InputKind {
    /// Traction force at the wheel [N]; mechanical power u·v.
    Force,
    /// Torque [N·m] acting through an effective radius R [m] (force = u/R); mechanical power u·v/R.
    Torque {
        /// Effective radius R [m] (wheel radius over gear ratio).
        radius: f64,
    },
    /// Power [W] (motor or battery side); mechanical power u.
    Power,
}

impl InputKind {
    /// Mechanical power [W] for input u at speed v.
    #[inline]
    pub fn mech_power(&self, u: f64, v: f64) -> f64 {
        match *self {
            InputKind::Force => u * v,
            InputKind::Torque { radius } => u * v / radius,
            InputKind::Power => u,
        }
    }
}

/// A model v̇ = Σ θ_i φ_i(u, v, α) with efficiency, in SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Model {
    /// Regressors, in the order of `theta`.
    pub terms: Vec<Term>,
    /// Parameter values θ_i (units: [m/s² per unit of φ_i]).
    pub theta: Vec<f64>,
    /// Unit of the input u.
    pub input: InputKind,
    /// Drive/regen efficiency used for energy.
    #[serde(default)]
    pub efficiency: Efficiency,
    /// Optional first-order input lag T [s]: T u̇_m = u − u_m, and u_m drives the dynamics.
    #[serde(default)]
    pub input_lag: Option<f64>,
}

impl Model {
    /// Builds a model, checking that terms are distinct, θ has one finite value per term and
    /// exactly one input term (`u` or `u/v`) has a non-zero coefficient.
    pub fn new(terms: Vec<Term>, theta: Vec<f64>, input: InputKind) -> Result<Model> {
        let m = Model {
            terms,
            theta,
            input,
            efficiency: Efficiency::default(),
            input_lag: None,
        };
        m.validate()?;
        Ok(m)
    }

    /// Checks the invariants of [`Model::new`].
    pub fn validate(&self) -> Result<()> {
        let bad = |message: String| Err(Error::InvalidModel { message });
        if self.terms.len() != self.theta.len() {
            return bad(format!(
                "{} terms but {} parameter values",
                self.terms.len(),
                self.theta.len()
            ));
        }
        for (i, t) in self.terms.iter().enumerate() {
            if self.terms[..i].contains(t) {
                return bad(format!("term `{t}` appears twice"));
            }
        }
        if let Some(i) = self.theta.iter().position(|x| !x.is_finite()) {
            return bad(format!("θ for `{}` is not finite", self.terms[i]));
        }
        let inputs: Vec<_> = self.terms.iter().filter(|t| t.is_input()).collect();
        if inputs.len() != 1 {
            return bad(format!(
                "needs exactly one input term (`u` or `u/v`), found {}",
                inputs.len()
            ));
        }
        if self.input_coefficient() == 0.0 {
            return bad("the input coefficient is zero: the model cannot be inverted".into());
        }
        if let InputKind::Torque { radius } = self.input {
            if !(radius.is_finite() && radius > 0.0) {
                return bad(format!("torque radius must be positive, got {radius}"));
            }
        }
        if let Some(t) = self.input_lag {
            if !(t.is_finite() && t >= 0.0) {
                return bad(format!("input lag must be ≥ 0 s, got {t}"));
            }
        }
        let e = self.efficiency;
        if !(e.drive.is_finite() && e.regen.is_finite() && e.drive > 0.0 && e.regen > 0.0) {
            return bad("efficiencies must be positive".into());
        }
        Ok(())
    }

    /// θ of a term, if the model has it.
    pub fn coefficient(&self, term: Term) -> Option<f64> {
        self.terms
            .iter()
            .position(|&t| t == term)
            .map(|i| self.theta[i])
    }

    /// The input term (`u` or `u/v`).
    pub fn input_term(&self) -> Term {
        self.terms
            .iter()
            .copied()
            .find(|t| t.is_input())
            .unwrap_or(Term::U)
    }

    /// θ of the input term (0 when absent).
    pub fn input_coefficient(&self) -> f64 {
        self.coefficient(self.input_term()).unwrap_or(0.0)
    }

    /// Whether the model has a slope term.
    pub fn uses_slope(&self) -> bool {
        self.terms
            .iter()
            .any(|t| matches!(t, Term::Alpha | Term::Alpha2))
    }

    /// Speed at which the power regressor is evaluated: max(v, [`POWER_INPUT_MIN_SPEED`]).
    #[inline]
    pub fn effective_speed(&self, v: f64) -> f64 {
        if self.input_term() == Term::UOverV {
            v.max(POWER_INPUT_MIN_SPEED)
        } else {
            v
        }
    }

    /// Acceleration not caused by the input: Σ_{i ∉ input} θ_i φ_i(v, α) [m/s²].
    #[inline]
    pub fn resistance_accel(&self, v: f64, alpha: f64) -> f64 {
        let mut a = 0.0;
        for (t, th) in self.terms.iter().zip(&self.theta) {
            if !t.is_input() {
                a += th * t.eval(0.0, v, alpha);
            }
        }
        a
    }

    /// Forward model v̇ = f(u, v, α) [m/s²].
    #[inline]
    pub fn accel(&self, u: f64, v: f64, alpha: f64) -> f64 {
        self.resistance_accel(v, alpha) + self.input_gain(v) * u
    }

    /// ∂v̇/∂u at speed v: θ_u, or θ_{u/v}/v_eff for power input.
    #[inline]
    pub fn input_gain(&self, v: f64) -> f64 {
        let th = self.input_coefficient();
        match self.input_term() {
            Term::UOverV => th / self.effective_speed(v),
            _ => th,
        }
    }

    /// ∂v̇/∂v at (u, v, α) (the linearisation a(v) of paper section 5.3).
    pub fn accel_dv(&self, u: f64, v: f64, alpha: f64) -> f64 {
        let mut a = 0.0;
        for (t, th) in self.terms.iter().zip(&self.theta) {
            a += th
                * match t {
                    Term::UOverV if v < POWER_INPUT_MIN_SPEED => 0.0,
                    _ => t.d_dv(u, v, alpha),
                };
        }
        a
    }

    /// Inverse model π (paper eq. uBalance): the input u that gives acceleration v̇ at (v, α).
    #[inline]
    pub fn inverse(&self, v: f64, vdot: f64, alpha: f64) -> f64 {
        (vdot - self.resistance_accel(v, alpha)) / self.input_gain(v)
    }

    /// Mechanical power [W] for input u at speed v.
    #[inline]
    pub fn mech_power(&self, u: f64, v: f64) -> f64 {
        self.input.mech_power(u, v)
    }

    /// Battery power [W] with the exact efficiency step: η(u)·P_mech.
    #[inline]
    pub fn battery_power(&self, u: f64, v: f64) -> f64 {
        let p = self.mech_power(u, v);
        self.efficiency.exact(p) * p
    }

    /// The paper's inverse-form coefficients for a force/torque model:
    /// u = c_v̇ v̇ + Σ c_i φ_i with c_v̇ = 1/θ_u and c_i = −θ_i/θ_u, as (name, value) pairs
    /// with the v̇ coefficient named `"vdot"` first (paper section 7.1: θ1 = mR, θ2 = m g c_r R,
    /// θ3 = ½ρ c_d A_f R, θ4 = m g R for the truck).
    pub fn inverse_form(&self) -> Vec<(String, f64)> {
        let th = self.input_coefficient();
        let mut out = vec![("vdot".to_string(), 1.0 / th)];
        for (t, c) in self.terms.iter().zip(&self.theta) {
            if !t.is_input() {
                out.push((t.name().to_string(), -c / th));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truck() -> Model {
        // v̇ = u/(mR) − c_r g − ρ c_d A_f v²/(2m) − g α
        let (m, r) = (40_000.0, 0.1);
        Model::new(
            vec![Term::U, Term::One, Term::V2, Term::Alpha],
            vec![
                1.0 / (m * r),
                -0.006 * 9.81,
                -1.29 * 0.5 * 10.0 / (2.0 * m),
                -9.81,
            ],
            InputKind::Torque { radius: r },
        )
        .unwrap()
    }

    #[test]
    fn inverse_inverts_forward() {
        let m = truck();
        for &(v, a, al) in &[(10.0, 0.3, 0.01), (20.0, -0.5, -0.02), (0.0, 0.1, 0.0)] {
            let u = m.inverse(v, a, al);
            assert!((m.accel(u, v, al) - a).abs() < 1e-12);
        }
        let inv = m.inverse_form();
        assert!((inv[0].1 - 4000.0).abs() < 1e-9); // θ1 = m R
        assert!((inv[1].1 - 40_000.0 * 9.81 * 0.006 * 0.1).abs() < 1e-9);
    }

    #[test]
    fn power_model_caps_force_at_standstill() {
        let m = Model::new(
            vec![Term::UOverV, Term::One, Term::V2],
            vec![
                1.0 / 1443.0,
                -0.015 * 9.81,
                -1.2 * 0.29 * 2.38 / (2.0 * 1443.0),
            ],
            InputKind::Power,
        )
        .unwrap();
        assert!(m.accel(10_000.0, 0.0, 0.0).is_finite());
        let u = m.inverse(12.0, 1.0, 0.0);
        assert!((m.accel(u, 12.0, 0.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn invalid_models_are_rejected() {
        assert!(Model::new(vec![Term::One], vec![1.0], InputKind::Force).is_err());
        assert!(Model::new(vec![Term::U, Term::U], vec![1.0, 1.0], InputKind::Force).is_err());
        assert!(Model::new(vec![Term::U], vec![f64::NAN], InputKind::Force).is_err());
        assert!(Model::new(vec![Term::U], vec![0.0], InputKind::Force).is_err());
    }
}
