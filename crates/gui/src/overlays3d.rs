//! What the 3D view can draw over the robot on a toggle: the ghost of the desired pose
//! (the controller's q_d at the current tick, so the tracking error shows), a small RGB
//! triad at each frame, and a line along each moving joint's axis.

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

use crate::render3d::{DrawItem, SceneFrame};
use crate::scene::{frame_with_z, pose_matrix, FixedMeshes, RobotScene, RobotVisual, WorldView};

/// The ghost: translucent cyan, drawn after the opaque pass without depth writes.
pub const GHOST_COLOR: [f32; 4] = [0.30, 0.85, 1.00, 0.38];
/// Joint axes: a yellow-white line through the joint's origin.
pub const JOINT_AXIS_COLOR: [f32; 4] = [1.0, 0.95, 0.55, 1.0];
/// Triad arms, x red, y green, z blue (m long, drawn with the arrow shaft 1 cm thick
/// scaled to 4 mm).
pub const TRIAD_LENGTH: f32 = 0.08;
pub const JOINT_AXIS_LENGTH: f32 = 0.24;
/// A visual of the ghost is left out where no corner of its bounding box moved more than
/// this (m) from the actual pose: it would nearly coincide with the robot's own surfaces
/// (a cylinder turned about its own axis coincides exactly) and only stripe them.
pub const GHOST_MIN_OFFSET: f32 = 4e-3;

/// The view's toggles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Overlays {
    pub ghost: bool,
    pub triads: bool,
    pub joint_axes: bool,
    /// Draw the meshes as the files have them, not simplified for drawing.
    pub full_meshes: bool,
}

impl Default for Overlays {
    fn default() -> Self {
        Self {
            ghost: true,
            triads: false,
            joint_axes: false,
            full_meshes: false,
        }
    }
}

/// Whether visual `v` at the desired pose stands visibly apart from the actual one.
pub fn ghost_differs(world: &WorldView, v: &RobotVisual) -> bool {
    let (Some(a), Some(d), Some((lo, hi))) = (
        world.frame_poses.get(v.frame),
        world.desired_poses.get(v.frame),
        v.mesh.bounds(),
    ) else {
        return false;
    };
    let (ma, md) = (pose_matrix(a) * v.origin, pose_matrix(d) * v.origin);
    (0..8).any(|corner| {
        let p = Vector4::new(
            if corner & 1 == 0 { lo[0] } else { hi[0] },
            if corner & 2 == 0 { lo[1] } else { hi[1] },
            if corner & 4 == 0 { lo[2] } else { hi[2] },
            1.0,
        );
        (ma * p - md * p).norm() > GHOST_MIN_OFFSET
    })
}

/// World placement of the centre of each ghost visual that is drawn (for pixel checks).
pub fn ghost_centres(robot: &RobotScene, world: &WorldView) -> Vec<Vector3<f32>> {
    robot
        .visuals
        .iter()
        .filter(|v| ghost_differs(world, v))
        .filter_map(|v| {
            let pose = world.desired_poses.get(v.frame)?;
            Some(
                (pose_matrix(pose) * v.origin)
                    .fixed_view::<3, 1>(0, 3)
                    .into_owned(),
            )
        })
        .collect()
}

/// Adds the toggled overlays to `frame`.
pub fn push_overlays(
    frame: &mut SceneFrame,
    robot: &RobotScene,
    fixed: &FixedMeshes,
    world: &WorldView,
    overlays: &Overlays,
) {
    if overlays.ghost {
        for v in &robot.visuals {
            if !ghost_differs(world, v) {
                continue;
            }
            let pose = &world.desired_poses[v.frame];
            frame.translucent.push(DrawItem {
                mesh: v.drawn(overlays.full_meshes).clone(),
                model: pose_matrix(pose) * v.origin,
                color: GHOST_COLOR,
            });
        }
    }
    if overlays.triads {
        for pose in &world.frame_poses {
            let m = pose_matrix(pose);
            let origin: Vector3<f32> = m.fixed_view::<3, 1>(0, 3).into_owned();
            let rotation: Matrix3<f32> = m.fixed_view::<3, 3>(0, 0).into_owned();
            for (axis, color) in [
                (0, [0.95, 0.20, 0.20, 1.0]),
                (1, [0.20, 0.85, 0.25, 1.0]),
                (2, [0.25, 0.45, 1.00, 1.0]),
            ] {
                let dir = rotation.column(axis).into_owned();
                push_rod(frame, fixed, origin, dir, TRIAD_LENGTH, 0.4, color);
            }
        }
    }
    if overlays.joint_axes {
        for &(f, axis) in &robot.joint_axes {
            let Some(pose) = world.frame_poses.get(f) else {
                continue;
            };
            let m = pose_matrix(pose);
            let origin: Vector3<f32> = m.fixed_view::<3, 1>(0, 3).into_owned();
            let dir = m.fixed_view::<3, 3>(0, 0) * axis;
            let start = origin - dir * (JOINT_AXIS_LENGTH / 2.0);
            push_rod(
                frame,
                fixed,
                start,
                dir,
                JOINT_AXIS_LENGTH,
                0.3,
                JOINT_AXIS_COLOR,
            );
        }
    }
}

/// A thin rod from `start` along unit `dir`, `length` m long, `thickness` times the
/// 1 cm radius of the arrow shaft it reuses (one mesh, no new upload).
fn push_rod(
    frame: &mut SceneFrame,
    fixed: &FixedMeshes,
    start: Vector3<f32>,
    dir: Vector3<f32>,
    length: f32,
    thickness: f32,
    color: [f32; 4],
) {
    let rotation = frame_with_z(dir);
    let mut m = rotation.to_homogeneous();
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&start);
    frame.opaque.push(DrawItem {
        mesh: fixed.shaft.clone(),
        model: m * Matrix4::new_nonuniform_scaling(&Vector3::new(thickness, thickness, length)),
        color,
    });
}
