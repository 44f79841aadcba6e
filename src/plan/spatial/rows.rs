//! The constraints of the spatial problem as scaled rows `c(y) ≤ 0`.
//!
//! **Segment rows** (one set per segment k, the same kinds for every segment) have the form
//!
//! ```text
//! c = p·N_k + q·τ_k + l0·E_k + l1·E_{k+1} + cs·ŝ_k + r
//! ```
//!
//! with N_k, τ_k of [`super::physics`] and ŝ_k the segment's scaled energy epigraph:
//! * energy pieces: drive·N/e_s − ŝ ≤ 0 and regen·N/e_s − ŝ ≤ 0 (one piece when equal), so
//!   that at the optimum e_s ŝ_k = max(drive·N, regen·N), the exact battery energy with the
//!   efficiency step and no smoothing; e_s = drive·v̇_lim·Δx̄ [J] is the work of the
//!   acceleration limit over a mean segment;
//! * acceleration: ±(E_{k+1} − E_k)/(v̇_lim Δx_k) − 1 ≤ 0;
//! * input limits: a force/torque (constant per segment) ±(N/(θ_u Δx) − u_lim)/u_s ≤ 0; a power
//!   input, the mean power N/(θ τ) against the limit, multiplied through by τ:
//!   (N/θ − u_max τ)/(u_s τ̄) ≤ 0 and (u_min τ − N/θ⁻)/(u_s τ̄) ≤ 0 (θ⁺ for traction, θ⁻ for
//!   regeneration with the split input), τ̄_k = Δx_k/v_max;
//! * mechanical power limits: the mean power c_P N/(θ_u τ) of a force/torque model, or the
//!   input's power, in the same multiplied-through form (non-convex: τ enters with the sign
//!   that makes the row concave).
//!
//! **Node rows** (free nodes only, in [`super::ipm`]): E_j/E_lim,j ≤ 1,
//! E_lim,j = ½ min(v_lim,k−1, v_lim,k)²; E_j > 0 is kept by the interior-point step.
//!
//! **Global rows** (dense in E): the final time (Σ τ_k − T_f)/T_f ≤ 0 and each time window
//! at node m, (Σ_{k<m} τ_k − latest)/T_f ≤ 0, (earliest − Σ_{k<m} τ_k)/T_f ≤ 0.

use super::physics::{InputForm, Physics};
use crate::plan::{Grid, Limits};
use std::sync::Arc;

/// One segment row: c = p·N + q·τ + l0·E_k + l1·E_{k+1} + cs·ŝ + r.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Row {
    /// Coefficient of N.
    pub p: f64,
    /// Coefficient of τ.
    pub q: f64,
    /// Coefficient of E_k.
    pub l0: f64,
    /// Coefficient of E_{k+1}.
    pub l1: f64,
    /// Coefficient of ŝ.
    pub cs: f64,
    /// Constant.
    pub r: f64,
    /// Which side of the segment bounds the row (for the minimum-time passes).
    pub side: Side,
}

/// Which node a row bounds from above, given the other (rows are monotone in that node).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) enum Side {
    /// An energy piece (bounds ŝ).
    #[default]
    Energy,
    /// Increasing in E_{k+1}: bounds the segment's end given its start (accelerating).
    Upper,
    /// Increasing in E_k: bounds the segment's start given its end (braking).
    Lower,
}

/// A global row: sign·(Σ_{k<end} τ_k)/T_s + r ≤ 0, or with `tangent` the same row with the
/// time replaced by its tangent at a point E⁰ (see [`Rows::with_tangents`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Global {
    /// Segments 0 … end−1 are summed.
    pub end: usize,
    /// +1 (an upper bound on the time) or −1 (a lower bound).
    pub sign: f64,
    /// Constant.
    pub r: f64,
    /// The tangent t⁰ + gᵀ(E − E⁰) = c₀ + gᵀE of Σ_{k<end} τ_k at E⁰, as (c₀, g over nodes
    /// 0 … end): a linear row with no curvature.
    pub tangent: Option<(f64, Vec<f64>)>,
}

