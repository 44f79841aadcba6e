//! Temporal optimisation: every limit, the time budget, the energy trend, the gap to the
//! global reference, infeasible final times, case B, pseudo-power and bad inputs.
//!
//! The checker here recomputes everything from the returned (x, t) table and the route, not
//! from the optimiser's numbers.

use ecodrive::cases::{self, CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX};
use ecodrive::data::Route;
use ecodrive::model::{Efficiency, Model};
use ecodrive::plan::{self, Limits, Objective, PlanOptions, PlanStatus, SweepOptions};
use ecodrive::sim::{CarParams, TruckParams};
use ecodrive::Error;

fn truck() -> Model {
    let mut m = TruckParams::default().true_model();
    m.efficiency = Efficiency {
        drive: 1.1,
        regen: 0.9,
    };
    m
}

fn car() -> Model {
    let mut m = CarParams::default().true_model();
    m.efficiency = Efficiency {
        drive: 1.1,
        regen: 0.9,
    };
    m
}

fn truck_limits() -> Limits {
    Limits::symmetric(CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX)
}

fn car_limits() -> Limits {
    Limits {
        accel_max: cases::CASE_B_ACCEL_MAX,
        power_min: Some(cases::CASE_B_POWER.0),
        power_max: Some(cases::CASE_B_POWER.1),
        ..Limits::default()
    }
}

/// Independent recomputation from (x, t): returns (energy [J], max relative violation).
fn check(route: &Route, model: &Model, l: &Limits, tf: f64, x: &[f64], t: &[f64]) -> (f64, f64) {
    let n = x.len() - 1;
    let h: Vec<f64> = (0..n).map(|k| t[k + 1] - t[k]).collect();
    assert!(h.iter().all(|&h| h > 0.0 && h.is_finite()));
    let v: Vec<f64> = (0..n).map(|k| (x[k + 1] - x[k]) / h[k]).collect();
    let mut worst: f64 = (t[n] / tf - 1.0).max(0.0);
    let mut energy = 0.0;
    let us = l
        .input_max
        .unwrap_or(0.0)
        .abs()
        .max(l.input_min.unwrap_or(0.0).abs())
        .max(1.0);
    let ps = l
        .power_max
        .unwrap_or(0.0)
        .abs()
        .max(l.power_min.unwrap_or(0.0).abs())
        .max(1.0);
    let mut rel = |val: f64, lo: Option<f64>, hi: Option<f64>, s: f64| {
        if let Some(hi) = hi {
            worst = worst.max((val - hi) / s);
        }
        if let Some(lo) = lo {
            worst = worst.max((lo - val) / s);
        }
    };
    let a0 = (v[0] - route.start_speed) / h[0];
    rel(a0, Some(-l.accel_max), Some(l.accel_max), l.accel_max);
    let al0 = route.slope_at(0.5 * (x[0] + x[1]));
    let u0 = model.inverse(v[0], a0, al0);
    rel(u0, l.input_min, l.input_max, us);
    // inertial work at the mean speed, resistance work at the segment speed (trapezoid)
    let work = |u: f64, vk: f64, vn: f64, alpha: f64, hk: f64, res: bool| {
        let uc = model.inverse(vk, 0.0, alpha);
        model.mech_power(u - uc, vk) * 0.5 * (vk + vn) / vk * hk
            + if res {
                model.mech_power(uc, vk) * hk
            } else {
                0.0
            }
    };
    let ws = work(u0, v[0], route.start_speed, al0, h[0], false);
    energy += model.efficiency.exact(ws) * ws;
    for k in 0..n {
        let next = if k + 1 < n { v[k + 1] } else { route.end_speed };
        let a = (next - v[k]) / h[k];
        let alpha = route.slope_at(0.5 * (x[k] + x[k + 1]));
        let u = model.inverse(v[k], a, alpha);
        let p = model.mech_power(u, v[k]);
        rel(
            v[k],
            None,
            Some(route.min_limit_on(x[k], x[k + 1])),
            route.min_limit_on(x[k], x[k + 1]),
        );
        rel(a, Some(-l.accel_max), Some(l.accel_max), l.accel_max);
        rel(u, l.input_min, l.input_max, us);
        rel(p, l.power_min, l.power_max, ps);
        let w = work(u, v[k], next, alpha, h[k], true);
        energy += model.efficiency.exact(w) * w;
    }
    (energy, worst)
}

