//! `paper -- bus`: the real bus route 185 (TUMFTM/Eco-Driving) with its 34 signals and 28
//! stops with dwell: the recorded run's energy on the source's bus model (the planner's own
//! energy function), the plan at the recorded run's total time and at the least time the
//! signals and stops allow, the saving, stops at red and solve times.

use ecodrive::plan::{minimum_time, plan_speed, trajectory_energy, Plan, PlanOptions};
use ecodrive::presets::bus185::{bus185_limits, bus185_model, bus185_recorded, bus185_route};
use serde_json::{json, Value};

const KWH: f64 = 1.0 / 3.6e6;

/// Signals the plan passes at (near) standstill, not at a bus stop.
fn stops_at_red(plan: &Plan) -> usize {
    plan.signals.iter().filter(|c| c.speed < 0.1).count()
}

fn summary(plan: &Plan, plain: Option<&Plan>) -> Value {
    json!({
        "status": plan.status,
        "finalTime": plan.final_time,
        "energyKwh": plan.energy * KWH,
        "lowerBoundNoSignalsKwh": plain.map(|p| p.energy * KWH),
        "signalsOnGreen": plan.signals.iter().filter(|c| c.on_green).count(),
        "signals": plan.signals.len(),
        "stopsAtRed": stops_at_red(plan),
        "signalSearch": plan.signal_search,
        "solveTimeMs": plan.solve_time_ms,
        "reason": plan.reason,
    })
}

pub fn run() -> Value {
    let route = bus185_route();
    let model = bus185_model();
    let rec = bus185_recorded();
    let limits = bus185_limits();
    let spacing = 10.0;
    let recorded_energy = trajectory_energy(&route, &model, &rec.x, &rec.v).expect("recorded run");
    let t_rec = rec.t[rec.t.len() - 1];
    let plain_route = ecodrive::data::Route {
        signals: Vec::new(),
        ..route.clone()
    };
    let opts = |tf: Option<f64>| PlanOptions {
        final_time: tf,
        limits,
        spacing,
        ..PlanOptions::default()
    };
    let at_rec = plan_speed(&route, &model, &opts(Some(t_rec))).expect("plan");
    let plain = plan_speed(&plain_route, &model, &opts(Some(t_rec))).expect("plan");
    let tmin = minimum_time(&route, &model, &limits, spacing).expect("minimum time");
    let saving = 1.0 - at_rec.energy / recorded_energy;
    json!({
        "study": "bus",
        "source": "TUMFTM/Eco-Driving Route185 (Singapore), bus of Input/constants.m",
        "route": {
            "lengthM": route.length(),
            "signals": route.signals.len(),
            "stopsWithDwell": route.stops.len(),
            "totalDwellS": route.stops.iter().map(|s| s.dwell).sum::<f64>(),
        },
        "recorded": {
            "timeS": t_rec,
            "energyKwh": recorded_energy * KWH,
            "distanceM": rec.x[rec.x.len() - 1],
        },
        "planAtRecordedTime": summary(&at_rec, Some(&plain)),
        "savingPercent": 100.0 * saving,
        "minimumTime": {
            "timeS": tmin.time,
            "plan": summary(&tmin.plan, None),
        },
    })
}
