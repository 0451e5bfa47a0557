//! One state's body placements on 3-vectors padded to four lanes: each column of a
//! rotation, each translation and each twist half is one [`F64x4`] (lane 3 unused).
//!
//! Through nalgebra's `Matrix3<f64>` the chain of pose products compiled to two-lane
//! vectors plus a scalar third row, with a shuffle for every entry moved between them: some
//! 250 instructions per joint, most of the time of placing the bodies and so of every
//! kernel. On padded columns a 3×3 product is nine broadcasts, nine multiplications and six
//! additions. Every operation is the one nalgebra does, in its order (a product's column
//! j is `a₀ b₀ⱼ`, then `a₁ b₁ⱼ +` that, then `a₂ b₂ⱼ +` that; the cross product's rows as
//! `Vector3::cross` writes them), so the poses and twists are the generic path's to the bit
//! (test below).

use nalgebra::{Matrix3, Vector3};

use crate::data::Data;
use crate::kinematics::coordinate_axis;
use crate::lane::{F64x4, Lane};
use crate::model::{Model, NO_PARENT};
use crate::spatial::{axis_angle_sin_cos, Pose};

/// A pose on padded columns: the rotation's three columns, then the translation.
pub(crate) type PaddedPose = [F64x4; 4];

/// A joint's placement in its parent, padded (kept in the model: see [`Model`]).
pub(crate) fn pad_pose(p: &Pose) -> PaddedPose {
    let [c0, c1, c2] = pad_matrix(&p.rotation);
    [c0, c1, c2, pad(&p.translation)]
}

fn pad(v: &Vector3<f64>) -> F64x4 {
    F64x4([v.x, v.y, v.z, 0.0])
}

/// A 3×3 matrix's columns, padded.
fn pad_matrix(m: &Matrix3<f64>) -> [F64x4; 3] {
    std::array::from_fn(|c| pad(&m.column(c).into_owned()))
}

#[inline(always)]
fn bcast(v: F64x4, k: usize) -> F64x4 {
    F64x4::splat(v.0[k])
}

/// `a * b` for padded 3×3 matrices (columns), in nalgebra's order.
#[inline(always)]
fn mat_mul(a: &[F64x4], b: &[F64x4]) -> [F64x4; 3] {
    std::array::from_fn(|j| mat_vec(a, b[j]))
}

/// `a * v`, in nalgebra's order (`gemv`: column 0 times v₀, then each next column's term
/// added to the sum).
#[inline(always)]
fn mat_vec(a: &[F64x4], v: F64x4) -> F64x4 {
    let mut acc = a[0] * bcast(v, 0);
    acc = a[1] * bcast(v, 1) + acc;
    a[2] * bcast(v, 2) + acc
}

/// `a × b` as `Vector3::cross` computes it, row by row.
#[inline(always)]
fn cross(a: F64x4, b: F64x4) -> F64x4 {
    let [ax, ay, az, _] = a.0;
    let [bx, by, bz, _] = b.0;
    F64x4([ay, az, ax, 0.0]) * F64x4([bz, bx, by, 0.0])
        - F64x4([az, ax, ay, 0.0]) * F64x4([by, bz, bx, 0.0])
}

#[inline(always)]
fn store(to: &mut Vector3<f64>, v: F64x4) {
    to.as_mut_slice().copy_from_slice(&v.0[..3]);
}

