//! Section 4 of the paper: model-free LQ-RL against model-based LQ under a neglected time
//! constant (table extraTimeConst), M_S / M_T against an independent computation, and the
//! Riccati limit of the policy iteration.

use ecodrive::control::dare::dlqr;
use ecodrive::robust::evaluate::sensitivity_peaks;
use ecodrive::robust::{
    evaluate_design, lqrl_policy_iteration, robustness_study, LqrlOptions, LqrlStatus, ServoPlant,
    Study, StudyOptions, PAPER_TABLE,
};
use ecodrive::Error;
use nalgebra::{DMatrix, DVector};
use std::sync::OnceLock;

/// The default study (5000 transitions per data set, σ_e = 0.1, σ_0 = 1, episodes of 200,
/// seed 1), computed once for all tests.
fn default_study() -> &'static Study {
    static S: OnceLock<Study> = OnceLock::new();
    S.get_or_init(|| robustness_study(&StudyOptions::default()).expect("default study"))
}

#[test]
fn mf_rise_time_is_at_least_five_times_mb_and_grows_with_tau() {
    let s = default_study();
    let rows = &s.rows;
    for r in rows {
        eprintln!(
            "tau {}: mf {:?} (paper {:?}) mb {:?} (paper {:?}) qu mf {:?} mb {:?}",
            r.tau,
            r.rise_time_model_free,
            r.paper_model_free,
            r.rise_time_model_based,
            r.paper_model_based,
            r.qu_model_free,
            r.qu_model_based
        );
        let (mf, mb) = (
            r.rise_time_model_free.unwrap(),
            r.rise_time_model_based.unwrap(),
        );
        // Constraints hold at the chosen designs.
        assert!(r.ms_model_free.unwrap() <= 1.7 && r.mt_model_free.unwrap() <= 1.3);
        assert!(r.ms_model_based.unwrap() <= 1.7 && r.mt_model_based.unwrap() <= 1.3);
        if r.tau >= 0.05 {
            assert!(mf >= 5.0 * mb, "tau {}: mf {mf} mb {mb}", r.tau);
        }
    }
    // taus are ordered 0.2, 0.1, …, 0: model-free rise time strictly decreases along them.
    for w in rows.windows(2) {
        let (a, b) = (
            w[0].rise_time_model_free.unwrap(),
            w[1].rise_time_model_free.unwrap(),
        );
        assert!(a > b, "tau {} → {}: {a} ≤ {b}", w[0].tau, w[1].tau);
    }
}

#[test]
fn tau_zero_both_designs_give_the_same_rise_time() {
    let r = default_study().rows.iter().find(|r| r.tau == 0.0).unwrap();
    let (mf, mb) = (
        r.rise_time_model_free.unwrap(),
        r.rise_time_model_based.unwrap(),
    );
    assert!((mf - mb).abs() < 1e-3 * mb, "{mf} vs {mb}");
    // At τ = 0 the model is exact and the fastest design within the margins is the one on
    // the M_T bound: M_T ≤ 1.3 is active (the bisection's last step is within 1e-3 of it),
    // M_S ≤ 1.7 is not, and the rise time is what that design gives (README, **robust**;
    // `bench/robust/definitions.py` recomputes it independently, 0.396 s).
    let o = StudyOptions::default();
    let (ms, mt) = (r.ms_model_based.unwrap(), r.mt_model_based.unwrap());
    assert!(mt <= o.mt_max + 1e-9 && mt > o.mt_max - 1e-3, "M_T {mt}");
    assert!(ms < o.ms_max - 0.1, "M_S {ms}");
    assert!(mb > 0.3 && mb < 0.5, "{mb}");
}

#[test]
fn the_default_study_gives_the_committed_rise_times() {
    // The README's table is written from the committed study (`paper/results/robust.json`,
    // `make paper`): every rise time of the default study must still be the committed one.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/paper/results/robust.json");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(
        json["rows"].as_array().unwrap().len(),
        default_study().rows.len()
    );
    for (row, c) in default_study()
        .rows
        .iter()
        .zip(json["rows"].as_array().unwrap())
    {
        assert_eq!(Some(row.tau), c["tau"].as_f64());
        for (ours, key) in [
            (row.rise_time_model_free, "riseTimeModelFree"),
            (row.rise_time_model_based, "riseTimeModelBased"),
        ] {
            let (x, e) = (ours.unwrap(), c[key].as_f64().unwrap());
            assert!(
                (x - e).abs() <= 1e-6 * e,
                "τ {}: {key} {x} against {e} in robust.json (rerun `make paper` if meant)",
                row.tau
            );
        }
    }
}

#[test]
fn lqrl_gain_converges_to_the_riccati_gain_when_tau_is_zero() {
    let p = ServoPlant::new(0.0, 0.1).unwrap();
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 0.0]));
    for qu in [1e2, 1e-1, 1.1e-3] {
        let r = lqrl_policy_iteration(&p, qu, &LqrlOptions::default()).unwrap();
        assert_eq!(r.status, LqrlStatus::Converged);
        let d = dlqr(&p.a, &p.b, &q, &DMatrix::from_element(1, 1, qu)).unwrap();
        assert!(d.ok(), "{}", d.message);
        let err = ((r.gain[0] - d.k[0]).powi(2) + (r.gain[1] - d.k[1]).powi(2)).sqrt() / d.k.norm();
        assert!(
            err < 1e-6,
            "qu {qu}: {:?} vs {} (rel err {err:e})",
            r.gain,
            d.k
        );
    }
}

