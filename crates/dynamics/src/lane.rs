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
    /// Lane `k`'s value, read in place (by value, a run-time `k` sent the whole vector
    /// through the stack for every lane taken out).
    fn lane(&self, k: usize) -> f64;
    /// Sets lane `k`.
    fn set_lane(&mut self, k: usize, x: f64);
    /// `(sin x, cos x)` of each lane ([`sin_cos4`]).
    fn lane_sin_cos(self) -> (Self, Self);
    /// `out[i] = (sin x[i], cos x[i])` for every entry ([`sin_cos4`], on four values per
    /// call however they are laid out: a lane's bits do not depend on its neighbours).
    fn sin_cos_all(x: &[Self], out: &mut [(Self, Self)]);
    /// `f64::min`, `f64::max` and `f64::sqrt` of each lane (lane by lane with `f64`'s own
    /// operations, signed zeros and NaN included: a contact law in lanes keeps its scalar
    /// bits).
    fn lane_min(self, other: Self) -> Self;
    fn lane_max(self, other: Self) -> Self;
    fn lane_sqrt(self) -> Self;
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

/// `(sin x, cos x)` of four values at once, lane by lane, in [`F64x4`]'s arithmetic (no FMA):
/// x reduced by the nearest multiple k of π/2 in three parts (Cody and Waite; the parts'
/// products with k exact for |x| below 4e8 rad), then Cephes' minimax polynomials of
/// degree 11 (sin) and 12 (cos) on |r| ≤ π/4, swapped and signed by k's quadrant. Within
/// 2 ulp of glibc over ±60 rad (tests below); NaN for ±∞ and NaN.
///
/// One state's joints go through it four at a time and four states' joint one lane each:
/// the same operations on each value either way, so a batched lane keeps its scalar bits.
/// And no fused multiply-add anywhere (IEEE add, sub, mul and rounding only), so the bits
/// do not depend on whether the CPU has FMA (wide's own sin_cos fuses where it does).
/// libm's one-value `sincos` it replaces was a fifth of placing the bodies.
#[inline(always)]
pub fn sin_cos4(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    // π/2 = P1 + P2 + P3: P1 and P2 with 25 and 24 significant bits, P3 the rest.
    const P1: f64 = 1.570_796_310_901_641_8;
    const P2: f64 = 1.589_325_471_229_585_7e-8;
    const P3: f64 = 6.123_233_995_736_766e-17;
    const S: [f64; 6] = [
        -0.166_666_666_666_666_3,
        0.008_333_333_333_322_118,
        -0.000_198_412_698_295_895_4,
        2.755_731_362_138_572_2e-6,
        -2.505_074_776_285_780_7e-8,
        1.589_623_015_765_465_6e-10,
    ];
    const C: [f64; 6] = [
        0.041_666_666_666_666_595,
        -0.001_388_888_888_887_305_6,
        2.480_158_728_885_170_4e-5,
        -2.755_731_417_929_674e-7,
        2.087_570_084_197_473e-9,
        -1.135_853_652_138_768_2e-11,
    ];
    let xa = F64x4(x.map(f64::abs));
    let k = F64x4(
        (xa * F64x4::splat(std::f64::consts::FRAC_2_PI))
            .0
            .map(f64::round_ties_even),
    );
    let r = ((xa - k * F64x4::splat(P1)) - k * F64x4::splat(P2)) - k * F64x4::splat(P3);
    let r2 = r * r;
    let horner = |p: &[f64; 6]| {
        p.iter()
            .rev()
            .skip(1)
            .fold(F64x4::splat(p[5]), |acc, &c| acc * r2 + F64x4::splat(c))
    };
    let sin_r = r + (r * r2) * horner(&S);
    let cos_r = (F64x4::one() - F64x4::splat(0.5) * r2) + (r2 * r2) * horner(&C);
    let k = k.0;
    quadrant_on_lanes(x, k, sin_r.0, cos_r.0).unwrap_or_else(|| quadrant(x, k, sin_r.0, cos_r.0))
}

