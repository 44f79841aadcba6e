//! The spatial formulation's per-segment relations and their exact derivatives.
//!
//! Per node j the kinetic energy per mass E_j = w_j²/2 [m²/s²] (w_j the node speed); per
//! segment k (length Δx_k, slope α_k at its midpoint) constant acceleration and its duration
//!
//! ```text
//! a_k = (E_{k+1} − E_k)/Δx_k,        τ_k = 2Δx_k / (w_k + w_{k+1}),   w = √(2E)
//! ```
//!
//! and the **input work per mass** N_k [m²/s²], the integral over the segment of the input's
//! share of the acceleration times the distance (the resistance taken at the segment's node
//! mean: v² as (E_k + E_{k+1}), v as (w_k + w_{k+1})/2, as in [`crate::plan::reference`]):
//!
//! ```text
//! N_k = (E_{k+1} − E_k) − Δx_k (θ_1 + θ_α α_k + θ_α² α_k²) − Δx_k θ_v² (E_k + E_{k+1})
//!       − Δx_k θ_v (w_k + w_{k+1})/2 − θ_aux τ_k
//! ```
//!
//! (θ_aux the coefficient of `1/v`: its acceleration θ_aux/v integrates over x to θ_aux τ_k).
//! N_k is affine in E without `v` and `1/v` terms, concave with a drag-like `v` term
//! (θ_v < 0), convex with an auxiliary-power `1/v` term (θ_aux < 0); τ_k is convex and
//! decreasing in each E. Every model input maps N_k linearly to input energy: a force gives
//! the wheel work m N_k = N_k/θ_u (a torque N_k/(θ_u R)), a power input ∫u dt = N_k/θ_P, the
//! split power input of the EV preset N_k/θ⁺ in traction and N_k/θ⁻ in regeneration.
//!
//! Derivatives with respect to (E_k, E_{k+1}) are exact: w' = 1/w, w'' = −1/w³,
//! ∂τ/∂E_i = −2Δx/(S² w_i), ∂²τ/∂E_i² = 2Δx (2/(S³w_i²) + 1/(S²w_i³)),
//! ∂²τ/∂E_k∂E_{k+1} = 4Δx/(S³ w_k w_{k+1}) with S = w_k + w_{k+1}. A node at rest (w = 0) has
//! an infinite derivative; such nodes are always fixed (route ends, stops), and their entries
//! are returned as 0.

use crate::model::{InputKind, Model, Term};
use crate::{Error, Result};

/// A scalar function of (E_k, E_{k+1}) with its gradient and Hessian.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Pair {
    /// Value.
    pub v: f64,
    /// ∂/∂E_k.
    pub d0: f64,
    /// ∂/∂E_{k+1}.
    pub d1: f64,
    /// ∂²/∂E_k².
    pub h00: f64,
    /// ∂²/∂E_k∂E_{k+1}.
    pub h01: f64,
    /// ∂²/∂E_{k+1}².
    pub h11: f64,
}

/// Node speed w = √(2E) (E clipped at 0).
#[inline]
pub(crate) fn speed(e: f64) -> f64 {
    (2.0 * if e > 0.0 { e } else { 0.0 }).sqrt()
}

/// The speeds of a segment's two nodes: w = √(2E) and 1/w (0 at rest), computed once per node
/// and shared by the two segments that meet there.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Ends {
    /// E_k.
    pub e0: f64,
    /// E_{k+1}.
    pub e1: f64,
    /// w_k.
    pub w0: f64,
    /// w_{k+1}.
    pub w1: f64,
    /// 1/w_k (0 at rest).
    pub i0: f64,
    /// 1/w_{k+1} (0 at rest).
    pub i1: f64,
}

/// w = √(2E) and 1/w (0 at rest) of a node energy.
#[inline]
pub(crate) fn speed_inv(e: f64) -> (f64, f64) {
    let w = speed(e);
    (w, if w > 0.0 { 1.0 / w } else { 0.0 })
}

impl Ends {
    /// The ends of a segment from its node energies.
    #[inline]
    pub fn of(e0: f64, e1: f64) -> Ends {
        Ends::with_speeds(e0, e1, speed_inv(e0), speed_inv(e1))
    }

    /// The ends from their node energies and the speeds and reciprocals (w, 1/w) already
    /// computed for them ([`speed_inv`]).
    #[inline]
    pub fn with_speeds(e0: f64, e1: f64, (w0, i0): (f64, f64), (w1, i1): (f64, f64)) -> Ends {
        Ends {
            e0,
            e1,
            w0,
            w1,
            i0,
            i1,
        }
    }
}

/// τ = 2Δx/(w_0 + w_1) with its derivatives (see the module doc). `f64::INFINITY` when both
/// nodes are at rest.
#[inline]
pub(crate) fn duration(dx: f64, e0: f64, e1: f64) -> Pair {
    duration_at(dx, &Ends::of(e0, e1))
}

