//! Simulation of the model over a log, with forward sensitivities (for PEM).
//!
//! Between samples t_k and t_{k+1} the logged input u_k is held (zero-order hold) and the slope
//! is linear from α_k to α_{k+1}. The state is v̂ (and, with an input lag, u_m):
//!
//! ```text
//! v̂' = f(u_e, v̂, α, θ) = Σ_i θ_i φ_i(u_e, v̂, α),     u_e = u_m (lag) or u_k (no lag)
//! u_m(t_k + τ) = u_k + (u_m(t_k) − u_k) e^{−τ/T}      (T u̇_m = u − u_m solved exactly)
//! ```
//!
//! u_m starts at u at the log's first sample (a sub-log's: at each piece's first sample) and
//! runs on through the samples outside the segments (power form: the excluded slow samples,
//! also those before the first run), whose input is logged: a run after a stop, and the first
//! run of a log that starts at rest, start with the motor state the lag implies, not with
//! u_m = u.
//!
//! The sensitivities s_j = ∂v̂/∂p_j obey the linear ODE
//! `s_j' = ∂f/∂v s_j + ∂f/∂p_j` (∂f/∂θ_i = φ_i; ∂f/∂T = ∂f/∂u_e · ∂u_m/∂T with
//! ∂u_m/∂T(τ) = ∂u_m/∂T(0) e^{−τ/T} + (u_m(t_k) − u_k) e^{−τ/T} τ/T²; for the initial speed,
//! s(0) = 1 and no forcing), integrated with v̂ by classic RK4 with sub-steps of at most
//! [`MAX_SUBSTEP`] (and at most T, but not below [`MIN_SUBSTEP`]). The truth plants' rules are kept: at v̂ ≤ 0 a negative
//! acceleration is held at zero (no rolling back), v̂ is clipped at 0, and in power form u/v is
//! evaluated at max(v̂, v_min).
//!
//! **Drive-train losses.** A split-power model with [`PowerLosses`] (the EV preset's energy
//! model, [`crate::estimate::energy::battery_power_for_motion`]) is simulated with the same
//! power model the energy prediction uses: with v_e = max(v̂, v_min) and the acceleration
//! budget R = v̂' − Σ_road θ_i φ_i(v̂, α) (every term except `u+/v`, `u-/v`, `1/v`),
//!
//! ```text
//! P̂(R) = n/θ⁺ (n ≥ 0) or n/θ⁻ (n < 0) + κ R²,   n = w_f − θ_aux,
//! w_f = v_e R (R ≥ 0),   φ(v_e) v_e R (R < 0)
//! v̂' = R̂ + Σ_road θ_i φ_i(v̂, α),   R̂ = the root of P̂(R) = u_e with R ≥ R*
//! ```
//!
//! P̂ is convex in R (its slope dP̂/dR = s(R) + 2κR, with s = v_e/θ⁺, φ v_e/θ⁺ or φ v_e/θ⁻ on
//! the three pieces, is non-decreasing because φ ≤ 1 and θ⁺ ≤ θ⁻), so it has one minimum at
//! R* (−∞ when κ = 0) and is strictly increasing on R ≥ R*: that branch is the one whose
//! acceleration grows with the power, and its root is unique. Both are found by bisection
//! ([`invert_power`]); a power below the minimum P̂(R*) (more regeneration than the losses
//! allow) gives R̂ = R*. Without losses (v_r = κ = 0) R̂ = (θ⁺ u⁺ + θ⁻ u⁻ + θ_aux)/v_e, exactly
//! the linear model. Such a simulation has no sensitivities (validation only; the PEM fits the
//! linear model).
//!
//! Failure mode: a trial θ whose simulation diverges is clipped at v̂ = 3·max(v) + 20 m/s
//! (sensitivities zero there), which gives a large but finite cost that LM rejects.

use super::lanes;
use super::prepare::Data;
use crate::model::{PowerLosses, Term};
use nalgebra::{DMatrix, DVector};

/// Largest RK4 sub-step [s].
pub const MAX_SUBSTEP: f64 = 0.25;
/// Largest |∂f/∂v|·h of a power-form RK4 sub-step.
pub const STIFF_STEP: f64 = 0.5;
/// Least RK4 sub-step [s] of a model with a short input lag.
pub const MIN_SUBSTEP: f64 = 0.05;
/// Most terms a model can have (every [`Term`] once).
const MT: usize = 10;
/// Most sensitivities carried: every θ, T, v̂_0.
const MS: usize = MT + 2;

