//! Power-domain refinement of the EV preset: fit the battery power itself.
//!
//! The energy a model predicts is ∫ P̂ dt with P̂ = [`super::energy::battery_power_for_motion`],
//! so the parameters that predict energy best minimise the battery-power equation error. At
//! every sample (standstill included: it pins P_aux), with the measured battery power u_k and
//! the smoothed derivative v̇_k ([`super::energy::smoothed_derivative`] over ±`window`):
//!
//! ```text
//! R_k = v̇_k − θ_1 − θ_v v_k − θ_v2 v_k² − θ_α α_k          (acceleration budget; m_eq R = wheel force)
//! w_k = v_k R_k,   w_f = w_k (w_k ≥ 0),   φ(v_k) w_k (w_k < 0),   φ(v) = min(1, v/v_r)
//! n_k = w_f + θ⁺ P_aux                                        (= w_f − θ_aux)
//! P̂_k = n_k/θ⁺ (n_k ≥ 0) or n_k/θ⁻ (n_k < 0),  + κ R_k² when v_k > 0
//! θ̂ = argmin_{lo ≤ θ ≤ hi} Σ_k (u_k − P̂_k(θ))²,    θ = (θ⁺, θ⁻, θ_1, [θ_v,] θ_v2, P_aux, v_r, κ)
//! ```
//!
//! v_r is the speed below which regeneration is blended out (the friction brakes take the rest,
//! so that braking power never reaches the battery) and κ the ohmic (I²R) loss of motor and
//! inverter, quadratic in the wheel force; see [`crate::model::PowerLosses`]. With
//! v_r ∈ [0, `regen_fade_max`] and κ ∈ [0, `ohmic_max`] (a maximum of 0 fixes the term at 0)
//! and v_r = κ = 0 this is the plain split model.
//!
//! P_aux acts as an intercept when it is free, so at the optimum the mean power residual is
//! zero and the training log's energy is reproduced. P̂ is continuous in θ (n = 0 on both
//! sides, φ continuous in v_r) and piecewise smooth: with s = φ(v) when w < 0 and 1 otherwise,
//! θ_s = θ⁺ or θ⁻ on the active side of n,
//!
//! ```text
//! ∂P̂/∂θ_i = −v φ_i s/θ_s − 2κ R φ_i [v > 0]         (road terms)
//! ∂P̂/∂θ⁺ = −w_f/θ⁺² (n ≥ 0),  P_aux/θ⁻ (n < 0);   ∂P̂/∂θ⁻ = −n/θ⁻² (n < 0)
//! ∂P̂/∂P_aux = 1 (n ≥ 0),  θ⁺/θ⁻ (n < 0);   ∂P̂/∂v_r = −w v/(v_r² θ_s) (w < 0, v < v_r)
//! ∂P̂/∂κ = R² [v > 0]
//! ```
//!
//! It is solved by the same bounded Levenberg–Marquardt as the PEM ([`super::lm`]), from the
//! PEM estimate (v_r from min(3 m/s, v_r,max/2), κ from 0), within the preset's physical
//! bounds — which is what makes the fit extrapolate: an unbounded least-squares fit of power on
//! an urban trip leaves the v² (aerodynamic) coefficient free to take any value the low speeds
//! cannot see. θ_α stays fixed.
//!
//! Failure modes: fewer samples than parameters + 2 is [`Error::TooFewRows`]; a parameter the
//! data do not see keeps its start value (LM gives it a zero step); no covariance is reported;
//! the LM outcome is `status`.

use super::energy::smoothed_derivative;
use super::lm::{minimise, Evaluation, FitStatus};
use super::spec::Bound;
use crate::data::Log;
use crate::model::{Model, PowerLosses, Term};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Summary of the power-domain fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct PowerFit {
    /// RMS of u − P̂ over the samples [W].
    pub rmse: f64,
    /// RMS of u − P̂ at the start (the PEM estimate, v_r and κ at their start) [W].
    pub rmse_start: f64,
    /// Auxiliary power P_aux after the fit [W].
    pub aux_power: f64,
    /// Regeneration blend-out speed v_r after the fit [m/s] (0: none).
    pub regen_fade_speed: f64,
    /// Ohmic loss coefficient κ after the fit [W/(m/s²)²].
    pub ohmic_loss: f64,
    /// Half-width of the v̇ window used [s].
    pub derivative_window: f64,
    /// Samples used.
    pub samples_used: usize,
    /// LM iterations.
    pub iterations: usize,
    /// How LM ended.
    pub status: FitStatus,
}