/// [`duration`] from the node speeds (one division: 1/S).
#[inline]
pub(crate) fn duration_at(dx: f64, n: &Ends) -> Pair {
    let s = n.w0 + n.w1;
    if s <= 0.0 {
        return Pair {
            v: f64::INFINITY,
            ..Pair::default()
        };
    }
    let is = 1.0 / s;
    let (is2, is3) = (is * is, is * is * is);
    let (i0, i1) = (n.i0, n.i1);
    Pair {
        v: 2.0 * dx * is,
        d0: -2.0 * dx * i0 * is2,
        d1: -2.0 * dx * i1 * is2,
        h00: 2.0 * dx * i0 * i0 * (2.0 * is3 + i0 * is2),
        h01: 4.0 * dx * i0 * i1 * is3,
        h11: 2.0 * dx * i1 * i1 * (2.0 * is3 + i1 * is2),
    }
}

/// How the input work N maps to input energy, and the model's resistance coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Physics {
    /// θ of `1`.
    pub one: f64,
    /// θ of `v`.
    pub v: f64,
    /// θ of `v2`.
    pub v2: f64,
    /// θ of `alpha`.
    pub alpha: f64,
    /// θ of `alpha2`.
    pub alpha2: f64,
    /// θ of `1/v`.
    pub aux: f64,
    /// The input form.
    pub input: InputForm,
    /// Battery energy per unit of N in traction (θ7 × conversion).
    pub drive: f64,
    /// Battery energy per unit of N in regeneration (θ8 × conversion).
    pub regen: f64,
}

/// The input's relation to N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum InputForm {
    /// Force or torque: u = N/(θ_u Δx) (constant over the segment), mechanical work c_P N/θ_u
    /// with c_P = 1 (force) or 1/R (torque).
    Force {
        /// θ_u.
        theta: f64,
        /// c_P.
        cp: f64,
    },
    /// Power: mean power u = N/(θ_P τ).
    Power {
        /// θ_P.
        theta: f64,
    },
    /// Split battery power: u = N/(θ⁺ τ) in traction, N/(θ⁻ τ) in regeneration.
    Split {
        /// θ⁺.
        plus: f64,
        /// θ⁻.
        minus: f64,
    },
}

impl Physics {
    /// The relations of `model`. Errors (the spatial formulation's assumptions, in words): an
    /// input coefficient ≤ 0 (the input must accelerate), a traction energy factor below the
    /// regeneration one (battery energy max(θ7 W, θ8 W) must be convex: θ7 ≥ θ8).
    pub fn of(model: &Model) -> Result<Physics> {
        let th = |t: Term| model.coefficient(t).unwrap_or(0.0);
        let bad = |message: String| Err(Error::InvalidModel { message });
        let eff = model.efficiency;
        let input = if model.is_split_power() {
            let (plus, minus) = model.split_coefficients();
            if plus.is_nan() || minus.is_nan() || plus <= 0.0 || minus <= 0.0 {
                return bad(format!(
                    "the spatial planner needs θ(u+/v) > 0 and θ(u-/v) > 0 (the input must \
                     accelerate), got {plus} and {minus}"
                ));
            }
            InputForm::Split { plus, minus }
        } else {
            let theta = model.input_coefficient();
            if theta.is_nan() || theta <= 0.0 {
                return bad(format!(
                    "the spatial planner needs the input coefficient θ({}) > 0 (the input must \
                     accelerate), got {theta}",
                    model.input_term().name()
                ));
            }
            match (model.input_term(), model.input) {
                (Term::UOverV, _) | (_, InputKind::Power) => InputForm::Power { theta },
                (_, InputKind::Force) => InputForm::Force { theta, cp: 1.0 },
                (_, InputKind::Torque { radius }) => InputForm::Force {
                    theta,
                    cp: 1.0 / radius,
                },
            }
        };
        let (kd, kr) = match input {
            InputForm::Force { theta, cp } => (cp / theta, cp / theta),
            InputForm::Power { theta } => (1.0 / theta, 1.0 / theta),
            InputForm::Split { plus, minus } => (1.0 / plus, 1.0 / minus),
        };
        let (drive, regen) = (eff.drive * kd, eff.regen * kr);
        if drive < regen {
            return bad(format!(
                "the spatial planner needs traction to cost at least what regeneration returns \
                 per unit of work (θ7·c⁺ ≥ θ8·c⁻), got {drive} < {regen}"
            ));
        }
        Ok(Physics {
            one: th(Term::One),
            v: th(Term::V),
            v2: th(Term::V2),
            alpha: th(Term::Alpha),
            alpha2: th(Term::Alpha2),
            aux: th(Term::InvV),
            input,
            drive,
            regen,
        })
    }

    /// Whether N is affine in E (no `v` and no `1/v` term).
    pub fn affine(&self) -> bool {
        self.v == 0.0 && self.aux == 0.0
    }

    /// Battery energy of input work N [J]: max(drive·N, regen·N).
    #[inline]
    pub fn energy(&self, n: f64) -> f64 {
        (self.drive * n).max(self.regen * n)
    }

