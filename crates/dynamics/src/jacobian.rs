//! Frame Jacobians: world-aligned, at a point fixed on a body.

use nalgebra::{Matrix6xX, Vector3};

use crate::data::Data;
use crate::kinematics::body_placements;
use crate::lane::Lane;
use crate::model::{FrameId, Model, NO_PARENT};

/// Jacobian of the point `point` (given in frame `frame`'s coordinates) of the body the frame
/// rides on: rows 0..3 are the point's linear velocity, rows 3..6 the body's angular velocity,
/// both in world coordinates, so `[ṗ; ω] = J q̇`. Also leaves body poses in `data`.
pub fn frame_jacobian(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
    point: &Vector3<f64>,
    jac: &mut Matrix6xX<f64>,
) {
    body_placements(model, data, q);
    frame_jacobian_from_placements(model, data, frame, point, jac);
}

/// [`frame_jacobian`] for the configuration whose body placements `data` already holds (left
/// by [`crate::frame_pose_at`] or [`crate::forward_kinematics`] with the same `q`).
pub fn frame_jacobian_from_placements(
    model: &Model,
    data: &Data,
    frame: FrameId,
    point: &Vector3<f64>,
    jac: &mut Matrix6xX<f64>,
) {
    jacobian_columns(model, data, frame, point, jac)
}

/// [`frame_jacobian_from_placements`] for `f64` or four states side by side
/// ([`crate::F64x4`]).
#[inline(always)]
pub(crate) fn jacobian_columns<T: Lane>(
    model: &Model,
    data: &Data<T>,
    frame: FrameId,
    point: &Vector3<f64>,
    jac: &mut Matrix6xX<T>,
) {
    jac.fill(T::zero());
    let f = &model.frames()[frame];
    let Some(body) = f.body else { return };
    let x =
        data.body_pose[body].transform_point(&T::splat_vector(&f.placement.transform_point(point)));
    let mut j = body;
    while j != NO_PARENT {
        let s = &data.joint_motion[j];
        let v = s.point_velocity(&x);
        let mut col = jac.column_mut(j);
        col[0] = v.x;
        col[1] = v.y;
        col[2] = v.z;
        col[3] = s.ang.x;
        col[4] = s.ang.y;
        col[5] = s.ang.z;
        j = model.parents[j];
    }
}
