//! Composite-rigid-body algorithm: the joint-space mass matrix M(q).
//!
//! In the world frame the composite inertia of a subtree is the plain sum of its bodies'
//! inertias, and M[j, i] = Sⱼ · (Icᵢ Sᵢ) for every ancestor j of i: no coordinate changes.

use nalgebra::DMatrix;

use crate::data::Data;
use crate::kinematics::body_placements_and_inertias;
use crate::lane::Lane;
use crate::model::{Model, NO_PARENT};

/// The symmetric positive-definite mass matrix M(q) (both triangles filled).
pub fn mass_matrix<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d DMatrix<f64> {
    body_placements_and_inertias(model, data, q);
    mass_matrix_placed(model, data)
}

/// [`mass_matrix`] at the bodies [`crate::place_bodies`] placed (poses and world inertias
/// in `data`).
pub fn mass_matrix_placed<'d>(model: &Model, data: &'d mut Data) -> &'d DMatrix<f64> {
    composite_mass_matrix(model, data);
    &data.mass_matrix
}

pub(crate) fn composite_mass_matrix(model: &Model, data: &mut Data) {
    composite(model, data)
}

/// [`composite_mass_matrix`] for `f64` or four states side by side ([`crate::F64x4`]).
#[inline(always)]
pub(crate) fn composite<T: Lane>(model: &Model, data: &mut Data<T>) {
    let n = model.dof();
    data.composite.copy_from_slice(&data.world_inertia);
    // Column-major: entry (j, i) is m[j + i n].
    let m = data.mass_matrix.as_mut_slice();
    for i in (0..n).rev() {
        let ic = data.composite[i];
        let f = ic.mul(&data.joint_motion[i]);
        let mut j = i;
        while j != NO_PARENT {
            let mji = data.joint_motion[j].dot(&f);
            m[j + i * n] = mji;
            m[i + j * n] = mji;
            j = model.parents[j];
        }
        // Entries between joints on different branches are never written: they keep the
        // zeros of `Data::new`.
        let p = model.parents[i];
        if p != NO_PARENT {
            data.composite[p] += ic;
        }
    }
}
