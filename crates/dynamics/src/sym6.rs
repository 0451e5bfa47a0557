//! Symmetric 6×6 matrices for the articulated-body algorithm: an articulated inertia
//! (acting on (lin, ang) twists, world frame, world origin) is symmetric, so only its upper
//! triangle is kept, 21 entries packed row by row. ABA's backward pass is a rank-one
//! downdate and a sum per body: on the packed form each touches 21 entries instead of 36,
//! and the matrix stays exactly symmetric (the full form's two triangles drifted apart by
//! rounding, `(uᵣ/d)u꜀` against `(u꜀/d)uᵣ`).

use crate::lane::Lane;
use crate::spatial::Inertia;

/// Six entries (lin x, y, z, ang x, y, z) of a twist, or (force, torque) of a wrench.
pub(crate) type Vec6<T = f64> = [T; 6];

/// Position of entry (r, c), r ≤ c, in the packed upper triangle; (c, r) is the same.
const IDX: [[usize; 6]; 6] = {
    let mut idx = [[0; 6]; 6];
    let mut k = 0;
    let mut r = 0;
    while r < 6 {
        let mut c = r;
        while c < 6 {
            idx[r][c] = k;
            idx[c][r] = k;
            k += 1;
            c += 1;
        }
        r += 1;
    }
    idx
};

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Sym6<T = f64>(pub(crate) [T; 21]);

impl<T: Lane> Sym6<T> {
    pub(crate) fn zero() -> Sym6<T> {
        Sym6([T::zero(); 21])
    }

    /// The 6×6 form of a rigid-body inertia: `[[m 1, -[h]×], [[h]×, I_o]]`, so that
    /// `I (v, ω) = (m v − h × ω, I_o ω + h × v)`.
    #[inline(always)]
    pub(crate) fn from_inertia(i: &Inertia<T>) -> Sym6<T> {
        let (m, h, io) = (i.mass, &i.h, &i.i_o);
        let z = T::zero();
        Sym6([
            m,
            z,
            z,
            z,
            h.z,
            -h.y, // row 0
            m,
            z,
            -h.z,
            z,
            h.x, // row 1
            m,
            h.y,
            -h.x,
            z, // row 2
            io[(0, 0)],
            io[(0, 1)],
            io[(0, 2)], // row 3
            io[(1, 1)],
            io[(1, 2)], // row 4
            io[(2, 2)], // row 5
        ])
    }

    #[inline(always)]
    pub(crate) fn at(&self, r: usize, c: usize) -> T {
        self.0[IDX[r][c]]
    }

    /// `self · s`, each row summed as a tree of pairs: ABA's backward pass is one chain
    /// from the leaves to the root, so the depth of these sums is its latency.
    #[inline(always)]
    pub(crate) fn mul(&self, s: &Vec6<T>) -> Vec6<T> {
        std::array::from_fn(|r| {
            let t = |c: usize| self.at(r, c) * s[c];
            (t(0) + t(1)) + (t(2) + t(3)) + (t(4) + t(5))
        })
    }

    /// `self − w uᵀ` for `w = u d⁻¹` (a symmetric rank-one downdate).
    #[inline(always)]
    pub(crate) fn downdate(&self, u: &Vec6<T>, w: &Vec6<T>) -> Sym6<T> {
        let mut out = *self;
        for r in 0..6 {
            for c in r..6 {
                out.0[IDX[r][c]] -= w[r] * u[c];
            }
        }
        out
    }

    #[inline(always)]
    pub(crate) fn add_assign(&mut self, o: &Sym6<T>) {
        for (a, b) in self.0.iter_mut().zip(&o.0) {
            *a += *b;
        }
    }
}

/// `a · b`, summed as a tree of pairs (see [`Sym6::mul`]).
#[inline(always)]
pub(crate) fn dot6<T: Lane>(a: &Vec6<T>, b: &Vec6<T>) -> T {
    (a[0] * b[0] + a[1] * b[1]) + (a[2] * b[2] + a[3] * b[3]) + (a[4] * b[4] + a[5] * b[5])
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn packed_inertia_acts_as_the_rigid_body_inertia() {
        let i = Inertia::from_com(
            2.5,
            Vector3::new(0.1, -0.2, 0.3),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.5),
        );
        let s = Sym6::from_inertia(&i);
        let v = [0.3, -1.2, 0.7, 2.0, 0.4, -0.9];
        let f = i.mul(&crate::spatial::Motion::new(
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
        ));
        let got = s.mul(&v);
        let want = [
            f.force.x, f.force.y, f.force.z, f.torque.x, f.torque.y, f.torque.z,
        ];
        for k in 0..6 {
            assert!((got[k] - want[k]).abs() < 1e-14, "{k}: {got:?} vs {want:?}");
        }
    }

    #[test]
    fn downdate_is_the_full_rank_one_update() {
        let i = Inertia::from_com(
            1.5,
            Vector3::new(0.0, 0.1, -0.1),
            Matrix3::new(0.2, 0.0, 0.01, 0.0, 0.1, 0.0, 0.01, 0.0, 0.3),
        );
        let s = Sym6::from_inertia(&i);
        let u = [0.5, -0.1, 0.2, 0.05, 0.3, -0.4];
        let w = u.map(|x| x * 0.25);
        let d = s.downdate(&u, &w);
        for r in 0..6 {
            for c in 0..6 {
                let want = s.at(r, c) - 0.25 * u[r] * u[c];
                assert!((d.at(r, c) - want).abs() < 1e-15);
                assert_eq!(d.at(r, c), d.at(c, r));
            }
        }
    }
}
