//! The built-in case `bus185`: the real Singapore bus route 185 of TUMFTM/Eco-Driving (15.9 km,
//! 34 signals with fixed timing, 30 stops (28 between its ends, with dwell), 6 corner limits) and the
//! source's bus model, with the recorded run of 3 760 s.
//!
//! Data: `data/routes/singapore_bus185_tum_{profile,events}.csv` and the speed column of
//! `…_measured.csv` (see `data/SOURCES.md`, LGPL-3.0, TUM FTM). Semantics of the source
//! (`Functions/DP_1D_bounds.m`, `tl_scan.m`), as read here:
//! * the speed limit is piecewise constant from each profile point on;
//! * a corner limit holds at its point: here over the 1 m from it (the source's distance step);
//! * a stop has speed 0 and a dwell; the stops at the start and at the end are the route's
//!   ends;
//! * a signal is green from `t_first_green_s + k·(green_s + red_s)` for `green_s` seconds, red
//!   (its first 5 s yellow) for `red_s`; a crossing on yellow counts as red here.
//!
//! The bus (`Input/constants.m`): m = 19 000 kg, rolling coefficient 0.008, A = 8 m²,
//! c_w = 0.7, ρ = 1.2 kg/m³, traction efficiency 0.4, no regeneration, |v̇| ≤ 1 m/s², g = 9.81.
//! As a model of this library (force input F [N], [`crate::model`]):
//!
//! ```text
//! v̇ = F/m − g c_r − ρ A c_w v²/(2m) − g α,     battery energy = Σ max(F v, 0)/0.4 dt
//! ```
//!
//! (the source's `Econs.m`: wheel energy over each step, divided by 0.4 when positive, 0
//! otherwise).

use super::KMH;
use crate::data::{Route, Signal, Stop};
use crate::model::{Efficiency, InputKind, Model, Term};
use crate::plan::Limits;

const PROFILE: &str = include_str!("../../data/routes/singapore_bus185_tum_profile.csv");
const EVENTS: &str = include_str!("../../data/routes/singapore_bus185_tum_events.csv");
const SPEED: &str = include_str!("../../data/routes/singapore_bus185_tum_measured_speed.csv");

/// Bus mass [kg].
pub const BUS_MASS: f64 = 19_000.0;
/// Rolling-resistance coefficient.
pub const BUS_ROLLING: f64 = 0.008;
/// Frontal area [m²].
pub const BUS_AREA: f64 = 8.0;
/// Drag coefficient.
pub const BUS_DRAG: f64 = 0.7;
/// Air density [kg/m³].
pub const BUS_AIR_DENSITY: f64 = 1.2;
/// Traction efficiency (battery energy = wheel energy / 0.4 when positive).
pub const BUS_TRACTION_EFFICIENCY: f64 = 0.4;
/// |v̇| limit [m/s²].
pub const BUS_ACCEL_MAX: f64 = 1.0;
/// g [m/s²] of the source.
const G: f64 = 9.81;
/// The sampling step [s] of the recorded run.
pub const BUS_RECORDED_STEP: f64 = 1.0;

/// The bus's planning limits: |v̇| ≤ [`BUS_ACCEL_MAX`], no input or power limit.
pub fn bus185_limits() -> Limits {
    Limits {
        accel_max: BUS_ACCEL_MAX,
        ..Limits::default()
    }
}

/// The bus as a model (module doc).
pub fn bus185_model() -> Model {
    let m = BUS_MASS;
    let mut model = Model::new(
        vec![Term::U, Term::One, Term::V2, Term::Alpha],
        vec![
            1.0 / m,
            -G * BUS_ROLLING,
            -BUS_AIR_DENSITY * BUS_AREA * BUS_DRAG / (2.0 * m),
            -G,
        ],
        InputKind::Force,
    )
    .expect("the bus model is valid");
    model.efficiency = Efficiency {
        drive: 1.0 / BUS_TRACTION_EFFICIENCY,
        regen: 0.0,
    };
    model
}

fn rows(text: &str) -> impl Iterator<Item = Vec<&str>> {
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(str::trim).collect())
}

