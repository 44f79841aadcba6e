//! Study `fit-family` (issue 20): the default fit on a seeded family of generated logs.
//!
//! [`family`] draws [`FAMILY_SIZE`] logs with `rand_chacha` (seed [`FAMILY_SEED`]): trucks and
//! cars in turn; mass ×[0.7, 1.3], rolling and drag coefficients ×[0.8, 1.2] of the paper's
//! vehicles; motor lag T_m from {0, 0.5, 1, 1.5, 2, 3} s; speed and input noise at two
//! levels (σ_v 0.02 m/s and σ_u 0.5 %, or σ_v 0.1 m/s and σ_u 2 %); drives UDDS, HWFET,
//! WLTC 3b, US06 and the real Isuzu truck's wheel-speed trace; a sinusoidal slope (amplitude
//! 0.01–0.03 rad, wavelength 1–4 km) for every truck and every other car, flat otherwise;
//! 600 s at 10 Hz. Each log is fitted with `FitSpec::default()` and judged against its truth:
//! the plant's model (with θ_α = −g for a car on a slope) and T_m.
//!
//! Criteria (the issue's): the true structure selected (the terms, and the lag kept exactly
//! when T_m > 0 — for 0 < T_m < 0.5 s either is accepted); every θ within 1 %; the 95 %
//! intervals covering the truth, counted over all coefficients; the lag within 5 % where
//! T_m ≥ 0.5 s. `tests/estimate.rs` includes this file and asserts them on a subset.

use ecodrive::data::{Log, LogColumns, LogOptions};
use ecodrive::estimate::{fit, FitReport, FitSpec};
use ecodrive::model::{Model, Term};
use ecodrive::sim::{
    generate_log, CustomCycle, LogGenOptions, PlantDrive, PlantParams, SlopeProfile, TruthPlant,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

/// Number of logs of the family.
pub const FAMILY_SIZE: usize = 64;
/// Seed of the family's draws.
pub const FAMILY_SEED: u64 = 20;
/// Motor lags drawn from [s].
const LAGS: [f64; 6] = [0.0, 0.5, 1.0, 1.5, 2.0, 3.0];
/// Drives, in turn.
const DRIVES: [&str; 5] = ["udds", "hwfet", "wltc_class3b", "us06", "isuzu"];

/// One member of the family.
#[derive(Debug, Clone)]
pub struct Member {
    /// Index in the family.
    #[allow(dead_code)]
    pub index: usize,
    /// Short description.
    pub name: String,
    /// The truth plant.
    pub plant: TruthPlant,
    /// Generator options.
    pub opts: LogGenOptions,
    /// Noise level (0 low, 1 high).
    #[allow(dead_code)]
    pub noise: usize,
}

/// The real Isuzu truck's wheel speed as a drive trace (integer km/h at 5 Hz).
pub fn isuzu_trace() -> CustomCycle {
    let path = format!(
        "{}/data/logs/truck_isuzu_class4_road_5hz.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    let opts = LogOptions {
        columns: LogColumns {
            speed: Some("wheel_speed_kmh".into()),
            input: Some("eng_torque_actual_Nm".into()),
            ..Default::default()
        },
        input_kind: Some(ecodrive::model::InputKind::Force),
        ..Default::default()
    };
    match Log::parse(&text, &opts) {
        Ok(l) => CustomCycle { t: l.t, v: l.v },
        Err(_) => CustomCycle::default(),
    }
}

/// The family (module docs), deterministic for [`FAMILY_SEED`].
pub fn family() -> Vec<Member> {
    let mut rng = ChaCha8Rng::seed_from_u64(FAMILY_SEED);
    let isuzu = isuzu_trace();
    (0..FAMILY_SIZE)
        .map(|i| {
            let truck = i % 2 == 0;
            let mass_f: f64 = rng.random_range(0.7..1.3);
            let cr_f: f64 = rng.random_range(0.8..1.2);
            let cd_f: f64 = rng.random_range(0.8..1.2);
            let lag = LAGS[(i / 2) % LAGS.len()];
            let noise = (i / 12) % 2;
            let drive = DRIVES[(i / 2 + i / 10) % DRIVES.len()];
            let amp: f64 = rng.random_range(0.01..0.03);
            let wl: f64 = rng.random_range(1000.0..4000.0);
            let seed: u64 = rng.random_range(1..1_000_000);
            let plant = if truck {
                let p = PlantParams::truck();
                TruthPlant::Physical(PlantParams {
                    mass: p.mass * mass_f,
                    rolling_resistance: p.rolling_resistance * cr_f,
                    drag_coefficient: p.drag_coefficient * cd_f,
                    motor_lag: lag,
                    ..p
                })
            } else {
                let p = PlantParams::car();
                TruthPlant::Physical(PlantParams {
                    mass: p.mass * mass_f,
                    rolling_resistance: p.rolling_resistance * cr_f,
                    drag_coefficient: p.drag_coefficient * cd_f,
                    motor_lag: lag,
                    ..p
                })
            };
            let sloped = truck || i % 4 == 1;
            let (cycle, custom) = if drive == "isuzu" {
                ("custom".to_string(), Some(isuzu.clone()))
            } else {
                (drive.to_string(), None)
            };
            let opts = LogGenOptions {
                cycle,
                custom_cycle: custom,
                duration: 600.0,
                sample_rate: 10.0,
                noise_speed: [0.02, 0.1][noise],
                noise_input: [0.005, 0.02][noise],
                seed,
                slope: if sloped {
                    SlopeProfile::Sine {
                        amplitude: amp,
                        wavelength: wl,
                    }
                } else {
                    SlopeProfile::Flat
                },
                ..Default::default()
            };
            let name = format!(
                "{} m×{mass_f:.2} Tm={lag} {drive} noise {} {}",
                if truck { "truck" } else { "car" },
                ["low", "high"][noise],
                if sloped { "slope" } else { "flat" }
            );
            Member {
                index: i,
                name,
                plant,
                opts,
                noise,
            }
        })
        .collect()
}

/// The truth of a member: the plant's model, plus θ_α = −g for a car on a slope.
pub fn truth(m: &Member) -> Model {
    let mut model = m.plant.true_model();
    if matches!(
        m.plant,
        TruthPlant::Physical(PlantParams {
            drive: PlantDrive::Power,
            ..
        })
    ) && m.opts.slope != SlopeProfile::Flat
    {
        model.terms.push(Term::Alpha);
        model.theta.push(-9.81);
    }
    model
}

/// The judgement of one fit.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The terms match the truth's (as sets).
    pub terms_ok: bool,
    /// The lag kept exactly when the truth has one (either for 0 < T_m < 0.5 s).
    pub lag_ok: bool,
    /// Largest |θ̂/θ − 1| over the truth's terms (∞ when a term is missing).
    pub max_rel: f64,
    /// Coefficients whose 95 % interval covers the truth, and coefficients counted.
    pub covered: (usize, usize),
    /// |T̂/T_m − 1| where T_m ≥ 0.5 s and the lag was kept.
    pub lag_rel: Option<f64>,
}

