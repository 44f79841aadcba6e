//! A primal-dual interior-point method written for the spatial problem's structure.
//!
//! **Problem.** Variables y = (E_0 … E_N, ŝ_0 … ŝ_{N−1}) (fixed nodes pinned), objective
//! f = Σ ŝ_k, rows c_i(y) ≤ 0 of [`super::rows`]. With slacks σ > 0 and multipliers λ > 0 the
//! perturbed KKT conditions are
//!
//! ```text
//! r_d = ∇f + Σ λ_i ∇c_i = 0,   r_p = c + σ = 0,   σ_i λ_i = μ_target
//! ```
//!
//! **Newton step.** Eliminating Δσ and Δλ leaves
//! (H + Jᵀ D J) Δy = −r_d − Jᵀρ with H = Σ λ_i ∇²c_i, D = diag(λ/σ), ρ_i = (λ_i c_i + t_i)/σ_i
//! (t_i the complementarity target), then Δσ = −r_p − JΔy and Δλ = D(JΔy + r_p) − λ + t/σ.
//! Every segment row touches (E_k, E_{k+1}, ŝ_k) and every node row one E_j, so after ŝ_k is
//! eliminated per segment (its pivot Σ_pieces D_i > 0) the matrix is tridiagonal in E; the
//! global rows (final time, time windows, dense gradients G_g = ∇c_g) are kept in the bordered
//! system
//!
//! ```text
//! [ T   G     ] [Δy ]   [ b            ]
//! [ Gᵀ  −D_g⁻¹] [Δλ_g] = [ −c_g − t_g/λ_g ]
//! ```
//!
//! (T the tridiagonal matrix, b the right-hand side of the local rows), solved by
//! Δλ_g = M⁻¹(Gᵀx₀ + c_g + t_g/λ_g), Δy = x₀ − Z Δλ_g with x₀ = T⁻¹b, Z = T⁻¹G and
//! M = D_g⁻¹ + GᵀZ (one tridiagonal solve per global row, an n_g × n_g dense solve), and
//! Δσ_g = (t_g − σ_g(λ_g + Δλ_g))/λ_g. This is the Woodbury identity for T + G D_g Gᵀ, but
//! Δλ_g is never formed as D_g(GᵀΔy + r_p): the final-time row's slack falls to the rounding
//! of Σ τ_k (10⁻¹⁵ on 40 000 segments), where D_g ~ 10¹⁸ turns that rounding into multiplier
//! noise that stalls the dual residual. Work per iteration is O(N·(rows + n_g)); nothing is
//! allocated inside the loop.
//!
//! **Mehrotra predictor–corrector.** The affine direction (t = 0) gives the longest steps
//! α_p, α_d to the boundary and μ_aff; the centring σ_c = (μ_aff/μ)³; the corrector uses
//! t_i = σ_c μ − Δσ_aff,i Δλ_aff,i on the same factorisation. The primal variables (E, ŝ, σ)
//! take the step α_p and the multipliers α_d, each a fraction
//! [`IpmSettings::step_fraction`] of the way to the boundary (of σ and E > 0, and of λ; one
//! common step took 329 instead of 314 iterations on the case A sweep of 30 final times at
//! 10 m). E > 0 is kept by the step, not by a row: a node near rest only costs
//! time, so no optimum sits there). Non-convex rows (power limits, a `v` term) can make H indefinite: a failed
//! factorisation is retried with δ·I added (δ from 10⁻¹⁰ of the largest diagonal, ×100 per
//! retry, eight retries).
//!
//! **Passes.** An iteration makes three passes over the local (segment and node) rows, each
//! row 64 bytes: the evaluation (σ, λ moved along the last corrector direction, then values,
//! gradients, residuals, the tridiagonal matrix and the predictor's right-hand side b and the
//! centring one w = L(1/σ)), the predictor (its direction, step bounds, the sums that give
//! μ_aff as a quadratic in the step lengths, and p = L(Δσ_aff Δλ_aff/σ)), and the corrector's
//! step bounds, which keeps each row's corrector direction (Δσ, Δλ) for the next evaluation's
//! step. The predictor's direction is recomputed from Δy where needed (a few products), and by
//! linearity of the right-hand side L(ρ) in ρ the corrector's is b + σ_c μ·w − p. Node
//! speeds w_j = √(2E_j) and 1/w_j are computed once per node per iteration; the energy pieces
//! (cs = −1) and the other rows (cs = 0) are summed in separate loops, the pairs over a
//! segment's two nodes as one [`F2`].
//!
//! **Stop.** `optimal` when the scaled primal residual max|r_p| ≤ tol, the dual residual
//! |r_d,j| ≤ tol_dual·(1 + Σ_i |λ_i ∂c_i/∂y_j|) for every j and the complementarity σᵀλ ≤
//! tol·max(1, f) (for a convex problem this bounds the energy's relative distance to the
//! optimum by about tol); also `optimal` when the gap has fallen below 10⁻² tol, or three
//! steps in a row were shorter than 10⁻³ (a stall), without that, and
//! the best iterate so far meets the reduced tolerance on all three (the multipliers of
//! active rows lose digits as μ → 0); `iterationLimit` after
//! [`IpmSettings::max_iterations`]; `numericalError` on a non-finite value, a factorisation
//! that fails after every regularisation, or a stall above the reduced tolerance. The best
//! iterate (least max of the three measures) is returned. It never loops without bound.

use super::f2::F2;
use super::physics::{duration_at, speed_inv, Ends, Pair, Physics};
use super::rows::{Row, Rows};
use super::tridiag::Tridiag;
use crate::plan::Grid;
use serde::{Deserialize, Serialize};

/// Settings of the interior-point method (every default documented once, here).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct IpmSettings {
    /// Iteration limit (≥ 1). Default 100.
    pub max_iterations: usize,
    /// Stopping tolerance (relative gap, scaled primal and relative dual residual), in
    /// (0, 1). Default 1e-8.
    pub tolerance: f64,
    /// Dual residual tolerance (relative), in (0, 1). Default 1e-6: the condensed Newton
    /// system loses about half the digits of the multipliers of active rows as μ → 0, and the
    /// energy error it allows is of the order of the duality gap times this tolerance.
    pub tolerance_dual: f64,
    /// Fraction of the step to the boundary, in (0, 1). Default 0.995.
    pub step_fraction: f64,
    /// Reduced tolerance (0, 1) accepted as `optimal` when the iterates stall at μ below
    /// 10⁻²·`tolerance` (the best iterate is returned). Default 1e-5.
    pub tolerance_reduced: f64,
}

