//! The minimum-time profile of the spatial formulation: the greatest feasible E.
//!
//! Every segment constraint except the energy pieces either bounds E_{k+1} from above given
//! E_k (acceleration, upper input and power limits, increasing in E_{k+1}) or E_k given
//! E_{k+1} (braking, lower limits, increasing in E_k); with bounds that are increasing
//! functions of the other node, the feasible set is closed under the element-wise maximum,
//! so it has a greatest element E^max, and since every τ_k decreases in both of its nodes,
//! E^max minimises every partial time Σ_{k<m} τ_k at once: T_min = Σ τ_k(E^max), and
//! t^min_m = Σ_{k<m} τ_k(E^max) is the earliest time any feasible plan passes node m.
//!
//! It is found by passes: start from the node limits (fixed nodes at their speed), a forward
//! pass lowers E_{k+1} to the largest value segment k allows from E_k, a backward pass lowers
//! E_k to the largest value from which segment k can brake to E_{k+1}; passes repeat until
//! nothing moves (affine models: two passes). Each bound is closed form for rows affine in E
//! and a bisection otherwise (power rows, `v` and `1/v` terms, where monotonicity holds on the
//! speeds of road vehicles rather than by construction: then E^max is feasible and, where the
//! assumption fails, a slightly conservative T_min).
//!
//! Failure mode: a fixed node (start, end, stop) that cannot be reached or left, or a segment
//! no speed can cross within the limits, is [`Error::InvalidRoute`] naming the position.

use super::physics::{duration, Physics};
use super::rows::{Row, Rows, Side};
use crate::plan::Grid;
use crate::{Error, Result};

/// Value of a row at (e0, e1), without the ŝ part.
#[inline]
pub(crate) fn row_value(row: &Row, ph: &Physics, dx: f64, alpha: f64, e0: f64, e1: f64) -> f64 {
    let tau = duration(dx, e0, e1);
    let n = ph.work(dx, alpha, e0, e1, &tau);
    row_value_of(row, n.v, tau.v, e0, e1)
}

/// [`row_value`] from the segment's work `n` and duration `tau` (shared by its rows).
#[inline]
pub(crate) fn row_value_of(row: &Row, n: f64, tau: f64, e0: f64, e1: f64) -> f64 {
    // skip absent terms: at rest on both nodes τ = ∞, and 0·∞ would be NaN
    let term = |c: f64, v: f64| if c == 0.0 { 0.0 } else { c * v };
    term(row.p, n) + term(row.q, tau) + row.l0 * e0 + row.l1 * e1 + row.r
}

const SLACK: f64 = 1e-12;

/// Largest value in [0, cap] of the free node of segment k for which every row of `side`
/// holds, the other node fixed at `other`; `None` when not even 0 works.
fn bound(
    rows: &[Row],
    ph: &Physics,
    dx: f64,
    alpha: f64,
    other: f64,
    cap: f64,
    side: Side,
) -> Option<f64> {
    let at = |x: f64| {
        if side == Side::Upper {
            (other, x)
        } else {
            (x, other)
        }
    };
    let mut best = cap;
    let c0 = ph.one + ph.alpha * alpha + ph.alpha2 * alpha * alpha;
    let mut nonlinear = false;
    for r in rows.iter().filter(|r| r.side == side) {
        if r.q != 0.0 || (r.p != 0.0 && !ph.affine()) {
            nonlinear = true;
            continue;
        }
        // c = A x + B with x the free node
        let (a, b) = if side == Side::Upper {
            (
                r.p * (1.0 - dx * ph.v2) + r.l1,
                r.p * ((-1.0 - dx * ph.v2) * other - dx * c0) + r.l0 * other + r.r,
            )
        } else {
            (
                r.p * (-1.0 - dx * ph.v2) + r.l0,
                r.p * ((1.0 - dx * ph.v2) * other - dx * c0) + r.l1 * other + r.r,
            )
        };
        if a > 0.0 {
            best = best.min(-b / a);
        } else if b > SLACK {
            return None;
        }
    }
    if best < -SLACK * cap.max(1.0) {
        return None;
    }
    best = best.max(0.0);
    if !nonlinear {
        return Some(best);
    }
    let ok = |x: f64| {
        let (e0, e1) = at(x);
        rows.iter()
            .filter(|r| r.side == side && (r.q != 0.0 || r.p != 0.0))
            .all(|r| row_value(r, ph, dx, alpha, e0, e1) <= SLACK)
    };
    if ok(best) {
        return Some(best);
    }
    // the least speed tried: the segment must move (both nodes at rest take forever)
    let floor = 1e-12 * best.max(1e-300);
    if !ok(floor) {
        return None;
    }
    let (mut lo, mut hi) = (floor, best);
    while hi - lo > 1e-14 * best.max(1e-300) {
        let m = 0.5 * (lo + hi);
        if ok(m) {
            lo = m;
        } else {
            hi = m;
        }
    }
    Some(lo)
}

