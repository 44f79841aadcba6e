//! Presets: the paper's built-in cases ready to run, the reader options of the shipped real
//! logs, the EV preset options of the real car. A leaf of the crate: it builds core types
//! (routes, plants, options) from the paper's numbers, and no core module imports it
//! (`scripts/check_layers.py`, run by `make lint`); a core default lives with its type
//! (e.g. [`crate::plan::DEFAULT_SLOWDOWNS`], [`crate::sim::PlantParams::truck`]).
//!
//! * **Case A** (section 7.1): the electric truck on a 20 km route with varying speed limits
//!   and a sinusoidal slope.
//! * **Case B** (section 7.2): the BMW i3 on the 1000 m LongiControl deterministic track.

pub mod bus185;

use crate::data::Route;
use crate::sim::{PlantParams, TruthPlant};

/// km/h → m/s.
pub const KMH: f64 = 1.0 / 3.6;

/// Builds a route from speed-limit signs `(from_x [m], limit [km/h])`, a slope function and
/// a sampling step [m]; the route points are the step grid plus every sign position.
pub fn route_from_signs(
    length: f64,
    signs: &[(f64, f64)],
    slope: impl Fn(f64) -> f64,
    step: f64,
) -> Route {
    let mut xs: Vec<f64> = (0..)
        .map(|i| i as f64 * step)
        .take_while(|&x| x < length)
        .collect();
    xs.extend(signs.iter().map(|s| s.0).filter(|&x| x > 0.0 && x < length));
    xs.push(length);
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let limit = |x: f64| {
        signs
            .iter()
            .rev()
            .find(|s| s.0 <= x + 1e-9)
            .map_or(signs[0].1, |s| s.1)
            * KMH
    };
    let speed_limit = xs.iter().map(|&x| limit(x)).collect();
    let slope = xs.iter().map(|&x| slope(x)).collect();
    Route::from_rest(xs, speed_limit, slope)
}

pub use crate::sim::case_a_slope;

/// Case A speed-limit signs (from [m], limit [km/h]).
pub const CASE_A_SIGNS: [(f64, f64); 6] = [
    (0.0, 50.0),
    (1000.0, 80.0),
    (6000.0, 60.0),
    (8000.0, 80.0),
    (14000.0, 70.0),
    (16000.0, 80.0),
];

/// Case A route: 20 000 m, [`CASE_A_SIGNS`], [`case_a_slope`] sampled every 10 m, at rest at both ends.
pub fn case_a_route() -> Route {
    route_from_signs(20_000.0, &CASE_A_SIGNS, case_a_slope, 10.0)
}

/// Case A truck (paper table TruckParameters, T_m = 1 s).
pub fn case_a_truck() -> PlantParams {
    PlantParams::truck()
}

/// Case A limits: |v̇| ≤ 0.8 m/s², |u| ≤ 4000 N·m.
pub const CASE_A_ACCEL_MAX: f64 = 0.8;
/// Case A torque limit [N·m].
pub const CASE_A_INPUT_MAX: f64 = 4000.0;
/// The paper's case A slowdowns (table TruckEnergy).
pub const CASE_A_SLOWDOWNS: [f64; 4] = crate::plan::DEFAULT_SLOWDOWNS;
/// The paper's relative energies Ê at those slowdowns.
pub const CASE_A_PAPER_ENERGY: [f64; 4] = [1.0, 0.94, 0.91, 0.86];

/// Case B speed-limit signs (LongiControl deterministic track).
pub const CASE_B_SIGNS: [(f64, f64); 4] =
    [(0.0, 50.0), (250.0, 80.0), (500.0, 40.0), (750.0, 50.0)];

/// Case B route: 1000 m flat, [`CASE_B_SIGNS`], 10 m grid, at rest at both ends.
pub fn case_b_route() -> Route {
    route_from_signs(1000.0, &CASE_B_SIGNS, |_| 0.0, 10.0)
}