impl Default for IpmSettings {
    fn default() -> Self {
        IpmSettings {
            max_iterations: 100,
            tolerance: 1e-8,
            tolerance_dual: 1e-6,
            step_fraction: 0.995,
            tolerance_reduced: 1e-5,
        }
    }
}

impl IpmSettings {
    /// Checks every field (typed errors naming `ipm.<field>`).
    pub fn validate(&self) -> crate::Result<()> {
        if self.max_iterations == 0 {
            return Err(crate::Error::option(
                "ipm.maxIterations",
                "must be at least 1",
            ));
        }
        for (name, v) in [
            ("ipm.tolerance", self.tolerance),
            ("ipm.toleranceDual", self.tolerance_dual),
            ("ipm.stepFraction", self.step_fraction),
            ("ipm.toleranceReduced", self.tolerance_reduced),
        ] {
            if !(v.is_finite() && v > 0.0 && v < 1.0) {
                return Err(crate::Error::option(
                    name,
                    format!("must be in (0, 1), got {v}"),
                ));
            }
        }
        Ok(())
    }
}

/// Outcome of the interior-point method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum IpmStatus {
    /// Converged.
    Optimal,
    /// Iteration limit.
    IterationLimit,
    /// Non-finite values or a failed factorisation.
    NumericalError,
}

/// The result: node energies and the outcome.
#[derive(Debug, Clone)]
pub(crate) struct IpmResult {
    /// Outcome.
    pub status: IpmStatus,
    /// Node energies E_j.
    pub e: Vec<f64>,
    /// Iterations.
    pub iterations: usize,
    /// The last iterate's full state (a sweep's next row starts from it).
    pub state: IpmState,
}

/// The full state of an interior-point iterate: node energies, epigraph variables and every
/// row's slack and multiplier, to start a nearby problem (same grid and rows, another final
/// time) from.
#[derive(Debug, Clone)]
pub(crate) struct IpmState {
    e: Vec<f64>,
    s: Vec<f64>,
    seg: Vec<Lane>,
    node: Vec<Lane>,
    glob: Vec<Glob>,
}

impl Drop for IpmState {
    /// Its rows' buffers go back to [`SPARE_LANES`] for the next solve.
    fn drop(&mut self) {
        give_lanes(std::mem::take(&mut self.seg));
        give_lanes(std::mem::take(&mut self.node));
    }
}

thread_local! {
    /// Row buffers of finished solves, reused by the next ones on this thread: the rows are
    /// the solver's one large allocation (64 bytes a row, 0.3 MB for case A at 20 m), and a
    /// fresh one each solve costs its page faults natively (about 8 % of a case A plan).
    static SPARE_LANES: std::cell::RefCell<Vec<Vec<Lane>>> = const {
        std::cell::RefCell::new(Vec::new())
    };
}

/// Buffers kept in [`SPARE_LANES`] at most.
const SPARE_BUFFERS: usize = 4;
/// Largest buffer kept [bytes]: 4 MiB, the rows of about 13 000 segments; a larger plan's
/// buffers are freed (its solve time dwarfs the page faults, and the memory goes back to the
/// allocator for other work).
const SPARE_BYTES: usize = 4 << 20;

/// `n` copies of `fill`, in a spare buffer when there is one.
fn take_lanes(n: usize, fill: Lane) -> Vec<Lane> {
    let mut v = SPARE_LANES
        .with(|s| s.borrow_mut().pop())
        .unwrap_or_default();
    v.clear();
    v.resize(n, fill);
    v
}

/// Keeps `v` for [`take_lanes`] (up to [`SPARE_BUFFERS`]).
fn give_lanes(v: Vec<Lane>) {
    if v.capacity() > 0 && v.capacity() * std::mem::size_of::<Lane>() <= SPARE_BYTES {
        SPARE_LANES.with(|s| {
            let mut s = s.borrow_mut();
            if s.len() < SPARE_BUFFERS {
                s.push(v);
            }
        });
    }
}

/// One local row (a segment or node row): value, gradient, slack, multiplier, the slack's
/// reciprocal, the predictor's product Δσ_aff Δλ_aff and the corrector's direction (64
/// bytes; every pass reads all of it).
#[derive(Debug, Clone, Copy, Default)]
struct Lane {
    /// c(y).
    c: f64,
    /// ∂c/∂E_k (node rows: ∂c/∂E_j).
    g0: f64,
    /// ∂c/∂E_{k+1}.
    g1: f64,
    sig: f64,
    lam: f64,
    /// 1/σ.
    isig: f64,
    /// Δσ_aff Δλ_aff after the predictor; the corrector's Δσ after the corrector.
    pa: f64,
    /// The corrector's Δλ.
    dl: f64,
}

impl Lane {
    /// (Δσ, Δλ) for the row's JΔy = `jd` and complementarity target `t`.
    #[inline(always)]
    fn dir(&self, jd: f64, t: f64) -> (f64, f64) {
        let rp = self.c + self.sig;
        (-rp - jd, (self.lam * (jd + rp) + t) * self.isig - self.lam)
    }

    /// Moves σ, λ by `a` along the direction of `jd`, `t`.
    #[inline(always)]
    fn advance(&mut self, a: (f64, f64)) {
        self.step(a);
        self.isig = 1.0 / self.sig;
    }

    /// Moves σ, λ by `a` = (α_p, α_d) along the corrector's direction, stored by
    /// [`Ipm::corrector`], without updating 1/σ (the caller does, for several rows at once).
    #[inline(always)]
    fn step(&mut self, a: (f64, f64)) {
        self.sig += a.0 * self.pa;
        self.lam += a.1 * self.dl;
    }

    /// Keeps the corrector's direction for [`Lane::step`] (Δσ_aff Δλ_aff is not needed
    /// after the corrector).
    #[inline(always)]
    fn keep(&mut self, ds: f64, dl: f64) {
        self.pa = ds;
        self.dl = dl;
    }

    #[inline(always)]
    fn set(&mut self, sig: f64, lam: f64) {
        self.sig = sig;
        self.lam = lam;
        self.isig = 1.0 / sig;
    }
}

/// A global row's value, slack, multiplier and direction (few rows: all stored).
#[derive(Debug, Clone, Copy, Default)]
struct Glob {
    c: f64,
    sig: f64,
    lam: f64,
    dsig: f64,
    dlam: f64,
    /// Δσ_aff Δλ_aff.
    pa: f64,
}

/// The largest ratios −Δσ/σ, −Δλ/λ (and −ΔE/E) of a direction: the step to the boundary is
/// 1/ratio.
#[derive(Debug, Clone, Copy, Default)]
struct Bound {
    p: f64,
    d: f64,
}