/// Judges `r` against the member's truth.
pub fn judge(m: &Member, r: &FitReport) -> Outcome {
    let tr = truth(m);
    let terms_ok = r.terms.len() == tr.terms.len() && tr.terms.iter().all(|t| r.terms.contains(t));
    let tm = m.plant.motor_lag();
    let lag_ok = match (tm, r.input_lag) {
        (t, None) => t == 0.0 || t < 0.5,
        (t, Some(_)) => t > 0.0,
    };
    let mut max_rel = 0.0f64;
    let mut covered = (0, 0);
    for (j, &t) in tr.terms.iter().enumerate() {
        let truth = tr.theta[j];
        match r.terms.iter().position(|&x| x == t) {
            Some(i) => {
                max_rel = max_rel.max((r.theta[i] / truth - 1.0).abs());
                covered.1 += 1;
                if r.ci95[i][0] <= truth && truth <= r.ci95[i][1] {
                    covered.0 += 1;
                }
            }
            None => {
                max_rel = f64::INFINITY;
                covered.1 += 1;
            }
        }
    }
    let lag_rel = match (tm >= 0.5, r.input_lag) {
        (true, Some(l)) => Some((l.value / tm - 1.0).abs()),
        (true, None) => Some(f64::INFINITY),
        _ => None,
    };
    Outcome {
        terms_ok,
        lag_ok,
        max_rel,
        covered,
        lag_rel,
    }
}

