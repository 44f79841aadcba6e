//! The equation of motion of a truth plant, its constant factors folded, and its RK4 step.

use super::{PlantDrive, PlantState, TruthPlant};
use crate::model::{Model, POWER_INPUT_MIN_SPEED};

/// The plant's equation of motion with the constant factors folded, so that no division
/// waits on the state (the closed loop evaluates it 16 times per control step):
///
/// ```text
/// v̇ = k_u u_m (/ max(v, v_min) for the car's power input) − k_d v² − g (sin α + c_r cos α)
/// k_u = 1/(R m) (truck) or 1/m (car),   k_d = ½ ρ_a c_d A_f / m,   u̇_m = (u − u_m)/T_m
/// ```
///
/// the equations of [`PlantParams`] divided through by m; or a model plant's forward model.
#[derive(Debug, Clone, Copy)]
pub(super) struct Motion<'a> {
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
    pub(super) fn raw_accel(&self, um: f64, v: f64, alpha: f64) -> f64 {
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
    pub(super) fn derivative(
        &self,
        s: &PlantState,
        u: f64,
        slope: &dyn Fn(f64) -> f64,
    ) -> PlantState {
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
    pub(super) fn rk4_step(
        &self,
        s: &PlantState,
        u: f64,
        dt: f64,
        slope: &dyn Fn(f64) -> f64,
    ) -> PlantState {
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

impl<'a> Motion<'a> {
    /// The folded motion of `plant`.
    pub(super) fn of(plant: &'a TruthPlant) -> Motion<'a> {
        let lag = plant.motor_lag();
        let inv_lag = if lag > 0.0 { 1.0 / lag } else { 0.0 };
        let p = match plant {
            TruthPlant::Physical(p) => p,
            TruthPlant::Model(p) => {
                return Motion {
                    law: Law::Model(&p.model),
                    lag,
                    inv_lag,
                }
            }
        };
        let (gain, power) = match p.drive {
            PlantDrive::Torque { radius } => (1.0 / (radius * p.mass), false),
            PlantDrive::Power => (1.0 / p.mass, true),
        };
        Motion {
            law: Law::Folded {
                gain,
                power,
                drag: 0.5 * p.air_density * p.drag_coefficient * p.frontal_area / p.mass,
                gravity: p.gravity,
                rolling: p.rolling_resistance,
            },
            lag,
            inv_lag,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::plant::PlantParams;

    #[test]
    fn folded_motion_equals_the_documented_equations() {
        let t = PlantParams::truck();
        let c = PlantParams::car();
        let radius = match t.drive {
            PlantDrive::Torque { radius } => radius,
            PlantDrive::Power => unreachable!("the truck has a torque drive"),
        };
        let states: [(f64, f64, f64); 3] =
            [(3000.0, 15.0, 0.02), (-800.0, 3.0, -0.03), (50.0, 0.2, 0.0)];
        for &(um, v, alpha) in &states {
            let truck = (um / radius
                - 0.5 * t.air_density * t.drag_coefficient * t.frontal_area * v * v
                - t.mass * t.gravity * (alpha.sin() + t.rolling_resistance * alpha.cos()))
                / t.mass;
            let p = 40.0 * um;
            let car = (p / v.max(POWER_INPUT_MIN_SPEED)
                - 0.5 * c.air_density * c.drag_coefficient * c.frontal_area * v * v
                - c.mass * c.gravity * (alpha.sin() + c.rolling_resistance * alpha.cos()))
                / c.mass;
            let got_t = Motion::of(&TruthPlant::Physical(t)).raw_accel(um, v, alpha);
            let got_c = Motion::of(&TruthPlant::Physical(c)).raw_accel(p, v, alpha);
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
        let p = TruthPlant::Physical(PlantParams {
            motor_lag: 0.0,
            ..PlantParams::truck()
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
