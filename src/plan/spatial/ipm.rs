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
//! t_i = σ_c μ − Δσ_aff,i Δλ_aff,i on the same factorisation. One step length serves the
//! primal and the dual variables (separate ones left the dual residual of this nonlinear
//! problem stuck near 10⁻⁷): a fraction [`IpmSettings::step_fraction`] of the way to the
//! boundary of σ, λ and of E > 0 (kept by the step, not by a row: a node near rest only costs
//! time, so no optimum sits there). Non-convex rows (power limits, a `v` term) can make H indefinite: a failed
//! factorisation is retried with δ·I added (δ from 10⁻¹⁰ of the largest diagonal, ×100 per
//! retry, eight retries).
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

use super::physics::{duration, Pair, Physics};
use super::rows::Rows;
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
}

/// One row's value, gradient, slack and multiplier, and their directions (kept together:
/// every pass over the rows reads most of them).
#[derive(Debug, Clone, Copy, Default)]
struct RowState {
    /// c(y).
    c: f64,
    /// ∂c/∂E_k (node and global rows: unused / the row's own node).
    g0: f64,
    /// ∂c/∂E_{k+1}.
    g1: f64,
    sig: f64,
    lam: f64,
    /// 1/σ.
    isig: f64,
    dsig: f64,
    dlam: f64,
    dsig_aff: f64,
    dlam_aff: f64,
}

impl RowState {
    /// Complementarity target t: 0 for the predictor, σ_c μ − Δσ_aff Δλ_aff for the corrector.
    #[inline(always)]
    fn target(&self, cor: bool, sm: f64) -> f64 {
        if cor {
            sm - self.dsig_aff * self.dlam_aff
        } else {
            0.0
        }
    }

    /// ρ = (λ c + t)/σ.
    #[inline(always)]
    fn rho(&self, cor: bool, sm: f64) -> f64 {
        (self.lam * self.c + self.target(cor, sm)) * self.isig
    }

    /// Δσ = −r_p − jd, Δλ = (λ/σ)(jd + r_p) − λ + t/σ for the row's J Δy = `jd`; lowers the
    /// step bounds `ab` to keep σ, λ above (1 − f) of their values.
    #[inline(always)]
    fn recover(&mut self, jd: f64, cor: bool, sm: f64, f: f64, ab: &mut (f64, f64)) {
        let t = self.target(cor, sm);
        let rp = self.c + self.sig;
        let ds = -rp - jd;
        let dl = (self.lam * (jd + rp) + t) * self.isig - self.lam;
        self.dsig = ds;
        self.dlam = dl;
        if ds < 0.0 {
            ab.0 = ab.0.min(-f * self.sig / ds);
        }
        if dl < 0.0 {
            ab.1 = ab.1.min(-f * self.lam / dl);
        }
    }

    /// The global rows' form of [`RowState::recover`]: Δλ = `dl` comes from the bordered
    /// system, Δσ = (t − σ(λ + Δλ))/λ from the complementarity (never multiplied by λ/σ).
    #[inline(always)]
    fn recover_dual(&mut self, dl: f64, cor: bool, sm: f64, f: f64, ab: &mut (f64, f64)) {
        let t = self.target(cor, sm);
        let ds = (t - self.sig * (self.lam + dl)) / self.lam;
        self.dsig = ds;
        self.dlam = dl;
        if ds < 0.0 {
            ab.0 = ab.0.min(-f * self.sig / ds);
        }
        if dl < 0.0 {
            ab.1 = ab.1.min(-f * self.lam / dl);
        }
    }

    #[inline(always)]
    fn affine(&self, ap: f64, ad: f64) -> f64 {
        (self.sig + ap * self.dsig) * (self.lam + ad * self.dlam)
    }

    #[inline(always)]
    fn take(&mut self, ap: f64, ad: f64) {
        self.sig += ap * self.dsig;
        self.lam += ad * self.dlam;
        self.isig = 1.0 / self.sig;
    }

