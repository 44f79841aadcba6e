//! Checks that a log can identify a model at all, and warnings about real-data defects:
//! coarse updates, unit mix-ups, gaps.
//!
//! Errors (`NotIdentifiable`): the vehicle never moves (max v < 0.5 m/s), or the input column
//! is all zeros (the input gain θ_u multiplies a zero regressor and is undetermined).
//! Warnings (`log.warnings`): an all-zero power column (dropped: it cannot fit an efficiency),
//! a power median |P| < 100 W while moving (probably kW labelled W), a time gap > 60 s (named by
//! row; resampling does not interpolate across it), and speed held between updates (the
//! detected fresh-value rate is reported).

use super::Log;
use crate::model::InputKind;
use crate::{Error, Result};

/// A log whose top speed is below this [m/s] never moves.
pub const MOVING_SPEED: f64 = 0.5;
/// Time gaps longer than this [s] are reported and never interpolated across.
pub const MAX_GAP: f64 = 60.0;
/// Median |P| [W] of a moving vehicle below which the power column is probably in kW.
pub const MIN_PLAUSIBLE_POWER: f64 = 100.0;
/// Share of moving samples repeating the previous speed above which speed is "held".
pub const HELD_SHARE: f64 = 0.2;

/// `NotIdentifiable` when the log never moves or its input is identically zero.
pub(crate) fn check_identifiable(log: &Log, u_head: &str) -> Result<()> {
    let vmax = log.v.iter().copied().fold(0.0, f64::max);
    if vmax < MOVING_SPEED {
        return Err(Error::NotIdentifiable {
            message: format!(
                "the log never moves (max speed {vmax:.3} m/s < {MOVING_SPEED} m/s); give a log with driving in it"
            ),
        });
    }
    if log.u.iter().all(|&u| u == 0.0) {
        return Err(Error::NotIdentifiable {
            message: format!(
                "input column `{u_head}` is all zeros, so the input gain cannot be identified; map the real input with `columns.input`"
            ),
        });
    }
    Ok(())
}

/// Appends the real-data warnings and drops an all-zero power column.
pub(crate) fn real_data_warnings(
    log: &mut Log,
    u_head: &str,
    p_head: &str,
    resample_hz: Option<f64>,
) {
    if log
        .power
        .as_ref()
        .is_some_and(|p| p.iter().all(|&x| x == 0.0))
    {
        log.power = None;
        log.warnings.push(format!(
            "power column `{p_head}` is all zeros; it was dropped (no efficiency fit possible)"
        ));
    }
    let moving: Vec<usize> = (0..log.len())
        .filter(|&k| log.v[k] > MOVING_SPEED)
        .collect();
    if let Some(p) = &log.power {
        if let Some(m) = median_abs(moving.iter().map(|&k| p[k])) {
            if m < MIN_PLAUSIBLE_POWER {
                log.warnings.push(format!(
                    "power column `{p_head}` has a median |P| of {m:.3} W while moving, too small for a vehicle: is it in kW? set powerUnit: \"kW\""
                ));
            }
        }
    }
    if log.input == InputKind::Power && u_head != p_head {
        if let Some(m) = median_abs(moving.iter().map(|&k| log.u[k])) {
            if m < MIN_PLAUSIBLE_POWER {
                log.warnings.push(format!(
                    "input column `{u_head}` (power) has a median |u| of {m:.3} W while moving: is it in kW? set inputScale: 1000"
                ));
            }
        }
    }
    for k in 1..log.len() {
        let dt = log.t[k] - log.t[k - 1];
        if dt > MAX_GAP {
            log.warnings.push(format!(
                "time gap of {dt:.1} s before row {} (longer than {MAX_GAP} s); nothing is interpolated across it",
                k + 1
            ));
        }
    }
    if let Some(w) = held_speed_warning(log, resample_hz) {
        log.warnings.push(w);
    }
}

/// Detects speed held between sensor updates: among consecutive moving samples, the share that
/// repeat the previous value exactly. Returns a warning with the fresh-value rate
/// (changes per second of moving time) against the log rate.
fn held_speed_warning(log: &Log, resample_hz: Option<f64>) -> Option<String> {
    let (mut pairs, mut repeats, mut time) = (0usize, 0usize, 0.0f64);
    for k in 1..log.len() {
        let dt = log.t[k] - log.t[k - 1];
        if log.v[k] > MOVING_SPEED && log.v[k - 1] > MOVING_SPEED && dt <= MAX_GAP {
            pairs += 1;
            time += dt;
            if log.v[k] == log.v[k - 1] {
                repeats += 1;
            }
        }
    }
    if pairs < 20 || time <= 0.0 {
        return None;
    }
    let share = repeats as f64 / pairs as f64;
    if share <= HELD_SHARE {
        return None;
    }
    let fresh = (pairs - repeats) as f64 / time;
    let rate = pairs as f64 / time;
    if resample_hz.is_some_and(|hz| hz <= fresh) {
        return None;
    }
    Some(format!(
        "speed is held between updates: {:.0} % of moving samples repeat the previous value; fresh values arrive at about {fresh:.1} Hz against a log rate of {rate:.1} Hz; consider resampleHz of at most {fresh:.1}",
        100.0 * share
    ))
}

fn median_abs(x: impl Iterator<Item = f64>) -> Option<f64> {
    let mut a: Vec<f64> = x.map(f64::abs).collect();
    if a.len() < 10 {
        return None;
    }
    a.sort_by(f64::total_cmp);
    Some(a[a.len() / 2])
}
