//! Two f64 lanes as one value, for the interior-point method's per-row sums over the pair of
//! nodes (E_k, E_{k+1}) of a segment.
//!
//! On `wasm32` with the `simd128` feature (`.cargo/config.toml`) an [`F2`] is one `f64x2`:
//! the size-optimised wasm build (`opt-level = "s"`) leaves LLVM's vectorisers off, so the
//! pairs are written explicitly, as in [`crate::estimate`]'s sensitivity kernels. Elsewhere it
//! is a pair of scalars, which LLVM vectorises natively. Both perform the same IEEE
//! operations in the same order on each lane (no fused multiply-add), so native and wasm
//! results agree bit for bit.

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
use core::arch::wasm32::{
    f64x2, f64x2_abs, f64x2_add, f64x2_extract_lane, f64x2_mul, f64x2_splat, v128,
};

/// (a, b) as one value.
#[derive(Debug, Clone, Copy)]
pub(crate) struct F2(
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))] v128,
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))] [f64; 2],
);

impl Default for F2 {
    fn default() -> F2 {
        F2::splat(0.0)
    }
}

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
impl F2 {
    /// (a, b).
    #[inline(always)]
    pub fn new(a: f64, b: f64) -> F2 {
        F2(f64x2(a, b))
    }

    /// (a, a).
    #[inline(always)]
    pub fn splat(a: f64) -> F2 {
        F2(f64x2_splat(a))
    }

    /// The first lane.
    #[inline(always)]
    pub fn lo(self) -> f64 {
        f64x2_extract_lane::<0>(self.0)
    }

    /// The second lane.
    #[inline(always)]
    pub fn hi(self) -> f64 {
        f64x2_extract_lane::<1>(self.0)
    }

    /// (|a|, |b|).
    #[inline(always)]
    pub fn abs(self) -> F2 {
        F2(f64x2_abs(self.0))
    }

    /// (a + c, b + d).
    #[inline(always)]
    pub fn add(self, o: F2) -> F2 {
        F2(f64x2_add(self.0, o.0))
    }

    /// (a·c, b·d).
    #[inline(always)]
    pub fn mul(self, o: F2) -> F2 {
        F2(f64x2_mul(self.0, o.0))
    }
}

#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
impl F2 {
    /// (a, b).
    #[inline(always)]
    pub fn new(a: f64, b: f64) -> F2 {
        F2([a, b])
    }

    /// (a, a).
    #[inline(always)]
    pub fn splat(a: f64) -> F2 {
        F2([a, a])
    }

    /// The first lane.
    #[inline(always)]
    pub fn lo(self) -> f64 {
        self.0[0]
    }

    /// The second lane.
    #[inline(always)]
    pub fn hi(self) -> f64 {
        self.0[1]
    }

    /// (|a|, |b|).
    #[inline(always)]
    pub fn abs(self) -> F2 {
        F2([self.0[0].abs(), self.0[1].abs()])
    }

    /// (a + c, b + d).
    #[inline(always)]
    pub fn add(self, o: F2) -> F2 {
        F2([self.0[0] + o.0[0], self.0[1] + o.0[1]])
    }

    /// (a·c, b·d).
    #[inline(always)]
    pub fn mul(self, o: F2) -> F2 {
        F2([self.0[0] * o.0[0], self.0[1] * o.0[1]])
    }
}

#[cfg(test)]
mod tests {
    use super::F2;

    #[test]
    fn lanes_are_computed_separately() {
        let x = F2::new(-1.5, 2.0)
            .mul(F2::splat(3.0))
            .add(F2::new(0.25, -8.0));
        assert_eq!((x.lo(), x.hi()), (-4.25, -2.0));
        let a = x.abs();
        assert_eq!((a.lo(), a.hi()), (4.25, 2.0));
        assert_eq!((F2::default().lo(), F2::default().hi()), (0.0, 0.0));
    }
}
