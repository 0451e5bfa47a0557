//! What the 3D view shows, as plain data: the robot's visual geometry (built once from the
//! model), and per frame the list of meshes with their world placements and colours.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use dynamics::{Model, Pose, Shape};
use nalgebra::{Matrix3, Matrix4, Vector3};

use crate::camera::OrbitCamera;
use crate::mesh::{self, SharedMesh};
use crate::render3d::{DrawItem, SceneFrame};

/// Default colour of a visual without a material.
pub const DEFAULT_ROBOT_COLOR: [f32; 4] = [0.62, 0.62, 0.66, 1.0];
/// The planar object: a translucent blue slab.
pub const PLANE_COLOR: [f32; 4] = [0.20, 0.55, 1.00, 0.40];
pub const SPHERE_FREE_COLOR: [f32; 4] = [0.15, 0.85, 0.35, 1.0];
pub const SPHERE_CONTACT_COLOR: [f32; 4] = [1.0, 0.55, 0.05, 1.0];
pub const ARROW_COLOR: [f32; 4] = [1.0, 0.92, 0.10, 1.0];
pub const GRID_COLOR: [f32; 4] = [0.42, 0.45, 0.50, 1.0];
pub const BACKGROUND: [f32; 4] = [0.20, 0.22, 0.26, 1.0];

/// Width of the drawn part of the (infinite) plane, and the slab's thickness (m).
pub const PLANE_PATCH: f32 = 1.0;
pub const PLANE_THICKNESS: f32 = 0.02;
/// Contact-force arrow length per newton (m/N), and its bounds.
pub const ARROW_METRES_PER_NEWTON: f32 = 0.002;
pub const ARROW_MAX_LENGTH: f32 = 0.8;

/// One mesh fixed to a frame of the model.
pub struct RobotVisual {
    pub frame: usize,
    /// Mesh placement in the frame (includes the URDF origin).
    pub origin: Matrix4<f32>,
    pub mesh: SharedMesh,
    pub color: [f32; 4],
}

/// The robot's geometry, built once per loaded model.
pub struct RobotScene {
    pub visuals: Vec<RobotVisual>,
    /// Mesh files that could not be found or read (the rest still draws).
    pub warnings: Vec<String>,
    pub triangles: usize,
}

impl RobotScene {
    /// Tessellates the model's visual shapes and loads its STL meshes.
    pub fn from_model(model: &Model) -> Self {
        let mut scene = RobotScene {
            visuals: Vec::new(),
            warnings: Vec::new(),
            triangles: 0,
        };
        let mut files: HashMap<(PathBuf, [u32; 3]), SharedMesh> = HashMap::new();
        let base_dir = model.base_dir.as_deref();
        for geometry in model.visuals() {
            let origin = pose_matrix(&geometry.origin);
            let color = geometry
                .rgba
                .map(|c| [c[0] as f32, c[1] as f32, c[2] as f32, 1.0])
                .unwrap_or(DEFAULT_ROBOT_COLOR);
            let mut add = |mesh: SharedMesh, local: Matrix4<f32>| {
                scene.triangles += mesh.primitive_count();
                scene.visuals.push(RobotVisual {
                    frame: geometry.frame,
                    origin: origin * local,
                    mesh,
                    color,
                });
            };
            match &geometry.shape {
                Shape::Box { size } => add(
                    Arc::new(mesh::cuboid(mesh::to_array(size))),
                    Matrix4::identity(),
                ),
                Shape::Cylinder { radius, length } => add(
                    Arc::new(mesh::cylinder(*radius as f32, *length as f32, 32)),
                    Matrix4::identity(),
                ),
                Shape::Sphere { radius } => add(
                    Arc::new(mesh::sphere(*radius as f32, 16, 24)),
                    Matrix4::identity(),
                ),
                Shape::Capsule { radius, length } => {
                    let (r, l) = (*radius as f32, *length as f32);
                    add(Arc::new(mesh::cylinder(r, l, 32)), Matrix4::identity());
                    let cap = Arc::new(mesh::sphere(r, 12, 24));
                    for z in [-l / 2.0, l / 2.0] {
                        add(
                            cap.clone(),
                            Matrix4::new_translation(&Vector3::new(0.0, 0.0, z)),
                        );
                    }
                }
                Shape::Mesh { filename, scale } => {
                    let Some(path) = mesh::resolve_mesh_path(filename, base_dir) else {
                        scene.warnings.push(format!(
                            "mesh \"{filename}\" not found (looked relative to {})",
                            base_dir.map_or("nowhere: the model has no folder".into(), |d| d
                                .display()
                                .to_string())
                        ));
                        continue;
                    };
                    let scale = mesh::to_array(scale);
                    let key = (path.clone(), scale.map(f32::to_bits));
                    let loaded = match files.get(&key) {
                        Some(m) => Some(m.clone()),
                        None => match mesh::load_stl(&path, scale) {
                            Ok(m) => {
                                let m = Arc::new(m);
                                files.insert(key, m.clone());
                                Some(m)
                            }
                            Err(e) => {
                                scene.warnings.push(format!("{e:#}"));
                                None
                            }
                        },
                    };
                    if let Some(m) = loaded {
                        add(m, Matrix4::identity());
                    }
                }
            }
        }
        scene
    }
}

