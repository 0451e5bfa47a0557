//! What the 3D view shows, as plain data: the robot's visual geometry (built once from the
//! model), and per frame the list of meshes with their world placements and colours.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use dynamics::{Model, Pose, Shape};
use nalgebra::{Matrix3, Matrix4, Vector3};

use sim::collision::{Geom, ShapeDesc};

use crate::camera::OrbitCamera;
use crate::mesh::{self, SharedMesh};
use crate::obstacles::{
    obstacle_visuals, shape_parts, ContactArrow, ObstaclePose, ObstacleVisual, Part,
    COLLISION_COLOR, CONTACT_ARROW_COLOR,
};
use crate::overlays3d::{push_overlays, Overlays};
use crate::render3d::{DrawItem, SceneFrame};
use crate::surface;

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
/// About a forearm's width at the default camera: an 18 N arrow (3.6 cm at the scale
/// above) would hide behind the hand.
pub const ARROW_MIN_LENGTH: f32 = 0.15;

/// One mesh fixed to a frame of the model.
pub struct RobotVisual {
    pub frame: usize,
    /// Mesh placement in the frame (includes the URDF origin).
    pub origin: Matrix4<f32>,
    /// What is drawn: a mesh file simplified within [`crate::surface::DRAW_TOLERANCE_M`].
    pub mesh: SharedMesh,
    /// The mesh as the file has it, where the simplified one has fewer triangles (drawn
    /// with the view's "full meshes" toggle).
    pub full: Option<SharedMesh>,
    pub color: [f32; 4],
}

impl RobotVisual {
    /// The mesh to draw, the file's own when `full` is asked for.
    pub fn drawn(&self, full: bool) -> &SharedMesh {
        match (&self.full, full) {
            (Some(m), true) => m,
            _ => &self.mesh,
        }
    }
}

/// The robot's geometry and the scenario's obstacles, built once per loaded loop.
pub struct RobotScene {
    pub visuals: Vec<RobotVisual>,
    /// The links' `<collision>` shapes (a mesh as its convex hull, as the contact sees it).
    pub collisions: Vec<RobotVisual>,
    /// The `[[obstacles]]`, in the collision world's order.
    pub obstacles: Vec<ObstacleVisual>,
    /// Mesh files that could not be found or read (the rest still draws; a visual that
    /// cannot be read is drawn as its link's collision shapes), one line each.
    pub warnings: Vec<String>,
    /// Triangles of the visuals as drawn, and as the files have them.
    pub triangles: usize,
    pub full_triangles: usize,
    /// Every frame's name (indexed by frame id), for the camera's "follow" choice.
    pub frame_names: Vec<String>,
    /// Each moving joint's child frame and its axis in that frame (unit).
    pub joint_axes: Vec<(usize, Vector3<f32>)>,
    /// The frame the camera follows by default: the last moving joint's child (the hand).
    pub hand_frame: Option<usize>,
}

/// A URDF shape as a collision shape description (meshes aside).
fn primitive(shape: &Shape) -> Option<ShapeDesc> {
    Some(match shape {
        Shape::Box { size } => ShapeDesc::Box([size.x, size.y, size.z]),
        Shape::Cylinder { radius, length } => ShapeDesc::Cylinder(*radius, *length),
        Shape::Sphere { radius } => ShapeDesc::Sphere(*radius),
        Shape::Capsule { radius, length } => ShapeDesc::Capsule(*radius, *length),
        Shape::Mesh { .. } => return None,
    })
}

/// A shape's drawn parts, and for a mesh file also the file's own mesh when it has more
/// triangles than the drawn one.
type ReadParts = (Vec<Part>, Option<SharedMesh>);

/// Reads a model's shapes once: mesh files shared between the shapes that use them.
struct ShapeReader<'a> {
    model: &'a Model,
    files: HashMap<(PathBuf, [u32; 3]), (SharedMesh, Option<SharedMesh>)>,
    warnings: Vec<String>,
}