#[test]
fn case_a_sweep_holds_every_limit_saves_energy_and_is_near_the_reference() {
    let route = cases::case_a_route();
    let model = truck();
    let opts = SweepOptions {
        limits: truck_limits(),
        ..SweepOptions::default()
    };
    let mut calls = vec![];
    let sweep =
        plan::sweep_final_time(&route, &model, &opts, &mut |d, t| calls.push((d, t))).unwrap();
    assert_eq!(calls.last(), Some(&(5, 5)));
    assert!(
        sweep.min_time > 900.0 && sweep.min_time < 1100.0,
        "{}",
        sweep.min_time
    );
    let mut last = f64::INFINITY;
    for row in &sweep.rows {
        let p = &row.plan;
        // every row converges (not the iteration limit), well within the default 100 QPs
        assert_eq!(p.status, PlanStatus::Optimal, "row {}", row.slowdown);
        assert!(
            row.iterations < 90,
            "row {}: {} QPs",
            row.slowdown,
            row.iterations
        );
        eprintln!(
            "row {}: T_f {:.1} s, E {:.4} kWh, rel {:.4}, gap {:?}, it {}, {:?}",
            row.slowdown,
            row.final_time,
            row.energy_kwh,
            row.relative_energy,
            row.gap,
            row.iterations,
            p.status
        );
        let (e, worst) = check(&route, &model, &opts.limits, row.final_time, &p.x, &p.t);
        assert!(worst <= 1e-6, "row {}: violation {worst}", row.slowdown);
        assert!(
            (e - p.energy).abs() <= 1e-9 * e.abs(),
            "{e} vs {}",
            p.energy
        );
        // the time budget is used: Σh = T_f
        let tn = p.t[p.t.len() - 1];
        assert!(
            (tn / row.final_time - 1.0).abs() < 1e-6,
            "Σh {tn} vs T_f {}",
            row.final_time
        );
        assert!(e < last, "energy must fall with T_f: {e} after {last}");
        last = e;
        let gap = row.gap.expect("reference computed");
        assert!(gap.abs() <= 0.01, "row {}: gap {gap}", row.slowdown);
    }
}

#[test]
fn final_time_below_minimum_is_infeasible_with_the_minimum_time() {
    let route = cases::case_b_route();
    let model = car();
    let mt = plan::minimum_time(&route, &model, &car_limits(), 10.0).unwrap();
    let p = plan::plan_speed(
        &route,
        &model,
        &PlanOptions {
            final_time: Some(0.95 * mt.time),
            limits: car_limits(),
            ..PlanOptions::default()
        },
    )
    .unwrap();
    assert_eq!(p.status, PlanStatus::Infeasible);
    assert!((p.min_time.unwrap() - mt.time).abs() < 1e-6 * mt.time);
    assert!(p.t.is_empty() && p.v.is_empty());
}

#[test]
fn case_b_car_plans_feasibly_within_the_power_window() {
    let route = cases::case_b_route();
    let model = car();
    let l = car_limits();
    let mt = plan::minimum_time(&route, &model, &l, 10.0).unwrap();
    // the lower bound: 1000 m at the limits with accel/decel phases
    assert!(mt.time > 50.0 && mt.time < 90.0, "{}", mt.time);
    let tf = 1.1 * mt.time;
    let p = plan::plan_speed(
        &route,
        &model,
        &PlanOptions {
            final_time: Some(tf),
            limits: l,
            ..PlanOptions::default()
        },
    )
    .unwrap();
    assert!(
        matches!(p.status, PlanStatus::Optimal | PlanStatus::IterationLimit),
        "{:?}",
        p.status
    );
    let (e, worst) = check(&route, &model, &l, tf, &p.x, &p.t);
    assert!(worst <= 1e-6, "violation {worst}");
    assert!(
        e > 0.0 && e < mt.plan.energy,
        "{e} vs min-time {}",
        mt.plan.energy
    );
    assert!(p.reference.is_none()); // power model: no reference formulation
}

#[test]
fn pseudo_power_objective_gives_a_feasible_plan() {
    let route = cases::case_b_route();
    let model = car();
    let l = car_limits();
    let mt = plan::minimum_time(&route, &model, &l, 10.0).unwrap();
    let tf = 1.1 * mt.time;
    let p = plan::plan_speed(
        &route,
        &model,
        &PlanOptions {
            final_time: Some(tf),
            limits: l,
            objective: Objective::PseudoPower,
            ..PlanOptions::default()
        },
    )
    .unwrap();
    assert!(
        matches!(p.status, PlanStatus::Optimal | PlanStatus::IterationLimit),
        "{:?}",
        p.status
    );
    let (e, worst) = check(&route, &model, &l, tf, &p.x, &p.t);
    assert!(worst <= 1e-6);
    assert!(e < mt.plan.energy, "{e} vs {}", mt.plan.energy);
}

