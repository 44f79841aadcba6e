//! Study `real`: the EV preset fitted on the four real BEV logs (MOTIVES-LAB, 2 Hz copies) and
//! cross-validated (issue 9): per (train, test) pair the simulated-speed fit % and the battery
//! energy prediction error %, the implied physical quantities per training log with their
//! spread, and a torque-input fit of the real truck log.

use ecodrive::data::Log;
use ecodrive::estimate::{
    cross_validate, fit, fit_ev, EvPresetOptions, FitSpec, NamedLog, ValidationOptions,
};
use ecodrive::presets;

/// `paper real-truck`: the Isuzu part of the study alone.
pub fn run_truck() -> Value {
    json!({"study": "real-truck", "truck": truck()})
}
use serde_json::{json, Value};

fn read(path: &str) -> Result<String, String> {
    std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR")))
        .map_err(|e| format!("{path}: {e}"))
}

/// The four car logs with the readers' options of `tests/data.rs`.
pub fn car_logs() -> Result<Vec<NamedLog>, String> {
    let mut out = Vec::new();
    for (name, file, dyno) in [
        ("udds", "bev_motives_dyno_udds_2hz.csv", true),
        ("hwfet", "bev_motives_dyno_hwfet_2hz.csv", true),
        ("urban001", "bev_motives_road_001_urban_2hz.csv", false),
        (
            "express027",
            "bev_motives_road_027_expressway_2hz.csv",
            false,
        ),
    ] {
        let text = read(&format!("data/logs/{file}"))?;
        let o = presets::car_log_options(dyno);
        let log = Log::parse(&text, &o).map_err(|e| format!("{file}: {e}"))?;
        out.push(NamedLog {
            name: name.into(),
            log,
        });
    }
    Ok(out)
}

fn spread(x: &[f64]) -> Value {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let min = x.iter().copied().fold(f64::INFINITY, f64::min);
    let max = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    json!({"mean": mean, "min": min, "max": max, "spreadPercent": 100.0 * (max - min) / mean.abs()})
}

/// The real Isuzu truck log read as shaft power P = T·ω ([`presets::truck_log_options`]).
pub fn isuzu_log() -> Result<Log, String> {
    let text = read("data/logs/truck_isuzu_class4_road_5hz.csv")?;
    Log::parse(&text, &presets::truck_log_options()).map_err(|e| e.to_string())
}

/// The samples of `log` with t in [t0, t1).
fn slice(log: &Log, t0: f64, t1: f64) -> Log {
    let keep: Vec<usize> = (0..log.len())
        .filter(|&k| log.t[k] >= t0 && log.t[k] < t1)
        .collect();
    let pick = |x: &[f64]| keep.iter().map(|&k| x[k]).collect::<Vec<f64>>();
    Log {
        t: pick(&log.t),
        v: pick(&log.v),
        u: pick(&log.u),
        alpha: log.alpha.as_deref().map(pick),
        power: log.power.as_deref().map(pick),
        input: log.input,
        warnings: log.warnings.clone(),
    }
}

/// The Isuzu study: the default fit on the whole log (candidates, physics, implied quantities),
/// the default fit on the first two thirds validated on the last third (fit %, and the shaft
/// energy ∫P dt predicted from speed and slope against the logged one), and a plain
/// equation-error least-squares fit of the paper's power structure for comparison.
pub fn truck() -> Value {
    let log = match isuzu_log() {
        Ok(l) => l,
        Err(e) => return json!({"error": e}),
    };
    let full = match fit(&log, &FitSpec::default()) {
        Ok(r) => r,
        Err(e) => return json!({"error": e.to_string()}),
    };
    let t_end = log.t[log.len() - 1];
    let cut = log.t[0] + 2.0 / 3.0 * (t_end - log.t[0]);
    let (train, mut test) = (
        slice(&log, f64::NEG_INFINITY, cut),
        slice(&log, cut, f64::INFINITY),
    );
    // The energy check compares the model's shaft power with the logged one: the log's power
    // column is the shaft power itself and the model's efficiency is ideal.
    test.power = Some(test.u.clone());
    let held_out = match fit(&train, &FitSpec::default()) {
        Ok(r) => {
            let mut m = r.model.clone();
            m.efficiency = ecodrive::model::Efficiency::IDEAL;
            match ecodrive::estimate::validate(&m, &test, &ValidationOptions::default()) {
                Ok(v) => json!({
                    "trainSeconds": [log.t[0], cut], "testSeconds": [cut, t_end],
                    "terms": r.terms.iter().map(|t| t.name()).collect::<Vec<_>>(),
                    "theta": r.theta, "inputLag": r.input_lag,
                    "trainFitPercent": r.fit_percent,
                    "testFitPercent": v.fit_percent,
                    "testEnergyErrorPercent": v.energy.error_percent,
                    "testPredictedKwh": v.energy.predicted_kwh,
                    "testMeasuredKwh": v.energy.measured_kwh,
                    "warnings": r.warnings,
                }),
                Err(e) => json!({"error": e.to_string()}),
            }
        }
        Err(e) => json!({"error": e.to_string()}),
    };
    use ecodrive::model::Term;
    let plain = fit(
        &log,
        &FitSpec {
            method: ecodrive::estimate::Method::Lsq,
            terms: Some(vec![Term::UOverV, Term::One, Term::V2, Term::Alpha]),
            input_lag: false.into(),
            ..Default::default()
        },
    )
    .map(|r| {
        json!({"terms": r.terms.iter().map(|t| t.name()).collect::<Vec<_>>(), "theta": r.theta,
        "fitPercent": r.fit_percent, "physics": r.physics, "implied": r.implied})
    })
    .unwrap_or_else(|e| json!({"error": e.to_string()}));
    json!({
        "options": "presets::truck_log_options(): input P = eng_torque_actual_Nm · 2π eng_speed_rpm/60, slope from gps_alt_m",
        "terms": full.terms.iter().map(|t| t.name()).collect::<Vec<_>>(),
        "theta": full.theta, "stderr": full.stderr, "ci95": full.ci95,
        "inputLag": full.input_lag, "fitPercent": full.fit_percent,
        "status": full.status, "dropped": full.dropped, "warnings": full.warnings,
        "physics": full.physics, "implied": full.implied,
        "candidates": full.candidates, "selectionRule": full.selection_rule,
        "heldOutThird": held_out,
        "plainLeastSquares": plain,
    })
}

