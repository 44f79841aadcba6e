//! Real logs: the EV preset fitted on the four MOTIVES BEV logs, cross-validated; the truck log
//! with its own structure; bad real-world input errors or carries a warning.
//!
//! The cross-validation's cells, the urban trip taken flat and the grade check are compared
//! with the committed results of the `real` study (`paper/results/real.json`), because the
//! README's table and paragraph are written from that file: a change in the fit, the energy
//! model or the readers that moves them fails here until `make paper` has rewritten the JSON
//! and the README. Measured energies are recomputed from the logs' own columns.

use ecodrive::data::{Log, LogOptions};
use ecodrive::estimate::{
    cross_validate, fit, fit_ev, validate, CrossValidation, EvPresetOptions, FitSpec, NamedLog,
    ValidationOptions,
};
use ecodrive::model::{InputKind, Term};
use ecodrive::presets;
use ecodrive::Error;

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR")))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn car_log(file: &str, dyno: bool) -> Log {
    Log::parse(
        &read(&format!("data/logs/{file}")),
        &presets::car_log_options(dyno),
    )
    .unwrap()
}

fn car_logs() -> Vec<NamedLog> {
    [
        ("udds", "bev_motives_dyno_udds_2hz.csv", true),
        ("hwfet", "bev_motives_dyno_hwfet_2hz.csv", true),
        ("urban001", "bev_motives_road_001_urban_2hz.csv", false),
        (
            "express027",
            "bev_motives_road_027_expressway_2hz.csv",
            false,
        ),
    ]
    .into_iter()
    .map(|(name, file, dyno)| NamedLog {
        name: name.into(),
        log: car_log(file, dyno),
    })
    .collect()
}

fn table() -> CrossValidation {
    cross_validate(
        &car_logs(),
        &ecodrive::presets::car_real_preset(),
        &ValidationOptions::default(),
    )
    .unwrap()
}

fn err(cv: &CrossValidation, tr: &str, te: &str) -> f64 {
    cv.cell(tr, te).unwrap().energy_error_percent.unwrap()
}

/// `paper/results/real.json`, the committed output of `cargo run --release --example paper --
/// real` (see the module docs for why the tests read it).
fn committed() -> serde_json::Value {
    serde_json::from_str(&read("paper/results/real.json")).expect("paper/results/real.json")
}

/// `x` against the committed `expected` within `tol`, with what it is in the message.
fn agrees(what: &str, x: f64, expected: &serde_json::Value, tol: f64) {
    let e = expected
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: no number in real.json"));
    assert!(
        (x - e).abs() <= tol,
        "{what}: {x} against {e} in paper/results/real.json (rerun `make paper` if the change is meant)"
    );
}

/// The battery energy [kWh] of a MOTIVES CSV recomputed from its columns: the trapezoid of
/// P = −Σ V·I over its voltage/current pairs (the current is negative when drawing), and the
/// same of its logged `batt_power_W` column.
fn logged_energy(file: &str) -> (f64, f64) {
    let text = read(&format!("data/logs/{file}"));
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name);
    let pairs: Vec<(usize, usize)> = [
        ("batt_voltage_V", "batt_current_A"),
        ("batt_voltage2_V", "batt_current2_A"),
    ]
    .iter()
    .filter_map(|(v, i)| Some((col(v)?, col(i)?)))
    .collect();
    let (t, p) = (col("t_s").unwrap(), col("batt_power_W").unwrap());
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    let trapezoid = |f: &dyn Fn(&[f64]) -> f64| {
        rows.windows(2)
            .map(|w| 0.5 * (f(&w[0]) + f(&w[1])) * (w[1][t] - w[0][t]))
            .sum::<f64>()
            / 3.6e6
    };
    (
        trapezoid(&|r| -pairs.iter().map(|&(v, i)| r[v] * r[i]).sum::<f64>()),
        trapezoid(&|r| r[p]),
    )
}