/// [`crate::kinematics::place`] for one state: the same poses and world joint twists, to
/// the bit.
#[inline(always)]
pub(crate) fn place_one(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.dof();
    assert_eq!(
        q.len(),
        n,
        "q has {} entries, the model has {n} joints",
        q.len()
    );
    <f64 as crate::lane::Lane>::sin_cos_all(q, &mut data.sin_cos);
    for i in 0..n {
        let placement = &model.padded_placements[i];
        let axis = &model.axes[i];
        let (local_rotation, local_translation) = if model.revolute[i] {
            (
                rotate_about(placement, axis, &model.placements[i], data.sin_cos[i]),
                placement[3],
            )
        } else {
            let shift = mat_vec(
                placement,
                F64x4([axis.x * q[i], axis.y * q[i], axis.z * q[i], 0.0]),
            );
            (
                [placement[0], placement[1], placement[2]],
                placement[3] + shift,
            )
        };
        let parent = model.parents[i];
        let (rotation, translation) = if parent == NO_PARENT {
            (local_rotation, local_translation)
        } else {
            let p = &data.padded_pose[parent];
            (
                mat_mul(&p[..3], &local_rotation),
                mat_vec(&p[..3], local_translation) + p[3],
            )
        };
        let world_axis = mat_vec(&rotation, pad(axis));
        let motion = &mut data.joint_motion[i];
        if model.revolute[i] {
            store(&mut motion.lin, cross(translation, world_axis));
            store(&mut motion.ang, world_axis);
        } else {
            store(&mut motion.lin, world_axis);
            motion.ang = Vector3::zeros();
        }
        data.padded_pose[i] = [rotation[0], rotation[1], rotation[2], translation];
        let pose = &mut data.body_pose[i];
        let r = pose.rotation.as_mut_slice();
        for c in 0..3 {
            r[3 * c..3 * c + 3].copy_from_slice(&rotation[c].0[..3]);
        }
        store(&mut pose.translation, translation);
    }
}

/// `placement.rotation * Rot(axis, angle)` on padded columns: for a coordinate axis a mix
/// of two columns, as `kinematics::rotate_about` does.
#[inline(always)]
fn rotate_about(
    r: &PaddedPose,
    axis: &Vector3<f64>,
    placement: &Pose,
    (s, c): (f64, f64),
) -> [F64x4; 3] {
    let mix = |ca: F64x4, cb: F64x4, sign: f64| {
        let (s, c) = (F64x4::splat(s * sign), F64x4::splat(c));
        (ca * c + cb * s, cb * c - ca * s)
    };
    match coordinate_axis(axis) {
        Some(2) => {
            let (a, b) = mix(r[0], r[1], axis.z);
            [a, b, r[2]]
        }
        Some(0) => {
            let (a, b) = mix(r[1], r[2], axis.x);
            [r[0], a, b]
        }
        Some(1) => {
            let (a, b) = mix(r[2], r[0], axis.y);
            [b, r[1], a]
        }
        _ => pad_matrix(&(placement.rotation * axis_angle_sin_cos(axis, s, c))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::place;

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// The padded placements are the generic path's poses and twists to the bit (signed
    /// zeros included) on the Sawyer, on prismatic joints and axes off the coordinate
    /// axes, and on a two-arm tree, at 200 configurations each out to ±40 rad.
    #[test]
    fn padded_placements_are_the_generic_ones_to_the_bit() {
        let models = [
            Model::from_urdf_str(crate::builtin_urdf("sawyer").unwrap(), "sawyer", None).unwrap(),
            Model::from_urdf_str(
                include_str!("../tests/models/prismatic_axes.urdf"),
                "prismatic_axes",
                None,
            )
            .unwrap(),
            Model::from_urdf_str(
                include_str!("../tests/models/two_arm.urdf"),
                "two_arm",
                None,
            )
            .unwrap(),
        ];
        for model in &models {
            let n = model.dof();
            let (mut padded, mut generic) = (Data::new(model), Data::new(model));
            for k in 0..200 {
                let scale = [0.0, 1.0, 3.0, 40.0][k % 4];
                let q: Vec<f64> = (0..n)
                    .map(|i| scale * ((k * 13 + i * 7) as f64 * 0.731).sin())
                    .collect();
                place_one(model, &mut padded, &q);
                place(model, &mut generic, &q);
                for i in 0..n {
                    let (a, b) = (&padded.body_pose[i], &generic.body_pose[i]);
                    let (ma, mb) = (&padded.joint_motion[i], &generic.joint_motion[i]);
                    let what = format!("{} joints, q = {q:?}, body {i}", n);
                    assert_eq!(
                        bits(a.rotation.as_slice()),
                        bits(b.rotation.as_slice()),
                        "{what}"
                    );
                    assert_eq!(
                        bits(a.translation.as_slice()),
                        bits(b.translation.as_slice()),
                        "{what}"
                    );
                    assert_eq!(bits(ma.lin.as_slice()), bits(mb.lin.as_slice()), "{what}");
                    assert_eq!(bits(ma.ang.as_slice()), bits(mb.ang.as_slice()), "{what}");
                }
            }
        }
    }
}