/// Case B car (paper table BMWParameters).
pub fn case_b_car() -> PlantParams {
    PlantParams::car()
}

/// Case B limits: |v̇| ≤ 3 m/s², power in [−50, 75] kW.
pub const CASE_B_ACCEL_MAX: f64 = 3.0;
/// Case B power limits [W] (min, max).
pub const CASE_B_POWER: (f64, f64) = (-50_000.0, 75_000.0);

/// Case B planning limits: |v̇| ≤ [`CASE_B_ACCEL_MAX`], the input (battery power of the
/// power-input model) and the power both within [`CASE_B_POWER`].
pub fn case_b_limits() -> crate::plan::Limits {
    crate::plan::Limits {
        accel_max: CASE_B_ACCEL_MAX,
        power_min: Some(CASE_B_POWER.0),
        power_max: Some(CASE_B_POWER.1),
        input_min: Some(CASE_B_POWER.0),
        input_max: Some(CASE_B_POWER.1),
    }
}

/// Case B plan options at `final_time` [s]: [`case_b_limits`], the default grid, no convex
/// reference (the power-input model has none). The case-b study and its test plan with these.
pub fn case_b_plan_options(final_time: f64) -> crate::plan::PlanOptions {
    crate::plan::PlanOptions {
        final_time: Some(final_time),
        limits: case_b_limits(),
        reference: false,
        ..Default::default()
    }
}

/// A generated case B fitting log of `samples` samples at 10 Hz (seeded noise, flat): the UDDS
/// trace from 1 s before it first moves, since its first 20 s are standstill, which a short
/// log would be entirely (the data-efficiency study of section 7.2).
pub fn case_b_log_options(samples: usize, seed: u64) -> crate::sim::LogGenOptions {
    let mut opts = crate::sim::LogGenOptions {
        duration: samples as f64 / 10.0,
        seed,
        slope: crate::sim::SlopeProfile::Flat,
        ..Default::default()
    };
    opts.cycle = "udds".into();
    if let Some(udds) = crate::sim::drive_cycle("udds") {
        let start = udds
            .v
            .iter()
            .position(|&v| v > 0.0)
            .unwrap_or(0)
            .saturating_sub(1);
        let t0 = udds.t[start];
        opts.cycle = "custom".into();
        opts.custom_cycle = Some(crate::sim::CustomCycle {
            t: udds.t[start..].iter().map(|t| t - t0).collect(),
            v: udds.v[start..].to_vec(),
        });
    }
    opts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_a_route_has_the_papers_limits() {
        let r = case_a_route();
        assert_eq!(r.length(), 20_000.0);
        assert_eq!(r.x.len(), 2001);
        assert!((r.limit_at(999.0) - 50.0 * KMH).abs() < 1e-12);
        assert!((r.limit_at(1000.0) - 80.0 * KMH).abs() < 1e-12);
        assert!((r.limit_at(7000.0) - 60.0 * KMH).abs() < 1e-12);
        assert!((r.limit_at(15000.0) - 70.0 * KMH).abs() < 1e-12);
        assert!((r.limit_at(20000.0) - 80.0 * KMH).abs() < 1e-12);
        assert!((r.slope_at(1234.0) - case_a_slope(1234.0)).abs() < 1e-4);
    }

    #[test]
    fn real_car_case_is_small_and_flat() {
        let c = all().into_iter().find(|c| c.id == "carReal").unwrap();
        assert_eq!(c.route.length(), 2000.0);
        assert!(c.route.slope.iter().all(|&a| a == 0.0));
        assert!((c.route.limit_at(1000.0) - 80.0 * KMH).abs() < 1e-12);
        assert!((c.route.limit_at(1999.0) - 50.0 * KMH).abs() < 1e-12);
        c.route.validate().unwrap();
    }

    #[test]
    fn real_car_case_carries_its_preset_and_reader_options() {
        let c = all().into_iter().find(|c| c.id == "carReal").unwrap();
        let p = c.ev_preset.unwrap();
        assert_eq!(p, car_real_preset());
        assert!((p.mass_min - 1520.0).abs() < 1e-9 && (p.mass_max - 2280.0).abs() < 1e-9);
        p.check().unwrap();
        let o = c.log_options.unwrap();
        assert_eq!(o.road, car_log_options(false));
        assert_eq!(o.dyno, car_log_options(true));
        assert_eq!(RealLog::Truck.options(), truck_log_options());
        let kind: RealLog = serde_json::from_str("\"dyno\"").unwrap();
        assert_eq!(kind, RealLog::Dyno);
        assert!(serde_json::from_str::<RealLog>("\"bus\"").is_err());
        assert!(all()
            .iter()
            .filter(|c| c.id != "carReal")
            .all(|c| c.ev_preset.is_none() && c.log_options.is_none()));
    }
}

