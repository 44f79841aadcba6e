//! Battery energy of a speed trace from a fitted model (paper eq. efficiency and section 6.1,
//! with the EV preset's drive-train losses): the same power model for a measured trip and for a plan.
//!
//! For each sample the inverse model π (paper eq. uBalance) gives the input that produces the
//! trace's acceleration, and the model's efficiency turns it into battery power:
//!
//! ```text
//! u_k = π(v_k, v̇_k, α_k),   P_k = battery_power(u_k, v_k) = η(u_k) P_mech(u_k, v_k)   [W]
//! E = ∫ P dt (trapezoid) [J],   1 kWh = 3.6 MJ
//! ```
//!
//! For the split power input of the EV preset ([`super::ev_preset`]) u already is battery power
//! and the inverse is written multiplied through by v so that it stays exact at low speed:
//! with R_w = v̇ − Σ_{road} θ_i φ_i(v, α) (every term except u±/v and 1/v),
//! `n = v R_w − θ_aux`, u = n/θ⁺ for n ≥ 0, n/θ⁻ for n < 0. For v ≥ 1 m/s this is exactly
//! [`crate::model::Model::inverse`]; as v → 0 it tends to P_aux = −θ_aux/θ⁺ (the car at rest
//! draws its auxiliaries and no traction power), where the clamped inverse would add rolling
//! resistance at a fictitious 1 m/s. A model with [`crate::model::PowerLosses`] regenerates
//! only the share φ(v) of a braking wheel power (v R_w < 0 is replaced by φ(v) v R_w before the
//! split) and adds the ohmic loss κ R_w² while moving; without them (or with both zero) the
//! formula above is unchanged.
//!
//! v̇ comes from [`smoothed_derivative`] (local quadratic least squares over ±w, which also
//! works for irregular sampling and smooths the quantisation of a held speed signal).
//!
//! Failure modes: unequal lengths, non-finite values, fewer than 3 samples or non-increasing
//! time are errors; a model that is not invertible is [`Error::InvalidModel`].

use crate::data::Log;
use crate::model::{Model, Term};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Joules per kWh.
pub const J_PER_KWH: f64 = 3.6e6;

/// Slope of the local quadratic least-squares fit v ≈ c₀ + c₁τ + c₂τ² over |t_j − t_k| ≤ w
/// at every sample (a Savitzky–Golay derivative for irregular sampling), [unit of v per s].
/// Where fewer than 3 samples lie in the window, the one-sided difference to the nearest
/// neighbour is used. `t` must be strictly increasing and `w > 0` (else the result is the
/// finite-difference slope everywhere).
pub fn smoothed_derivative(t: &[f64], v: &[f64], w: f64) -> Vec<f64> {
    let n = t.len().min(v.len());
    let mut out = vec![0.0; n];
    if n < 2 {
        return out;
    }
    let (mut lo, mut hi) = (0usize, 0usize);
    for k in 0..n {
        while lo < k && t[lo] < t[k] - w {
            lo += 1;
        }
        while hi < n && t[hi] <= t[k] + w {
            hi += 1;
        }
        let fd = if k + 1 < n {
            (v[k + 1] - v[k]) / (t[k + 1] - t[k])
        } else {
            (v[k] - v[k - 1]) / (t[k] - t[k - 1])
        };
        if hi.saturating_sub(lo) < 3 {
            out[k] = if fd.is_finite() { fd } else { 0.0 };
            continue;
        }
        let mut m = [[0.0f64; 3]; 3];
        let mut b = [0.0f64; 3];
        for j in lo..hi {
            let tau = t[j] - t[k];
            let z = [1.0, tau, tau * tau];
            for r in 0..3 {
                b[r] += z[r] * v[j];
                for c in 0..3 {
                    m[r][c] += z[r] * z[c];
                }
            }
        }
        let mm = nalgebra::Matrix3::from_fn(|r, c| m[r][c]);
        let slope = mm
            .try_inverse()
            .map(|inv| (inv * nalgebra::Vector3::new(b[0], b[1], b[2]))[1])
            .filter(|s| s.is_finite());
        out[k] = slope.unwrap_or(if fd.is_finite() { fd } else { 0.0 });
    }
    out
}