impl ShapeReader<'_> {
    /// The meshes of one shape; a mesh file is read simplified for drawing (with the file's
    /// own mesh beside it), or as its convex hull (`hull`). The error (a mesh file not found
    /// or not readable) is one line naming the file.
    fn parts(&mut self, shape: &Shape, hull: bool) -> Result<ReadParts, String> {
        let Shape::Mesh { filename, scale } = shape else {
            return Ok((
                primitive(shape).map_or_else(Vec::new, |d| shape_parts(&d)),
                None,
            ));
        };
        let path = self.model.resolve_mesh(filename)?;
        if hull {
            return Geom::mesh_hull(&path, [scale.x, scale.y, scale.z])
                .map(|desc| (shape_parts(&desc), None))
                .map_err(|e| format!("mesh {}: {e}", path.display()));
        }
        let scale = mesh::to_array(scale);
        let key = (path.clone(), scale.map(f32::to_bits));
        let whole = |(drawn, full): &(SharedMesh, Option<SharedMesh>)| {
            let part = Part {
                mesh: drawn.clone(),
                local: Matrix4::identity(),
            };
            (vec![part], full.clone())
        };
        if let Some(read) = self.files.get(&key) {
            return Ok(whole(read));
        }
        let surface = surface::load(&path, scale).map_err(|e| format!("{e:#}"))?;
        let simple = surface.simplified(surface::DRAW_TOLERANCE_M);
        let read = if simple.triangles.len() < surface.triangles.len() {
            (Arc::new(simple.mesh()), Some(Arc::new(surface.mesh())))
        } else {
            (Arc::new(surface.mesh()), None)
        };
        let parts = whole(&read);
        self.files.insert(key, read);
        Ok(parts)
    }
}

impl RobotScene {
    /// Tessellates the model's visual and collision shapes (loading its mesh files), and
    /// the loop's obstacles.
    pub fn from_simulation(simulation: &sim::Simulation) -> Self {
        let mut scene = Self::from_model(simulation.model());
        scene.obstacles = obstacle_visuals(simulation.collision_world());
        scene
    }

    /// The model's shapes alone, no obstacles. A visual whose mesh cannot be found or read
    /// is drawn as its link's collision shapes (in the visual's colour), said in
    /// [`RobotScene::warnings`].
    pub fn from_model(model: &Model) -> Self {
        let mut reader = ShapeReader {
            model,
            files: HashMap::new(),
            warnings: Vec::new(),
        };
        let link = |g: &dynamics::Geometry| model.frames()[g.frame].name.clone();
        let mut collisions = Vec::new();
        for g in model.collisions() {
            match reader.parts(&g.shape, true) {
                Ok((parts, _)) => collisions.extend(parts.into_iter().map(|part| RobotVisual {
                    frame: g.frame,
                    origin: pose_matrix(&g.origin) * part.local,
                    mesh: part.mesh,
                    full: None,
                    color: COLLISION_COLOR,
                })),
                Err(e) => reader
                    .warnings
                    .push(format!("link \"{}\" collision: {e}", link(g))),
            }
        }
        let (mut triangles, mut full_triangles) = (0, 0);
        let mut visuals = Vec::new();
        let mut substituted = Vec::new();
        let geometries = model.visuals();
        for (i, g) in geometries.iter().enumerate() {
            let origin = pose_matrix(&g.origin) * coincidence_inflation(geometries, i);
            let color = g.rgba.map_or(DEFAULT_ROBOT_COLOR, |c| {
                [c[0] as f32, c[1] as f32, c[2] as f32, 1.0]
            });
            let (parts, full) = match reader.parts(&g.shape, false) {
                Ok(read) => read,
                Err(e) => {
                    let stand_in: Vec<&RobotVisual> =
                        collisions.iter().filter(|c| c.frame == g.frame).collect();
                    let instead = if stand_in.is_empty() {
                        "not drawn: the link has no collision shape to draw instead"
                    } else {
                        "drawn as its collision shape"
                    };
                    reader
                        .warnings
                        .push(format!("link \"{}\" visual: {e}; {instead}", link(g)));
                    // Once per link, however many of its visuals fail.
                    if !substituted.contains(&g.frame) {
                        substituted.push(g.frame);
                        for c in stand_in {
                            triangles += c.mesh.primitive_count();
                            full_triangles += c.mesh.primitive_count();
                            visuals.push(RobotVisual {
                                color,
                                mesh: c.mesh.clone(),
                                full: None,
                                ..*c
                            });
                        }
                    }
                    continue;
                }
            };
            for part in parts {
                triangles += part.mesh.primitive_count();
                full_triangles += full.as_ref().unwrap_or(&part.mesh).primitive_count();
                visuals.push(RobotVisual {
                    frame: g.frame,
                    origin: origin * part.local,
                    mesh: part.mesh,
                    full: full.clone(),
                    color,
                });
            }
        }
        let joint_axes: Vec<(usize, Vector3<f32>)> = model
            .joints()
            .filter_map(|j| {
                let frame = model.frame_id(&j.child_link)?;
                Some((frame, j.axis.cast::<f32>().try_normalize(1e-9)?))
            })
            .collect();
        RobotScene {
            visuals,
            collisions,
            obstacles: Vec::new(),
            warnings: reader.warnings,
            triangles,
            full_triangles,
            frame_names: model.frames().iter().map(|f| f.name.clone()).collect(),
            hand_frame: joint_axes.last().map(|&(f, _)| f),
            joint_axes,
        }
    }
}

