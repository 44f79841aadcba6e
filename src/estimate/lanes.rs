//! Element-wise kernels over the fixed-size sensitivity vectors of [`super::simulate`], in
//! pairs of lanes.
//!
//! The forward sensitivities s = ∂v̂/∂p are carried as `[f64; N]` (N even) and every RK4
//! stage updates all N entries. Natively LLVM vectorises these loops (two f64 per SSE2
//! register); the wasm build is optimised for size (`opt-level = "s"`, which turns LLVM's
//! vectorisers off), so on `wasm32` with the `simd128` feature (`.cargo/config.toml`) the
//! kernels are written with `f64x2` explicitly. Both paths perform the same IEEE operations
//! in the same order on every lane (no fused multiply-add), so native and wasm results agree
//! bit for bit.

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
use core::arch::wasm32::{f64x2_add, f64x2_mul, f64x2_splat, v128, v128_load, v128_store};

/// Lanes `i`, `i + 1` of `a` as one `f64x2` (one unaligned 128-bit load). Panics unless
/// `i + 1 < N` (every caller steps an even `i` below an even `N`).
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
#[inline(always)]
fn load<const N: usize>(a: &[f64; N], i: usize) -> v128 {
    assert!(i + 1 < N);
    // SAFETY: a[i] and a[i + 1] are in bounds (asserted) and contiguous; `v128_load` needs no
    // alignment.
    unsafe { v128_load(a.as_ptr().add(i).cast::<v128>()) }
}

/// Writes `x` to lanes `i`, `i + 1` of `a` (see [`load`]).
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
#[inline(always)]
fn store<const N: usize>(a: &mut [f64; N], i: usize, x: v128) {
    assert!(i + 1 < N);
    // SAFETY: as in `load`, for a unique borrow.
    unsafe { v128_store(a.as_mut_ptr().add(i).cast::<v128>(), x) }
}

/// `out = s + c·l` (the argument of an RK4 stage).
#[inline(always)]
pub(crate) fn stage<const N: usize>(out: &mut [f64; N], s: &[f64; N], c: f64, l: &[f64; N]) {
    const { assert!(N % 2 == 0) };
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    {
        let cv = f64x2_splat(c);
        let mut i = 0;
        while i < N {
            store(out, i, f64x2_add(load(s, i), f64x2_mul(cv, load(l, i))));
            i += 2;
        }
    }
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    for ((o, &sj), &lj) in out.iter_mut().zip(s).zip(l) {
        *o = sj + c * lj;
    }
}

/// `s += h6·(((l1 + 2 l2) + 2 l3) + l4)` (the RK4 update, `h6` = h/6).
#[inline(always)]
pub(crate) fn rk4_update<const N: usize>(s: &mut [f64; N], h6: f64, l: [&[f64; N]; 4]) {
    const { assert!(N % 2 == 0) };
    let [l1, l2, l3, l4] = l;
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    {
        let (hv, two) = (f64x2_splat(h6), f64x2_splat(2.0));
        let mut i = 0;
        while i < N {
            let a = f64x2_add(load(l1, i), f64x2_mul(two, load(l2, i)));
            let b = f64x2_add(f64x2_add(a, f64x2_mul(two, load(l3, i))), load(l4, i));
            let x = f64x2_add(load(s, i), f64x2_mul(hv, b));
            store(s, i, x);
            i += 2;
        }
    }
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    for j in 0..N {
        s[j] += h6 * (l1[j] + 2.0 * l2[j] + 2.0 * l3[j] + l4[j]);
    }
}

/// `out = c·s`.
#[inline(always)]
pub(crate) fn scaled<const N: usize>(out: &mut [f64; N], c: f64, s: &[f64; N]) {
    const { assert!(N % 2 == 0) };
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    {
        let cv = f64x2_splat(c);
        let mut i = 0;
        while i < N {
            store(out, i, f64x2_mul(cv, load(s, i)));
            i += 2;
        }
    }
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    for (o, &sj) in out.iter_mut().zip(s) {
        *o = c * sj;
    }
}

/// `row[l] += c·s[l]` for l ≤ `j` (one row of the lower triangle of Σ s sᵀ). The paired path
/// also updates `row[j + 1]` when `j` is even (an entry above the diagonal, never read).
#[inline(always)]
pub(crate) fn row_axpy<const N: usize>(row: &mut [f64; N], c: f64, s: &[f64; N], j: usize) {
    const { assert!(N % 2 == 0) };
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    {
        let cv = f64x2_splat(c);
        let mut i = 0;
        while i <= j && i < N {
            let x = f64x2_add(load(row, i), f64x2_mul(cv, load(s, i)));
            store(row, i, x);
            i += 2;
        }
    }
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    for (r, &sl) in row[..=j].iter_mut().zip(s) {
        *r += c * sl;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(k: f64) -> [f64; 6] {
        std::array::from_fn(|i| k + 0.37 * i as f64 - 0.11 * (i * i) as f64)
    }

    #[test]
    fn the_kernels_compute_their_formulas() {
        let (s, l) = (v(1.0), v(-2.5));
        let mut out = [0.0; 6];
        stage(&mut out, &s, 0.3, &l);
        for i in 0..6 {
            assert_eq!(out[i], s[i] + 0.3 * l[i]);
        }
        scaled(&mut out, -1.7, &s);
        for i in 0..6 {
            assert_eq!(out[i], -1.7 * s[i]);
        }
        let (l1, l2, l3, l4) = (v(0.1), v(0.2), v(-0.3), v(0.4));
        let mut u = s;
        rk4_update(&mut u, 0.05, [&l1, &l2, &l3, &l4]);
        for i in 0..6 {
            assert_eq!(
                u[i],
                s[i] + 0.05 * (l1[i] + 2.0 * l2[i] + 2.0 * l3[i] + l4[i])
            );
        }
        let mut row = v(3.0);
        row_axpy(&mut row, 2.0, &s, 2);
        for i in 0..=2 {
            assert_eq!(row[i], v(3.0)[i] + 2.0 * s[i]);
        }
        assert_eq!(&row[4..], &v(3.0)[4..]);
    }
}
