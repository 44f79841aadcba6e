//! `paper -- case-b`: the BMW i3 on the LongiControl track against the DRL policies trained by
//! `bench/drl/` (paper section 7.2, table sensitivity), on the same simulator.
//!
//! ecodrive fits θ from a short generated log, plans with T_f equal to each DRL policy's final
//! time, tracks the plan in the closed loop and reports the realised battery energy (η = 1.1 /
//! 0.9, the same as the DRL environment, which `bench/drl/test_parity.py` keeps identical).
//! Data efficiency: fits from logs of 50 … 3000 samples (3 seeds) against the DRL learning curves.
use ecodrive::{control, estimate, plan, presets, sim};
use serde_json::{json, Value};

/// Fits the car from the case B log of `samples` samples ([`presets::case_b_log_options`]).
fn fit(samples: usize, seed: u64) -> Result<estimate::FitReport, String> {
    let opts = presets::case_b_log_options(samples, seed);
    let log = sim::generate_log(&sim::TruthPlant::car(), &opts).map_err(|e| e.to_string())?;
    estimate::fit(&log, &estimate::FitSpec::default()).map_err(|e| e.to_string())
}

/// The paper's comparison (section 7.2) is of its temporal SQP, so ecodrive plans by it here
/// (as `tests/case_b.rs` does).
const METHOD: plan::Method = plan::Method::Temporal;

/// The plan options of the comparison at `tf`.
fn plan_options(tf: f64) -> plan::PlanOptions {
    plan::PlanOptions {
        method: METHOD,
        ..presets::case_b_plan_options(tf)
    }
}

/// The least final time of the track for `model` within the case B limits.
fn min_time(model: &ecodrive::model::Model) -> Option<f64> {
    let opts = plan_options(0.0);
    let route = presets::case_b_route();
    plan::minimum_time_by(&route, model, &opts.limits, opts.spacing, METHOD)
        .ok()
        .map(|m| m.time)
}

/// Plans at `tf` and tracks in the closed loop: (planned kWh, realised kWh, realised time, max excess km/h).
fn ours(model: &ecodrive::model::Model, tf: f64) -> Result<(f64, f64, f64, f64, String), String> {
    let route = presets::case_b_route();
    let opts = plan_options(tf);
    let p = plan::plan_speed(&route, model, &opts).map_err(|e| format!("plan: {e}"))?;
    if p.status == plan::PlanStatus::Infeasible {
        return Err(format!(
            "infeasible at T_f = {tf} s (minimum time {:.1} s with the fitted model)",
            p.min_time.unwrap_or(f64::NAN)
        ));
    }
    let copts = control::ControllerOptions {
        input_min: Some(presets::CASE_B_POWER.0),
        input_max: Some(presets::CASE_B_POWER.1),
        ..Default::default()
    };
    let ctrl = control::design_controller(model, &copts).map_err(|e| format!("controller: {e}"))?;
    let reference = control::Reference::from(
        plan::resample(&p, &route, model, ctrl.h).map_err(|e| format!("resample: {e}"))?,
    );
    let mut req = sim::SimRequest::new(sim::TruthPlant::car(), model.clone(), ctrl, reference);
    req.route = Some(route);
    let tr = sim::simulate(&req).map_err(|e| format!("simulate: {e}"))?;
    Ok((
        p.energy / 3.6e6,
        tr.metrics.energy / 3.6e6,
        tr.metrics.final_time,
        tr.metrics.max_limit_excess * 3.6,
        format!("{:?}", p.status),
    ))
}

/// [`ours`] with the plan's T_f lowered until the closed loop's realised time is within 0.1 s
/// of `target` (never above it by more): the resampled reference drives the first and last
/// half segments from and to rest, which takes longer than the plan's segment-mean speeds
/// (`plan::resample`), so comparing at the same *realised* time is the fair comparison.
/// Returns the tuple of [`ours`] plus the plan's T_f.
#[allow(clippy::type_complexity)]
fn ours_at_realised_time(
    model: &ecodrive::model::Model,
    target: f64,
) -> Option<(f64, f64, f64, f64, String, f64)> {
    let mut tf = target;
    let mut best = None;
    for _ in 0..5 {
        let Ok(r) = ours(model, tf) else { break };
        let over = r.2 - target;
        best = Some((r.0, r.1, r.2, r.3, r.4, tf));
        if over <= 0.1 {
            break;
        }
        tf -= over;
    }
    best
}

fn drl_results() -> Vec<Value> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/bench/drl/results");
    let mut out = vec![];
    if let Ok(rd) = std::fs::read_dir(dir) {
        let mut paths: Vec<_> = rd.flatten().map(|e| e.path()).collect();
        paths.sort();
        for p in paths {
            if p.extension().and_then(|e| e.to_str()) != Some("json") {
                continue;
            }
            if let Some(v) = std::fs::read_to_string(&p)
                .ok()
                .and_then(|s| serde_json::from_str::<Value>(&s).ok())
            {
                // Only training runs (ecodrive's own output also lives in this folder).
                if v.get("learningCurve").is_some() {
                    out.push(v);
                }
            }
        }
    }
    out
}

