//! Gain-scheduled LQ PI design (paper section 5.3).

use super::dare::dlqr;
use super::ControllerOptions;
use crate::error::finite_nonneg;
use crate::model::Model;
use crate::{Error, Result};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// A closed-loop pole (complex number re + i·im) of the discrete LQ loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Pole {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// The LQ design at one reference speed v^r of the schedule.
///
/// Linearisation (paper section 5.3) at v^r and the steady-state feedforward
/// u^r = π(v^r, 0, 0, θ̂): Δv̇ = a Δv + b Δu with a = ∂v̇/∂v ([`Model::accel_dv`]) and
/// b = ∂v̇/∂u ([`Model::input_gain`]). Zero-order hold at h: Φ = e^{a h},
/// Γ = b (e^{a h} − 1)/a (→ b h as a → 0). (The paper writes α(v^r) = e^{−a h} with the
/// opposite sign of a.) With the integral state Δv_{I,k+1} = Δv_{I,k} + Δv_k,
///
/// ```text
/// x_{k+1} = [Φ 0; 1 1] x_k + [Γ; 0] Δu_k,   x = [Δv, Δv_I]ᵀ
/// V = Σ Δv² + ρ_I Δv_I² + ρ_u Δu²,          Δu = −K_P Δv − K_I Δv_I
/// ```
///
/// solved by the DARE ([`super::dlqr`]). T_I = K_P/K_I is in samples (eq. PI uses the
/// shift operator q); `tiSeconds` = T_I·h.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct GainPoint {
    /// Reference speed v^r [m/s].
    pub speed: f64,
    /// Feedforward at steady state u^r = π(v^r, 0, 0) (unit of u).
    pub u_ref: f64,
    /// a = ∂v̇/∂v [1/s].
    pub a: f64,
    /// b = ∂v̇/∂u [m/s² per unit of u].
    pub b: f64,
    /// Φ = e^{a h}.
    pub phi: f64,
    /// Γ = b (e^{a h} − 1)/a.
    pub gamma: f64,
    /// LQ weight on Δu² actually used: ρ_u = rhoU · b².
    pub rho_u: f64,
    /// Proportional gain K_P [unit of u per m/s].
    pub kp: f64,
    /// Integral gain K_I [unit of u per (m/s · sample)].
    pub ki: f64,
    /// Integral time T_I = K_P/K_I [samples] (0 when K_I = 0: no integral action).
    pub ti: f64,
    /// Integral time T_I·h [s].
    pub ti_seconds: f64,
    /// Eigenvalues of the closed loop A − BK.
    pub poles: Vec<Pole>,
    /// Spectral radius of A − BK (< 1: Schur stable).
    pub closed_loop_radius: f64,
    /// Relative DARE residual (see [`super::DareReport::residual`]; `f64::MAX` when the DARE
    /// failed, so that the value stays finite in JSON).
    pub dare_residual: f64,
    /// Whether the DARE solution passed every check.
    pub ok: bool,
    /// Why not (empty when ok).
    pub message: String,
}

/// A gain-scheduled LQ PI controller with feedforward and anti-windup (paper sections 5.2–5.4).
///
/// Gains at an arbitrary v^r are interpolated linearly in v^r between the grid points
/// ([`Controller::gains_at`]) and held constant outside the grid. `status` is
/// [`ControllerStatus::Ok`] when the DARE succeeded at every grid point, else
/// [`ControllerStatus::DareFailed`] (those points then carry zero gains, i.e. feedforward only
/// there, and `message` says where and why).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Controller {
    /// Sampling interval h [s].
    pub h: f64,
    /// The design at each grid speed, in increasing speed.
    pub points: Vec<GainPoint>,
    /// ρ_I used.
    pub rho_i: f64,
    /// rhoU used (weight on (bΔu)² [s²]).
    pub rho_u: f64,
    /// u_min (`None`: unbounded).
    pub input_min: Option<f64>,
    /// u_max (`None`: unbounded).
    pub input_max: Option<f64>,
    /// Anti-windup on.
    pub anti_windup: bool,
    /// Slope used in the feedforward.
    pub use_slope: bool,
    /// Largest closed-loop spectral radius over the grid.
    pub max_closed_loop_radius: f64,
    /// Largest relative DARE residual over the grid.
    pub max_dare_residual: f64,
    /// Whether the design succeeded at every grid point.
    pub status: ControllerStatus,
    /// Details when not ok.
    pub message: String,
}

/// Outcome of a controller design, serialised `"ok"` or `"dareFailed"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum ControllerStatus {
    /// The DARE succeeded at every grid point.
    Ok,
    /// The DARE failed at some grid points (zero gains there).
    DareFailed,
}

