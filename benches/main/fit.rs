//! Fit time on 10 k and 100 k samples (median of a few runs; native only, std `Instant`).

use ecodrive::estimate::{fit, FitSpec};
use ecodrive::sim::{generate_log, LogGenOptions, PlantParams, TruthPlant};
use serde_json::{json, Value};
use std::time::Instant;

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

fn time_case(samples: usize, spec: &FitSpec, runs: usize, label: &str) -> Value {
    let plant = TruthPlant::Physical(PlantParams {
        motor_lag: 1.0,
        ..PlantParams::truck()
    });
    let opts = LogGenOptions {
        cycle: "wltc_class3b".into(),
        duration: (samples as f64 - 0.5) / 10.0,
        ..Default::default()
    };
    let log = match generate_log(&plant, &opts) {
        Ok(l) => l,
        Err(e) => return json!({"case": label, "error": e.to_string()}),
    };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let t0 = Instant::now();
        let r = fit(&log, spec);
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        last = Some(r);
    }
    let (iters, status, terms) = match last {
        Some(Ok(r)) => (
            json!(r.iterations),
            json!(r.status),
            json!(r.terms.iter().map(|t| t.name()).collect::<Vec<_>>()),
        ),
        Some(Err(e)) => (Value::Null, json!(e.to_string()), Value::Null),
        None => (Value::Null, Value::Null, Value::Null),
    };
    json!({
        "case": label,
        "samples": log.len(),
        "runs": runs,
        "medianMs": median(times.clone()),
        "allMs": times,
        "finalIterations": iters,
        "status": status,
        "terms": terms,
    })
}

/// Fit timings as JSON.
pub fn run() -> Value {
    let auto = FitSpec::default();
    let lag = FitSpec {
        input_lag: true.into(),
        ..Default::default()
    };
    json!([
        time_case(
            10_000,
            &auto,
            5,
            "automatic selection (PEM), truck Tm=1, WLTC 3b"
        ),
        time_case(10_000, &lag, 5, "automatic selection (PEM) with input lag"),
        time_case(
            100_000,
            &auto,
            3,
            "automatic selection (PEM), truck Tm=1, WLTC 3b"
        ),
        time_case(100_000, &lag, 3, "automatic selection (PEM) with input lag"),
    ])
}
