//! The simulated vehicle: the truck of case A, the BMW i3 of case B (paper section 7), or a
//! fitted model standing in for the user's own vehicle.

use crate::error::finite_nonneg;
use crate::model::{InputKind, Model, Term, POWER_INPUT_MIN_SPEED};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Parameters of the electric truck of case A (paper table TruckParameters).
///
/// ```text
/// ṡ = v
/// m v̇ = u_m/R − ½ ρ_a c_d A_f v² − m g (sin α + c_r cos α)
/// T_m u̇_m = u − u_m
/// ```
/// with u the commanded wheel torque [N·m] and u_m the torque the motor delivers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct TruckParams {
    /// Vehicle mass m [kg]. Paper: 40 000.
    pub mass: f64,
    /// Effective radius R [m] between motor torque and traction force. Paper: 0.1.
    pub radius: f64,
    /// Air density ρ_a [kg/m³]. Paper: 1.29.
    pub air_density: f64,
    /// Drag coefficient c_d. Paper: 0.5.
    pub drag_coefficient: f64,
    /// Frontal area A_f [m²]. Paper: 10.
    pub frontal_area: f64,
    /// Gravitational acceleration g [m/s²]. Paper: 9.81.
    pub gravity: f64,
    /// Rolling resistance coefficient c_r. Paper: 0.006.
    pub rolling_resistance: f64,
    /// Closed-loop motor time constant T_m [s]. Paper: 1.
    pub motor_lag: f64,
    /// Wheel torque limits [u_min, u_max] [N·m] of the motor, where a driver saturates
    /// (`generateLog`). Paper: ±4000.
    #[serde(default = "truck_input_limits")]
    pub input_limits: [f64; 2],
}

fn truck_input_limits() -> [f64; 2] {
    [-4000.0, 4000.0]
}

fn car_input_limits() -> [f64; 2] {
    [-50_000.0, 75_000.0]
}

impl Default for TruckParams {
    fn default() -> Self {
        TruckParams {
            mass: 40_000.0,
            radius: 0.1,
            air_density: 1.29,
            drag_coefficient: 0.5,
            frontal_area: 10.0,
            gravity: 9.81,
            rolling_resistance: 0.006,
            motor_lag: 1.0,
            input_limits: truck_input_limits(),
        }
    }
}

impl TruckParams {
    /// The model the paper fits, with the values its physics implies (small-angle slope,
    /// no lag): v̇ = θ_u u + θ_1 + θ_v² v² + θ_α α with θ_u = 1/(mR), θ_1 = −c_r g,
    /// θ_v² = −ρ c_d A_f/(2m), θ_α = −g.
    ///
    /// Panics when the parameters give a non-finite coefficient; [`TruthPlant::validate`]
    /// checks them first.
    pub fn true_model(&self) -> Model {
        self.model()
            .expect("physical truck parameters give a valid model")
    }

    fn model(&self) -> Result<Model> {
        let mut m = Model::new(
            vec![Term::U, Term::One, Term::V2, Term::Alpha],
            vec![
                1.0 / (self.mass * self.radius),
                -self.rolling_resistance * self.gravity,
                -self.air_density * self.drag_coefficient * self.frontal_area / (2.0 * self.mass),
                -self.gravity,
            ],
            InputKind::Torque {
                radius: self.radius,
            },
        )?;
        m.input_lag = (self.motor_lag > 0.0).then_some(self.motor_lag);
        Ok(m)
    }
}

/// Parameters of the BMW i3 of case B (paper table BMWParameters, after LongiControl).
///
/// ```text
/// m v̇ = u_m / max(v, 1 m/s) − ½ ρ_a c_d A_f v² − m g (c_r cos α + sin α)
/// ```
/// with u the motor power [W]; `motor_lag` 0 means u_m = u.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct CarParams {
    /// Vehicle mass m [kg]. Paper: 1443.
    pub mass: f64,
    /// Air density ρ_a [kg/m³]. Paper: 1.2.
    pub air_density: f64,
    /// Drag coefficient c_d. Paper: 0.29.
    pub drag_coefficient: f64,
    /// Frontal area A_f [m²]. Paper: 2.38.
    pub frontal_area: f64,
    /// Gravitational acceleration g [m/s²]: 9.81.
    pub gravity: f64,
    /// Rolling resistance coefficient c_r. Paper: 0.015.
    pub rolling_resistance: f64,
    /// Power lag T [s] (0: none, the paper's case B).
    pub motor_lag: f64,
    /// Motor power limits [u_min, u_max] [W], where a driver saturates (`generateLog`).
    /// Paper: −50 kW regeneration, 75 kW traction.
    #[serde(default = "car_input_limits")]
    pub input_limits: [f64; 2],
}

