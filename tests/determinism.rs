//! Determinism (issue 22, item 5): the same inputs give bit-identical results, run after run.
//!
//! Each computation (the default fit, the EV preset fit on the shipped real log, minimum time,
//! a plan, a warm-started re-plan, a sweep, the closed loop) runs twice in this process, with
//! other work in between and once on another thread, and the two results must serialise to
//! the same JSON: serde_json writes each f64 as its shortest round-trip decimal, so equal text
//! is equal bits. Only the wall-clock fields (`solveTimeMs`) are removed first. The same
//! computations in wasm, through the npm package, are compared with these bit for bit by
//! `tests/js/determinism.test.mjs`, from the `target/determinism/native.json` this test writes.

use ecodrive::control::{design_controller, ControllerOptions, Reference};
use ecodrive::data::Log;
use ecodrive::estimate::{self, FitSpec};
use ecodrive::plan::{self, Limits, PlanOptions, SweepOptions};
use ecodrive::presets;
use ecodrive::sim::{self, LogGenOptions, SimRequest, TruthPlant};
use serde_json::Value;

/// The JSON of `v` without its wall-clock fields.
fn bits<T: serde::Serialize>(v: &T) -> String {
    fn strip(v: &mut Value) {
        match v {
            Value::Object(m) => {
                m.retain(|k, _| !k.ends_with("TimeMs") && !k.ends_with("time_ms"));
                m.values_mut().for_each(strip);
            }
            Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut j = serde_json::to_value(v).expect("serialisable");
    strip(&mut j);
    j.to_string()
}

/// Case A's truck, as `cases()` gives it to JS.
fn truck() -> TruthPlant {
    TruthPlant::Physical(presets::case_a_truck())
}

fn truck_log() -> Log {
    sim::generate_log(
        &truck(),
        &LogGenOptions {
            cycle: "wltc_class3b".into(),
            duration: 600.0,
            seed: 5,
            ..Default::default()
        },
    )
    .expect("log")
}

fn limits() -> Limits {
    Limits::symmetric(presets::CASE_A_ACCEL_MAX, presets::CASE_A_INPUT_MAX)
}

/// Every computation once; each entry is (name, JSON).
fn run_all() -> Vec<(&'static str, String)> {
    let log = truck_log();
    let fit = estimate::fit(&log, &FitSpec::default()).expect("fit");
    let model = fit.model.clone();
    let road = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/logs/bev_motives_road_027_expressway_2hz.csv"
    ))
    .expect("real log");
    let road = Log::parse(&road, &presets::car_log_options(false)).expect("parse");
    let ev = estimate::fit_ev(&road, &presets::car_real_preset()).expect("fit_ev");
    let route = presets::case_a_route();
    let mt = plan::minimum_time(&route, &model, &limits(), 10.0).expect("minimum time");
    let opts = PlanOptions {
        final_time: Some(1.05 * mt.time),
        limits: limits(),
        ..PlanOptions::default()
    };
    let p = plan::plan_speed(&route, &model, &opts).expect("plan");
    let warm = plan::plan_speed(
        &route,
        &model,
        &PlanOptions {
            final_time: Some(1.08 * mt.time),
            warm_start: p.node_speed.clone(),
            ..opts.clone()
        },
    )
    .expect("warm plan");
    let sweep = plan::sweep_final_time(
        &route,
        &model,
        &SweepOptions {
            limits: limits(),
            ..SweepOptions::default()
        },
        &mut |_, _| {},
    )
    .expect("sweep");
    let ctrl = design_controller(
        &model,
        &ControllerOptions {
            input_min: Some(-presets::CASE_A_INPUT_MAX),
            input_max: Some(presets::CASE_A_INPUT_MAX),
            ..ControllerOptions::default()
        },
    )
    .expect("controller");
    let reference = Reference::from_plan(&p, &route, &model, 0.1, None).expect("reference");
    let mut req = SimRequest::new(truck(), model, ctrl, reference);
    req.route = Some(route);
    req.noise_speed = 0.05;
    req.seed = 3;
    let trace = sim::simulate(&req).expect("simulate");
    vec![
        ("log", bits(&log)),
        ("fit", bits(&fit)),
        ("fitEv", bits(&ev)),
        ("minimumTime", bits(&mt)),
        ("plan", bits(&p)),
        ("warmPlan", bits(&warm)),
        ("sweep", bits(&sweep)),
        ("simulate", bits(&trace)),
    ]
}

#[test]
fn the_same_inputs_give_bit_identical_results_in_one_process_and_on_another_thread() {
    let first = run_all();
    // Other work in between (a different fit and plan), in case any state were carried over.
    let other = sim::generate_log(&TruthPlant::car(), &LogGenOptions::default()).expect("log");
    estimate::fit(&other, &FitSpec::default()).expect("other fit");
    let second = run_all();
    let third = std::thread::spawn(run_all).join().expect("thread");
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/target/determinism");
    std::fs::create_dir_all(dir).expect("target/determinism");
    let doc: Vec<String> = first.iter().map(|(k, v)| format!("\"{k}\":{v}")).collect();
    std::fs::write(
        format!("{dir}/native.json"),
        format!("{{{}}}", doc.join(",")),
    )
    .expect("native.json");
    for ((name, a), ((_, b), (_, c))) in first.iter().zip(second.iter().zip(&third)) {
        assert!(a.len() > 100, "{name}: {a}");
        assert!(a == b, "{name}: the second run differs from the first");
        assert!(a == c, "{name}: the run on another thread differs");
    }
}