/// The rows of one problem.
#[derive(Debug, Clone)]
pub(crate) struct Rows {
    /// Energy pieces per segment (1 or 2): the first `pieces` rows of every segment, with
    /// cs = −1; every other row has cs = 0.
    pub pieces: usize,
    /// The segment rows, shared by the problems of one grid (another final time or window
    /// set only changes the global rows).
    sets: Arc<SegmentRows>,
    /// Time scale T_s [s] of the global rows.
    pub time_scale: f64,
    /// Global rows.
    pub global: Vec<Global>,
}

/// The row sets of a grid's segments. A segment's rows depend on its length (and, after
/// [`Rows::without`], on which rows were found redundant), so the segments of one length
/// share a set: most of a grid.
#[derive(Debug)]
struct SegmentRows {
    /// The sets back to back.
    rows: Vec<Row>,
    /// (start, length) of each set in `rows`.
    sets: Vec<(u32, u32)>,
    /// The set of each segment.
    set_of: Vec<u32>,
    /// Where segment k's rows start in a flat array of every segment's rows (N + 1 entries:
    /// segment k has `offset[k] .. offset[k + 1]`).
    offset: Vec<u32>,
}

impl SegmentRows {
    /// Segment rows from a key per segment that identifies its set exactly (equal keys,
    /// equal rows) and the set of a segment, `make(k)`, called once per key.
    fn build(keys: &[(u64, u64)], make: &mut dyn FnMut(usize) -> Vec<Row>) -> SegmentRows {
        let mut out = SegmentRows {
            rows: Vec::new(),
            sets: Vec::new(),
            set_of: Vec::with_capacity(keys.len()),
            offset: Vec::with_capacity(keys.len() + 1),
        };
        out.offset.push(0);
        // the keys seen, sorted, with their set (a binary search; no hashing code in the wasm)
        let mut known: Vec<((u64, u64), u32)> = Vec::new();
        let mut last: Option<((u64, u64), u32)> = None;
        for (k, key) in keys.iter().enumerate() {
            let id = match last {
                Some((lk, id)) if lk == *key => id,
                _ => match known.binary_search_by(|e| e.0.cmp(key)) {
                    Ok(i) => known[i].1,
                    Err(i) => {
                        let set = make(k);
                        out.sets.push((out.rows.len() as u32, set.len() as u32));
                        out.rows.extend(set);
                        let id = (out.sets.len() - 1) as u32;
                        known.insert(i, (*key, id));
                        id
                    }
                },
            };
            last = Some((*key, id));
            out.set_of.push(id);
            let end = out.offset[k] + out.sets[id as usize].1;
            out.offset.push(end);
        }
        out
    }
}

/// A time window at a grid node: the time at which the node is passed [s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NodeWindow {
    /// Node index.
    pub node: usize,
    /// Earliest passing time.
    pub earliest: Option<f64>,
    /// Latest passing time.
    pub latest: Option<f64>,
}