/// Radial scale (x, y of the shape frame) for cylinder `i` of `geometries`: 1, unless an
/// earlier cylinder of the same frame has (nearly) the same radius. Two such cylinders
/// crossing at a joint (the built-in Sawyer's elbow and wrist housings) have surfaces that
/// touch along lines and nearly coincide around them; their 32-gon facets differ by up to
/// r (1 - cos(pi/32)) = 0.48 % of r, so neither wins the depth test and the view shows
/// red and black stripes. The later one is drawn 1.2 % wider (0.7 mm at r = 6 cm, a third
/// of a pixel at the default camera): it then covers the earlier one everywhere they meet.
fn coincidence_inflation(geometries: &[dynamics::Geometry], i: usize) -> Matrix4<f32> {
    let g = &geometries[i];
    let Shape::Cylinder { radius, .. } = g.shape else {
        return Matrix4::identity();
    };
    let earlier = geometries[..i]
        .iter()
        .filter(|e| e.frame == g.frame)
        .filter(|e| match e.shape {
            Shape::Cylinder { radius: r, .. } => (r - radius).abs() <= 0.012 * radius,
            _ => false,
        })
        .count();
    let s = 1.0 + 0.012 * earlier as f32;
    Matrix4::new_nonuniform_scaling(&Vector3::new(s, s, 1.0))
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
    /// The same at the controller's desired joint positions q_d of the latest tick (empty
    /// before the first tick): the ghost.
    pub desired_poses: Vec<Pose>,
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
    /// The seed's plane (`[obstacle]`) is on: its patch and the hand sphere are drawn.
    pub wall: bool,
    /// Each `[[obstacles]]` entry's placement now, in the collision world's order.
    pub obstacles: Vec<ObstaclePose>,
    /// Whole-arm contact points now, with the force on the link at each.
    pub contacts: Vec<ContactArrow>,
    /// The mouse push held now (Ctrl+drag), if any.
    pub push: Option<crate::obstacles::PushArrow>,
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
    patch_of(plane_patch_centre(world), world.plane_normal, world.floor_z)
}

