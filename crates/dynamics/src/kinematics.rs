//! Forward kinematics: body and frame poses, world-frame joint twists and inertias.

use crate::data::Data;
use crate::lane::{F64x4, Lane};
use crate::model::{FrameId, Model, NO_PARENT};
use nalgebra::{Matrix3, Vector3};

use crate::spatial::{axis_angle_sin_cos, Inertia, Motion, Pose};

/// Body poses and world-frame joint motion subspaces for configuration `q`. Every dynamics
/// algorithm starts here.
#[inline]
pub fn body_placements(model: &Model, data: &mut Data, q: &[f64]) {
    crate::padded::place_one(model, data, q)
}

/// [`body_placements`] for four configurations side by side ([`crate::F64x4`]), always
/// inlined into the batched kernels ([`crate::batch`]). For one state (`f64`) it is the
/// reference that [`crate::padded`]'s faster placements, which the scalar entry points
/// use, are tested against bit for bit.
#[inline(always)]
pub(crate) fn place<T: Lane>(model: &Model, data: &mut Data<T>, q: &[T]) {
    let n = model.dof();
    assert_eq!(
        q.len(),
        n,
        "q has {} entries, the model has {n} joints",
        q.len()
    );
    // The joints' sin/cos first (four at a time, prismatic joints' unused): computed in
    // the chain, each call waited on the parent's pose and spilled the chain's registers.
    T::sin_cos_all(q, &mut data.sin_cos);
    for i in 0..n {
        let axis_f64 = &model.axes[i];
        let axis = T::splat_vector(axis_f64);
        let placement = Pose::<T>::splat(&model.placements[i]);
        // Joint frame in the parent body at q, then its world pose.
        let local = if model.revolute[i] {
            Pose::new(
                rotate_about(&placement.rotation, axis_f64, data.sin_cos[i]),
                placement.translation,
            )
        } else {
            Pose::new(
                placement.rotation,
                placement.translation + placement.rotation * (axis * q[i]),
            )
        };
        let parent = model.parents[i];
        let pose = if parent == NO_PARENT {
            local
        } else {
            data.body_pose[parent].compose(&local)
        };
        let world_axis = pose.rotation * axis;
        data.joint_motion[i] = if model.revolute[i] {
            // A rotation about an axis through the body origin p: the point at the world
            // origin moves with p × ω.
            Motion::new(pose.translation.cross(&world_axis), world_axis)
        } else {
            Motion::new(world_axis, Vector3::zeros())
        };
        data.body_pose[i] = pose;
    }
}

/// `r * Rot(axis, angle)` from the angle's sine and cosine, with the common case of a joint
/// about a coordinate axis done in 12 multiplications instead of building the rotation and
/// a full product.
#[inline(always)]
fn rotate_about<T: Lane>(r: &Matrix3<T>, axis: &Vector3<f64>, (s, c): (T, T)) -> Matrix3<T> {
    // A rotation by sign·angle about a coordinate axis mixes two columns of r. Each case
    // builds its matrix from columns at fixed indices: writing columns picked at run time
    // into a copy of r went through memory, and reading it back stalled on store forwarding
    // (perf's hottest instructions in the placements).
    let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
    let mix = |ca: Vector3<T>, cb: Vector3<T>, sign: f64| {
        let s = s * T::splat(sign);
        (ca * c + cb * s, cb * c - ca * s)
    };
    match coordinate_axis(axis) {
        Some(2) => {
            let (a, b) = mix(c0.into_owned(), c1.into_owned(), axis.z);
            Matrix3::from_columns(&[a, b, c2.into_owned()])
        }
        Some(0) => {
            let (a, b) = mix(c1.into_owned(), c2.into_owned(), axis.x);
            Matrix3::from_columns(&[c0.into_owned(), a, b])
        }
        Some(1) => {
            let (a, b) = mix(c2.into_owned(), c0.into_owned(), axis.y);
            Matrix3::from_columns(&[b, c1.into_owned(), a])
        }
        _ => r * axis_angle_sin_cos(&T::splat_vector(axis), s, c),
    }
}

