//! The Coriolis matrix C(q, v) in its Christoffel-symbol form, so that Ṁ − 2C is
//! skew-symmetric (the property passivity-based controllers and observers rely on).
//!
//! With Jᵦ the world Jacobian of body b (columns Sⱼ for its ancestors j), the factorization
//! C = Σᵦ Jᵦᵀ (Iᵦ J̇ᵦ + Bᵦ Jᵦ), Bᵦ = ½ (vᵦ×* Iᵦ − Iᵦ vᵦ× + (Iᵦ vᵦ)×̄), where (f ×̄) m = m ×* f,
//! gives the Christoffel symbols (Echeandia & Wensing, "Numerical methods to compute the
//! Coriolis matrix and Christoffel symbols for rigid-body systems", 2021).

use nalgebra::{DMatrix, DVector};

use crate::data::Data;
use crate::kinematics::body_placements_and_inertias;
use crate::model::{Model, NO_PARENT};
use crate::spatial::Motion;

/// C(q, v) (both arguments in joint order, rad and rad/s). Leaves the body placements,
/// the world inertias and the body twists at (q, v) in `data`.
pub fn coriolis_matrix<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
) -> &'d DMatrix<f64> {
    body_placements_and_inertias(model, data, q);
    coriolis_matrix_placed(model, data, v)
}

/// [`coriolis_matrix`] at the bodies [`crate::place_bodies`] placed (poses, joint twists
/// and world inertias in `data`), for joint velocities `v` (rad/s). Leaves the body twists
/// at (q, v) in `data`.
pub fn coriolis_matrix_placed<'d>(
    model: &Model,
    data: &'d mut Data,
    v: &[f64],
) -> &'d DMatrix<f64> {
    twists_and_column_rates(model, data, v);
    let n = model.dof();
    // Column-major: entry (k, j) is c[k + j n], column j a contiguous slice.
    let c = data.coriolis_matrix.as_mut_slice();
    c.fill(0.0);
    for b in 0..n {
        let inertia = data.world_inertia[b];
        let vb = data.velocity[b];
        let h = inertia.mul(&vb);
        let mut j = b;
        while j != NO_PARENT {
            let s = data.joint_motion[j];
            let s_dot = data.bias_acc[j];
            let is = inertia.mul(&s);
            let col = inertia.mul(&s_dot)
                + (vb.cross_force(&is) - inertia.mul(&vb.cross(&s)) + s.cross_force(&h)).scale(0.5);
            let cj = &mut c[j * n..(j + 1) * n];
            let mut k = b;
            while k != NO_PARENT {
                cj[k] += data.joint_motion[k].dot(&col);
                k = model.parents[k];
            }
            j = model.parents[j];
        }
    }
    &data.coriolis_matrix
}

/// The body twists vᵦ as RNEA's forward pass makes them (that pass's accelerations and
/// wrenches are not needed here) into `data.velocity`, and each joint's Ṡⱼ = vⱼ × Sⱼ (the
/// column moves with the body it belongs to) into `data.bias_acc` (ABA's scratch): once
/// per joint, not once per descendant body.
#[inline]
fn twists_and_column_rates(model: &Model, data: &mut Data, v: &[f64]) {
    let n = model.dof();
    assert_eq!(
        v.len(),
        n,
        "v has {} entries, the model has {n} joints",
        v.len()
    );
    for i in 0..n {
        let p = model.parents[i];
        let vp = if p == NO_PARENT {
            Motion::ZERO
        } else {
            data.velocity[p]
        };
        let s = data.joint_motion[i];
        let vi = vp + s.scale(v[i]);
        data.velocity[i] = vi;
        data.bias_acc[i] = vi.cross(&s);
    }
}

/// Cᵀ(q, v) v (N·m), what the momentum observer needs of C, in O(n) and without forming
/// C, at the bodies [`crate::place_bodies`] placed, for joint velocities `v` (rad/s).
///
/// With the factorization above, (Cᵀ v)ⱼ = Σᵦ vᵦ · colᵦⱼ over the bodies b of j's subtree
/// (vᵦ = Σₖ Sₖ vₖ over b's chain), colᵦⱼ = Iᵦ Ṡⱼ + ½ (vᵦ ×* Iᵦ Sⱼ − Iᵦ (vᵦ × Sⱼ) + Sⱼ ×* hᵦ),
/// hᵦ = Iᵦ vᵦ. The bracket pairs to zero with vᵦ: vᵦ · (vᵦ ×* f) = 0, and as Iᵦ is
/// symmetric vᵦ · Iᵦ (vᵦ × Sⱼ) = (vᵦ × Sⱼ) · hᵦ = vᵦ · (Sⱼ ×* hᵦ). So
/// (Cᵀ v)ⱼ = Ṡⱼ · Σᵦ hᵦ, the subtree's momentum: one backward pass. The same figures as
/// `coriolis_matrix(..)ᵀ v` up to rounding (not to the bit: the sums run in another
/// order). Leaves the body twists in `data` and overwrites its body wrenches.
pub fn coriolis_transpose_product_placed<'d>(
    model: &Model,
    data: &'d mut Data,
    v: &[f64],
) -> &'d DVector<f64> {
    twists_and_column_rates(model, data, v);
    let n = model.dof();
    for i in 0..n {
        data.force[i] = data.world_inertia[i].mul(&data.velocity[i]);
    }
    for i in (0..n).rev() {
        let h = data.force[i];
        data.coriolis_transpose_product[i] = data.bias_acc[i].dot(&h);
        let p = model.parents[i];
        if p != NO_PARENT {
            data.force[p] += h;
        }
    }
    &data.coriolis_transpose_product
}
