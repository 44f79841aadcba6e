//! Slope from a noisy elevation profile: a least-squares gradient over a distance window.
//!
//! At each node i the slope is α_i = atan(g_i), g_i the least-squares gradient dz/dx of the
//! nodes j with |x_j − x_i| ≤ W/2 (W = `elevationWindow`, default [`DEFAULT_ELEVATION_WINDOW`]):
//!
//! g_i = Σ (x_j − x̄)(z_j − z̄) / Σ (x_j − x̄)²,
//!
//! the window widened to the nearest node on each side when it would hold none there (sparse
//! nodes), and one-sided at the route's ends. W = 0 gives central differences.
//!
//! Error of the smoothing (the figures the route's `track` summary reports):
//! * noise: independent elevation errors of σ_z [m] at each node give a grade error of standard
//!   deviation σ_g = σ_z / √S_xx, S_xx = Σ (x_j − x̄)² over a full window. At the default 10 m
//!   spacing and 200 m window (21 nodes, S_xx = 77 000 m²) that is 0.36 % grade per metre of σ_z,
//!   so a 1 m jitter cannot become a ±10 % grade (it would be a 28 σ event);
//! * bias: a grade that varies along the road with wavelength λ keeps the share
//!   A(u) = 3(sin u − u cos u)/u³, u = πW/λ, of its amplitude (A ≥ 0.96 for λ ≥ 5W, 0.85 at
//!   λ = 2.5 W); a constant grade and a grade changing linearly (a parabolic crest) are exact.
//!
//! Why 200 m: GPS elevation has metre-level noise and the logs' elevation is coarser still
//! (integer metres updated every ~20 s, `src/data/elevation.rs` uses the same window for
//! the logs); road grade changes over hundreds of metres (vertical curves of main roads are
//! several hundred metres long), so 200 m removes the noise and keeps the road.

/// Default smoothing window W [m].
pub const DEFAULT_ELEVATION_WINDOW: f64 = 200.0;

/// Slope α_i [rad] at each node from positions `x` [m, increasing] and elevations `z` [m]
/// (same length) over the window `window` [m], see the module documentation.
///
/// O(n) for any window: the windows only move forward, so the sums of the least-squares
/// gradient are updated as nodes enter and leave, relative to an anchor node that is renewed
/// (the sums recomputed) once the window has moved by its own length. The first version
/// summed each window afresh, O(n·m) for m nodes per window: 180 000 nodes at 0.01 m with a
/// 100 km window took 161 s (found by the fuzz target `route_table`).
pub(crate) fn smoothed_slope(x: &[f64], z: &[f64], window: f64) -> Vec<f64> {
    let n = x.len().min(z.len());
    let half = 0.5 * window.max(0.0);
    let (mut lo, mut hi) = (0usize, 0usize);
    let mut out = Vec::with_capacity(n);
    let mut w = Sums::default();
    for i in 0..n {
        while lo < i && x[lo] < x[i] - half {
            lo += 1;
        }
        hi = hi.max(i);
        while hi + 1 < n && x[hi + 1] <= x[i] + half {
            hi += 1;
        }
        let a = if i > 0 { lo.min(i - 1) } else { 0 };
        let b = if i + 1 < n { hi.max(i + 1) } else { i };
        w.slide(x, z, a, b + 1, i);
        out.push(libm::atan(w.gradient()));
    }
    out
}

/// Sums over the nodes [start, end) of d = x − x_anchor and e = z − z_anchor.
#[derive(Default)]
struct Sums {
    start: usize,
    end: usize,
    anchor: usize,
    fresh: bool,
    m: f64,
    d: f64,
    e: f64,
    dd: f64,
    de: f64,
}

impl Sums {
    fn add(&mut self, x: &[f64], z: &[f64], j: usize, sign: f64) {
        let d = x[j] - x[self.anchor];
        let e = z[j] - z[self.anchor];
        self.m += sign;
        self.d += sign * d;
        self.e += sign * e;
        self.dd += sign * d * d;
        self.de += sign * d * e;
    }

