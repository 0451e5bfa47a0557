//! The number type the dynamics kernels run on: `f64` (one state), or [`F64x4`] (four
//! states of one robot side by side, structure of arrays, for a batched loop).
//!
//! Every operation of [`F64x4`] is the `f64` operation on each lane, in the same order, and
//! nothing is fused (no FMA, no reassociation): a kernel written once over [`Lane`] gives, in
//! each lane of `F64x4`, the bits that the `f64` instance gives for that state. Each
//! operation is one of `wide`'s: an AVX instruction when built for AVX (the workspace is,
//! with target-cpu=native), else two SSE2 ones. sin and cos are [`sin_cos4`] for both types.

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
    /// `(sin x, cos x)` of each lane ([`sin_cos4`]).
    fn lane_sin_cos(self) -> (Self, Self);
    /// `out[i] = (sin x[i], cos x[i])` for every entry ([`sin_cos4`], on four values per
    /// call however they are laid out: a lane's bits do not depend on its neighbours).
    fn sin_cos_all(x: &[Self], out: &mut [(Self, Self)]);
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

/// `(sin x, cos x)` of four values at once: `wide`'s vector algorithm (Agner Fog's, a
/// three-part reduction by π/2 and two degree-11/12 polynomials; within 2 ulp of glibc's
/// over ±60 rad), every operation lane by lane. One state's joints go through it four at a
/// time and four states' joint one lane each: the same operations on each value either way,
/// so a batched lane keeps its scalar bits (the scalar `sincos` of libm, one value per
/// call, cost four lanes' worth of these: 20 % of placing the bodies).
#[inline(always)]
pub fn sin_cos4(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    let (s, c) = wide::f64x4::from(x).sin_cos();
    (s.to_array(), c.to_array())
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
        let (s, c) = sin_cos4([self; 4]);
        (s[0], c[0])
    }
    #[inline(always)]
    fn sin_cos_all(x: &[f64], out: &mut [(f64, f64)]) {
        assert_eq!(x.len(), out.len(), "one (sin, cos) per value");
        for (x, out) in x.chunks(4).zip(out.chunks_mut(4)) {
            let (s, c) = sin_cos4(std::array::from_fn(|k| x.get(k).copied().unwrap_or(0.0)));
            for (k, o) in out.iter_mut().enumerate() {
                *o = (s[k], c[k]);
            }
        }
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
}

// Each operation is `wide`'s on an f64x4: one AVX instruction when built for AVX (as the
// workspace is, with target-cpu=native), two SSE2 ones otherwise. Through per-lane loops on
// the arrays, LLVM kept the kernels' lanes in memory (four lanes of placements took 1550 ns,
// through wide 770). Either way each lane is the f64 operation, so the bits are the same.
macro_rules! lane_op {
    ($tr:ident, $f:ident, $tra:ident, $fa:ident, $op:tt) => {
        impl $tr for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $f(self, o: F64x4) -> F64x4 {
                F64x4((wide::f64x4::from(self.0) $op wide::f64x4::from(o.0)).to_array())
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
lane_op!(Add, add, AddAssign, add_assign, +);
lane_op!(Sub, sub, SubAssign, sub_assign, -);
lane_op!(Mul, mul, MulAssign, mul_assign, *);
lane_op!(Div, div, DivAssign, div_assign, /);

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
        let (s, c) = sin_cos4(self.0);
        (F64x4(s), F64x4(c))
    }
    #[inline(always)]
    fn sin_cos_all(x: &[F64x4], out: &mut [(F64x4, F64x4)]) {
        assert_eq!(x.len(), out.len(), "one (sin, cos) per value");
        for (x, o) in x.iter().zip(out.iter_mut()) {
            *o = x.lane_sin_cos();
        }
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

    /// Distance in units in the last place between two finite doubles of the same sign
    /// (or zeros).
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Against the platform's libm (glibc: correctly rounded in practice) on a fine grid over
    /// ±60 rad and on the joint angles' usual range: within 2 ulp, or 2.3e-16 absolute
    /// where the value crosses zero (a few ulp of a tiny number).
    #[test]
    fn sin_cos4_is_within_two_ulp_of_the_platform() {
        let n = 200_000;
        for i in 0..n {
            let x = -60.0 + 120.0 * (i as f64 + 0.37) / n as f64;
            let xs = [x, x * 0.05, -x * 1e-3, x * 1e-7];
            let (s, c) = sin_cos4(xs);
            for k in 0..4 {
                let (rs, rc) = xs[k].sin_cos();
                for (got, want, what) in [(s[k], rs, "sin"), (c[k], rc, "cos")] {
                    let ok = ulps(got, want) <= 2 || (got - want).abs() <= 2.3e-16;
                    assert!(ok, "{what}({}) = {got:e}, the platform's {want:e}", xs[k]);
                }
            }
        }
        let (s, c) = sin_cos4([f64::NAN, f64::INFINITY, 0.0, -0.0]);
        assert!(s[0].is_nan() && c[0].is_nan() && s[1].is_nan() && c[1].is_nan());
        assert_eq!((s[2].to_bits(), c[2]), (0.0f64.to_bits(), 1.0));
        assert_eq!((s[3].to_bits(), c[3]), ((-0.0f64).to_bits(), 1.0));
    }

    /// A value's sin and cos do not depend on the lane it is in or on its neighbours: one
    /// state's joints four at a time (`f64::sin_cos_all`, the last group padded) and four
    /// states' joints one lane each give the same bits.
    #[test]
    fn sin_cos_all_is_lane_by_lane() {
        let x: Vec<f64> = (0..7).map(|i| 0.9 * i as f64 - 2.8).collect();
        let mut one = vec![(0.0, 0.0); 7];
        f64::sin_cos_all(&x, &mut one);
        let lanes: Vec<F64x4> = x
            .iter()
            .map(|&v| F64x4([v * 3.0, v, -v, 1e3 + v]))
            .collect();
        let mut four = vec![(F64x4::zero(), F64x4::zero()); 7];
        F64x4::sin_cos_all(&lanes, &mut four);
        for i in 0..7 {
            assert_eq!(
                four[i].0 .0[1].to_bits(),
                one[i].0.to_bits(),
                "sin, joint {i}"
            );
            assert_eq!(
                four[i].1 .0[1].to_bits(),
                one[i].1.to_bits(),
                "cos, joint {i}"
            );
            assert_eq!(x[i].lane_sin_cos(), one[i]);
        }
    }
}
