use ecodrive::data::{Route, Stop};
use ecodrive::plan::{plan_speed, resample, Limits, PlanOptions};
use ecodrive::presets::bus185::bus185_model;
fn main() {
    let model = bus185_model();
    let route = Route {
        x: vec![0.0, 2000.0], speed_limit: vec![13.9, 13.9], slope: vec![0.0, 0.0],
        start_speed: 0.0, end_speed: 0.0,
        stops: vec![Stop { dwell: 20.0, depart_by: Some(100.0), ..Stop::at(600.0) }],
        signals: vec![], time_windows: vec![],
    };
    let p = plan_speed(&route, &model, &PlanOptions { final_time: Some(300.0), limits: Limits::default(), ..Default::default() }).unwrap();
    let j = p.x.iter().position(|&x| x == 600.0).unwrap();
    println!("{:?} t={} dwell={:?} ns={:?}", p.status, p.t[j], p.dwell.get(j), p.node_speed.as_ref().map(|n| n[j]));
    let tp = resample(&p, &route, &model, 0.05).unwrap();
    for i in 0..tp.t.len() { if (tp.x[i]-600.0).abs() < 0.05 { println!("{} {} {}", tp.t[i], tp.x[i], tp.v[i]); } }
}
