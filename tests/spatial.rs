//! The spatial planner on a badly fitted model (the rest of its tests are in tests/plan.rs).

use ecodrive::model::{Efficiency, Model};
use ecodrive::plan::{self, Limits, PlanOptions, PlanStatus};
use ecodrive::presets::{CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX};

fn truck_limits() -> Limits {
    Limits::symmetric(CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX)
}

/// A badly fitted model (60 s of US06: rolling and linear terms that accelerate) must still
/// plan: braking to rest at the end needs the last node slow, found by the backward pass
/// (it failed with 0·∞ = NaN in the pass's row value at two nodes at rest, found by the JS fuzz
/// test).
#[test]
fn a_self_accelerating_fitted_model_still_plans_to_rest() {
    use ecodrive::model::{InputKind, Term};
    let mut model = Model::new(
        vec![
            Term::U,
            Term::One,
            Term::V,
            Term::V2,
            Term::Alpha,
            Term::Alpha2,
        ],
        vec![2.7016e-4, 0.30414, 0.054558, -0.0013039, -156.19, 5783.7],
        InputKind::Torque { radius: 0.1 },
    )
    .unwrap();
    model.efficiency = Efficiency {
        drive: 1.1028,
        regen: 0.68417,
    };
    let text = "x,speed_limit_kmh,slope\n0,50,0\n400,80,0.01\n1000,60,0\n";
    let route = ecodrive::data::Route::parse(text, &Default::default()).unwrap();
    for spacing in [50.0, 10.0] {
        let mt = plan::minimum_time(&route, &model, &truck_limits(), spacing).unwrap();
        assert!(
            mt.time.is_finite() && mt.time > 1000.0 / 22.3,
            "{}",
            mt.time
        );
        let p = plan::plan_speed(
            &route,
            &model,
            &PlanOptions {
                final_time: Some(1.05 * mt.time),
                limits: truck_limits(),
                spacing,
                ..PlanOptions::default()
            },
        )
        .unwrap();
        assert_eq!(p.status, PlanStatus::Optimal, "{spacing} m: {:?}", p.reason);
        assert!(p.constraint_violation < 1e-6);
    }
}

/// A plan stopped by the iteration limit says so in words (the result is data, not an error).
#[test]
fn a_plan_stopped_at_the_iteration_limit_gives_the_reason() {
    let route = ecodrive::presets::case_a_route();
    let model = ecodrive::sim::PlantParams::truck().true_model();
    let tmin = plan::minimum_time(&route, &model, &truck_limits(), 50.0)
        .unwrap()
        .time;
    let p = plan::plan_speed(
        &route,
        &model,
        &PlanOptions {
            final_time: Some(1.05 * tmin),
            limits: truck_limits(),
            spacing: 50.0,
            ipm: plan::IpmSettings {
                max_iterations: 2,
                ..Default::default()
            },
            ..PlanOptions::default()
        },
    )
    .unwrap();
    assert_eq!(p.status, PlanStatus::IterationLimit);
    let reason = p.reason.unwrap_or_default();
    assert!(reason.contains("iteration limit (2)"), "{reason}");
}