/// Which parameters are free and how the parameter vector is laid out:
/// `p = [θ_free…, T (if lag_free), v̂_0 of segment 0, v̂_0 of segment 1, …]`.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    pub terms: Vec<Term>,
    /// Values of all θ (fixed ones stay at theirs).
    pub theta: Vec<f64>,
    /// Indices into `terms` of the free θ.
    pub free: Vec<usize>,
    /// Input lag T [s] of the model, if it has one.
    pub lag: Option<f64>,
    /// Whether T is estimated.
    pub lag_free: bool,
    /// Drive-train losses of a split-power model: simulated through [`invert_power`] (no
    /// sensitivities). `None` or zero losses: the linear model.
    pub losses: Option<PowerLosses>,
}

impl Layout {
    /// Number of global (non-segment) parameters.
    pub fn q(&self) -> usize {
        self.free.len() + usize::from(self.lag_free)
    }

    /// θ (all terms), T and the initial speeds from a parameter vector.
    pub fn unpack<'a>(&self, p: &'a [f64]) -> (Vec<f64>, Option<f64>, &'a [f64]) {
        let mut th = self.theta.clone();
        for (j, &i) in self.free.iter().enumerate() {
            th[i] = p[j];
        }
        let lag = if self.lag_free {
            Some(p[self.free.len()])
        } else {
            self.lag
        };
        (th, lag, &p[self.q()..])
    }
}

/// Result of one simulation.
pub(crate) struct Eval {
    /// Σ (v_k − v̂_k)² over used samples.
    pub ssr: f64,
    /// JᵀJ and Jᵀr (J = ∂v̂/∂p), when requested.
    pub normal: Option<(DMatrix<f64>, DVector<f64>)>,
    /// v̂ at every sample (measured v at samples outside every run).
    pub vhat: Vec<f64>,
    /// Input driving the model at every sample (u_m with a lag, else u).
    pub ue: Vec<f64>,
}

/// Number of [`Term`] kinds: the length of the by-kind tables of [`Rhs`] (index `Term as usize`).
const NK: usize = 10;

struct Rhs<'a> {
    terms: &'a [Term],
    theta: &'a [f64],
    /// Whether the model has a term singular at standstill (`u/v`, `u+/v`, `u-/v`, `1/v`),
    /// evaluated at v_e = max(v, v_min).
    power: bool,
    vmin: f64,
    lag_col: Option<usize>,
    losses: Option<PowerLosses>,
    /// θ by term kind, zero for the kinds the model does not have: f = Σ_kinds θ φ needs no
    /// per-term dispatch.
    th: [f64; NK],
    /// Term kind of each free θ, in parameter order (the first `nf` entries).
    free_kind: [usize; MT],
    nf: usize,
    /// Whether sensitivities are wanted (`false`: `ds` is not written).
    sens: bool,
    /// Σ |θ| of the u/v-type input terms (the power form's stiffness bound).
    gain_abs: f64,
}

impl<'a> Rhs<'a> {
    fn new(lay: &'a Layout, theta: &'a [f64], vmin: f64) -> Self {
        let mut th = [0.0; NK];
        for (&t, &x) in lay.terms.iter().zip(theta) {
            th[t as usize] = x;
        }
        let mut free_kind = [0; MT];
        for (j, &i) in lay.free.iter().enumerate() {
            free_kind[j] = lay.terms[i] as usize;
        }
        Rhs {
            terms: &lay.terms,
            theta,
            power: lay.terms.iter().any(|t| t.needs_min_speed()),
            vmin,
            lag_col: lay.lag_free.then_some(lay.free.len()),
            losses: lay.losses.filter(|l| {
                (l.regen_fade_speed > 0.0 || l.ohmic > 0.0)
                    && lay.terms.contains(&Term::UPosOverV)
                    && lay.terms.contains(&Term::UNegOverV)
            }),
            th,
            free_kind,
            nf: lay.free.len(),
            sens: true,
            gain_abs: lay
                .terms
                .iter()
                .zip(theta)
                .filter(|(t, _)| matches!(t, Term::UOverV | Term::UPosOverV | Term::UNegOverV))
                .map(|(_, x)| x.abs())
                .sum(),
        }
    }
}

