//! Stops with dwell and timetable, traffic signals, and the bus route 185 (issue 21).
//!
//! The checks are independent of the planner's own bookkeeping: the plan is resampled in
//! time (`plan::resample`, which integrates the node speeds and holds each dwell), and the
//! test reads off that trajectory when the vehicle passes each signal and how long it stands
//! at each stop, against the signal timing re-derived here from its definition.

use ecodrive::data::{Route, Signal, Stop};
use ecodrive::plan::{
    minimum_time, plan_speed, resample, trajectory_energy, Limits, Plan, PlanOptions, PlanStatus,
    TimePlan,
};
use ecodrive::presets::bus185::{bus185_limits, bus185_model, bus185_recorded, bus185_route};
use ecodrive::Error;

/// Green at t by the definition: t − greenStart modulo the cycle lies in [0, greenDuration].
fn green(g: &Signal, t: f64) -> bool {
    let phase = (t - g.green_start).rem_euclid(g.cycle);
    phase <= g.green_duration + 1e-6 || phase >= g.cycle - 1e-6
}

/// The time at which the resampled trajectory first reaches position x (linear between
/// samples).
fn passing_time(tp: &TimePlan, x: f64) -> f64 {
    let i = tp.x.partition_point(|&p| p < x);
    assert!(
        i > 0 && i < tp.x.len(),
        "x = {x} m is not on the trajectory"
    );
    let (x0, x1, t0, t1) = (tp.x[i - 1], tp.x[i], tp.t[i - 1], tp.t[i]);
    t0 + (t1 - t0) * (x - x0) / (x1 - x0).max(1e-12)
}

/// How long the resampled trajectory stays within 1 cm of x, standing (v < 1 cm/s).
fn standing_time(tp: &TimePlan, x: f64) -> f64 {
    let at: Vec<usize> = (0..tp.t.len())
        .filter(|&i| (tp.x[i] - x).abs() < 1e-2 && tp.v[i] < 1e-2)
        .collect();
    match (at.first(), at.last()) {
        (Some(&a), Some(&b)) => tp.t[b] - tp.t[a],
        _ => 0.0,
    }
}

fn flat(length: f64, limit: f64) -> Route {
    Route::from_rest(vec![0.0, length], vec![limit, limit], vec![0.0, 0.0])
}

fn opts(tf: Option<f64>) -> PlanOptions {
    PlanOptions {
        final_time: tf,
        limits: Limits::default(),
        ..PlanOptions::default()
    }
}

fn check_signals(plan: &Plan, route: &Route, tp: &TimePlan) {
    for (i, g) in route.signals.iter().enumerate() {
        let t = passing_time(tp, g.x);
        assert!(
            green(g, t),
            "signal {i} at {} m crossed at {t:.3} s, on red",
            g.x
        );
        let c = &plan.signals[i];
        assert!(c.on_green && (c.time - t).abs() < 0.2, "{c:?} vs {t}");
    }
}

#[test]
fn a_stop_is_held_for_its_dwell_and_the_dwell_is_part_of_the_final_time() {
    let model = bus185_model();
    let mut route = flat(2000.0, 13.9);
    let plain = plan_speed(&route, &model, &opts(Some(250.0))).unwrap();
    route.stops = vec![Stop {
        dwell: 30.0,
        ..Stop::at(800.0)
    }];
    let held = plan_speed(&route, &model, &opts(Some(280.0))).unwrap();
    assert_eq!(held.status, PlanStatus::Optimal, "{:?}", held.reason);
    let tp = resample(&held, &route, &model, 0.05).unwrap();
    assert!(
        (tp.t[tp.t.len() - 1] - 280.0).abs() < 0.1,
        "{}",
        tp.t[tp.t.len() - 1]
    );
    let standing = standing_time(&tp, 800.0);
    assert!(
        (standing - 30.0).abs() < 0.2,
        "stood {standing} s at the stop"
    );
    // the same motion as the route with a plain stop 30 s faster: the dwell moves nothing
    let mut plain_stop = route.clone();
    plain_stop.stops = vec![Stop::at(800.0)];
    let moving = plan_speed(&plain_stop, &model, &opts(Some(250.0))).unwrap();
    assert!((held.energy - moving.energy).abs() < 1e-6 * moving.energy.abs());
    assert!(moving.energy > plain.energy, "stopping costs energy");
    // the minimum time includes the dwell
    let tmin = minimum_time(&route, &model, &Limits::default(), 10.0).unwrap();
    let tmin_plain = minimum_time(&plain_stop, &model, &Limits::default(), 10.0).unwrap();
    assert!((tmin.time - tmin_plain.time - 30.0).abs() < 1e-6);
}