/// Settings of [`refine_power`] (see the module docs).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PowerFitSetup<'a> {
    /// Start value of P_aux [W].
    pub aux_power: f64,
    /// Largest P_aux [W]; equal to `aux_power`: P_aux held.
    pub aux_max: f64,
    /// Bounds on the θ of the model's terms.
    pub bounds: &'a [Bound],
    /// Half-width [s] of the v̇ window.
    pub derivative_window: f64,
    /// LM iteration limit.
    pub max_iterations: usize,
    /// Largest v_r [m/s] (0: no blend-out).
    pub regen_fade_max: f64,
    /// Largest κ [W/(m/s²)²] (0: no ohmic loss).
    pub ohmic_max: f64,
}

/// The terms refined, in the parameter order.
fn free_terms(model: &Model) -> Vec<Term> {
    [
        Term::UPosOverV,
        Term::UNegOverV,
        Term::One,
        Term::V,
        Term::V2,
    ]
    .into_iter()
    .filter(|t| model.terms.contains(t))
    .collect()
}

/// Refines the split-power `model` on `log` by the power-domain least squares of the module
/// docs. Returns the refined model (θ_aux = −θ⁺ P_aux, [`PowerLosses`] set when either maximum
/// is > 0), the fitted P_aux and the summary.
pub(crate) fn refine_power(
    model: &Model,
    log: &Log,
    setup: &PowerFitSetup<'_>,
) -> Result<(Model, f64, PowerFit)> {
    let terms = free_terms(model);
    let nt = terms.len();
    let (ia, ir, ik) = (nt, nt + 1, nt + 2);
    let np = nt + 3;
    let vdot = smoothed_derivative(&log.t, &log.v, setup.derivative_window);
    let tha = model.coefficient(Term::Alpha).unwrap_or(0.0);
    let rows: Vec<(f64, f64, f64, f64)> = (0..log.len())
        .map(|k| (log.v[k], vdot[k], log.alpha_at(k), log.u[k]))
        .filter(|r| r.0.is_finite() && r.1.is_finite() && r.2.is_finite() && r.3.is_finite())
        .collect();
    if rows.len() < np + 2 {
        return Err(Error::TooFewRows {
            what: "log (samples for the power fit)".into(),
            rows: rows.len(),
            needed: np + 2,
        });
    }
    let idx = |t: Term| terms.iter().position(|&x| x == t);
    let (ip, in_) = (idx(Term::UPosOverV), idx(Term::UNegOverV));
    let (Some(ip), Some(in_)) = (ip, in_) else {
        return Err(Error::InvalidModel {
            message: "the power fit needs the split power input".into(),
        });
    };
    let road: Vec<(usize, Term)> = terms
        .iter()
        .enumerate()
        .filter(|(_, t)| !t.is_input())
        .map(|(i, &t)| (i, t))
        .collect();
    let eval = |p: &[f64], jac: bool| -> Evaluation {
        let mut s = 0.0;
        let mut a = DMatrix::zeros(np, np);
        let mut g = DVector::zeros(np);
        let mut j = vec![0.0; np];
        let (thp, thn, pa, vr, kap) = (p[ip], p[in_], p[ia], p[ir], p[ik]);
        for &(v, vd, al, meas) in &rows {
            let mut r = vd - tha * al;
            for &(i, t) in &road {
                r -= p[i] * t.eval(0.0, v, al);
            }
            let w = v * r;
            let braking = w < 0.0;
            let fading = braking && vr > 0.0 && v < vr;
            let share = if fading { (v / vr).max(0.0) } else { 1.0 };
            let sw = if braking { share } else { 1.0 };
            let wf = sw * w;
            let num = wf + thp * pa;
            let th = if num >= 0.0 { thp } else { thn };
            let moving = v > 0.0;
            let loss = if moving { kap * r * r } else { 0.0 };
            let e = meas - (num / th + loss);
            s += e * e;
            if jac {
                j.iter_mut().for_each(|x| *x = 0.0);
                if num >= 0.0 {
                    j[ip] = -wf / (thp * thp);
                    j[ia] = 1.0;
                } else {
                    j[ip] = pa / thn;
                    j[in_] = -num / (thn * thn);
                    j[ia] = thp / thn;
                }
                for &(i, t) in &road {
                    let phi = t.eval(0.0, v, al);
                    j[i] = -v * phi * sw / th - if moving { 2.0 * kap * r * phi } else { 0.0 };
                }
                if fading {
                    j[ir] = -w * v / (vr * vr * th);
                }
                if moving {
                    j[ik] = r * r;
                }
                for c in 0..np {
                    g[c] += j[c] * e;
                    for d in 0..np {
                        a[(c, d)] += j[c] * j[d];
                    }
                }
            }
        }
        if !s.is_finite() {
            s = f64::INFINITY;
        }
        (s, jac.then_some((a, g)))
    };
    let start_losses = model.losses.unwrap_or(PowerLosses {
        regen_fade_speed: (0.5 * setup.regen_fade_max).min(3.0),
        ohmic: 0.0,
    });
    let mut p0: Vec<f64> = terms
        .iter()
        .map(|&t| model.coefficient(t).unwrap_or(0.0))
        .collect();
    p0.extend([
        setup.aux_power,
        start_losses.regen_fade_speed,
        start_losses.ohmic,
    ]);
    let bound = |t: Term| setup.bounds.iter().find(|b| b.term == t);
    let mut lo: Vec<f64> = terms
        .iter()
        .map(|&t| bound(t).map_or(f64::NEG_INFINITY, |b| b.min))
        .collect();
    let mut hi: Vec<f64> = terms
        .iter()
        .map(|&t| bound(t).map_or(f64::INFINITY, |b| b.max))
        .collect();
    let aux_held = setup.aux_max == setup.aux_power;
    lo.extend([if aux_held { setup.aux_power } else { 0.0 }, 0.0, 0.0]);
    hi.extend([
        setup.aux_max,
        setup.regen_fade_max.max(0.0),
        setup.ohmic_max.max(0.0),
    ]);
    // θ± must stay positive for P̂ to exist.
    for i in [ip, in_] {
        lo[i] = lo[i].max(1e-9);
    }
    let s0 = eval(&p0, false).0;
    let res = minimise(&eval, &p0, &lo, &hi, setup.max_iterations.max(1), 1e-10);
    let mut out = model.clone();
    for (i, &t) in terms.iter().enumerate() {
        if let Some(k) = out.terms.iter().position(|&x| x == t) {
            out.theta[k] = res.p[i];
        }
    }
    let aux = res.p[ia];
    if let Some(k) = out.terms.iter().position(|&x| x == Term::InvV) {
        out.theta[k] = -res.p[ip] * aux;
    }
    let losses = PowerLosses {
        regen_fade_speed: res.p[ir],
        ohmic: res.p[ik],
    };
    out.losses = (setup.regen_fade_max > 0.0 || setup.ohmic_max > 0.0).then_some(losses);
    out.validate()?;
    let n = rows.len() as f64;
    Ok((
        out,
        aux,
        PowerFit {
            rmse: (res.ssr / n).sqrt(),
            rmse_start: (s0 / n).sqrt(),
            aux_power: aux,
            regen_fade_speed: losses.regen_fade_speed,
            ohmic_loss: losses.ohmic,
            derivative_window: setup.derivative_window,
            samples_used: rows.len(),
            iterations: res.iterations,
            status: res.status,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::energy::battery_power_for_motion;
    use crate::model::{Efficiency, InputKind};

    /// The equivalent mass of the test vehicle [kg].
    const M: f64 = 1900.0;

    fn ev(thp: f64, thn: f64, aux: f64, th1: f64, thv2: f64) -> Model {
        let mut m = Model::new(
            [&Term::EV[..], &[Term::One, Term::V2]].concat(),
            vec![thp, thn, -thp * aux, th1, thv2],
            InputKind::Power,
        )
        .unwrap();
        m.efficiency = Efficiency::IDEAL;
        m
    }

    fn setup(bounds: &[Bound], aux: f64, aux_max: f64, fade: f64, ohmic: f64) -> PowerFitSetup<'_> {
        PowerFitSetup {
            aux_power: aux,
            aux_max,
            bounds,
            derivative_window: 1.0,
            max_iterations: 300,
            regen_fade_max: fade,
            ohmic_max: ohmic,
        }
    }

    /// A 1500 s drive with stops, cruising and braking at all speeds (0.5 s samples).
    fn drive(truth: &Model) -> Log {
        let t: Vec<f64> = (0..3000).map(|k| k as f64 * 0.5).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|&x| (12.0 + 8.0 * libm::sin(0.02 * x) + 6.0 * libm::sin(0.13 * x)).max(0.0))
            .collect();
        let vd = smoothed_derivative(&t, &v, 1.0);
        let u: Vec<f64> = (0..t.len())
            .map(|k| battery_power_for_motion(truth, v[k], vd[k], 0.0))
            .collect();
        Log {
            t,
            v,
            power: Some(u.clone()),
            u,
            alpha: None,
            input: InputKind::Power,
            warnings: vec![],
        }
    }

    #[test]
    fn recovers_the_power_model_from_a_perturbed_start() {
        let truth = ev(0.9 / M, 1.0 / (0.8 * M), 450.0, -0.1, -0.3 / M);
        let log = drive(&truth);
        let start = ev(1.1 / M, 1.2 / (0.8 * M), 450.0, -0.05, -0.5 / M);
        let bounds = [Bound {
            term: Term::V2,
            min: -1.0,
            max: 0.0,
        }];
        let (m, aux, s) =
            refine_power(&start, &log, &setup(&bounds, 300.0, 5000.0, 0.0, 0.0)).unwrap();
        assert!(s.rmse < 1e-3 * s.rmse_start, "{s:?}");
        assert!((aux - 450.0).abs() < 0.5, "{aux}");
        assert_eq!(m.losses, None);
        for (a, b) in m.theta.iter().zip(&truth.theta) {
            assert!(
                (a - b).abs() <= 1e-4 * b.abs(),
                "{:?} vs {:?}",
                m.theta,
                truth.theta
            );
        }
        // Bounds hold: a box that excludes the truth is respected.
        let tight = [Bound {
            term: Term::V2,
            min: -1.0,
            max: -0.5 / 1900.0,
        }];
        let (m2, _, _) =
            refine_power(&start, &log, &setup(&tight, 450.0, 450.0, 0.0, 0.0)).unwrap();
        assert!(m2.coefficient(Term::V2).unwrap() <= -0.5 / 1900.0);
        // Too few samples is a typed error.
        let short = Log {
            t: log.t[..4].to_vec(),
            v: log.v[..4].to_vec(),
            u: log.u[..4].to_vec(),
            power: None,
            alpha: None,
            input: InputKind::Power,
            warnings: vec![],
        };
        assert!(matches!(
            refine_power(&start, &short, &setup(&bounds, 450.0, 5000.0, 0.0, 0.0)),
            Err(Error::TooFewRows { .. })
        ));
    }

    #[test]
    fn recovers_regen_blend_out_and_ohmic_loss() {
        let mut truth = ev(0.95 / M, 1.0 / (0.9 * M), 420.0, -0.1, -0.3 / M);
        truth.losses = Some(PowerLosses {
            regen_fade_speed: 6.0,
            ohmic: 1000.0,
        });
        let log = drive(&truth);
        // Start: the plain split model with the truth's road load and a wrong efficiency.
        let start = ev(0.88 / M, 1.0 / (0.85 * M), 420.0, -0.1, -0.3 / M);
        let (m, _, s) =
            refine_power(&start, &log, &setup(&[], 420.0, 420.0, 10.0, 5000.0)).unwrap();
        let l = m.losses.unwrap();
        assert!(s.rmse < 1e-3 * s.rmse_start, "{s:?}");
        assert!((l.regen_fade_speed - 6.0).abs() < 1e-3, "{l:?}");
        assert!((l.ohmic - 1000.0).abs() < 0.1, "{l:?}");
        assert!((s.regen_fade_speed, s.ohmic_loss) == (l.regen_fade_speed, l.ohmic));
        for (a, b) in m.theta.iter().zip(&truth.theta) {
            assert!(
                (a - b).abs() <= 1e-5 * b.abs(),
                "{:?} vs {:?}",
                m.theta,
                truth.theta
            );
        }
        // The fitted model predicts the log's energy.
        let e = crate::estimate::energy::log_energy(&m, &log, 1.0).unwrap();
        assert!((e.predicted_kwh / e.measured_kwh.unwrap() - 1.0).abs() < 1e-6);
        // Without the two terms the same log is fitted worse.
        let (_, _, plain) =
            refine_power(&start, &log, &setup(&[], 420.0, 420.0, 0.0, 0.0)).unwrap();
        assert!(plain.rmse > 100.0 * s.rmse, "{plain:?} vs {s:?}");
    }
}