/// A built-in case as the page and the JS API see it (`cases()`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct CaseInfo {
    /// Stable identifier (`"truckA"`, `"carB"`, `"carReal"`).
    pub id: String,
    /// Human-readable title.
    pub title: String,
    /// Paper section the case comes from, or the source of a case beyond the paper.
    pub section: String,
    /// The truth plant that generates logs and closes the loop.
    pub plant: crate::sim::TruthPlant,
    /// The route.
    pub route: Route,
    /// |v̇| limit [m/s²].
    pub accel_max: f64,
    /// Input limits (min, max) in the unit of the plant's input.
    pub input_limits: (f64, f64),
    /// Mechanical power limits (min, max) [W], when the case has them.
    pub power_limits: Option<(f64, f64)>,
    /// Slowdowns of the paper's sweep.
    pub slowdowns: Vec<f64>,
    /// What the paper reports for this case (for display beside ours).
    pub paper: PaperFigures,
    /// EV-preset options for fitting this case's vehicle from its real logs
    /// ([`car_real_preset`]; `carReal` only).
    #[serde(default)]
    pub ev_preset: Option<crate::estimate::EvPresetOptions>,
    /// Reader options of the case's shipped real logs ([`RealLog::options`]; `carReal` only).
    #[serde(default)]
    pub log_options: Option<RealLogOptions>,
    /// The model to plan with when the case has no log to fit (`bus185`: the source's bus).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<crate::model::Model>,
    /// A recorded run on the route (`bus185`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recorded: Option<bus185::RecordedRun>,
}

/// The paper's reported figures for a case (absent fields: the paper gives none).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct PaperFigures {
    /// Final times T_f [s] of the paper's energy table (case A).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_times: Option<Vec<f64>>,
    /// Energy at each of `final_times` relative to the first (case A).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative_energy: Option<Vec<f64>>,
    /// Upper bound of the θ estimation error [%] the paper reports (case A).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_error_percent_below: Option<f64>,
    /// Energy of the temporal-optimisation plan [kWh] (case B).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_kwh: Option<f64>,
    /// Final time [s] (case B).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_time: Option<f64>,
    /// Energy of the TD3 agent [kWh] (case B).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub td3_energy_kwh: Option<f64>,
}

/// Reader options of the shipped real BEV logs, by kind (the `logOptions` of `carReal`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct RealLogOptions {
    /// Road logs (`bev_motives_road_*`): slope from elevation.
    pub road: crate::data::LogOptions,
    /// Chassis-dyno logs (`bev_motives_dyno_*`): second battery channel, flat.
    pub dyno: crate::data::LogOptions,
}

/// The kinds of shipped real log (`data/logs/`), each with its reader options.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum RealLog {
    /// A battery-electric car on the road (`bev_motives_road_*`).
    Road,
    /// A battery-electric car on the chassis dyno (`bev_motives_dyno_*`).
    Dyno,
    /// The class-4 truck (`truck_isuzu_class4_road_5hz.csv`).
    Truck,
}