impl Bound {
    #[inline(always)]
    fn lane(&mut self, l: &Lane, ds: f64, dl: f64) {
        self.p = larger(self.p, -ds * l.isig);
        // −Δλ/λ > d, compared without the division (λ > 0); divides only when the bound grows
        if -dl > self.d * l.lam {
            self.d = -dl / l.lam;
        }
    }

    /// The primal and dual step lengths keeping a fraction `f` of the distance to the boundary,
    /// at most 1.
    fn steps(&self, f: f64) -> (f64, f64) {
        (f / larger(self.p, f), f / larger(self.d, f))
    }
}

/// The predictor's sums Σσ Δλ, Σλ Δσ, Σ Δσ Δλ (μ_aff is a quadratic in the step lengths).
#[derive(Debug, Clone, Copy, Default)]
struct Affine {
    sl: f64,
    ls: f64,
    ss: f64,
}

impl Affine {
    #[inline(always)]
    fn add(&mut self, sig: f64, lam: f64, ds: f64, dl: f64) -> f64 {
        let pa = ds * dl;
        self.sl += sig * dl;
        self.ls += lam * ds;
        self.ss += pa;
        pa
    }
}

/// A right-hand side in the eliminated form: node part `e` (N + 1) and segment part `s` (N).
struct Rhs {
    e: Vec<f64>,
    s: Vec<f64>,
}

impl Rhs {
    fn new(n: usize) -> Rhs {
        Rhs {
            e: vec![0.0; n + 1],
            s: vec![0.0; n],
        }
    }

    /// Adds the segment sums (Σ ρ g0, Σ ρ g1, Σ ρ cs) of one segment with ŝ_k eliminated: the
    /// segment part is −Σ cs ρ, the node parts −Σ g ρ − a·(segment part)/pivot. Segment k
    /// writes node k+1 first (`first`: node k too).
    #[inline(always)]
    fn add_segment(&mut self, k: usize, sums: [f64; 3], a0: f64, a1: f64, ipiv: f64, first: bool) {
        let rs = -sums[2];
        let q = rs * ipiv;
        self.s[k] = rs;
        if first {
            self.e[k] = 0.0;
        }
        self.e[k] -= sums[0] + a0 * q;
        self.e[k + 1] = -sums[1] - a1 * q;
    }
}

/// Convergence measures at one iterate.
#[derive(Debug, Clone, Copy)]
struct Measures {
    pinf: f64,
    dinf: f64,
    gap: f64,
    f: f64,
}

/// max(a, b) as a compare and select (`f64::max` is a call to `fmax` in wasm); a NaN `a`
/// propagates.
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// The complementarity σλ a start from a nearby problem's state ([`Ipm::start_from`]) is
/// centred at (not a user setting: the public [`IpmSettings`] stay as they are). Measured on
/// the case A sweep of 30 final times at 10 m (slowdowns 0 … 29 %), iterations in all: 329 at
/// 10⁻², against 456 from the node speeds alone; 3·10⁻³ 341, 3·10⁻² 351, 10⁻¹ 389, 10⁻³ 401,
/// 10⁻⁴ 565 (the rows near T_min change their active rows, which a start close to the old
/// boundary resists). Starting instead from an earlier, better centred iterate of the previous
/// row as it was (kept when its relative gap fell below 10⁻² … 10⁻⁴) took 328 … 640, and at the
/// smaller gaps some rows ended at the reduced tolerance with a visibly different energy.
const WARM_MU: f64 = 1e-2;

/// What a start point [`Ipm::start`] is: how far its slacks and multipliers are centred.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Start {
    /// A point that says nothing of the solution (the greatest profile scaled to T_f, a
    /// point inside the windows).
    Cold,
    /// The node speeds of a nearby plan (another final time or limit): its E only.
    Speeds,
    /// A point already close to the solution (the convex–concave rounds).
    Near,
}

impl Start {
    /// The margin of ŝ above the largest piece, the slack floor and μ₀ (one value for all
    /// three): 10⁻¹ cold, 3·10⁻² from node speeds, 10⁻² near. Measured on case A at 20 m,
    /// re-planned at 1.01 T_f from the plan at T_f, T_f/T_min − 1 = 1, 5, 10, 12.8, 20 and
    /// 30 %: from node speeds 12, 14, 13, 11, 10, 9 iterations at 3·10⁻² against 13, 15, 15,
    /// 12, 13, 11 cold (10⁻¹: 13, 13, 13, 12, 11, 10; 2·10⁻²: 14, 14, 13, 11, 11, 8; 5·10⁻²
    /// 12, 13, 13, 16, 11, 9); the convex–concave rounds' 10⁻² saved about 10 % of their
    /// iterations on case A sweeps at 5, 10 and 20 m.
    fn centring(self) -> f64 {
        match self {
            Start::Cold => 1e-1,
            Start::Speeds => 3e-2,
            Start::Near => 1e-2,
        }
    }
}

/// Most energy pieces a segment has (drive and regeneration).
const MAX_PIECES: usize = 2;

/// The solver's state and workspaces, sized once.
pub(crate) struct Ipm<'a> {
    grid: &'a Grid,
    ph: &'a Physics,
    rows: &'a Rows,
    cap: &'a [f64],
    /// 1/E_lim,j
    inv_cap: Vec<f64>,
    /// the time rows' Hessian weights ([`Ipm::time_weights`])
    gl: Vec<(usize, f64)>,
    free: Vec<bool>,
    /// the pinned (fixed) nodes
    pinned: Vec<usize>,
    settings: IpmSettings,
    e: Vec<f64>,
    s: Vec<f64>,
    de: Vec<f64>,
    ds: Vec<f64>,
    /// node speeds and reciprocals (w_j, 1/w_j)
    speed: Vec<(f64, f64)>,
    tau: Vec<Pair>,
    /// prefix sums of τ: t_j
    times: Vec<f64>,
    /// segment rows, segment k at `rows.lanes(k)`
    seg: Vec<Lane>,
    /// one per node: E/E_lim − 1 ≤ 0 (pinned nodes: inert); E > 0 is kept by the step
    node: Vec<Lane>,
    glob: Vec<Glob>,
    /// global gradients, row-major n_g × (N+1)
    gg: Vec<f64>,
    rd_e: Vec<f64>,
    /// 1 + Σ λ_i cs_i per segment (the dual residual of ŝ_k)
    rd_s: Vec<f64>,
    mag_e: Vec<f64>,
    diag: Vec<f64>,
    /// the regularised diagonal (retries only)
    diag_reg: Vec<f64>,
    off: Vec<f64>,
    /// per segment: coupling of ŝ_k to E_k, E_{k+1} and its inverse pivot
    a0: Vec<f64>,
    a1: Vec<f64>,
    ipiv: Vec<f64>,
    /// the segment part of the right-hand side being solved
    rhs_s: Vec<f64>,
    /// right-hand sides: predictor (with −r_d), centring Σ 1/σ, and the predictor products
    /// Δσ_aff Δλ_aff/σ; the corrector's is b + σ_c μ·w − p
    b: Rhs,
    w: Rhs,
    p: Rhs,
    tri: Tridiag,
    z: Vec<f64>,
    mfac: Vec<f64>,
    gx: Vec<f64>,
}

