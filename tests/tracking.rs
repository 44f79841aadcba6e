//! Closed-loop tracking on the paper's case A truck (section 7.1, figures optTra and
//! optTra_noSlope): feedforward + gain-scheduled LQ PI with anti-windup.

use ecodrive::control::{design_controller, Controller, ControllerOptions, Reference};
use ecodrive::data::Route;
use ecodrive::model::{Model, Term};
use ecodrive::presets::{case_a_route, CASE_A_INPUT_MAX};
use ecodrive::sim::{
    simulate, Disturbance, PlantParams, SimRequest, Trace, TraceStatus, TruthPlant,
};
use ecodrive::Error;

const H: f64 = 0.1;

/// A limit-respecting reference on `route`: v_cap(x) = limit(x) − `margin`, forward/backward
/// passes with |v̇| ≤ `accel` on a 1 m grid (start and end at rest), mapped to time, resampled
/// at H and smoothed by a centred 4 s moving average (which bounds the jerk and keeps
/// |v̇| ≤ accel); x = ∫v dt, v̇ by forward differences, α(x) from the route.
fn limit_reference(route: &Route, accel: f64, margin: f64) -> Reference {
    let len = route.length();
    let n = len as usize + 1;
    let xs: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let mut v: Vec<f64> = xs.iter().map(|&x| route.limit_at(x) - margin).collect();
    v[0] = 0.0;
    v[n - 1] = 0.0;
    for i in 1..n {
        v[i] = v[i].min((v[i - 1] * v[i - 1] + 2.0 * accel).sqrt());
    }
    for i in (0..n - 1).rev() {
        v[i] = v[i].min((v[i + 1] * v[i + 1] + 2.0 * accel).sqrt());
    }
    let mut ts = vec![0.0; n];
    for i in 1..n {
        ts[i] = ts[i - 1] + 2.0 / (v[i] + v[i - 1]);
    }
    let t_end = ts[n - 1];
    let m = (t_end / H).ceil() as usize + 1;
    let mut j = 0;
    let raw: Vec<f64> = (0..m)
        .map(|k| {
            let t = k as f64 * H;
            while j + 2 < n && ts[j + 1] <= t {
                j += 1;
            }
            if t >= t_end {
                return 0.0;
            }
            let w = ((t - ts[j]) / (ts[j + 1] - ts[j])).clamp(0.0, 1.0);
            v[j] + w * (v[j + 1] - v[j])
        })
        .collect();
    let half = 20usize; // 41 samples = 4 s window
    let pad = m + 2 * half;
    let padded: Vec<f64> = (0..pad)
        .map(|i| {
            if i < half || i >= half + m {
                0.0
            } else {
                raw[i - half]
            }
        })
        .collect();
    let mut cum = vec![0.0; pad + 1];
    for i in 0..pad {
        cum[i + 1] = cum[i] + padded[i];
    }
    let total = m + 2 * half;
    let vs: Vec<f64> = (0..total)
        .map(|i| {
            let lo = i.saturating_sub(2 * half);
            let hi = (i + 1).min(pad);
            (cum[hi] - cum[lo]) / (2 * half + 1) as f64
        })
        .collect();
    let t: Vec<f64> = (0..total).map(|k| k as f64 * H).collect();
    Reference::from_speed(t, vs, 0.0, Some(route)).expect("valid reference")
}

/// The truck model with every θ perturbed by ±0.5 % (the paper's fitted accuracy).
fn fitted_model(with_slope: bool) -> Model {
    let truth = PlantParams::truck().true_model();
    let mut terms = vec![];
    let mut theta = vec![];
    for (i, (t, th)) in truth.terms.iter().zip(&truth.theta).enumerate() {
        if !with_slope && matches!(t, Term::Alpha | Term::Alpha2) {
            continue;
        }
        terms.push(*t);
        theta.push(th * if i % 2 == 0 { 1.005 } else { 0.995 });
    }
    Model::new(terms, theta, truth.input).unwrap()
}

