//! Route stops: interior positions where the vehicle must come to rest (bus stops, stop
//! signs). Checked from the returned (x, t) table by this file's own recomputation.

use ecodrive::cases::{self, CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX};
use ecodrive::control::{design_controller, ControllerOptions, Reference};
use ecodrive::data::Route;
use ecodrive::model::Model;
use ecodrive::plan::{self, Limits, PlanOptions, PlanStatus};
use ecodrive::sim::{simulate, SimRequest, TruckParams, TruthPlant};
use ecodrive::Error;

const STOP: f64 = 2000.0;

fn truck() -> Model {
    TruckParams::default().true_model()
}

fn limits() -> Limits {
    Limits::symmetric(CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX)
}

/// 4 km: 50 km/h to 1 km, then 80 km/h; the case A slope.
fn route(stops: Vec<f64>) -> Route {
    let mut r = cases::route_from_signs(
        4000.0,
        &[(0.0, 50.0), (1000.0, 80.0)],
        cases::case_a_slope,
        10.0,
    );
    r.stops = stops;
    r
}

/// Largest relative violation of the speed, acceleration and input limits and of Σh ≤ T_f,
/// with the speed 0 at every node of `rest`, recomputed from (x, t).
fn violation(route: &Route, model: &Model, l: &Limits, tf: f64, x: &[f64], t: &[f64]) -> f64 {
    let n = x.len() - 1;
    let v: Vec<f64> = (0..n)
        .map(|k| (x[k + 1] - x[k]) / (t[k + 1] - t[k]))
        .collect();
    let at_rest = |k: usize| route.stops.iter().any(|&s| (x[k] - s).abs() < 1e-9);
    let us = l.input_max.unwrap().abs();
    let mut worst: f64 = t[n] / tf - 1.0;
    for k in 0..n {
        let h = t[k + 1] - t[k];
        let alpha = route.slope_at(0.5 * (x[k] + x[k + 1]));
        let next = if k + 1 == n || at_rest(k + 1) {
            0.0
        } else {
            v[k + 1]
        };
        let mut accels = vec![(next - v[k]) / h];
        if k == 0 || at_rest(k) {
            accels.push(v[k] / h); // from rest
        }
        for a in accels {
            worst = worst.max(a.abs() / l.accel_max - 1.0);
            let u = model.inverse(v[k], a, alpha);
            worst = worst.max(u.abs() / us - 1.0);
        }
        worst = worst.max(v[k] / route.min_limit_on(x[k], x[k + 1]) - 1.0);
    }
    worst
}

#[test]
fn a_stop_brings_the_plan_to_rest_and_costs_time_and_energy() {
    let model = truck();
    let l = limits();
    let free = route(vec![]);
    let stopping = route(vec![STOP]);
    let t_free = plan::minimum_time(&free, &model, &l, 10.0).unwrap().time;
    let t_stop = plan::minimum_time(&stopping, &model, &l, 10.0)
        .unwrap()
        .time;
    // braking from and back to 80 km/h at 0.8 m/s² loses about v/a = 28 s
    let loss = (80.0 / 3.6) / CASE_A_ACCEL_MAX;
    assert!(
        t_stop - t_free > 0.5 * loss && t_stop - t_free < 1.5 * loss,
        "minimum time {t_free} s without the stop, {t_stop} s with it"
    );
    let tf = 1.05 * t_stop;
    let opts = PlanOptions {
        final_time: Some(tf),
        limits: l,
        ..PlanOptions::default()
    };
    let p = plan::plan_speed(&stopping, &model, &opts).unwrap();
    assert_eq!(p.status, PlanStatus::Optimal);
    let k =
        p.x.iter()
            .position(|&x| x == STOP)
            .expect("the stop is a node");
    let worst = violation(&stopping, &model, &l, tf, &p.x, &p.t);
    assert!(worst <= 1e-6, "violation {worst}");
    assert!((p.t[p.t.len() - 1] / tf - 1.0).abs() < 1e-6, "Σh = T_f");
    // the segments next to the stop are slow enough to stop and start within 0.8 m/s²
    let dx = p.x[k] - p.x[k - 1];
    let reach = (CASE_A_ACCEL_MAX * dx).sqrt() * (1.0 + 1e-6);
    assert!(
        p.v[k - 1] <= reach && p.v[k] <= reach,
        "{} {}",
        p.v[k - 1],
        p.v[k]
    );
    // the stop costs energy against the same final time without it (and with more slack)
    let q = plan::plan_speed(&free, &model, &opts).unwrap();
    assert_eq!(q.status, PlanStatus::Optimal);
    assert!(p.energy > 1.02 * q.energy, "{} vs {}", p.energy, q.energy);
    // the independent evaluation agrees, and the global reference is within 1 %
    let ev = plan::evaluate(&stopping, &model, &l, Some(tf), &p.x, &p.t).unwrap();
    assert!((ev.energy - p.energy).abs() <= 1e-9 * p.energy.abs());
    let gap = p.reference.expect("reference").gap;
    assert!(gap.abs() <= 0.01, "gap {gap}");
    // resampled in time, the speed passes through 0 at the stop and stays continuous
    let tp = plan::resample(&p, &stopping, &model, 0.1).unwrap();
    let near: Vec<f64> =
        tp.x.iter()
            .zip(&tp.v)
            .filter(|(x, _)| (**x - STOP).abs() < 1.0)
            .map(|(_, v)| *v)
            .collect();
    assert!(!near.is_empty() && near.iter().copied().fold(f64::INFINITY, f64::min) < 0.1);
    assert!(tp.x.windows(2).all(|w| w[1] >= w[0] - 1e-9));
    assert!(tp
        .v
        .windows(2)
        .all(|w| (w[1] - w[0]).abs() <= CASE_A_ACCEL_MAX * 0.1 + 1e-9));
}

