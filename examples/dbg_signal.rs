use ecodrive::data::{Route, TimeWindow};
use ecodrive::plan::{plan_speed, Limits, PlanOptions};
use ecodrive::presets::bus185::bus185_model;
fn main() {
    let model = bus185_model();
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let route = Route {
        x: vec![0.0, 400.0],
        speed_limit: vec![13.9, 13.9],
        slope: vec![0.0, 0.0],
        start_speed: 0.0,
        end_speed: 0.0,
        stops: vec![],
        signals: vec![],
        time_windows: vec![
            TimeWindow {
                x: 52.0,
                earliest: Some(-29.0),
                latest: Some(args[0]),
            },
            TimeWindow {
                x: 138.0,
                earliest: Some(args[1]),
                latest: Some(args[1] + 23.0),
            },
        ],
    };
    let limits = Limits::default();
    let p = plan_speed(
        &route,
        &model,
        &PlanOptions {
            final_time: Some(args[2]),
            limits,
            ..Default::default()
        },
    )
    .unwrap();
    println!(
        "{:?} it={} E={:.0} viol={:.2e} t52={:.2} t138={:.2} {:?}",
        p.status,
        p.iterations,
        p.energy,
        p.constraint_violation,
        p.t[p.x.iter().position(|&x| x == 52.0).unwrap()],
        p.t[p.x.iter().position(|&x| x == 138.0).unwrap()],
        p.reason
    );
}
