//! The simulated vehicle: a physical plant (the truck of case A, the BMW i3 of case B, paper
//! section 7, or another with their equations) or a fitted model standing in for the user's
//! own vehicle.

mod json;
mod motion;
mod params;

pub use params::{PlantDrive, PlantParams};

use crate::model::{InputKind, Model};
use crate::Result;
use motion::Motion;
use params::check_input_limits;
use serde::{Deserialize, Serialize};

/// A fitted model used as the simulated vehicle: the user's own vehicle as far as the log
/// describes it (`{kind: "model", model, inputLimits?}`).
///
/// ```text
/// v̇ = f(u_m, v, α; θ)    (the model's forward equation, [`Model::accel`])
/// T u̇_m = u − u_m        (T = the model's `inputLag`, none: u_m = u)
/// ```
///
/// Its battery power is the model's own energy model: for the split power input of the EV
/// preset the battery power the model needs for the motion it makes
/// ([`crate::estimate::energy::battery_power_for_motion`], with its regeneration fade and ohmic
/// loss), else η(P)·P with the model's efficiency on the mechanical power of u_m. A closed
/// loop on it shows how well the controller follows a plan on the vehicle the fit describes;
/// the disturbances of [`crate::sim::Disturbance`] stand for what the fit may have missed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct ModelPlant {
    /// The model (terms, θ, input kind, input lag, efficiency, losses).
    pub model: Model,
    /// [u_min, u_max] of the input when the plant drives a drive cycle (`generateLog`), in the
    /// model's input unit; default none (unlimited). The closed loop saturates at the
    /// controller's limits either way.
    #[serde(default)]
    pub input_limits: Option<[f64; 2]>,
}

/// A truth plant: what the simulated vehicle really is.
///
/// Its JSON (and JS) shape is `{kind: "truck", mass, radius, airDensity, dragCoefficient,
/// frontalArea, gravity, rollingResistance, motorLag, inputLimits?, efficiency?}` for a
/// physical plant with a torque drive, the same without `radius` and with `kind: "car"` for a
/// power drive (`inputLimits` default: the paper's truck's or car's, `efficiency` default
/// [`crate::model::Efficiency::default`]), or `{kind: "model", model, inputLimits?}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "json::PlantJson", into = "json::PlantJson")]
pub enum TruthPlant {
    /// A physical plant (input: wheel torque [N·m] or power [W]).
    Physical(PlantParams),
    /// A fitted model as the vehicle (input: the model's).
    Model(ModelPlant),
}

/// State of a truth plant: position x [m], speed v [m/s], delivered input u_m.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PlantState {
    /// Position along the route [m].
    pub x: f64,
    /// Speed [m/s], never negative.
    pub v: f64,
    /// Input delivered by the motor (after its lag), in the unit of u.
    pub um: f64,
}

impl TruthPlant {
    /// The paper's truck (T_m = 1 s).
    pub fn truck() -> TruthPlant {
        TruthPlant::Physical(PlantParams::truck())
    }

    /// The paper's BMW i3.
    pub fn car() -> TruthPlant {
        TruthPlant::Physical(PlantParams::car())
    }

    /// Unit of the input.
    pub fn input_kind(&self) -> InputKind {
        match self {
            TruthPlant::Physical(p) => p.input_kind(),
            TruthPlant::Model(p) => p.model.input,
        }
    }

    /// Motor lag [s] (0: none).
    pub fn motor_lag(&self) -> f64 {
        match self {
            TruthPlant::Physical(p) => p.motor_lag,
            TruthPlant::Model(p) => p.model.input_lag.unwrap_or(0.0),
        }
    }