/// The index k of a coordinate axis ±e_k, or `None` for any other axis: a rotation about
/// ±e_k mixes columns k + 1 and k + 2 (mod 3) and keeps column k. Shared by the generic and
/// the padded placements, so the two take the same case for every joint.
#[inline(always)]
pub(crate) fn coordinate_axis(axis: &Vector3<f64>) -> Option<usize> {
    if axis.x == 0.0 && axis.y == 0.0 {
        Some(2)
    } else if axis.y == 0.0 && axis.z == 0.0 {
        Some(0)
    } else if axis.z == 0.0 && axis.x == 0.0 {
        Some(1)
    } else {
        None
    }
}

/// Body placements plus world-frame body inertias.
#[inline]
pub(crate) fn body_placements_and_inertias(model: &Model, data: &mut Data, q: &[f64]) {
    body_placements(model, data, q);
    world_inertias(model, data);
}

/// Places the bodies at `q`: their poses, world joint twists and world inertias, what
/// every algorithm starts from. The `*_placed` algorithms ([`crate::mass_matrix_placed`],
/// [`crate::coriolis_matrix_placed`], [`crate::gravity_torque_placed`],
/// [`crate::inverse_dynamics_placed`]) then run on this one placement: a control tick that
/// needs several of them at the measured q pays for the kinematics once. Each gives the
/// same result to the last bit as its plain form, which places the bodies itself.
pub fn place_bodies(model: &Model, data: &mut Data, q: &[f64]) {
    body_placements_and_inertias(model, data, q);
}

/// World-frame body inertias from the body poses already in `data`.
#[inline]
pub(crate) fn world_inertias<T: Lane>(model: &Model, data: &mut Data<T>) {
    // One state: four bodies at a time on lanes (the type test is resolved at compile time).
    if let Some(one) = (data as &mut dyn std::any::Any).downcast_mut::<Data<f64>>() {
        return world_inertias_by_four(model, one);
    }
    for i in 0..model.dof() {
        data.world_inertia[i] =
            Inertia::<T>::splat(&model.inertias[i]).transform(&data.body_pose[i]);
    }
}

/// [`world_inertias`] of one state, four bodies at a time on the lanes of [`F64x4`]: the
/// bodies' transforms are independent, and one alone left most of the vector unit idle
/// and spilled (it needs more registers than there are). When the count is not a multiple
/// of four the last group overlaps the one before (its shared bodies computed twice, to
/// the same bits). Each lane does the scalar transform's operations in its order, so every
/// inertia is the scalar one to the bit.
fn world_inertias_by_four(model: &Model, data: &mut Data) {
    let n = model.dof();
    if n < 4 {
        for i in 0..n {
            data.world_inertia[i] = model.inertias[i].transform(&data.body_pose[i]);
        }
        return;
    }
    let mut first = 0;
    loop {
        let first_body = first.min(n - 4);
        let b = |k: usize| first_body + k;
        let [p0, p1, p2, p3] = [0, 1, 2, 3].map(|k| &data.body_pose[b(k)]);
        let pose = Pose::<F64x4>::new(
            Matrix3::from_fn(|r, c| {
                F64x4([
                    p0.rotation[(r, c)],
                    p1.rotation[(r, c)],
                    p2.rotation[(r, c)],
                    p3.rotation[(r, c)],
                ])
            }),
            Vector3::from_fn(|r, _| {
                F64x4([
                    p0.translation[r],
                    p1.translation[r],
                    p2.translation[r],
                    p3.translation[r],
                ])
            }),
        );
        let world = model.inertia_groups[first / 4].transform(&pose);
        // Each lane vector out once, then its four values to their bodies (taking lane k
        // of every vector in turn wrote each vector out four times).
        let mass = world.mass.0;
        let h: [[f64; 4]; 3] = std::array::from_fn(|r| world.h[r].0);
        let i_o: [[f64; 4]; 9] = std::array::from_fn(|e| world.i_o[e].0);
        for k in 0..4 {
            data.world_inertia[b(k)] = Inertia {
                mass: mass[k],
                h: Vector3::new(h[0][k], h[1][k], h[2][k]),
                i_o: Matrix3::from_column_slice(&std::array::from_fn::<f64, 9, _>(|e| i_o[e][k])),
            };
        }
        first = first_body + 4;
        if first >= n {
            break;
        }
    }
}