fn num(s: &str) -> f64 {
    s.parse().expect("the shipped bus data are numbers")
}

/// The route (module doc): limits from the profile with the corners, stops with dwell,
/// signals.
pub fn bus185_route() -> Route {
    let mut signs: Vec<(f64, f64)> = rows(PROFILE)
        .map(|r| (num(r[0]), num(r[1]) * KMH))
        .collect();
    let length = signs.last().map_or(0.0, |s| s.0);
    let base = |x: f64, signs: &[(f64, f64)]| {
        signs
            .iter()
            .rev()
            .find(|s| s.0 <= x)
            .map_or(signs[0].1, |s| s.1)
    };
    let mut stops = Vec::new();
    let mut signals = Vec::new();
    let mut corners = Vec::new();
    for r in rows(EVENTS) {
        let x = num(r[1]);
        match r[0] {
            "bus_stop" if x > 0.0 && x < length => stops.push(Stop {
                dwell: num(r[5]),
                ..Stop::at(x)
            }),
            "traffic_light" => {
                let (green, red) = (num(r[3]), num(r[4]));
                signals.push(Signal {
                    x,
                    cycle: green + red,
                    green_start: num(r[2]),
                    green_duration: green,
                });
            }
            "corner" => corners.push((x, num(r[6]) * KMH)),
            _ => {}
        }
    }
    for &(x, v) in &corners {
        let after = base(x + 1.0, &signs);
        signs.retain(|s| !(s.0 >= x && s.0 <= x + 1.0));
        signs.push((x, v));
        signs.push((x + 1.0, after));
        signs.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    let n = signs.len();
    Route {
        x: signs.iter().map(|s| s.0).collect(),
        speed_limit: signs.iter().map(|s| s.1).collect(),
        slope: vec![0.0; n],
        start_speed: 0.0,
        end_speed: 0.0,
        stops,
        signals,
        time_windows: Vec::new(),
    }
}

/// The recorded run: times [s], positions [m] (the trapezoidal integral of the speed, which
/// is the source's own distance column to 10⁻¹⁰ m) and speeds [m/s].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct RecordedRun {
    /// Times [s].
    pub t: Vec<f64>,
    /// Positions [m].
    pub x: Vec<f64>,
    /// Speeds [m/s].
    pub v: Vec<f64>,
}

/// The recorded run of the bus on route 185 (3 760 s at 1 Hz).
pub fn bus185_recorded() -> RecordedRun {
    let v: Vec<f64> = rows(SPEED).map(|r| num(r[0])).collect();
    let t: Vec<f64> = (0..v.len()).map(|i| i as f64 * BUS_RECORDED_STEP).collect();
    let mut x = Vec::with_capacity(v.len());
    let mut at = 0.0;
    for i in 0..v.len() {
        if i > 0 {
            at += 0.5 * (v[i] + v[i - 1]) * BUS_RECORDED_STEP;
        }
        x.push(at);
    }
    RecordedRun { t, x, v }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_route_has_the_sources_counts_and_is_valid() {
        let r = bus185_route();
        r.validate().unwrap();
        assert_eq!(r.signals.len(), 34);
        let listed = EVENTS.lines().filter(|l| l.starts_with("bus_stop")).count();
        assert_eq!(
            r.stops.len(),
            listed - 2,
            "the start and end stops are the route's ends"
        );
        assert!(r.stops.iter().all(|s| s.dwell > 0.0));
        assert!((r.length() - 15_896.0).abs() < 1e-9);
        let corner = r.limit_at(8_633.5);
        assert!((corner - 13.0 * KMH).abs() < 1e-12, "{corner}");
        assert!((r.limit_at(8_635.0) - 60.0 * KMH).abs() < 1e-12);
        assert!((r.limit_at(8_641.0) - 50.0 * KMH).abs() < 1e-12);
        let rec = bus185_recorded();
        assert_eq!(rec.t.len(), 3_761);
        assert!((rec.x[rec.x.len() - 1] - 15_896.43).abs() < 1e-6);
    }
}
