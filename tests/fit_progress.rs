//! The progress callback of the fit and of the EV preset: `(done, total)` starts at 0, never
//! decreases, keeps one total, ends at `(total, total)` once, and the result is bit-identical to
//! the fit without a callback.

use ecodrive::data::Log;
use ecodrive::estimate::{fit, fit_ev, fit_ev_with_progress, fit_with_progress, FitSpec};
use ecodrive::sim::{generate_log, LogGenOptions, TruthPlant};

/// Checks the reports of one fit (module docs) and returns the total.
fn check_reports(seen: &[(usize, usize)]) -> usize {
    assert!(seen.len() >= 2, "{seen:?}");
    let total = seen[0].1;
    assert_eq!(seen[0], (0, total), "starts at 0: {seen:?}");
    assert!(seen.iter().all(|&(_, t)| t == total), "one total: {seen:?}");
    assert!(
        seen.windows(2).all(|w| w[1].0 > w[0].0),
        "done increases with each report: {seen:?}"
    );
    assert_eq!(*seen.last().unwrap(), (total, total), "ends at total");
    assert_eq!(seen.iter().filter(|&&(d, _)| d == total).count(), 1);
    total
}

fn json<T: serde::Serialize>(x: &T) -> String {
    serde_json::to_string(x).unwrap()
}

#[test]
fn the_default_fit_reports_candidates_folds_and_the_refit_and_gives_the_same_result() {
    // 30 000 samples: the candidates are fitted on a sub-log, the chosen one refitted on all.
    let log = generate_log(
        &TruthPlant::truck(),
        &LogGenOptions {
            cycle: "wltc_class3b".into(),
            duration: 2999.95,
            seed: 3,
            ..Default::default()
        },
    )
    .unwrap();
    let spec = FitSpec::default();
    let mut seen = Vec::new();
    let mut f = |d: usize, t: usize| seen.push((d, t));
    let with = fit_with_progress(&log, &spec, Some(&mut f)).unwrap();
    let total = check_reports(&seen);
    let without = fit(&log, &spec).unwrap();
    assert_eq!(json(&with), json(&without), "the callback only observes");
    // Room for every candidate of both lag paths (the first candidate has all n terms; the
    // input stays, so a path has at most n fits), each with its fit and 3 folds, plus the refit.
    let candidates = with.candidates.len();
    let n = with.candidates[0].terms.len();
    assert!(
        with.selection_rule.contains("sub-log"),
        "{}",
        with.selection_rule
    );
    assert_eq!(
        total,
        2 * n * (1 + 3) + 1,
        "{candidates} candidates of {n} terms"
    );
    // Each candidate tried gave its fit step and 3 fold steps: at least 4 reports per candidate
    // (fewer reports than that would mean steps were skipped instead of counted).
    assert!(
        seen.len() > 4 * candidates,
        "{} reports for {candidates} candidates",
        seen.len()
    );
}

#[test]
fn a_fit_of_given_terms_without_selection_reports_one_step_and_the_end() {
    let log = generate_log(
        &TruthPlant::truck(),
        &LogGenOptions {
            cycle: "us06".into(),
            duration: 299.9,
            seed: 1,
            ..Default::default()
        },
    )
    .unwrap();
    let spec: FitSpec =
        serde_json::from_str(r#"{"terms": ["u", "1", "v2", "alpha"], "inputLag": false}"#).unwrap();
    let mut seen = Vec::new();
    let mut f = |d: usize, t: usize| seen.push((d, t));
    let with = fit_with_progress(&log, &spec, Some(&mut f)).unwrap();
    assert_eq!(check_reports(&seen), 2);
    assert_eq!(json(&with), json(&fit(&log, &spec).unwrap()));
}

#[test]
fn the_ev_preset_reports_the_speed_fit_and_each_power_window() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/logs/bev_motives_road_001_urban_2hz.csv"
    ))
    .unwrap();
    let log = Log::parse(&text, &ecodrive::presets::car_log_options(false)).unwrap();
    let opts = ecodrive::presets::car_real_preset();
    let mut seen = Vec::new();
    let mut f = |d: usize, t: usize| seen.push((d, t));
    let with = fit_ev_with_progress(&log, &opts, Some(&mut f)).unwrap();
    let total = check_reports(&seen);
    assert_eq!(total, 2 + with.derivative_window_search.len());
    assert_eq!(with.derivative_window_search.len(), 4);
    assert_eq!(json(&with), json(&fit_ev(&log, &opts).unwrap()));
}

#[test]
fn a_bad_log_is_an_error_with_no_end_reported() {
    let log = Log {
        t: vec![0.0, 1.0, 0.5],
        v: vec![1.0; 3],
        u: vec![1.0; 3],
        alpha: None,
        power: None,
        input: ecodrive::model::InputKind::Force,
        warnings: vec![],
    };
    let mut seen = Vec::new();
    let mut f = |d: usize, t: usize| seen.push((d, t));
    assert!(fit_with_progress(&log, &FitSpec::default(), Some(&mut f)).is_err());
    assert!(seen.iter().all(|&(d, t)| d < t), "{seen:?}");
}