/// Fits and judges the members `which` of the family; returns the JSON of the study.
pub fn study(which: &[usize]) -> Value {
    let fam = family();
    let mut rows = Vec::new();
    let (mut n, mut structure, mut within, mut cov, mut ncov, mut lag_n, mut lag_ok) =
        (0, 0, 0, 0, 0, 0, 0);
    let mut times = Vec::new();
    let mut failed = Vec::new();
    for &i in which {
        let m = &fam[i];
        let log = match generate_log(&m.plant, &m.opts) {
            Ok(l) => l,
            Err(e) => {
                failed.push(json!({"index": i, "name": m.name, "error": e.to_string()}));
                continue;
            }
        };
        let t0 = std::time::Instant::now();
        let r = match fit(&log, &FitSpec::default()) {
            Ok(r) => r,
            Err(e) => {
                failed.push(json!({"index": i, "name": m.name, "error": e.to_string()}));
                n += 1;
                continue;
            }
        };
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        times.push(ms);
        let o = judge(m, &r);
        n += 1;
        let ok_structure = o.terms_ok && o.lag_ok;
        structure += usize::from(ok_structure);
        within += usize::from(o.max_rel <= 0.01);
        cov += o.covered.0;
        ncov += o.covered.1;
        if let Some(e) = o.lag_rel {
            lag_n += 1;
            lag_ok += usize::from(e <= 0.05);
        }
        rows.push(json!({
            "index": i,
            "name": m.name,
            "samples": log.len(),
            "terms": r.terms.iter().map(|t| t.name()).collect::<Vec<_>>(),
            "inputLag": r.input_lag.map(|l| l.value),
            "theta": r.theta,
            "truth": truth(m).theta,
            "table": r.candidates.iter().map(|c| format!("{:?} lag {:?} ho {:.4?} ex {:.2?} phys {} {}",
                c.terms.iter().map(|t| t.name()).collect::<Vec<_>>(), c.input_lag.map(|x| (x * 1000.0).round() / 1000.0),
                c.held_out_fit_percent, c.held_out_excess, c.physical, if c.selected { "*" } else { "" })).collect::<Vec<_>>(),
            "truthLag": m.plant.motor_lag(),
            "structureOk": ok_structure,
            "maxRelError": if o.max_rel.is_finite() { json!(o.max_rel) } else { Value::Null },
            "covered": [o.covered.0, o.covered.1],
            "lagRelError": o.lag_rel.filter(|e| e.is_finite()),
            "fitPercent": r.fit_percent,
            "candidates": r.candidates.len(),
            "warnings": r.warnings,
            "fitMs": ms,
        }));
    }
    let pct = |a: usize, b: usize| {
        if b == 0 {
            0.0
        } else {
            100.0 * a as f64 / b as f64
        }
    };
    times.sort_by(f64::total_cmp);
    let summary = json!({
        "logs": n,
        "trueStructurePercent": pct(structure, n),
        "allThetaWithin1PercentPercent": pct(within, n),
        "intervalCoveragePercent": pct(cov, ncov),
        "coefficients": ncov,
        "lagWithin5PercentPercent": pct(lag_ok, lag_n),
        "logsWithLagAtLeast0_5s": lag_n,
        "medianFitMs": times.get(times.len() / 2).copied(),
        "targets": {"trueStructurePercent": 95.0, "allThetaWithin1PercentPercent": 90.0,
                    "intervalCoveragePercent": 90.0, "lagWithin5PercentPercent": 100.0},
    });
    json!({
        "study": "fit-family",
        "seed": FAMILY_SEED,
        "summary": summary,
        "markdown": markdown(&summary),
        "failed": failed,
        "logs": rows,
    })
}

/// The README table from the summary (the README quotes this text).
pub fn markdown(s: &Value) -> String {
    let f = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
    let n = s["logs"].as_u64().unwrap_or(0);
    format!(
        "| criterion (default options, {n} logs) | target | measured |\n|---|---|---|\n\
         | true structure selected | ≥ 95 % | {:.1} % |\n\
         | every θ within 1 % | ≥ 90 % | {:.1} % |\n\
         | 95 % intervals cover the truth ({} coefficients) | ≥ 90 % | {:.1} % |\n\
         | lag within 5 % where T_m ≥ 0.5 s ({} logs) | all | {:.1} % |\n",
        f("trueStructurePercent"),
        f("allThetaWithin1PercentPercent"),
        s["coefficients"].as_u64().unwrap_or(0),
        f("intervalCoveragePercent"),
        s["logsWithLagAtLeast0_5s"].as_u64().unwrap_or(0),
        f("lagWithin5PercentPercent"),
    )
}

/// Runs the whole family.
#[allow(dead_code)]
pub fn run() -> Value {
    let all: Vec<usize> = (0..FAMILY_SIZE).collect();
    study(&all)
}