    /// The input work N of a segment with its derivatives, given its duration `tau`.
    #[inline]
    pub fn work(&self, dx: f64, alpha: f64, e0: f64, e1: f64, tau: &Pair) -> Pair {
        self.work_at(dx, alpha, &Ends::of(e0, e1), tau)
    }

    /// [`Physics::work`] from the node speeds.
    #[inline]
    pub fn work_at(&self, dx: f64, alpha: f64, n: &Ends, tau: &Pair) -> Pair {
        let c0 = self.one + self.alpha * alpha + self.alpha2 * alpha * alpha;
        let lin = (n.e1 - n.e0) - dx * c0 - dx * self.v2 * (n.e0 + n.e1);
        let mut p = Pair {
            v: lin - 0.5 * dx * self.v * (n.w0 + n.w1),
            d0: -1.0 - dx * self.v2,
            d1: 1.0 - dx * self.v2,
            ..Pair::default()
        };
        if self.v != 0.0 {
            let (i0, i1) = (n.i0, n.i1);
            p.d0 -= 0.5 * dx * self.v * i0;
            p.d1 -= 0.5 * dx * self.v * i1;
            p.h00 += 0.5 * dx * self.v * i0 * i0 * i0;
            p.h11 += 0.5 * dx * self.v * i1 * i1 * i1;
        }
        if self.aux != 0.0 {
            p.v -= self.aux * tau.v;
            p.d0 -= self.aux * tau.d0;
            p.d1 -= self.aux * tau.d1;
            p.h00 -= self.aux * tau.h00;
            p.h01 -= self.aux * tau.h01;
            p.h11 -= self.aux * tau.h11;
        }
        p
    }

    /// The segment input u [unit of the model input] from its work and duration: the constant
    /// force/torque N/(θ_u Δx), or the mean power over the segment.
    pub fn input(&self, dx: f64, n: f64, tau: f64) -> f64 {
        match self.input {
            InputForm::Force { theta, .. } => n / (theta * dx),
            InputForm::Power { theta } => n / (theta * tau),
            InputForm::Split { plus, minus } => {
                if n >= 0.0 {
                    n / (plus * tau)
                } else {
                    n / (minus * tau)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd(f: impl Fn(f64, f64) -> f64, e0: f64, e1: f64) -> [f64; 5] {
        let h = 1e-2;
        let d0 = (f(e0 + h, e1) - f(e0 - h, e1)) / (2.0 * h);
        let d1 = (f(e0, e1 + h) - f(e0, e1 - h)) / (2.0 * h);
        let h00 = (f(e0 + h, e1) - 2.0 * f(e0, e1) + f(e0 - h, e1)) / (h * h);
        let h11 = (f(e0, e1 + h) - 2.0 * f(e0, e1) + f(e0, e1 - h)) / (h * h);
        let h01 = (f(e0 + h, e1 + h) - f(e0 + h, e1 - h) - f(e0 - h, e1 + h) + f(e0 - h, e1 - h))
            / (4.0 * h * h);
        [d0, d1, h00, h01, h11]
    }

    fn close(p: &Pair, r: [f64; 5]) {
        let got = [p.d0, p.d1, p.h00, p.h01, p.h11];
        for (g, w) in got.iter().zip(r) {
            assert!(
                (g - w).abs() <= 1e-5 * w.abs().max(1e-2),
                "{got:?} vs {r:?}"
            );
        }
    }

    #[test]
    fn duration_derivatives_match_finite_differences() {
        let (dx, e0, e1) = (20.0, 80.0, 120.0);
        let p = duration(dx, e0, e1);
        assert!((p.v - 2.0 * dx / (160f64.sqrt() + 240f64.sqrt())).abs() < 1e-12);
        close(&p, fd(|a, b| duration(dx, a, b).v, e0, e1));
    }

    #[test]
    fn work_derivatives_match_finite_differences_with_v_and_aux_terms() {
        let ph = Physics {
            one: -0.08,
            v: -0.01,
            v2: -3e-4,
            alpha: -9.81,
            alpha2: 0.0,
            aux: -0.05,
            input: InputForm::Power { theta: 1e-3 },
            drive: 1000.0,
            regen: 800.0,
        };
        let (dx, al, e0, e1) = (10.0, 0.01, 50.0, 60.0);
        let w = |a: f64, b: f64| ph.work(dx, al, a, b, &duration(dx, a, b));
        close(&w(e0, e1), fd(|a, b| w(a, b).v, e0, e1));
        // N is the input work: with only the inertia, N = ΔE.
        let flat = Physics {
            one: 0.0,
            v: 0.0,
            v2: 0.0,
            alpha: 0.0,
            aux: 0.0,
            ..ph
        };
        assert!((flat.work(dx, al, e0, e1, &duration(dx, e0, e1)).v - 10.0).abs() < 1e-12);
    }
}
