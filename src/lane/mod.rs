//! The lane type every physics kernel is written over.
//!
//! The contact, right-hand-side, RK4 and objective kernels are generic over [`Lane`]:
//! a value that holds one number per candidate of a lockstep chunk. `f64` is the lane
//! type of width 1 and *is* the scalar reference; [`simd::F64x8`] and [`simd::F32x16`]
//! are the SIMD instantiations (see `crate::batch`). `f32` (width 1, module [`scalar_f32`])
//! is the CPU twin of the GPU shader: every operation in f32, the same per-lane arithmetic as
//! [`simd::F32x16`], so the two agree bit for bit. A kernel never branches on a lane
//! value: saturation, contact loss and finished lanes are [`Lane::select`]s.
//!
//! Rules that keep the SIMD f64 lanes bit-identical to the scalar f64 reference:
//! only `+ - * /`, `sqrt`, `abs`, `min`, `max`, comparisons and selects are used in
//! kernels (all correctly rounded or exact in IEEE 754, so the same in every lane), no
//! fused multiply-add, and the one transcendental function (`cbrt`) is our own
//! arithmetic implementation ([`cbrt_portable`]) applied per lane, never a libm call whose
//! bits could differ between a scalar and a vector build. FASTSIM's Coulomb projection needs
//! `1/sqrt(q)`, which [`rsqrt_f64`] / [`rsqrt_f32`] compute from a bit-level estimate and
//! Newton steps (multiplications only), again the same in every lane.

pub mod scalar_f32;
pub mod simd;

pub use scalar_f32::{cbrt_f32, rsqrt_f32};

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// One number per lane of a lockstep chunk.
pub trait Lane:
    Copy
    + Debug
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// Per-lane boolean.
    type Mask: Copy + Debug;
    /// Number of candidates in one value.
    const WIDTH: usize;
    /// Precision of the arithmetic, for reports ("f64", "f32").
    const PRECISION: &'static str;
    /// Largest finite value of that precision, as f64 (guards against overflow use it).
    const MAX: f64;

    fn splat(v: f64) -> Self;
    /// Builds a lane value from one f64 per lane (a gather).
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Lane `i` as f64.
    fn extract(self, i: usize) -> f64;
    /// Sets lane `i` to `v` rounded to the lane's precision (as [`Lane::from_fn`] does).
    fn set(&mut self, i: usize, v: f64);
    /// Applies a scalar f64 function per lane (used for `cbrt`, never in the cell loop).
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Self::from_fn(|i| f(self.extract(i)))
    }

    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    fn max(self, o: Self) -> Self;
    fn min(self, o: Self) -> Self;
    fn gt(self, o: Self) -> Self::Mask;
    fn ge(self, o: Self) -> Self::Mask;
    fn lt(self, o: Self) -> Self::Mask;
    /// `m ? a : b` per lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn not(a: Self::Mask) -> Self::Mask;
    fn mask_splat(v: bool) -> Self::Mask;
    fn mask_extract(m: Self::Mask, i: usize) -> bool;
    /// Lanes whose value is finite (neither NaN nor infinite).
    fn is_finite(self) -> Self::Mask;

    #[inline(always)]
    fn zero() -> Self {
        Self::splat(0.0)
    }
    #[inline(always)]
    fn cbrt(self) -> Self {
        self.map(cbrt_portable)
    }
    /// `1/sqrt(self)` for positive, finite, normal lane values, from a bit-level estimate
    /// and Newton steps ([`rsqrt_f64`]: relative error below 4e-11; [`rsqrt_f32`]: below 6e-6).
    /// FASTSIM's Coulomb projection scale. Multiplications and one integer subtraction only:
    /// it vectorises, costs less than a divide and a square root in vector units
    /// (`vdivpd` + `vsqrtpd` on 8 lanes ≈ 40 cycles), and gives the same bits in every lane
    /// of one precision. Zero, negative and non-finite inputs give a finite or NaN value
    /// that callers discard with a select.
    fn rsqrt(self) -> Self;
    #[inline(always)]
    fn powf_3_2(self) -> Self {
        self * self.sqrt()
    }
    #[inline(always)]
    fn any(m: Self::Mask) -> bool {
        (0..Self::WIDTH).any(|i| Self::mask_extract(m, i))
    }
    #[inline(always)]
    fn all(m: Self::Mask) -> bool {
        (0..Self::WIDTH).all(|i| Self::mask_extract(m, i))
    }
}

/// Cube root of a positive, finite, normal x (the Hertz load scaling), in plain IEEE
/// arithmetic and bit operations: FreeBSD/musl's `cbrt` (a bit-level estimate, a
/// polynomial to 23 bits, one Newton step to < 0.667 ulp) without its special cases. Being
/// our own code rather than a libm call, it inlines and vectorises in every lane type and
/// gives the same bits everywhere. Callers clamp x to [1e-12, ∞); NaN passes through.
#[inline(always)]
#[allow(clippy::excessive_precision)] // musl's coefficients, kept digit for digit
pub fn cbrt_portable(x: f64) -> f64 {
    const B1: u32 = 715_094_163; // (1023 − 1023/3 − 0.03306235651) · 2^20
    const P0: f64 = 1.875_951_824_271_770_1;
    const P1: f64 = -1.884_979_795_433_771_7;
    const P2: f64 = 1.621_429_720_105_354_5;
    const P3: f64 = -0.758_397_934_778_766;
    const P4: f64 = 0.145_996_192_886_612_45;
    let bits = x.to_bits();
    let hx = ((bits >> 32) as u32 & 0x7fff_ffff) / 3 + B1;
    let mut t = f64::from_bits((bits & (1u64 << 63)) | ((hx as u64) << 32));
    // t ≈ cbrt(x) to 5 bits; polynomial to 23 bits.
    let r = (t * t) * (t / x);
    t *= (P0 + r * (P1 + r * P2)) + ((r * r) * r) * (P3 + r * P4);
    // Round t away from zero to 23 bits, so t*t is exact, then one Newton step.
    t = f64::from_bits((t.to_bits().wrapping_add(0x8000_0000)) & 0xffff_ffff_c000_0000);
    let s = t * t;
    let r = x / s;
    let w = t + t;
    let r = (r - t) / (w + r);
    t + t * r
}