    #[inline(always)]
    fn swap_affine(&mut self) {
        self.dsig_aff = self.dsig;
        self.dlam_aff = self.dlam;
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

/// Most energy pieces a segment has (drive and regeneration).
const MAX_PIECES: usize = 2;

/// The solver's state and workspaces, sized once.
pub(crate) struct Ipm<'a> {
    grid: &'a Grid,
    ph: &'a Physics,
    rows: &'a Rows,
    cap: &'a [f64],
    free: Vec<bool>,
    settings: IpmSettings,
    e: Vec<f64>,
    s: Vec<f64>,
    de: Vec<f64>,
    ds: Vec<f64>,
    tau: Vec<Pair>,
    work: Vec<Pair>,
    /// prefix sums of τ: t_j
    times: Vec<f64>,
    seg: Vec<RowState>,
    /// one per node: E/E_lim − 1 ≤ 0 (pinned nodes: inert); E > 0 is kept by the step
    node: Vec<RowState>,
    glob: Vec<RowState>,
    /// global gradients, row-major n_g × (N+1)
    gg: Vec<f64>,
    rd_e: Vec<f64>,
    rd_s: Vec<f64>,
    mag_e: Vec<f64>,
    diag: Vec<f64>,
    off: Vec<f64>,
    rhs_e: Vec<f64>,
    rhs_s: Vec<f64>,
    /// per segment: coupling of ŝ_k to E_k, E_{k+1} and its pivot
    a0: Vec<f64>,
    a1: Vec<f64>,
    piv_s: Vec<f64>,
    tri: Tridiag,
    z: Vec<f64>,
    mfac: Vec<f64>,
    gx: Vec<f64>,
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
        let inert = RowState {
            c: -1.0,
            sig: 1.0,
            isig: 1.0,
            ..RowState::default()
        };
        Ipm {
            grid,
            ph,
            rows,
            cap,
            free: fixed.iter().map(|f| f.is_none()).collect(),
            settings,
            e: (0..nn).map(|j| fixed[j].unwrap_or(0.0)).collect(),
            s: z(n),
            de: z(nn),
            ds: z(n),
            tau: vec![Pair::default(); n],
            work: vec![Pair::default(); n],
            times: z(nn),
            seg: vec![RowState::default(); rows.seg.len()],
            node: vec![inert; nn],
            glob: vec![RowState::default(); ng],
            gg: z(ng * nn),
            rd_e: z(nn),
            rd_s: z(n),
            mag_e: z(nn),
            diag: z(nn),
            off: z(nn),
            rhs_e: z(nn),
            rhs_s: z(n),
            a0: z(n),
            a1: z(n),
            piv_s: z(n),
            tri: Tridiag::new(nn),
            z: z(ng * nn),
            mfac: z(ng * ng),
            gx: z(ng),
        }
    }

    fn row_count(&self) -> usize {
        self.seg.len() + self.free.iter().filter(|f| **f).count() + self.glob.len()
    }