/// The greatest feasible E (node energies) and the node bounds it starts from.
pub(crate) fn greatest(
    grid: &Grid,
    ph: &Physics,
    rows: &Rows,
    cap: &[f64],
    fixed: &[Option<f64>],
) -> Result<Vec<f64>> {
    let n = grid.segments();
    let mut e: Vec<f64> = (0..=n).map(|j| fixed[j].unwrap_or(cap[j])).collect();
    let p = Passes {
        grid,
        ph,
        rows,
        cap,
        fixed,
    };
    // Affine rows settle in two passes; power rows can creep for a thousand or more (a power
    // floor also bounds a braking segment's end from below, which the passes do not see), so
    // allow up to 2 000 passes within 2·10⁶ segment visits (at least 200, as before): about
    // 2.5 s at most with bisected power rows (a 2 000-segment input of the fuzz target took
    // 5 s per call at 2 000 passes).
    let max_passes = (2e6 / n.max(1) as f64).clamp(200.0, 2000.0) as usize;
    let mut settled = false;
    for _ in 0..max_passes {
        let forward = p.pass(&mut e, Side::Upper)?;
        let backward = p.pass(&mut e, Side::Lower)?;
        if !(forward || backward) {
            settled = true;
            break;
        }
    }
    if let Some(k) = (0..n).find(|&k| e[k] <= 0.0 && e[k + 1] <= 0.0) {
        return Err(p.fail(k));
    }
    if !settled {
        p.check_unsettled(&e, max_passes)?;
    }
    Ok(e)
}

/// What the passes of [`greatest`] read.
struct Passes<'a> {
    grid: &'a Grid,
    ph: &'a Physics,
    rows: &'a Rows,
    cap: &'a [f64],
    fixed: &'a [Option<f64>],
}

impl Passes<'_> {
    /// No profile meets the limits at segment `k`.
    fn fail(&self, k: usize) -> Error {
        Error::InvalidRoute {
            index: k,
            message: format!(
                "no speed profile meets the limits near x = {:.1} m (segment {k}): the \
                 acceleration, input or power limits cannot hold the vehicle on this grade or \
                 reach the boundary speed; relax the limits",
                self.grid.x[k]
            ),
        }
    }

    /// One pass: forward (`Side::Upper`, E_{k+1} lowered to what segment k allows from E_k)
    /// or backward (`Side::Lower`, E_k lowered to what can brake to E_{k+1}); `true` when a
    /// node moved by more than 10⁻¹³ of its cap. A fixed node that would have to move is an
    /// error.
    fn pass(&self, e: &mut [f64], side: Side) -> Result<bool> {
        let n = self.grid.segments();
        let mut moved = false;
        let mut visit = |k: usize| -> Result<()> {
            let (from, to) = if side == Side::Upper {
                (k, k + 1)
            } else {
                (k + 1, k)
            };
            let r = self.rows.segment(k);
            let (dx, alpha) = (self.grid.dx[k], self.grid.slope[k]);
            let b = bound(r, self.ph, dx, alpha, e[from], self.cap[to], side)
                .ok_or_else(|| self.fail(k))?;
            if self.fixed[to].is_some() {
                if b < e[to] * (1.0 - 1e-9) - 1e-12 {
                    return Err(self.fail(k));
                }
            } else if b < e[to] {
                moved |= e[to] - b > 1e-13 * self.cap[to];
                e[to] = b;
            }
            Ok(())
        };
        if side == Side::Upper {
            (0..n).try_for_each(&mut visit)?;
        } else {
            (0..n).rev().try_for_each(&mut visit)?;
        }
        Ok(moved)
    }

    /// The last pass still moved: a row of the other side may be broken (found by the fuzz
    /// target `plan`: |a| 3.6e-4 above the limit after 200 passes). Never return that as the
    /// greatest feasible profile.
    fn check_unsettled(&self, e: &[f64], max_passes: usize) -> Result<()> {
        for k in 0..self.grid.segments() {
            let r = self.rows.segment(k);
            let (dx, al) = (self.grid.dx[k], self.grid.slope[k]);
            if r.iter().any(|row| {
                row.side != Side::Energy && row_value(row, self.ph, dx, al, e[k], e[k + 1]) > 1e-9
            }) {
                return Err(Error::InvalidRoute {
                    index: k,
                    message: format!(
                        "the minimum-time profile did not settle in {max_passes} passes near \
                         x = {:.1} m (segment {k}): the power limits interact with the \
                         acceleration limit there; relax powerMin/powerMax or change the grid \
                         spacing",
                        self.grid.x[k]
                    ),
                });
            }
        }
        Ok(())
    }
}