/// The acceleration budget R̂ [m/s²] at which the loss model's battery power P̂(R) equals `u`
/// [W], on its increasing branch R ≥ R* (module docs), at speed `ve` > 0 with drive/regen
/// coefficients `thp`, `thn` > 0, auxiliary coefficient `th_aux` (= −θ⁺ P_aux) and `losses`.
pub(crate) fn invert_power(
    u: f64,
    ve: f64,
    thp: f64,
    thn: f64,
    th_aux: f64,
    losses: &PowerLosses,
) -> f64 {
    let phi = losses.regen_share(ve);
    let kappa = losses.ohmic.max(0.0);
    let power = |r: f64| -> f64 {
        let w = ve * r;
        let n = if w >= 0.0 { w } else { phi * w } - th_aux;
        (if n >= 0.0 { n / thp } else { n / thn }) + kappa * r * r
    };
    let slope = |r: f64| -> f64 {
        let w = ve * r;
        let n = if w >= 0.0 { w } else { phi * w } - th_aux;
        let s = if w >= 0.0 { ve } else { phi * ve };
        (if n >= 0.0 { s / thp } else { s / thn }) + 2.0 * kappa * r
    };
    // R*: where the slope changes sign (it is < 0 below −φ v_e/(2κθ⁺) and > 0 at 0⁺).
    let r_star = if kappa > 0.0 {
        let (mut lo, mut hi) = (-(phi * ve / thp) / (2.0 * kappa) - 1.0, 0.0);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if slope(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-12 * (1.0 + lo.abs()) {
                break;
            }
        }
        0.5 * (lo + hi)
    } else {
        f64::NEG_INFINITY
    };
    if r_star.is_finite() && u <= power(r_star) {
        return r_star;
    }
    // Bracket the root on the increasing branch, then bisect.
    let mut hi = 1.0f64;
    let mut n = 0;
    while power(hi) < u && n < 200 {
        hi *= 2.0;
        n += 1;
    }
    // With κ > 0, P̂(R*) < u; with κ = 0, P̂ is increasing everywhere.
    let mut lo = if r_star.is_finite() { r_star } else { -1.0 };
    n = 0;
    while !r_star.is_finite() && power(lo) > u && n < 200 {
        lo *= 2.0;
        n += 1;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if power(mid) < u {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * (1.0 + hi.abs()) {
            break;
        }
    }
    0.5 * (lo + hi)
}

impl Rhs<'_> {
    /// f at speed v with sensitivities s, driving input ue, ∂ue/∂T due, slope α; ds/dt is
    /// written to `ds` (all [`MS`] entries: those past the carried sensitivities are zero).
    #[inline(always)]
    fn eval(
        &self,
        v: f64,
        s: &[f64; MS],
        ue: f64,
        due: f64,
        alpha: f64,
        ds: &mut [f64; MS],
    ) -> f64 {
        // Comparisons rather than f64::max/min, which wasm lowers to calls (their NaN rule differs
        // from the f64.max instruction's); the results are the same.
        let veff = if !self.power || v > self.vmin {
            v
        } else {
            self.vmin
        };
        if let Some(l) = self.losses.as_ref() {
            *ds = [0.0; MS];
            return self.eval_losses(v, veff, ue, alpha, l);
        }
        // φ of every kind (those the model lacks are multiplied by θ = 0), ∂φ/∂v summed into
        // fv, ∂f/∂u_e into fue. u/v-type terms use v_e = max(v, v_min) and have ∂/∂v = 0 below
        // v_min (the clamp).
        let th = &self.th;
        let mut phi = [0.0; NK];
        phi[Term::U as usize] = ue;
        phi[Term::One as usize] = 1.0;
        phi[Term::V as usize] = v;
        phi[Term::V2 as usize] = v * v;
        phi[Term::Alpha as usize] = alpha;
        phi[Term::Alpha2 as usize] = alpha * alpha;
        let mut fv = th[Term::V as usize] + th[Term::V2 as usize] * (2.0 * v);
        let mut fue = th[Term::U as usize];
        if self.power {
            let pos = if ue > 0.0 { ue } else { 0.0 };
            let neg = if ue < 0.0 { ue } else { 0.0 };
            phi[Term::UOverV as usize] = ue / veff;
            phi[Term::UPosOverV as usize] = pos / veff;
            phi[Term::UNegOverV as usize] = neg / veff;
            phi[Term::InvV as usize] = 1.0 / veff;
            if v >= self.vmin {
                let v2 = v * v;
                fv += th[Term::UOverV as usize] * (-ue / v2)
                    + th[Term::UPosOverV as usize] * (-pos / v2)
                    + th[Term::UNegOverV as usize] * (-neg / v2)
                    + th[Term::InvV as usize] * (-1.0 / v2);
            }
            fue += th[Term::UOverV as usize] / veff;
            if pos != 0.0 {
                fue += th[Term::UPosOverV as usize] / veff;
            } else if neg != 0.0 {
                fue += th[Term::UNegOverV as usize] / veff;
            }
        }
        // Written out (no loop over the kinds): the size-optimised wasm build does not unroll.
        let f = th[0] * phi[0]
            + th[1] * phi[1]
            + th[2] * phi[2]
            + th[3] * phi[3]
            + th[4] * phi[4]
            + th[5] * phi[5]
            + th[6] * phi[6]
            + th[7] * phi[7]
            + th[8] * phi[8]
            + th[9] * phi[9];
        if v <= 0.0 && f < 0.0 {
            if self.sens {
                *ds = [0.0; MS];
            }
            return 0.0;
        }
        if !self.sens {
            return f;
        }
        lanes::scaled(ds, fv, s);
        for (d, &k) in ds.iter_mut().zip(&self.free_kind[..self.nf]) {
            *d += phi[k];
        }
        if let Some(c) = self.lag_col {
            ds[c] += fue * due;
        }
        f
    }
}

