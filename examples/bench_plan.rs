//! The planner benchmark, native half (`make bench` runs it, then `benches/plan.mjs` times the
//! same calls through `pkg/` in Node). Usage:
//! `cargo run --release --example bench_plan -- <inputs.json>`: writes the cases' inputs
//! (routes, models, limits, final times) to `inputs.json` and prints the native timings as
//! JSON. Every figure is the median of `RUNS` calls after one warm-up call.
//!
//! Cases (issue 17's targets in brackets):
//! * `caseA20`: the case A truck at 20 m (N = 1 000) at 1.05 T_min [≤ 5 ms native, ≤ 10 ms
//!   wasm], and its minimum time [≤ 2 ms native];
//! * `scaling`: the 805 km US long-haul truck route (data/routes, 90 km/h) cut to 20, 100,
//!   200 km and whole, at 20 m (N = 1 000, 5 000, 10 000, 40 000) at 1.05 T_min [time per
//!   segment grows ≤ 2×; 40 000 segments ≤ 0.5 s wasm];
//! * `sweep30`: case A at 10 m, 30 final times (slowdowns 0 … 29 %), each row warm-started
//!   from the previous [≤ 150 ms wasm in all];
//! * `carReal`: the EV preset fitted on the expressway 027 log, on the carReal route at 10 m,
//!   slowdowns 2.56 … 12.8 % [every plan optimal, ≤ 20 ms wasm each].

use ecodrive::data::{Log, Route, RouteOptions};
use ecodrive::model::Model;
use ecodrive::plan::{self, Limits, PlanOptions, SweepOptions};
use ecodrive::{estimate, presets};
use serde_json::{json, Value};
use std::time::Instant;

/// Timed calls per figure (after one untimed warm-up).
const RUNS: usize = 9;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median wall time [ms] of `f` over RUNS calls after a warm-up, with the last result.
fn timed<T>(mut f: impl FnMut() -> T) -> (f64, T) {
    let mut last = f();
    let mut ms = Vec::with_capacity(RUNS);
    for _ in 0..RUNS {
        let t0 = Instant::now();
        last = f();
        ms.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    (median(ms), last)
}

fn read(path: &str) -> Result<String, Box<dyn std::error::Error>> {
    Ok(std::fs::read_to_string(path)?)
}

/// The long-haul route cut to `km` (whole when `None`), 90 km/h everywhere.
fn longhaul(km: Option<f64>) -> Result<Route, Box<dyn std::error::Error>> {
    let text = read("data/routes/us_longhaul_truck_fastsim_grade_100m.csv")?;
    let mut lines = vec![];
    for (i, l) in text.lines().enumerate() {
        let keep = i == 0
            || km.is_none_or(|k| {
                l.split(',')
                    .next()
                    .and_then(|x| x.parse::<f64>().ok())
                    .is_some_and(|x| x <= k * 1000.0)
            });
        if keep {
            lines.push(l);
        }
    }
    let opts: RouteOptions = serde_json::from_value(json!({
        "columns": { "x": "distance_m", "slope": "grade" },
        "slopeUnit": "fraction",
        "constantSpeedLimit": 25.0,
    }))?;
    Ok(Route::parse(&lines.join("\n"), &opts)?)
}

fn plan_case(
    name: &str,
    route: &Route,
    model: &Model,
    limits: Limits,
    spacing: f64,
    slowdown: f64,
) -> Result<(Value, Value), Box<dyn std::error::Error>> {
    let (min_ms, mt) = timed(|| plan::minimum_time(route, model, &limits, spacing));
    let tmin = mt?.time;
    let opts = PlanOptions {
        final_time: Some((1.0 + slowdown) * tmin),
        limits,
        spacing,
        ..PlanOptions::default()
    };
    let (ms, p) = timed(|| plan::plan_speed(route, model, &opts));
    let p = p?;
    let out = json!({
        "name": name, "segments": p.v.len(), "slowdown": slowdown, "minTimeMs": min_ms,
        "planMs": ms, "msPerSegment": ms / p.v.len() as f64, "status": p.status,
        "iterations": p.iterations, "energy": p.energy, "minTime": tmin,
    });
    let input = json!({
        "name": name, "route": route, "model": model, "limits": limits, "spacing": spacing,
        "finalTime": (1.0 + slowdown) * tmin,
    });
    Ok((out, input))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let inputs_path = std::env::args()
        .nth(1)
        .unwrap_or("target/bench/plan_inputs.json".into());
    let truck = presets::case_a_truck().true_model();
    let truck_limits = Limits::symmetric(presets::CASE_A_ACCEL_MAX, presets::CASE_A_INPUT_MAX);
    let case_a = presets::case_a_route();
    let mut plans = vec![];
    let mut inputs = vec![];
    let (p, i) = plan_case("caseA20", &case_a, &truck, truck_limits, 20.0, 0.05)?;
    plans.push(p);
    inputs.push(i);
    for km in [Some(20.0), Some(100.0), Some(200.0), None] {
        let route = longhaul(km)?;
        let name = format!("longhaul{}", km.map_or("805".into(), |k| format!("{k}")));
        let (p, i) = plan_case(&name, &route, &truck, truck_limits, 20.0, 0.05)?;
        plans.push(p);
        inputs.push(i);
    }
    // The sweep: 30 final times of case A at 10 m.
    let slowdowns: Vec<f64> = (0..30).map(|i| 0.01 * i as f64).collect();
    let sweep_opts = SweepOptions {
        slowdowns: slowdowns.clone(),
        limits: truck_limits,
        spacing: 10.0,
        ..SweepOptions::default()
    };
    let (sweep_ms, sweep) =
        timed(|| plan::sweep_final_time(&case_a, &truck, &sweep_opts, &mut |_, _| {}));
    let sweep = sweep?;
    let statuses: Vec<_> = sweep.rows.iter().map(|r| r.status).collect();
    let iterations: Vec<_> = sweep.rows.iter().map(|r| r.iterations).collect();
    // The carReal EV: the preset fitted on expressway 027, on the carReal route at 10 m.
    let road = Log::parse(
        &read("data/logs/bev_motives_road_027_expressway_2hz.csv")?,
        &presets::car_log_options(false),
    )?;
    let ev = estimate::fit_ev(&road, &presets::car_real_preset())?.model;
    let car = presets::all()
        .into_iter()
        .find(|c| c.id == "carReal")
        .ok_or("no carReal case")?;
    let car_limits = Limits {
        accel_max: car.accel_max,
        input_min: Some(car.input_limits.0),
        input_max: Some(car.input_limits.1),
        ..Limits::default()
    };
    let mut car_rows = vec![];
    for s in [0.0256, 0.05, 0.077, 0.1, 0.128] {
        let (p, i) = plan_case("carReal", &car.route, &ev, car_limits, 10.0, s)?;
        car_rows.push(p);
        inputs.push(i);
    }
    std::fs::write(
        &inputs_path,
        serde_json::to_string(&json!({
            "plans": inputs,
            "sweep": { "route": case_a, "model": truck, "options": sweep_opts },
        }))?,
    )?;
    println!(
        "{}",
        serde_json::to_string_pretty(&json!({
            "plans": plans,
            "sweep30": { "ms": sweep_ms, "rows": slowdowns.len(), "statuses": statuses,
                          "iterations": iterations },
            "carReal": car_rows,
        }))?
    );
    Ok(())
}