    /// Moves the window to [start, end) (never backwards), renewing the anchor at node `i`
    /// when the window has moved by its length since the last renewal.
    fn slide(&mut self, x: &[f64], z: &[f64], start: usize, end: usize, i: usize) {
        let len = (end - start).max(8);
        if !self.fresh || i - self.anchor >= len || start >= self.end {
            *self = Sums {
                start,
                end: start,
                anchor: i,
                fresh: true,
                ..Sums::default()
            };
        }
        while self.end < end {
            self.add(x, z, self.end, 1.0);
            self.end += 1;
        }
        while self.start < start {
            self.add(x, z, self.start, -1.0);
            self.start += 1;
        }
    }

    /// The least-squares gradient Σ(d − d̄)(e − ē) / Σ(d − d̄)²; 0 for fewer than two nodes.
    fn gradient(&self) -> f64 {
        if self.m < 2.0 {
            return 0.0;
        }
        let sxx = self.dd - self.d * self.d / self.m;
        let sxz = self.de - self.d * self.e / self.m;
        if sxx > 1e-12 * self.dd {
            sxz / sxx
        } else {
            0.0
        }
    }
}

/// S_xx = Σ (x_j − x̄)² [m²] of the full window around the node nearest the middle of the
/// route (the noise figure's denominator; see the module documentation).
pub(crate) fn window_sxx(x: &[f64], window: f64) -> f64 {
    if x.len() < 2 {
        return 0.0;
    }
    let mid = x.len() / 2;
    let half = 0.5 * window.max(0.0);
    let sel: Vec<f64> = x
        .iter()
        .copied()
        .filter(|&v| (v - x[mid]).abs() <= half)
        .collect();
    let sel = if sel.len() >= 2 {
        sel
    } else {
        x[mid.saturating_sub(1)..=(mid + 1).min(x.len() - 1)].to_vec()
    };
    let m = sel.len() as f64;
    let mean = sel.iter().sum::<f64>() / m;
    sel.iter().map(|&v| (v - mean) * (v - mean)).sum()
}