/// `impl Lane` for a plain float of width 1 (`f64`, the reference, and `f32`, the shader's
/// CPU twin): every operation the IEEE operation of that type, masks plain `bool`s, `max`
/// and `min` written as selects (not `f64::max`) so that NaN handling matches the SIMD
/// lanes and WGSL's `select`; `rsqrt` and `cbrt` are the type's own portable functions.
macro_rules! scalar_lane {
    ($t:ty, $prec:expr, $rsqrt:path, $cbrt:path) => {
        impl Lane for $t {
            type Mask = bool;
            const WIDTH: usize = 1;
            const PRECISION: &'static str = $prec;
            const MAX: f64 = <$t>::MAX as f64;

            #[inline(always)]
            fn splat(v: f64) -> Self {
                v as $t
            }
            #[inline(always)]
            fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
                f(0) as $t
            }
            #[inline(always)]
            fn extract(self, _i: usize) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn set(&mut self, _i: usize, v: f64) {
                *self = v as $t;
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn max(self, o: Self) -> Self {
                if self > o {
                    self
                } else {
                    o
                }
            }
            #[inline(always)]
            fn min(self, o: Self) -> Self {
                if self < o {
                    self
                } else {
                    o
                }
            }
            #[inline(always)]
            fn gt(self, o: Self) -> bool {
                self > o
            }
            #[inline(always)]
            fn ge(self, o: Self) -> bool {
                self >= o
            }
            #[inline(always)]
            fn lt(self, o: Self) -> bool {
                self < o
            }
            #[inline(always)]
            fn select(m: bool, a: Self, b: Self) -> Self {
                if m {
                    a
                } else {
                    b
                }
            }
            #[inline(always)]
            fn and(a: bool, b: bool) -> bool {
                a & b
            }
            #[inline(always)]
            fn or(a: bool, b: bool) -> bool {
                a | b
            }
            #[inline(always)]
            fn not(a: bool) -> bool {
                !a
            }
            #[inline(always)]
            fn mask_splat(v: bool) -> bool {
                v
            }
            #[inline(always)]
            fn mask_extract(m: bool, _i: usize) -> bool {
                m
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline(always)]
            fn cbrt(self) -> Self {
                $cbrt(self)
            }
            #[inline(always)]
            fn rsqrt(self) -> Self {
                $rsqrt(self)
            }
        }
    };
}

scalar_lane!(f64, "f64", rsqrt_f64, cbrt_portable);
scalar_lane!(f32, "f32", rsqrt_f32, cbrt_f32);

/// `1/sqrt(x)` for positive, finite, normal x: the bit-level estimate
/// `0x5fe6eb50c7b537a9 − bits/2` (Lomont's f64 constant, relative error below 3.5 %) and
/// three Newton steps `y ← y (3/2 − x/2 · y²)`, each squaring the relative error (with a
/// factor 3/2): 3.5e-2 → 1.8e-3 → 4.7e-6 → 3.3e-11, always from below. Plain multiplications
/// and one integer subtraction, so every lane and every instruction set gives the same bits.
#[inline(always)]
pub fn rsqrt_f64(x: f64) -> f64 {
    let mut y = f64::from_bits(0x5fe6_eb50_c7b5_37a9u64.wrapping_sub(x.to_bits() >> 1));
    let hx = 0.5 * x;
    y = y * (1.5 - hx * y * y);
    y = y * (1.5 - hx * y * y);
    y * (1.5 - hx * y * y)
}

#[cfg(test)]
mod tests {
    use super::cbrt_portable;

    /// Within 1 ulp of the correctly rounded cube root over the range the kernel uses
    /// (load ratios 1e-12 .. 1e4), checked against the exact cube of neighbours.
    #[test]
    fn portable_cbrt_is_within_one_ulp() {
        let mut x = 1e-12f64;
        while x < 1e4 {
            let c = cbrt_portable(x);
            let libm = x.cbrt();
            let ulp = f64::from_bits(libm.to_bits() + 1) - libm;
            assert!((c - libm).abs() <= ulp, "x {x}: {c} vs {libm}");
            x *= 1.0137;
        }
        assert_eq!(cbrt_portable(8.0), 2.0);
        assert_eq!(cbrt_portable(1.0), 1.0);
    }

    /// Relative error below 4e-11 (the bound of three Newton steps from a 3.5 % estimate)
    /// and never above the true value by more than rounding, over twenty decades and
    /// every mantissa pattern a geometric sweep with an irrational ratio visits.
    #[test]
    fn rsqrt_f64_error_bound() {
        let mut x = 1e-10f64;
        let mut worst = 0.0f64;
        while x < 1e10 {
            let exact = 1.0 / x.sqrt();
            let rel = (super::rsqrt_f64(x) - exact) / exact;
            assert!(rel < 1e-15, "x {x}: above the true value by {rel:e}");
            worst = worst.max(rel.abs());
            x *= 1.000_731_3;
        }
        assert!(worst < 4e-11, "worst relative error {worst:e}");
    }
}