fn limit_rows(
    ph: &Physics,
    dx: f64,
    tbar: f64,
    lo: Option<f64>,
    hi: Option<f64>,
    power: bool,
) -> Vec<Row> {
    let Some(scale) = [lo, hi]
        .iter()
        .flatten()
        .map(|v: &f64| v.abs())
        .reduce(f64::max)
        .filter(|s| *s > 0.0)
    else {
        return Vec::new();
    };
    let mut rows = Vec::new();
    // (1/θ for traction, 1/θ for regeneration, constant per segment?)
    let (kp, kn, constant) = match ph.input {
        InputForm::Force { theta, cp } if power => (cp / theta, cp / theta, false),
        InputForm::Force { theta, .. } => (1.0 / (theta * dx), 1.0 / (theta * dx), true),
        InputForm::Power { theta } => (1.0 / theta, 1.0 / theta, false),
        InputForm::Split { plus, minus } => (1.0 / plus, 1.0 / minus, false),
    };
    if let Some(h) = hi {
        rows.push(if constant {
            Row {
                p: kp / scale,
                r: -h / scale,
                side: Side::Upper,
                ..Row::default()
            }
        } else {
            Row {
                p: kp / (scale * tbar),
                q: -h / (scale * tbar),
                side: Side::Upper,
                ..Row::default()
            }
        });
    }
    if let Some(l) = lo {
        rows.push(if constant {
            Row {
                p: -kn / scale,
                r: l / scale,
                side: Side::Lower,
                ..Row::default()
            }
        } else {
            Row {
                p: -kn / (scale * tbar),
                q: l / (scale * tbar),
                side: Side::Lower,
                ..Row::default()
            }
        });
    }
    rows
}

impl Rows {
    /// The rows of a grid, model and limits, with final time `final_time` and the windows.
    pub fn new(
        grid: &Grid,
        ph: &Physics,
        limits: &Limits,
        final_time: f64,
        windows: &[NodeWindow],
    ) -> Rows {
        let vmax = grid.limit.iter().copied().fold(0.0, f64::max);
        let energy_scale = ph.drive * limits.accel_max * grid.mean_spacing();
        let keys: Vec<(u64, u64)> = grid.dx.iter().map(|dx| (dx.to_bits(), u64::MAX)).collect();
        let sets = SegmentRows::build(&keys, &mut |k| {
            segment_rows(ph, limits, grid.dx[k], vmax, energy_scale)
        });
        Rows {
            pieces: if ph.regen != ph.drive { 2 } else { 1 },
            sets: Arc::new(sets),
            time_scale: final_time,
            global: global_rows(grid.segments(), final_time, windows),
        }
    }

    /// The same segment rows with final time `final_time` and the windows (the segment rows
    /// are shared, not copied).
    pub fn at(&self, final_time: f64, windows: &[NodeWindow]) -> Rows {
        Rows {
            pieces: self.pieces,
            sets: Arc::clone(&self.sets),
            time_scale: final_time,
            global: global_rows(self.segments(), final_time, windows),
        }
    }

    /// These rows without the segment rows for which `drop(k, row)` holds (never an energy
    /// piece), with the same global rows.
    pub fn without(&self, drop: impl Fn(usize, &Row) -> bool) -> Rows {
        let np = self.pieces;
        let masks: Vec<u64> = (0..self.segments())
            .map(|k| {
                let rows = self.segment(k).iter().enumerate();
                rows.fold(0u64, |m, (i, r)| m | u64::from(i < np || !drop(k, r)) << i)
            })
            .collect();
        let keys: Vec<(u64, u64)> = (masks.iter().enumerate())
            .map(|(k, &mask)| (u64::from(self.sets.set_of[k]), mask))
            .collect();
        let sets = SegmentRows::build(&keys, &mut |k| {
            let rows = self.segment(k).iter().enumerate();
            rows.filter(|(i, _)| masks[k] >> i & 1 == 1)
                .map(|(_, r)| *r)
                .collect()
        });
        Rows {
            pieces: np,
            sets: Arc::new(sets),
            time_scale: self.time_scale,
            global: self.global.clone(),
        }
    }

    /// Number of segments.
    pub fn segments(&self) -> usize {
        self.sets.set_of.len()
    }

    /// The rows of segment k.
    #[inline(always)]
    pub fn segment(&self, k: usize) -> &[Row] {
        let (start, len) = self.sets.sets[self.sets.set_of[k] as usize];
        &self.sets.rows[start as usize..(start + len) as usize]
    }

    /// Where segment k's rows are in a flat array of every segment's rows.
    #[inline(always)]
    pub fn lanes(&self, k: usize) -> std::ops::Range<usize> {
        self.sets.offset[k] as usize..self.sets.offset[k + 1] as usize
    }