fn truck_controller(model: &Model, anti_windup: bool) -> Controller {
    design_controller(
        model,
        &ControllerOptions {
            input_min: Some(-CASE_A_INPUT_MAX),
            input_max: Some(CASE_A_INPUT_MAX),
            anti_windup,
            ..Default::default()
        },
    )
    .unwrap()
}

fn run(model: Model, plant: PlantParams, dist: Disturbance) -> (Trace, Reference) {
    let route = case_a_route();
    let reference = limit_reference(&route, 0.5, 1.0);
    let controller = truck_controller(&model, true);
    let mut req = SimRequest::new(
        TruthPlant::Physical(plant),
        model,
        controller,
        reference.clone(),
    );
    req.route = Some(route);
    req.disturbance = dist;
    (simulate(&req).unwrap(), reference)
}

fn show(name: &str, tr: &Trace) {
    let m = &tr.metrics;
    println!(
        "{name}: status {:?} T {:.1} s, dist {:.1} m, E {:.4} kWh, rms {:.4}, max {:.4}, excess {:.4}, share {:.4}, sat {:.4}",
        tr.status,
        m.final_time,
        m.distance,
        m.energy / 3.6e6,
        m.rms_error,
        m.max_error,
        m.max_limit_excess,
        m.feedback_share,
        m.saturated_fraction
    );
}

#[test]
fn reference_respects_the_limits_and_the_acceleration_bound() {
    let route = case_a_route();
    let r = limit_reference(&route, 0.5, 1.0);
    r.validate().unwrap();
    let worst =
        r.x.iter()
            .zip(&r.v)
            .map(|(&x, &v)| v - route.limit_at(x))
            .fold(f64::NEG_INFINITY, f64::max);
    assert!(worst < -0.5, "reference within 0.5 m/s of a limit: {worst}");
    let amax = r.vdot.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    assert!(amax <= 0.5 + 1e-9, "{amax}");
    assert!(
        (r.x.last().unwrap() - 20_000.0).abs() < 5.0,
        "{}",
        r.x.last().unwrap()
    );
}

#[test]
fn model_with_slope_tracks_case_a_on_feedforward() {
    let (tr, reference) = run(
        fitted_model(true),
        PlantParams::truck(),
        Disturbance::default(),
    );
    show("with slope", &tr);
    let planned = reference.planned_energy(&fitted_model(true), true);
    let m = tr.metrics;
    println!("planned {:.4} kWh", planned / 3.6e6);
    assert_eq!(tr.status, TraceStatus::Completed);
    assert!(
        (m.energy - planned).abs() < 0.02 * planned,
        "{} vs {planned}",
        m.energy
    );
    assert!(m.rms_error < 0.2, "{}", m.rms_error);
    assert!(m.max_limit_excess < 0.278, "{}", m.max_limit_excess);
    assert!(m.feedback_share < 0.10, "{}", m.feedback_share);
    assert!((m.distance - 20_000.0).abs() < 20.0, "{}", m.distance);
}

