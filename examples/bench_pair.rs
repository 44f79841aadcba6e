//! The native half of the wasm/native benchmark pair (`make bench` runs it and
//! `benches/node.mjs`, which times the same calls through `pkg/` in Node).
//! Cases: fit of a 10 000-sample truck log (WLTC 3b, motor lag 1 s, default options: automatic
//! selection with the lag candidate), the same fit of a 100 000-sample log (issue 20's target:
//! ≤ 300 ms in wasm, median of [`RUNS_100K`]) and a case A plan on a 100 m grid (N = 200) at
//! 1.05 T_min. Prints JSON with median milliseconds.
use ecodrive::{estimate, plan, presets, sim};
use std::time::Instant;

/// Calls per benchmark (the median is reported; `benches/node.mjs` makes as many, after one
/// untimed warm-up call).
const RUNS: usize = 9;
/// Calls of the 100 000-sample fit (the median of 5).
const RUNS_100K: usize = 5;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let log = sim::generate_log(
        &sim::TruthPlant::truck(),
        &sim::LogGenOptions {
            cycle: "wltc_class3b".into(),
            duration: 1000.0,
            seed: 1,
            ..Default::default()
        },
    )?;
    let mut fit_ms = vec![];
    let mut model = None;
    for _ in 0..RUNS {
        let t0 = Instant::now();
        let f = estimate::fit(&log, &estimate::FitSpec::default())?;
        fit_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        model = Some(f.model);
    }
    let model = model.ok_or("no fit")?;
    let long = sim::generate_log(
        &sim::TruthPlant::truck(),
        &sim::LogGenOptions {
            cycle: "wltc_class3b".into(),
            duration: 9999.95,
            seed: 1,
            ..Default::default()
        },
    )?;
    let mut fit_100k_ms = vec![];
    for _ in 0..RUNS_100K {
        let t0 = Instant::now();
        estimate::fit(&long, &estimate::FitSpec::default())?;
        fit_100k_ms.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    let route = presets::case_a_route();
    let limits = plan::Limits::symmetric(presets::CASE_A_ACCEL_MAX, presets::CASE_A_INPUT_MAX);
    let tmin = plan::minimum_time(&route, &model, &limits, 100.0)?.time;
    let mut plan_ms = vec![];
    for _ in 0..RUNS {
        let t0 = Instant::now();
        plan::plan_speed(
            &route,
            &model,
            &plan::PlanOptions {
                final_time: Some(1.05 * tmin),
                limits,
                spacing: 100.0,
                ..Default::default()
            },
        )?;
        plan_ms.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    println!(
        "{}",
        serde_json::json!({
            "fitMs": median(fit_ms),
            "fit100kMs": median(fit_100k_ms),
            "planMs": median(plan_ms),
            "samples": log.len(),
            "samples100k": long.len(),
        })
    );
    Ok(())
}