/// The grade check (`fitGrade`) on each road log: θ_α fitted within [−g, 0] instead of
/// fixed, the share of the elevation's grade force the speed data support, and the rolling
/// resistance A with θ_α fitted and fixed.
fn grade_check(logs: &[NamedLog]) -> Value {
    let rows: Vec<Value> = logs
        .iter()
        .filter(|l| l.log.alpha.is_some())
        .map(|l| {
            let free = EvPresetOptions {
                fit_grade: true,
                ..preset()
            };
            match (fit_ev(&l.log, &free), fit_ev(&l.log, &preset())) {
                (Ok(f), Ok(x)) => json!({
                    "log": l.name,
                    "gradeShare": f.physics.grade_share,
                    "roadLoadA": f.physics.road_load_a,
                    "roadLoadAFixedGrade": x.physics.road_load_a,
                }),
                (Err(e), _) | (_, Err(e)) => json!({"log": l.name, "error": e.to_string()}),
            }
        })
        .collect();
    json!(rows)
}

/// The urban trip's outlier cells explained: each dyno model's battery-energy error on the
/// urban trip with its slope (the cross-validation cell) and taken flat, and the descent
/// −∫ v α dt [m] the grade term sees.
fn urban_flat(logs: &[NamedLog]) -> Value {
    let Some(urban) = logs.iter().find(|l| l.name == "urban001") else {
        return json!({"error": "no urban001 log"});
    };
    let mut flat = urban.log.clone();
    flat.alpha = None;
    let descent = urban.log.alpha.as_ref().map(|a| {
        let l = &urban.log;
        -(1..l.len())
            .map(|k| 0.5 * (l.v[k] * a[k] + l.v[k - 1] * a[k - 1]) * (l.t[k] - l.t[k - 1]))
            .sum::<f64>()
    });
    let rows: Vec<Value> = logs
        .iter()
        .filter(|l| l.name == "udds" || l.name == "hwfet")
        .map(|l| {
            let error = |f: &ecodrive::estimate::EvFit, log: &Log| {
                ecodrive::estimate::log_energy(&f.model, log, f.derivative_window)
                    .map(|e| e.error_percent)
                    .map_err(|e| e.to_string())
            };
            match fit_ev(&l.log, &preset()) {
                Ok(f) => match (error(&f, &urban.log), error(&f, &flat)) {
                    (Ok(s), Ok(x)) => {
                        json!({"train": l.name, "withSlopePercent": s, "flatPercent": x})
                    }
                    (Err(e), _) | (_, Err(e)) => json!({"train": l.name, "error": e}),
                },
                Err(e) => json!({"train": l.name, "error": e.to_string()}),
            }
        })
        .collect();
    json!({"descentM": descent, "rows": rows})
}

/// The preset as a user of this car would set it ([`presets::car_real_preset`]: the equivalent
/// mass within ±20 % of 1.9 t and efficiencies of at least 0.7, the other bounds at their
/// defaults).
pub fn preset() -> EvPresetOptions {
    presets::car_real_preset()
}

/// Runs the study.
pub fn run() -> Value {
    let logs = match car_logs() {
        Ok(l) => l,
        Err(e) => return json!({"error": e}),
    };
    let t0 = web_time::Instant::now();
    let preset = preset();
    let cv = match cross_validate(&logs, &preset, &ValidationOptions::default()) {
        Ok(c) => c,
        Err(e) => return json!({"error": e.to_string()}),
    };
    let secs = t0.elapsed().as_secs_f64();
    eprintln!("{}", cv.to_text());
    let phys: Vec<_> = cv.fits.iter().filter_map(|f| f.physics.clone()).collect();
    let q = |f: fn(&ecodrive::estimate::EvPhysics) -> f64| {
        spread(&phys.iter().map(f).collect::<Vec<_>>())
    };
    json!({
        "study": "real",
        "table": cv.to_text(),
        "crossValidation": cv,
        "physicsSpread": {
            "equivalentMass": q(|p| p.equivalent_mass),
            "massOverDriveEfficiency": q(|p| p.mass_over_drive_efficiency),
            "roundTripEfficiency": q(|p| p.round_trip_efficiency),
            "roadLoadA": q(|p| p.road_load_a),
            "roadLoadB": q(|p| p.road_load_b),
            "roadLoadC": q(|p| p.road_load_c),
            "auxPower": q(|p| p.aux_power),
            "regenFadeSpeed": q(|p| p.regen_fade_speed),
            "ohmicLoss": q(|p| p.ohmic_loss),
            "driveEfficiency": q(|p| p.drive_efficiency),
        },
        "derivativeWindows": cv.fits.iter().map(|f| f.derivative_window).collect::<Vec<_>>(),
        "seconds": secs,
        "gradeCheck": grade_check(&logs),
        "urbanFlat": urban_flat(&logs),
        "truck": truck(),
    })
}
