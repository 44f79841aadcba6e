//! The ecodrive half of the CasADi + IPOPT peer benchmark (`python3 bench/peer/run.py`).
//!
//! Case A (the truck of `ecodrive::presets`, |v̇| ≤ 0.8 m/s², |u| ≤ 4000 N·m) on a 20 m grid
//! (N ≈ 1 000 segments) at T_f = 1.05 T_min. Prints one JSON object: the grid, the model and
//! the limits (so that the peer builds its NLP from exactly the same data), T_min
//! (`minimum_time`), T_f, and per plan method the energy, status, iterations and the median wall
//! time of `plan_speed` over `RUNS` calls after one untimed warm-up call.
//!
//! Usage: `cargo run --release --example peer_case_a [-- RUNS]` (RUNS ≥ 9, default 9).

use ecodrive::model::Efficiency;
use ecodrive::plan::{self, Grid, Limits, Method, PlanOptions};
use ecodrive::presets::{self, CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX};
use serde_json::{json, Value};
use std::time::Instant;

/// Grid spacing [m].
const SPACING: f64 = 20.0;
/// T_f / T_min.
const SLOWDOWN: f64 = 1.05;
/// Least number of timed calls per figure.
const RUNS: usize = 9;

/// The methods timed: the default plan and the Clarabel reference (duplicates dropped).
/// Another method is one more entry here.
fn methods() -> Vec<Method> {
    let all = [
        PlanOptions::default().method,
        Method::Temporal,
        Method::Reference,
    ];
    let mut out: Vec<Method> = vec![];
    for m in all {
        if !out.contains(&m) {
            out.push(m);
        }
    }
    out
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Calls `f` once untimed, then `runs` times; returns the last result and the times [ms].
fn timed<T>(runs: usize, mut f: impl FnMut() -> T) -> (T, Vec<f64>) {
    let mut last = f();
    let mut ms = Vec::with_capacity(runs);
    for _ in 0..runs {
        let t0 = Instant::now();
        last = f();
        ms.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    (last, ms)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let runs = match std::env::args().nth(1) {
        Some(a) => a.parse::<usize>()?.max(RUNS),
        None => RUNS,
    };
    let route = presets::case_a_route();
    let mut model = presets::case_a_truck().true_model();
    model.efficiency = Efficiency {
        drive: 1.1,
        regen: 0.9,
    };
    let limits = Limits::symmetric(CASE_A_ACCEL_MAX, CASE_A_INPUT_MAX);
    let grid = Grid::new(&route, SPACING)?;

    let (mt, mt_ms) = timed(runs, || {
        plan::minimum_time(&route, &model, &limits, SPACING)
    });
    let tmin = mt?.time;
    let tf = SLOWDOWN * tmin;

    let mut rows: Vec<Value> = vec![];
    for method in methods() {
        let opts = PlanOptions {
            final_time: Some(tf),
            limits,
            method,
            spacing: SPACING,
            reference: false,
            ..PlanOptions::default()
        };
        let mut energies = vec![];
        let (p, ms) = timed(runs, || {
            let p = plan::plan_speed(&route, &model, &opts);
            if let Ok(p) = &p {
                energies.push(p.energy);
            }
            p
        });
        let p = p?;
        let lo = energies.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = energies.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        rows.push(json!({
            "method": method,
            "energyJ": p.energy,
            "energySpreadJ": hi - lo,
            "status": p.status,
            "iterations": p.iterations,
            "finalTime": p.final_time,
            "timeUsed": p.t.last().copied(),
            "constraintViolation": p.constraint_violation,
            "solveMsMedian": median(ms.clone()),
            "solveMsMin": ms.iter().copied().fold(f64::INFINITY, f64::min),
            "solveMs": ms,
        }));
    }

    let out = json!({
        "case": "truckA",
        "spacing": SPACING,
        "segments": grid.segments(),
        "runs": runs,
        "grid": {
            "x": grid.x,
            "dx": grid.dx,
            "limit": grid.limit,
            "slope": grid.slope,
            "startSpeed": grid.start_speed,
            "endSpeed": grid.end_speed,
            "stops": grid.stops,
        },
        "model": {
            "terms": model.terms,
            "theta": model.theta,
            "input": model.input,
            "efficiency": model.efficiency,
        },
        "limits": limits,
        "minTime": tmin,
        "minTimeMsMedian": median(mt_ms),
        "slowdown": SLOWDOWN,
        "finalTime": tf,
        "methods": rows,
    });
    println!("{out}");
    Ok(())
}
