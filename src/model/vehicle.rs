//! The fitted (or known) longitudinal model: forward dynamics, inverse π, power.

use super::{Efficiency, PowerLosses, Term};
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
    /// Drive-train losses of the energy model ([`PowerLosses`]); only with the split power
    /// input. Absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub losses: Option<PowerLosses>,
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
            losses: None,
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
        let has_pos = self.terms.contains(&Term::UPosOverV);
        let has_neg = self.terms.contains(&Term::UNegOverV);
        if has_pos || has_neg {
            if !(has_pos && has_neg && inputs.len() == 2) {
                return bad(
                    "the split power input needs both `u+/v` and `u-/v` and no other input term"
                        .into(),
                );
            }
            let (p, n) = self.split_coefficients();
            if !(p > 0.0 && n > 0.0) {
                return bad(format!(
                    "the split power input needs θ(u+/v) > 0 and θ(u-/v) > 0 (got {p}, {n}): \
                     otherwise the model cannot be inverted"
                ));
            }
        } else if inputs.len() != 1 {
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
        if let Some(l) = self.losses {
            if !self.is_split_power() {
                return bad(
                    "drive-train `losses` belong to the split power input (`u+/v`, `u-/v`)".into(),
                );
            }
            for (name, x) in [("regenFadeSpeed", l.regen_fade_speed), ("ohmic", l.ohmic)] {
                if !(x.is_finite() && x >= 0.0) {
                    return bad(format!("losses.{name} must be finite and ≥ 0, got {x}"));
                }
            }
        }
        let e = self.efficiency;
        if !(e.drive.is_finite() && e.regen.is_finite() && e.drive > 0.0 && e.regen >= 0.0) {
            return bad(format!(
                "efficiency.drive must be > 0 and efficiency.regen ≥ 0 (0: no regeneration), \
                 got {} and {}",
                e.drive, e.regen
            ));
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

    /// Whether the input is the split power input `u+/v`, `u-/v` of the EV preset.
    #[inline]
    pub fn is_split_power(&self) -> bool {
        self.terms.contains(&Term::UPosOverV)
    }

    /// (θ⁺, θ⁻): the coefficients of `u+/v` and `u-/v` (0 when absent).
    pub fn split_coefficients(&self) -> (f64, f64) {
        (
            self.coefficient(Term::UPosOverV).unwrap_or(0.0),
            self.coefficient(Term::UNegOverV).unwrap_or(0.0),
        )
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

    /// Speed at which the power regressors (and `1/v`) are evaluated:
    /// max(v, [`POWER_INPUT_MIN_SPEED`]) when the model has a term singular at standstill
    /// (`u/v`, `u+/v`, `u-/v`, `1/v`), else v.
    #[inline]
    pub fn effective_speed(&self, v: f64) -> f64 {
        if self.input_term() == Term::UOverV || self.terms.iter().any(|t| t.needs_min_speed()) {
            v.max(POWER_INPUT_MIN_SPEED)
        } else {
            v
        }
    }

    /// Acceleration not caused by the input: Σ_{i ∉ input} θ_i φ_i(v, α) [m/s²]
    /// (`1/v` at the effective speed).
    #[inline]
    pub fn resistance_accel(&self, v: f64, alpha: f64) -> f64 {
        let mut a = 0.0;
        for (t, th) in self.terms.iter().zip(&self.theta) {
            if *t == Term::InvV {
                a += th / v.max(POWER_INPUT_MIN_SPEED);
            } else if !t.is_input() {
                a += th * t.eval(0.0, v, alpha);
            }
        }
        a
    }

    /// Forward model v̇ = f(u, v, α) [m/s²]. Split power input:
    /// v̇ = resistance + (θ⁺ u⁺ + θ⁻ u⁻)/v_eff.
    #[inline]
    pub fn accel(&self, u: f64, v: f64, alpha: f64) -> f64 {
        if self.is_split_power() {
            return self.resistance_accel(v, alpha) + self.input_gain_at(u, v) * u;
        }
        self.resistance_accel(v, alpha) + self.input_gain(v) * u
    }

    /// ∂v̇/∂u at speed v: θ_u, or θ_{u/v}/v_eff for power input. For the split power input this
    /// is the traction-side gain θ⁺/v_eff (use [`Model::input_gain_at`] for the side of a given u).
    #[inline]
    pub fn input_gain(&self, v: f64) -> f64 {
        let th = self.input_coefficient();
        match self.input_term() {
            Term::UOverV | Term::UPosOverV => th / self.effective_speed(v),
            _ => th,
        }
    }

    /// ∂v̇/∂u at input u and speed v: [`Model::input_gain`], except for the split power input,
    /// where it is θ⁺/v_eff for u ≥ 0 and θ⁻/v_eff for u < 0.
    #[inline]
    pub fn input_gain_at(&self, u: f64, v: f64) -> f64 {
        if self.is_split_power() {
            let (p, n) = self.split_coefficients();
            (if u >= 0.0 { p } else { n }) / self.effective_speed(v)
        } else {
            self.input_gain(v)
        }
    }

    /// ∂v̇/∂v at (u, v, α) (the linearisation a(v) of paper section 5.3).
    pub fn accel_dv(&self, u: f64, v: f64, alpha: f64) -> f64 {
        let mut a = 0.0;
        for (t, th) in self.terms.iter().zip(&self.theta) {
            a += th
                * match t {
                    t if t.needs_min_speed() && v < POWER_INPUT_MIN_SPEED => 0.0,
                    _ => t.d_dv(u, v, alpha),
                };
        }
        a
    }

    /// Inverse model π (paper eq. uBalance): the input u that gives acceleration v̇ at (v, α).
    ///
    /// Split power input: with R = v̇ − resistance(v, α), u = R v_eff/θ⁺ when R ≥ 0 (traction)
    /// and R v_eff/θ⁻ when R < 0 (regeneration); both θ > 0, so the inverse is unique and
    /// continuous (u = 0 at R = 0).
    #[inline]
    pub fn inverse(&self, v: f64, vdot: f64, alpha: f64) -> f64 {
        if self.is_split_power() {
            let r = vdot - self.resistance_accel(v, alpha);
            let (p, n) = self.split_coefficients();
            let ve = self.effective_speed(v);
            return if r >= 0.0 { r * ve / p } else { r * ve / n };
        }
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

    #[test]
    fn losses_are_optional_in_json() {
        let json = r#"{"terms":["u+/v","u-/v","1/v","1"],"theta":[5e-4,6e-4,-0.2,-0.1],
            "input":{"kind":"power"}}"#;
        let mut m: Model = serde_json::from_str(json).unwrap();
        assert_eq!(m.losses, None);
        assert!(!serde_json::to_string(&m).unwrap().contains("losses"));
        m.losses = Some(PowerLosses {
            regen_fade_speed: 6.0,
            ohmic: 900.0,
        });
        let s = serde_json::to_string(&m).unwrap();
        assert!(
            s.contains(r#""losses":{"regenFadeSpeed":6.0,"ohmic":900.0}"#),
            "{s}"
        );
        assert_eq!(serde_json::from_str::<Model>(&s).unwrap(), m);
        // Losses need the split power input.
        let mut t = truck();
        t.losses = m.losses;
        assert!(t.validate().is_err());
    }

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
    fn split_power_model_inverts_on_both_sides() {
        // η_d = 0.9, η_r = 0.8, m_eq = 1900 kg, P_aux = 600 W.
        let m = Model::new(
            [&Term::EV[..], &[Term::One, Term::V2]].concat(),
            vec![
                0.9 / 1900.0,
                1.0 / (0.8 * 1900.0),
                -600.0 * 0.9 / 1900.0,
                -0.1,
                -2e-4,
            ],
            InputKind::Power,
        )
        .unwrap();
        for &(v, a) in &[(12.0, 1.0), (12.0, -1.0), (0.0, 0.0), (30.0, -0.05)] {
            let u = m.inverse(v, a, 0.0);
            assert!((m.accel(u, v, 0.0) - a).abs() < 1e-12, "{v} {a} {u}");
        }
        // Hard braking regenerates (u < 0), cruising draws power.
        assert!(m.inverse(12.0, -1.0, 0.0) < 0.0);
        assert!(m.inverse(20.0, 0.0, 0.0) > 0.0);
        // Standstill is finite.
        assert!(m.accel(5000.0, 0.0, 0.0).is_finite());
        let h = 1e-6;
        let fd = (m.accel(-3000.0, 10.0 + h, 0.0) - m.accel(-3000.0, 10.0 - h, 0.0)) / (2.0 * h);
        assert!((fd - m.accel_dv(-3000.0, 10.0, 0.0)).abs() < 1e-7);
        // Only one side, or a non-positive side, is rejected.
        assert!(Model::new(vec![Term::UPosOverV], vec![1e-3], InputKind::Power).is_err());
        assert!(Model::new(
            vec![Term::UPosOverV, Term::UNegOverV],
            vec![1e-3, -1e-3],
            InputKind::Power
        )
        .is_err());
        assert!(Model::new(
            vec![Term::UPosOverV, Term::UNegOverV, Term::UOverV],
            vec![1e-3, 1e-3, 1e-3],
            InputKind::Power
        )
        .is_err());
    }

    #[test]
    fn invalid_models_are_rejected() {
        assert!(Model::new(vec![Term::One], vec![1.0], InputKind::Force).is_err());
        assert!(Model::new(vec![Term::U, Term::U], vec![1.0, 1.0], InputKind::Force).is_err());
        assert!(Model::new(vec![Term::U], vec![f64::NAN], InputKind::Force).is_err());
        assert!(Model::new(vec![Term::U], vec![0.0], InputKind::Force).is_err());
    }
}