/// Case A planned by the temporal optimisation (20 m grid, |v̇| ≤ 0.8 m/s², |u| ≤ 4000 N·m)
/// with the ±0.5 % model and the plant's 1 s motor lag known to the feedforward, resampled at
/// the control step and smoothed over 2 s; tracked on the truth plant with speed noise.
fn planned_run(slowdown: f64) -> (Trace, f64, f64) {
    use ecodrive::plan::{self, Limits, PlanOptions};
    use ecodrive::presets::CASE_A_ACCEL_MAX;
    let route = case_a_route();
    let mut model = fitted_model(true);
    model.input_lag = Some(1.0);
    let limits = Limits::symmetric(CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX);
    let mt = plan::minimum_time(&route, &model, &limits, 20.0).unwrap();
    let p = plan::plan_speed(
        &route,
        &model,
        &PlanOptions {
            final_time: Some((1.0 + slowdown) * mt.time),
            limits,
            spacing: 20.0,
            reference: false,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(p.status, plan::PlanStatus::Optimal);
    let reference = Reference::from(plan::resample(&p, &route, &model, H).unwrap())
        .smoothed(2.0, Some(&route))
        .unwrap();
    let controller = truck_controller(&model, true);
    let mut req = SimRequest::new(
        TruthPlant::Physical(PlantParams::truck()),
        model,
        controller,
        reference,
    );
    req.route = Some(route);
    req.noise_speed = 0.05;
    req.seed = 1;
    (simulate(&req).unwrap(), p.energy, p.final_time)
}

#[test]
fn the_planners_reference_is_tracked_within_the_papers_targets() {
    // At the minimum time (every acceleration at a limit) and at the largest slowdown.
    for slowdown in [0.0, 0.128] {
        let (tr, planned, tf) = planned_run(slowdown);
        show(&format!("planned, slowdown {slowdown}"), &tr);
        let m = tr.metrics;
        assert_eq!(tr.status, TraceStatus::Completed);
        assert!(
            (m.energy - planned).abs() < 0.02 * planned,
            "{} vs {planned}",
            m.energy
        );
        assert!(m.rms_error < 0.2, "{}", m.rms_error);
        assert!(m.max_limit_excess < 1.0 / 3.6, "{}", m.max_limit_excess);
        assert!(m.feedback_share < 0.10, "{}", m.feedback_share);
        assert!((m.distance - 20_000.0).abs() < 20.0, "{}", m.distance);
        // The default (spatial) plan resampled takes exactly T_f (constant acceleration between
        // node speeds, see plan::resample); the closed loop arrives later by its tracking lag
        // and the final stop (the bound of 8 s is the one kept from the temporal plans).
        assert!(
            m.final_time > tf && m.final_time < tf + 8.0,
            "{} vs {tf}",
            m.final_time
        );
    }
}

#[test]
fn model_without_slope_leans_on_feedback() {
    let (with, _) = run(
        fitted_model(true),
        PlantParams::truck(),
        Disturbance::default(),
    );
    let (without, _) = run(
        fitted_model(false),
        PlantParams::truck(),
        Disturbance::default(),
    );
    let (unknown, _) = run(
        fitted_model(true),
        PlantParams::truck(),
        Disturbance {
            unknown_slope: true,
            ..Default::default()
        },
    );
    show("with slope", &with);
    show("no slope term", &without);
    show("unknown slope", &unknown);
    for tr in [&without, &unknown] {
        let m = tr.metrics;
        assert!(m.rms_error < 0.5, "{}", m.rms_error);
        assert!(
            m.feedback_share > 3.0 * with.metrics.feedback_share,
            "{} vs {}",
            m.feedback_share,
            with.metrics.feedback_share
        );
    }
}

/// Reference: 10 m/s for 20 s, then a step to 20 m/s held until t = 120 s (flat road).
fn step_reference() -> Reference {
    let t: Vec<f64> = (0..=1200).map(|k| k as f64 * H).collect();
    let v = t
        .iter()
        .map(|&t| if t < 20.0 - 1e-9 { 10.0 } else { 20.0 })
        .collect();
    Reference::from_speed(t, v, 0.0, None).unwrap()
}

/// (overshoot above 20 m/s [m/s], time after the step until |e| stays below 0.2 m/s [s]).
fn step_response(anti_windup: bool) -> (f64, f64, Trace) {
    let model = fitted_model(true);
    let controller = truck_controller(&model, anti_windup);
    let req = SimRequest::new(TruthPlant::truck(), model, controller, step_reference());
    let tr = simulate(&req).unwrap();
    let overshoot =
        tr.t.iter()
            .zip(&tr.v)
            .filter(|(&t, _)| t >= 20.0)
            .map(|(_, &v)| v - 20.0)
            .fold(0.0f64, f64::max);
    let last_bad =
        tr.t.iter()
            .zip(tr.v.iter().zip(&tr.v_ref))
            .filter(|(_, (v, r))| (*v - *r).abs() > 0.2)
            .map(|(&t, _)| t)
            .fold(20.0f64, f64::max);
    (overshoot, last_bad - 20.0, tr)
}

#[test]
fn anti_windup_recovers_from_saturation_without_overshoot() {
    let (os_aw, rec_aw, tr_aw) = step_response(true);
    let (os_pi, rec_pi, tr_pi) = step_response(false);
    println!(
        "anti-windup: overshoot {os_aw:.3} m/s, recovery {rec_aw:.1} s, sat {:.3}",
        tr_aw.metrics.saturated_fraction
    );
    println!(
        "plain PI:    overshoot {os_pi:.3} m/s, recovery {rec_pi:.1} s, sat {:.3}",
        tr_pi.metrics.saturated_fraction
    );
    // The step needs ≈ 10 m/s / 0.94 m/s² ≈ 11 s at full torque: the input saturates.
    assert!(tr_aw.metrics.saturated_fraction > 0.05);
    assert!(tr_aw.u.iter().all(|u| u.abs() <= CASE_A_INPUT_MAX));
    // Measured (default design, T_m = 1 s): overshoot 1.52 m/s and recovery to |e| < 0.2 m/s
    // 40.3 s after the step with anti-windup; 3.68 m/s and 49.6 s without.
    assert!(os_aw < 2.0, "{os_aw}");
    assert!(rec_aw < 45.0, "{rec_aw}");
    assert!(os_pi > 2.0 * os_aw, "{os_pi} vs {os_aw}");
    assert!(rec_pi > rec_aw + 5.0, "{rec_pi} vs {rec_aw}");
    // Once the loop is unsaturated the anti-windup state equals the plain integral: both end
    // at the same steady state.
    let (ea, ep) = (
        tr_aw.v.last().unwrap() - 20.0,
        tr_pi.v.last().unwrap() - 20.0,
    );
    assert!(ea.abs() < 0.01 && ep.abs() < 0.05, "{ea} {ep}");
}

#[test]
fn loop_stays_stable_with_ten_second_motor_lag_and_mass_errors() {
    let base = PlantParams::truck();
    let cases = [
        (
            "T_m = 10 s",
            PlantParams {
                motor_lag: 10.0,
                ..base
            },
            1.0,
        ),
        ("mass x0.9", base, 0.9),
        ("mass x1.1", base, 1.1),
    ];
    for (name, plant, mf) in cases {
        let (tr, reference) = run(
            fitted_model(true),
            plant,
            Disturbance {
                mass_factor: mf,
                ..Default::default()
            },
        );
        show(name, &tr);
        let m = tr.metrics;
        assert_eq!(tr.status, TraceStatus::Completed, "{name}");
        assert!(tr.v.iter().all(|v| v.is_finite()));
        // Bounded: the distance is covered to within 0.5 % (speed, not position, is tracked:
        // with T_m = 10 s the truck stops 68 m short), within the reference time (+ stopping),
        // and the error at the end (both at rest) has died out.
        assert!(
            (m.distance - 20_000.0).abs() < 100.0,
            "{name}: {}",
            m.distance
        );
        assert!(m.final_time < reference.duration() + 30.0, "{name}");
        assert!(tr.v.last().unwrap().abs() < 0.1, "{name}");
        if mf == 1.0 {
            // Measured: RMS 1.35 m/s, max 4.3 m/s (the lag delays every acceleration by 10 s,
            // which the model does not know; the loop stays damped).
            assert!(m.rms_error < 2.0 && m.max_error < 6.0, "{name}: {m:?}");
        } else {
            assert!(m.rms_error < 0.3 && m.max_error < 1.0, "{name}: {m:?}");
        }
    }
}

#[test]
fn noise_is_reproducible_from_the_seed() {
    let model = fitted_model(true);
    let controller = truck_controller(&model, true);
    let mut req = SimRequest::new(TruthPlant::truck(), model, controller, step_reference());
    req.noise_speed = 0.1;
    req.seed = 7;
    let a = simulate(&req).unwrap();
    let b = simulate(&req).unwrap();
    assert_eq!(a, b);
    req.seed = 8;
    let c = simulate(&req).unwrap();
    assert_ne!(a.u, c.u);
    // Noise only moves the input; the speed error stays close to the noise-free run.
    req.noise_speed = 0.0;
    let clean = simulate(&req).unwrap();
    assert!((a.metrics.rms_error - clean.metrics.rms_error).abs() < 0.1);
}

#[test]
fn bad_input_is_a_typed_error() {
    let model = fitted_model(true);
    let controller = truck_controller(&model, true);
    let good = SimRequest::new(TruthPlant::truck(), model, controller, step_reference());
    assert!(simulate(&good).is_ok());

    let mut r = good.clone();
    r.reference.v.pop();
    assert!(
        matches!(simulate(&r), Err(Error::InvalidOption { ref field, .. }) if field == "reference.v")
    );
    let mut r = good.clone();
    r.reference.t[5] = r.reference.t[4];
    assert!(matches!(
        simulate(&r),
        Err(Error::NonIncreasingTime { row: 6, .. })
    ));
    let mut r = good.clone();
    r.reference.alpha[3] = f64::NAN;
    assert!(
        matches!(simulate(&r), Err(Error::NonFinite { row: 4, ref column }) if column == "reference.alpha")
    );
    let mut r = good.clone();
    r.reference = Reference {
        t: vec![],
        x: vec![],
        v: vec![],
        vdot: vec![],
        alpha: vec![],
    };
    assert!(matches!(simulate(&r), Err(Error::Empty { .. })));
    let mut r = good.clone();
    r.reference = Reference {
        t: vec![0.0],
        x: vec![0.0],
        v: vec![1.0],
        vdot: vec![0.0],
        alpha: vec![0.0],
    };
    assert!(matches!(simulate(&r), Err(Error::TooFewRows { .. })));
    for dt in [0.0, -0.1, f64::NAN, 1e-9] {
        let mut r = good.clone();
        r.dt = Some(dt);
        assert!(
            matches!(simulate(&r), Err(Error::InvalidOption { ref field, .. }) if field == "dt"),
            "{dt}"
        );
    }
    let mut r = good.clone();
    r.substeps = 0;
    assert!(simulate(&r).is_err());
    let mut r = good.clone();
    r.noise_speed = -1.0;
    assert!(simulate(&r).is_err());
    let mut r = good.clone();
    r.disturbance.mass_factor = 0.0;
    assert!(
        matches!(simulate(&r), Err(Error::InvalidOption { ref field, .. }) if field == "disturbance.massFactor")
    );
    let mut r = good.clone();
    r.route = Some(Route::from_rest(vec![], vec![], vec![]));
    assert!(matches!(simulate(&r), Err(Error::Empty { .. })));
    let mut r = good.clone();
    r.route = Some(Route::from_rest(
        vec![0.0, 0.0],
        vec![10.0, 10.0],
        vec![0.0, 0.0],
    ));
    assert!(matches!(
        simulate(&r),
        Err(Error::InvalidRoute { index: 1, .. })
    ));
    let mut r = good.clone();
    r.plant = TruthPlant::Physical(PlantParams {
        mass: 0.0,
        ..PlantParams::truck()
    });
    assert!(simulate(&r).is_err());
    let mut r = good.clone();
    r.controller.points.clear();
    assert!(simulate(&r).is_err());
    let mut r = good.clone();
    r.model.theta[0] = f64::NAN;
    assert!(matches!(simulate(&r), Err(Error::InvalidModel { .. })));
}

#[test]
fn request_and_trace_cross_to_js_as_camel_case() {
    let model = fitted_model(true);
    let controller = truck_controller(&model, true);
    let req = SimRequest::new(TruthPlant::truck(), model, controller, step_reference());
    let js = serde_json::to_value(&req).unwrap();
    assert!(js.get("noiseSpeed").is_some() && js["disturbance"].get("massFactor").is_some());
    let back: SimRequest = serde_json::from_value(js.clone()).unwrap();
    assert_eq!(back, req);
    // Optional fields default; unknown fields are rejected.
    let mut minimal = js.clone();
    for k in [
        "route",
        "dt",
        "substeps",
        "noiseSpeed",
        "seed",
        "disturbance",
    ] {
        minimal.as_object_mut().unwrap().remove(k);
    }
    let m: SimRequest = serde_json::from_value(minimal).unwrap();
    assert_eq!(m.substeps, 4);
    let mut bad = js;
    bad["disturbance"]["masFactor"] = 1.0.into();
    assert!(serde_json::from_value::<SimRequest>(bad).is_err());
    let tr = simulate(&req).unwrap();
    let tj = serde_json::to_value(&tr).unwrap();
    for k in ["vRef", "uRef", "uUnsat", "limitExcess"] {
        assert!(tj.get(k).is_some(), "{k}");
    }
    assert!(tj["metrics"].get("feedbackShare").is_some());
}

#[test]
fn a_model_that_knows_the_motor_lag_inverts_it_in_the_feedforward() {
    let plant = PlantParams::truck();
    let with_lag = plant.true_model();
    assert_eq!(with_lag.input_lag, Some(1.0));
    let mut no_lag = with_lag.clone();
    no_lag.input_lag = None;
    let (a, _) = run(with_lag, plant, Disturbance::default());
    let (b, _) = run(no_lag, plant, Disturbance::default());
    show("lag in model", &a);
    show("lag neglected", &b);
    // Measured: feedback share 0.092 → 0.0044 and RMS 0.078 → 0.0038 m/s.
    assert!(a.metrics.feedback_share < 0.2 * b.metrics.feedback_share);
    assert!(a.metrics.rms_error < 0.2 * b.metrics.rms_error);
    assert!(a.u.iter().all(|u| u.abs() <= CASE_A_INPUT_MAX));
}

#[test]
fn power_input_car_tracks_case_b_with_the_same_default_design() {
    use ecodrive::presets::{case_b_route, CASE_B_POWER};
    let route = case_b_route();
    let reference = limit_reference(&route, 1.5, 1.0);
    let truth = TruthPlant::car().true_model();
    // ±0.5 % parameter errors, as for the truck.
    let mut model = truth.clone();
    for (i, th) in model.theta.iter_mut().enumerate() {
        *th *= if i % 2 == 0 { 1.005 } else { 0.995 };
    }
    let controller = design_controller(
        &model,
        &ControllerOptions {
            input_min: Some(CASE_B_POWER.0),
            input_max: Some(CASE_B_POWER.1),
            ..Default::default()
        },
    )
    .unwrap();
    let planned = reference.planned_energy(&model, true);
    let mut req = SimRequest::new(TruthPlant::car(), model, controller, reference);
    req.route = Some(route);
    let tr = simulate(&req).unwrap();
    show("BMW i3", &tr);
    println!("planned {:.4} kWh", planned / 3.6e6);
    let m = tr.metrics;
    assert_eq!(tr.status, TraceStatus::Completed);
    assert!(m.rms_error < 0.1 && m.max_limit_excess < 0.278, "{m:?}");
    assert!(
        (m.energy - planned).abs() < 0.03 * planned,
        "{} vs {planned}",
        m.energy
    );
    assert!(tr
        .u
        .iter()
        .all(|&u| (CASE_B_POWER.0..=CASE_B_POWER.1).contains(&u)));
}

#[test]
fn random_requests_never_panic_and_never_return_nan() {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha12Rng;
    let mut rng = ChaCha12Rng::seed_from_u64(2024);
    let model = fitted_model(true);
    let controller = truck_controller(&model, true);
    let specials = [f64::NAN, f64::INFINITY, -1.0, 0.0, 1e300, -1e-300];
    let pick = |rng: &mut ChaCha12Rng, normal: f64| {
        if rng.random_bool(0.003) {
            specials[rng.random_range(0..specials.len())]
        } else {
            normal
        }
    };
    let (mut ok, mut err, mut n_diverged) = (0, 0, 0usize);
    for _ in 0..300 {
        let n = rng.random_range(0..40);
        let mut t = 0.0;
        let mut r = Reference {
            t: vec![],
            x: vec![],
            v: vec![],
            vdot: vec![],
            alpha: vec![],
        };
        for _ in 0..n {
            t += rng.random_range(0.01..2.0);
            r.t.push(pick(&mut rng, t));
            r.x.push(pick(&mut rng, t * 10.0));
            r.v.push({
                let x = rng.random_range(0.0..30.0);
                pick(&mut rng, x)
            });
            r.vdot.push({
                let x = rng.random_range(-1.0..1.0);
                pick(&mut rng, x)
            });
            r.alpha.push({
                let x = rng.random_range(-0.05..0.05);
                pick(&mut rng, x)
            });
        }
        let mut m = model.clone();
        let mut c = controller.clone();
        if rng.random_bool(0.2) {
            // Absurd but valid: a tiny input gain and no input limits.
            m.theta[0] = 1e-300;
            c.input_min = None;
            c.input_max = None;
        }
        let mut req = SimRequest::new(TruthPlant::truck(), m, c, r);
        req.dt = Some({
            let x = rng.random_range(0.01..1.0);
            pick(&mut rng, x)
        });
        req.substeps = rng.random_range(0..20);
        req.noise_speed = pick(&mut rng, 0.05);
        req.disturbance.mass_factor = pick(&mut rng, 1.0);
        if rng.random_bool(0.5) {
            req.route = Some(case_a_route());
        }
        match simulate(&req) {
            Ok(tr) => {
                ok += 1;
                let all = [
                    &tr.t,
                    &tr.x,
                    &tr.v,
                    &tr.v_ref,
                    &tr.u,
                    &tr.u_ref,
                    &tr.du,
                    &tr.u_unsat,
                    &tr.power,
                    &tr.energy,
                    &tr.limit_excess,
                ];
                assert!(all.iter().all(|c| c.iter().all(|x| x.is_finite())));
                n_diverged += (tr.status == TraceStatus::Diverged) as usize;
                let m = tr.metrics;
                assert!(m.rms_error.is_finite() && m.feedback_share.is_finite());
            }
            Err(e) => {
                err += 1;
                assert!(!e.to_string().is_empty() && !e.code().is_empty());
            }
        }
    }
    println!("{ok} ok ({n_diverged} diverged), {err} errors");
    assert!(ok > 10 && err > 10, "{ok} ok, {err} errors");
}

#[test]
fn a_route_whose_columns_disagree_is_an_error_in_resampling_and_smoothing() {
    // Both indexed the route's limits by position and panicked (index out of bounds) on a
    // route whose speedLimit column is shorter than x.
    let model = PlantParams::truck().true_model();
    let route = case_a_route();
    let limits = ecodrive::plan::Limits::symmetric(0.8, CASE_A_INPUT_MAX);
    let opts = ecodrive::plan::PlanOptions {
        limits,
        spacing: 500.0,
        ..Default::default()
    };
    let plan = ecodrive::plan::plan_speed(&route, &model, &opts).unwrap();
    let mut bad = route.clone();
    bad.speed_limit.truncate(1);
    assert!(matches!(
        ecodrive::plan::resample(&plan, &bad, &model, 0.1),
        Err(Error::InvalidRoute { .. })
    ));
    let r: Reference = ecodrive::plan::resample(&plan, &route, &model, 0.1)
        .unwrap()
        .into();
    assert!(r.smoothed(2.0, Some(&bad)).is_err());
    assert!(r.smoothed(2.0, Some(&route)).is_ok());
}

#[test]
fn resampling_with_a_malformed_model_is_an_error() {
    // θ shorter than the terms: resample inverted the model before any check and panicked.
    let model = PlantParams::truck().true_model();
    let route = case_a_route();
    let opts = ecodrive::plan::PlanOptions {
        limits: ecodrive::plan::Limits::symmetric(0.8, CASE_A_INPUT_MAX),
        spacing: 500.0,
        ..Default::default()
    };
    let plan = ecodrive::plan::plan_speed(&route, &model, &opts).unwrap();
    let mut bad = model.clone();
    bad.theta.clear();
    assert!(matches!(
        ecodrive::plan::resample(&plan, &route, &bad, 0.1),
        Err(Error::InvalidModel { .. })
    ));
}