/// Least training steps after which every evaluation is within 1 % of the run's final energy.
fn drl_steps_to_1pct(run: &Value) -> Option<f64> {
    let curve = run["learningCurve"].as_array()?;
    let last = curve.last()?["energyKwh"].as_f64()?;
    let mut steps = None;
    for pt in curve.iter().rev() {
        let ok = pt["completed"].as_bool() == Some(true)
            && pt["energyKwh"]
                .as_f64()
                .is_some_and(|e| (e / last - 1.0).abs() <= 0.01);
        if !ok {
            break;
        }
        steps = pt["timesteps"].as_f64();
    }
    steps
}

/// Runs the comparison and returns its JSON.
pub fn run() -> Value {
    let truth = presets::case_b_car().true_model();
    let base = fit(1000, 1);
    let base = match base {
        Ok(b) => b,
        Err(e) => return json!({ "error": format!("the car fit failed: {e}") }),
    };
    let mut table = vec![];
    for r in drl_results() {
        let fin = &r["final"];
        let (Some(e), Some(t)) = (fin["energyKwh"].as_f64(), fin["finalTime"].as_f64()) else {
            // A policy that never reaches the end of the track within the episode (TD3 can
            // collapse to standing still): reported, with nothing to compare at.
            table.push(json!({
                "algo": r["algo"], "zetaEnergy": r["zetaEnergy"], "seed": r["seed"], "steps": r["steps"],
                "completed": false,
                "error": format!("the final policy does not complete the track within {} steps of {} s",
                                 fin["steps"], 0.1),
            }));
            continue;
        };
        let row = match ours_at_realised_time(&base.model, t) {
            Some((planned, realised, time, excess, status, plan_tf)) => json!({
                "algo": r["algo"], "zetaEnergy": r["zetaEnergy"], "seed": r["seed"], "steps": r["steps"],
                "drlEnergyKwh": e, "drlTime": t, "drlMaxExcessKmh": fin["maxSpeedExcessKmh"],
                "oursPlannedKwh": planned, "oursRealisedKwh": realised, "oursTime": time,
                "oursMaxExcessKmh": excess, "planStatus": status, "oursPlanFinalTime": plan_tf,
                "savingPercent": 100.0 * (1.0 - realised / e),
                "drlStepsTo1Percent": drl_steps_to_1pct(&r),
            }),
            None => {
                // e.g. a policy faster than the least time within the limits: it speeds.
                let why = ours(&base.model, t).err().unwrap_or_default();
                json!({ "algo": r["algo"], "zetaEnergy": r["zetaEnergy"], "seed": r["seed"], "steps": r["steps"],
                        "drlEnergyKwh": e, "drlTime": t, "drlMaxExcessKmh": fin["maxSpeedExcessKmh"],
                        "oursMinTime": min_time(&base.model),
                        "error": format!("no plan within the limits at the policy's time: {why}") })
            }
        };
        table.push(row);
    }
    // Data efficiency at the paper's T = 75.2 s.
    let t_ref = 75.2;
    let mut eff = vec![];
    for &n in &[50usize, 100, 200, 500, 1000, 3000] {
        let mut energies = vec![];
        let mut errs = vec![];
        let mut errors: Vec<String> = vec![];
        let mut min_times = vec![];
        for seed in 1..=3u64 {
            match fit(n, seed) {
                Err(e) => errors.push(format!("seed {seed}: {e}")),
                Ok(f) => {
                    min_times.push(min_time(&f.model));
                    let err = f
                        .terms
                        .iter()
                        .zip(&f.theta)
                        .filter_map(|(t, th)| truth.coefficient(*t).map(|tv| (th / tv - 1.0).abs()))
                        .fold(0.0, f64::max);
                    errs.push(100.0 * err);
                    match ours(&f.model, t_ref) {
                        Ok((_, realised, ..)) => energies.push(realised),
                        Err(e) => errors.push(format!("seed {seed}: {e}")),
                    }
                }
            }
        }
        let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
        eff.push(
            json!({ "samples": n, "realisedEnergyKwh": energies, "meanEnergyKwh": mean(&energies),
                         "maxThetaErrorPercent": errs, "minTimes": min_times, "errors": errors }),
        );
    }
    let best = eff
        .last()
        .and_then(|r| r["meanEnergyKwh"].as_f64())
        .unwrap_or(f64::NAN);
    let ours_steps = eff
        .iter()
        .find(|r| {
            r["realisedEnergyKwh"].as_array().is_some_and(|a| {
                a.len() == 3
                    && a.iter()
                        .all(|e| e.as_f64().is_some_and(|e| (e / best - 1.0).abs() <= 0.01))
            })
        })
        .and_then(|r| r["samples"].as_u64());
    json!({
        "case": "B (BMW i3, LongiControl track, 1000 m)",
        "method": METHOD,
        "paper": { "oursKwh": 0.181, "td3Kwh": 0.197, "time": 75.2, "drlStepsToMatch": 50000 },
        "fit": { "samples": 1000, "terms": base.terms, "theta": base.theta, "fitPercent": base.fit_percent },
        "comparison": table,
        "dataEfficiency": { "finalTime": t_ref, "rows": eff, "oursSamplesTo1Percent": ours_steps },
    })
}