/// The body inertias `inertias`, four bodies to a lane vector in
/// [`world_inertias_by_four`]'s groups (kept in the model: gathering them into lanes at
/// every call was a sixth of it).
pub(crate) fn inertia_groups(inertias: &[Inertia]) -> Vec<Inertia<F64x4>> {
    let n = inertias.len();
    if n < 4 {
        return Vec::new();
    }
    (0..n.div_ceil(4))
        .map(|g| {
            let i = |k: usize| &inertias[(4 * g).min(n - 4) + k];
            let (i0, i1, i2, i3) = (i(0), i(1), i(2), i(3));
            Inertia {
                mass: F64x4([i0.mass, i1.mass, i2.mass, i3.mass]),
                h: Vector3::from_fn(|r, _| F64x4([i0.h[r], i1.h[r], i2.h[r], i3.h[r]])),
                i_o: Matrix3::from_fn(|r, c| {
                    F64x4([
                        i0.i_o[(r, c)],
                        i1.i_o[(r, c)],
                        i2.i_o[(r, c)],
                        i3.i_o[(r, c)],
                    ])
                }),
            }
        })
        .collect()
}

/// Poses of all bodies and frames for configuration `q`, in `data.body_pose` and
/// `data.frame_pose`.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) {
    body_placements(model, data, q);
    update_frames(model, data);
}

/// Frame poses from the body poses already in `data`.
pub fn update_frames(model: &Model, data: &mut Data) {
    for (f, frame) in model.frames().iter().enumerate() {
        data.frame_pose[f] = match frame.body {
            Some(b) => data.body_pose[b].compose(&frame.placement),
            None => frame.placement,
        };
    }
}

/// World <- frame pose, valid after [`forward_kinematics`].
pub fn frame_transform(_model: &Model, data: &Data, frame: FrameId) -> Pose {
    data.frame_pose[frame]
}

/// World pose of one frame for configuration `q`. Updates the body poses and the world
/// joint twists in `data` (not the other frames), so that a caller can build Jacobian
/// columns from `data.joint_motion` or call [`crate::forward_dynamics_from_placements`]
/// without repeating the kinematics.
pub fn frame_pose_at(model: &Model, data: &mut Data, q: &[f64], frame: FrameId) -> Pose {
    body_placements(model, data, q);
    let f = &model.frames()[frame];
    match f.body {
        Some(b) => data.body_pose[b].compose(&f.placement),
        None => f.placement,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The four-at-a-time world inertias are each body's own transform to the bit: eight
    /// joints (two groups), seven (the last group overlapping), and three (too few for a
    /// group).
    #[test]
    fn world_inertias_by_four_are_each_bodys_transform() {
        let urdf = crate::builtin_urdf("sawyer").unwrap();
        for remove in [&[][..], &["head"], &["head", "right_l3"]] {
            let mut model = Model::from_urdf_str(urdf, "builtin:sawyer", None).unwrap();
            for body in remove {
                model.remove_body(body).unwrap();
            }
            let n = model.dof();
            let q: Vec<f64> = (0..n).map(|i| 0.7 * i as f64 - 1.9).collect();
            let mut data = Data::new(&model);
            place_bodies(&model, &mut data, &q);
            for i in 0..n {
                let alone = model.inertias[i].transform(&data.body_pose[i]);
                assert_eq!(data.world_inertia[i], alone, "{n} joints, body {i}");
            }
        }
    }
}