impl RobotScene {
    /// Lowest world z of the robot's shapes at the given frame poses (their bounding boxes'
    /// corners), for placing the floor grid under the robot.
    pub fn lowest_point(&self, frame_poses: &[Pose]) -> Option<f64> {
        let mut lowest: Option<f32> = None;
        for v in &self.visuals {
            let (Some(pose), Some((lo, hi))) = (frame_poses.get(v.frame), v.mesh.bounds()) else {
                continue;
            };
            let m = pose_matrix(pose) * v.origin;
            for corner in 0..8 {
                let p = nalgebra::Vector4::new(
                    if corner & 1 == 0 { lo[0] } else { hi[0] },
                    if corner & 2 == 0 { lo[1] } else { hi[1] },
                    if corner & 4 == 0 { lo[2] } else { hi[2] },
                    1.0,
                );
                let z = (m * p).z;
                lowest = Some(lowest.map_or(z, |l| l.min(z)));
            }
        }
        lowest.map(f64::from)
    }
}

/// Homogeneous matrix of a pose (child to parent).
pub fn pose_matrix(pose: &Pose) -> Matrix4<f32> {
    let mut m = Matrix4::identity();
    for r in 0..3 {
        for c in 0..3 {
            m[(r, c)] = pose.rotation[(r, c)] as f32;
        }
        m[(r, 3)] = pose.translation[r] as f32;
    }
    m
}

/// A rotation whose z axis is `z` (unit), the other two axes any orthonormal completion.
pub fn frame_with_z(z: Vector3<f32>) -> Matrix3<f32> {
    let z = z.try_normalize(1e-9).unwrap_or_else(Vector3::z);
    let helper = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = helper.cross(&z).normalize();
    let y = z.cross(&x);
    Matrix3::from_columns(&[x, y, z])
}

fn placement(rotation: Matrix3<f32>, translation: Vector3<f32>) -> Matrix4<f32> {
    let mut m = rotation.to_homogeneous();
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&translation);
    m
}

/// The state of the world the view draws, taken from the simulation's latest tick.
#[derive(Clone, Debug, Default)]
pub struct WorldView {
    /// World pose of every frame of the model (indexed by frame id).
    pub frame_poses: Vec<Pose>,
    /// Plane point and unit normal (towards the robot).
    pub plane_point: Vector3<f64>,
    pub plane_normal: Vector3<f64>,
    /// Where the drawn square of the plane is centred: the projection of this point.
    pub plane_anchor: Vector3<f64>,
    pub sphere_centre: Vector3<f64>,
    pub sphere_radius: f64,
    pub in_contact: bool,
    pub contact_point: Vector3<f64>,
    /// Contact force on the robot (N, world).
    pub force: Vector3<f64>,
    /// Height of the floor grid (m): under the robot's lowest point, at most 0.
    pub floor_z: f64,
}