    /// Segment rows in all.
    pub fn count(&self) -> usize {
        self.sets.offset[self.segments()] as usize
    }

    /// Every row of every set (for checks over all of them).
    #[cfg(debug_assertions)]
    pub fn all_sets(&self) -> impl Iterator<Item = &[Row]> {
        (self.sets.sets.iter()).map(|&(s, l)| &self.sets.rows[s as usize..(s + l) as usize])
    }
}

/// The rows of one segment of length `dx`: the energy pieces (one when drive and regeneration
/// coincide), the two acceleration rows, then the input and power limit rows (module docs).
fn segment_rows(ph: &Physics, limits: &Limits, dx: f64, vmax: f64, energy_scale: f64) -> Vec<Row> {
    let mut rows = vec![Row {
        p: ph.drive / energy_scale,
        cs: -1.0,
        ..Row::default()
    }];
    if ph.regen != ph.drive {
        rows.push(Row {
            p: ph.regen / energy_scale,
            cs: -1.0,
            ..Row::default()
        });
    }
    let ia = 1.0 / (limits.accel_max * dx);
    for (sign, side) in [(1.0, Side::Upper), (-1.0, Side::Lower)] {
        rows.push(Row {
            l0: -sign * ia,
            l1: sign * ia,
            r: -1.0,
            side,
            ..Row::default()
        });
    }
    let tbar = dx / vmax;
    let (input, power) = (
        (limits.input_min, limits.input_max),
        (limits.power_min, limits.power_max),
    );
    rows.extend(limit_rows(ph, dx, tbar, input.0, input.1, false));
    rows.extend(limit_rows(ph, dx, tbar, power.0, power.1, true));
    rows
}

/// The global rows: the final time (Σ τ − T_f)/T_f ≤ 0, then each window's latest and
/// earliest passing time, scaled by T_f.
fn global_rows(n: usize, ts: f64, windows: &[NodeWindow]) -> Vec<Global> {
    let mut global = vec![Global {
        end: n,
        sign: 1.0,
        r: -1.0,
        tangent: None,
    }];
    for w in windows {
        if let Some(l) = w.latest {
            global.push(Global {
                end: w.node,
                sign: 1.0,
                r: -l / ts,
                tangent: None,
            });
        }
        if let Some(e) = w.earliest {
            global.push(Global {
                end: w.node,
                sign: -1.0,
                r: e / ts,
                tangent: None,
            });
        }
    }
    global
}

impl Rows {
    /// Whether a row bounds a passing time from below (an `earliest`): with τ convex in E
    /// such a row is concave, the one non-convexity time windows bring.
    pub fn has_lower_time_bounds(&self) -> bool {
        self.global.iter().any(|g| g.sign < 0.0)
    }

    /// The rows with every lower time bound earliest − Σ τ_k ≤ 0 replaced by its tangent at
    /// `e0`, earliest − (t⁰ + gᵀ(E − E⁰)) ≤ 0. τ is convex in E, so the tangent lies below
    /// Σ τ_k everywhere: a point that meets the tangent row meets the true one, and the
    /// problem with tangents is convex (the convex–concave procedure of
    /// [`super::plan_state`]).
    pub fn with_tangents(&self, grid: &Grid, e0: &[f64]) -> Rows {
        let mut out = self.clone();
        for g in out.global.iter_mut().filter(|g| g.sign < 0.0) {
            let mut grad = vec![0.0; g.end + 1];
            let mut c0 = 0.0;
            for k in 0..g.end {
                let t = super::physics::duration(grid.dx[k], e0[k], e0[k + 1]);
                c0 += t.v - t.d0 * e0[k] - t.d1 * e0[k + 1];
                grad[k] += t.d0;
                grad[k + 1] += t.d1;
            }
            g.tangent = Some((c0, grad));
        }
        out
    }
}