impl Default for CarParams {
    fn default() -> Self {
        CarParams {
            mass: 1443.0,
            air_density: 1.2,
            drag_coefficient: 0.29,
            frontal_area: 2.38,
            gravity: 9.81,
            rolling_resistance: 0.015,
            motor_lag: 0.0,
            input_limits: car_input_limits(),
        }
    }
}

impl CarParams {
    /// The exact model in power form: v̇ = θ_p u/v + θ_1 + θ_v² v² with θ_p = 1/m,
    /// θ_1 = −c_r g, θ_v² = −ρ c_d A_f/(2m).
    ///
    /// Panics when the parameters give a non-finite coefficient; [`TruthPlant::validate`]
    /// checks them first.
    pub fn true_model(&self) -> Model {
        self.model()
            .expect("physical car parameters give a valid model")
    }

    fn model(&self) -> Result<Model> {
        Model::new(
            vec![Term::UOverV, Term::One, Term::V2],
            vec![
                1.0 / self.mass,
                -self.rolling_resistance * self.gravity,
                -self.air_density * self.drag_coefficient * self.frontal_area / (2.0 * self.mass),
            ],
            InputKind::Power,
        )
    }
}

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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", tag = "kind", deny_unknown_fields)]
pub enum TruthPlant {
    /// The truck of case A (input: wheel torque [N·m]).
    Truck(TruckParams),
    /// The BMW i3 of case B (input: power [W]).
    Car(CarParams),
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
        TruthPlant::Truck(TruckParams::default())
    }

    /// The paper's BMW i3.
    pub fn car() -> TruthPlant {
        TruthPlant::Car(CarParams::default())
    }

    /// Unit of the input.
    pub fn input_kind(&self) -> InputKind {
        match self {
            TruthPlant::Truck(p) => InputKind::Torque { radius: p.radius },
            TruthPlant::Car(_) => InputKind::Power,
            TruthPlant::Model(p) => p.model.input,
        }
    }

    /// Motor lag [s] (0: none).
    pub fn motor_lag(&self) -> f64 {
        match self {
            TruthPlant::Truck(p) => p.motor_lag,
            TruthPlant::Car(p) => p.motor_lag,
            TruthPlant::Model(p) => p.model.input_lag.unwrap_or(0.0),
        }
    }

    /// Input limits [u_min, u_max] of the plant in its input unit: the truck's and the car's
    /// `inputLimits`, a model plant's (none: unlimited).
    pub fn input_limits(&self) -> [f64; 2] {
        match self {
            TruthPlant::Truck(p) => p.input_limits,
            TruthPlant::Car(p) => p.input_limits,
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
            TruthPlant::Truck(mut p) => {
                p.mass *= mass_factor;
                p.motor_lag += extra_lag;
                TruthPlant::Truck(p)
            }
            TruthPlant::Car(mut p) => {
                p.mass *= mass_factor;
                p.motor_lag += extra_lag;
                TruthPlant::Car(p)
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

    /// The mass factor (m + payload)/m of carrying `payload` kg: m is the truck's or car's
    /// mass, or for a model plant `vehicle_mass` or the mass its θ implies
    /// ([`crate::model::Model::with_payload`]). Errors as there (`INVALID_OPTION`).
    pub fn payload_factor(&self, payload: f64, vehicle_mass: Option<f64>) -> Result<f64> {
        let m = match self {
            TruthPlant::Truck(p) => vehicle_mass.unwrap_or(p.mass),
            TruthPlant::Car(p) => vehicle_mass.unwrap_or(p.mass),
            TruthPlant::Model(p) => {
                return Ok(p.model.with_payload(payload, vehicle_mass)?.1.mass_factor)
            }
        };
        crate::model::mass_factor(payload, m)
    }

    /// Battery power [W] of the plant delivering u_m at speed v on slope α with acceleration
    /// `accel`: η(P)·P on the mechanical power P of u_m with the paper's η (1.1 drive, 0.9
    /// regen) for the truck and the car; the model's own energy model for a model plant (see
    /// [`ModelPlant`]).
    pub fn battery_power(&self, um: f64, v: f64, alpha: f64, accel: f64) -> f64 {
        match self {
            TruthPlant::Model(p) if p.model.is_split_power() => {
                crate::estimate::energy::battery_power_for_motion(&p.model, v, accel, alpha)
            }
            TruthPlant::Model(p) => p.model.battery_power(um, v),
            _ => {
                let pm = self.input_kind().mech_power(um, v);
                crate::model::Efficiency::default().exact(pm) * pm
            }
        }
    }

    /// Acceleration [m/s²] with delivered input u_m at speed v on slope α (before the
    /// standstill rule of [`TruthPlant::derivative`]).
    pub fn accel(&self, um: f64, v: f64, alpha: f64) -> f64 {
        self.motion().raw_accel(um, v, alpha)
    }

    /// Checks the parameters: mass and (truck) radius finite and > 0; motor lag, air density,
    /// drag coefficient, frontal area, gravity and rolling resistance finite and ≥ 0; input
    /// limits finite with u_min < u_max; and a model with finite coefficients. Errors name the
    /// field (`plant.mass`, …).
    ///
    /// A model plant: a valid model ([`Model::validate`]), a finite lag ≥ 0 and input limits
    /// finite with u_min < u_max.
    pub fn validate(&self) -> Result<()> {
        if let TruthPlant::Model(p) = self {
            return validate_model_plant(p);
        }
        let (mass, lag, loads) = self.common();
        finite_nonneg("plant.mass", mass, false)?;
        if let TruthPlant::Truck(q) = self {
            finite_nonneg("plant.radius", q.radius, false)?;
        }
        finite_nonneg("plant.motorLag", lag, true)?;
        let names = [
            "plant.airDensity",
            "plant.dragCoefficient",
            "plant.frontalArea",
            "plant.gravity",
            "plant.rollingResistance",
        ];
        for (f, v) in names.into_iter().zip(loads) {
            finite_nonneg(f, v, true)?;
        }
        check_input_limits(self.input_limits())?;
        let model = match self {
            TruthPlant::Truck(p) => p.model(),
            TruthPlant::Car(p) => p.model(),
            TruthPlant::Model(p) => Ok(p.model.clone()),
        };
        model.map(|_| ()).map_err(|e| {
            Error::option(
                "plant",
                format!("the parameters give no usable model ({e}); check their magnitudes"),
            )
        })
    }

    /// The model the plant implies (see [`TruckParams::true_model`], [`CarParams::true_model`];
    /// a model plant's own model).
    pub fn true_model(&self) -> Model {
        match self {
            TruthPlant::Truck(p) => p.true_model(),
            TruthPlant::Car(p) => p.true_model(),
            TruthPlant::Model(p) => p.model.clone(),
        }
    }

    /// (mass, motor lag, [ρ_a, c_d, A_f, g, c_r]): the parameters both physical plants have
    /// (zeros for a model plant, which has none of them).
    fn common(&self) -> (f64, f64, [f64; 5]) {
        match self {
            TruthPlant::Model(_) => (0.0, 0.0, [0.0; 5]),
            TruthPlant::Truck(q) => (
                q.mass,
                q.motor_lag,
                [
                    q.air_density,
                    q.drag_coefficient,
                    q.frontal_area,
                    q.gravity,
                    q.rolling_resistance,
                ],
            ),
            TruthPlant::Car(q) => (
                q.mass,
                q.motor_lag,
                [
                    q.air_density,
                    q.drag_coefficient,
                    q.frontal_area,
                    q.gravity,
                    q.rolling_resistance,
                ],
            ),
        }
    }

    /// The equation of motion with its constant factors folded ([`Motion`]).
    fn motion(&self) -> Motion<'_> {
        let lag = self.motor_lag();
        let inv_lag = if lag > 0.0 { 1.0 / lag } else { 0.0 };
        let (m, _, [air, cd, area, g, cr]) = self.common();
        let (gain, power) = match self {
            TruthPlant::Truck(p) => (1.0 / (p.radius * p.mass), false),
            TruthPlant::Car(p) => (1.0 / p.mass, true),
            TruthPlant::Model(p) => {
                return Motion {
                    law: Law::Model(&p.model),
                    lag,
                    inv_lag,
                }
            }
        };
        Motion {
            law: Law::Folded {
                gain,
                power,
                drag: 0.5 * air * cd * area / m,
                gravity: g,
                rolling: cr,
            },
            lag,
            inv_lag,
        }
    }

    /// Time derivative of the state under command u, with slope α(x) from `slope`.
    ///
    /// At standstill (v ≤ 0) the vehicle does not roll backwards: a negative net acceleration
    /// is held at zero (brakes / static friction), so v stays ≥ 0.
    pub fn derivative(&self, s: &PlantState, u: f64, slope: &dyn Fn(f64) -> f64) -> PlantState {
        self.motion().derivative(s, u, slope)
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
        self.motion().rk4_step(s, u, dt, slope)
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
        let motion = self.motion();
        let n = substeps.max(1);
        let dt = h / n as f64;
        let mut st = *s;
        for _ in 0..n {
            st = motion.rk4_step(&st, u, dt, slope);
        }
        st
    }
}

/// The plant's equation of motion with the constant factors folded, so that no division
/// waits on the state (the closed loop evaluates it 16 times per control step):
///
/// ```text
/// v̇ = k_u u_m (/ max(v, v_min) for the car's power input) − k_d v² − g (sin α + c_r cos α)
/// k_u = 1/(R m) (truck) or 1/m (car),   k_d = ½ ρ_a c_d A_f / m,   u̇_m = (u − u_m)/T_m
/// ```
///
/// the equations of [`TruckParams`] and [`CarParams`] divided through by m; or a model
/// plant's forward model.
#[derive(Debug, Clone, Copy)]
struct Motion<'a> {
    law: Law<'a>,
    lag: f64,
    inv_lag: f64,
}