/// Meshes that do not depend on the model, made once.
pub struct FixedMeshes {
    pub grid: SharedMesh,
    pub slab: SharedMesh,
    pub unit_sphere: SharedMesh,
    pub shaft: SharedMesh,
    pub head: SharedMesh,
}

impl Default for FixedMeshes {
    fn default() -> Self {
        Self {
            grid: Arc::new(mesh::grid(2.0, 0.1)),
            slab: Arc::new(mesh::cuboid([1.0, 1.0, 1.0])),
            unit_sphere: Arc::new(mesh::sphere(1.0, 16, 24)),
            // Unit-length shaft from z = 0 to z = 1, scaled along z per frame.
            shaft: Arc::new({
                let mut m = mesh::cylinder(0.01, 1.0, 16);
                for p in &mut m.positions {
                    p[2] += 0.5;
                }
                m
            }),
            head: Arc::new(mesh::cone(0.025, 0.05, 20)),
        }
    }
}

/// Centre of the drawn plane square: the anchor projected onto the plane.
pub fn plane_patch_centre(world: &WorldView) -> Vector3<f64> {
    let n = world.plane_normal;
    world.plane_anchor - n * n.dot(&(world.plane_anchor - world.plane_point))
}

/// The drawn part of the (infinite) plane: a rectangle `centre ± u ± v` (u, v are half
/// extents, u × v along the normal). A wall (a near-horizontal normal) stands on the floor
/// and reaches half a metre above the anchor; any other plane is a square around it.
#[derive(Clone, Copy, Debug)]
pub struct PlanePatch {
    pub centre: Vector3<f32>,
    pub u: Vector3<f32>,
    pub v: Vector3<f32>,
    pub normal: Vector3<f32>,
}

pub fn plane_patch(world: &WorldView) -> Option<PlanePatch> {
    let n: Vector3<f32> = world.plane_normal.cast::<f32>().try_normalize(1e-6)?;
    let p0: Vector3<f32> = plane_patch_centre(world).cast();
    let half = PLANE_PATCH / 2.0;
    if n.z.abs() < 0.3 {
        let across = Vector3::z().cross(&n).normalize();
        let up = n.cross(&across);
        let top = 0.5f32;
        // Distance along `up` from the anchor down to the floor.
        let down = ((world.floor_z as f32 - p0.z) / up.z).min(-0.1);
        let centre = p0 + up * (0.5 * (top + down));
        Some(PlanePatch {
            centre,
            u: across * (half + 0.1),
            v: up * (0.5 * (top - down)),
            normal: n,
        })
    } else {
        let r = frame_with_z(n);
        Some(PlanePatch {
            centre: p0,
            u: r.column(0) * half,
            v: r.column(1) * half,
            normal: n,
        })
    }
}

