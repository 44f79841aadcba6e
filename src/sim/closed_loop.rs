//! The closed loop: feedforward + gain-scheduled LQ PI with anti-windup on a truth plant
//! (paper sections 5.2–5.4, evaluated as in section 7.1, figures optTra / optTra_noSlope).

use super::{PlantState, TruthPlant};
use crate::control::{feedforward, invert_input_lag, Controller, PiState, Reference};
use crate::data::Route;
use crate::error::finite_nonneg;
use crate::model::Model;
use crate::{Error, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use std::cell::Cell;

/// Speed [m/s] at or below which the vehicle counts as at rest for the stopping rule.
pub const REST_SPEED: f64 = 0.05;
/// Speed [m/s] above which the plant counts as diverged ([`TraceStatus::Diverged`]).
pub const DIVERGED_SPEED: f64 = 1e4;
/// Most control steps one simulation may take.
pub const MAX_STEPS: usize = 10_000_000;

/// Disturbances the controller does not know about.
///
/// Defaults: `massFactor` = 1 (plant mass unchanged), `payload` = 0 kg, `vehicleMass` none (the
/// plant's own), `extraMotorLag` = 0 s, `unknownSlope` = false.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct Disturbance {
    /// Factor on the plant's mass (> 0), e.g. 0.9 or 1.1 for ±10 % load.
    pub mass_factor: f64,
    /// Payload [kg] the plant carries on top (negative: unloaded); with `massFactor` both
    /// apply. A model plant's mass is `vehicleMass` or the one its θ implies
    /// ([`crate::model::Model::with_payload`]).
    pub payload: f64,
    /// The plant's mass [kg] for `payload` (default: the truck's or car's, or a model's
    /// implied mass).
    pub vehicle_mass: Option<f64>,
    /// Added to the plant's motor lag T_m [s] (≥ 0).
    pub extra_motor_lag: f64,
    /// The feedforward gets α = 0 (slope unknown to the controller) while the plant still
    /// feels the route's slope.
    pub unknown_slope: bool,
}

impl Default for Disturbance {
    fn default() -> Self {
        Disturbance {
            mass_factor: 1.0,
            payload: 0.0,
            vehicle_mass: None,
            extra_motor_lag: 0.0,
            unknown_slope: false,
        }
    }
}

/// Default RK4 steps per control step: 4, i.e. 25 ms at h = 0.1 s, 40 steps per time constant
/// of the truck's 1 s motor lag. Measured on case A (truck, lags 0.2, 1 and 10 s, 1 000 s of
/// tracking): realised energy, RMS error and distance agree with 100 sub-steps to 7e-9 relative
/// and 5e-7 m, the same as 10 sub-steps (1e-9 relative), while 1 sub-step departs by up to
/// 3e-6. Raise it for plants with time constants below ~0.2 s.
fn default_substeps() -> usize {
    4
}

/// A closed-loop simulation request (see [`simulate`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct SimRequest {
    /// The truth plant.
    pub plant: TruthPlant,
    /// The controller's (fitted) model, used for the feedforward π.
    pub model: Model,
    /// The controller (from [`crate::control::design_controller`]).
    pub controller: Controller,
    /// The reference to track.
    pub reference: Reference,
    /// Route giving the plant's slope α(x) and the speed limits; flat and unlimited when `None`.
    #[serde(default)]
    pub route: Option<Route>,
    /// Control step [s]; default (`None`) the controller's h.
    #[serde(default)]
    pub dt: Option<f64>,
    /// RK4 steps per control step (1 … 1000), default 4 (see `default_substeps`).
    #[serde(default = "default_substeps")]
    pub substeps: usize,
    /// Standard deviation σ [m/s] of white Gaussian speed-measurement noise, default 0.
    #[serde(default)]
    pub noise_speed: f64,
    /// Seed of the noise generator, default 0.
    #[serde(default)]
    pub seed: u64,
    /// Unmodelled disturbances, default none.
    #[serde(default)]
    pub disturbance: Disturbance,
}