#[test]
fn every_bad_input_is_a_typed_error() {
    let model = car();
    let good = cases::case_b_route();
    let opts = PlanOptions {
        limits: car_limits(),
        ..PlanOptions::default()
    };
    let run = |r: &Route, o: &PlanOptions| plan::plan_speed(r, &model, o);
    let route_err = |r: Route| match run(&r, &opts) {
        Err(Error::InvalidRoute { .. }) | Err(Error::Empty { .. }) => {}
        other => panic!("expected a route error, got {other:?}"),
    };
    let field_err = |o: PlanOptions, f: &str| match run(&good, &o) {
        Err(Error::InvalidOption { field, .. }) => assert_eq!(field, f),
        other => panic!("expected InvalidOption({f}), got {other:?}"),
    };
    route_err(Route {
        x: vec![],
        speed_limit: vec![],
        slope: vec![],
        start_speed: 0.0,
        end_speed: 0.0,
        stops: Vec::new(),
        time_windows: Vec::new(),
    });
    let mut r = good.clone();
    r.x[5] = r.x[4];
    route_err(r);
    let mut r = good.clone();
    r.speed_limit[3] = 0.0;
    route_err(r);
    let mut r = good.clone();
    r.speed_limit[3] = -1.0;
    route_err(r);
    let mut r = good.clone();
    r.start_speed = 20.0; // above the 50 km/h first limit
    route_err(r);
    let mut r = good.clone();
    r.slope[2] = f64::NAN;
    route_err(r);
    // a single segment: 1000 m at 1000 m spacing without signs
    let one = Route {
        x: vec![0.0, 1000.0],
        speed_limit: vec![10.0, 10.0],
        slope: vec![0.0, 0.0],
        start_speed: 0.0,
        end_speed: 0.0,
        stops: Vec::new(),
        time_windows: Vec::new(),
    };
    assert!(matches!(
        plan::plan_speed(
            &one,
            &model,
            &PlanOptions {
                spacing: 1000.0,
                ..opts.clone()
            }
        ),
        Err(Error::InvalidRoute { .. })
    ));
    let mut o = opts.clone();
    o.limits.accel_max = 0.0;
    field_err(o, "limits.accelMax");
    let mut o = opts.clone();
    o.limits.accel_max = -1.0;
    field_err(o, "limits.accelMax");
    field_err(
        PlanOptions {
            spacing: 0.0,
            ..opts.clone()
        },
        "spacing",
    );
    field_err(
        PlanOptions {
            spacing: -5.0,
            ..opts.clone()
        },
        "spacing",
    );
    field_err(
        PlanOptions {
            final_time: Some(f64::NAN),
            ..opts.clone()
        },
        "finalTime",
    );
    field_err(
        PlanOptions {
            tolerance: 0.0,
            ..opts.clone()
        },
        "tolerance",
    );
    field_err(
        PlanOptions {
            max_iterations: 0,
            ..opts.clone()
        },
        "maxIterations",
    );
    field_err(
        PlanOptions {
            gamma: Some(-1.0),
            ..opts.clone()
        },
        "gamma",
    );
    let mut o = opts.clone();
    o.limits.power_min = Some(10.0);
    field_err(o, "limits.powerMin");
    // unknown option fields are rejected by serde
    assert!(serde_json::from_str::<PlanOptions>(r#"{"finalTme": 80}"#).is_err());
    let o: PlanOptions =
        serde_json::from_str(r#"{"finalTime": 80, "limits": {"accelMax": 3}}"#).unwrap();
    assert_eq!(o.final_time, Some(80.0));
    // the sweep rejects negative slowdowns
    let so = SweepOptions {
        slowdowns: vec![0.0, -0.1],
        limits: car_limits(),
        ..SweepOptions::default()
    };
    assert!(matches!(
        plan::sweep_final_time(&good, &model, &so, &mut |_, _| {}),
        Err(Error::InvalidOption { .. })
    ));
    // limits no profile can meet: a 20 % grade with 100 N·m
    let mut steep = cases::case_b_route();
    steep.slope = vec![0.2; steep.x.len()];
    let t = TruckParams::default().true_model();
    let r = plan::plan_speed(
        &steep,
        &t,
        &PlanOptions {
            limits: Limits::symmetric(0.8, 100.0),
            ..PlanOptions::default()
        },
    );
    assert!(matches!(r, Err(Error::InvalidRoute { .. })), "{r:?}");
}

#[test]
fn resampled_plan_is_continuous_within_the_limits_and_reaches_the_end() {
    let route = cases::case_b_route();
    let model = car();
    let limits = car_limits();
    let mt = plan::minimum_time(&route, &model, &limits, 10.0).unwrap();
    let p = &mt.plan;
    let dt = 0.1;
    let tp = plan::resample(p, &route, &model, dt).unwrap();
    let n = tp.t.len();
    // The position ends exactly at the route end; the duration exceeds T_min by at most the
    // half segments driven from and to rest (h_0/2 + h_{N-1}/2, see plan::resample) plus the
    // speed the acceleration pass takes away (measured 0.004 s here; 0.5 % of T_min allowed).
    assert!((tp.x[n - 1] - 1000.0).abs() < 1e-6, "{}", tp.x[n - 1]);
    let h0 = p.t[1] - p.t[0];
    let hl = p.t[p.t.len() - 1] - p.t[p.t.len() - 2];
    let extra = tp.t[n - 1] - mt.time;
    assert!(
        extra > 0.0 && extra <= 0.5 * (h0 + hl) + 0.005 * mt.time,
        "{extra} {h0} {hl}"
    );
    assert!(tp
        .t
        .windows(2)
        .all(|w| w[1] > w[0] && w[1] - w[0] <= dt + 1e-12));
    assert!(tp.x.windows(2).all(|w| w[1] >= w[0] - 1e-9));
    assert!(tp.v[0] == 0.0 && tp.v[n - 1].abs() < 1e-9);
    // Continuous speed, the acceleration limit everywhere, the speed limit at every sample.
    let a = limits.accel_max;
    for i in 0..n {
        assert!(
            tp.vdot[i].abs() <= a + 1e-9,
            "vdot {} at {}",
            tp.vdot[i],
            tp.t[i]
        );
        let lim = route.limit_at(tp.x[i].min(1000.0));
        assert!(
            tp.v[i] <= lim + 1e-9,
            "v {} > {lim} at x = {}",
            tp.v[i],
            tp.x[i]
        );
        if i + 1 < n {
            let step = (tp.v[i + 1] - tp.v[i]).abs();
            assert!(
                step <= a * (tp.t[i + 1] - tp.t[i]) + 1e-9,
                "jump {step} at {}",
                tp.t[i]
            );
        }
    }
    // At each segment midpoint the speed is the plan's segment speed, lowered only where the
    // paper's finite difference asked for more than the acceleration limit (a few %).
    let mut lowered = 0;
    for k in 0..p.v.len() {
        let m = 0.5 * (p.x[k] + p.x[k + 1]);
        let i = tp.x.partition_point(|&x| x < m).min(n - 1);
        let v = tp.v[i];
        assert!(v <= p.v[k] + a * dt + 1e-9, "segment {k}: {v} > {}", p.v[k]);
        assert!(v >= 0.9 * p.v[k] - a * dt, "segment {k}: {v} ≪ {}", p.v[k]);
        if v < p.v[k] - a * dt {
            lowered += 1;
        }
    }
    assert!(
        lowered < p.v.len() / 4,
        "{lowered} of {} segments lowered",
        p.v.len()
    );
    assert!(plan::resample(p, &route, &model, 0.0).is_err());
}

mod random_routes {
    //! Random routes for either vehicle, with a fixed proptest seed so that the cases repeat.
    //! Measured on 120 cases of this generator: every plan optimal but one `iterationLimit`
    //! (feasible), largest violation 7e-8 by the checker. The gap to the convex reference
    //! grows with the grid spacing on short routes, where starting and braking are most of
    //! the trip: on a 377 m route it is 1.2–1.9 % at 5 m, 2.3–3.0 % at 10 m, 4.4–5.2 % at
    //! 25 m and 8.3–10.5 % at 50 m (slowdowns 0–5 %); hence the bound 2 % + 0.2 %/m.
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 64,
            failure_persistence: None,
            rng_seed: RngSeed::Fixed(20_261_218),
            ..ProptestConfig::default()
        })]
        /// A plan or `infeasible` below T_min, never an error or a panic; every returned plan
        /// keeps every limit and the time budget (the independent checker), and is within
        /// 2 % + 0.2 % per metre of spacing of the convex reference where there is one.
        #[test]
        fn random_routes_give_feasible_plans(
            length in 300.0f64..3000.0,
            limits_kmh in proptest::collection::vec(20.0f64..110.0, 1..5),
            amp in 0.0f64..0.04,
            wave in 200.0f64..3000.0,
            use_car in any::<bool>(),
            spacing in prop_oneof![Just(10.0), Just(25.0), Just(50.0)],
            slowdown in 0.0f64..0.2,
        ) {
            let signs: Vec<(f64, f64)> = limits_kmh
                .iter()
                .enumerate()
                .map(|(i, &l)| (i as f64 * length / limits_kmh.len() as f64, l))
                .collect();
            let slope = |x: f64| amp * (x / wave * std::f64::consts::TAU).sin();
            let route = cases::route_from_signs(length, &signs, slope, 10.0);
            let (model, limits) = if use_car { (car(), car_limits()) } else { (truck(), truck_limits()) };
            let mt = match plan::minimum_time(&route, &model, &limits, spacing) {
                Ok(m) => m,
                // a grade steeper than the input limit can hold: a typed error naming it
                Err(Error::InvalidRoute { .. }) => return Ok(()),
                Err(e) => return Err(TestCaseError::fail(format!("minimum time: {e}"))),
            };
            let tf = (1.0 + slowdown) * mt.time;
            let opts = PlanOptions { final_time: Some(tf), limits, spacing, ..PlanOptions::default() };
            let p = plan::plan_speed(&route, &model, &opts)
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert!(
                matches!(p.status, PlanStatus::Optimal | PlanStatus::IterationLimit),
                "status {:?}", p.status
            );
            prop_assert!(p.energy.is_finite());
            let (_, worst) = check(&route, &model, &limits, tf, &p.x, &p.t);
            prop_assert!(worst <= 1e-6, "violation {worst}, status {:?}", p.status);
            if let Some(r) = p.reference {
                prop_assert!(r.gap < 0.02 + 0.002 * spacing, "gap {} at {spacing} m", r.gap);
            }
        }
    }
}

