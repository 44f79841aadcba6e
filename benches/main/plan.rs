//! Plan time and iterations for N = 200, 1 000 and 5 000 segments (case A truck on a route
//! scaled to N × 10 m with the case A slope and signs repeated), at T_f = 1.05 T_min.
//!
//! The default plan (`planMs`) is the minimum time, the two reference SOCPs (the SQP's warm
//! start and the gap) and the SQP. `referenceMs` times `method: "reference"` (the minimum time
//! and the same two SOCPs) through the public API, so `sqpMs` = `planMs` − `referenceMs` is
//! the SQP's share.

use ecodrive::plan::{self, Limits, PlanOptions};
use ecodrive::presets::{self, CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX, CASE_A_SIGNS};
use ecodrive::sim::PlantParams;
use serde_json::{json, Value};
use web_time::Instant;

/// Runs the planning benchmark and returns it as JSON.
pub fn run() -> Value {
    let model = PlantParams::truck().true_model();
    let limits = Limits::symmetric(CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX);
    let mut rows = vec![];
    for n in [200usize, 1000, 5000] {
        let length = n as f64 * 10.0;
        let signs: Vec<(f64, f64)> = CASE_A_SIGNS
            .iter()
            .map(|&(x, l)| (x * length / 20_000.0, l))
            .collect();
        let route = presets::route_from_signs(length, &signs, presets::case_a_slope, 10.0);
        let t0 = Instant::now();
        let mt = plan::minimum_time(&route, &model, &limits, 10.0);
        let min_ms = t0.elapsed().as_secs_f64() * 1e3;
        let Ok(mt) = mt else {
            rows.push(json!({ "segments": n, "error": "minimum time failed" }));
            continue;
        };
        let base = PlanOptions {
            final_time: Some(1.05 * mt.time),
            limits,
            ..PlanOptions::default()
        };
        let timed = |opts: &PlanOptions| {
            let t1 = Instant::now();
            let p = plan::plan_speed(&route, &model, opts);
            (p, t1.elapsed().as_secs_f64() * 1e3)
        };
        let (p, ms) = timed(&base);
        let (r, ref_ms) = timed(&PlanOptions {
            method: plan::Method::Reference,
            ..base.clone()
        });
        rows.push(match (p, r) {
            (Ok(p), Ok(_)) => json!({
                "segments": p.v.len(),
                "minTimeMs": min_ms,
                "planMs": ms,
                "iterations": p.iterations,
                "status": p.status,
                "gap": p.reference.map(|r| r.gap),
                "referenceMs": ref_ms,
                "sqpMs": ms - ref_ms,
            }),
            (Err(e), _) | (_, Err(e)) => {
                json!({ "segments": n, "error": e.to_string() })
            }
        });
    }
    json!(rows)
}