/// Battery power [W] the model needs to follow (v, v̇) on slope α (see the module docs; with
/// [`crate::model::PowerLosses`] the braking share φ(v) and the ohmic loss κ R² of their docs).
#[inline]
pub fn battery_power_for_motion(model: &Model, v: f64, vdot: f64, alpha: f64) -> f64 {
    if model.is_split_power() {
        let (p, n) = model.split_coefficients();
        let mut road = 0.0;
        let mut aux = 0.0;
        for (t, th) in model.terms.iter().zip(&model.theta) {
            match t {
                Term::InvV => aux = *th,
                t if t.is_input() => {}
                t => road += th * t.eval(0.0, v, alpha),
            }
        }
        let r = vdot - road;
        let losses = model.losses.unwrap_or_default();
        let w = v * r;
        let w = if w >= 0.0 {
            w
        } else {
            losses.regen_share(v) * w
        };
        let num = w - aux;
        let u = if num >= 0.0 { num / p } else { num / n };
        return model.battery_power(u, v) + losses.ohmic_loss(v, r);
    }
    model.battery_power(model.inverse(v, vdot, alpha), v)
}

/// The model's battery energy for a trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct EnergyPrediction {
    /// Predicted ∫ P dt [kWh].
    pub predicted_kwh: f64,
    /// Predicted energy drawn while P > 0 [kWh].
    pub traction_kwh: f64,
    /// Predicted energy returned while P < 0 [kWh] (≤ 0).
    pub regen_kwh: f64,
    /// Measured ∫ P dt [kWh] from the log's `power`, when it has one.
    pub measured_kwh: Option<f64>,
    /// Measured energy drawn while the measured P > 0 [kWh].
    pub measured_traction_kwh: Option<f64>,
    /// Measured energy returned while the measured P < 0 [kWh] (≤ 0).
    pub measured_regen_kwh: Option<f64>,
    /// 100 (predicted − measured)/|measured| [%], when measured and non-zero.
    pub error_percent: Option<f64>,
    /// Duration of the trace [s].
    pub duration: f64,
    /// Predicted battery power at every sample [W].
    pub power: Vec<f64>,
}

fn trapezoid(t: &[f64], y: &[f64]) -> f64 {
    t.windows(2)
        .zip(y.windows(2))
        .map(|(t, y)| 0.5 * (y[0] + y[1]) * (t[1] - t[0]))
        .sum()
}

fn check_trace(t: &[f64], v: &[f64], alpha: Option<&[f64]>) -> Result<()> {
    let n = t.len();
    if n < 3 {
        return Err(Error::TooFewRows {
            what: "speed trace".into(),
            rows: n,
            needed: 3,
        });
    }
    for (name, x) in [("v", v)].into_iter().chain(alpha.map(|a| ("alpha", a))) {
        if x.len() != n {
            return Err(Error::option(
                name,
                format!("has {} values but `t` has {n}", x.len()),
            ));
        }
    }
    for (name, x) in [("t", t), ("v", v)]
        .into_iter()
        .chain(alpha.map(|a| ("alpha", a)))
    {
        if let Some(k) = x.iter().position(|a| !a.is_finite()) {
            return Err(Error::NonFinite {
                row: k + 1,
                column: name.into(),
            });
        }
    }
    for k in 1..n {
        if t[k] <= t[k - 1] {
            return Err(Error::time_not_increasing(k, t));
        }
    }
    Ok(())
}