#[test]
fn a_timetable_is_kept_or_reported_infeasible_naming_the_stop() {
    let model = bus185_model();
    let mut route = flat(2000.0, 13.9);
    route.stops = vec![Stop {
        dwell: 20.0,
        depart_by: Some(100.0),
        ..Stop::at(600.0)
    }];
    let p = plan_speed(&route, &model, &opts(Some(300.0))).unwrap();
    assert_eq!(p.status, PlanStatus::Optimal, "{:?}", p.reason);
    let tp = resample(&p, &route, &model, 0.05).unwrap();
    // the last standing sample at the stop (within 1 cm, under 1 cm/s)
    let leave = (0..tp.t.len())
        .filter(|&i| (tp.x[i] - 600.0).abs() < 1e-2 && tp.v[i] < 1e-2)
        .map(|i| tp.t[i])
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (20.0..=100.0 + 0.2).contains(&leave),
        "left the stop at {leave} s, after departBy 100 s"
    );
    route.stops[0].depart_by = Some(50.0); // 600 m from rest and 20 s dwell: impossible
    let p = plan_speed(&route, &model, &opts(Some(300.0))).unwrap();
    assert_eq!(p.status, PlanStatus::Infeasible);
    let reason = p.reason.unwrap();
    assert!(
        reason.contains("stop 0") && reason.contains("departBy"),
        "{reason}"
    );
}

#[test]
fn a_signal_is_crossed_on_green_and_costs_no_less_than_the_route_without_it() {
    let model = bus185_model();
    let mut route = flat(2000.0, 13.9);
    let free = plan_speed(&route, &model, &opts(Some(250.0))).unwrap();
    // red when the free plan passes 1000 m
    let t_free = passing_time(&resample(&free, &route, &model, 0.05).unwrap(), 1000.0);
    route.signals = vec![Signal {
        x: 1000.0,
        cycle: 90.0,
        green_start: t_free + 10.0,
        green_duration: 30.0,
    }];
    let p = plan_speed(&route, &model, &opts(Some(250.0))).unwrap();
    assert_eq!(p.status, PlanStatus::Optimal, "{:?}", p.reason);
    let tp = resample(&p, &route, &model, 0.05).unwrap();
    check_signals(&p, &route, &tp);
    assert!(p.energy >= free.energy * (1.0 - 1e-9));
    let search = p.signal_search.unwrap();
    assert!((search.lower_bound - free.energy).abs() < 1e-6 * free.energy);
}

#[test]
fn an_impossible_signal_is_infeasible_and_bad_signals_are_errors() {
    let model = bus185_model();
    let mut route = flat(1000.0, 13.9);
    // green only for 1 s at 5 s: no vehicle reaches 500 m by then, nor later in time
    route.signals = vec![Signal {
        x: 500.0,
        cycle: 1e6,
        green_start: 5.0,
        green_duration: 1.0,
    }];
    let p = plan_speed(&route, &model, &opts(Some(200.0))).unwrap();
    assert_eq!(p.status, PlanStatus::Infeasible);
    assert!(
        p.reason.as_deref().unwrap_or("").contains("signal"),
        "{:?}",
        p.reason
    );
    for (g, what) in [
        ((500.0, 0.0, 0.0, 10.0), "cycle"),
        ((500.0, 60.0, 0.0, 61.0), "greenDuration"),
        ((1500.0, 60.0, 0.0, 30.0), "inside the route"),
    ] {
        route.signals = vec![Signal {
            x: g.0,
            cycle: g.1,
            green_start: g.2,
            green_duration: g.3,
        }];
        match plan_speed(&route, &model, &opts(Some(200.0))) {
            Err(Error::InvalidRoute { message, .. }) => {
                assert!(
                    message.contains("signal 0") && message.contains(what),
                    "{message}"
                )
            }
            other => panic!("{what}: {other:?}"),
        }
    }
    route.signals.clear();
    route.stops = vec![Stop {
        dwell: -1.0,
        ..Stop::at(500.0)
    }];
    assert!(matches!(
        plan_speed(&route, &model, &opts(None)),
        Err(Error::InvalidRoute { .. })
    ));
}