impl SimRequest {
    /// A request with the defaults: route none, dt = h, 4 substeps, no noise, seed 0,
    /// no disturbance.
    pub fn new(
        plant: TruthPlant,
        model: Model,
        controller: Controller,
        reference: Reference,
    ) -> Self {
        SimRequest {
            plant,
            model,
            controller,
            reference,
            route: None,
            dt: None,
            substeps: default_substeps(),
            noise_speed: 0.0,
            seed: 0,
            disturbance: Disturbance::default(),
        }
    }
}

/// Summary numbers of a [`Trace`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Metrics {
    /// Battery energy [J] (negative parts regenerated), = last `energy` sample.
    pub energy: f64,
    /// Time of the last sample minus the first [s].
    pub final_time: f64,
    /// Distance covered [m].
    pub distance: f64,
    /// RMS of v − v^r over all samples [m/s].
    pub rms_error: f64,
    /// Largest |v − v^r| [m/s].
    pub max_error: f64,
    /// Largest v − v_lim(x), 0 if the limit was never exceeded or there is no route [m/s].
    pub max_limit_excess: f64,
    /// ‖Δu‖₂ / ‖u^s‖₂ with Δu = u^s − u^r (share of the applied input due to feedback).
    pub feedback_share: f64,
    /// Fraction of control steps with an active saturation (u ≠ u^s).
    pub saturated_fraction: f64,
}

/// The simulated closed loop, one sample per control step.
///
/// Sample k holds the state at t_k and the input applied over [t_k, t_k + dt).
/// `status`: see [`TraceStatus`].
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Trace {
    /// Time [s].
    pub t: Vec<f64>,
    /// Position [m].
    pub x: Vec<f64>,
    /// Speed [m/s] (true, not the noisy measurement).
    pub v: Vec<f64>,
    /// Reference speed v^r [m/s].
    pub v_ref: Vec<f64>,
    /// Applied (saturated) input u^s.
    pub u: Vec<f64>,
    /// Feedforward u^r (clamped to the input limits).
    pub u_ref: Vec<f64>,
    /// Applied feedback Δu = u^s − u^r.
    pub du: Vec<f64>,
    /// Unsaturated controller output u = u^r + Δu_PI.
    pub u_unsat: Vec<f64>,
    /// Battery power [W] at t_k of the input the motor delivers (u_m after the lag):
    /// [`TruthPlant::battery_power`] (a physical plant: η(P)·P with the plant's efficiency;
    /// a model plant: the model's energy model).
    pub power: Vec<f64>,
    /// Cumulative battery energy [J] up to t_k (trapezoid rule over each control step).
    pub energy: Vec<f64>,
    /// v − v_lim(x) [m/s] (0 without a route).
    pub limit_excess: Vec<f64>,
    /// Summary.
    pub metrics: Metrics,
    /// How the run ended.
    pub status: TraceStatus,
}

/// How a closed-loop run ended, serialised `"completed"`, `"timeLimit"` or `"diverged"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum TraceStatus {
    /// The stopping rule was met.
    Completed,
    /// Stopped at 1.5 × the reference duration before the rule was met.
    #[default]
    TimeLimit,
    /// The state became non-finite or faster than [`DIVERGED_SPEED`], or the input overflowed;
    /// the trace ends at the last sample before that, every value in it is finite, and a
    /// metric that overflowed is reported as `f64::MAX`.
    Diverged,
}

/// Route lookups with a cached segment (positions along a simulation move forward, so each
/// lookup is O(1) amortised). Same semantics as [`Route::slope_at`] / [`Route::limit_at`].
struct RouteCursor<'a> {
    r: &'a Route,
    seg: Cell<usize>,
    /// dα/dx of each segment (α_{i+1} − α_i)/(x_{i+1} − x_i), so a lookup multiplies.
    gradient: Vec<f64>,
}

impl<'a> RouteCursor<'a> {
    fn new(r: &'a Route) -> RouteCursor<'a> {
        let gradient =
            r.x.windows(2)
                .zip(r.slope.windows(2))
                .map(|(x, a)| (a[1] - a[0]) / (x[1] - x[0]))
                .collect();
        RouteCursor {
            r,
            seg: Cell::new(0),
            gradient,
        }
    }
}

impl RouteCursor<'_> {
    #[inline]
    fn segment(&self, p: f64) -> usize {
        let x = &self.r.x;
        let mut i = self.seg.get();
        if x[i] > p {
            i = x.partition_point(|&xi| xi <= p).saturating_sub(1);
        }
        while i + 1 < x.len() && x[i + 1] <= p {
            i += 1;
        }
        self.seg.set(i);
        i
    }