impl Rhs<'_> {
    /// v̂' of a split-power model with drive-train losses (module docs), no sensitivities.
    fn eval_losses(&self, v: f64, veff: f64, ue: f64, alpha: f64, l: &PowerLosses) -> f64 {
        let (mut thp, mut thn, mut th_aux, mut road) = (0.0, 0.0, 0.0, 0.0);
        for (&t, &th) in self.terms.iter().zip(self.theta) {
            match t {
                Term::UPosOverV => thp = th,
                Term::UNegOverV => thn = th,
                Term::InvV => th_aux = th,
                t if t.is_input() => {}
                t => road += th * t.eval(0.0, v, alpha),
            }
        }
        let f = invert_power(ue, veff.max(1e-9), thp, thn, th_aux, l) + road;
        if v <= 0.0 && f < 0.0 {
            0.0
        } else {
            f
        }
    }
}

/// (u_e, ∂u_e/∂T) at τ into a sample: the lagged input from u_m(t_k) = `um0` towards the held
/// `uk` (module docs), or `uk` itself without a lag.
#[inline(always)]
/// `e` is e^{−τ/T} (the caller has it from its running product, one `exp` per sub-step).
fn lagged_input(lag: Option<f64>, uk: f64, um0: f64, dum0: f64, tau: f64, e: f64) -> (f64, f64) {
    match lag {
        Some(tl) => (
            uk + (um0 - uk) * e,
            dum0 * e + (um0 - uk) * e * tau / (tl * tl),
        ),
        None => (uk, 0.0),
    }
}

/// (u_m, ∂u_m/∂T) at sample `to`, from their values at sample `from` < `to`, through the
/// exact ZOH update u_m,k+1 = u_k + (u_m,k − u_k) e^{−Δt/T} (and its derivative in T).
pub(crate) fn lag_through(
    t: &[f64],
    u: &[f64],
    from: usize,
    to: usize,
    lag: f64,
    mut um: f64,
    mut dum: f64,
) -> (f64, f64) {
    for k in from..to {
        let dt = t[k + 1] - t[k];
        let e = libm::exp(-dt / lag);
        let d = um - u[k];
        dum = dum * e + d * e * dt / (lag * lag);
        um = u[k] + d * e;
    }
    (um, dum)
}

/// Normal equations (JᵀJ, Jᵀr) of one block of samples.
pub(crate) type Normal = (DMatrix<f64>, DVector<f64>);

/// Simulates the model with parameters `p` (see [`Layout`]) over every segment of `data`.
pub(crate) fn simulate(data: &Data, lay: &Layout, p: &[f64], jacobian: bool) -> Eval {
    simulate_impl(data, lay, p, jacobian, &[]).0
}

