//! Study `fit`: model estimation on generated logs (paper sections 5.1, 6.1, 7.1–7.2).
//!
//! For each case: the truth, the estimate, relative errors, bias in standard errors
//! |θ̂ − θ|/se, 95 % intervals, fit %, dropped terms, sample counts and the paper's inverse
//! form u = θ1 v̇ + θ2 + θ3 v² + θ4 α beside the truth's. The paper reports errors below 0.5 %
//! for the truck (section 7.1).

use ecodrive::data::Log;
use ecodrive::estimate::{fit, FitSpec, Method};
use ecodrive::model::Term;
use ecodrive::sim::{generate_log, LogGenOptions, PlantParams, SlopeProfile, TruthPlant};
use serde_json::{json, Value};

fn truck(lag: f64) -> TruthPlant {
    TruthPlant::Physical(PlantParams {
        motor_lag: lag,
        ..PlantParams::truck()
    })
}

fn case(name: &str, plant: &TruthPlant, opts: &LogGenOptions, spec: &FitSpec) -> Value {
    let log: Log = match generate_log(plant, opts) {
        Ok(l) => l,
        Err(e) => return json!({"case": name, "error": e.to_string()}),
    };
    let truth = plant.true_model();
    let t0 = std::time::Instant::now();
    let r = match fit(&log, spec) {
        Ok(r) => r,
        Err(e) => return json!({"case": name, "error": e.to_string()}),
    };
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let params: Vec<Value> = r
        .terms
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let tr = truth.coefficient(*t).unwrap_or(0.0);
            json!({
                "term": t.name(),
                "truth": tr,
                "estimate": r.theta[i],
                "stderr": r.stderr[i],
                "ci95": r.ci95[i],
                "relError": if tr != 0.0 { json!((r.theta[i] - tr) / tr) } else { Value::Null },
                "biasInStderr": if r.stderr[i] > 0.0 { json!((r.theta[i] - tr).abs() / r.stderr[i]) } else { Value::Null },
                "ciCoversTruth": r.ci95[i][0] <= tr && tr <= r.ci95[i][1],
            })
        })
        .collect();
    let max_rel = r
        .terms
        .iter()
        .zip(&r.theta)
        .map(|(t, th)| {
            let tr = truth.coefficient(*t).unwrap_or(0.0);
            if tr == 0.0 {
                f64::INFINITY
            } else {
                ((th - tr) / tr).abs()
            }
        })
        .fold(0.0, f64::max);
    let missing: Vec<&str> = truth
        .terms
        .iter()
        .filter(|t| !r.terms.contains(t))
        .map(|t| t.name())
        .collect();
    let truth_inverse: Vec<Value> = truth
        .inverse_form()
        .into_iter()
        .map(|(n, v)| json!({"name": n, "value": v}))
        .collect();
    json!({
        "case": name,
        "cycle": opts.cycle,
        "samples": log.len(),
        "spec": {"method": spec.method, "inputLag": spec.input_lag, "selection": spec.selection, "terms": spec.terms},
        "selectedTerms": r.terms.iter().map(|t| t.name()).collect::<Vec<_>>(),
        "selectionMatchesTruth": missing.is_empty() && r.terms.len() == truth.terms.len(),
        "parameters": params,
        "maxRelError": if max_rel.is_finite() { json!(max_rel) } else { Value::Null },
        "paperClaimMaxRelError": 0.005,
        "inputLag": r.input_lag.map(|l| json!({"estimate": l.value, "stderr": l.stderr, "truth": plant.motor_lag()})),
        "efficiency": r.efficiency.as_ref().map(|e| json!({"drive": e.drive, "regen": e.regen, "truth": [1.1, 0.9]})),
        "fitPercent": r.fit_percent,
        "rmse": r.rmse,
        "aic": r.aic,
        "status": r.status,
        "iterations": r.iterations,
        "dropped": r.dropped,
        "samplesUsed": r.samples_used,
        "samplesExcluded": r.samples_excluded,
        "exclusionRule": r.exclusion_rule,
        "inverseForm": r.inverse_form,
        "truthInverseForm": truth_inverse,
        "fitMilliseconds": ms,
    })
}

/// Runs every fit case and returns one JSON object.
pub fn run() -> Value {
    let us06 = LogGenOptions {
        cycle: "us06".into(),
        duration: 299.9,
        ..Default::default()
    };
    let udds = LogGenOptions {
        duration: 299.9,
        ..Default::default()
    };
    // The previous default (issue 20 made the lag a candidate and the selection held-out):
    // the README's fit table was measured with it.
    let auto = FitSpec {
        input_lag: false.into(),
        selection: ecodrive::estimate::Selection::Aic,
        ..Default::default()
    };
    let default = FitSpec::default();
    let lag = FitSpec {
        input_lag: true.into(),
        ..Default::default()
    };
    // The paper's structure without the lag term (the default would add the lag as a
    // candidate, which the cases named "no lag term" must not).
    let paper_terms = FitSpec {
        terms: Some(vec![Term::U, Term::One, Term::V2, Term::Alpha]),
        input_lag: false.into(),
        ..Default::default()
    };
    let lsq = FitSpec {
        method: Method::Lsq,
        terms: paper_terms.terms.clone(),
        ..Default::default()
    };
    let hwfet = LogGenOptions {
        cycle: "hwfet".into(),
        duration: 299.9,
        ..Default::default()
    };
    let car_opts = LogGenOptions {
        slope: SlopeProfile::Flat,
        ..Default::default()
    };
    json!({
        "study": "fit",
        "paper": "truck (case A): u = θ1 v̇ + θ2 + θ3 v² + θ4 α, v and α² dropped, errors < 0.5 % (section 7.1)",
        "noise": {"speedStd": us06.noise_speed, "inputRelStd": us06.noise_input, "sampleRate": us06.sample_rate},
        "cases": [
            case("truck Tm=0 us06, automatic selection", &truck(0.0), &us06, &auto),
            case("truck Tm=1 us06, automatic selection, no lag term", &truck(1.0), &us06, &auto),
            case("truck Tm=1 us06, paper terms, no lag term", &truck(1.0), &us06, &paper_terms),
            case("truck Tm=1 us06, equation-error LSQ, paper terms", &truck(1.0), &us06, &lsq),
            case("truck Tm=1 us06, automatic selection, with input lag", &truck(1.0), &us06, &lag),
            case("truck Tm=1 hwfet (gentle highway cycle), paper terms, no lag term", &truck(1.0), &hwfet, &paper_terms),
            case("truck Tm=1 hwfet, equation-error LSQ, paper terms", &truck(1.0), &hwfet, &lsq),
            case("truck Tm=1 udds, automatic selection, with input lag", &truck(1.0), &udds, &lag),
            case("truck Tm=10 us06, automatic selection, no lag term", &truck(10.0), &us06, &auto),
            case("truck Tm=10 us06, paper terms, no lag term", &truck(10.0), &us06, &paper_terms),
            case("truck Tm=10 us06, automatic selection, with input lag", &truck(10.0), &us06, &lag),
            case("car (BMW i3) udds flat, automatic selection", &TruthPlant::car(), &car_opts, &auto),
            case("truck Tm=1 us06, default options (held-out selection, lag a candidate)", &truck(1.0), &us06, &default),
            case("truck Tm=10 us06, default options", &truck(10.0), &us06, &default),
        ],
    })
}
