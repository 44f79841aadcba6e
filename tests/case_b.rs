//! Case B (paper section 7.2): the BMW i3 on the LongiControl track, ecodrive against the
//! committed DRL results of `bench/drl/results/` on the same simulator
//! (`bench/drl/test_parity.py` keeps the Python environment identical to `sim`).
//!
//! The DRL runs themselves are long and not part of the tests; what is tested is that ecodrive,
//! fitted from a short generated log, planned and tracked in the closed loop, beats the best
//! committed TD3 policy at that policy's final time by the margin, and that it needs
//! far less experience than the DRL runs to settle.
use ecodrive::{control, estimate, model::Model, plan, presets, sim};
use serde_json::Value;

/// A fit from the case B log of `samples` samples ([`presets::case_b_log_options`]).
fn fit(samples: usize, seed: u64) -> Model {
    let opts = presets::case_b_log_options(samples, seed);
    let log = sim::generate_log(&sim::TruthPlant::car(), &opts).unwrap();
    estimate::fit(&log, &estimate::FitSpec::default())
        .unwrap()
        .model
}

/// Plan at `tf`, track on the truth plant: the closed-loop metrics.
fn closed_loop(model: &Model, tf: f64) -> sim::Metrics {
    let route = presets::case_b_route();
    // The paper's comparison (section 7.2) is of its temporal SQP: method temporal.
    let opts = plan::PlanOptions {
        method: plan::Method::Temporal,
        ..presets::case_b_plan_options(tf)
    };
    let p = plan::plan_speed(&route, model, &opts).unwrap();
    assert_eq!(p.status, plan::PlanStatus::Optimal, "T_f = {tf}");
    let copts = control::ControllerOptions {
        input_min: Some(presets::CASE_B_POWER.0),
        input_max: Some(presets::CASE_B_POWER.1),
        ..Default::default()
    };
    let ctrl = control::design_controller(model, &copts).unwrap();
    let reference = control::Reference::from(plan::resample(&p, &route, model, ctrl.h).unwrap());
    let mut req = sim::SimRequest::new(sim::TruthPlant::car(), model.clone(), ctrl, reference);
    req.route = Some(route);
    let tr = sim::simulate(&req).unwrap();
    assert_eq!(tr.status, sim::TraceStatus::Completed);
    tr.metrics
}

/// The finished DRL runs committed under `bench/drl/results/` for `algo` at ζ_energy = 0.5.
fn drl_runs(algo: &str) -> Vec<Value> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/bench/drl/results");
    let mut out = vec![];
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with(&format!("{algo}_zeta0.5_seed")) && name.ends_with(".json") {
            let v: Value = serde_json::from_str(&std::fs::read_to_string(e.path()).unwrap())
                .unwrap_or_else(|err| panic!("{name}: {err}"));
            if v["finished"].as_bool() == Some(true) {
                out.push(v);
            }
        }
    }
    out
}

#[test]
fn ecodrive_beats_the_best_td3_policy_by_8_percent_at_its_final_time() {
    let runs = drl_runs("td3");
    assert!(!runs.is_empty(), "no finished TD3 result committed");
    let best = runs
        .iter()
        .filter(|r| r["final"]["completed"].as_bool() == Some(true))
        .min_by(|a, b| {
            let e = |r: &Value| r["final"]["energyKwh"].as_f64().unwrap();
            e(a).total_cmp(&e(b))
        })
        .expect("a TD3 policy that completes the track");
    let (e_drl, t_drl) = (
        best["final"]["energyKwh"].as_f64().unwrap(),
        best["final"]["finalTime"].as_f64().unwrap(),
    );
    let model = fit(1000, 1);
    // The resampled reference starts and ends with half segments from and to rest, which the
    // closed loop realises about 1.8 s slower than the plan's T_f (README, plan::resample):
    // lower T_f by the measured overrun so that the realised time is not above the policy's.
    let mut tf = t_drl;
    let mut m = closed_loop(&model, tf);
    for _ in 0..4 {
        if m.final_time <= t_drl + 0.1 {
            break;
        }
        tf -= m.final_time - t_drl;
        m = closed_loop(&model, tf);
    }
    let ours = m.energy / 3.6e6;
    println!(
        "TD3 {e_drl:.4} kWh at {t_drl:.1} s; ecodrive {ours:.4} kWh at {:.1} s (plan T_f {tf:.1})",
        m.final_time
    );
    assert!(m.final_time <= t_drl + 0.1, "{}", m.final_time);
    assert!(ours <= 0.92 * e_drl, "{ours} vs {e_drl}");
    assert!(m.max_limit_excess * 3.6 <= 1.0, "{}", m.max_limit_excess);
}

#[test]
fn a_200_sample_log_is_enough_where_the_drl_runs_need_50_000_steps() {
    let t_ref = 75.2; // the paper's case B final time
    let best = closed_loop(&fit(3000, 1), t_ref).energy;
    for seed in 1..=3 {
        let e = closed_loop(&fit(200, seed), t_ref).energy;
        assert!((e / best - 1.0).abs() <= 0.01, "seed {seed}: {e} vs {best}");
    }
    // The DRL side: its evaluations are not all within 1 % of the final energy before
    // 20 000 = 100 × 200 steps, for every committed run.
    for algo in ["td3", "sac"] {
        for r in drl_runs(algo) {
            let curve = r["learningCurve"].as_array().unwrap();
            let last = curve.last().unwrap()["energyKwh"].as_f64().unwrap();
            let settled_by_20k = curve
                .iter()
                .filter(|p| p["timesteps"].as_f64().unwrap() >= 20_000.0)
                .all(|p| {
                    p["completed"].as_bool() == Some(true)
                        && (p["energyKwh"].as_f64().unwrap() / last - 1.0).abs() <= 0.01
                });
            assert!(!settled_by_20k, "{algo} seed {}", r["seed"]);
        }
    }
}
