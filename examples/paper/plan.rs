//! Case A (paper section 7.1, table TruckEnergy): T_min and the energy at slowdowns of
//! 0, 2.56, 7.7 and 12.8 %, by the default spatial method (with the Clarabel certificate on
//! the same problem) and by the paper's temporal SQP (with the gap to the convex reference),
//! side by side; plus case B by both.

use ecodrive::model::Efficiency;
use ecodrive::plan::{self, Limits, Method, PlanOptions, SweepOptions};
use ecodrive::presets::{self, CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX, CASE_A_PAPER_ENERGY};
use ecodrive::sim::PlantParams;
use serde_json::{json, Value};

/// Runs the planning study and returns it as JSON.
pub fn run() -> Value {
    let route = presets::case_a_route();
    let mut model = PlantParams::truck().true_model();
    model.efficiency = Efficiency {
        drive: 1.1,
        regen: 0.9,
    };
    let case_a = |method: Method| {
        let opts = SweepOptions {
            limits: Limits::symmetric(CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX),
            reference: true,
            method,
            ..SweepOptions::default()
        };
        sweep_json(&route, &model, &opts)
    };
    let case_a =
        json!({ "spatial": case_a(Method::Spatial), "temporal": case_a(Method::Temporal) });
    let case_b =
        json!({ "spatial": case_b(Method::Spatial), "temporal": case_b(Method::Temporal) });
    json!({ "caseA": case_a, "caseB": case_b })
}

fn sweep_json(
    route: &ecodrive::data::Route,
    model: &ecodrive::model::Model,
    opts: &SweepOptions,
) -> Value {
    match plan::sweep_final_time(route, model, opts, &mut |d, t| {
        eprintln!("case A ({:?}): {d}/{t}", opts.method)
    }) {
        Ok(s) => {
            let rows: Vec<Value> = s
                .rows
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    json!({
                        "slowdown": r.slowdown,
                        "finalTime": r.final_time,
                        "status": r.status,
                        "energyJ": r.energy,
                        "energyKwh": r.energy_kwh,
                        "relativeEnergy": r.relative_energy,
                        "paperRelativeEnergy": CASE_A_PAPER_ENERGY.get(i),
                        "peakPowerKw": r.peak_power / 1e3,
                        "peakPowerReduction": r.peak_power_reduction,
                        "iterations": r.iterations,
                        "solveTimeMs": r.solve_time_ms,
                        "referenceEnergyJ": r.plan.reference.map(|g| g.energy),
                        "gapToReference": r.gap,
                        "constraintViolation": r.plan.constraint_violation,
                    })
                })
                .collect();
            json!({ "minTime": s.min_time, "paperFinalTimes": [975.0, 1000.0, 1050.0, 1100.0], "rows": rows })
        }
        Err(e) => json!({ "error": e.to_string() }),
    }
}

fn case_b(method: Method) -> Value {
    let route_b = presets::case_b_route();
    let car = PlantParams::car().true_model();
    let lb = Limits {
        accel_max: presets::CASE_B_ACCEL_MAX,
        power_min: Some(presets::CASE_B_POWER.0),
        power_max: Some(presets::CASE_B_POWER.1),
        ..Limits::default()
    };
    match plan::minimum_time_by(&route_b, &car, &lb, 10.0, method) {
        Ok(mt) => {
            let at = |tf: f64| {
                plan::plan_speed(&route_b, &car, &PlanOptions { final_time: Some(tf), limits: lb, method, ..PlanOptions::default() })
                    .map(|p| json!({ "finalTime": tf, "status": p.status, "energyKwh": p.energy / 3.6e6, "peakPowerKw": p.peak_power / 1e3, "iterations": p.iterations, "solveTimeMs": p.solve_time_ms }))
                    .unwrap_or_else(|e| json!({ "error": e.to_string() }))
            };
            json!({
                "minTime": mt.time,
                "minTimeEnergyKwh": mt.plan.energy / 3.6e6,
                "atPaperTime": at(75.2_f64.max(mt.time)),
                "paper": { "finalTime": 75.2, "energyKwh": 0.181, "td3EnergyKwh": 0.197 },
            })
        }
        Err(e) => json!({ "error": e.to_string() }),
    }
}
