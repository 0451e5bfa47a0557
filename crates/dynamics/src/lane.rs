//! The number type the placement and ABA kernels run on: `f64` (one state), or [`F64x4`]
//! (four states of one robot side by side, structure of arrays, for a batched loop).
//!
//! Every operation of [`F64x4`] is the `f64` operation on each lane, in the same order, and
//! nothing is fused (no FMA, no reassociation): a kernel written once over [`Lane`] gives, in
//! each lane of `F64x4`, the bits that the `f64` instance gives for that state. The lanes
//! are plain arrays: LLVM turns the per-lane loops into SSE2 pairs, or AVX quadruples inside
//! the kernels compiled for AVX ([`crate::batch`] picks them at run time).

use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use nalgebra::{
    ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign, Matrix3, Scalar, Vector3,
};
use num_traits::{One, Zero};

/// A real number, or several side by side (see the module's doc).
pub trait Lane:
    Scalar
    + Copy
    + Default
    + Zero
    + One
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + ClosedDivAssign
    + Neg<Output = Self>
{
    /// States side by side.
    const LANES: usize;
    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// Lane `k`'s value.
    fn lane(self, k: usize) -> f64;
    /// Sets lane `k`.
    fn set_lane(&mut self, k: usize, x: f64);
    /// `(sin x, cos x)` of each lane (musl's algorithms through the `libm` crate).
    fn lane_sin_cos(self) -> (Self, Self);
    /// A model's `f64` constant in every lane: for `f64` the value itself (a plain copy, no
    /// per-entry map in the scalar kernels).
    #[inline(always)]
    fn splat_vector(v: &Vector3<f64>) -> Vector3<Self> {
        v.map(Self::splat)
    }
    #[inline(always)]
    fn splat_matrix(m: &Matrix3<f64>) -> Matrix3<Self> {
        m.map(Self::splat)
    }
}

impl Lane for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn lane(self, _k: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn set_lane(&mut self, _k: usize, x: f64) {
        *self = x;
    }
    #[inline(always)]
    fn lane_sin_cos(self) -> (f64, f64) {
        libm::sincos(self)
    }
    #[inline(always)]
    fn splat_vector(v: &Vector3<f64>) -> Vector3<f64> {
        *v
    }
    #[inline(always)]
    fn splat_matrix(m: &Matrix3<f64>) -> Matrix3<f64> {
        *m
    }
}

/// Four `f64` lanes (see the module's doc).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct F64x4(pub [f64; 4]);

impl F64x4 {
    /// Lane `k` is `f(k)`.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> F64x4 {
        F64x4(std::array::from_fn(f))
    }

    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    #[inline(always)]
    fn zip(self, o: F64x4, f: impl Fn(f64, f64) -> f64) -> F64x4 {
        let (a, b) = (self.0, o.0);
        F64x4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
    }
}

// Built for AVX (as the workspace is, with target-cpu=native), each operation is one AVX
// instruction on a __m256d: through the arrays, LLVM kept the kernels' lanes in memory
// (four lanes of placements took 1550 ns, with the intrinsics 770). Either way each lane
// is the f64 operation, so the bits are the same.
#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
macro_rules! lane_op {
    ($tr:ident, $f:ident, $tra:ident, $fa:ident, $op:tt, $avx:ident) => {
        impl $tr for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $f(self, o: F64x4) -> F64x4 {
                // SAFETY: built with AVX enabled (the cfg above); [f64; 4] and __m256d are
                // both 32 bytes, any bits a valid value of either.
                unsafe {
                    let a: __m256d = std::mem::transmute(self.0);
                    let b: __m256d = std::mem::transmute(o.0);
                    F64x4(std::mem::transmute($avx(a, b)))
                }
            }
        }
        impl $tra for F64x4 {
            #[inline(always)]
            fn $fa(&mut self, o: F64x4) {
                *self = *self $op o;
            }
        }
    };
}
#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
mod ops_avx {
    use super::*;
    use std::arch::x86_64::{__m256d, _mm256_add_pd, _mm256_div_pd, _mm256_mul_pd, _mm256_sub_pd};
    lane_op!(Add, add, AddAssign, add_assign, +, _mm256_add_pd);
    lane_op!(Sub, sub, SubAssign, sub_assign, -, _mm256_sub_pd);
    lane_op!(Mul, mul, MulAssign, mul_assign, *, _mm256_mul_pd);
    lane_op!(Div, div, DivAssign, div_assign, /, _mm256_div_pd);
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
macro_rules! lane_op {
    ($tr:ident, $f:ident, $tra:ident, $fa:ident, $op:tt) => {
        impl $tr for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $f(self, o: F64x4) -> F64x4 {
                self.zip(o, |a, b| a $op b)
            }
        }
        impl $tra for F64x4 {
            #[inline(always)]
            fn $fa(&mut self, o: F64x4) {
                *self = self.zip(o, |a, b| a $op b);
            }
        }
    };
}
#[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
mod ops_base {
    use super::*;
    lane_op!(Add, add, AddAssign, add_assign, +);
    lane_op!(Sub, sub, SubAssign, sub_assign, -);
    lane_op!(Mul, mul, MulAssign, mul_assign, *);
    lane_op!(Div, div, DivAssign, div_assign, /);
}

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        F64x4(self.0.map(|a| -a))
    }
}

impl Zero for F64x4 {
    #[inline(always)]
    fn zero() -> Self {
        F64x4([0.0; 4])
    }
    fn is_zero(&self) -> bool {
        self.0.iter().all(|a| *a == 0.0)
    }
}

impl One for F64x4 {
    #[inline(always)]
    fn one() -> Self {
        F64x4([1.0; 4])
    }
}

impl Lane for F64x4 {
    const LANES: usize = 4;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x4([x; 4])
    }
    #[inline(always)]
    fn lane(self, k: usize) -> f64 {
        self.0[k]
    }
    #[inline(always)]
    fn set_lane(&mut self, k: usize, x: f64) {
        self.0[k] = x;
    }
    #[inline(always)]
    fn lane_sin_cos(self) -> (Self, Self) {
        let mut s = F64x4::default();
        let mut c = F64x4::default();
        for k in 0..4 {
            (s.0[k], c.0[k]) = libm::sincos(self.0[k]);
        }
        (s, c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_lane_is_the_scalar_operation() {
        let a = F64x4([0.1, -2.5, 1e300, 3.0]);
        let b = F64x4([0.3, 7.0, 1e10, -0.0]);
        for k in 0..4 {
            let (x, y) = (a.0[k], b.0[k]);
            assert_eq!((a + b).0[k].to_bits(), (x + y).to_bits());
            assert_eq!((a - b).0[k].to_bits(), (x - y).to_bits());
            assert_eq!((a * b).0[k].to_bits(), (x * y).to_bits());
            assert_eq!((a / b).0[k].to_bits(), (x / y).to_bits());
            assert_eq!((-a).0[k].to_bits(), (-x).to_bits());
            let (s, c) = a.lane_sin_cos();
            let (s1, c1) = x.lane_sin_cos();
            assert_eq!(
                (s.0[k].to_bits(), c.0[k].to_bits()),
                (s1.to_bits(), c1.to_bits())
            );
        }
    }
}