/// One segment's sums over its rows in the evaluation pass.
#[derive(Debug, Clone, Copy, Default)]
struct SegSums {
    /// (Σ λ g0, Σ λ g1) (dual residual), (Σ |λ g0|, Σ |λ g1|), 1 + Σ λ cs
    r: F2,
    m: F2,
    rs: f64,
    /// Σ λ p, Σ λ q: the weights of ∇²N and ∇²τ in the Hessian of the Lagrangian
    lp: f64,
    lq: f64,
    /// Σ D g gᵀ of the rows that are not energy pieces: (h00, h01) and h11
    h: F2,
    h11: f64,
    /// (D, g0, g1) of the energy pieces
    pieces: [(f64, f64, f64); MAX_PIECES],
    np: usize,
    /// predictor right-hand side Σ ρ (g0, g1), Σ ρ cs, ρ = λc/σ, and centring Σ (g0, g1)/σ,
    /// Σ cs/σ
    b: F2,
    b2: f64,
    w: F2,
    w2: f64,
    pinf: f64,
    gap: f64,
}

impl SegSums {
    /// The sums every row adds to: the dual residual and its magnitude, the primal residual,
    /// the gap, the Hessian weights and the right-hand sides' node parts; returns ρ = λc/σ.
    #[inline(always)]
    fn common(&mut self, l: &Lane, r: &Row, g: F2) -> f64 {
        let a = F2::splat(l.lam).mul(g);
        self.r = self.r.add(a);
        self.m = self.m.add(a.abs());
        self.pinf = larger(self.pinf, (l.c + l.sig).abs());
        self.gap += l.sig * l.lam;
        self.lp += l.lam * r.p;
        let rho = l.lam * l.c * l.isig;
        self.b = self.b.add(F2::splat(rho).mul(g));
        self.w = self.w.add(F2::splat(l.isig).mul(g));
        rho
    }

    /// An energy piece (cs = −1, no time term): its ŝ parts, and its (D, g) kept for
    /// [`SegSums::block`].
    #[inline(always)]
    fn piece(&mut self, l: &Lane, r: &Row, g: F2) {
        let rho = self.common(l, r, g);
        self.rs -= l.lam;
        self.b2 -= rho;
        self.w2 -= l.isig;
        if self.np < MAX_PIECES {
            self.pieces[self.np] = (l.lam * l.isig, l.g0, l.g1);
            self.np += 1;
        }
    }

    /// Any other row (cs = 0): its time term's weight and D g gᵀ.
    #[inline(always)]
    fn row(&mut self, l: &Lane, r: &Row, g: F2) {
        self.common(l, r, g);
        self.lq += l.lam * r.q;
        let dd = l.lam * l.isig;
        self.h = self.h.add(F2::splat(dd * l.g0).mul(g));
        self.h11 += dd * l.g1 * l.g1;
    }

    /// The segment's 2 × 2 block on (E_k, E_{k+1}) with ŝ_k eliminated, in the
    /// cancellation-free form Σ_{i<j} D_i D_j/ΣD (g_i − g_j)(g_i − g_j)ᵀ for the pieces, and
    /// ŝ_k's couplings a = −Σ D g and pivot ΣD: (h00, h01, h11, a0, a1, ΣD). `gl` weighs ∇²τ
    /// for the global rows that sum this segment.
    #[inline(always)]
    fn block(&self, w: &Pair, t: &Pair, gl: f64) -> [f64; 6] {
        let lq = self.lq + gl;
        let mut h = [
            self.lp * w.h00 + lq * t.h00 + self.h.lo(),
            self.lp * w.h01 + lq * t.h01 + self.h.hi(),
            self.lp * w.h11 + lq * t.h11 + self.h11,
        ];
        let ps = &self.pieces[..self.np];
        let ass: f64 = ps.iter().map(|p| p.0).sum();
        let (mut a0, mut a1) = (0.0, 0.0);
        for (i, &(di, gi0, gi1)) in ps.iter().enumerate() {
            a0 -= di * gi0;
            a1 -= di * gi1;
            for &(dj, gj0, gj1) in &ps[i + 1..] {
                let f = di * dj / ass;
                let (e0, e1) = (gi0 - gj0, gi1 - gj1);
                h[0] += f * e0 * e0;
                h[1] += f * e0 * e1;
                h[2] += f * e1 * e1;
            }
        }
        [h[0], h[1], h[2], a0, a1, ass]
    }
}