/// Builds the draw lists for one frame.
pub fn build_frame(
    robot: Option<&RobotScene>,
    fixed: &FixedMeshes,
    world: &WorldView,
    camera: &OrbitCamera,
    aspect: f32,
) -> SceneFrame {
    let mut frame = SceneFrame {
        view_projection: camera.view_projection(aspect),
        eye: camera.eye(),
        background: BACKGROUND,
        ..SceneFrame::default()
    };
    frame.lines.push(DrawItem {
        mesh: fixed.grid.clone(),
        model: Matrix4::new_translation(&Vector3::new(0.0, 0.0, world.floor_z as f32)),
        color: GRID_COLOR,
    });
    if let Some(robot) = robot {
        for v in &robot.visuals {
            let Some(pose) = world.frame_poses.get(v.frame) else {
                continue;
            };
            frame.opaque.push(DrawItem {
                mesh: v.mesh.clone(),
                model: pose_matrix(pose) * v.origin,
                color: v.color,
            });
        }
    }
    // Contact sphere.
    let r = world.sphere_radius.max(1e-4) as f32;
    let centre: Vector3<f32> = world.sphere_centre.cast();
    frame.opaque.push(DrawItem {
        mesh: fixed.unit_sphere.clone(),
        model: Matrix4::new_translation(&centre) * Matrix4::new_scaling(r),
        color: if world.in_contact {
            SPHERE_CONTACT_COLOR
        } else {
            SPHERE_FREE_COLOR
        },
    });
    // The contact force on the robot, drawn as an arrow ending at the contact point: it
    // comes out of the plane and pushes on the hand (seen through the translucent plane).
    let force: Vector3<f32> = world.force.cast();
    let magnitude = force.norm();
    if world.in_contact && magnitude > 0.5 {
        let length = (magnitude * ARROW_METRES_PER_NEWTON).clamp(0.06, ARROW_MAX_LENGTH);
        let dir = force / magnitude;
        let rot = frame_with_z(dir);
        let start: Vector3<f32> = world.contact_point.cast::<f32>() - dir * length;
        let head_len = 0.05f32.min(length * 0.5);
        let shaft_len = length - head_len;
        frame.opaque.push(DrawItem {
            mesh: fixed.shaft.clone(),
            model: placement(rot, start)
                * Matrix4::new_nonuniform_scaling(&Vector3::new(1.0, 1.0, shaft_len)),
            color: ARROW_COLOR,
        });
        frame.opaque.push(DrawItem {
            mesh: fixed.head.clone(),
            model: placement(rot, start + dir * shaft_len)
                * Matrix4::new_nonuniform_scaling(&Vector3::new(1.0, 1.0, head_len / 0.05)),
            color: ARROW_COLOR,
        });
    }
    // The planar object: a slab whose front face is the plane.
    if let Some(patch) = plane_patch(world) {
        let rot = Matrix3::from_columns(&[patch.u.normalize(), patch.v.normalize(), patch.normal]);
        let scale = Vector3::new(2.0 * patch.u.norm(), 2.0 * patch.v.norm(), PLANE_THICKNESS);
        frame.translucent.push(DrawItem {
            mesh: fixed.slab.clone(),
            model: placement(rot, patch.centre - patch.normal * (PLANE_THICKNESS / 2.0))
                * Matrix4::new_nonuniform_scaling(&scale),
            color: PLANE_COLOR,
        });
    }
    frame
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_with_z_is_a_rotation() {
        for z in [Vector3::x(), -Vector3::x(), Vector3::new(0.3, -0.4, 0.8)] {
            let r = frame_with_z(z);
            assert!((r.determinant() - 1.0).abs() < 1e-5);
            assert!((r.column(2) - z.normalize()).norm() < 1e-5);
        }
    }

    #[test]
    fn world_objects_are_listed() {
        let world = WorldView {
            plane_point: Vector3::new(0.75, 0.0, 0.0),
            plane_normal: Vector3::new(-1.0, 0.0, 0.0),
            plane_anchor: Vector3::new(0.5, 0.1, 0.4),
            sphere_radius: 0.03,
            in_contact: true,
            force: Vector3::new(-100.0, 0.0, 0.0),
            ..WorldView::default()
        };
        let centre = plane_patch_centre(&world);
        assert!((centre - Vector3::new(0.75, 0.1, 0.4)).norm() < 1e-12);
        let frame = build_frame(
            None,
            &FixedMeshes::default(),
            &world,
            &OrbitCamera::default(),
            1.5,
        );
        assert_eq!(frame.translucent.len(), 1);
        assert_eq!(frame.lines.len(), 1);
        // Sphere plus the two arrow parts.
        assert_eq!(frame.opaque.len(), 3);
    }
}