impl RealLog {
    /// The reader options of this kind of log: [`car_log_options`] or [`truck_log_options`].
    pub fn options(self) -> crate::data::LogOptions {
        match self {
            RealLog::Road => car_log_options(false),
            RealLog::Dyno => car_log_options(true),
            RealLog::Truck => truck_log_options(),
        }
    }
}

/// The EV preset for the real car of the MOTIVES logs, as a user who knows the car would set
/// it: equivalent mass within ±20 % of 1.9 t, drive and regeneration efficiency at least 0.7,
/// the other bounds at their defaults (the README's **real** table uses it).
pub fn car_real_preset() -> crate::estimate::EvPresetOptions {
    let (m, e) = (1900.0, 0.7);
    crate::estimate::EvPresetOptions {
        mass_min: 0.8 * m,
        mass_max: 1.2 * m,
        drive_efficiency_min: e,
        regen_efficiency_min: e,
        ..Default::default()
    }
}

/// All built-in cases.
pub fn all() -> Vec<CaseInfo> {
    vec![
        CaseInfo {
            id: "truckA".into(),
            title: "Electric truck, 20 km route with slope (case A)".into(),
            section: "7.1".into(),
            plant: TruthPlant::Physical(case_a_truck()),
            route: case_a_route(),
            accel_max: CASE_A_ACCEL_MAX,
            input_limits: (-CASE_A_INPUT_MAX, CASE_A_INPUT_MAX),
            power_limits: None,
            slowdowns: CASE_A_SLOWDOWNS.to_vec(),
            paper: PaperFigures {
                final_times: Some(vec![975.0, 1000.0, 1050.0, 1100.0]),
                relative_energy: Some(CASE_A_PAPER_ENERGY.to_vec()),
                theta_error_percent_below: Some(0.5),
                ..Default::default()
            },
            ev_preset: None,
            log_options: None,
            model: None,
            recorded: None,
        },
        CaseInfo {
            id: "carB".into(),
            title: "BMW i3, 1000 m LongiControl track (case B)".into(),
            section: "7.2".into(),
            plant: TruthPlant::Physical(case_b_car()),
            route: case_b_route(),
            accel_max: CASE_B_ACCEL_MAX,
            input_limits: CASE_B_POWER,
            power_limits: Some(CASE_B_POWER),
            slowdowns: vec![0.0, 0.05, 0.1, 0.2],
            paper: PaperFigures {
                energy_kwh: Some(0.181),
                final_time: Some(75.2),
                td3_energy_kwh: Some(0.197),
                ..Default::default()
            },
            ev_preset: None,
            log_options: None,
            model: None,
            recorded: None,
        },
        CaseInfo {
            id: "carReal".into(),
            title: "Real BEV (MOTIVES logs), flat 2 km route, 50/80 km/h".into(),
            section: "MOTIVES-LAB (MIT) real logs".into(),
            plant: TruthPlant::Physical(case_real_car()),
            route: case_real_route(),
            accel_max: CASE_B_ACCEL_MAX,
            input_limits: CASE_REAL_POWER,
            power_limits: Some(CASE_REAL_POWER),
            slowdowns: vec![0.0, 0.05, 0.1, 0.2],
            paper: PaperFigures::default(),
            ev_preset: Some(car_real_preset()),
            log_options: Some(RealLogOptions {
                road: RealLog::Road.options(),
                dyno: RealLog::Dyno.options(),
            }),
            model: None,
            recorded: None,
        },
        bus185_case(),
    ]
}