    /// Evaluates every row at the current point (values, gradients) and the residuals.
    fn evaluate(&mut self) -> Measures {
        let n = self.grid.segments();
        let m = self.rows.per_segment;
        let nn = n + 1;
        self.rd_e.iter_mut().for_each(|v| *v = 0.0);
        self.mag_e.iter_mut().for_each(|v| *v = 0.0);
        let (mut pinf, mut gap, mut dinf): (f64, f64, f64) = (0.0, 0.0, 0.0);
        self.times[0] = 0.0;
        for k in 0..n {
            let (dx, al) = (self.grid.dx[k], self.grid.slope[k]);
            let (e0, e1, sk) = (self.e[k], self.e[k + 1], self.s[k]);
            let t = duration(dx, e0, e1);
            let w = self.ph.work(dx, al, e0, e1, &t);
            self.tau[k] = t;
            self.work[k] = w;
            self.times[k + 1] = self.times[k] + t.v;
            let (mut r0, mut r1, mut m0, mut m1, mut rs) = (0.0, 0.0, 0.0, 0.0, 1.0);
            let defs = &self.rows.seg[k * m..(k + 1) * m];
            for (st, r) in self.seg[k * m..(k + 1) * m].iter_mut().zip(defs) {
                st.c = r.p * w.v + r.q * t.v + r.l0 * e0 + r.l1 * e1 + r.cs * sk + r.r;
                st.g0 = r.p * w.d0 + r.q * t.d0 + r.l0;
                st.g1 = r.p * w.d1 + r.q * t.d1 + r.l1;
                let (a, b) = (st.lam * st.g0, st.lam * st.g1);
                r0 += a;
                r1 += b;
                m0 += a.abs();
                m1 += b.abs();
                rs += st.lam * r.cs;
                pinf = pinf.max((st.c + st.sig).abs());
                gap += st.sig * st.lam;
            }
            self.rd_e[k] += r0;
            self.rd_e[k + 1] += r1;
            self.mag_e[k] += m0;
            self.mag_e[k + 1] += m1;
            self.rd_s[k] = rs;
            dinf = dinf.max(rs.abs());
        }
        for j in 0..nn {
            if !self.free[j] {
                continue;
            }
            let ic = 1.0 / self.cap[j];
            let x = self.e[j] * ic;
            let up = &mut self.node[j];
            up.c = x - 1.0;
            up.g0 = ic;
            self.rd_e[j] += up.lam * ic;
            self.mag_e[j] += up.lam * ic;
            pinf = pinf.max((up.c + up.sig).abs());
            gap += up.lam * up.sig;
        }
        let ts = self.rows.time_scale;
        for (g, row) in self.rows.global.iter().enumerate() {
            let f = row.sign / ts;
            let st = &mut self.glob[g];
            st.c = f * self.times[row.end] + row.r;
            pinf = pinf.max((st.c + st.sig).abs());
            gap += st.sig * st.lam;
            let l = st.lam;
            let gr = &mut self.gg[g * nn..(g + 1) * nn];
            #[allow(clippy::needless_range_loop)]
            for j in 0..nn {
                let mut d = 0.0;
                if self.free[j] {
                    if j >= 1 && j - 1 < row.end {
                        d += self.tau[j - 1].d1;
                    }
                    if j < row.end {
                        d += self.tau[j].d0;
                    }
                }
                gr[j] = f * d;
                self.rd_e[j] += l * gr[j];
                self.mag_e[j] += (l * gr[j]).abs();
            }
        }
        for j in 0..nn {
            if self.free[j] {
                dinf = dinf.max(self.rd_e[j].abs() / (1.0 + self.mag_e[j]));
            } else {
                self.rd_e[j] = 0.0;
            }
        }
        Measures {
            pinf,
            dinf,
            gap,
            f: self.s.iter().sum(),
        }
    }

