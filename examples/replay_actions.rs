//! Replays a sequence of power commands on ecodrive's BMW i3 truth plant (case B, paper
//! section 7.2) and prints the trajectory as JSON. It is the reference side of the DRL parity
//! test `bench/drl/test_parity.py`: the Gymnasium environment `bench/drl/env.py` must produce the
//! same trajectory and energy to 1e-6 relative.
//!
//! Usage: `cargo run --release --example replay_actions [FILE]` with FILE (or stdin) holding a
//! JSON array of commanded power values u_k [W], one per control step.
//!
//! Per control step k (h = [`STEP`] = 0.1 s, zero-order hold):
//!
//! 1. power limits: u ← clamp(u_k, P_min, P_max) with (P_min, P_max) = `CASE_B_POWER`
//!    = (−50, 75) kW;
//! 2. acceleration limit |v̇| ≤ a_max = `CASE_B_ACCEL_MAX` = 3 m/s², enforced on the power with
//!    the plant's exact inverse model π (`Model::inverse`):
//!    u ← clamp(u, π(v_b, −a_max), π(v_k, +a_max)) with v_b = clamp(1 m/s, v_low, v_k) and
//!    v_low = max(v_k − a_max h, 0), the lowest speed the step can reach. With u ≥ 0 held, v̇
//!    falls as v rises (u/max(v, 1) and drag), so the drive bound at v_k holds over the step.
//!    With u < 0 held, the deceleration |u|/(m max(v, 1)) + c_r g + ρ c_d A_f v²/(2m) grows as v
//!    falls above 1 m/s (for v below 70 m/s) and as v rises below 1 m/s (drag only), so over
//!    [v_low, v_k] it peaks at v_b: bounding it there keeps |v̇| ≤ a_max over the whole step;
//!    at standstill (v_k = 0) the lower bound is 0 W: a car at rest has no kinetic energy to
//!    recover, and without this rule the power model (force u/max(v, 1 m/s), battery energy
//!    η u h) would credit up to 0.9 · 4.1 kW of regeneration for standing still on the brake;
//! 3. the plant `TruthPlant::Physical(PlantParams::car())` advances h in [`SUBSTEPS`] RK4 steps
//!    (`TruthPlant::advance`), flat road (α = 0);
//! 4. battery energy E += η(u) u h with η = 1.1 for u ≥ 0, 0.9 for u < 0 (`Model::battery_power`
//!    with the default `Efficiency`, the paper's θ7/θ8).
//!
//! It starts at rest at x = 0 and stops after the first step that ends at x ≥ 1000 m (the track
//! length of `presets::case_b_route`) or when the commands run out.
//!
//! Output: `{"t": [...], "x": [...], "v": [...], "u": [...], "energyJ": E}` where t, x [m] and
//! v [m/s] include the initial state (one more entry than steps taken), u [W] is the power
//! actually applied in each step after both clips, and energyJ [J] the total battery energy.
//!
//! Failure modes: unreadable input, a value that is not a JSON array of numbers, or a non-finite
//! number make it print the reason on stderr and exit with status 2; nothing panics.

use ecodrive::model::POWER_INPUT_MIN_SPEED;
use ecodrive::presets::{case_b_car, case_b_route, CASE_B_ACCEL_MAX, CASE_B_POWER};
use ecodrive::sim::{PlantState, TruthPlant};
use std::io::Read;

/// Control step h [s] of case B (LongiControl's 10 Hz).
const STEP: f64 = 0.1;
/// RK4 substeps per control step; `bench/drl/env.py` uses the same number.
const SUBSTEPS: usize = 10;

fn read_input() -> Result<String, String> {
    let mut text = String::new();
    match std::env::args().nth(1) {
        Some(path) => {
            text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {path}: {e}"))?
        }
        None => {
            std::io::stdin()
                .read_to_string(&mut text)
                .map_err(|e| format!("cannot read stdin: {e}"))?;
        }
    }
    Ok(text)
}

fn parse_actions(text: &str) -> Result<Vec<f64>, String> {
    let actions: Vec<f64> = serde_json::from_str(text)
        .map_err(|e| format!("input must be a JSON array of power values [W]: {e}"))?;
    if let Some(i) = actions.iter().position(|u| !u.is_finite()) {
        return Err(format!("action {i} is not a finite number"));
    }
    Ok(actions)
}

fn run() -> Result<serde_json::Value, String> {
    let actions = parse_actions(&read_input()?)?;
    let plant = TruthPlant::Physical(case_b_car());
    let model = plant.true_model();
    let length = case_b_route().length();
    let (p_min, p_max) = CASE_B_POWER;
    let flat = |_: f64| 0.0;

    let mut s = PlantState::default();
    let (mut t, mut energy) = (0.0_f64, 0.0_f64);
    let (mut ts, mut xs, mut vs, mut us) = (vec![t], vec![s.x], vec![s.v], Vec::new());
    for &command in &actions {
        if s.x >= length {
            break;
        }
        let v_low = (s.v - CASE_B_ACCEL_MAX * STEP).max(0.0);
        let v_brake = v_low.max(POWER_INPUT_MIN_SPEED).min(s.v);
        let mut lo = p_min.max(model.inverse(v_brake, -CASE_B_ACCEL_MAX, 0.0));
        if s.v <= 0.0 {
            lo = lo.max(0.0);
        }
        let hi = p_max.min(model.inverse(s.v, CASE_B_ACCEL_MAX, 0.0));
        let u = command.max(lo).min(hi);
        energy += model.battery_power(u, s.v) * STEP;
        s = plant.advance(&s, u, STEP, SUBSTEPS, &flat);
        t += STEP;
        ts.push(t);
        xs.push(s.x);
        vs.push(s.v);
        us.push(u);
    }
    Ok(serde_json::json!({ "t": ts, "x": xs, "v": vs, "u": us, "energyJ": energy }))
}

fn main() {
    match run() {
        Ok(out) => println!("{out}"),
        Err(message) => {
            eprintln!("replay_actions: {message}");
            std::process::exit(2);
        }
    }
}
