//! Model estimation on logs generated from the truth plants (paper sections 5.1, 6.1, 7).

use ecodrive::data::Log;
use ecodrive::estimate::{fit, fit_efficiency, FitReport, FitSpec, FixedParam, Method};
use ecodrive::model::{Model, Term};
use ecodrive::sim::{
    generate_log, LogGenOptions, PlantDrive, PlantParams, SlopeProfile, TruthPlant,
};
use ecodrive::Error;

fn truck(lag: f64) -> TruthPlant {
    TruthPlant::Physical(PlantParams {
        motor_lag: lag,
        ..PlantParams::truck()
    })
}

/// 3000 samples at 10 Hz of the US06 cycle (σ_v = 0.05 m/s, σ_u = 1 %, case A slope).
fn us06(seed: u64) -> LogGenOptions {
    LogGenOptions {
        cycle: "us06".into(),
        duration: 299.9,
        seed,
        ..Default::default()
    }
}

fn rel_errors(r: &FitReport, truth: &Model) -> Vec<(Term, f64)> {
    r.terms
        .iter()
        .zip(&r.theta)
        .map(|(&t, &th)| {
            let tr = truth.coefficient(t).unwrap_or(0.0);
            (
                t,
                if tr == 0.0 {
                    f64::INFINITY
                } else {
                    (th - tr) / tr
                },
            )
        })
        .collect()
}

fn max_rel(r: &FitReport, truth: &Model) -> f64 {
    rel_errors(r, truth)
        .iter()
        .map(|e| e.1.abs())
        .fold(0.0, f64::max)
}

const PAPER_TRUCK: [Term; 4] = [Term::U, Term::One, Term::V2, Term::Alpha];

#[test]
fn truck_without_lag_selects_the_papers_structure_within_half_percent() {
    let plant = truck(0.0);
    for seed in 1..=3 {
        let log = generate_log(&plant, &us06(seed)).unwrap();
        assert_eq!(log.len(), 3000);
        let r = fit(&log, &FitSpec::default()).unwrap();
        assert_eq!(r.terms, PAPER_TRUCK, "seed {seed}: dropped {:?}", r.dropped);
        let dropped: Vec<Term> = r.dropped.iter().map(|d| d.term).collect();
        assert!(dropped.contains(&Term::V) && dropped.contains(&Term::Alpha2));
        let e = max_rel(&r, &plant.true_model());
        assert!(
            e < 0.005,
            "seed {seed}: {:?}",
            rel_errors(&r, &plant.true_model())
        );
        assert!(r.fit_percent > 99.0, "{}", r.fit_percent);
        assert!((r.rmse - 0.05).abs() < 0.005, "rmse {}", r.rmse);
    }
}

#[test]
fn truck_with_1s_motor_lag_and_input_lag_term_is_within_half_percent() {
    let plant = truck(1.0);
    let spec = FitSpec {
        input_lag: true.into(),
        ..Default::default()
    };
    for seed in 1..=3 {
        let log = generate_log(&plant, &us06(seed)).unwrap();
        let r = fit(&log, &spec).unwrap();
        assert_eq!(r.terms, PAPER_TRUCK, "seed {seed}: dropped {:?}", r.dropped);
        let e = max_rel(&r, &plant.true_model());
        assert!(
            e < 0.005,
            "seed {seed}: {:?}",
            rel_errors(&r, &plant.true_model())
        );
        let lag = r.input_lag.unwrap();
        assert!((lag.value - 1.0).abs() < 0.02, "T {lag:?}");
        // The paper's inverse form u = θ1 v̇ + θ2 + θ3 v² + θ4 α: θ1 = mR = 4000.
        assert_eq!(r.inverse_form[0].name, "vdot");
        assert!((r.inverse_form[0].value / 4000.0 - 1.0).abs() < 0.005);
    }
}