impl<'a> Ipm<'a> {
    /// A solver for the rows of `rows` on `grid`, node caps E_lim `cap`, fixed nodes `fixed`.
    pub fn new(
        grid: &'a Grid,
        ph: &'a Physics,
        rows: &'a Rows,
        cap: &'a [f64],
        fixed: &[Option<f64>],
        settings: IpmSettings,
    ) -> Ipm<'a> {
        let n = grid.segments();
        let nn = n + 1;
        let ng = rows.global.len();
        let z = |k: usize| vec![0.0; k];
        #[cfg(debug_assertions)]
        debug_assert!(rows.all_sets().all(|r| r
            .iter()
            .enumerate()
            .all(|(i, r)| r.cs == if i < rows.pieces { -1.0 } else { 0.0 })));
        let inert = Lane {
            c: -1.0,
            sig: 1.0,
            isig: 1.0,
            ..Lane::default()
        };
        Ipm {
            grid,
            ph,
            rows,
            cap,
            inv_cap: cap.iter().map(|c| 1.0 / c).collect(),
            gl: Vec::with_capacity(ng),
            free: fixed.iter().map(|f| f.is_none()).collect(),
            pinned: (0..nn).filter(|&j| fixed[j].is_some()).collect(),
            settings,
            e: (0..nn).map(|j| fixed[j].unwrap_or(0.0)).collect(),
            s: z(n),
            de: z(nn),
            ds: z(n),
            speed: vec![(0.0, 0.0); nn],
            tau: vec![Pair::default(); n],
            times: z(nn),
            seg: take_lanes(rows.count(), inert),
            node: take_lanes(nn, inert),
            glob: vec![Glob::default(); ng],
            gg: z(ng * nn),
            rd_e: z(nn),
            rd_s: z(n),
            mag_e: z(nn),
            diag: z(nn),
            diag_reg: z(nn),
            off: z(nn),
            a0: z(n),
            a1: z(n),
            ipiv: z(n),
            rhs_s: z(n),
            b: Rhs::new(n),
            w: Rhs::new(n),
            p: Rhs::new(n),
            tri: Tridiag::new(nn),
            z: z(ng * nn),
            mfac: z(ng * ng),
            gx: z(ng),
        }
    }

    fn row_count(&self) -> usize {
        self.seg.len() + self.free.iter().filter(|f| **f).count() + self.glob.len()
    }

    /// Evaluates every row at the current point, after moving the local rows' σ, λ by
    /// `step` = (α_p, α_d) along the last corrector direction (kept in each row by
    /// [`Ipm::corrector`]), and builds the Newton system: the tridiagonal matrix with ŝ
    /// eliminated and the
    /// predictor and centring right-hand sides. Returns the convergence measures.
    fn evaluate(&mut self, step: Option<(f64, f64)>) -> Measures {
        for (sp, &e) in self.speed.iter_mut().zip(&self.e) {
            *sp = speed_inv(e);
        }
        let mut acc = Measures {
            pinf: 0.0,
            dinf: 0.0,
            gap: 0.0,
            f: 0.0,
        };
        self.segments(step, &mut acc);
        self.nodes(step, &mut acc);
        self.globals(&mut acc);
        for j in 0..self.e.len() {
            if self.free[j] {
                acc.dinf = larger(acc.dinf, self.rd_e[j].abs() / (1.0 + self.mag_e[j]));
                self.b.e[j] -= self.rd_e[j];
            }
        }
        for &j in &self.pinned {
            self.rd_e[j] = 0.0;
            self.b.e[j] = 0.0;
            self.w.e[j] = 0.0;
            self.diag[j] = 1.0;
            self.off[j] = 0.0;
            if j > 0 {
                self.off[j - 1] = 0.0;
            }
        }
        acc
    }

    /// The segment rows' part of [`Ipm::evaluate`] (one pass over them).
    fn segments(&mut self, step: Option<(f64, f64)>, acc: &mut Measures) {
        let (rows, np) = (self.rows, self.rows.pieces);
        let a = step.unwrap_or((0.0, 0.0));
        self.time_weights();
        let (mut gl, mut next) = (self.gl.iter().map(|w| w.1).sum::<f64>(), 0);
        self.times[0] = 0.0;
        for k in 0..self.s.len() {
            let (lanes, defs) = (&mut self.seg[rows.lanes(k)], rows.segment(k));
            let (dx, sk) = (self.grid.dx[k], self.s[k]);
            let (e0, e1) = (self.e[k], self.e[k + 1]);
            let ends = Ends::with_speeds(e0, e1, self.speed[k], self.speed[k + 1]);
            let t = duration_at(dx, &ends);
            let w = self.ph.work_at(dx, self.grid.slope[k], &ends, &t);
            self.tau[k] = t;
            self.times[k + 1] = self.times[k] + t.v;
            let mut sums = SegSums {
                rs: 1.0,
                ..SegSums::default()
            };
            if step.is_some() {
                // the rows' steps, then their divisions together, independent of each other
                for l in lanes.iter_mut() {
                    l.step(a);
                }
                for l in lanes.iter_mut() {
                    l.isig = 1.0 / l.sig;
                }
            }
            let (pieces, others) = lanes.split_at_mut(np);
            let (piece_defs, other_defs) = defs.split_at(np);
            // energy pieces: c = p·N − ŝ (their only coefficients, [`super::rows`])
            let (wd, td) = (F2::new(w.d0, w.d1), F2::new(t.d0, t.d1));
            for (l, r) in pieces.iter_mut().zip(piece_defs) {
                l.c = r.p * w.v - sk;
                let g = F2::splat(r.p).mul(wd);
                (l.g0, l.g1) = (g.lo(), g.hi());
                sums.piece(l, r, g);
            }
            for (l, r) in others.iter_mut().zip(other_defs) {
                l.c = r.p * w.v + r.q * t.v + r.l0 * e0 + r.l1 * e1 + r.r;
                let g = F2::splat(r.p).mul(wd).add(F2::splat(r.q).mul(td));
                let g = g.add(F2::new(r.l0, r.l1));
                (l.g0, l.g1) = (g.lo(), g.hi());
                sums.row(l, r, g);
            }
            // the curvature of the time rows that sum this segment ([`Ipm::time_weights`])
            while next < self.gl.len() && self.gl[next].0 <= k {
                gl -= self.gl[next].1;
                next += 1;
            }
            let [h00, h01, h11, a0, a1, ass] = sums.block(&w, &t, gl);
            let ipiv = 1.0 / ass;
            (self.a0[k], self.a1[k], self.ipiv[k]) = (a0, a1, ipiv);
            if k == 0 {
                (self.diag[0], self.rd_e[0], self.mag_e[0]) = (0.0, 0.0, 0.0);
            }
            self.diag[k] += h00;
            self.off[k] = h01;
            self.diag[k + 1] = h11;
            self.rd_e[k] += sums.r.lo();
            self.rd_e[k + 1] = sums.r.hi();
            self.mag_e[k] += sums.m.lo();
            self.mag_e[k + 1] = sums.m.hi();
            self.rd_s[k] = sums.rs;
            let bs = [sums.b.lo(), sums.b.hi(), sums.b2 + sums.rs];
            let ws = [sums.w.lo(), sums.w.hi(), sums.w2];
            self.b.add_segment(k, bs, a0, a1, ipiv, k == 0);
            self.w.add_segment(k, ws, a0, a1, ipiv, k == 0);
            acc.dinf = larger(acc.dinf, sums.rs.abs());
            acc.pinf = larger(acc.pinf, sums.pinf);
            acc.gap += sums.gap;
            acc.f += sk;
        }
    }

    /// The weights λ_g·sign/T_s of ∇²τ_k from the time rows that sum segment k, as (end, weight)
    /// by increasing end: a row weighs segments k < end. A lower time bound's (−τ, concave)
    /// and a tangent row's (linear) are left out, which keeps the matrix positive definite.
    fn time_weights(&mut self) {
        let ts = self.rows.time_scale;
        self.gl.clear();
        for (row, st) in self.rows.global.iter().zip(&self.glob) {
            if row.tangent.is_none() && row.sign > 0.0 {
                self.gl.push((row.end, st.lam * row.sign / ts));
            }
        }
        // by increasing end (an insertion sort: a handful of rows, and no sorting code in
        // the wasm)
        for i in 1..self.gl.len() {
            let mut j = i;
            while j > 0 && self.gl[j - 1].0 > self.gl[j].0 {
                self.gl.swap(j - 1, j);
                j -= 1;
            }
        }
    }

    /// The node rows' part of [`Ipm::evaluate`]: E_j/E_lim,j − 1 ≤ 0 for the free nodes.
    fn nodes(&mut self, step: Option<(f64, f64)>, acc: &mut Measures) {
        let a = step.unwrap_or((0.0, 0.0));
        for (j, l) in self.node.iter_mut().enumerate() {
            if !self.free[j] {
                continue;
            }
            let ic = self.inv_cap[j];
            if step.is_some() {
                l.advance(a);
            }
            l.c = self.e[j] * ic - 1.0;
            l.g0 = ic;
            self.rd_e[j] += l.lam * ic;
            self.mag_e[j] += l.lam * ic;
            self.diag[j] += l.lam * l.isig * ic * ic;
            self.b.e[j] -= ic * l.lam * l.c * l.isig;
            self.w.e[j] -= ic * l.isig;
            acc.pinf = larger(acc.pinf, (l.c + l.sig).abs());
            acc.gap += l.lam * l.sig;
        }
    }

    /// The global rows' part of [`Ipm::evaluate`]: values and dense gradients.
    fn globals(&mut self, acc: &mut Measures) {
        let nn = self.e.len();
        let ts = self.rows.time_scale;
        for (g, row) in self.rows.global.iter().enumerate() {
            let f = row.sign / ts;
            let st = &mut self.glob[g];
            let gr = &mut self.gg[g * nn..(g + 1) * nn];
            gr.fill(0.0);
            match &row.tangent {
                None => {
                    st.c = f * self.times[row.end] + row.r;
                    for (k, t) in self.tau[..row.end].iter().enumerate() {
                        gr[k] += f * t.d0;
                        gr[k + 1] += f * t.d1;
                    }
                }
                Some((c0, grad)) => {
                    let lin: f64 = c0 + grad.iter().zip(&self.e).map(|(a, b)| a * b).sum::<f64>();
                    st.c = f * lin + row.r;
                    for (gj, a) in gr.iter_mut().zip(grad) {
                        *gj = f * a;
                    }
                }
            }
            acc.pinf = larger(acc.pinf, (st.c + st.sig).abs());
            acc.gap += st.sig * st.lam;
            for &j in &self.pinned {
                gr[j] = 0.0;
            }
            let l = st.lam;
            let upto = (row.end + 1).min(nn);
            let it = self.rd_e[..upto].iter_mut().zip(&mut self.mag_e[..upto]);
            for ((rd, mag), gj) in it.zip(&gr[..upto]) {
                *rd += l * gj;
                *mag += (l * gj).abs();
            }
        }
    }

    /// Factors the matrix of the last [`Ipm::evaluate`] with `delta` added to the free
    /// diagonals, and the bordered system's M; `false` when either fails.
    fn factor(&mut self, delta: f64) -> bool {
        let nn = self.e.len();
        let ok = if delta == 0.0 {
            self.tri.factor(&self.diag, &self.off)
        } else {
            for j in 0..nn {
                self.diag_reg[j] = self.diag[j] + if self.free[j] { delta } else { 0.0 };
            }
            self.tri.factor(&self.diag_reg, &self.off)
        };
        if !ok {
            return false;
        }
        let ng = self.glob.len();
        for g in 0..ng {
            let col = &mut self.z[g * nn..(g + 1) * nn];
            col.copy_from_slice(&self.gg[g * nn..(g + 1) * nn]);
            self.tri.solve(col);
        }
        for a in 0..ng {
            for b in 0..ng {
                let (ga, zb) = (
                    &self.gg[a * nn..(a + 1) * nn],
                    &self.z[b * nn..(b + 1) * nn],
                );
                self.mfac[a * ng + b] = ga.iter().zip(zb).map(|(x, y)| x * y).sum();
            }
            let st = &self.glob[a];
            self.mfac[a * ng + a] += st.sig / st.lam;
        }
        cholesky(&mut self.mfac, ng)
    }

    fn factor_regularised(&mut self) -> bool {
        if self.factor(0.0) {
            return true;
        }
        let big = self
            .diag
            .iter()
            .fold(0.0f64, |a, b| a.max(b.abs()))
            .max(1e-300);
        let mut delta = 1e-10 * big;
        for _ in 0..8 {
            if self.factor(delta) {
                return true;
            }
            delta *= 100.0;
        }
        false
    }

    /// Solves the Newton system for the right-hand side in `de` (node part) and `rhs_s`
    /// (segment part) with the global rows' targets t_g (`None`: 0; `Some(σ_c μ)`: σ_c μ −
    /// Δσ_aff Δλ_aff), by the bordered system of the module doc; writes Δy (`de`, `ds`) and
    /// the global rows' directions.
    fn solve(&mut self, sm: Option<f64>) {
        let nn = self.e.len();
        for &j in &self.pinned {
            self.de[j] = 0.0;
        }
        self.tri.solve(&mut self.de);
        let ng = self.glob.len();
        if ng > 0 {
            let target = |st: &Glob| sm.map_or(0.0, |sm| sm - st.pa);
            for (g, st) in self.glob.iter().enumerate() {
                let gr = &self.gg[g * nn..(g + 1) * nn];
                let dot: f64 = gr.iter().zip(&self.de).map(|(a, b)| a * b).sum();
                self.gx[g] = dot + st.c + target(st) / st.lam;
            }
            cholesky_solve(&self.mfac, ng, &mut self.gx);
            for (g, st) in self.glob.iter_mut().enumerate() {
                let dl = self.gx[g];
                for (d, zj) in self.de.iter_mut().zip(&self.z[g * nn..(g + 1) * nn]) {
                    *d -= zj * dl;
                }
                st.dlam = dl;
                st.dsig = (target(st) - st.sig * (st.lam + dl)) / st.lam;
            }
        }
        for k in 0..self.ds.len() {
            let r = self.rhs_s[k] - self.a0[k] * self.de[k] - self.a1[k] * self.de[k + 1];
            self.ds[k] = r * self.ipiv[k];
        }
    }

    /// The affine (predictor) direction: its step lengths to the boundary, the sums that give
    /// μ_aff, and every row's Δσ_aff Δλ_aff with the corrector's right-hand side part `p`.
    fn predictor(&mut self) -> (f64, f64, Affine) {
        self.de.copy_from_slice(&self.b.e);
        self.rhs_s.copy_from_slice(&self.b.s);
        self.solve(None);
        let (rows, np) = (self.rows, self.rows.pieces);
        let (mut bd, mut af) = (Bound::default(), Affine::default());
        for k in 0..self.s.len() {
            let lanes = &mut self.seg[rows.lanes(k)];
            let (d0, d1, dsk) = (self.de[k], self.de[k + 1], self.ds[k]);
            let mut ps = [0.0; 3];
            for (i, l) in lanes.iter_mut().enumerate() {
                let piece = i < np;
                let jd = l.g0 * d0 + l.g1 * d1 - if piece { dsk } else { 0.0 };
                let (dsg, dl) = l.dir(jd, 0.0);
                bd.lane(l, dsg, dl);
                l.pa = af.add(l.sig, l.lam, dsg, dl);
                let q = l.pa * l.isig;
                ps[0] += q * l.g0;
                ps[1] += q * l.g1;
                if piece {
                    ps[2] -= q;
                }
            }
            let (a0, a1, ipiv) = (self.a0[k], self.a1[k], self.ipiv[k]);
            self.p.add_segment(k, ps, a0, a1, ipiv, k == 0);
        }
        for (j, l) in self.node.iter_mut().enumerate() {
            if !self.free[j] {
                self.p.e[j] = 0.0;
                continue;
            }
            let (dsg, dl) = l.dir(l.g0 * self.de[j], 0.0);
            bd.lane(l, dsg, dl);
            l.pa = af.add(l.sig, l.lam, dsg, dl);
            self.p.e[j] -= l.g0 * l.pa * l.isig;
            let iw = self.speed[j].1;
            bd.p = larger(bd.p, -2.0 * self.de[j] * iw * iw);
        }
        for st in &mut self.glob {
            st.pa = af.add(st.sig, st.lam, st.dsig, st.dlam);
            bd.p = larger(bd.p, -st.dsig / st.sig);
            bd.d = larger(bd.d, -st.dlam / st.lam);
        }
        let (ap, ad) = bd.steps(1.0);
        (ap, ad, af)
    }

    /// The corrector direction with targets t_i = `sm` − Δσ_aff,i Δλ_aff,i; its step lengths
    /// keeping a fraction `frac` of the distance to the boundary of σ, λ and E > 0.
    fn corrector(&mut self, sm: f64, frac: f64) -> (f64, f64) {
        for (j, d) in self.de.iter_mut().enumerate() {
            *d = self.b.e[j] + sm * self.w.e[j] - self.p.e[j];
        }
        for (k, r) in self.rhs_s.iter_mut().enumerate() {
            *r = self.b.s[k] + sm * self.w.s[k] - self.p.s[k];
        }
        self.solve(Some(sm));
        let (rows, np) = (self.rows, self.rows.pieces);
        let mut bd = Bound::default();
        for k in 0..self.s.len() {
            let lanes = &mut self.seg[rows.lanes(k)];
            let (d0, d1, dsk) = (self.de[k], self.de[k + 1], self.ds[k]);
            for (i, l) in lanes.iter_mut().enumerate() {
                let jd = l.g0 * d0 + l.g1 * d1 - if i < np { dsk } else { 0.0 };
                let (dsg, dl) = l.dir(jd, sm - l.pa);
                bd.lane(l, dsg, dl);
                l.keep(dsg, dl);
            }
        }
        for (j, l) in self.node.iter_mut().enumerate() {
            if self.free[j] {
                let (dsg, dl) = l.dir(l.g0 * self.de[j], sm - l.pa);
                bd.lane(l, dsg, dl);
                l.keep(dsg, dl);
                let iw = self.speed[j].1;
                bd.p = larger(bd.p, -2.0 * self.de[j] * iw * iw);
            }
        }
        for st in &self.glob {
            bd.p = larger(bd.p, -st.dsig / st.sig);
            bd.d = larger(bd.d, -st.dlam / st.lam);
        }
        bd.steps(frac)
    }

    /// Starts from node energies `e0` (fixed nodes keep their values): ŝ a margin above the
    /// largest piece, σ = max(−c, floor), λ = μ₀/σ, with (margin, floor, μ₀) by what the
    /// start is ([`Start::centring`]). Without time windows, the final-time row's multiplier
    /// is then raised to the start's marginal energy per time ([`Ipm::marginal_energy`]) when
    /// that is larger: μ₀/σ
    /// (about 1 to 10) is orders of magnitude below its value at the optimum (10²–10³ on case
    /// A), and a start that far off spends its first iterations on short steps (case A at
    /// 20 m at 1.05 T_min: 16 → 13 iterations).
    pub fn start(&mut self, e0: &[f64], from: Start) {
        let v = from.centring();
        let (floor, mu0, margin) = (v, v, v);
        for (j, &v) in e0.iter().enumerate().take(self.e.len()) {
            if self.free[j] {
                self.e[j] = v.clamp(1e-6 * self.cap[j], self.cap[j] * (1.0 - 1e-6));
            }
        }
        self.s.iter_mut().for_each(|v| *v = 0.0);
        self.evaluate(None);
        let (rows, np) = (self.rows, self.rows.pieces);
        for (k, s) in self.s.iter_mut().enumerate() {
            let lanes = &self.seg[rows.lanes(k)];
            let top = lanes[..np]
                .iter()
                .map(|l| l.c)
                .fold(f64::NEG_INFINITY, f64::max);
            *s = top + margin * top.abs().max(1.0);
        }
        self.evaluate(None);
        let init = |c: f64| {
            let sig = (-c).max(floor);
            (sig, mu0 / sig)
        };
        for l in &mut self.seg {
            let (sig, lam) = init(l.c);
            l.set(sig, lam);
        }
        for (l, _) in self.node.iter_mut().zip(&self.free).filter(|(_, f)| **f) {
            let (sig, lam) = init(l.c);
            l.set(sig, lam);
        }
        for st in &mut self.glob {
            (st.sig, st.lam) = init(st.c);
        }
        // the final-time row alone: with time windows the time is also bounded node by node,
        // and the final time's share of the marginal energy is not known (the bus route 185's
        // minimum-time plan through 34 signals ended 0.5 % higher with this start)
        if self.glob.len() == 1 {
            let marginal = self.marginal_energy();
            let g = &mut self.glob[0];
            if marginal.is_finite() && marginal > g.lam {
                g.lam = marginal;
            }
        }
    }

    /// The marginal energy per time of the last evaluated point along its own ray: with
    /// F(θ) = Σ_k max(pieces) and T(θ) = Σ_k τ_k at the free node energies scaled by θ, the
    /// multiplier −T_s F'(1)/T'(1) that the final-time row (T/T_s − 1 ≤ 0) would need for the
    /// Lagrangian to be stationary along the ray. F' and T' are the directional derivatives
    /// Σ ∂/∂E_j · E_j over the free nodes, from the largest piece's gradient and ∇τ of
    /// [`Ipm::evaluate`]. Not finite when the ray does not change the time (every node fixed).
    fn marginal_energy(&self) -> f64 {
        let np = self.rows.pieces;
        let (mut df, mut dt) = (0.0, 0.0);
        for k in 0..self.s.len() {
            let lanes = &self.seg[self.rows.lanes(k)][..np];
            let top = lanes
                .iter()
                .fold(&lanes[0], |a, l| if l.c > a.c { l } else { a });
            let (e0, e1) = (self.ray_part(k), self.ray_part(k + 1));
            df += top.g0 * e0 + top.g1 * e1;
            dt += self.tau[k].d0 * e0 + self.tau[k].d1 * e1;
        }
        -self.rows.time_scale * df / dt
    }

    /// E_j when node j is free (it moves along the ray), else 0.
    fn ray_part(&self, j: usize) -> f64 {
        if self.free[j] {
            self.e[j]
        } else {
            0.0
        }
    }

    /// Starts from the state `st` of a nearby problem (the same grid and rows at another final
    /// time): its E and ŝ, every row's multiplier λ* kept, and σ, λ centred at μ₀ =
    /// [`WARM_MU`] where the row allows it: σ = max(−c, μ₀/λ*),
    /// λ = max(λ*, μ₀/σ) (an active row keeps its multiplier and gets the slack μ₀/λ*, an
    /// inactive one keeps its slack and gets the multiplier μ₀/σ). `false` (nothing changed)
    /// when the state's sizes do not match.
    pub fn start_from(&mut self, st: &IpmState) -> bool {
        let sizes = (st.e.len(), st.s.len(), st.seg.len(), st.glob.len());
        if sizes != (self.e.len(), self.s.len(), self.seg.len(), self.glob.len()) {
            return false;
        }
        for (j, &v) in st.e.iter().enumerate() {
            if self.free[j] {
                self.e[j] = v.clamp(1e-6 * self.cap[j], self.cap[j] * (1.0 - 1e-6));
            }
        }
        self.s.copy_from_slice(&st.s);
        self.evaluate(None);
        let mu0 = WARM_MU;
        let init = |c: f64, lam: f64| {
            let sig = larger(-c, mu0 / larger(lam, mu0));
            (sig, larger(lam, mu0 / sig))
        };
        for (l, old) in self.seg.iter_mut().zip(&st.seg) {
            let (sig, lam) = init(l.c, old.lam);
            l.set(sig, lam);
        }
        let free = self.free.iter();
        for ((l, old), _) in self
            .node
            .iter_mut()
            .zip(&st.node)
            .zip(free)
            .filter(|x| *x.1)
        {
            let (sig, lam) = init(l.c, old.lam);
            l.set(sig, lam);
        }
        for (g, old) in self.glob.iter_mut().zip(&st.glob) {
            (g.sig, g.lam) = init(g.c, old.lam);
        }
        true
    }

    /// Moves E, ŝ and the global rows by `a` (the local rows move in the next
    /// [`Ipm::evaluate`]).
    fn take(&mut self, (a, ad): (f64, f64)) {
        for ((e, d), free) in self.e.iter_mut().zip(&self.de).zip(&self.free) {
            if *free {
                *e += a * d;
            }
        }
        for (s, d) in self.s.iter_mut().zip(&self.ds) {
            *s += a * d;
        }
        for st in &mut self.glob {
            st.sig += a * st.dsig;
            st.lam += ad * st.dlam;
        }
    }

    /// Runs the iterations from the current start point.
    pub fn run(mut self) -> IpmResult {
        let st = self.settings;
        let count = self.row_count() as f64;
        let mut status = IpmStatus::IterationLimit;
        let mut it = 0;
        let mut best = (f64::INFINITY, self.e.clone());
        let mut short_steps = 0;
        let mut a_last = 0.0;
        let mut step = None;
        loop {
            let Measures { pinf, dinf, gap, f } = self.evaluate(step);
            if !(dinf.is_finite() && pinf.is_finite() && gap.is_finite() && f.is_finite()) {
                status = IpmStatus::NumericalError;
                break;
            }
            let rel_gap = gap / f.abs().max(1.0);
            let score = pinf
                .max(rel_gap)
                .max(dinf * st.tolerance / st.tolerance_dual);
            if score < best.0 {
                best.0 = score;
                best.1.copy_from_slice(&self.e);
            }
            if pinf <= st.tolerance && dinf <= st.tolerance_dual && rel_gap <= st.tolerance {
                status = IpmStatus::Optimal;
                break;
            }
            let mu = gap / count;
            // a gap far below the tolerance ends the run unless the rows are still being met
            // (nonlinear rows: the linearised slacks leave a residual that full steps remove)
            let converging = pinf > st.tolerance && a_last > 0.5;
            if (rel_gap < 1e-2 * st.tolerance && !converging) || short_steps >= 3 {
                status = if best.0 <= st.tolerance_reduced {
                    IpmStatus::Optimal
                } else {
                    IpmStatus::NumericalError
                };
                break;
            }
            if it == st.max_iterations {
                break;
            }
            it += 1;
            if !self.factor_regularised() {
                status = IpmStatus::NumericalError;
                break;
            }
            let (ap, ad, af) = self.predictor();
            let mu_aff = (gap + ad * af.sl + ap * af.ls + ap * ad * af.ss) / count;
            let sc = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
            // the centring target never below a small share of the tolerance's gap: a target
            // of 1e-40 on a converged gap while the rows are still being met makes the
            // system singular in its multipliers
            let target = (sc * mu).max(1e-3 * st.tolerance * f.abs().max(1.0) / count);
            let (ap, ad) = self.corrector(target, st.step_fraction);
            let a = ap.min(ad);
            short_steps = if a < 1e-3 { short_steps + 1 } else { 0 };
            a_last = a;
            self.take((ap, ad));
            step = Some((ap, ad));
        }
        let e = if status == IpmStatus::Optimal && best.0 > st.tolerance {
            best.1
        } else {
            self.e.clone()
        };
        IpmResult {
            status,
            e,
            iterations: it,
            state: IpmState {
                e: self.e,
                s: self.s,
                seg: self.seg,
                node: self.node,
                glob: self.glob,
            },
        }
    }
}

/// In-place Cholesky of a dense symmetric n × n matrix (row-major, lower triangle used);
/// `false` when not positive definite.
fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut v = a[i * n + j];
            for k in 0..j {
                v -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = v / d;
        }
    }
    true
}

/// Solves L Lᵀ x = b in place with the factor of [`cholesky`].
fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut v = b[i];
        for k in 0..i {
            v -= l[i * n + k] * b[k];
        }
        b[i] = v / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut v = b[i];
        for k in i + 1..n {
            v -= l[k * n + i] * b[k];
        }
        b[i] = v / l[i * n + i];
    }
}
