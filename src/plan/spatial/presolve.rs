//! Limit rows that no profile within the node limits can make active, left out of the
//! interior-point method.
//!
//! Every profile the method may return meets 0 ≤ E_j ≤ E_lim,j (fixed nodes: E_j their value)
//! and the acceleration rows |E_{k+1} − E_k| ≤ v̇_lim Δx_k, so on segment k the pair
//! (E_k, E_{k+1}) lies in the polygon P_k = box ∩ band. When the work N_k is affine in the node
//! energies (no `v` and no `1/v` term) a row without a time term (q = 0: the acceleration, a
//! force or torque limit) is affine in (E_k, E_{k+1}) too, and its largest value over P_k is at
//! one of P_k's corners. A row whose largest value there is below −[`MARGIN`] is met with room
//! to spare by every such profile: the problem without it has the same feasible set and the
//! same solution, with less work per iteration (case A: most torque limit rows, whose
//! |u| ≤ 4 000 N·m only binds on grades beyond about 1 %; its sweep of 30 final times at 10 m
//! went from 149 to 127 ms natively).
//!
//! Rows with a time term (power limits, the limits of a power input) and models whose work is
//! not affine keep every row. The energy pieces are always kept. The plan's reported
//! violation is still measured on every row.

use super::greatest::row_value_of;
use super::physics::{Ends, Pair, Physics};
use super::rows::{Row, Rows};
use crate::plan::Grid;

/// A row is left out when its largest value over P_k is below −MARGIN (rows are scaled to
/// values of order 1 at their limit).
pub const MARGIN: f64 = 1e-6;

/// The rows without those the module doc proves inactive; `rows` itself when the model's work
/// is not affine.
pub(crate) fn without_inactive(
    grid: &Grid,
    ph: &Physics,
    rows: &Rows,
    cap: &[f64],
    fixed: &[Option<f64>],
    accel_max: f64,
) -> Rows {
    if !ph.affine() {
        return rows.clone();
    }
    let range = |j: usize| fixed[j].map_or((0.0, cap[j]), |v| (v, v));
    rows.without(|k, r| {
        if r.q != 0.0 || is_acceleration(r) {
            return false;
        }
        let (dx, alpha) = (grid.dx[k], grid.slope[k]);
        let mut most = f64::NEG_INFINITY;
        for (e0, e1) in corners(range(k), range(k + 1), accel_max * dx)
            .into_iter()
            .flatten()
        {
            // affine work: no node speeds and no duration needed
            let ends = Ends {
                e0,
                e1,
                ..Ends::default()
            };
            let n = ph.work_at(dx, alpha, &ends, &Pair::default()).v;
            let c = row_value_of(r, n, 0.0, e0, e1);
            most = if c > most { c } else { most };
        }
        most.is_finite() && most < -MARGIN
    })
}

/// Whether a row is one of the acceleration rows: they define the band, so their largest value
/// over P_k is 0 and they are never left out (skipped rather than evaluated).
fn is_acceleration(r: &Row) -> bool {
    r.p == 0.0 && r.q == 0.0 && r.cs == 0.0 && (r.l0 != 0.0 || r.l1 != 0.0)
}

/// The corners of P = [a0, b0] × [a1, b1] ∩ {|E1 − E0| ≤ w}: of the box corners and the
/// points where the band's edges E1 = E0 ± w cross the box's edges, those inside P (a convex
/// polygon's vertices are among them); `None` for the others.
fn corners((a0, b0): (f64, f64), (a1, b1): (f64, f64), w: f64) -> [Option<(f64, f64)>; 12] {
    let tol = 1e-12 * (b0.abs() + b1.abs() + w).max(1.0);
    let candidates = [
        (a0, a1),
        (a0, b1),
        (b0, a1),
        (b0, b1),
        (a0, a0 + w),
        (b0, b0 + w),
        (a1 - w, a1),
        (b1 - w, b1),
        (a0, a0 - w),
        (b0, b0 - w),
        (a1 + w, a1),
        (b1 + w, b1),
    ];
    candidates.map(|(e0, e1)| {
        let inside = e0 >= a0 - tol
            && e0 <= b0 + tol
            && e1 >= a1 - tol
            && e1 <= b1 + tol
            && (e1 - e0).abs() <= w + tol;
        inside.then_some((e0, e1))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_corners_of_a_box_cut_by_a_band_are_its_vertices() {
        // [0, 10] × [0, 10] with |E1 − E0| ≤ 4: a hexagon (0,0), (0,4), (6,10), (10,10),
        // (10,6), (4,0)
        let got: Vec<_> = corners((0.0, 10.0), (0.0, 10.0), 4.0)
            .into_iter()
            .flatten()
            .collect();
        for v in [
            (0.0, 0.0),
            (0.0, 4.0),
            (6.0, 10.0),
            (10.0, 10.0),
            (10.0, 6.0),
            (4.0, 0.0),
        ] {
            assert!(got.contains(&v), "{v:?} missing from {got:?}");
        }
        // nothing outside the hexagon
        assert!(got.iter().all(|&(a, b)| (0.0..=10.0).contains(&a)
            && (0.0..=10.0).contains(&b)
            && (b - a).abs() <= 4.0));
        // a fixed start node: a segment, its two ends
        let fixed: Vec<_> = corners((0.0, 0.0), (0.0, 10.0), 4.0)
            .into_iter()
            .flatten()
            .collect();
        assert!(fixed.contains(&(0.0, 4.0)) && fixed.contains(&(0.0, 0.0)));
        assert!(fixed.iter().all(|&(a, b)| a == 0.0 && b <= 4.0));
    }
}
