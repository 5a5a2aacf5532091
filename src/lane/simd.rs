//! Fixed-width SIMD lane types.
//!
//! They are plain `[f64; 8]` / `[f32; 16]` arrays whose element-wise operators are
//! `#[inline(always)]` loops. Compiled inside a function with
//! `#[target_feature(enable = "avx512f")]` (or `avx2`) the loops become single vector
//! instructions; the instruction set is therefore chosen once per batch by the caller
//! (`crate::batch::Isa`), not by `-C target-cpu`. Element-wise IEEE operations give the
//! same bits as the scalar reference in every lane.

use super::Lane;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

macro_rules! simd_lane {
    ($name:ident, $mask:ident, $t:ty, $bits:ty, $w:expr, $prec:expr, $align:expr, $rsqrt:path, $cbrt:path) => {
        /// A SIMD lane value; see the module documentation.
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[repr(C, align($align))]
        pub struct $name(pub [$t; $w]);

        /// Per-lane mask of
        #[doc = stringify!($name)]
        /// : all bits set (true) or clear (false) in an integer of the lane's width, as a
        /// vector compare produces it, so selects are bitwise blends the compiler keeps in
        /// vector registers (a `[bool; N]` mask splits the vectors apart).
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[repr(C, align($align))]
        pub struct $mask(pub [$bits; $w]);

        impl Add for $name {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: Self) -> Self {
                let mut r = self.0;
                for i in 0..$w {
                    r[i] += o.0[i];
                }
                Self(r)
            }
        }
        impl Sub for $name {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: Self) -> Self {
                let mut r = self.0;
                for i in 0..$w {
                    r[i] -= o.0[i];
                }
                Self(r)
            }
        }
        impl Mul for $name {
            type Output = Self;
            #[inline(always)]
            fn mul(self, o: Self) -> Self {
                let mut r = self.0;
                for i in 0..$w {
                    r[i] *= o.0[i];
                }
                Self(r)
            }
        }
        impl Div for $name {
            type Output = Self;
            #[inline(always)]
            fn div(self, o: Self) -> Self {
                let mut r = self.0;
                for i in 0..$w {
                    r[i] /= o.0[i];
                }
                Self(r)
            }
        }
        impl Neg for $name {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                let mut r = self.0;
                for v in r.iter_mut() {
                    *v = -*v;
                }
                Self(r)
            }
        }
        impl AddAssign for $name {
            #[inline(always)]
            fn add_assign(&mut self, o: Self) {
                *self = *self + o;
            }
        }
        impl SubAssign for $name {
            #[inline(always)]
            fn sub_assign(&mut self, o: Self) {
                *self = *self - o;
            }
        }
        impl MulAssign for $name {
            #[inline(always)]
            fn mul_assign(&mut self, o: Self) {
                *self = *self * o;
            }
        }

        impl Lane for $name {
            type Mask = $mask;
            const WIDTH: usize = $w;
            const PRECISION: &'static str = $prec;
            const MAX: f64 = <$t>::MAX as f64;

            #[inline(always)]
            fn splat(v: f64) -> Self {
                Self([v as $t; $w])
            }
            #[inline(always)]
            fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
                let mut r = [0.0 as $t; $w];
                for (i, v) in r.iter_mut().enumerate() {
                    *v = f(i) as $t;
                }
                Self(r)
            }
            #[inline(always)]
            fn extract(self, i: usize) -> f64 {
                self.0[i] as f64
            }
            #[inline(always)]
            fn set(&mut self, i: usize, v: f64) {
                self.0[i] = v as $t;
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                let mut r = self.0;
                for v in r.iter_mut() {
                    *v = v.sqrt();
                }
                Self(r)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                let mut r = self.0;
                for v in r.iter_mut() {
                    *v = v.abs();
                }
                Self(r)
            }
            #[inline(always)]
            fn max(self, o: Self) -> Self {
                let mut r = self.0;
                for i in 0..$w {
                    r[i] = if r[i] > o.0[i] { r[i] } else { o.0[i] };
                }
                Self(r)
            }
            #[inline(always)]
            fn min(self, o: Self) -> Self {
                let mut r = self.0;
                for i in 0..$w {
                    r[i] = if r[i] < o.0[i] { r[i] } else { o.0[i] };
                }
                Self(r)
            }
            #[inline(always)]
            fn gt(self, o: Self) -> $mask {
                let mut m = [0 as $bits; $w];
                for i in 0..$w {
                    m[i] = if self.0[i] > o.0[i] { <$bits>::MAX } else { 0 };
                }
                $mask(m)
            }
            #[inline(always)]
            fn ge(self, o: Self) -> $mask {
                let mut m = [0 as $bits; $w];
                for i in 0..$w {
                    m[i] = if self.0[i] >= o.0[i] { <$bits>::MAX } else { 0 };
                }
                $mask(m)
            }
            #[inline(always)]
            fn lt(self, o: Self) -> $mask {
                let mut m = [0 as $bits; $w];
                for i in 0..$w {
                    m[i] = if self.0[i] < o.0[i] { <$bits>::MAX } else { 0 };
                }
                $mask(m)
            }
            #[inline(always)]
            fn select(m: $mask, a: Self, b: Self) -> Self {
                let mut r = b.0;
                for i in 0..$w {
                    r[i] = <$t>::from_bits((a.0[i].to_bits() & m.0[i]) | (b.0[i].to_bits() & !m.0[i]));
                }
                Self(r)
            }
            #[inline(always)]
            fn and(a: $mask, b: $mask) -> $mask {
                let mut m = a.0;
                for i in 0..$w {
                    m[i] &= b.0[i];
                }
                $mask(m)
            }
            #[inline(always)]
            fn or(a: $mask, b: $mask) -> $mask {
                let mut m = a.0;
                for i in 0..$w {
                    m[i] |= b.0[i];
                }
                $mask(m)
            }
            #[inline(always)]
            fn not(a: $mask) -> $mask {
                let mut m = a.0;
                for v in m.iter_mut() {
                    *v = !*v;
                }
                $mask(m)
            }
            #[inline(always)]
            fn mask_splat(v: bool) -> $mask {
                $mask([if v { <$bits>::MAX } else { 0 }; $w])
            }
            #[inline(always)]
            fn mask_extract(m: $mask, i: usize) -> bool {
                m.0[i] != 0
            }
            #[inline(always)]
            fn any(m: $mask) -> bool {
                let mut acc = 0 as $bits;
                for v in m.0 {
                    acc |= v;
                }
                acc != 0
            }
            #[inline(always)]
            fn rsqrt(self) -> Self {
                let mut r = self.0;
                for v in r.iter_mut() {
                    *v = $rsqrt(*v);
                }
                Self(r)
            }
            #[inline(always)]
            fn cbrt(self) -> Self {
                let mut r = self.0;
                for v in r.iter_mut() {
                    *v = $cbrt(*v);
                }
                Self(r)
            }
            #[inline(always)]
            fn is_finite(self) -> $mask {
                // Finite iff the exponent field is not all ones.
                let exp = <$t>::INFINITY.to_bits();
                let mut m = [0 as $bits; $w];
                for i in 0..$w {
                    m[i] = if self.0[i].to_bits() & exp != exp { <$bits>::MAX } else { 0 };
                }
                $mask(m)
            }
        }
    };
}