    /// Input limits [u_min, u_max] of the plant in its input unit: a physical plant's
    /// `input_limits`, a model plant's (none: unlimited).
    pub fn input_limits(&self) -> [f64; 2] {
        match self {
            TruthPlant::Physical(p) => p.input_limits,
            TruthPlant::Model(p) => p.input_limits.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]),
        }
    }

    /// The plant with the disturbances of the closed loop applied: the mass × `massFactor` and
    /// the motor lag + `extraMotorLag`. For a model plant the mass factor f divides the
    /// coefficients that are inversely proportional to mass (the input terms, `v`, `v2`, `1/v`:
    /// forces and powers per unit mass) and keeps `1`, `alpha`, `alpha2` (rolling resistance
    /// and grade per unit mass do not depend on it).
    pub fn disturbed(&self, mass_factor: f64, extra_lag: f64) -> TruthPlant {
        match self.clone() {
            TruthPlant::Physical(mut p) => {
                p.mass *= mass_factor;
                p.motor_lag += extra_lag;
                TruthPlant::Physical(p)
            }
            TruthPlant::Model(mut p) => {
                p.model = p.model.with_mass_factor(mass_factor);
                let m = &mut p.model;
                let lag = m.input_lag.unwrap_or(0.0) + extra_lag;
                m.input_lag = (lag > 0.0).then_some(lag);
                TruthPlant::Model(p)
            }
        }
    }

    /// The mass factor (m + payload)/m of carrying `payload` kg: m is a physical plant's
    /// mass, or for a model plant `vehicle_mass` or the mass its θ implies
    /// ([`crate::model::Model::with_payload`]). Errors as there (`INVALID_OPTION`).
    pub fn payload_factor(&self, payload: f64, vehicle_mass: Option<f64>) -> Result<f64> {
        match self {
            TruthPlant::Physical(p) => {
                crate::model::mass_factor(payload, vehicle_mass.unwrap_or(p.mass))
            }
            TruthPlant::Model(p) => Ok(p.model.with_payload(payload, vehicle_mass)?.1.mass_factor),
        }
    }

    /// Battery power [W] of the plant delivering u_m at speed v on slope α with acceleration
    /// `accel`: η(P)·P on the mechanical power P of u_m with the plant's efficiency for a
    /// physical plant; the model's own energy model for a model plant (see [`ModelPlant`]).
    pub fn battery_power(&self, um: f64, v: f64, alpha: f64, accel: f64) -> f64 {
        match self {
            TruthPlant::Model(p) if p.model.is_split_power() => {
                crate::estimate::energy::battery_power_for_motion(&p.model, v, accel, alpha)
            }
            TruthPlant::Model(p) => p.model.battery_power(um, v),
            TruthPlant::Physical(p) => {
                let pm = p.input_kind().mech_power(um, v);
                p.efficiency.exact(pm) * pm
            }
        }
    }

    /// Acceleration [m/s²] with delivered input u_m at speed v on slope α (before the
    /// standstill rule of [`TruthPlant::derivative`]).
    pub fn accel(&self, um: f64, v: f64, alpha: f64) -> f64 {
        Motion::of(self).raw_accel(um, v, alpha)
    }

    /// Checks the parameters ([`PlantParams::validate`] for a physical plant). A model plant:
    /// a valid model ([`Model::validate`]), a finite lag ≥ 0 and input limits finite with
    /// u_min < u_max. Errors name the field (`plant.mass`, …).
    pub fn validate(&self) -> Result<()> {
        match self {
            TruthPlant::Physical(p) => p.validate(),
            TruthPlant::Model(p) => validate_model_plant(p),
        }
    }

    /// The model the plant implies ([`PlantParams::true_model`]; a model plant's own model).
    pub fn true_model(&self) -> Model {
        match self {
            TruthPlant::Physical(p) => p.true_model(),
            TruthPlant::Model(p) => p.model.clone(),
        }
    }

    /// Time derivative of the state under command u, with slope α(x) from `slope`.
    ///
    /// At standstill (v ≤ 0) the vehicle does not roll backwards: a negative net acceleration
    /// is held at zero (brakes / static friction), so v stays ≥ 0.
    pub fn derivative(&self, s: &PlantState, u: f64, slope: &dyn Fn(f64) -> f64) -> PlantState {
        Motion::of(self).derivative(s, u, slope)
    }

    /// One classic RK4 step of length dt [s] with u held constant (zero-order hold).
    /// Speed is clipped at zero afterwards; with no lag, `um` is set to u.
    pub fn rk4_step(
        &self,
        s: &PlantState,
        u: f64,
        dt: f64,
        slope: &dyn Fn(f64) -> f64,
    ) -> PlantState {
        Motion::of(self).rk4_step(s, u, dt, slope)
    }

    /// Integrates over `h` [s] with u held, in `substeps` RK4 steps.
    pub fn advance(
        &self,
        s: &PlantState,
        u: f64,
        h: f64,
        substeps: usize,
        slope: &dyn Fn(f64) -> f64,
    ) -> PlantState {
        let motion = Motion::of(self);
        let n = substeps.max(1);
        let dt = h / n as f64;
        let mut st = *s;
        for _ in 0..n {
            st = motion.rk4_step(&st, u, dt, slope);
        }
        st
    }
}

/// See [`TruthPlant::validate`].
fn validate_model_plant(p: &ModelPlant) -> Result<()> {
    p.model.validate()?;
    if let Some(lag) = p.model.input_lag {
        crate::error::finite_nonneg("plant.model.inputLag", lag, true)?;
    }
    p.input_limits.map_or(Ok(()), check_input_limits)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Efficiency;

    #[test]
    fn battery_power_uses_the_plants_own_efficiency() {
        let plant = |efficiency| {
            TruthPlant::Physical(PlantParams {
                efficiency,
                ..PlantParams::car()
            })
        };
        let own = plant(Efficiency {
            drive: 1.25,
            regen: 0.7,
        });
        // power input: the mechanical power is the delivered input itself
        assert_eq!(own.battery_power(20_000.0, 10.0, 0.0, 0.5), 1.25 * 20_000.0);
        assert_eq!(own.battery_power(-8_000.0, 10.0, 0.0, -0.5), 0.7 * -8_000.0);
        let paper = plant(Efficiency::default());
        assert_eq!(
            paper.battery_power(20_000.0, 10.0, 0.0, 0.5),
            1.1 * 20_000.0
        );
    }
}