    /// Builds and factors the reduced matrix (tridiagonal part, Woodbury factors) with the
    /// regularisation `delta` on free diagonals; `false` when the factorisation fails.
    fn factor(&mut self, delta: f64) -> bool {
        let n = self.grid.segments();
        let m = self.rows.per_segment;
        let nn = n + 1;
        self.diag.iter_mut().for_each(|v| *v = 0.0);
        self.off.iter_mut().for_each(|v| *v = 0.0);
        let ts = self.rows.time_scale;
        for k in 0..n {
            let (t, w) = (self.tau[k], self.work[k]);
            // Hessian of the Lagrangian on (E_k, E_{k+1}), the limit rows' D g gᵀ, and the
            // energy pieces with ŝ_k eliminated in the cancellation-free form
            // Σ_{i<j} D_i D_j/ΣD (g_i − g_j)(g_i − g_j)ᵀ
            let (mut h00, mut h01, mut h11) = (0.0, 0.0, 0.0);
            let (mut a0s, mut a1s, mut ass) = (0.0, 0.0, 0.0);
            let mut pieces = [(0.0, 0.0, 0.0); MAX_PIECES];
            let mut np = 0;
            let defs = &self.rows.seg[k * m..(k + 1) * m];
            for (st, r) in self.seg[k * m..(k + 1) * m].iter().zip(defs) {
                let (cp, cq) = (st.lam * r.p, st.lam * r.q);
                h00 += cp * w.h00 + cq * t.h00;
                h01 += cp * w.h01 + cq * t.h01;
                h11 += cp * w.h11 + cq * t.h11;
                let dd = st.lam * st.isig;
                let (g0, g1) = (st.g0, st.g1);
                if r.cs != 0.0 && np < MAX_PIECES {
                    pieces[np] = (dd, g0, g1);
                    np += 1;
                    a0s -= dd * g0;
                    a1s -= dd * g1;
                    ass += dd;
                } else {
                    h00 += dd * g0 * g0;
                    h01 += dd * g0 * g1;
                    h11 += dd * g1 * g1;
                }
            }
            for i in 0..np {
                for j in i + 1..np {
                    let (di, gi0, gi1) = pieces[i];
                    let (dj, gj0, gj1) = pieces[j];
                    let f = di * dj / ass;
                    let (e0, e1) = (gi0 - gj0, gi1 - gj1);
                    h00 += f * e0 * e0;
                    h01 += f * e0 * e1;
                    h11 += f * e1 * e1;
                }
            }
            for (g, row) in self.rows.global.iter().enumerate() {
                if k < row.end {
                    let f = self.glob[g].lam * row.sign / ts;
                    h00 += f * t.h00;
                    h01 += f * t.h01;
                    h11 += f * t.h11;
                }
            }
            self.a0[k] = a0s;
            self.a1[k] = a1s;
            self.piv_s[k] = ass;
            self.diag[k] += h00;
            self.off[k] += h01;
            self.diag[k + 1] += h11;
        }
        for j in 0..nn {
            if self.free[j] {
                let u = &self.node[j];
                let ic = 1.0 / self.cap[j];
                self.diag[j] += u.lam * u.isig * ic * ic + delta;
            } else {
                self.diag[j] = 1.0;
                self.off[j] = 0.0;
                if j > 0 {
                    self.off[j - 1] = 0.0;
                }
            }
        }
        if !self.tri.factor(&self.diag, &self.off) {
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
                let dot: f64 = (0..nn)
                    .map(|j| self.gg[a * nn + j] * self.z[b * nn + j])
                    .sum();
                self.mfac[a * ng + b] = dot;
            }
            let st = &self.glob[a];
            self.mfac[a * ng + a] += st.sig / st.lam;
        }
        cholesky(&mut self.mfac, ng)
    }

    /// Solves for the direction with complementarity targets t_i = 0 (predictor, `None`) or
    /// σ_c μ − Δσ_aff,i Δλ_aff,i (corrector, `Some(σ_c μ)`), writing Δy and every row's
    /// Δσ, Δλ; returns the longest primal and dual steps keeping σ, λ above (1 − `frac`) of
    /// their values.
    fn direction(&mut self, corrector: Option<f64>, frac: f64) -> (f64, f64) {
        let n = self.grid.segments();
        let m = self.rows.per_segment;
        let nn = n + 1;
        let (cor, sm) = (corrector.is_some(), corrector.unwrap_or(0.0));
        // right-hand side −r_d − Jᵀρ with ŝ eliminated
        for k in 0..n {
            let mut rs = -self.rd_s[k];
            let (mut r0, mut r1) = (0.0, 0.0);
            let defs = &self.rows.seg[k * m..(k + 1) * m];
            for (st, r) in self.seg[k * m..(k + 1) * m].iter().zip(defs) {
                let rho = st.rho(cor, sm);
                r0 += st.g0 * rho;
                r1 += st.g1 * rho;
                rs -= r.cs * rho;
            }
            self.rhs_s[k] = rs;
            let q = rs / self.piv_s[k];
            self.rhs_e[k] = if k == 0 { -self.rd_e[0] } else { self.rhs_e[k] };
            self.rhs_e[k] -= r0 + self.a0[k] * q;
            self.rhs_e[k + 1] = -self.rd_e[k + 1] - r1 - self.a1[k] * q;
        }
        for j in 0..nn {
            if self.free[j] {
                self.rhs_e[j] -= self.node[j].rho(cor, sm) / self.cap[j];
            }
        }
        let ng = self.glob.len();
        for j in 0..nn {
            if !self.free[j] {
                self.rhs_e[j] = 0.0;
            }
        }
        self.de.copy_from_slice(&self.rhs_e);
        self.tri.solve(&mut self.de);
        if ng > 0 {
            for g in 0..ng {
                let st = &self.glob[g];
                let h = -st.c - st.target(cor, sm) / st.lam;
                self.gx[g] = (0..nn)
                    .map(|j| self.gg[g * nn + j] * self.de[j])
                    .sum::<f64>()
                    - h;
            }
            cholesky_solve(&self.mfac, ng, &mut self.gx);
            for g in 0..ng {
                let c = self.gx[g];
                for j in 0..nn {
                    self.de[j] -= self.z[g * nn + j] * c;
                }
            }
        }
        let mut ab = (1.0f64, 1.0f64);
        for k in 0..n {
            self.ds[k] = (self.rhs_s[k] - self.a0[k] * self.de[k] - self.a1[k] * self.de[k + 1])
                / self.piv_s[k];
            let (d0, d1, dsk) = (self.de[k], self.de[k + 1], self.ds[k]);
            let defs = &self.rows.seg[k * m..(k + 1) * m];
            for (st, r) in self.seg[k * m..(k + 1) * m].iter_mut().zip(defs) {
                let jd = st.g0 * d0 + st.g1 * d1 + r.cs * dsk;
                st.recover(jd, cor, sm, frac, &mut ab);
            }
        }
        for j in 0..nn {
            if self.free[j] {
                let x = self.de[j] / self.cap[j];
                self.node[j].recover(x, cor, sm, frac, &mut ab);
                // E > 0 is kept by the step, not by a row: speeds near 0 only cost time
                if self.de[j] < 0.0 {
                    ab.0 = ab.0.min(-frac * self.e[j] / self.de[j]);
                }
            }
        }
        for g in 0..ng {
            self.glob[g].recover_dual(self.gx[g], cor, sm, frac, &mut ab);
        }
        ab
    }

    /// The rows of the current point that take part (pinned nodes' rows do not).
    fn active_rows(&mut self) -> impl Iterator<Item = &mut RowState> {
        let free = &self.free;
        self.seg
            .iter_mut()
            .chain(
                self.node
                    .iter_mut()
                    .enumerate()
                    .filter(move |(i, _)| free[*i])
                    .map(|(_, r)| r),
            )
            .chain(self.glob.iter_mut())
    }

    /// Starts from node energies `e0` (fixed nodes keep their values): ŝ a margin above the
    /// largest piece, σ = max(−c, floor), λ = μ₀/σ, with (margin, floor, μ₀) = 10⁻¹ cold and
    /// 10⁻² from a warm start (measured on case A sweeps at 5, 10 and 20 m: the smaller
    /// values save about 10 % of the iterations; 10⁻³ costs more than it saves).
    pub fn start(&mut self, e0: &[f64], warm: bool) {
        let (floor, mu0, margin) = if warm {
            (1e-2, 1e-2, 1e-2)
        } else {
            (1e-1, 1e-1, 1e-1)
        };
        for (j, &v) in e0.iter().enumerate().take(self.e.len()) {
            if self.free[j] {
                self.e[j] = v.clamp(1e-6 * self.cap[j], self.cap[j] * (1.0 - 1e-6));
            }
        }
        self.s.iter_mut().for_each(|v| *v = 0.0);
        self.evaluate();
        let m = self.rows.per_segment;
        for k in 0..self.s.len() {
            let top = (k * m..(k + 1) * m)
                .filter(|&i| self.rows.seg[i].cs != 0.0)
                .map(|i| self.seg[i].c)
                .fold(f64::NEG_INFINITY, f64::max);
            self.s[k] = top + margin * top.abs().max(1.0);
        }
        self.evaluate();
        for st in self.active_rows() {
            st.sig = (-st.c).max(floor);
            st.lam = mu0 / st.sig;
            st.isig = 1.0 / st.sig;
        }
    }

    fn take(&mut self, a: f64) {
        for j in 0..self.e.len() {
            if self.free[j] {
                self.e[j] += a * self.de[j];
            }
        }
        for k in 0..self.s.len() {
            self.s[k] += a * self.ds[k];
        }
        for st in self.active_rows() {
            st.take(a, a);
        }
    }

    fn save_affine(&mut self) {
        for st in self.active_rows() {
            st.swap_affine();
        }
    }

    fn affine_mu(&mut self, ap: f64, ad: f64) -> f64 {
        self.active_rows().map(|st| st.affine(ap, ad)).sum()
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

    /// Runs the iterations from the current start point.
    pub fn run(mut self) -> IpmResult {
        let st = self.settings;
        let count = self.row_count() as f64;
        let mut status = IpmStatus::IterationLimit;
        let mut it = 0;
        let mut best = (f64::INFINITY, self.e.clone());
        let mut short_steps = 0;
        loop {
            let Measures { pinf, dinf, gap, f } = self.evaluate();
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
            if rel_gap < 1e-2 * st.tolerance || short_steps >= 3 {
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
            let (ap, ad) = self.direction(None, 1.0);
            let mu_aff = self.affine_mu(ap, ad) / count;
            let sc = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
            self.save_affine();
            let (ap, ad) = self.direction(Some(sc * mu), st.step_fraction);
            let a = ap.min(ad);
            short_steps = if a < 1e-3 { short_steps + 1 } else { 0 };
            self.take(a);
        }
        let e = if status == IpmStatus::Optimal && best.0 > st.tolerance {
            best.1
        } else {
            self.e
        };
        IpmResult {
            status,
            e,
            iterations: it,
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
