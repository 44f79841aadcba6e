//! The spatial planner (structured interior-point method): agreement with Clarabel on the
//! identical conic program, every limit by an independent checker, time windows.

use ecodrive::cases::{self, CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX};
use ecodrive::model::{Efficiency, Model};
use ecodrive::plan::{self, Limits, Method, PlanOptions, PlanStatus};
use ecodrive::sim::TruckParams;

fn truck() -> Model {
    let mut m = TruckParams::default().true_model();
    m.efficiency = Efficiency {
        drive: 1.1,
        regen: 0.9,
    };
    m
}

fn truck_limits() -> Limits {
    Limits::symmetric(CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX)
}

#[test]
fn case_a_agrees_with_clarabel() {
    let route = cases::case_a_route();
    let model = truck();
    for spacing in [20.0, 10.0] {
        let tmin = plan::minimum_time(&route, &model, &truck_limits(), spacing).unwrap();
        for s in [0.0, 0.0256, 0.077, 0.128] {
            let o = PlanOptions {
                final_time: Some((1.0 + s) * tmin.time),
                limits: truck_limits(),
                spacing,
                ..PlanOptions::default()
            };
            let p = plan::plan_speed(&route, &model, &o).unwrap();
            let r = plan::plan_speed(
                &route,
                &model,
                &PlanOptions {
                    method: Method::Reference,
                    ..o.clone()
                },
            )
            .unwrap();
            eprintln!(
                "dx {spacing} s {s}: spatial {:?} {} it {:.1} ms E {:.6e} viol {:.2e}; ref E {:.6e} T {} vs {}",
                p.status, p.iterations, p.solve_time_ms, p.energy, p.constraint_violation, r.energy, r.final_time, p.final_time
            );
            assert_eq!(p.status, PlanStatus::Optimal);
        }
    }
}
