//! Closed-loop tracking benchmark on case A: control steps per second of
//! [`ecodrive::sim::simulate`] (feedforward + scheduled LQ PI + anti-windup, truck plant with
//! T_m = 1 s integrated by RK4, route slope and limits), native only.

use ecodrive::control::{design_controller, ControllerOptions, Reference};
use ecodrive::data::Route;
use ecodrive::presets::{case_a_route, CASE_A_INPUT_MAX};
use ecodrive::sim::{simulate, SimRequest, TruthPlant};
use serde_json::json;
use std::time::Instant;

/// A limit-respecting reference: v ≤ limit − 1 m/s, |v̇| ≤ 0.5 m/s² (forward/backward passes
/// on a 1 m grid), mapped to time and resampled at h = 0.1 s.
fn reference(route: &Route) -> Reference {
    let n = route.length() as usize + 1;
    let mut v: Vec<f64> = (0..n).map(|i| route.limit_at(i as f64) - 1.0).collect();
    v[0] = 0.0;
    v[n - 1] = 0.0;
    for i in 1..n {
        v[i] = v[i].min((v[i - 1] * v[i - 1] + 1.0).sqrt());
    }
    for i in (0..n - 1).rev() {
        v[i] = v[i].min((v[i + 1] * v[i + 1] + 1.0).sqrt());
    }
    let mut ts = vec![0.0; n];
    for i in 1..n {
        ts[i] = ts[i - 1] + 2.0 / (v[i] + v[i - 1]);
    }
    let m = (ts[n - 1] / 0.1).ceil() as usize + 1;
    let mut j = 0;
    let t: Vec<f64> = (0..m).map(|k| k as f64 * 0.1).collect();
    let vs = t
        .iter()
        .map(|&t| {
            while j + 2 < n && ts[j + 1] <= t {
                j += 1;
            }
            let w = ((t - ts[j]) / (ts[j + 1] - ts[j])).clamp(0.0, 1.0);
            v[j] + w * (v[j + 1] - v[j])
        })
        .collect();
    Reference::from_speed(t, vs, 0.0, Some(route)).expect("valid reference")
}

/// Runs the benchmark; returns `{ "track": { stepsPerSecond, ... } }`.
pub fn run() -> serde_json::Value {
    let route = case_a_route();
    let model = ecodrive::sim::PlantParams::truck().true_model();
    let controller = design_controller(
        &model,
        &ControllerOptions {
            input_min: Some(-CASE_A_INPUT_MAX),
            input_max: Some(CASE_A_INPUT_MAX),
            ..Default::default()
        },
    )
    .expect("valid design");
    let design_start = Instant::now();
    let reps_design = 200;
    for _ in 0..reps_design {
        std::hint::black_box(design_controller(&model, &ControllerOptions::default()).ok());
    }
    let design_s = design_start.elapsed().as_secs_f64() / reps_design as f64;
    let mut req = SimRequest::new(TruthPlant::truck(), model, controller, reference(&route));
    req.route = Some(route);
    let mut out = serde_json::Map::new();
    // The default (4 sub-steps, the target's figure), and 10 and 1 for the trade-off.
    let default_substeps = req.substeps;
    for substeps in [default_substeps, 10, 1] {
        req.substeps = substeps;
        let first = simulate(&req).expect("valid request");
        let steps = first.t.len();
        let reps = 20;
        let start = Instant::now();
        for _ in 0..reps {
            std::hint::black_box(simulate(&req).ok());
        }
        let secs = start.elapsed().as_secs_f64() / reps as f64;
        out.insert(
            if substeps == default_substeps {
                "default".to_string()
            } else {
                format!("substeps{substeps}")
            },
            json!({
                "substeps": substeps,
                "controlSteps": steps,
                "secondsPerRun": secs,
                "stepsPerSecond": steps as f64 / secs,
                "rk4StepsPerSecond": (steps * substeps) as f64 / secs,
                "rmsError": first.metrics.rms_error,
                "energyKWh": first.metrics.energy / 3.6e6,
            }),
        );
    }
    out.insert("designSeconds".into(), json!(design_s));
    json!({ "track": out })
}