#[test]
fn truck_with_1s_motor_lag_without_lag_term_is_biased() {
    // The neglected lag makes the simulation-error fit trade θ for phase: this documents the
    // size of the bias (see the report of `examples/paper/fit.rs`).
    let plant = truck(1.0);
    let log = generate_log(&plant, &us06(1)).unwrap();
    let spec = FitSpec {
        terms: Some(PAPER_TRUCK.to_vec()),
        input_lag: false.into(),
        ..Default::default()
    };
    let without = fit(&log, &spec).unwrap();
    let with = fit(
        &log,
        &FitSpec {
            input_lag: true.into(),
            ..spec
        },
    )
    .unwrap();
    let truth = plant.true_model();
    assert!(max_rel(&without, &truth) > 0.005);
    assert!(max_rel(&with, &truth) < 0.005);
    assert!(without.fit_percent < with.fit_percent);
    // The bias is many standard errors: the intervals do not see neglected dynamics.
    let z_max = without
        .terms
        .iter()
        .enumerate()
        .map(|(i, t)| {
            ((without.theta[i] - truth.coefficient(*t).unwrap()) / without.stderr[i]).abs()
        })
        .fold(0.0, f64::max);
    assert!(z_max > 5.0, "z {z_max}");
}

#[test]
fn intervals_cover_the_truth_with_exact_structure() {
    // 50 seeded repetitions of a 1000-sample truck log without lag (structure exact).
    let plant = truck(0.0);
    let truth = plant.true_model();
    let spec = FitSpec {
        terms: Some(PAPER_TRUCK.to_vec()),
        ..Default::default()
    };
    let mut covered = [0usize; 4];
    let reps = 50;
    for seed in 0..reps {
        let opts = LogGenOptions {
            cycle: "us06".into(),
            duration: 99.9,
            seed: 1000 + seed,
            ..Default::default()
        };
        let log = generate_log(&plant, &opts).unwrap();
        assert_eq!(log.len(), 1000);
        let r = fit(&log, &spec).unwrap();
        for (i, t) in r.terms.iter().enumerate() {
            let tr = truth.coefficient(*t).unwrap();
            if r.ci95[i][0] <= tr && tr <= r.ci95[i][1] {
                covered[i] += 1;
            }
        }
    }
    for (i, c) in covered.iter().enumerate() {
        assert!(
            *c as f64 >= 0.9 * reps as f64,
            "term {}: {c}/{reps} intervals cover the truth",
            PAPER_TRUCK[i]
        );
    }
}

#[test]
fn car_power_form_within_half_percent_with_standstill_excluded() {
    let plant = TruthPlant::Physical(PlantParams::car());
    let opts = LogGenOptions {
        slope: SlopeProfile::Flat,
        ..Default::default()
    };
    let log = generate_log(&plant, &opts).unwrap();
    assert!(log.alpha.is_none());
    let r = fit(&log, &FitSpec::default()).unwrap();
    assert_eq!(
        r.terms,
        vec![Term::UOverV, Term::One, Term::V2],
        "{:?}",
        r.dropped
    );
    let e = max_rel(&r, &plant.true_model());
    assert!(e < 0.005, "{:?}", rel_errors(&r, &plant.true_model()));
    let slow = log.v.iter().filter(|&&v| v < 1.0).count();
    assert!(slow > 100);
    assert_eq!(r.samples_excluded, slow);
    assert_eq!(r.samples_used + r.samples_excluded, log.len());
    assert!(r.exclusion_rule.contains("1 m/s"), "{}", r.exclusion_rule);
    assert!(r.segments >= 2);
    assert_eq!(r.simulated.len(), log.len());
    assert!(r.simulated.iter().all(|x| x.is_finite()));
}

