//! Route stops: interior positions where the vehicle must come to rest (bus stops, stop
//! signs). The default (spatial) plans are checked from their node speeds by the independent
//! spatial checker of `tests/checker/mod.rs` (rest at every stop, every limit, Σ τ ≤ T_f).

mod checker;

use ecodrive::control::{design_controller, ControllerOptions, Reference};
use ecodrive::data::Route;
use ecodrive::model::Model;
use ecodrive::plan::{self, Limits, PlanOptions, PlanStatus};
use ecodrive::presets::{self, CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX};
use ecodrive::sim::{simulate, PlantParams, SimRequest, TruthPlant};
use ecodrive::Error;

const STOP: f64 = 2000.0;

fn truck() -> Model {
    PlantParams::truck().true_model()
}

fn limits() -> Limits {
    Limits::symmetric(CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX)
}

/// 4 km: 50 km/h to 1 km, then 80 km/h; the case A slope.
fn route(stops: Vec<f64>) -> Route {
    let mut r = presets::route_from_signs(
        4000.0,
        &[(0.0, 50.0), (1000.0, 80.0)],
        presets::case_a_slope,
        10.0,
    );
    r.stops = stops.into_iter().map(ecodrive::data::Stop::at).collect();
    r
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
        reference: true,
        ..PlanOptions::default()
    };
    let p = plan::plan_speed(&stopping, &model, &opts).unwrap();
    assert_eq!(p.status, PlanStatus::Optimal);
    let k =
        p.x.iter()
            .position(|&x| x == STOP)
            .expect("the stop is a node");
    let c = checker::check_plan(&stopping, &model, &l, &p);
    assert!(c.worst <= 1e-6, "violation {} ({})", c.worst, c.worst_what);
    assert!((c.t[c.t.len() - 1] / tf - 1.0).abs() < 1e-6, "Σ τ = T_f");
    // at rest at the stop, and the nodes next to it within reach of rest at 0.8 m/s²
    // (constant acceleration over Δx from 0: w ≤ √(2 v̇_lim Δx))
    let w = p.node_speed.as_ref().unwrap();
    assert_eq!(w[k], 0.0);
    for j in [k - 1, k + 1] {
        let dx = (p.x[j] - p.x[k]).abs();
        let reach = (2.0 * CASE_A_ACCEL_MAX * dx).sqrt() * (1.0 + 1e-6);
        assert!(w[j] <= reach, "node {j}: {} > {reach}", w[j]);
    }
    // the stop costs energy against the same final time without it (and with more slack)
    let q = plan::plan_speed(&free, &model, &opts).unwrap();
    assert_eq!(q.status, PlanStatus::Optimal);
    let qc = checker::check_plan(&free, &model, &l, &q);
    eprintln!(
        "T_min {t_free:.2} s free, {t_stop:.2} s with the stop; at T_f {tf:.2} s: E {:.4} kWh with the stop, {:.4} kWh without, gap to Clarabel {:?}",
        c.energy / 3.6e6,
        qc.energy / 3.6e6,
        p.reference.map(|r| r.gap)
    );
    assert!(c.energy > 1.02 * qc.energy, "{} vs {}", c.energy, qc.energy);
    // the stop is part of the convex problem: Clarabel on the same grid and T_f agrees
    let gap = p.reference.expect("reference").gap;
    assert!(gap.abs() <= 1e-6, "gap {gap}");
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
    // |Δv| ≤ v̇_max Δt over each interval (the last one is dt … 2 dt long).
    assert!(tp
        .v
        .windows(2)
        .zip(tp.t.windows(2))
        .all(|(w, t)| (w[1] - w[0]).abs() <= CASE_A_ACCEL_MAX * (t[1] - t[0]) + 1e-9));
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
        let c = checker::check_plan(&r, &model, &limits(), p);
        assert!(
            c.worst <= 1e-6,
            "row {}: {} ({})",
            row.slowdown,
            c.worst,
            c.worst_what
        );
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
        TruthPlant::Physical(PlantParams::truck()),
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