/// The drawn rectangle of the plane through `centre` (m) with `normal`, as
/// [`plane_patch`] describes.
pub fn patch_of(centre: Vector3<f64>, normal: Vector3<f64>, floor_z: f64) -> Option<PlanePatch> {
    let n: Vector3<f32> = normal.cast::<f32>().try_normalize(1e-6)?;
    let p0: Vector3<f32> = centre.cast();
    let half = PLANE_PATCH / 2.0;
    if n.z.abs() < 0.3 {
        let across = Vector3::z().cross(&n).normalize();
        let up = n.cross(&across);
        let top = 0.5f32;
        // Distance along `up` from the anchor down to the floor.
        let down = ((floor_z as f32 - p0.z) / up.z).min(-0.1);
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

/// A plane's patch as a slab whose front face is the plane.
fn push_patch(frame: &mut SceneFrame, fixed: &FixedMeshes, patch: &PlanePatch, color: [f32; 4]) {
    let rot = Matrix3::from_columns(&[patch.u.normalize(), patch.v.normalize(), patch.normal]);
    let scale = Vector3::new(2.0 * patch.u.norm(), 2.0 * patch.v.norm(), PLANE_THICKNESS);
    let item = DrawItem {
        mesh: fixed.slab.clone(),
        model: placement(rot, patch.centre - patch.normal * (PLANE_THICKNESS / 2.0))
            * Matrix4::new_nonuniform_scaling(&scale),
        color,
    };
    push_by_alpha(frame, item);
}

fn push_by_alpha(frame: &mut SceneFrame, item: DrawItem) {
    if item.color[3] < 1.0 {
        frame.translucent.push(item);
    } else {
        frame.opaque.push(item);
    }
}

/// A force arrow ending at `point` (m), along `force` (N, the force on the robot), at
/// least [`ARROW_MIN_LENGTH`] long so that a small force still shows (its value is written
/// beside it, `overlay::force_labels`); nothing under 0.5 N.
fn push_arrow(
    frame: &mut SceneFrame,
    fixed: &FixedMeshes,
    point: Vector3<f64>,
    force: Vector3<f64>,
    color: [f32; 4],
) {
    let force: Vector3<f32> = force.cast();
    let magnitude = force.norm();
    if magnitude.is_nan() || magnitude <= 0.5 {
        return;
    }
    let length = (magnitude * ARROW_METRES_PER_NEWTON).clamp(ARROW_MIN_LENGTH, ARROW_MAX_LENGTH);
    let dir = force / magnitude;
    let rot = frame_with_z(dir);
    let start: Vector3<f32> = point.cast::<f32>() - dir * length;
    let head_len = 0.05f32.min(length * 0.5);
    let shaft_len = length - head_len;
    frame.opaque.push(DrawItem {
        mesh: fixed.shaft.clone(),
        model: placement(rot, start)
            * Matrix4::new_nonuniform_scaling(&Vector3::new(1.0, 1.0, shaft_len)),
        color,
    });
    frame.opaque.push(DrawItem {
        mesh: fixed.head.clone(),
        model: placement(rot, start + dir * shaft_len)
            * Matrix4::new_nonuniform_scaling(&Vector3::new(1.0, 1.0, head_len / 0.05)),
        color,
    });
}

/// Builds the draw lists for one frame; `collision_shapes` draws the links' collision
/// shapes in place of their visuals.
pub fn build_frame(
    robot: Option<&RobotScene>,
    fixed: &FixedMeshes,
    world: &WorldView,
    camera: &OrbitCamera,
    aspect: f32,
    collision_shapes: bool,
    overlays: &Overlays,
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
        let shapes = if collision_shapes {
            &robot.collisions
        } else {
            &robot.visuals
        };
        for v in shapes {
            let Some(pose) = world.frame_poses.get(v.frame) else {
                continue;
            };
            frame.opaque.push(DrawItem {
                mesh: v.drawn(overlays.full_meshes).clone(),
                model: pose_matrix(pose) * v.origin,
                color: v.color,
            });
        }
        push_overlays(&mut frame, robot, fixed, world, overlays);
        for (o, pose) in robot.obstacles.iter().zip(&world.obstacles) {
            if o.plane {
                let normal = pose.rotation.column(2).into_owned();
                if let Some(patch) = patch_of(pose.position, normal, world.floor_z) {
                    push_patch(&mut frame, fixed, &patch, o.color);
                }
                continue;
            }
            let m = pose.matrix();
            for Part { mesh, local } in &o.parts {
                push_by_alpha(
                    &mut frame,
                    DrawItem {
                        mesh: mesh.clone(),
                        model: m * local,
                        color: o.color,
                    },
                );
            }
        }
    }
    for c in &world.contacts {
        push_arrow(&mut frame, fixed, c.point, c.force, CONTACT_ARROW_COLOR);
    }
    if !world.wall {
        return frame;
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
    if world.in_contact {
        push_arrow(
            &mut frame,
            fixed,
            world.contact_point,
            world.force,
            ARROW_COLOR,
        );
    }
    if let Some(patch) = plane_patch(world) {
        push_patch(&mut frame, fixed, &patch, PLANE_COLOR);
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
            wall: true,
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
            false,
            &Overlays::default(),
        );
        assert_eq!(frame.translucent.len(), 1);
        assert_eq!(frame.lines.len(), 1);
        // Sphere plus the two arrow parts.
        assert_eq!(frame.opaque.len(), 3);
    }

    /// A fresh folder under the system's temporary one.
    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("safetrack-gui-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Extent of a mesh's used corners (m).
    fn extent(m: &crate::mesh::CpuMesh) -> [f32; 3] {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for &i in &m.indices {
            for k in 0..3 {
                lo[k] = lo[k].min(m.positions[i as usize][k]);
                hi[k] = hi[k].max(m.positions[i as usize][k]);
            }
        }
        [0, 1, 2].map(|k| hi[k] - lo[k])
    }

    fn mesh_arm(dir: &std::path::Path) -> Model {
        let arm = sim::mesh_file::samples::write_mesh_arm(dir).unwrap();
        let mut model = Model::load(arm.urdf.to_str().unwrap()).unwrap();
        model.package_dirs = vec![arm.packages];
        model
    }

    #[test]
    fn collada_and_obj_visuals_load_into_drawable_boxes() {
        let dir = scratch("mesh-visuals");
        let scene = RobotScene::from_model(&mesh_arm(&dir));
        assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
        assert_eq!(scene.visuals.len(), 2);
        assert_eq!(scene.collisions.len(), 2);
        let box_m = sim::mesh_file::samples::ARM_LINK_BOX.map(|x| x as f32);
        for v in scene.visuals.iter().chain(&scene.collisions) {
            // A box's 12 triangles: nothing for meshoptimizer to take away.
            assert_eq!(v.mesh.primitive_count(), 12);
            let e = extent(&v.mesh);
            for k in 0..3 {
                assert!((e[k] - box_m[k]).abs() < 1e-6, "extent {e:?}");
            }
        }
        assert_eq!(scene.triangles, 24);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_visual_that_cannot_be_read_is_drawn_as_its_collision_shape() {
        let dir = scratch("mesh-fallback");
        let mut model = mesh_arm(&dir);
        // upper's visual names a file that is not COLLADA; its collision mesh is fine.
        let urdf = std::fs::read_to_string(model.source_name.as_str()).unwrap();
        let visual = urdf.replacen("upper.dae", "upper_visual.dae", 1);
        std::fs::write(&model.source_name, visual).unwrap();
        let broken = model.package_dirs[0].join("arm_description/meshes/upper_visual.dae");
        std::fs::write(&broken, "<COLLADA version=\"1.4.1\"><nonsense").unwrap();
        let dirs = model.package_dirs.clone();
        model = Model::load(&model.source_name).unwrap();
        model.package_dirs = dirs;
        let scene = RobotScene::from_model(&model);
        assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
        let w = &scene.warnings[0];
        assert!(w.starts_with("link \"upper\" visual: mesh "), "{w}");
        assert!(
            w.contains("upper_visual.dae") && w.ends_with("drawn as its collision shape"),
            "{w}"
        );
        // Still two links drawn: upper as its hull (the box: 12 triangles, same extent).
        assert_eq!(scene.visuals.len(), 2);
        let upper = model.frame_id("upper").unwrap();
        let drawn: Vec<&RobotVisual> = scene.visuals.iter().filter(|v| v.frame == upper).collect();
        assert_eq!(drawn.len(), 1);
        assert_eq!(drawn[0].mesh.primitive_count(), 12);
        assert_eq!(
            drawn[0].color, DEFAULT_ROBOT_COLOR,
            "in the visual's colour"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