/// Battery energy of a time trace (t [s], v [m/s], α [rad] or flat) with v̇ from
/// [`smoothed_derivative`] over ±`derivative_window` s. `measured` power [W] (same length),
/// when given, fills `measuredKwh` and `errorPercent`.
///
/// Errors: see the module docs; `derivative_window` must be > 0.
pub fn trace_energy(
    model: &Model,
    t: &[f64],
    v: &[f64],
    alpha: Option<&[f64]>,
    measured: Option<&[f64]>,
    derivative_window: f64,
) -> Result<EnergyPrediction> {
    model.validate()?;
    check_trace(t, v, alpha)?;
    if !(derivative_window.is_finite() && derivative_window > 0.0) {
        return Err(Error::option(
            "derivativeWindow",
            format!("must be > 0 s, got {derivative_window}"),
        ));
    }
    if let Some(p) = measured {
        if p.len() != t.len() {
            return Err(Error::option("power", "length differs from the trace's"));
        }
        if let Some(k) = p.iter().position(|a| !a.is_finite()) {
            return Err(Error::NonFinite {
                row: k + 1,
                column: "power".into(),
            });
        }
    }
    let vdot = smoothed_derivative(t, v, derivative_window);
    let power: Vec<f64> = (0..t.len())
        .map(|k| {
            let a = alpha.map_or(0.0, |a| a[k]);
            battery_power_for_motion(model, v[k], vdot[k], a)
        })
        .collect();
    if let Some(k) = power.iter().position(|p| !p.is_finite()) {
        return Err(Error::InvalidModel {
            message: format!(
                "the model gives a non-finite battery power at sample {}",
                k + 1
            ),
        });
    }
    let pos: Vec<f64> = power.iter().map(|p| p.max(0.0)).collect();
    let neg: Vec<f64> = power.iter().map(|p| p.min(0.0)).collect();
    let predicted_kwh = trapezoid(t, &power) / J_PER_KWH;
    let measured_kwh = measured.map(|p| trapezoid(t, p) / J_PER_KWH);
    let part = |f: fn(f64) -> f64| {
        measured.map(|p| trapezoid(t, &p.iter().map(|&x| f(x)).collect::<Vec<_>>()) / J_PER_KWH)
    };
    let measured_traction_kwh = part(|x| x.max(0.0));
    let measured_regen_kwh = part(|x| x.min(0.0));
    let error_percent = measured_kwh
        .filter(|m| *m != 0.0)
        .map(|m| 100.0 * (predicted_kwh - m) / m.abs());
    Ok(EnergyPrediction {
        predicted_kwh,
        traction_kwh: trapezoid(t, &pos) / J_PER_KWH,
        regen_kwh: trapezoid(t, &neg) / J_PER_KWH,
        measured_kwh,
        measured_traction_kwh,
        measured_regen_kwh,
        error_percent,
        duration: t[t.len() - 1] - t[0],
        power,
    })
}

/// Battery energy the model predicts for a logged trip, driven by the log's measured speed and
/// slope (the energy-prediction metric of [`super::validate`]), compared with the log's
/// `power` when it has one.
pub fn log_energy(model: &Model, log: &Log, derivative_window: f64) -> Result<EnergyPrediction> {
    trace_energy(
        model,
        &log.t,
        &log.v,
        log.alpha.as_deref(),
        log.power.as_deref(),
        derivative_window,
    )
}

