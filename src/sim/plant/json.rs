//! The serialised shape of a [`TruthPlant`]: the kind "truck" (torque drive, with `radius`),
//! "car" (power drive, no `radius`) or "model", as JS and JSON have always written it.

use super::{ModelPlant, PlantDrive, PlantParams, TruthPlant};
use crate::model::Efficiency;
use serde::{Deserialize, Serialize};

/// A truth plant as serialised (see [`TruthPlant`]).
#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase", tag = "kind", deny_unknown_fields)]
pub(super) enum PlantJson {
    /// A physical plant with a torque drive (`radius` required).
    Truck(PhysicalJson),
    /// A physical plant with a power drive (no `radius`).
    Car(PhysicalJson),
    /// A fitted model as the vehicle.
    Model(ModelPlant),
}

/// The fields of [`PlantParams`] as serialised; the drive is the kind and `radius`.
#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub(super) struct PhysicalJson {
    mass: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius: Option<f64>,
    air_density: f64,
    drag_coefficient: f64,
    frontal_area: f64,
    gravity: f64,
    rolling_resistance: f64,
    motor_lag: f64,
    #[serde(default)]
    input_limits: Option<[f64; 2]>,
    #[serde(default)]
    efficiency: Option<Efficiency>,
}

impl PhysicalJson {
    /// The parameters with `drive`; absent input limits and efficiency are those of
    /// `defaults` (the paper's truck or car).
    fn params(self, drive: PlantDrive, defaults: PlantParams) -> PlantParams {
        PlantParams {
            mass: self.mass,
            drive,
            air_density: self.air_density,
            drag_coefficient: self.drag_coefficient,
            frontal_area: self.frontal_area,
            gravity: self.gravity,
            rolling_resistance: self.rolling_resistance,
            motor_lag: self.motor_lag,
            input_limits: self.input_limits.unwrap_or(defaults.input_limits),
            efficiency: self.efficiency.unwrap_or(defaults.efficiency),
        }
    }
}

impl TryFrom<PlantJson> for TruthPlant {
    type Error = String;

    /// A "truck" must have a `radius`, a "car" must not.
    fn try_from(j: PlantJson) -> Result<Self, String> {
        Ok(match j {
            PlantJson::Truck(p) => {
                let radius = p.radius.ok_or("missing field `radius`")?;
                TruthPlant::Physical(p.params(PlantDrive::Torque { radius }, PlantParams::truck()))
            }
            PlantJson::Car(p) if p.radius.is_some() => {
                return Err("unknown field `radius` (a car's input is power)".into())
            }
            PlantJson::Car(p) => {
                TruthPlant::Physical(p.params(PlantDrive::Power, PlantParams::car()))
            }
            PlantJson::Model(m) => TruthPlant::Model(m),
        })
    }
}

impl From<TruthPlant> for PlantJson {
    fn from(plant: TruthPlant) -> Self {
        let p = match plant {
            TruthPlant::Physical(p) => p,
            TruthPlant::Model(m) => return PlantJson::Model(m),
        };
        let radius = match p.drive {
            PlantDrive::Torque { radius } => Some(radius),
            PlantDrive::Power => None,
        };
        let json = PhysicalJson {
            mass: p.mass,
            radius,
            air_density: p.air_density,
            drag_coefficient: p.drag_coefficient,
            frontal_area: p.frontal_area,
            gravity: p.gravity,
            rolling_resistance: p.rolling_resistance,
            motor_lag: p.motor_lag,
            input_limits: Some(p.input_limits),
            efficiency: Some(p.efficiency),
        };
        match p.drive {
            PlantDrive::Torque { .. } => PlantJson::Truck(json),
            PlantDrive::Power => PlantJson::Car(json),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn truck_and_car_keep_their_shapes_and_round_trip() {
        let truck = serde_json::to_value(TruthPlant::truck()).unwrap();
        assert_eq!(truck["kind"], "truck");
        assert_eq!(truck["radius"], 0.1);
        let car = serde_json::to_value(TruthPlant::car()).unwrap();
        assert_eq!(car["kind"], "car");
        assert!(car.get("radius").is_none());
        for (v, plant) in [(truck, TruthPlant::truck()), (car, TruthPlant::car())] {
            let back: TruthPlant = serde_json::from_value(v).unwrap();
            assert_eq!(back, plant);
        }
    }

    #[test]
    fn absent_limits_and_efficiency_are_the_paper_vehicles_and_radius_goes_with_the_kind() {
        let base = json!({"mass": 1000.0, "airDensity": 1.2, "dragCoefficient": 0.3,
            "frontalArea": 2.0, "gravity": 9.81, "rollingResistance": 0.01, "motorLag": 0.0});
        let with = |extra: serde_json::Value| {
            let mut v = base.clone();
            v.as_object_mut()
                .unwrap()
                .extend(extra.as_object().unwrap().clone());
            serde_json::from_value::<TruthPlant>(v)
        };
        let Ok(TruthPlant::Physical(car)) = with(json!({"kind": "car"})) else {
            panic!("a car without radius is valid")
        };
        assert_eq!(car.input_limits, PlantParams::car().input_limits);
        assert_eq!(car.efficiency, Efficiency::default());
        let Ok(TruthPlant::Physical(truck)) = with(json!({"kind": "truck", "radius": 0.5,
            "efficiency": {"drive": 1.2, "regen": 0.8}}))
        else {
            panic!("a truck with radius is valid")
        };
        assert_eq!(truck.drive, PlantDrive::Torque { radius: 0.5 });
        assert_eq!(truck.input_limits, PlantParams::truck().input_limits);
        assert_eq!(truck.efficiency.drive, 1.2);
        let e = with(json!({"kind": "truck"})).unwrap_err().to_string();
        assert!(e.contains("radius"), "{e}");
        let e = with(json!({"kind": "car", "radius": 0.1}))
            .unwrap_err()
            .to_string();
        assert!(e.contains("radius"), "{e}");
    }
}
