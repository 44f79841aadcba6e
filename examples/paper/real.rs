//! Study `real`: the EV preset fitted on the four real BEV logs (MOTIVES-LAB, 2 Hz copies) and
//! cross-validated (issue 9): per (train, test) pair the simulated-speed fit % and the battery
//! energy prediction error %, the implied physical quantities per training log with their
//! spread, and a torque-input fit of the real truck log.

use ecodrive::data::Log;
use ecodrive::estimate::{
    cross_validate, fit, fit_ev, EvPresetOptions, FitSpec, NamedLog, ValidationOptions,
};
use ecodrive::presets;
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

fn truck() -> Value {
    let text = match read("data/logs/truck_isuzu_class4_road_5hz.csv") {
        Ok(t) => t,
        Err(e) => return json!({"error": e}),
    };
    let o = presets::truck_log_options();
    let log = match Log::parse(&text, &o) {
        Ok(l) => l,
        Err(e) => return json!({"error": e.to_string()}),
    };
    match fit(&log, &FitSpec::default()) {
        Ok(r) => json!({
            "terms": r.terms.iter().map(|t| t.name()).collect::<Vec<_>>(),
            "theta": r.theta, "stderr": r.stderr, "fitPercent": r.fit_percent,
            "status": r.status, "dropped": r.dropped, "warnings": r.warnings,
        }),
        Err(e) => json!({"error": e.to_string()}),
    }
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
        "truck": truck(),
    })
}