fn eig2(m: &DMatrix<f64>) -> [Pole; 2] {
    let tr = m[(0, 0)] + m[(1, 1)];
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    let disc = 0.25 * tr * tr - det;
    if disc >= 0.0 {
        let s = disc.sqrt();
        [
            Pole {
                re: 0.5 * tr + s,
                im: 0.0,
            },
            Pole {
                re: 0.5 * tr - s,
                im: 0.0,
            },
        ]
    } else {
        let s = (-disc).sqrt();
        [
            Pole {
                re: 0.5 * tr,
                im: s,
            },
            Pole {
                re: 0.5 * tr,
                im: -s,
            },
        ]
    }
}

/// The ZOH discretisation (Φ, Γ) of Δv̇ = aΔv + bΔu at step h (Γ → b h as a → 0).
pub fn zoh(a: f64, b: f64, h: f64) -> (f64, f64) {
    let ah = a * h;
    let gamma = if ah.abs() < 1e-12 {
        b * h
    } else {
        b * h * libm::expm1(ah) / ah
    };
    (libm::exp(ah), gamma)
}

/// LQ PI design at one speed (see [`GainPoint`]).
pub fn design_point(model: &Model, speed: f64, h: f64, rho_i: f64, rho_u: f64) -> GainPoint {
    let u_ref = model.inverse(speed, 0.0, 0.0);
    let a = model.accel_dv(u_ref, speed, 0.0);
    let b = model.input_gain(speed);
    let (phi, gamma) = zoh(a, b, h);
    let r = rho_u * b * b;
    let am = DMatrix::from_row_slice(2, 2, &[phi, 0.0, 1.0, 1.0]);
    let bm = DMatrix::from_row_slice(2, 1, &[gamma, 0.0]);
    let q = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, rho_i]);
    let rm = DMatrix::from_element(1, 1, r);
    // a non-finite linearisation (A, B from the model) fails this point like a DARE failure
    let (kp, ki, residual, ok, message) = match dlqr(&am, &bm, &q, &rm) {
        Ok(rep) if rep.ok() => (
            rep.k[(0, 0)],
            rep.k[(0, 1)],
            rep.residual,
            true,
            rep.message,
        ),
        Ok(rep) => (0.0, 0.0, rep.residual, false, rep.message),
        Err(e) => (0.0, 0.0, f64::INFINITY, false, e.to_string()),
    };
    let ti = if ki != 0.0 { kp / ki } else { 0.0 };
    let cl = &am - &bm * DMatrix::from_row_slice(1, 2, &[kp, ki]);
    let poles = eig2(&cl).to_vec();
    let radius = poles
        .iter()
        .map(|p| libm::hypot(p.re, p.im))
        .fold(0.0, f64::max);
    GainPoint {
        speed,
        u_ref,
        a,
        b,
        phi,
        gamma,
        rho_u: r,
        kp,
        ki,
        ti,
        ti_seconds: ti * h,
        poles,
        closed_loop_radius: radius,
        dare_residual: if residual.is_finite() {
            residual
        } else {
            f64::MAX
        },
        ok,
        message,
    }
}

fn check_limits(min: Option<f64>, max: Option<f64>) -> Result<()> {
    for (f, v) in [("inputMin", min), ("inputMax", max)] {
        if let Some(v) = v {
            if !v.is_finite() {
                return Err(Error::option(f, format!("must be finite, got {v}")));
            }
        }
    }
    if let (Some(a), Some(b)) = (min, max) {
        if a >= b {
            return Err(Error::option(
                "inputMax",
                format!("must exceed inputMin ({a}), got {b}"),
            ));
        }
    }
    Ok(())
}