#[test]
fn truck_with_10s_lag_needs_the_lag_term() {
    let plant = truck(10.0);
    let log = generate_log(&plant, &us06(1)).unwrap();
    let truth = plant.true_model();
    let without = fit(
        &log,
        &FitSpec {
            input_lag: false.into(),
            ..Default::default()
        },
    )
    .unwrap();
    let with = fit(
        &log,
        &FitSpec {
            input_lag: true.into(),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        max_rel(&without, &truth) > 0.05,
        "{:?}",
        rel_errors(&without, &truth)
    );
    assert_eq!(with.terms, PAPER_TRUCK, "{:?}", with.dropped);
    assert!(
        max_rel(&with, &truth) < 0.01,
        "{:?}",
        rel_errors(&with, &truth)
    );
    let t = with.input_lag.unwrap().value;
    assert!((t / 10.0 - 1.0).abs() < 0.05, "T = {t}");
    assert_eq!(with.model.input_lag, Some(t));
    assert!(with.fit_percent > without.fit_percent + 3.0);
}

#[test]
fn efficiency_is_recovered_within_2_percent() {
    for plant in [TruthPlant::Physical(PlantParams::car()), truck(1.0)] {
        let log = generate_log(&plant, &LogGenOptions::default()).unwrap();
        let spec = FitSpec {
            input_lag: matches!(
                plant,
                TruthPlant::Physical(PlantParams {
                    drive: PlantDrive::Torque { .. },
                    ..
                })
            )
            .into(),
            ..Default::default()
        };
        let r = fit(&log, &spec).unwrap();
        let e = r.efficiency.clone().unwrap();
        assert!((e.drive / 1.1 - 1.0).abs() < 0.02, "{e:?}");
        assert!((e.regen / 0.9 - 1.0).abs() < 0.02, "{e:?}");
        assert!(e.drive_stderr.unwrap() < 0.01 && e.regen_stderr.unwrap() < 0.01);
        assert_eq!(r.model.efficiency, e.efficiency());
    }
    // A log that never regenerates keeps the default regen factor and says so.
    let log = generate_log(&TruthPlant::car(), &LogGenOptions::default()).unwrap();
    let u: Vec<f64> = log.u.iter().map(|x| x.abs()).collect();
    let e = fit_efficiency(&log, log.input, Some(&u), None).unwrap();
    assert_eq!(e.regen, 0.9);
    assert!(e.regen_stderr.is_none() && e.note.is_some());
}

#[test]
fn lsq_fixed_parameters_and_irregular_sampling() {
    let plant = truck(0.0);
    let log = generate_log(&plant, &us06(4)).unwrap();
    let truth = plant.true_model();
    // Irregular sampling: drop every 3rd and 7th sample.
    let keep: Vec<usize> = (0..log.len())
        .filter(|k| k % 3 != 1 && k % 7 != 3)
        .collect();
    let pick = |x: &[f64]| keep.iter().map(|&k| x[k]).collect::<Vec<_>>();
    let irregular = Log {
        t: pick(&log.t),
        v: pick(&log.v),
        u: pick(&log.u),
        alpha: log.alpha.as_deref().map(pick),
        power: log.power.as_deref().map(pick),
        input: log.input,
        warnings: vec![],
    };
    let paper = FitSpec {
        terms: Some(PAPER_TRUCK.to_vec()),
        ..Default::default()
    };
    let r = fit(&irregular, &paper).unwrap();
    assert_eq!(r.samples_used + r.samples_excluded, keep.len());
    assert!(max_rel(&r, &truth) < 0.01, "{:?}", rel_errors(&r, &truth));
    // A fixed parameter stays put, has no standard error and is never dropped.
    let spec = FitSpec {
        fixed: vec![FixedParam {
            term: Term::Alpha,
            value: -9.81,
        }],
        ..Default::default()
    };
    let r = fit(&log, &spec).unwrap();
    let ia = r.terms.iter().position(|&t| t == Term::Alpha).unwrap();
    assert_eq!(r.theta[ia], -9.81);
    assert_eq!(r.stderr[ia], 0.0);
    assert!(r.fixed[ia]);
    assert!(max_rel(&r, &truth) < 0.005);
    // Equation-error LSQ is cruder (measured: 0.1 % on θ_u, 4.5 % on θ_1, 7.2 % on θ_v²)
    // but in the neighbourhood: it is the PEM start.
    let r = fit(
        &log,
        &FitSpec {
            method: Method::Lsq,
            terms: Some(PAPER_TRUCK.to_vec()),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(max_rel(&r, &truth) < 0.1, "{:?}", rel_errors(&r, &truth));
}

fn small_log(n: usize) -> Log {
    let t: Vec<f64> = (0..n).map(|k| k as f64 * 0.1).collect();
    Log {
        v: t.iter().map(|x| 10.0 + x).collect(),
        u: t.iter().map(|x| 2000.0 + 100.0 * x).collect(),
        alpha: None,
        power: None,
        t,
        input: ecodrive::model::InputKind::Force,
        warnings: vec![],
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    // Fewer rows than parameters.
    let e = fit(&small_log(4), &FitSpec::default()).unwrap_err();
    assert!(matches!(e, Error::TooFewRows { .. }), "{e}");
    // Constant speed and input: nothing to identify.
    let mut log = small_log(500);
    log.v = vec![15.0; 500];
    log.u = vec![3000.0; 500];
    let e = fit(&log, &FitSpec::default()).unwrap_err();
    assert_eq!(e.code(), "NOT_IDENTIFIABLE", "{e}");
    // NaN names row and column.
    let mut log = small_log(500);
    log.v[41] = f64::NAN;
    let e = fit(&log, &FitSpec::default()).unwrap_err();
    assert_eq!(
        e,
        Error::NonFinite {
            row: 42,
            column: "v".into()
        }
    );
    // Duplicate terms, no input term, a slope term without slope data.
    let log = small_log(500);
    for terms in [
        vec![Term::U, Term::One, Term::One],
        vec![Term::One, Term::V2],
        vec![Term::U, Term::Alpha],
        vec![Term::UOverV, Term::One],
    ] {
        let spec = FitSpec {
            terms: Some(terms.clone()),
            ..Default::default()
        };
        let e = fit(&log, &spec).unwrap_err();
        assert_eq!(e.code(), "INVALID_OPTION", "{terms:?}: {e}");
    }
    // Non-increasing time, mismatched lengths, efficiency without power.
    let mut log = small_log(500);
    log.t[10] = log.t[9];
    assert_eq!(
        fit(&log, &FitSpec::default()).unwrap_err().code(),
        "NON_INCREASING_TIME"
    );
    let mut log = small_log(500);
    log.u.pop();
    assert!(fit(&log, &FitSpec::default()).is_err());
    let spec = FitSpec {
        fit_efficiency: Some(true),
        ..Default::default()
    };
    assert_eq!(
        fit(&small_log(500), &spec).unwrap_err().code(),
        "INVALID_OPTION"
    );
    // Options are checked.
    let spec = FitSpec {
        tolerance: f64::NAN,
        ..Default::default()
    };
    assert_eq!(
        fit(&small_log(500), &spec).unwrap_err().code(),
        "INVALID_OPTION"
    );
    // The spec deserialises from camelCase JSON and rejects unknown fields.
    let s: FitSpec =
        serde_json::from_str(r#"{"inputLag": true, "terms": ["u", "1", "v2"]}"#).unwrap();
    assert!(s.input_lag == ecodrive::estimate::InputLag::On && s.terms.unwrap().len() == 3);
    assert!(serde_json::from_str::<FitSpec>(r#"{"inputlag": true}"#).is_err());
    // inputLag is true, false or "auto" (the default); folds are 2…10.
    let s: FitSpec = serde_json::from_str(r#"{"inputLag": "auto", "selection": "aic"}"#).unwrap();
    assert_eq!(s.input_lag, ecodrive::estimate::InputLag::Auto);
    assert_eq!(
        FitSpec::default().input_lag,
        ecodrive::estimate::InputLag::Auto
    );
    assert!(serde_json::from_str::<FitSpec>(r#"{"inputLag": "sometimes"}"#).is_err());
    assert!(serde_json::from_str::<FitSpec>(r#"{"selection": "bic"}"#).is_err());
    for folds in [0, 1, 11] {
        let spec = FitSpec {
            folds,
            ..Default::default()
        };
        assert_eq!(
            fit(&small_log(500), &spec).unwrap_err().code(),
            "INVALID_OPTION",
            "folds {folds}"
        );
    }
}

mod no_panic {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
        /// Arbitrary (also non-finite, negative, unsorted) logs give Ok or a typed error.
        #[test]
        fn fit_never_panics(
            rows in proptest::collection::vec(
                (
                    prop_oneof![1 => -1.0f64..0.0, 300 => 0.01f64..1.0],
                    prop_oneof![1 => Just(f64::NAN), 1 => -1.0f64..0.0, 300 => 0.0f64..30.0],
                    -1e4f64..1e4,
                    -0.1f64..0.1,
                ),
                0..80,
            ),
            power_form in any::<bool>(),
            lag in any::<bool>(),
        ) {
            let mut t = 0.0;
            let mut log = Log {
                t: vec![], v: vec![], u: vec![], alpha: Some(vec![]), power: Some(vec![]),
                input: if power_form { ecodrive::model::InputKind::Power } else { ecodrive::model::InputKind::Force },
                warnings: vec![],
            };
            for (dt, v, u, a) in rows {
                t += dt;
                log.t.push(t);
                log.v.push(v);
                log.u.push(u);
                log.alpha.as_mut().unwrap().push(a);
                log.power.as_mut().unwrap().push(u * 0.5);
            }
            let spec = FitSpec { input_lag: lag.into(), ..Default::default() };
            if let Ok(r) = fit(&log, &spec) {
                prop_assert!(r.theta.iter().all(|x| x.is_finite()));
                prop_assert!(r.simulated.iter().all(|x| x.is_finite()));
            }
        }
    }
}

#[test]
fn the_log_generator_names_a_bad_plant_parameter_instead_of_panicking() {
    let opts = us06(1);
    let field = |plant: TruthPlant| match generate_log(&plant, &opts) {
        Err(Error::InvalidOption { field, .. }) => field,
        other => panic!("{plant:?}: {:?}", other.map(|l| l.v.len())),
    };
    let t = PlantParams::truck();
    let c = PlantParams::car();
    assert_eq!(
        field(TruthPlant::Physical(PlantParams { mass: 0.0, ..t })),
        "plant.mass"
    );
    assert_eq!(
        field(TruthPlant::Physical(PlantParams {
            mass: f64::NAN,
            ..t
        })),
        "plant.mass"
    );
    assert_eq!(
        field(TruthPlant::Physical(PlantParams {
            drive: PlantDrive::Torque { radius: -0.1 },
            ..t
        })),
        "plant.radius"
    );
    assert_eq!(
        field(TruthPlant::Physical(PlantParams {
            frontal_area: -1.0,
            ..c
        })),
        "plant.frontalArea"
    );
    // finite parameters whose model has an infinite coefficient (panicked before)
    assert_eq!(
        field(TruthPlant::Physical(PlantParams {
            air_density: 1e308,
            ..t
        })),
        "plant"
    );
    assert_eq!(
        field(TruthPlant::Physical(PlantParams {
            rolling_resistance: 1e308,
            ..t
        })),
        "plant"
    );
    assert!(generate_log(&TruthPlant::Physical(t), &opts).is_ok());
}

/// The fit-family study's family (issue 20), shared with `examples/paper/fit_family.rs`.
#[path = "../examples/paper/fit_family.rs"]
#[allow(dead_code)]
mod fit_family;

/// The default fit on a subset of the seeded family: every third member (trucks and cars, all
/// lags, both noise levels, all five drives), held to the issue's targets (README,
/// **fit-family**): the true structure in ≥ 95 % of logs, every θ within 1 % in ≥ 90 %, the
/// 95 % intervals covering ≥ 90 % of the coefficients, every lag within 5 % where T_m ≥ 0.5 s.
#[test]
fn the_default_fit_on_the_seeded_family() {
    let which: Vec<usize> = (0..fit_family::FAMILY_SIZE).step_by(3).collect();
    let out = fit_family::study(&which);
    let s = &out["summary"];
    let f = |k: &str| s[k].as_f64().unwrap();
    assert_eq!(s["logs"].as_u64().unwrap() as usize, which.len(), "{out}");
    assert!(f("trueStructurePercent") >= 95.0, "{s}");
    assert!(f("lagWithin5PercentPercent") >= 100.0, "{s}");
    assert!(f("allThetaWithin1PercentPercent") >= 90.0, "{s}");
    assert!(f("intervalCoveragePercent") >= 90.0, "{s}");
}

/// A car (power form) with a 1.5 s motor lag whose log starts at rest, so that its first run
/// starts after the excluded slow samples: with the true terms and the lag, every θ and T is
/// within its 95 % interval of the truth, as for any run (the lag state runs from the log's
/// first sample through the excluded ones; family member 7, low noise).
#[test]
fn a_lagged_car_log_starting_at_rest_is_fitted_without_bias() {
    let fam = fit_family::family();
    let m = &fam[7];
    assert!(
        matches!(
            m.plant,
            TruthPlant::Physical(PlantParams {
                drive: PlantDrive::Power,
                ..
            })
        ) && m.plant.motor_lag() == 1.5
    );
    let log = generate_log(&m.plant, &m.opts).unwrap();
    assert!(log.v[0] < 1.0, "the drive starts at rest");
    let tr = fit_family::truth(m);
    let spec = FitSpec {
        terms: Some(tr.terms.clone()),
        input_lag: true.into(),
        ..Default::default()
    };
    let r = fit(&log, &spec).unwrap();
    assert!(r.segments > 1, "{}", r.segments);
    for (j, t) in tr.terms.iter().enumerate() {
        let i = r.terms.iter().position(|x| x == t).unwrap();
        let [lo, hi] = r.ci95[i];
        assert!(
            lo <= tr.theta[j] && tr.theta[j] <= hi,
            "{t}: {} ∉ [{lo}, {hi}]",
            tr.theta[j]
        );
    }
    let lag = r.input_lag.unwrap();
    assert!((lag.value - 1.5).abs() <= 2.0 * lag.stderr, "{lag:?}");
}

/// A log longer than the selection's sub-log (30 000 samples, truck with T_m = 1 s): the
/// structure is chosen on the sub-log, the chosen one refitted on every used sample; the result
/// is the truth's structure and lag, with θ within 1 % and intervals that cover it. The truth
/// θ_α = −g and θ_1 = −c_r g are the small-angle model of the plant's g (sin α + c_r cos α):
/// with 26 000 samples the intervals are narrow enough to see that, so they are widened by the
/// approximation's error at the steepest slope (|θ| α²/6 for sin α ≈ α, |θ| α²/2 for cos α ≈ 1).
#[test]
fn a_long_log_is_selected_on_a_sub_log_and_fitted_on_all_samples() {
    let plant = TruthPlant::truck();
    let log = generate_log(
        &plant,
        &LogGenOptions {
            cycle: "wltc_class3b".into(),
            duration: 2999.95,
            seed: 3,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(log.len(), 30_000);
    let r = fit(&log, &FitSpec::default()).unwrap();
    let tr = plant.true_model();
    assert!(r.selection_rule.contains("sub-log"), "{}", r.selection_rule);
    assert_eq!(r.samples_used + r.samples_excluded, log.len());
    assert!(r.samples_used > 20_000, "{}", r.samples_used);
    assert_eq!(r.terms.len(), tr.terms.len(), "{:?}", r.terms);
    let a2 = log
        .alpha
        .as_ref()
        .unwrap()
        .iter()
        .fold(0.0f64, |m, a| m.max(a * a));
    for (j, t) in tr.terms.iter().enumerate() {
        let i = r.terms.iter().position(|x| x == t).expect("true term kept");
        let th = tr.theta[j];
        assert!(
            (r.theta[i] / th - 1.0).abs() < 0.01,
            "{t}: {} vs {th}",
            r.theta[i]
        );
        let slack = match t {
            Term::Alpha => th.abs() * a2 / 6.0,
            Term::One => th.abs() * a2 / 2.0,
            _ => 0.0,
        };
        let [lo, hi] = r.ci95[i];
        assert!(
            lo - slack <= th && th <= hi + slack,
            "{t}: {th} ∉ [{lo}, {hi}] ± {slack}"
        );
    }
    let lag = r.input_lag.expect("the lag is kept").value;
    assert!((lag / plant.motor_lag() - 1.0).abs() < 0.05, "{lag}");
    assert_eq!(r.status, ecodrive::estimate::FitStatus::Converged);
}

/// A log whose speed and input are uncorrelated noise (what the page's e2e check builds): the
/// default fit either refuses it with a typed error or names a coefficient that violates its
/// physical rule.
/// A force log of `n` samples at 10 Hz whose input is a seeded Gaussian AR(1) process (time
/// constant 20 s) and whose speed is `speed(k, y_k, x_k)` of the input's normalised state y_k
/// and a second, independent one x_k.
fn noise_log(seed: u64, speed: impl Fn(f64, f64, f64) -> f64) -> Log {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(seed);
    let (n, dt) = (3000, 0.1);
    let a: f64 = (-dt / 20.0f64).exp();
    let b = (1.0 - a * a).sqrt();
    let (mut x, mut y, mut v_prev) = (0.0, 0.0, 15.0);
    let (mut v, mut u) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        let gx: f64 = StandardNormal.sample(&mut rng);
        let gy: f64 = StandardNormal.sample(&mut rng);
        x = a * x + b * gx;
        y = a * y + b * gy;
        v_prev = speed(v_prev, y, x);
        v.push(v_prev);
        u.push(2000.0 + 1500.0 * y);
    }
    Log {
        t: (0..n).map(|k| k as f64 * dt).collect(),
        v,
        u,
        alpha: None,
        power: None,
        input: ecodrive::model::InputKind::Force,
        warnings: vec![],
    }
}

/// Every coefficient whose physical rule the fit breaks has a warning naming it.
fn assert_each_violation_warned(r: &FitReport) {
    for c in r.physics.iter().filter(|c| !c.ok) {
        let named = format!("physics: θ[{}]", c.term);
        assert!(
            r.warnings.iter().any(|w| w.starts_with(&named)),
            "no warning names {}: {:?}",
            c.term,
            r.warnings
        );
    }
}

#[test]
fn an_input_that_decelerates_is_named_in_a_physics_warning() {
    // v̇ = −10⁻⁴ (u − 2000): the logged force slows the vehicle, against the rule that the
    // input accelerates.
    let log = noise_log(4, |v, y, _| v - 0.1 * 1e-4 * 1500.0 * y);
    let r = fit(&log, &FitSpec::default()).expect("fitted, with warnings");
    let u = r
        .physics
        .iter()
        .find(|c| c.term == Term::U)
        .expect("u is fitted");
    assert!(!u.ok && u.value < 0.0, "{:?} {:?}", r.terms, r.theta);
    assert_each_violation_warned(&r);
}

#[test]
fn uncorrelated_speed_and_input_are_fitted_with_each_violation_warned() {
    // Speed and force as two independent AR(1) processes: the fit may keep u alone (a small
    // positive gain is physical) or break a rule; whatever it breaks, it says so, on every seed.
    let mut broken = 0;
    for seed in 0..6 {
        let log = noise_log(seed, |_, _, x| 15.0 + 3.0 * x);
        let r = fit(&log, &FitSpec::default()).expect("noise is fitted");
        assert_each_violation_warned(&r);
        broken += usize::from(r.physics.iter().any(|c| !c.ok));
    }
    // measured: seeds 0, 2 and 5 break a rule (the input decelerates, or the road load
    // accelerates); the test needs some to, or it would check nothing
    assert!(broken >= 2, "only {broken} of 6 noise logs break a rule");
}
