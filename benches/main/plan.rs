//! Plan time and iterations for N = 200, 1 000 and 5 000 segments (case A truck on a route
//! scaled to N × 10 m with the case A slope and signs repeated), at T_f = 1.05 T_min.

use ecodrive::cases::{self, CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX, CASE_A_SIGNS};
use ecodrive::plan::{self, Limits, PlanOptions};
use ecodrive::sim::TruckParams;
use serde_json::{json, Value};
use web_time::Instant;

/// Runs the planning benchmark and returns it as JSON.
pub fn run() -> Value {
    let model = TruckParams::default().true_model();
    let limits = Limits::symmetric(CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX);
    let mut rows = vec![];
    for n in [200usize, 1000, 5000] {
        let length = n as f64 * 10.0;
        let signs: Vec<(f64, f64)> = CASE_A_SIGNS
            .iter()
            .map(|&(x, l)| (x * length / 20_000.0, l))
            .collect();
        let route = cases::route_from_signs(length, &signs, cases::case_a_slope, 10.0);
        let t0 = Instant::now();
        let mt = plan::minimum_time(&route, &model, &limits, 10.0);
        let min_ms = t0.elapsed().as_secs_f64() * 1e3;
        let Ok(mt) = mt else {
            rows.push(json!({ "segments": n, "error": "minimum time failed" }));
            continue;
        };
        {
            let t1 = Instant::now();
            let p = plan::plan_speed(
                &route,
                &model,
                &PlanOptions {
                    final_time: Some(1.05 * mt.time),
                    limits,
                    ..PlanOptions::default()
                },
            );
            let ms = t1.elapsed().as_secs_f64() * 1e3;
            rows.push(match p {
                Ok(p) => json!({
                    "segments": p.v.len(),
                    "minTimeMs": min_ms,
                    "planMs": ms,
                    "iterations": p.iterations,
                    "status": p.status,
                    "gap": p.reference.map(|r| r.gap),
                }),
                Err(e) => json!({ "segments": n, "error": e.to_string() }),
            });
        }
    }
    json!(rows)
}