/// The acceleration law of a [`Motion`].
#[derive(Debug, Clone, Copy)]
enum Law<'a> {
    /// A physical plant, constants folded.
    Folded {
        gain: f64,
        power: bool,
        drag: f64,
        gravity: f64,
        rolling: f64,
    },
    /// A model plant: [`Model::accel`].
    Model(&'a Model),
}

impl Motion<'_> {
    /// Acceleration [m/s²] with delivered input u_m at speed v on slope α, before the
    /// standstill rule.
    #[inline]
    fn raw_accel(&self, um: f64, v: f64, alpha: f64) -> f64 {
        match self.law {
            Law::Folded {
                gain,
                power,
                drag,
                gravity,
                rolling,
            } => {
                let drive = if power {
                    um * gain / v.max(POWER_INPUT_MIN_SPEED)
                } else {
                    um * gain
                };
                drive - drag * v * v - gravity * (libm::sin(alpha) + rolling * libm::cos(alpha))
            }
            Law::Model(m) => m.accel(um, v.max(0.0), alpha),
        }
    }

    /// See [`TruthPlant::derivative`].
    #[inline]
    fn derivative(&self, s: &PlantState, u: f64, slope: &dyn Fn(f64) -> f64) -> PlantState {
        let lagged = self.lag > 0.0;
        let um = if lagged { s.um } else { u };
        let mut a = self.raw_accel(um, s.v, slope(s.x));
        if s.v <= 0.0 && a < 0.0 {
            a = 0.0;
        }
        PlantState {
            x: s.v.max(0.0),
            v: a,
            um: if lagged {
                (u - s.um) * self.inv_lag
            } else {
                0.0
            },
        }
    }

    /// See [`TruthPlant::rk4_step`].
    fn rk4_step(&self, s: &PlantState, u: f64, dt: f64, slope: &dyn Fn(f64) -> f64) -> PlantState {
        let add = |a: &PlantState, k: &PlantState, h: f64| PlantState {
            x: a.x + h * k.x,
            v: a.v + h * k.v,
            um: a.um + h * k.um,
        };
        let k1 = self.derivative(s, u, slope);
        let k2 = self.derivative(&add(s, &k1, 0.5 * dt), u, slope);
        let k3 = self.derivative(&add(s, &k2, 0.5 * dt), u, slope);
        let k4 = self.derivative(&add(s, &k3, dt), u, slope);
        let mut n = PlantState {
            x: s.x + dt / 6.0 * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x),
            v: s.v + dt / 6.0 * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v),
            um: s.um + dt / 6.0 * (k1.um + 2.0 * k2.um + 2.0 * k3.um + k4.um),
        };
        n.v = n.v.max(0.0);
        if self.lag <= 0.0 {
            n.um = u;
        }
        n
    }
}