#[test]
fn cross_validation_table_over_the_four_car_logs() {
    let cv = table();
    println!("{}", cv.to_text());
    assert_eq!(cv.cells.len(), 16);
    assert!(cv.cells.iter().all(|c| c.error.is_none()), "{cv:?}");
    assert!(cv.fits.iter().all(|f| f.error.is_none()));
    // Every cell as the committed study has it, to a tenth of the precision the README prints
    // (fit % to 0.1, energy error to 0.01 or 0.1 points).
    let json = committed();
    let cells = json["crossValidation"]["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 16);
    for c in cells {
        let (tr, te) = (c["train"].as_str().unwrap(), c["test"].as_str().unwrap());
        let cell = cv.cell(tr, te).unwrap();
        agrees(
            &format!("{tr} → {te} fit %"),
            cell.fit_percent.unwrap(),
            &c["fitPercent"],
            0.01,
        );
        agrees(
            &format!("{tr} → {te} energy error %"),
            err(&cv, tr, te),
            &c["energyErrorPercent"],
            0.001,
        );
    }
    // The measured side of each cell is the test log's battery energy, recomputed here from
    // its voltage and current columns; the logs' own power column agrees within 0.2 % (0.01 %
    // on the dyno, 0.10 and 0.13 % on the road trips).
    for (name, file) in [
        ("udds", "bev_motives_dyno_udds_2hz.csv"),
        ("hwfet", "bev_motives_dyno_hwfet_2hz.csv"),
        ("urban001", "bev_motives_road_001_urban_2hz.csv"),
        ("express027", "bev_motives_road_027_expressway_2hz.csv"),
    ] {
        let (vi, column) = logged_energy(file);
        assert!(
            (vi - column).abs() < 2e-3 * column.abs(),
            "{file}: {vi} vs {column} kWh"
        );
        for tr in ["udds", "hwfet", "urban001", "express027"] {
            let m = cv.cell(tr, name).unwrap().measured_kwh.unwrap();
            assert!(
                (m - vi).abs() < 1e-9 * vi.abs(),
                "{tr} → {name}: measured {m} vs {vi} kWh"
            );
        }
    }
    // The must-show cells that hold: UDDS → HWFET within 3 %, UDDS → expressway within 10 %,
    // the expressway on every other log and the urban trip on the dyno HWFET and the expressway
    // within 15 %.
    assert!(err(&cv, "udds", "hwfet").abs() < 3.0);
    assert!(err(&cv, "udds", "express027").abs() < 10.0);
    for te in ["udds", "hwfet", "urban001"] {
        assert!(err(&cv, "express027", te).abs() < 15.0, "{te}");
    }
    for te in ["hwfet", "express027"] {
        assert!(err(&cv, "urban001", te).abs() < 15.0, "{te}");
    }
    // The two that do not: UDDS → urban (−20.5 %) and urban → UDDS (+19.1 %). The urban trip's
    // coarse elevation falls 33 m, which the grade term credits as about 0.17 kWh of 0.83 kWh;
    // the same models on the urban trip taken flat are within 1 % (UDDS) and 5 % (HWFET), and a
    // model trained on it raises its road load to absorb the credit the battery does not show.
    // They stay bounded.
    assert!(cv
        .cells
        .iter()
        .all(|c| c.energy_error_percent.unwrap().abs() < 25.0));
    // Speed fit % (simulated through the inverse of the loss model): floors for the diagonal,
    // the dyno pair and the expressway model on the dyno logs.
    for n in ["udds", "hwfet", "urban001", "express027"] {
        assert!(cv.cell(n, n).unwrap().fit_percent.unwrap() > 80.0, "{n}");
    }
    for (tr, te) in [("udds", "hwfet"), ("hwfet", "udds")] {
        assert!(
            cv.cell(tr, te).unwrap().fit_percent.unwrap() > 90.0,
            "{tr} → {te}"
        );
    }
    for te in ["udds", "hwfet"] {
        assert!(
            cv.cell("express027", te).unwrap().fit_percent.unwrap() > 85.0,
            "{te}"
        );
    }
}

#[test]
fn the_urban_outliers_come_from_its_elevation() {
    // The dyno models on the urban trip with and without its slope: taken flat they predict it
    // far better (the README's paragraph, from the committed `urbanFlat`). The descent the
    // grade term sees, ∫ v α dt, is the log's own elevation change (first to last sample of
    // its integer-metre `elevation_m` column) within the smoothing's metre.
    use ecodrive::estimate::log_energy;
    let urban = car_log("bev_motives_road_001_urban_2hz.csv", false);
    let drop: f64 = {
        let a = urban.alpha.as_ref().unwrap();
        (1..urban.len())
            .map(|k| {
                0.5 * (urban.v[k] * a[k] + urban.v[k - 1] * a[k - 1])
                    * (urban.t[k] - urban.t[k - 1])
            })
            .sum()
    };
    let text = read("data/logs/bev_motives_road_001_urban_2hz.csv");
    let col = text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|h| h == "elevation_m")
        .unwrap();
    let elevation = |line: &str| line.split(',').nth(col).unwrap().parse::<f64>().unwrap();
    let rise = elevation(text.lines().last().unwrap()) - elevation(text.lines().nth(1).unwrap());
    assert!(
        rise < -30.0 && (drop - rise).abs() < 1.5,
        "∫ v α dt = {drop} m, elevation {rise} m"
    );
    let json = committed();
    agrees("urban descent", -drop, &json["urbanFlat"]["descentM"], 1e-9);
    let mut flat = urban.clone();
    flat.alpha = None;
    for (name, file) in [
        ("udds", "bev_motives_dyno_udds_2hz.csv"),
        ("hwfet", "bev_motives_dyno_hwfet_2hz.csv"),
    ] {
        let row = json["urbanFlat"]["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["train"] == name)
            .unwrap();
        let f = fit_ev(&car_log(file, true), &ecodrive::presets::car_real_preset()).unwrap();
        let e = |l: &Log| {
            log_energy(&f.model, l, f.derivative_window)
                .unwrap()
                .error_percent
                .unwrap()
        };
        let (es, ef) = (e(&urban), e(&flat));
        agrees(
            &format!("{name} on the urban trip"),
            es,
            &row["withSlopePercent"],
            0.001,
        );
        agrees(
            &format!("{name} on the urban trip, flat"),
            ef,
            &row["flatPercent"],
            0.001,
        );
        assert!(
            es < -10.0 && ef.abs() < 0.5 * es.abs(),
            "{name}: {es} with slope, {ef} flat"
        );
    }
}

#[test]
fn the_grade_check_tells_an_elevation_the_motion_shows_from_one_it_does_not() {
    // fitGrade: θ_α fitted in [−g, 0]: urban 001 at the bound 1 (its speed data support the
    // whole descent), expressway 027 as the committed `gradeCheck` has it; the urban slope
    // played backwards in time (same values, no longer where the car climbs or descends)
    // near 0, the lower bound.
    let opts = EvPresetOptions {
        fit_grade: true,
        ..presets::car_real_preset()
    };
    let share = |log: &Log| fit_ev(log, &opts).unwrap().physics.grade_share.unwrap();
    let urban = car_log("bev_motives_road_001_urban_2hz.csv", false);
    let express = car_log("bev_motives_road_027_expressway_2hz.csv", false);
    let (su, se) = (share(&urban), share(&express));
    assert!(su > 0.95 && su <= 1.0 + 1e-9, "urban {su}");
    let committed_share = committed()["gradeCheck"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["log"] == "express027")
        .unwrap()["gradeShare"]
        .clone();
    agrees("expressway grade share", se, &committed_share, 1e-6);
    assert!(se > 0.2 && se < 0.95, "expressway {se}: neither bound");
    let mut scrambled = urban.clone();
    if let Some(a) = scrambled.alpha.as_mut() {
        a.reverse();
    }
    let ss = share(&scrambled);
    assert!(ss < 0.2, "scrambled {ss}");
    // fixed by default, and nothing to check on a flat log
    let fixed = fit_ev(&urban, &presets::car_real_preset()).unwrap();
    assert!(fixed.physics.grade_share.is_none());
    let dyno = fit_ev(&car_log("bev_motives_dyno_udds_2hz.csv", true), &opts).unwrap();
    assert!(dyno.physics.grade_share.is_none());
}

#[test]
fn implied_physics_is_plausible_for_a_1_9_t_car_and_stable() {
    let cv = table();
    let phys: Vec<_> = cv.fits.iter().map(|f| f.physics.clone().unwrap()).collect();
    for p in &phys {
        assert!(
            p.equivalent_mass > 1850.0 && p.equivalent_mass < 2150.0,
            "{p:?}"
        );
        assert!(
            p.round_trip_efficiency > 0.6 && p.round_trip_efficiency <= 1.0,
            "{p:?}"
        );
        assert!(p.aux_power > 350.0 && p.aux_power < 500.0, "{p:?}");
        assert!(p.road_load_a > 150.0 && p.road_load_a < 300.0, "{p:?}");
        // ½ρ c_d A_f: 0.15…0.40 N/(m/s)² is c_d A_f 0.25…0.67 m² at ρ = 1.2 kg/m³ (measured
        // 0.168 on the urban trip, at the preset's lower bound: it never reaches 65 km/h;
        // 0.30, 0.31 on the dyno; 0.358 on the expressway).
        assert!(p.road_load_c > 0.15 && p.road_load_c < 0.40, "{p:?}");
        assert!(p.road_load_b >= 0.0 && p.rolling_coefficient < 0.02);
        // Drive-train losses (measured v_r 5.6…6.3 m/s, κ 914…1400 W/(m/s²)²).
        assert!(
            p.regen_fade_speed > 4.0 && p.regen_fade_speed < 8.0,
            "{p:?}"
        );
        assert!(p.ohmic_loss > 500.0 && p.ohmic_loss < 2000.0, "{p:?}");
    }
    // Spread across the four training logs (measured: m_eq 1911…2000 kg, 4.6 %; P_aux
    // 409…452 W, 10.5 %).
    let spread = |x: Vec<f64>| {
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
        (hi - lo) / lo
    };
    assert!(spread(phys.iter().map(|p| p.equivalent_mass).collect()) < 0.08);
    assert!(spread(phys.iter().map(|p| p.aux_power).collect()) < 0.12);
    assert!(cv.fits.iter().all(|f| f.fit_percent.unwrap() > 80.0));
}

#[test]
fn validation_reports_residual_tests_with_their_bands() {
    let udds = car_log("bev_motives_dyno_udds_2hz.csv", true);
    let hwfet = car_log("bev_motives_dyno_hwfet_2hz.csv", true);
    let f = fit_ev(&udds, &ecodrive::presets::car_real_preset()).unwrap();
    assert!(f.model.is_split_power());
    assert!(
        f.aux_power_source.contains("standstill"),
        "{}",
        f.aux_power_source
    );
    let opts = ValidationOptions::default();
    let r = validate(&f.model, &hwfet, &opts).unwrap();
    let n = r.samples_used as f64;
    assert!((r.residual_autocorrelation.band - 1.96 / n.sqrt()).abs() < 1e-12);
    assert_eq!(r.residual_autocorrelation.lags.len(), opts.max_lag);
    assert_eq!(r.input_cross_correlation.lags.len(), 2 * opts.max_lag + 1);
    // A simulation-error residual of a real car integrates its equation error: not white.
    assert!(!r.residual_autocorrelation.passes);
    assert!(r.residual_autocorrelation.values[0] > 0.5);
    assert!(r.energy.traction_kwh > 0.0 && r.energy.regen_kwh < 0.0);
    let (measured, _) = logged_energy("bev_motives_dyno_hwfet_2hz.csv");
    assert!((r.energy.measured_kwh.unwrap() - measured).abs() < 1e-9 * measured);
    // A torque model cannot be validated on a power log (the real truck log is read as shaft
    // power now, so the torque model comes from a generated truck log).
    let truck = ecodrive::sim::generate_log(
        &ecodrive::sim::TruthPlant::truck(),
        &ecodrive::sim::LogGenOptions::default(),
    )
    .unwrap();
    let tr = fit(&truck, &FitSpec::default()).unwrap();
    assert!(matches!(
        validate(&tr.model, &hwfet, &opts),
        Err(Error::InvalidOption { ref field, .. }) if field == "input"
    ));
}

fn truck_log() -> Log {
    Log::parse(
        &read("data/logs/truck_isuzu_class4_road_5hz.csv"),
        &presets::truck_log_options(),
    )
    .unwrap()
}

/// The real Isuzu truck log with default options (issue 20), read as shaft power
/// P = T·ω (`presets::truck_log_options`). Measured (`cargo run --release --example paper --
/// real-truck`): terms u/v, 1, α, α² with a lag of 1.68 s, fit 73.0 %; m_eq/η = 3983 kg,
/// A = 1080 N (c_r 0.028), no drag term, grade share 0.43 (warned), θ_α² = −243 (warned);
/// fitted on the first two thirds and validated on the last: fit 77.4 %, shaft energy +22.8 %.
#[test]
fn the_isuzu_log_gives_a_physical_model_or_names_what_is_not() {
    let log = truck_log();
    assert_eq!(log.input, InputKind::Power);
    let r = fit(&log, &FitSpec::default()).unwrap();
    assert!(r.terms.contains(&Term::UOverV), "{:?}", r.terms);
    assert!(r.fit_percent > 65.0, "{}", r.fit_percent);
    assert!(
        r.warnings.iter().any(|w| w.contains("held")),
        "{:?}",
        r.warnings
    );
    // Every coefficient has its physical sign, or a warning names it with its value.
    for c in &r.physics {
        let named = r
            .warnings
            .iter()
            .any(|w| w.contains(&format!("θ[{}]", c.term)) && w.contains("likely cause"));
        assert!(c.ok || named, "{c:?} not warned: {:?}", r.warnings);
    }
    // No coefficient that physics fixes the sign of has the wrong sign: the input
    // accelerates, the rolling and drag terms (where kept) decelerate.
    for c in &r.physics {
        if c.term != Term::Alpha && c.term != Term::Alpha2 {
            assert!(c.ok, "{c:?}");
        }
    }
    // Implied quantities of a class-4 truck (GVW 5–7 t; m_eq/η with η < 1 from the engine).
    let p = r.implied.clone().unwrap();
    assert!((2500.0..9000.0).contains(&p.equivalent_mass), "{p:?}");
    assert!(p.road_load_a > 0.0 && p.rolling_coefficient < 0.05, "{p:?}");
    let share = p.grade_share.unwrap();
    assert!(share > 0.2 && share < 0.8, "{share}");
    // The candidates are listed, one of them selected, each with its held-out fit.
    assert!(r.candidates.len() >= 2);
    assert_eq!(r.candidates.iter().filter(|c| c.selected).count(), 1);
    assert!(r
        .candidates
        .iter()
        .all(|c| c.held_out_fit_percent.is_some()));
    // The EV preset takes the power log but has no battery power to refine on: it says so
    // or fits; it does not panic.
    let _ = fit_ev(&log, &EvPresetOptions::default());
}

#[test]
fn shaft_power_reading_is_t_times_omega_and_bad_options_are_typed_errors() {
    let text = "t,v,torque_Nm,rpm\n0,1,20,600\n1,2,80,1500\n2,3,120,1800\n3,3,60,1600\n";
    let cols = ecodrive::data::LogColumns {
        input: Some("torque_Nm".into()),
        engine_speed: Some("rpm".into()),
        ..Default::default()
    };
    let o = LogOptions {
        columns: cols.clone(),
        power_from_torque_speed: true,
        ..Default::default()
    };
    let log = Log::parse(text, &o).unwrap();
    assert_eq!(log.input, InputKind::Power);
    let w = 2.0 * std::f64::consts::PI / 60.0;
    assert!((log.u[1] - 80.0 * 1500.0 * w).abs() < 1e-9, "{:?}", log.u);
    // A torque or force input kind contradicts the power reading.
    let bad = LogOptions {
        input_kind: Some(InputKind::Force),
        ..o.clone()
    };
    assert_eq!(Log::parse(text, &bad).unwrap_err().code(), "INVALID_OPTION");
    // A missing engine-speed column is named.
    let bad = LogOptions {
        columns: ecodrive::data::LogColumns {
            engine_speed: Some("n_eng".into()),
            ..cols
        },
        ..o
    };
    assert_eq!(Log::parse(text, &bad).unwrap_err().code(), "MISSING_COLUMN");
}

/// The urban trip as `t_s,speed_kmh,<power column>` text with the power scaled by `scale`.
fn urban_text(power_header: &str, scale: f64, gap_after: Option<usize>) -> String {
    let log = car_log("bev_motives_road_001_urban_2hz.csv", false);
    let mut s = format!("t_s,speed_kmh,{power_header}\n");
    for k in 0..log.len() {
        let t = log.t[k]
            + if gap_after.is_some_and(|g| k > g) {
                300.0
            } else {
                0.0
            };
        s.push_str(&format!("{t},{},{}\n", log.v[k] * 3.6, log.u[k] * scale));
    }
    s
}

fn power_opts() -> LogOptions {
    LogOptions {
        input_kind: Some(InputKind::Power),
        ..Default::default()
    }
}

#[test]
fn bad_real_input_errors_or_carries_a_warning_into_the_fit() {
    // A column of zeros as input: the reader refuses it.
    let e = Log::parse(&urban_text("power_W", 0.0, None), &power_opts()).unwrap_err();
    assert!(
        matches!(e, Error::NotIdentifiable { ref message } if message.contains("all zeros")),
        "{e:?}"
    );
    // A log that never moves.
    let still = "t,v,u_W\n0,0,400\n1,0,410\n2,0.1,420\n3,0,400\n";
    let e = Log::parse(still, &power_opts()).unwrap_err();
    assert!(
        matches!(e, Error::NotIdentifiable { ref message } if message.contains("never moves")),
        "{e:?}"
    );
    // Power in kW labelled W: warned, and the warning is in the fit report.
    let log = Log::parse(&urban_text("power_W", 1e-3, None), &power_opts()).unwrap();
    let f = fit_ev(&log, &EvPresetOptions::default()).unwrap();
    assert!(
        f.report.warnings.iter().any(|w| w.contains("kW")),
        "{:?}",
        f.report.warnings
    );
    // A gap of five minutes: warned with its row, and carried into the report.
    let log = Log::parse(&urban_text("power_W", 1.0, Some(1000)), &power_opts()).unwrap();
    let f = fit_ev(&log, &ecodrive::presets::car_real_preset()).unwrap();
    assert!(
        f.report
            .warnings
            .iter()
            .any(|w| w.contains("gap") && w.contains("row 1002")),
        "{:?}",
        f.report.warnings
    );
    // Invalid preset options name the field.
    let bad = EvPresetOptions {
        mass_min: -1.0,
        ..Default::default()
    };
    assert!(
        matches!(fit_ev(&log, &bad), Err(Error::InvalidOption { ref field, .. }) if field == "massMin")
    );
    let bad = EvPresetOptions {
        drive_efficiency_min: 1.5,
        ..Default::default()
    };
    assert!(
        matches!(cross_validate(&car_logs()[..2], &bad, &ValidationOptions::default()), Err(Error::InvalidOption { ref field, .. }) if field == "driveEfficiencyMin")
    );
    assert!(cross_validate(
        &car_logs()[..1],
        &ecodrive::presets::car_real_preset(),
        &ValidationOptions::default()
    )
    .is_err());
}

#[test]
fn a_plan_on_the_real_car_case_uses_the_same_power_model() {
    use ecodrive::estimate::{plan_energy, trace_energy};
    let case = ecodrive::presets::all()
        .into_iter()
        .find(|c| c.id == "carReal")
        .unwrap();
    let route = &case.route;
    let f = fit_ev(
        &car_log("bev_motives_dyno_udds_2hz.csv", true),
        &ecodrive::presets::car_real_preset(),
    )
    .unwrap();
    // A plan on the route's fixed positions: 1 m/s² up to 0.9 × the limit, 1 m/s² down to 0.
    let n = route.x.len();
    let mut v = vec![0.0; n];
    for k in 1..n {
        let lim = 0.9 * route.speed_limit[k];
        v[k] = (v[k - 1] * v[k - 1] + 2.0 * (route.x[k] - route.x[k - 1]))
            .sqrt()
            .min(lim);
    }
    v[n - 1] = 0.0;
    for k in (0..n - 1).rev() {
        v[k] = v[k].min((v[k + 1] * v[k + 1] + 2.0 * (route.x[k + 1] - route.x[k])).sqrt());
    }
    let e_plan = plan_energy(&f.model, &route.x, &v, &route.slope).unwrap();
    // The same motion as a 0.5 s time trace (constant acceleration per segment).
    let (mut t, mut vt) = (vec![0.0], vec![0.0]);
    let (mut time, mut x) = (0.0, 0.0);
    let dt = 0.5;
    let mut k = 0;
    while k + 1 < n {
        let (x0, x1, v0, v1) = (route.x[k], route.x[k + 1], v[k], v[k + 1]);
        let h = 2.0 * (x1 - x0) / (v0 + v1);
        let a = (v1 - v0) / h;
        let t0 = time;
        while t.last().copied().unwrap_or(0.0) + dt <= t0 + h {
            let tau = t.last().unwrap() + dt - t0;
            t.push(t0 + tau);
            vt.push(v0 + a * tau);
        }
        time += h;
        x = x1;
        k += 1;
    }
    assert!((x - route.length()).abs() < 1e-9);
    let e_trace = trace_energy(&f.model, &t, &vt, None, None, 1.0).unwrap();
    println!(
        "plan {e_plan:.4} kWh, trace {:.4} kWh",
        e_trace.predicted_kwh
    );
    assert!(e_plan > 0.05 && e_plan < 0.5, "{e_plan} kWh");
    assert!(
        ((e_trace.predicted_kwh - e_plan) / e_plan).abs() < 0.03,
        "plan {e_plan} vs trace {} kWh",
        e_trace.predicted_kwh
    );
    // The case itself: 2 km at the real car's limits.
    assert_eq!(route.length(), 2000.0);
    assert_eq!(case.power_limits, Some((-50_000.0, 150_000.0)));
}

/// The plan at `spacing` and +2.56 % on the carReal route with its power limits.
fn ev_plan(model: &ecodrive::model::Model, spacing: f64) -> ecodrive::plan::Plan {
    let c = presets::all()
        .into_iter()
        .find(|c| c.id == "carReal")
        .unwrap();
    let (lo, hi) = c.input_limits;
    let limits = ecodrive::plan::Limits {
        accel_max: c.accel_max,
        input_min: Some(lo),
        input_max: Some(hi),
        power_min: Some(lo),
        power_max: Some(hi),
    };
    let tmin = ecodrive::plan::minimum_time(&c.route, model, &limits, spacing)
        .unwrap()
        .time;
    ecodrive::plan::plan_speed(
        &c.route,
        model,
        &ecodrive::plan::PlanOptions {
            final_time: Some(1.0256 * tmin),
            limits,
            spacing,
            ..Default::default()
        },
    )
    .unwrap()
}

#[test]
fn a_plan_with_the_fitted_ev_model_converges_on_the_pages_grid() {
    // The page's real-BEV example: EV preset fitted on expressway 027, carReal route, 50 m.
    // With the split inverse's kink at R = 0 unsmoothed the SQP ended at its iteration limit
    // (100) with 1.1 % more energy; smoothed over 0.01 m/s² (plan::discretise) it converges.
    let log = car_log("bev_motives_road_027_expressway_2hz.csv", false);
    let fit = fit_ev(&log, &presets::car_real_preset()).unwrap();
    let p = ev_plan(&fit.model, 50.0);
    assert_eq!(
        p.status,
        ecodrive::plan::PlanStatus::Optimal,
        "after {} iterations",
        p.iterations
    );
    assert!(p.constraint_violation <= 1e-6, "{}", p.constraint_violation);
    let fine = ev_plan(&fit.model, 20.0);
    // The finer grid's plan is within 1 % of the coarse one in the energy the planner
    // minimises (the grids differ slightly). The drive-train losses booked on top are not in
    // the objective, so they follow the grid's accelerations: 4 % apart on these two grids
    // (README, known limitations).
    let lossless = |q: &ecodrive::plan::Plan| q.energy - q.loss_energy.unwrap_or(0.0);
    assert!(
        (lossless(&fine) - lossless(&p)).abs() <= 0.01 * lossless(&p),
        "{} vs {}",
        lossless(&fine),
        lossless(&p)
    );
    assert!(p.loss_energy.unwrap() > 0.0 && fine.loss_energy.unwrap() > 0.0);
}

#[test]
fn a_log_whose_columns_disagree_is_an_error_for_the_ev_preset() {
    // The standstill auxiliary-power estimate read v before any check and panicked (index out
    // of bounds) on a log whose v column is shorter than t.
    let mut log = car_log("bev_motives_road_001_urban_2hz.csv", false);
    log.v.truncate(2);
    assert!(matches!(
        fit_ev(&log, &EvPresetOptions::default()),
        Err(Error::InvalidOption { ref field, .. }) if field == "v"
    ));
}

#[test]
fn failed_cross_validation_fits_and_cells_keep_the_error_code() {
    let udds = car_log("bev_motives_dyno_udds_2hz.csv", true);
    // three samples: too few to fit or to validate on
    let cut = |x: &Option<Vec<f64>>| x.as_ref().map(|x| x[..3].to_vec());
    let short = Log {
        t: udds.t[..3].to_vec(),
        v: udds.v[..3].to_vec(),
        u: udds.u[..3].to_vec(),
        alpha: cut(&udds.alpha),
        power: cut(&udds.power),
        ..udds.clone()
    };
    let preset = presets::car_real_preset();
    let logs = [
        NamedLog {
            name: "udds".into(),
            log: udds,
        },
        NamedLog {
            name: "short".into(),
            log: short.clone(),
        },
    ];
    let cv = cross_validate(&logs, &preset, &ValidationOptions::default()).unwrap();
    // the same failure as fitting the log alone
    let direct = fit_ev(&short, &preset).unwrap_err();
    let failed = cv.fits.iter().find(|f| f.name == "short").unwrap();
    assert_eq!(failed.error_code, Some(direct.kind()), "{failed:?}");
    assert_eq!(failed.error.as_deref(), Some(direct.to_string().as_str()));
    assert!(cv
        .fits
        .iter()
        .any(|f| f.error.is_none() && f.error_code.is_none()));
    let on_short = cv.cell("udds", "short").unwrap();
    let direct = validate(
        &cv_model(&logs[0].log, &preset),
        &short,
        &ValidationOptions::default(),
    );
    assert_eq!(
        on_short.error_code,
        Some(direct.unwrap_err().kind()),
        "{on_short:?}"
    );
    let on_itself = cv.cell("udds", "udds").unwrap();
    assert!(on_itself.error.is_none() && on_itself.error_code.is_none());
}

/// The model `cross_validate` fits on `log`.
fn cv_model(log: &Log, preset: &EvPresetOptions) -> ecodrive::model::Model {
    fit_ev(log, preset).unwrap().model
}
