//! `paper -- track`: case A in closed loop (paper section 7.1, figures optTra / optTra_noSlope).
//!
//! A truck log (motor lag 1 s, US06 trace on the case A slope, 10 Hz, σ_v 0.05 m/s, σ_u 1 %)
//! is fitted twice — with the slope term (and the input lag ecodrive adds) and without the
//! slope, as in the paper's second figure — then each model plans case A at the paper's four
//! final times and the plan is tracked by feedforward + gain-scheduled LQ PI with anti-windup on
//! the truth plant. Robustness: motor lag 10 s (fitted from a log of that plant) and ±10 % mass.
//!
//! The plans are the paper's temporal SQP (`method: "temporal"`), as the figures are; the last
//! variant plans the model with slope by the default spatial planner instead.
use ecodrive::{control, estimate, model::Term, plan, presets, sim};
use serde_json::{json, Value};

const SPACING: f64 = 20.0;
/// Reference smoothing window [s] (see `control::Reference::smoothed`).
const SMOOTHING: f64 = 2.0;

fn closed_loop(
    plant: &sim::TruthPlant,
    m: &ecodrive::model::Model,
    p: &plan::Plan,
    route: &ecodrive::data::Route,
    mass_factor: f64,
) -> Value {
    let copts = control::ControllerOptions {
        input_min: Some(-presets::CASE_A_INPUT_MAX),
        input_max: Some(presets::CASE_A_INPUT_MAX),
        ..Default::default()
    };
    let ctrl = match control::design_controller(m, &copts) {
        Ok(c) => c,
        Err(e) => return json!({ "error": e.to_string() }),
    };
    let reference = match control::Reference::from_plan(p, route, m, ctrl.h, Some(SMOOTHING)) {
        Ok(r) => r,
        Err(e) => return json!({ "error": e.to_string() }),
    };
    let mut req = sim::SimRequest::new(plant.clone(), m.clone(), ctrl, reference);
    req.route = Some(route.clone());
    req.seed = 1;
    req.noise_speed = 0.05;
    req.disturbance.mass_factor = mass_factor;
    match sim::simulate(&req) {
        Ok(tr) => {
            let mt = &tr.metrics;
            json!({
                "plannedEnergyKwh": p.energy / 3.6e6,
                "realisedEnergyKwh": mt.energy / 3.6e6,
                "energyErrorPercent": 100.0 * (mt.energy / p.energy - 1.0),
                "plannedTime": p.final_time,
                "realisedTime": mt.final_time,
                "rmsError": mt.rms_error,
                "maxError": mt.max_error,
                "maxLimitExcessKmh": mt.max_limit_excess * 3.6,
                "feedbackShare": mt.feedback_share,
                "saturatedFraction": mt.saturated_fraction,
                "status": tr.status,
            })
        }
        Err(e) => json!({ "error": e.to_string() }),
    }
}

fn variant(
    name: &str,
    plant: &sim::TruthPlant,
    spec: estimate::FitSpec,
    masses: &[f64],
    method: plan::Method,
) -> Value {
    let log = match sim::generate_log(
        plant,
        &sim::LogGenOptions {
            cycle: "us06".into(),
            duration: 300.0,
            seed: 7,
            ..Default::default()
        },
    ) {
        Ok(l) => l,
        Err(e) => return json!({ "variant": name, "error": e.to_string() }),
    };
    let fit = match estimate::fit(&log, &spec) {
        Ok(f) => f,
        Err(e) => return json!({ "variant": name, "error": e.to_string() }),
    };
    let truth = plant.true_model();
    let theta_err: Vec<Value> = fit
        .terms
        .iter()
        .zip(&fit.theta)
        .map(|(t, th)| {
            let tv = truth.coefficient(*t);
            json!({ "term": t, "estimate": th, "truth": tv,
                    "relErrorPercent": tv.map(|tv| 100.0 * (th / tv - 1.0)) })
        })
        .collect();
    let route = presets::case_a_route();
    let limits = plan::Limits::symmetric(presets::CASE_A_ACCEL_MAX, presets::CASE_A_INPUT_MAX);
    let sw = plan::SweepOptions {
        slowdowns: presets::CASE_A_SLOWDOWNS.to_vec(),
        limits,
        spacing: SPACING,
        reference: false,
        method,
        ..Default::default()
    };
    let sweep = match plan::sweep_final_time(&route, &fit.model, &sw, &mut |_, _| {}) {
        Ok(s) => s,
        Err(e) => return json!({ "variant": name, "error": e.to_string() }),
    };
    let rows: Vec<Value> = sweep
        .rows
        .iter()
        .zip(presets::CASE_A_PAPER_ENERGY)
        .map(|(r, paper)| {
            let runs: Vec<Value> = masses
                .iter()
                .map(|&mf| {
                    let mut v = closed_loop(plant, &fit.model, &r.plan, &route, mf);
                    v["massFactor"] = json!(mf);
                    v
                })
                .collect();
            json!({ "slowdown": r.slowdown, "finalTime": r.final_time, "planStatus": r.plan.status,
                    "relativeEnergy": r.relative_energy, "paperRelativeEnergy": paper,
                    "closedLoop": runs })
        })
        .collect();
    json!({ "variant": name, "method": method, "terms": fit.terms, "inputLag": fit.input_lag, "fitPercent": fit.fit_percent,
            "theta": theta_err, "minTime": sweep.min_time, "rows": rows })
}

/// Runs the study and returns its JSON.
pub fn run() -> Value {
    use plan::Method::{Spatial, Temporal};
    let truck = sim::TruthPlant::truck();
    let with_slope = estimate::FitSpec {
        input_lag: true.into(),
        ..Default::default()
    };
    let no_slope = estimate::FitSpec {
        terms: Some(vec![Term::U, Term::One, Term::V2]),
        input_lag: true.into(),
        ..Default::default()
    };
    let slow = sim::TruthPlant::Physical(sim::PlantParams {
        motor_lag: 10.0,
        ..sim::PlantParams::truck()
    });
    json!({
        "case": "A (truck, 20 km)",
        "spacing": SPACING,
        "smoothingSeconds": SMOOTHING,
        "paper": { "claim": "with the slope in the model the feedback Δu is very small; without it the control is dominated by feedback" },
        "variants": [
            variant("model with slope (optTra)", &truck, with_slope.clone(), &[1.0, 0.9, 1.1], Temporal),
            variant("model without slope (optTra_noSlope)", &truck, no_slope, &[1.0], Temporal),
            variant("motor lag 10 s, fitted with the lag", &slow, with_slope.clone(), &[1.0], Temporal),
            variant("model with slope, default spatial planner", &truck, with_slope, &[1.0], Spatial),
        ],
    })
}