    #[inline]
    fn slope(&self, p: f64) -> f64 {
        let i = self.segment(p);
        let r = self.r;
        if i + 1 >= r.x.len() || p <= r.x[0] {
            return r.slope[i];
        }
        r.slope[i] + self.gradient[i] * (p - r.x[i])
    }

    #[inline]
    fn limit(&self, p: f64) -> f64 {
        self.r.speed_limit[self.segment(p)]
    }
}

/// Simulates the closed loop of paper sections 5.2–5.4 on a truth plant.
///
/// Every control step k (t_k = t_0 + k·dt):
///
/// ```text
/// v^r, α^r     = reference at t_k (linear interpolation; held after its end)
/// v̇^r          = (v^r(t_k + dt) − v^r(t_k)) / dt                    (forward Euler, section 5.2)
/// u^r          = clamp(π(v^r, v̇^r, α_ff, θ̂))                        (eq. uref; α_ff = α^r, or 0
///                                                                     when useSlope is off or
///                                                                     the slope is unknown)
///                (if the model has an `inputLag` T: u^r = clamp(invert_input_lag(π_k, π_{k+1}, T, dt)),
///                 see [`invert_input_lag`]; the paper's fitted model has none)
/// e            = v^r − (v + n),  n ~ N(0, σ²)                        (measured speed)
/// K_P, K_I     = schedule at v^r                                     (section 5.3)
/// u^s          = PI with anti-windup (section 5.4, [`PiState`])
/// ```
///
/// then the plant is integrated over dt with u^s held, in `substeps` RK4 steps
/// ([`TruthPlant::advance`]), on the route's slope α(x) (flat without a route) and with the
/// disturbances applied (mass × massFactor, T_m + extraMotorLag). The plant starts at
/// x = x^r_0, v = v^r_0 with its motor already delivering the first feedforward.
///
/// **Stopping rule**: stop at the first t_k ≥ t_end (end of the reference) at which the
/// vehicle is at rest (v ≤ [`REST_SPEED`]) or has covered the reference distance
/// (x ≥ x^r_end); in any case at t_k ≥ t_0 + 1.5·(t_end − t_0) ([`TraceStatus::TimeLimit`]).
///
/// Errors (bad input, never a panic): invalid reference, model, controller, plant parameters
/// or route; dt ≤ 0 or non-finite; substeps outside 1 … 1000; σ < 0; massFactor ≤ 0;
/// extraMotorLag < 0; more than [`MAX_STEPS`] steps.
pub fn simulate(req: &SimRequest) -> Result<Trace> {
    req.reference.validate()?;
    req.model.validate()?;
    req.controller.validate()?;
    req.plant.validate()?;
    if let Some(r) = &req.route {
        r.validate()?;
    }
    let dt = req.dt.unwrap_or(req.controller.h);
    finite_nonneg("dt", dt, false)?;
    if !(1..=1000).contains(&req.substeps) {
        return Err(Error::option(
            "substeps",
            format!("must be 1 … 1000, got {}", req.substeps),
        ));
    }
    finite_nonneg("noiseSpeed", req.noise_speed, true)?;
    let d = req.disturbance;
    finite_nonneg("disturbance.massFactor", d.mass_factor, false)?;
    finite_nonneg("disturbance.extraMotorLag", d.extra_motor_lag, true)?;

    let rf = &req.reference;
    let t0 = rf.t[0];
    let t_end = rf.t[rf.len() - 1];
    let x_end = rf.x[rf.len() - 1];
    let t_cap = t0 + 1.5 * (t_end - t0);
    let n_max = ((t_cap - t0) / dt).ceil() + 2.0;
    if n_max.is_nan() || n_max > MAX_STEPS as f64 {
        return Err(Error::option(
            "dt",
            format!("{dt} s needs {n_max:.0} steps for this reference, more than {MAX_STEPS}"),
        ));
    }
    let n_max = n_max as usize;

    let load = if d.payload != 0.0 || d.vehicle_mass.is_some() {
        req.plant.payload_factor(d.payload, d.vehicle_mass)?
    } else {
        1.0
    };
    let plant = req.plant.disturbed(d.mass_factor * load, d.extra_motor_lag);
    let lagged = plant.motor_lag() > 0.0;
    // A vehicle at rest on its brakes regenerates nothing: with power input the plant's force
    // cap u/max(v, 1 m/s) would otherwise credit η·u of "regeneration" while standing still.
    let batt = |u: f64, v: f64, alpha: f64| {
        let p = plant.battery_power(u, v, alpha, plant.accel(u, v, alpha));
        if p < 0.0 && v <= REST_SPEED {
            return 0.0;
        }
        p
    };
    let cursor = req.route.as_ref().map(RouteCursor::new);
    let slope = |p: f64| cursor.as_ref().map_or(0.0, |c| c.slope(p));
    let ctl = &req.controller;
    let (u_min, u_max) = ctl.limits();
    let use_slope = ctl.use_slope && !d.unknown_slope;
    let noise = Normal::new(0.0, req.noise_speed)
        .map_err(|e| Error::option("noiseSpeed", e.to_string()))?;
    let mut rng = ChaCha12Rng::seed_from_u64(req.seed);

    let cap = n_max.min(1 << 20);
    let mut tr = Trace {
        t: Vec::with_capacity(cap),
        x: Vec::with_capacity(cap),
        v: Vec::with_capacity(cap),
        v_ref: Vec::with_capacity(cap),
        u: Vec::with_capacity(cap),
        u_ref: Vec::with_capacity(cap),
        du: Vec::with_capacity(cap),
        u_unsat: Vec::with_capacity(cap),
        power: Vec::with_capacity(cap),
        energy: Vec::with_capacity(cap),
        limit_excess: Vec::with_capacity(cap),
        ..Default::default()
    };

    let mut rc = 0usize;
    let r0 = rf.sample(t0, &mut rc);
    let mut state = PlantState {
        x: r0.x,
        v: r0.v,
        um: 0.0,
    };
    {
        let mut c = 0usize;
        let v1 = rf.sample(t0 + dt, &mut c).v;
        state.um = feedforward(
            &req.model,
            r0.v,
            (v1 - r0.v) / dt,
            r0.alpha,
            use_slope,
            u_min,
            u_max,
        );
    }
    let mut pi = PiState::default();
    let mut energy = 0.0;
    let mut status = TraceStatus::TimeLimit;
    let (mut sum_e2, mut max_e, mut max_exc) = (0.0f64, 0.0f64, 0.0f64);
    let (mut sum_du2, mut sum_u2, mut n_sat) = (0.0f64, 0.0f64, 0usize);
    let mut next_cursor = 0usize;
    let mut next2_cursor = 0usize;
    let model_lag = req.model.input_lag.filter(|&l| l > 0.0);
    for k in 0..n_max {
        let t = t0 + k as f64 * dt;
        let r = rf.sample(t, &mut rc);
        let r_next = rf.sample(t + dt, &mut next_cursor);
        let vdot = (r_next.v - r.v) / dt;
        let u_ref = match model_lag {
            None => feedforward(&req.model, r.v, vdot, r.alpha, use_slope, u_min, u_max),
            Some(lag) => {
                let big = f64::INFINITY;
                let um0 = feedforward(&req.model, r.v, vdot, r.alpha, use_slope, -big, big);
                let v2 = rf.sample(t + 2.0 * dt, &mut next2_cursor).v;
                let vdot1 = (v2 - r_next.v) / dt;
                let um1 = feedforward(
                    &req.model,
                    r_next.v,
                    vdot1,
                    r_next.alpha,
                    use_slope,
                    -big,
                    big,
                );
                invert_input_lag(um0, um1, lag, dt).clamp(u_min, u_max)
            }
        };
        let meas = if req.noise_speed > 0.0 {
            state.v + noise.sample(&mut rng)
        } else {
            state.v
        };
        let e = r.v - meas;
        let (kp, ki) = ctl.gains_at(r.v);
        let out = pi.step(e, kp, ki, u_ref, u_min, u_max, ctl.anti_windup);
        let du = out.u_sat - u_ref;
        let delivered0 = if lagged { state.um } else { out.u_sat };
        let p0 = batt(delivered0, state.v, slope(state.x));
        let excess = cursor.as_ref().map_or(0.0, |c| state.v - c.limit(state.x));
        let err = state.v - r.v;
        if !(out.u_unsat.is_finite() && du.is_finite() && p0.is_finite() && excess.is_finite()) {
            // Only reachable with absurd models (e.g. a tiny input gain without input limits).
            status = TraceStatus::Diverged;
            break;
        }
        tr.t.push(t);
        tr.x.push(state.x);
        tr.v.push(state.v);
        tr.v_ref.push(r.v);
        tr.u.push(out.u_sat);
        tr.u_ref.push(u_ref);
        tr.du.push(du);
        tr.u_unsat.push(out.u_unsat);
        tr.power.push(p0);
        tr.energy.push(energy);
        tr.limit_excess.push(excess);
        sum_e2 += err * err;
        max_e = max_e.max(err.abs());
        max_exc = max_exc.max(excess);
        let done = (t >= t_end - 1e-9 * dt && (state.v <= REST_SPEED || state.x >= x_end))
            || t >= t_cap - 1e-9 * dt;
        if done {
            if t < t_cap - 1e-9 * dt || state.v <= REST_SPEED || state.x >= x_end {
                status = TraceStatus::Completed;
            }
            break;
        }
        // Only intervals that are actually applied count towards the input norms.
        sum_du2 += du * du;
        sum_u2 += out.u_sat * out.u_sat;
        if out.u_sat != out.u_unsat {
            n_sat += 1;
        }
        let next = plant.advance(&state, out.u_sat, dt, req.substeps, &slope);
        if !(next.x.is_finite() && next.v.abs() < DIVERGED_SPEED && next.um.is_finite()) {
            status = TraceStatus::Diverged;
            break;
        }
        let delivered1 = if lagged { next.um } else { out.u_sat };
        energy += 0.5 * (p0 + batt(delivered1, next.v, slope(next.x))) * dt;
        state = next;
    }
    let n = tr.t.len();
    let steps = n.saturating_sub(1).max(1);
    tr.metrics = Metrics {
        energy,
        final_time: tr.t.last().map_or(0.0, |&t| t - t0),
        distance: tr.x.last().map_or(0.0, |&x| x - r0.x),
        rms_error: (sum_e2 / n.max(1) as f64).sqrt(),
        max_error: max_e,
        max_limit_excess: max_exc,
        feedback_share: if sum_u2 > 0.0 {
            (sum_du2 / sum_u2).sqrt()
        } else {
            0.0
        },
        saturated_fraction: n_sat as f64 / steps as f64,
    };
    // Overflow guard for absurd but finite inputs (e.g. an unlimited controller on a model with
    // a tiny input gain): never hand out NaN or ∞.
    let m = &mut tr.metrics;
    let mut overflow = false;
    for x in [
        &mut m.energy,
        &mut m.rms_error,
        &mut m.max_error,
        &mut m.max_limit_excess,
        &mut m.feedback_share,
    ] {
        if !x.is_finite() {
            *x = f64::MAX;
            overflow = true;
        }
    }
    tr.status = if overflow {
        TraceStatus::Diverged
    } else {
        status
    };
    Ok(tr)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn route_cursor_agrees_with_the_route_lookups_moving_forward_and_back() {
        let route = crate::presets::case_a_route();
        let c = RouteCursor::new(&route);
        let length = route.length();
        // Forward in small steps (the simulation's pattern), then jumps back and beyond.
        let mut positions: Vec<f64> = (0..40_000).map(|i| i as f64 * 0.537).collect();
        positions.extend([
            -5.0,
            0.0,
            1000.0,
            999.999,
            15_000.2,
            3.0,
            length,
            length + 10.0,
        ]);
        for p in positions {
            let (want, got) = (route.slope_at(p), c.slope(p));
            assert!(
                (got - want).abs() <= 1e-15 * want.abs().max(1e-3),
                "slope at {p}: {got} vs {want}"
            );
            assert_eq!(c.limit(p), route.limit_at(p), "limit at {p}");
        }
    }
}