// Each lane applies the scalar function of its precision: F64x8 is the f64 reference per lane,
// F32x16 the f32 twin (`super::scalar_f32`) per lane.
simd_lane!(F64x8, M64x8, f64, u64, 8, "f64", 64, super::rsqrt_f64, super::cbrt_portable);
simd_lane!(F32x16, M32x16, f32, u32, 16, "f32", 64, super::rsqrt_f32, super::cbrt_f32);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn select_and_compare_are_per_lane() {
        let a = F64x8::from_fn(|i| i as f64);
        let m = a.gt(F64x8::splat(3.5));
        let r = F64x8::select(m, a, -a);
        for i in 0..8 {
            let expect = if i as f64 > 3.5 { i as f64 } else { -(i as f64) };
            assert_eq!(r.extract(i), expect);
        }
        assert!(F64x8::any(m) && !F64x8::all(m));
    }

    #[test]
    fn rsqrt_and_cbrt_lanes_equal_their_scalar_functions() {
        let x8 = F64x8::from_fn(|i| 0.37 + 13.1 * i as f64);
        let x16 = F32x16::from_fn(|i| 0.37 + 13.1 * i as f64);
        for i in 0..16 {
            let xi = (0.37 + 13.1 * i as f64) as f32;
            assert_eq!(x16.rsqrt().extract(i), crate::lane::rsqrt_f32(xi) as f64);
            assert_eq!(x16.cbrt().extract(i), crate::lane::cbrt_f32(xi) as f64);
        }
        for i in 0..8 {
            let xi = 0.37 + 13.1 * i as f64;
            assert_eq!(x8.rsqrt().extract(i).to_bits(), crate::lane::rsqrt_f64(xi).to_bits());
            assert_eq!(x8.cbrt().extract(i).to_bits(), crate::lane::cbrt_portable(xi).to_bits());
        }
    }

    #[test]
    fn f32_lanes_round_to_f32() {
        let a = F32x16::splat(0.1);
        assert_eq!(a.extract(15), 0.1f32 as f64);
    }
}