/// A(u) = 3(sin u − u cos u)/u³, u = πW/λ: the share of a sinusoidal grade's amplitude that the
/// window W keeps at wavelength λ (1 for λ → ∞).
pub fn window_gain(window: f64, wavelength: f64) -> f64 {
    let u = std::f64::consts::PI * window / wavelength;
    if u.abs() < 1e-4 {
        return 1.0 - u * u / 10.0;
    }
    3.0 * (libm::sin(u) - u * libm::cos(u)) / (u * u * u)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_and_parabolic_profiles_are_exact_inside() {
        let x: Vec<f64> = (0..200).map(|i| 10.0 * i as f64).collect();
        let z: Vec<f64> = x.iter().map(|&x| 0.03 * x + 1e-5 * x * x).collect();
        let a = smoothed_slope(&x, &z, 200.0);
        for i in 10..190 {
            let want = libm::atan(0.03 + 2e-5 * x[i]);
            assert!((a[i] - want).abs() < 1e-12, "{i}: {} vs {want}", a[i]);
        }
    }

    #[test]
    fn a_sine_grade_keeps_the_stated_share() {
        let lambda = 1000.0;
        let k = 2.0 * std::f64::consts::PI / lambda;
        let x: Vec<f64> = (0..=500).map(|i| 10.0 * i as f64).collect();
        let z: Vec<f64> = x
            .iter()
            .map(|&x| 20.0 * libm::sin(k * x) / k / 1000.0)
            .collect();
        let a = smoothed_slope(&x, &z, 200.0);
        let gain = window_gain(200.0, lambda);
        assert!((gain - 0.9615).abs() < 1e-3, "{gain}");
        // The discrete 21-node window differs from the continuous one by < 0.5 %.
        for i in 20..480 {
            let want = 0.02 * libm::cos(k * x[i]) * gain;
            assert!((libm::tan(a[i]) - want).abs() < 1e-4, "{i}");
        }
        assert!((window_sxx(&x, 200.0) - 77_000.0).abs() < 1e-6);
    }

    /// The definition, summed afresh for each window (the first implementation).
    fn direct(x: &[f64], z: &[f64], window: f64) -> Vec<f64> {
        let n = x.len();
        let half = 0.5 * window.max(0.0);
        (0..n)
            .map(|i| {
                let mut a = (0..i).find(|&j| x[j] >= x[i] - half).unwrap_or(i);
                let mut b = (i..n).rev().find(|&j| x[j] <= x[i] + half).unwrap_or(i);
                if i > 0 {
                    a = a.min(i - 1);
                }
                if i + 1 < n {
                    b = b.max(i + 1);
                }
                let (xs, zs) = (&x[a..=b], &z[a..=b]);
                let m = xs.len() as f64;
                let xm = xs.iter().sum::<f64>() / m;
                let zm = zs.iter().sum::<f64>() / m;
                let sxx: f64 = xs.iter().map(|v| (v - xm) * (v - xm)).sum();
                let sxz: f64 = xs.iter().zip(zs).map(|(v, w)| (v - xm) * (w - zm)).sum();
                libm::atan(if m >= 2.0 && sxx > 0.0 {
                    sxz / sxx
                } else {
                    0.0
                })
            })
            .collect()
    }

    #[test]
    fn the_sliding_sums_equal_the_definition() {
        // Irregular nodes far from the origin, a rough elevation, windows from none to all.
        let mut x = vec![0.0];
        for i in 1..600 {
            let step = [10.0, 0.3, 47.0, 2.5, 10.0][i % 5];
            x.push(x[i - 1] + step);
        }
        let x: Vec<f64> = x.iter().map(|v| v + 4.0e5).collect();
        let z: Vec<f64> = (0..x.len())
            .map(|i| 800.0 + 0.02 * x[i] + 3.0 * libm::sin(i as f64 * 0.7))
            .collect();
        for window in [0.0, 5.0, 50.0, 200.0, 1000.0, 1e6] {
            let (fast, slow) = (smoothed_slope(&x, &z, window), direct(&x, &z, window));
            for i in 0..x.len() {
                assert!(
                    (fast[i] - slow[i]).abs() < 1e-11,
                    "window {window}, node {i}: {} vs {}",
                    fast[i],
                    slow[i]
                );
            }
        }
    }

    #[test]
    fn a_window_over_every_node_costs_one_pass() {
        // Fuzz target `route_table`: 180 000 nodes at 0.01 m under a 100 km window took 161 s
        // (every node's window was the whole route, summed afresh).
        let x: Vec<f64> = (0..180_000).map(|i| 0.01 * i as f64).collect();
        let z: Vec<f64> = x.iter().map(|&v| 100.0 + 0.05 * v).collect();
        let t0 = std::time::Instant::now();
        let a = smoothed_slope(&x, &z, 1e5);
        assert!(t0.elapsed().as_secs_f64() < 5.0, "{:?}", t0.elapsed());
        let want = libm::atan(0.05);
        assert!(a.iter().all(|&v| (v - want).abs() < 1e-9));
    }

    #[test]
    fn sparse_nodes_use_their_neighbours_and_zero_window_is_central_differences() {
        let x = [0.0, 500.0, 1000.0];
        let z = [0.0, 10.0, 30.0];
        let a = smoothed_slope(&x, &z, 200.0);
        assert!((a[0] - libm::atan(0.02)).abs() < 1e-12);
        assert!((a[1] - libm::atan(0.03)).abs() < 1e-12);
        assert!((a[2] - libm::atan(0.04)).abs() < 1e-12);
        assert_eq!(smoothed_slope(&x, &z, 0.0), a);
    }
}