/// The Must-show of the bus route: every signal on green and every stop held for its dwell
/// (by the checker above), the energy between the route without signals and the recorded run.
#[test]
fn bus_route_185_threads_every_green_and_holds_every_stop() {
    let route = bus185_route();
    let model = bus185_model();
    let rec = bus185_recorded();
    let limits = bus185_limits();
    let t_rec = rec.t[rec.t.len() - 1];
    let o = PlanOptions {
        final_time: Some(t_rec),
        limits,
        ..PlanOptions::default()
    };
    let p = plan_speed(&route, &model, &o).unwrap();
    assert_eq!(p.status, PlanStatus::Optimal, "{:?}", p.reason);
    let tp = resample(&p, &route, &model, 0.1).unwrap();
    check_signals(&p, &route, &tp);
    for s in &route.stops {
        let stood = standing_time(&tp, s.x);
        assert!(
            stood >= s.dwell - 0.2,
            "stop at {} m: stood {stood} s < {}",
            s.x,
            s.dwell
        );
    }
    // no standstill at a signal that is not a stop
    for c in &p.signals {
        assert!(c.speed > 0.1, "stopped at the signal at {} m", c.x);
    }
    let recorded = trajectory_energy(&route, &model, &rec.x, &rec.v).unwrap();
    let without = plan_speed(
        &Route {
            signals: Vec::new(),
            ..route.clone()
        },
        &model,
        &o,
    )
    .unwrap();
    assert!(without.energy <= p.energy && p.energy < recorded);
    // the energy function on a trajectory agrees with the plan's own energy on its nodes
    let own = trajectory_energy(&route, &model, &p.x, p.node_speed.as_ref().unwrap()).unwrap();
    assert!(
        (own - p.energy).abs() < 1e-9 * p.energy,
        "{own} vs {}",
        p.energy
    );
}

/// Payload: a plan for the model with 5 t more is the plan of the heavier bus itself, and the
/// simulated plant with the payload is that heavier bus.
#[test]
fn a_payload_plans_and_simulates_the_heavier_vehicle() {
    use ecodrive::model::{InputKind, Model, Term};
    let route = flat(2000.0, 13.9);
    let model = bus185_model();
    let mut o = opts(Some(250.0));
    o.payload = Some(5_000.0);
    let loaded = plan_speed(&route, &model, &o).unwrap();
    let note = loaded.payload.clone().unwrap();
    assert!((note.vehicle_mass - 19_000.0).abs() < 1e-6);
    // the heavier bus written out from its physics (module doc of presets::bus185)
    let m = 24_000.0;
    let mut heavy = Model::new(
        vec![Term::U, Term::One, Term::V2, Term::Alpha],
        vec![1.0 / m, -9.81 * 0.008, -1.2 * 8.0 * 0.7 / (2.0 * m), -9.81],
        InputKind::Force,
    )
    .unwrap();
    heavy.efficiency = model.efficiency;
    let direct = plan_speed(&route, &heavy, &opts(Some(250.0))).unwrap();
    assert!((loaded.energy - direct.energy).abs() < 1e-6 * direct.energy);
    let empty = plan_speed(&route, &model, &opts(Some(250.0))).unwrap();
    assert!(loaded.energy > 1.2 * empty.energy, "5 t more costs energy");
    let plant = ecodrive::sim::TruthPlant::Model(ecodrive::sim::ModelPlant {
        model: model.clone(),
        input_limits: None,
    });
    let f = plant.payload_factor(5_000.0, None).unwrap();
    assert!((f - m / 19_000.0).abs() < 1e-12);
    match plant.disturbed(f, 0.0) {
        ecodrive::sim::TruthPlant::Model(p) => {
            for (a, b) in p.model.theta.iter().zip(&heavy.theta) {
                assert!((a - b).abs() < 1e-12 * b.abs().max(1e-9), "{a} vs {b}");
            }
        }
        other => panic!("{other:?}"),
    }
    o.payload = Some(-19_000.0);
    assert!(matches!(
        plan_speed(&route, &model, &o),
        Err(Error::InvalidOption { .. })
    ));
}
