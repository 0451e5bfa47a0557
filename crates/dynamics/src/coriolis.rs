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
use crate::rnea::rnea_passes;

pub fn coriolis_matrix<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
) -> &'d DMatrix<f64> {
    let n = model.dof();
    body_placements_and_inertias(model, data, q);
    // Body twists (and, unused here, the velocity product).
    rnea_passes(model, data, v, None, false, None);
    data.coriolis_matrix.fill(0.0);
    for b in 0..n {
        let inertia = data.world_inertia[b];
        let vb = data.velocity[b];
        let h = inertia.mul(&vb);
        let mut j = b;
        while j != NO_PARENT {
            let s = data.joint_motion[j];
            // Ṡⱼ = vⱼ × Sⱼ: the column moves with the body it belongs to.
            let s_dot = data.velocity[j].cross(&s);
            let is = inertia.mul(&s);
            let col = inertia.mul(&s_dot)
                + (vb.cross_force(&is) - inertia.mul(&vb.cross(&s)) + s.cross_force(&h)).scale(0.5);
            let mut k = b;
            while k != NO_PARENT {
                data.coriolis_matrix[(k, j)] += data.joint_motion[k].dot(&col);
                k = model.parents[k];
            }
            j = model.parents[j];
        }
    }
    &data.coriolis_matrix
}