#[test]
fn on_a_short_route_the_grid_sets_the_minimum_time_and_the_reference_gap() {
    // The numbers of the README (known limitations), printed with --nocapture: a 377 m route,
    // 56/66/42 km/h, flat, the truck. Measured: T_min 41.96 / 40.89 / 39.03 / 37.04 s and the
    // gap 1.2–1.9 / 2.3–3.0 / 4.4–5.2 / 8.3–10.5 % at 5 / 10 / 25 / 50 m (slowdowns 0–5 %).
    let length = 376.92875454291794;
    let lk = [56.327657998809855, 66.3068893445764, 42.29537811608999];
    let signs: Vec<(f64, f64)> = lk
        .iter()
        .enumerate()
        .map(|(i, &l)| (i as f64 * length / 3.0, l))
        .collect();
    let route = cases::route_from_signs(length, &signs, |_| 0.0, 10.0);
    let (model, limits) = (truck(), truck_limits());
    let mut last_tmin = f64::INFINITY;
    for (spacing, tmin_expected, gap_lo, gap_hi) in [
        (5.0, 41.96, 0.012, 0.019),
        (10.0, 40.89, 0.023, 0.030),
        (25.0, 39.03, 0.044, 0.052),
        (50.0, 37.04, 0.083, 0.105),
    ] {
        let mt = plan::minimum_time(&route, &model, &limits, spacing).unwrap();
        assert!(
            (mt.time - tmin_expected).abs() < 0.05,
            "{spacing} m: T_min {}",
            mt.time
        );
        assert!(mt.time < last_tmin);
        last_tmin = mt.time;
        for s in [0.0, 0.01, 0.05] {
            let opts = PlanOptions {
                final_time: Some((1.0 + s) * mt.time),
                limits,
                spacing,
                ..PlanOptions::default()
            };
            let p = plan::plan_speed(&route, &model, &opts).unwrap();
            let gap = p.reference.unwrap().gap;
            println!(
                "spacing {spacing} m, slowdown {s}: T_min {:.2} s, gap {:.4}",
                mt.time, gap
            );
            assert!(
                gap > gap_lo - 0.003 && gap < gap_hi + 0.003,
                "{spacing} m, {s}: gap {gap}"
            );
        }
    }
}
