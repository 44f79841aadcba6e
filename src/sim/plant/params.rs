//! The physical plant: one parameter set for the truck of case A, the car of case B and any
//! vehicle with the same equations.

use crate::error::finite_nonneg;
use crate::model::{Efficiency, InputKind, Model, Term};
use crate::{Error, Result};

/// How the input u drives a physical plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantDrive {
    /// Wheel torque u [N·m] through the effective radius R [m] (force u/R): the truck.
    Torque {
        /// Effective radius R [m] between motor torque and traction force.
        radius: f64,
    },
    /// Motor power u [W] (force u / max(v, 1 m/s)): the car.
    Power,
}

/// Parameters of a physical truth plant:
///
/// ```text
/// ṡ = v
/// m v̇ = F(u_m, v) − ½ ρ_a c_d A_f v² − m g (sin α + c_r cos α)
/// T_m u̇_m = u − u_m          (T_m = 0: u_m = u)
/// F = u_m / R (torque drive),   F = u_m / max(v, 1 m/s) (power drive)
/// ```
///
/// with u the commanded input and u_m the input the motor delivers; its battery power is
/// η(P)·P on the mechanical power P of u_m with the plant's `efficiency`.
///
/// [`PlantParams::truck`] is the paper's truck of case A (table TruckParameters),
/// [`PlantParams::car`] its BMW i3 of case B (table BMWParameters, after LongiControl).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantParams {
    /// Vehicle mass m [kg]. Truck: 40 000; car: 1443.
    pub mass: f64,
    /// The input's unit and how it makes force. Truck: torque through R = 0.1 m; car: power.
    pub drive: PlantDrive,
    /// Air density ρ_a [kg/m³]. Truck: 1.29; car: 1.2.
    pub air_density: f64,
    /// Drag coefficient c_d. Truck: 0.5; car: 0.29.
    pub drag_coefficient: f64,
    /// Frontal area A_f [m²]. Truck: 10; car: 2.38.
    pub frontal_area: f64,
    /// Gravitational acceleration g [m/s²]. Both: 9.81.
    pub gravity: f64,
    /// Rolling resistance coefficient c_r. Truck: 0.006; car: 0.015.
    pub rolling_resistance: f64,
    /// Closed-loop motor time constant T_m [s] (0: none). Truck: 1; car: 0.
    pub motor_lag: f64,
    /// Input limits [u_min, u_max] of the motor in the input's unit, where a driver saturates
    /// (`generateLog`). Truck: ±4000 N·m; car: −50 kW regeneration, 75 kW traction.
    pub input_limits: [f64; 2],
    /// Battery efficiency η: P_batt = η(P)·P on the mechanical power P. Both: the paper's
    /// section 6.1 values, [`Efficiency::default`].
    pub efficiency: Efficiency,
}

impl PlantParams {
    /// The paper's truck of case A (the values on the fields' documentation).
    pub fn truck() -> PlantParams {
        PlantParams {
            mass: 40_000.0,
            drive: PlantDrive::Torque { radius: 0.1 },
            air_density: 1.29,
            drag_coefficient: 0.5,
            frontal_area: 10.0,
            gravity: 9.81,
            rolling_resistance: 0.006,
            motor_lag: 1.0,
            input_limits: [-4000.0, 4000.0],
            efficiency: Efficiency::default(),
        }
    }

    /// The paper's BMW i3 of case B (the values on the fields' documentation).
    pub fn car() -> PlantParams {
        PlantParams {
            mass: 1443.0,
            drive: PlantDrive::Power,
            air_density: 1.2,
            drag_coefficient: 0.29,
            frontal_area: 2.38,
            gravity: 9.81,
            rolling_resistance: 0.015,
            motor_lag: 0.0,
            input_limits: [-50_000.0, 75_000.0],
            efficiency: Efficiency::default(),
        }
    }

    /// Unit of the input.
    pub fn input_kind(&self) -> InputKind {
        match self.drive {
            PlantDrive::Torque { radius } => InputKind::Torque { radius },
            PlantDrive::Power => InputKind::Power,
        }
    }

    /// The model the paper fits, with the values the physics implies (small-angle slope),
    /// the plant's efficiency and its motor lag as input lag:
    /// torque drive v̇ = θ_u u + θ_1 + θ_v² v² + θ_α α with θ_u = 1/(mR), θ_α = −g;
    /// power drive v̇ = θ_p u/v + θ_1 + θ_v² v² with θ_p = 1/m (case B is flat: no grade
    /// term); both θ_1 = −c_r g, θ_v² = −ρ c_d A_f/(2m).
    ///
    /// Panics when the parameters give a non-finite coefficient; [`PlantParams::validate`]
    /// checks them first.
    pub fn true_model(&self) -> Model {
        self.model()
            .expect("physical plant parameters give a valid model")
    }

    /// See [`PlantParams::true_model`]; an error where it panics.
    pub(super) fn model(&self) -> Result<Model> {
        let rolling = -self.rolling_resistance * self.gravity;
        let drag =
            -self.air_density * self.drag_coefficient * self.frontal_area / (2.0 * self.mass);
        let (terms, theta) = match self.drive {
            PlantDrive::Torque { radius } => (
                vec![Term::U, Term::One, Term::V2, Term::Alpha],
                vec![1.0 / (self.mass * radius), rolling, drag, -self.gravity],
            ),
            PlantDrive::Power => (
                vec![Term::UOverV, Term::One, Term::V2],
                vec![1.0 / self.mass, rolling, drag],
            ),
        };
        let mut m = Model::new(terms, theta, self.input_kind())?;
        m.input_lag = (self.motor_lag > 0.0).then_some(self.motor_lag);
        m.efficiency = self.efficiency;
        Ok(m)
    }

    /// Checks the parameters: mass and (torque drive) radius finite and > 0; motor lag, air
    /// density, drag coefficient, frontal area, gravity and rolling resistance finite and ≥ 0;
    /// input limits finite with u_min < u_max; efficiencies finite and > 0; and a model with
    /// finite coefficients. Errors name the field (`plant.mass`, …).
    pub fn validate(&self) -> Result<()> {
        finite_nonneg("plant.mass", self.mass, false)?;
        if let PlantDrive::Torque { radius } = self.drive {
            finite_nonneg("plant.radius", radius, false)?;
        }
        finite_nonneg("plant.motorLag", self.motor_lag, true)?;
        let loads = [
            ("plant.airDensity", self.air_density),
            ("plant.dragCoefficient", self.drag_coefficient),
            ("plant.frontalArea", self.frontal_area),
            ("plant.gravity", self.gravity),
            ("plant.rollingResistance", self.rolling_resistance),
        ];
        for (f, v) in loads {
            finite_nonneg(f, v, true)?;
        }
        finite_nonneg("plant.efficiency.drive", self.efficiency.drive, false)?;
        finite_nonneg("plant.efficiency.regen", self.efficiency.regen, false)?;
        check_input_limits(self.input_limits)?;
        self.model().map(|_| ()).map_err(|e| {
            Error::option(
                "plant",
                format!("the parameters give no usable model ({e}); check their magnitudes"),
            )
        })
    }
}

/// `plant.inputLimits` must be two finite numbers with min < max.
pub(super) fn check_input_limits([lo, hi]: [f64; 2]) -> Result<()> {
    if lo.is_finite() && hi.is_finite() && lo < hi {
        return Ok(());
    }
    Err(Error::option(
        "plant.inputLimits",
        format!("must be two finite numbers [min, max] with min < max, got [{lo}, {hi}]"),
    ))
}