/// Battery energy [kWh] of a speed plan on fixed positions x_k [m] with speeds v_k [m/s] and
/// slopes α_k [rad] (the temporal-optimisation grid of paper section 6.3). Between points the
/// acceleration is constant (v² linear in x), so h_k = 2Δx/(v_k + v_{k+1}) and
/// v̇ = (v_{k+1}² − v_k²)/(2Δx); the battery power of each segment is evaluated at its mean speed
/// and mean slope, E = Σ h_k P_k.
///
/// Errors: fewer than 2 points, unequal lengths, non-finite values, non-increasing x, negative
/// speed, or a segment with v_k = v_{k+1} = 0 (infinite time) ([`Error::InvalidOption`]).
pub fn plan_energy(model: &Model, x: &[f64], v: &[f64], alpha: &[f64]) -> Result<f64> {
    model.validate()?;
    let n = x.len();
    if n < 2 {
        return Err(Error::TooFewRows {
            what: "plan".into(),
            rows: n,
            needed: 2,
        });
    }
    if v.len() != n || alpha.len() != n {
        return Err(Error::option("plan", "x, v and alpha need equal lengths"));
    }
    let mut e = 0.0;
    for k in 0..n - 1 {
        let dx = x[k + 1] - x[k];
        let vs = v[k] + v[k + 1];
        if !(dx.is_finite() && dx > 0.0) {
            return Err(Error::option(
                format!("plan.x[{}]", k + 1),
                "positions must be finite and increasing",
            ));
        }
        if !(v[k].is_finite() && v[k + 1].is_finite() && v[k] >= 0.0 && v[k + 1] >= 0.0) {
            return Err(Error::option(
                format!("plan.v[{k}]"),
                "speeds must be finite and ≥ 0",
            ));
        }
        if vs <= 0.0 {
            return Err(Error::option(
                format!("plan.v[{k}]"),
                "two consecutive zero speeds: the plan never leaves this point",
            ));
        }
        if !(alpha[k].is_finite() && alpha[k + 1].is_finite()) {
            return Err(Error::option(format!("plan.alpha[{k}]"), "must be finite"));
        }
        let h = 2.0 * dx / vs;
        let a = (v[k + 1] * v[k + 1] - v[k] * v[k]) / (2.0 * dx);
        let p = battery_power_for_motion(model, 0.5 * vs, a, 0.5 * (alpha[k] + alpha[k + 1]));
        e += h * p;
    }
    if !e.is_finite() {
        return Err(Error::InvalidModel {
            message: "the model gives a non-finite plan energy".into(),
        });
    }
    Ok(e / J_PER_KWH)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::InputKind;

    fn ev() -> Model {
        let mut m = Model::new(
            [&Term::EV[..], &[Term::One, Term::V2, Term::Alpha]].concat(),
            vec![
                0.9 / 1900.0,
                1.0 / (0.8 * 1900.0),
                -500.0 * 0.9 / 1900.0,
                -0.012 * 9.81,
                -0.4 / 1900.0,
                -9.81,
            ],
            InputKind::Power,
        )
        .unwrap();
        m.efficiency = crate::model::Efficiency::IDEAL;
        m
    }

    #[test]
    fn cruise_energy_is_road_load_over_efficiency_plus_aux() {
        let m = ev();
        let t: Vec<f64> = (0..=600).map(|k| k as f64).collect();
        let v = vec![20.0; t.len()];
        let e = trace_energy(&m, &t, &v, None, None, 1.0).unwrap();
        let p = (0.012 * 9.81 * 1900.0 + 0.4 * 400.0) * 20.0 / 0.9 + 500.0;
        assert!((e.predicted_kwh - p * 600.0 / J_PER_KWH).abs() < 1e-9);
        // At rest only the auxiliaries draw.
        let e0 = trace_energy(&m, &t, &vec![0.0; t.len()], None, None, 1.0).unwrap();
        assert!((e0.predicted_kwh - 500.0 * 600.0 / J_PER_KWH).abs() < 1e-9);
        // Above 1 m/s the multiplied-through inverse is the model's inverse.
        for &(v, a) in &[(5.0, 0.8), (12.0, -1.5), (30.0, 0.0)] {
            assert!(
                (battery_power_for_motion(&m, v, a, 0.01) - m.inverse(v, a, 0.01)).abs() < 1e-6
            );
        }
    }

    #[test]
    fn plan_energy_matches_a_constant_speed_trace_and_rejects_bad_plans() {
        let m = ev();
        let x: Vec<f64> = (0..=100).map(|k| k as f64 * 10.0).collect();
        let e = plan_energy(&m, &x, &vec![20.0; 101], &vec![0.0; 101]).unwrap();
        let p = (0.012 * 9.81 * 1900.0 + 0.4 * 400.0) * 20.0 / 0.9 + 500.0;
        assert!((e - p * 50.0 / J_PER_KWH).abs() < 1e-9);
        assert!(plan_energy(&m, &x, &vec![0.0; 101], &vec![0.0; 101]).is_err());
        assert!(plan_energy(&m, &x[..1], &[1.0], &[0.0]).is_err());
        assert!(plan_energy(&m, &x, &vec![f64::NAN; 101], &vec![0.0; 101]).is_err());
    }

    #[test]
    fn smoothed_derivative_is_exact_for_a_quadratic() {
        let t: Vec<f64> = (0..50)
            .map(|k| k as f64 * 0.5 + 0.01 * (k % 3) as f64)
            .collect();
        let v: Vec<f64> = t.iter().map(|&x| 1.0 + 0.3 * x + 0.02 * x * x).collect();
        let d = smoothed_derivative(&t, &v, 1.0);
        for k in 2..48 {
            assert!((d[k] - (0.3 + 0.04 * t[k])).abs() < 1e-9, "{k}");
        }
    }
}