/// sin x and cos x of each lane from sin r and cos r, r = |x| − kπ/2: k is a
/// non-negative whole number (below 2^53 where the reduction holds), its low two bits the
/// quadrant: sin(r + qπ/2) is ±sin r or ±cos r. Signs are set on the bits (sin is odd,
/// cos even). NaN where x is not finite.
fn quadrant(x: [f64; 4], k: [f64; 4], sin_r: [f64; 4], cos_r: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    let (mut s, mut c) = ([0.0; 4], [0.0; 4]);
    for l in 0..4 {
        let q = k[l] as u64;
        let (a, b) = if q & 1 == 1 {
            (cos_r[l], sin_r[l])
        } else {
            (sin_r[l], cos_r[l])
        };
        let sin_sign = ((q >> 1) & 1) ^ (x[l].to_bits() >> 63);
        let cos_sign = (q.wrapping_add(1) >> 1) & 1;
        s[l] = f64::from_bits(a.to_bits() ^ (sin_sign << 63));
        c[l] = f64::from_bits(b.to_bits() ^ (cos_sign << 63));
        if !x[l].is_finite() {
            (s[l], c[l]) = (f64::NAN, f64::NAN);
        }
    }
    (s, c)
}

/// [`quadrant`] on all four lanes at once, when every k is below 2^52 (every finite |x|
/// under 7e15 rad), else `None`: then the quadrant's bits are those of k + 2^52's
/// significand, and each lane gets the same selection and sign bits as in [`quadrant`]
/// (test `quadrant_on_lanes_is_the_lane_by_lane_one`). Lane by lane the selection was a
/// third of the placements' sine and cosine.
#[inline(always)]
fn quadrant_on_lanes(
    x: [f64; 4],
    k: [f64; 4],
    sin_r: [f64; 4],
    cos_r: [f64; 4],
) -> Option<([f64; 4], [f64; 4])> {
    use wide::{f64x4, u64x4};
    const TWO_52: f64 = 4_503_599_627_370_496.0;
    let k = f64x4::from(k);
    // False for NaN and ∞ too: those take the lane-by-lane path.
    if !k.simd_lt(f64x4::splat(TWO_52)).all() {
        return None;
    }
    let sign = u64x4::splat(1 << 63);
    let q = (k + f64x4::splat(TWO_52)).to_bits();
    let odd = (q & u64x4::splat(1)).simd_eq(u64x4::splat(1));
    let (sin_r, cos_r) = (f64x4::from(sin_r).to_bits(), f64x4::from(cos_r).to_bits());
    let a = odd.bitselect(cos_r, sin_r);
    let b = odd.bitselect(sin_r, cos_r);
    // Bit 1 of q, and of q + 1, to the sign bit.
    let sin_sign = ((q << 62) & sign) ^ (f64x4::from(x).to_bits() & sign);
    let cos_sign = ((q + u64x4::splat(1)) << 62) & sign;
    Some((
        f64x4::from_bits(a ^ sin_sign).to_array(),
        f64x4::from_bits(b ^ cos_sign).to_array(),
    ))
}

