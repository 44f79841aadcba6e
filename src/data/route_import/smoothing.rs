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
pub(crate) fn smoothed_slope(x: &[f64], z: &[f64], window: f64) -> Vec<f64> {
    let n = x.len().min(z.len());
    let half = 0.5 * window.max(0.0);
    let (mut lo, mut hi) = (0usize, 0usize);
    let mut out = Vec::with_capacity(n);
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
        out.push(libm::atan(ls_gradient(&x[a..=b], &z[a..=b], x[i])));
    }
    out
}

/// Least-squares gradient of z over x, centred on `c` for conditioning; 0 for fewer than two
/// distinct positions.
fn ls_gradient(x: &[f64], z: &[f64], c: f64) -> f64 {
    let m = x.len() as f64;
    if x.len() < 2 {
        return 0.0;
    }
    let xm = x.iter().map(|&v| v - c).sum::<f64>() / m;
    let zm = z.iter().sum::<f64>() / m;
    let (mut sxx, mut sxz) = (0.0, 0.0);
    for (&xi, &zi) in x.iter().zip(z) {
        let d = xi - c - xm;
        sxx += d * d;
        sxz += d * (zi - zm);
    }
    if sxx > 0.0 {
        sxz / sxx
    } else {
        0.0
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