/// The bus route 185 case ([`bus185`]): the source's bus as the model and as the plant, the
/// recorded run beside the plans.
pub fn bus185_case() -> CaseInfo {
    let model = bus185::bus185_model();
    // the closed loop's force range: ±2 m/s² on the bus (the source sets no force limit)
    let force = 2.0 * bus185::BUS_MASS;
    CaseInfo {
        id: "bus185".into(),
        title: "Singapore bus route 185 (TUM FTM): 15.9 km, 34 signals, 28 stops with dwell".into(),
        section: "TUMFTM/Eco-Driving".into(),
        plant: crate::sim::TruthPlant::Model(crate::sim::ModelPlant {
            model: model.clone(),
            input_limits: Some([-force, force]),
        }),
        route: bus185::bus185_route(),
        accel_max: bus185::BUS_ACCEL_MAX,
        input_limits: (-force, force),
        power_limits: None,
        slowdowns: vec![0.0, 0.05, 0.1, 0.2],
        paper: PaperFigures::default(),
        ev_preset: None,
        log_options: None,
        model: Some(model),
        recorded: Some(bus185::bus185_recorded()),
    }
}

/// Real-car case route: 2000 m flat, 50 km/h to 500 m, 80 km/h to 1500 m, 50 km/h to the end,
/// 10 m grid, at rest at both ends.
pub fn case_real_route() -> Route {
    route_from_signs(
        2000.0,
        &[(0.0, 50.0), (500.0, 80.0), (1500.0, 50.0)],
        |_| 0.0,
        10.0,
    )
}

/// A truth plant for the real car of the MOTIVES logs, with the quantities the EV preset
/// implies from them (`cargo run --release --example paper -- real`): equivalent mass about
/// 1.9 t, rolling resistance c_r ≈ 0.01, ½ρ c_d A_f ≈ 0.3 kg/m (ρ = 1.2, c_d A_f = 0.5 m²).
pub fn case_real_car() -> PlantParams {
    PlantParams {
        mass: 1900.0,
        air_density: 1.2,
        drag_coefficient: 0.25,
        frontal_area: 2.0,
        rolling_resistance: 0.01,
        ..PlantParams::car()
    }
}

/// Real-car battery power limits [W] (min, max): −50 kW regeneration, 150 kW traction.
/// The 2 Hz expressway copy peaks at −33 kW and +150 kW (`batt_power_W`); these are the
/// observed envelope rounded, not the car's rated limits.
pub const CASE_REAL_POWER: (f64, f64) = (-50_000.0, 150_000.0);

/// Reader options for the shipped battery-electric car logs (`data/logs/bev_motives_*`):
/// battery power from voltage × current (negative current = discharge), power as the input;
/// the chassis-dyno logs (`dyno`) add the second battery channel and are flat, the road logs
/// take the slope from their elevation column.
pub fn car_log_options(dyno: bool) -> crate::data::LogOptions {
    use crate::data::{LogColumns, LogOptions};
    LogOptions {
        columns: if dyno {
            LogColumns {
                voltage2: Some("batt_voltage2_V".into()),
                current2: Some("batt_current2_A".into()),
                ..Default::default()
            }
        } else {
            LogColumns::default()
        },
        power_from_voltage_current: true,
        input_kind: Some(crate::model::InputKind::Power),
        slope_from_elevation: !dyno,
        ..Default::default()
    }
}

/// Reader options for the shipped class-4 truck log (`data/logs/truck_isuzu_class4_road_5hz.csv`):
/// wheel speed [km/h]; as input the engine's shaft power P = T·ω [W] from the actual engine
/// torque [N·m] and the engine speed [rpm] (`powerFromTorqueSpeed`: gear changes, unknown here,
/// change the wheel torque but not the power); slope from the GPS altitude.
pub fn truck_log_options() -> crate::data::LogOptions {
    use crate::data::{LogColumns, LogOptions};
    LogOptions {
        columns: LogColumns {
            speed: Some("wheel_speed_kmh".into()),
            input: Some("eng_torque_actual_Nm".into()),
            engine_speed: Some("eng_speed_rpm".into()),
            ..Default::default()
        },
        input_kind: Some(crate::model::InputKind::Power),
        power_from_torque_speed: true,
        slope_from_elevation: true,
        ..Default::default()
    }
}