/// See [`TruthPlant::validate`].
fn validate_model_plant(p: &ModelPlant) -> Result<()> {
    p.model.validate()?;
    if let Some(lag) = p.model.input_lag {
        finite_nonneg("plant.model.inputLag", lag, true)?;
    }
    p.input_limits.map_or(Ok(()), check_input_limits)
}

/// `plant.inputLimits` must be two finite numbers with min < max.
fn check_input_limits([lo, hi]: [f64; 2]) -> Result<()> {
    if lo.is_finite() && hi.is_finite() && lo < hi {
        return Ok(());
    }
    Err(Error::option(
        "plant.inputLimits",
        format!("must be two finite numbers [min, max] with min < max, got [{lo}, {hi}]"),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folded_motion_equals_the_documented_equations() {
        let t = TruckParams::default();
        let c = CarParams::default();
        let states: [(f64, f64, f64); 3] =
            [(3000.0, 15.0, 0.02), (-800.0, 3.0, -0.03), (50.0, 0.2, 0.0)];
        for &(um, v, alpha) in &states {
            let truck = (um / t.radius
                - 0.5 * t.air_density * t.drag_coefficient * t.frontal_area * v * v
                - t.mass * t.gravity * (alpha.sin() + t.rolling_resistance * alpha.cos()))
                / t.mass;
            let p = 40.0 * um;
            let car = (p / v.max(POWER_INPUT_MIN_SPEED)
                - 0.5 * c.air_density * c.drag_coefficient * c.frontal_area * v * v
                - c.mass * c.gravity * (alpha.sin() + c.rolling_resistance * alpha.cos()))
                / c.mass;
            let got_t = TruthPlant::Truck(t).motion().raw_accel(um, v, alpha);
            let got_c = TruthPlant::Car(c).motion().raw_accel(p, v, alpha);
            assert!(
                (got_t - truck).abs() <= 1e-12 * truck.abs().max(1.0),
                "{got_t} vs {truck}"
            );
            assert!(
                (got_c - car).abs() <= 1e-12 * car.abs().max(1.0),
                "{got_c} vs {car}"
            );
        }
    }

    #[test]
    fn truck_without_lag_matches_its_model_on_flat_road() {
        let p = TruthPlant::Truck(TruckParams {
            motor_lag: 0.0,
            ..Default::default()
        });
        let m = p.true_model();
        let s = PlantState {
            x: 0.0,
            v: 15.0,
            um: 0.0,
        };
        let d = p.derivative(&s, 3000.0, &|_| 0.0);
        assert!((d.v - m.accel(3000.0, 15.0, 0.0)).abs() < 1e-12);
    }

    #[test]
    fn rk4_converges_at_fourth_order() {
        let p = TruthPlant::truck();
        let slope = |x: f64| 0.02 * libm::sin(x / 300.0);
        let s0 = PlantState {
            x: 0.0,
            v: 10.0,
            um: 2000.0,
        };
        let exact = p.advance(&s0, 3000.0, 2.0, 4096, &slope);
        let e1 = (p.advance(&s0, 3000.0, 2.0, 8, &slope).v - exact.v).abs();
        let e2 = (p.advance(&s0, 3000.0, 2.0, 16, &slope).v - exact.v).abs();
        assert!(e1 / e2 > 12.0, "ratio {}", e1 / e2);
    }

    #[test]
    fn standstill_does_not_roll_back() {
        let p = TruthPlant::car();
        let s = p.advance(&PlantState::default(), -1000.0, 5.0, 50, &|_| 0.0);
        assert_eq!(s.v, 0.0);
    }
}