#[test]
fn model_based_rise_time_against_the_paper() {
    // With σ_e = 1 white exploration (samples 2000, otherwise defaults) the biased 2-state
    // estimate reproduces the paper's model-based column at τ = 0.2 and 0.02 within 10 %.
    // Measured (cargo run --example paper -- robust with these settings): 2.175, 1.311, 0.732,
    // 0.464, 0.421, 0.396 against the paper's 2.15, 1.11, 0.64, 0.46, 0.31, 0.22; τ = 0.1, 0.05
    // are 18 % and 14 % high and τ = 0.01, 0 cannot match under the stated M_S/M_T definitions
    // (at τ = 0 the model is exact and M_T ≤ 1.3 binds at t_r = 0.396).
    let o = StudyOptions {
        taus: vec![0.2, 0.02],
        exploration_noise: 1.0,
        samples: 2000,
        ..Default::default()
    };
    let s = robustness_study(&o).unwrap();
    for r in &s.rows {
        let mb = r.rise_time_model_based.unwrap();
        let paper = r.paper_model_based.unwrap();
        assert!(
            (mb - paper).abs() <= 0.10 * paper,
            "tau {}: {mb} vs paper {paper}",
            r.tau
        );
    }
    assert_eq!(PAPER_TABLE.len(), 6);
}

#[test]
fn sensitivity_peaks_match_the_independent_python_computation() {
    // Values from tests/reference/sensitivity_peaks.py (numpy/scipy; regenerate with
    // `python3 tests/reference/sensitivity_peaks.py`, output in sensitivity_peaks.txt):
    //   tau=0.1 K=[2.0, 1.5, 0]: Ms=1.203176643 Mt=1.015750761
    //   tau=0.05 K=[10.0, 3.0, 0]: Ms=1.560597292 Mt=1.463082872
    for (tau, k, ms, mt) in [
        (0.1, [2.0, 1.5], 1.203176643, 1.015750761),
        (0.05, [10.0, 3.0], 1.560597292, 1.463082872),
    ] {
        let p = ServoPlant::new(tau, 0.1).unwrap();
        let peaks = sensitivity_peaks(&p.a, &p.b, &p.pad_gain(k), p.h);
        assert!((peaks.ms - ms).abs() < 1e-3, "{peaks:?}");
        assert!((peaks.mt - mt).abs() < 1e-3, "{peaks:?}");
        let e = evaluate_design(&p, k);
        assert!((e.ms - ms).abs() < 1e-3 && (e.mt - mt).abs() < 1e-3);
    }
}

#[test]
fn bad_study_options_are_typed_errors() {
    let cases: Vec<(StudyOptions, &str)> = vec![
        (
            StudyOptions {
                taus: vec![0.1, -0.2],
                ..Default::default()
            },
            "taus[1]",
        ),
        (
            StudyOptions {
                h: 0.0,
                ..Default::default()
            },
            "h",
        ),
        (
            StudyOptions {
                ms_max: 1.0,
                ..Default::default()
            },
            "msMax",
        ),
        (
            StudyOptions {
                qu_grid: vec![1.0, f64::NAN],
                ..Default::default()
            },
            "quGrid[1]",
        ),
    ];
    for (o, field) in cases {
        match robustness_study(&o) {
            Err(Error::InvalidOption { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    // JSON spelling: camelCase, unknown fields rejected, defaults filled in.
    let o: StudyOptions = serde_json::from_str(r#"{"taus":[0.1],"msMax":1.8}"#).unwrap();
    assert_eq!((o.ms_max, o.mt_max, o.h), (1.8, 1.3, 0.1));
    assert!(serde_json::from_str::<StudyOptions>(r#"{"tauz":[0.1]}"#).is_err());
}

#[test]
fn neglected_state_biases_model_free_learning_but_not_the_model_based_design() {
    // Why model-free degrades: with τ > 0 the (x1, x2, u) data of the 3-state plant do not fit
    // a quadratic Q-function (TD residual far above the τ = 0 rounding level), and at a Q_u
    // where the model-based gain is fine the learned gain violates the margins on the true plant.
    let o = LqrlOptions::default();
    let p0 = ServoPlant::new(0.0, 0.1).unwrap();
    let r0 = lqrl_policy_iteration(&p0, 5e-2, &o).unwrap();
    let p = ServoPlant::new(0.2, 0.1).unwrap();
    let r = lqrl_policy_iteration(&p, 5e-2, &o).unwrap();
    eprintln!(
        "td residual tau 0: {:e}, tau 0.2: {:e}; gain {:?} status {:?}",
        r0.td_residual, r.td_residual, r.gain, r.status
    );
    assert!(r0.td_residual < 1e-9, "{}", r0.td_residual);
    assert!(r.td_residual > 1e-4, "{}", r.td_residual);
    let mf = evaluate_design(&p, r.gain);
    let mb = ecodrive::robust::model_based_design(&p, 5e-2, &o).unwrap();
    let mbe = evaluate_design(&p, mb.gain);
    eprintln!("mf {mf:?}\nmb {mbe:?}");
    assert!(mbe.feasible(1.7, 1.3), "{mbe:?}");
    assert!(!mf.feasible(1.7, 1.3), "{mf:?}");
}