/// JᵀJ and Jᵀr split by the sample blocks `folds` (sorted ranges [start, end) that cover every
/// used sample), from one simulation with sensitivities: entry j holds the sums over block
/// j's used samples; the returned [`Eval`] has their total. The held-out refits
/// ([`super::heldout`]) take the training normal equations of fold j as total − entry j.
pub(crate) fn simulate_folds(
    data: &Data,
    lay: &Layout,
    p: &[f64],
    folds: &[(usize, usize)],
) -> (Eval, Vec<Normal>) {
    simulate_impl(data, lay, p, true, folds)
}

fn simulate_impl(
    data: &Data,
    lay: &Layout,
    p: &[f64],
    jacobian: bool,
    folds: &[(usize, usize)],
) -> (Eval, Vec<Normal>) {
    let (theta, lag, v0s) = lay.unpack(p);
    let q = lay.q();
    let np = q + data.segments.len();
    let ns = q + 1;
    let mut rhs = Rhs::new(lay, &theta, data.vmin);
    rhs.sens = jacobian;
    debug_assert!(
        !(jacobian && rhs.losses.is_some()),
        "no sensitivities with drive-train losses"
    );
    let vcap = 3.0 * data.vmax() + 20.0;
    let n = data.len();
    let mut vhat = data.v.clone();
    let mut ue_out = data.u.clone();
    let mut ssr = 0.0;
    let mut a = if jacobian {
        DMatrix::zeros(np, np)
    } else {
        DMatrix::zeros(0, 0)
    };
    let mut g = DVector::zeros(if jacobian { np } else { 0 });
    let nf = folds.len().max(1);
    let mut per_fold: Vec<Normal> = if jacobian && !folds.is_empty() {
        vec![(DMatrix::zeros(np, np), DVector::zeros(np)); nf]
    } else {
        Vec::new()
    };
    let lag_t = lag.filter(|&t| t > 0.0);
    // (index, u_m, ∂u_m/∂T) at the end of the previous segment: with a lag the motor state
    // runs on through the samples between segments (the input is known there).
    let mut carry: Option<(usize, f64, f64)> = None;
    for (si, &(s0, s1)) in data.segments.iter().enumerate() {
        let mut v = v0s[si].max(0.0);
        let mut s = [0.0; MS];
        s[q] = 1.0;
        let (mut um, mut dum) = match (data.um0.get(si), lag_t) {
            (Some(&u0), _) => (u0, 0.0),
            (None, Some(tl)) => {
                // From the previous segment's end, or from u_m = u at the first sample of the
                // log (of the sub-log's piece).
                let (k0, um, dum) = match carry {
                    Some(c) if !data.break_in(c.0, s0) => c,
                    _ => {
                        let b = data.piece_start(s0);
                        (b, data.u[b], 0.0)
                    }
                };
                lag_through(&data.t, &data.u, k0, s0, tl, um, dum)
            }
            (None, None) => (data.u[s0], 0.0),
        };
        // Σ s sᵀ and Σ s r of this segment (lower triangle), added to (a, g) at its end: the
        // columns are θ/T (j < q) and this segment's v̂_0 (j = q → q + si).
        let mut grams = vec![[[0.0; MS]; MS]; if jacobian { nf } else { 0 }];
        let mut gvs = vec![[0.0; MS]; if jacobian { nf } else { 0 }];
        let mut fi = 0usize;
        let (mut l1, mut l2, mut l3, mut l4) = ([0.0; MS], [0.0; MS], [0.0; MS], [0.0; MS]);
        let mut st = [0.0; MS];
        for k in s0..s1 {
            vhat[k] = v;
            ue_out[k] = if lag_t.is_some() { um } else { data.u[k] };
            let r = data.v[k] - v;
            if data.used[k] {
                ssr += r * r;
            }
            if jacobian && data.used[k] {
                while fi + 1 < nf && k >= folds[fi].1 {
                    fi += 1;
                }
                let (gram, gv) = (&mut grams[fi], &mut gvs[fi]);
                for j in 0..ns {
                    let sj = s[j];
                    if sj == 0.0 {
                        continue;
                    }
                    gv[j] += sj * r;
                    lanes::row_axpy(&mut gram[j], sj, &s, j);
                }
            }
            if k + 1 >= s1 {
                break;
            }
            let dt = data.t[k + 1] - data.t[k];
            // Sub-steps no longer than T (the lag's transient) but not below MIN_SUBSTEP: for
            // T ≪ h the exactly solved u_m decays within the first sub-step, and RK4's
            // Simpson weights on it err by at most |h/6 − T|·|Δu| per step.
            let hmax = match lag_t {
                Some(t) if t < MAX_SUBSTEP => t.max(MIN_SUBSTEP),
                _ => MAX_SUBSTEP,
            };
            // Power form: ∂f/∂v ≈ −θ_u u/v² is large at low speed and high power (35 1/s for a
            // car at 50 kW and 1 m/s); keep |∂f/∂v|·h ≤ STIFF_STEP so RK4 stays accurate.
            let stiff = if rhs.power {
                let ve = v.max(data.vmin);
                rhs.gain_abs * data.u[k].abs() / (ve * ve)
            } else {
                0.0
            };
            let hmax = if stiff * hmax > STIFF_STEP {
                STIFF_STEP / stiff
            } else {
                hmax
            };
            let nsub = ((dt / hmax).ceil() as usize).clamp(1, 10_000);
            let h = dt / nsub as f64;
            let (uk, a0, a1) = (data.u[k], data.alpha[k], data.alpha[k + 1]);
            let (um0, dum0) = (um, dum);
            let input = |tau: f64, e: f64| lagged_input(lag_t, uk, um0, dum0, tau, e);
            let al = |tau: f64| a0 + (a1 - a0) * tau / dt;
            // e^{−τ/T} at the sub-step start, and e^{−h/(2T)}: e^{−(τ + h/2)/T} and
            // e^{−(τ + h)/T} are products (one exp per sub-step instead of three).
            let e_half = lag_t.map_or(1.0, |t| libm::exp(-0.5 * h / t));
            let mut e_tau = 1.0;
            for m in 0..nsub {
                let tau = m as f64 * h;
                let (u1, d1) = input(tau, e_tau);
                let (u2, d2) = input(tau + 0.5 * h, e_tau * e_half);
                let e_next = e_tau * e_half * e_half;
                let (u4, d4) = input(tau + h, e_next);
                let k1 = rhs.eval(v, &s, u1, d1, al(tau), &mut l1);
                if jacobian {
                    lanes::stage(&mut st, &s, 0.5 * h, &l1);
                }
                let k2 = rhs.eval(v + 0.5 * h * k1, &st, u2, d2, al(tau + 0.5 * h), &mut l2);
                if jacobian {
                    lanes::stage(&mut st, &s, 0.5 * h, &l2);
                }
                let k3 = rhs.eval(v + 0.5 * h * k2, &st, u2, d2, al(tau + 0.5 * h), &mut l3);
                if jacobian {
                    lanes::stage(&mut st, &s, h, &l3);
                }
                let k4 = rhs.eval(v + h * k3, &st, u4, d4, al(tau + h), &mut l4);
                v += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                if jacobian {
                    lanes::rk4_update(&mut s, h / 6.0, [&l1, &l2, &l3, &l4]);
                }
                if v.is_nan() || v <= 0.0 || v > vcap {
                    v = if v > vcap { vcap } else { 0.0 };
                    s = [0.0; MS];
                }
                e_tau = e_next;
            }
            let (u_end, d_end) = input(dt, e_tau);
            um = u_end;
            dum = d_end;
        }
        carry = Some((s1 - 1, um, dum));
        if jacobian {
            let gc = |j: usize| if j < q { j } else { q + si };
            for f in 0..nf {
                let (gram, gv) = (&grams[f], &gvs[f]);
                for j in 0..ns {
                    let cj = gc(j);
                    g[cj] += gv[j];
                    if let Some(pf) = per_fold.get_mut(f) {
                        pf.1[cj] += gv[j];
                    }
                    for l in 0..=j {
                        let cl = gc(l);
                        a[(cj, cl)] += gram[j][l];
                        if cj != cl {
                            a[(cl, cj)] += gram[j][l];
                        }
                        if let Some(pf) = per_fold.get_mut(f) {
                            pf.0[(cj, cl)] += gram[j][l];
                            if cj != cl {
                                pf.0[(cl, cj)] += gram[j][l];
                            }
                        }
                    }
                }
            }
        }
    }
    if !ssr.is_finite() {
        ssr = f64::INFINITY;
    }
    let _ = n;
    (
        Eval {
            ssr,
            normal: jacobian.then_some((a, g)),
            vhat,
            ue: ue_out,
        },
        per_fold,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::Log;
    use crate::estimate::FitSpec;
    use crate::model::InputKind;

    fn data() -> Data {
        let n = 200;
        let t: Vec<f64> = (0..n)
            .map(|k| k as f64 * 0.1 + 0.003 * (k % 3) as f64)
            .collect();
        let log = Log {
            v: t.iter().map(|&x| 10.0 + libm::sin(x * 0.3)).collect(),
            u: t.iter()
                .map(|&x| 2000.0 + 1500.0 * libm::sin(x * 0.7))
                .collect(),
            alpha: Some(t.iter().map(|&x| 0.02 * libm::cos(x * 0.2)).collect()),
            t,
            power: None,
            input: InputKind::Torque { radius: 0.1 },
            warnings: vec![],
        };
        Data::new(&log, false, &FitSpec::default()).unwrap()
    }

    #[test]
    fn invert_power_is_the_inverse_of_the_energy_model() {
        use crate::estimate::energy::battery_power_for_motion;
        use crate::model::{Efficiency, InputKind, Model};
        let (thp, thn, aux) = (0.95 / 1900.0, 1.0 / (0.9 * 1900.0), 420.0);
        let mut m = Model::new(
            vec![Term::UPosOverV, Term::UNegOverV, Term::InvV, Term::One],
            vec![thp, thn, -thp * aux, -0.1],
            InputKind::Power,
        )
        .unwrap();
        m.efficiency = Efficiency::IDEAL;
        let l = PowerLosses {
            regen_fade_speed: 6.0,
            ohmic: 1000.0,
        };
        m.losses = Some(l);
        for &v in &[1.0, 3.0, 6.0, 15.0, 35.0] {
            for &r in &[-2.5, -1.0, -0.3, -0.01, 0.0, 0.2, 1.0, 3.0] {
                // P̂ at (v, R) (R = v̇ − θ_1), inverted back to R on the increasing branch.
                let p = battery_power_for_motion(&m, v, r - 0.1, 0.0);
                let rh = invert_power(p, v, thp, thn, -thp * aux, &l);
                let phi = l.regen_share(v);
                let s = if r >= 0.0 {
                    v / thp
                } else {
                    phi * v / thn.min(thp)
                };
                if s + 2.0 * 1000.0 * r > 0.0 {
                    assert!((rh - r).abs() < 1e-9, "v {v} R {r}: {rh}");
                } else {
                    // Beyond the minimum: the inverse returns the branch end R* (≥ R).
                    assert!(rh >= r - 1e-9, "v {v} R {r}: {rh}");
                }
            }
        }
        // Without losses it is the linear model θ± u±/v + θ_aux/v.
        let none = PowerLosses::default();
        for &(u, v) in &[(20_000.0, 10.0), (300.0, 2.0), (-8000.0, 7.0)] {
            let lin = (if u >= 0.0 { thp * u } else { thn * u } - thp * aux) / v;
            let rh = invert_power(u, v, thp, thn, -thp * aux, &none);
            assert!((rh - lin).abs() < 1e-9 * (1.0 + lin.abs()), "{rh} vs {lin}");
        }
    }

    #[test]
    fn sensitivities_match_finite_differences() {
        let d = data();
        let lay = Layout {
            terms: vec![Term::U, Term::One, Term::V2, Term::Alpha],
            theta: vec![2.5e-4, -0.0589, -8.06e-5, -9.81],
            free: vec![0, 1, 2, 3],
            lag: Some(1.3),
            lag_free: true,
            losses: None,
        };
        let p = vec![2.5e-4, -0.0589, -8.06e-5, -9.81, 1.3, 9.5];
        let e = simulate(&d, &lay, &p, true);
        let (a, g) = e.normal.unwrap();
        // Compare Jᵀr (gradient of ½ SSR, negated) with central differences of SSR.
        for j in 0..p.len() {
            let hstep = 1e-6 * p[j].abs().max(1e-8);
            let mut pp = p.clone();
            pp[j] += hstep;
            let sp = simulate(&d, &lay, &pp, false).ssr;
            pp[j] -= 2.0 * hstep;
            let sm = simulate(&d, &lay, &pp, false).ssr;
            let fd = -(sp - sm) / (2.0 * hstep) / 2.0;
            assert!(
                (fd - g[j]).abs() <= 1e-4 * g[j].abs().max(1e-6 * a[(j, j)].sqrt()),
                "param {j}: fd {fd} vs {}",
                g[j]
            );
        }
    }
}
