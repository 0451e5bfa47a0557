//! The Coriolis matrix C(q, v) in its Christoffel-symbol form, so that Ṁ − 2C is
//! skew-symmetric (the property passivity-based controllers and observers rely on).
//!
//! With Jᵦ the world Jacobian of body b (columns Sⱼ for its ancestors j), the factorization
//! C = Σᵦ Jᵦᵀ (Iᵦ J̇ᵦ + Bᵦ Jᵦ), Bᵦ = ½ (vᵦ×* Iᵦ − Iᵦ vᵦ× + (Iᵦ vᵦ)×̄), where (f ×̄) m = m ×* f,
//! gives the Christoffel symbols (Echeandia & Wensing, "Numerical methods to compute the
//! Coriolis matrix and Christoffel symbols for rigid-body systems", 2021).

use nalgebra::DMatrix;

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
    let n = model.dof();
    assert_eq!(
        v.len(),
        n,
        "v has {} entries, the model has {n} joints",
        v.len()
    );
    // The body twists as RNEA's forward pass makes them (that pass's accelerations and
    // wrenches are not needed here), and each joint's Ṡⱼ = vⱼ × Sⱼ (the column moves with
    // the body it belongs to): once per joint, not once per descendant body. `bias_acc`
    // is ABA's scratch.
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