#[test]
fn two_stops_hold_in_the_sweep() {
    let model = truck();
    let r = route(vec![1500.0, 3000.0]);
    let sweep = plan::sweep_final_time(
        &r,
        &model,
        &plan::SweepOptions {
            limits: limits(),
            ..plan::SweepOptions::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
    let mut last = f64::INFINITY;
    for row in &sweep.rows {
        let p = &row.plan;
        assert_eq!(p.status, PlanStatus::Optimal, "row {}", row.slowdown);
        for s in [1500.0, 3000.0] {
            assert!(p.x.contains(&s));
        }
        let worst = violation(&r, &model, &limits(), row.final_time, &p.x, &p.t);
        assert!(worst <= 1e-6, "row {}: violation {worst}", row.slowdown);
        assert!(p.energy < last, "energy must fall with T_f");
        last = p.energy;
    }
}

#[test]
fn stops_outside_the_route_or_out_of_order_are_typed_errors() {
    let model = truck();
    let opts = PlanOptions {
        limits: limits(),
        ..PlanOptions::default()
    };
    for stops in [
        vec![0.0],
        vec![4000.0],
        vec![-5.0],
        vec![4500.0],
        vec![f64::NAN],
        vec![2500.0, 1500.0],
        vec![2000.0, 2000.0],
    ] {
        let r = route(stops.clone());
        match plan::plan_speed(&r, &model, &opts) {
            Err(Error::InvalidRoute { message, .. }) => {
                assert!(message.contains("stop"), "{stops:?}: {message}")
            }
            other => panic!("{stops:?}: {other:?}"),
        }
        assert!(matches!(
            plan::minimum_time(&r, &model, &limits(), 10.0),
            Err(Error::InvalidRoute { .. })
        ));
    }
    // a plan checked against a route whose stop is not one of its nodes
    let p = plan::plan_speed(&route(vec![]), &model, &opts).unwrap();
    let err = plan::evaluate(&route(vec![2005.0]), &model, &limits(), None, &p.x, &p.t);
    assert!(matches!(err, Err(Error::InvalidRoute { .. })), "{err:?}");
}

#[test]
fn the_closed_loop_stops_at_the_stop_and_arrives() {
    let model = truck();
    let l = limits();
    let r = route(vec![STOP]);
    let mt = plan::minimum_time(&r, &model, &l, 20.0).unwrap();
    let p = plan::plan_speed(
        &r,
        &model,
        &PlanOptions {
            final_time: Some(1.05 * mt.time),
            limits: l,
            spacing: 20.0,
            reference: false,
            ..PlanOptions::default()
        },
    )
    .unwrap();
    assert_eq!(p.status, PlanStatus::Optimal);
    // smoothed as the page and the JS simulate do: the window stops at the stop
    let reference = Reference::from(plan::resample(&p, &r, &model, 0.1).unwrap())
        .smoothed(2.0, Some(&r))
        .unwrap();
    let controller = design_controller(
        &model,
        &ControllerOptions {
            input_min: Some(-CASE_A_INPUT_MAX),
            input_max: Some(CASE_A_INPUT_MAX),
            ..Default::default()
        },
    )
    .unwrap();
    let mut req = SimRequest::new(
        TruthPlant::Truck(TruckParams::default()),
        model,
        controller,
        reference,
    );
    req.route = Some(r);
    let tr = simulate(&req).unwrap();
    let m = &tr.metrics;
    assert!((m.distance - 4000.0).abs() < 5.0, "distance {}", m.distance);
    assert!(m.rms_error < 0.3 && m.max_error < 1.0, "{m:?}");
    // the truck comes (nearly) to rest within 5 m of the stop
    let slowest =
        tr.x.iter()
            .zip(&tr.v)
            .filter(|(x, _)| (**x - STOP).abs() < 5.0)
            .map(|(_, v)| *v)
            .fold(f64::INFINITY, f64::min);
    eprintln!("closed loop through the stop: {m:?}, slowest {slowest} m/s");
    assert!(slowest < 0.2, "slowest near the stop {slowest} m/s");
}