/// Designs the gain-scheduled LQ PI controller for `model` (paper section 5.3) on the speed
/// grid of `opts`; see [`GainPoint`] for the maths and [`ControllerOptions`] for the defaults.
///
/// The model's `inputLag` is ignored, as in the paper (the fitted model neglects the motor lag;
/// robustness to it is shown in simulation). Errors: an invalid model, h ≤ 0, negative or
/// non-finite weights, a bad grid or input limits ([`Error::InvalidOption`] naming the field).
/// A DARE failure is not an error: it is reported in `status`.
pub fn design_controller(model: &Model, opts: &ControllerOptions) -> Result<Controller> {
    model.validate()?;
    finite_nonneg("h", opts.h, false)?;
    finite_nonneg("rhoI", opts.rho_i, false)?;
    finite_nonneg("rhoU", opts.rho_u, false)?;
    check_limits(opts.input_min, opts.input_max)?;
    let grid: Vec<f64> = match &opts.grid {
        Some(g) => {
            if g.is_empty() || g.len() > 1000 {
                return Err(Error::option(
                    "grid",
                    format!("needs 1 … 1000 speeds, got {}", g.len()),
                ));
            }
            for (i, &v) in g.iter().enumerate() {
                if !v.is_finite() || v < 0.0 {
                    return Err(Error::option(
                        "grid",
                        format!("speed {i} is {v}: must be finite and ≥ 0 m/s"),
                    ));
                }
                if i > 0 && v <= g[i - 1] {
                    return Err(Error::option(
                        "grid",
                        format!("speeds must increase: {v} after {}", g[i - 1]),
                    ));
                }
            }
            g.clone()
        }
        None => {
            finite_nonneg("speedMin", opts.speed_min, true)?;
            finite_nonneg("speedMax", opts.speed_max, false)?;
            if opts.speed_max <= opts.speed_min {
                return Err(Error::option(
                    "speedMax",
                    format!("must exceed speedMin ({})", opts.speed_min),
                ));
            }
            if !(2..=1000).contains(&opts.grid_points) {
                return Err(Error::option(
                    "gridPoints",
                    format!("must be 2 … 1000, got {}", opts.grid_points),
                ));
            }
            let n = opts.grid_points;
            (0..n)
                .map(|i| {
                    opts.speed_min + (opts.speed_max - opts.speed_min) * i as f64 / (n - 1) as f64
                })
                .collect()
        }
    };
    let points: Vec<GainPoint> = grid
        .iter()
        .map(|&v| design_point(model, v, opts.h, opts.rho_i, opts.rho_u))
        .collect();
    let failed: Vec<String> = points
        .iter()
        .filter(|p| !p.ok)
        .map(|p| format!("v = {} m/s: {}", p.speed, p.message))
        .collect();
    Ok(Controller {
        h: opts.h,
        max_closed_loop_radius: points
            .iter()
            .map(|p| p.closed_loop_radius)
            .fold(0.0, f64::max),
        max_dare_residual: points.iter().map(|p| p.dare_residual).fold(0.0, f64::max),
        points,
        rho_i: opts.rho_i,
        rho_u: opts.rho_u,
        input_min: opts.input_min,
        input_max: opts.input_max,
        anti_windup: opts.anti_windup,
        use_slope: opts.use_slope,
        status: if failed.is_empty() {
            ControllerStatus::Ok
        } else {
            ControllerStatus::DareFailed
        },
        message: failed.join("; "),
    })
}

impl Controller {
    /// (K_P, K_I) at reference speed v: linear interpolation between grid points, constant
    /// outside the grid (paper section 5.3, "linear interpolation between the achieved gain
    /// vectors"). Returns (0, 0) for a controller without points.
    #[inline]
    pub fn gains_at(&self, v: f64) -> (f64, f64) {
        let p = &self.points;
        match p.len() {
            0 => (0.0, 0.0),
            1 => (p[0].kp, p[0].ki),
            n => {
                if v.is_nan() || v <= p[0].speed {
                    return (p[0].kp, p[0].ki);
                }
                if v >= p[n - 1].speed {
                    return (p[n - 1].kp, p[n - 1].ki);
                }
                let j = p.partition_point(|q| q.speed <= v).clamp(1, n - 1);
                let (a, b) = (&p[j - 1], &p[j]);
                let w = (v - a.speed) / (b.speed - a.speed);
                (a.kp + w * (b.kp - a.kp), a.ki + w * (b.ki - a.ki))
            }
        }
    }

    /// Input limits as (u_min, u_max), ±∞ when unbounded.
    pub fn limits(&self) -> (f64, f64) {
        (
            self.input_min.unwrap_or(f64::NEG_INFINITY),
            self.input_max.unwrap_or(f64::INFINITY),
        )
    }

    /// Checks a controller that came from outside (e.g. JS): h > 0, at least one point, speeds
    /// strictly increasing, finite gains, valid limits.
    pub fn validate(&self) -> Result<()> {
        finite_nonneg("controller.h", self.h, false)?;
        check_limits(self.input_min, self.input_max)?;
        if self.points.is_empty() {
            return Err(Error::option(
                "controller.points",
                "needs at least one gain point",
            ));
        }
        for (i, p) in self.points.iter().enumerate() {
            if !(p.speed.is_finite() && p.kp.is_finite() && p.ki.is_finite()) {
                return Err(Error::option(
                    "controller.points",
                    format!("point {i}: speed, kp and ki must be finite"),
                ));
            }
            if i > 0 && p.speed <= self.points[i - 1].speed {
                return Err(Error::option(
                    "controller.points",
                    format!("point {i}: speeds must increase"),
                ));
            }
        }
        Ok(())
    }
}