impl Lane for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn lane(&self, _k: usize) -> f64 {
        *self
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
    fn lane_min(self, other: f64) -> f64 {
        self.min(other)
    }
    #[inline(always)]
    fn lane_max(self, other: f64) -> f64 {
        self.max(other)
    }
    #[inline(always)]
    fn lane_sqrt(self) -> f64 {
        self.sqrt()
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
    fn lane(&self, k: usize) -> f64 {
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
    #[inline(always)]
    fn lane_min(self, other: F64x4) -> F64x4 {
        F64x4::from_fn(|k| self.0[k].min(other.0[k]))
    }
    #[inline(always)]
    fn lane_max(self, other: F64x4) -> F64x4 {
        F64x4::from_fn(|k| self.0[k].max(other.0[k]))
    }
    #[inline(always)]
    fn lane_sqrt(self) -> F64x4 {
        F64x4::from_fn(|k| self.0[k].sqrt())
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
            assert_eq!(a.lane_min(b).0[k].to_bits(), x.lane_min(y).to_bits());
            assert_eq!(a.lane_max(b).0[k].to_bits(), x.lane_max(y).to_bits());
            assert_eq!(a.lane_sqrt().0[k].to_bits(), x.lane_sqrt().to_bits());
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
    /// where the value crosses zero (a few ulp of a tiny number); far out to 3e8 rad within
    /// 3e-16.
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
        // Far from zero (a wound-up joint, a diverging run) the reduction stays exact.
        let far = [1e3, -12_345.678, 1e5, 3e8];
        let (s, c) = sin_cos4(far);
        for k in 0..4 {
            let (rs, rc) = far[k].sin_cos();
            assert!(
                (s[k] - rs).abs() <= 3e-16,
                "sin({}) = {:e}, {rs:e}",
                far[k],
                s[k]
            );
            assert!(
                (c[k] - rc).abs() <= 3e-16,
                "cos({}) = {:e}, {rc:e}",
                far[k],
                c[k]
            );
        }
        let (s, c) = sin_cos4([f64::NAN, f64::INFINITY, 0.0, -0.0]);
        assert!(s[0].is_nan() && c[0].is_nan() && s[1].is_nan() && c[1].is_nan());
        assert_eq!((s[2].to_bits(), c[2]), (0.0f64.to_bits(), 1.0));
        assert_eq!((s[3].to_bits(), c[3]), ((-0.0f64).to_bits(), 1.0));
    }

    /// The four-lane quadrant selection gives [`quadrant`]'s bits: k on both sides of
    /// every quadrant boundary from 0 to just under 2^52, x of either sign (±0 included),
    /// and each r's sine and cosine of either sign; where it declines (k at or past 2^52,
    /// ±∞, NaN) the lane-by-lane one runs.
    #[test]
    fn quadrant_on_lanes_is_the_lane_by_lane_one() {
        let two_52 = 4_503_599_627_370_496.0_f64;
        let mut ks: Vec<f64> = (0..64).map(|k| k as f64).collect();
        for e in 2..52 {
            let p = (1u64 << e) as f64;
            ks.extend([p - 3.0, p - 2.0, p - 1.0, p, p + 1.0, p + 2.0]);
        }
        ks.extend([two_52 - 1.0, two_52 - 2.0, 12_345_678.0, 987_654_321.0]);
        let r = [(0.3, 0.95), (-0.2, 0.98), (0.0, 1.0), (-0.0, 1.0)];
        let xs = [1.5, -1.5, 0.0, -0.0, 2e9, -7e15];
        for (n, &k0) in ks.iter().enumerate() {
            let k = [
                k0,
                ks[(n + 7) % ks.len()],
                ks[(n + 31) % ks.len()],
                ks[(n + 101) % ks.len()],
            ];
            let x = std::array::from_fn(|l| xs[(n + l) % xs.len()]);
            let sin_r = std::array::from_fn(|l| r[(n + l) % 4].0);
            let cos_r = std::array::from_fn(|l| {
                r[(n + 2 * l) % 4].1 * if (n + l) % 3 == 0 { -1.0 } else { 1.0 }
            });
            let lanes = quadrant_on_lanes(x, k, sin_r, cos_r).expect("every k is below 2^52");
            let one = quadrant(x, k, sin_r, cos_r);
            for l in 0..4 {
                assert_eq!(
                    lanes.0[l].to_bits(),
                    one.0[l].to_bits(),
                    "sin, k = {}, x = {}",
                    k[l],
                    x[l]
                );
                assert_eq!(
                    lanes.1[l].to_bits(),
                    one.1[l].to_bits(),
                    "cos, k = {}, x = {}",
                    k[l],
                    x[l]
                );
            }
        }
        for bad in [two_52, 1e17, f64::INFINITY, f64::NAN] {
            assert!(
                quadrant_on_lanes([1.0; 4], [0.0, 1.0, bad, 3.0], [0.5; 4], [0.8; 4]).is_none()
            );
        }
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
