//! The mouse push's geometry (issue 23, New), as MuJoCo's `simulate` does it: a Ctrl+drag
//! on the 3D view casts a ray from the eye through the pointer, grabs the nearest point
//! where it meets a link's drawn triangles (the visuals, or the collision shapes when those
//! are shown), and while the drag lasts the spring's target is where the pointer's ray
//! meets the plane through the grabbed point facing the camera. All in world coordinates
//! (m); screen positions in points from the view's top-left corner.

use nalgebra::{Matrix4, Vector3, Vector4};

use crate::camera::OrbitCamera;
use crate::mesh::Topology;
use crate::scene::{self, RobotScene, WorldView};

/// A ray from the eye: origin and unit direction (world, m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vector3<f64>,
    pub dir: Vector3<f64>,
}

/// Where a ray met a link.
#[derive(Clone, Debug, PartialEq)]
pub struct Hit {
    /// The model frame the shape rides on, and its name (what `[[disturbances]]` names).
    pub frame: usize,
    pub link: String,
    /// The point, in the world and in the frame's coordinates (m).
    pub world: Vector3<f64>,
    pub local: [f64; 3],
    /// From the eye (m).
    pub distance: f64,
}

/// The ray through `pixel` of a view `size` points large.
pub fn ray(camera: &OrbitCamera, pixel: [f32; 2], size: [f32; 2]) -> Option<Ray> {
    let inverse = camera
        .view_projection(size[0] / size[1].max(1.0))
        .try_inverse()?;
    let ndc_x = 2.0 * pixel[0] / size[0].max(1.0) - 1.0;
    let ndc_y = 1.0 - 2.0 * pixel[1] / size[1].max(1.0);
    let unproject = |z: f32| {
        let p = inverse * Vector4::new(ndc_x, ndc_y, z, 1.0);
        (p.w.abs() > 1e-12).then(|| p.xyz() / p.w)
    };
    let (near, far) = (unproject(-1.0)?, unproject(1.0)?);
    let dir = (far - near).cast::<f64>().try_normalize(1e-12)?;
    Some(Ray {
        origin: camera.eye().cast(),
        dir,
    })
}

/// The distance along the ray (origin `o`, direction `d`) to triangle `a b c`, if it meets
/// it in front of the origin (Möller–Trumbore; both faces count).
pub fn ray_triangle(
    o: &Vector3<f64>,
    d: &Vector3<f64>,
    [a, b, c]: [Vector3<f64>; 3],
) -> Option<f64> {
    let (e1, e2) = (b - a, c - a);
    let p = d.cross(&e2);
    let det = e1.dot(&p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(&p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(&e1);
    let v = d.dot(&q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(&q) * inv;
    (t > 0.0).then_some(t)
}

/// The nearest link point the ray meets, on the shapes drawn at `world`'s poses.
pub fn pick(robot: &RobotScene, world: &WorldView, collision: bool, ray: &Ray) -> Option<Hit> {
    let shapes = if collision {
        &robot.collisions
    } else {
        &robot.visuals
    };
    let mut best: Option<(f64, usize)> = None;
    for v in shapes {
        let mesh = &v.mesh;
        if mesh.topology != Topology::Triangles {
            continue;
        }
        let Some(pose) = world.frame_poses.get(v.frame) else {
            continue;
        };
        // The mesh's placement (with its scale) into the world, as the renderer draws it.
        let m: Matrix4<f64> = (scene::pose_matrix(pose) * v.origin).cast();
        let point = |i: u32| {
            let p = mesh.positions[i as usize];
            (m * Vector4::new(p[0] as f64, p[1] as f64, p[2] as f64, 1.0)).xyz()
        };
        for tri in mesh.indices.chunks_exact(3) {
            let corners = [point(tri[0]), point(tri[1]), point(tri[2])];
            if let Some(t) = ray_triangle(&ray.origin, &ray.dir, corners) {
                if best.is_none_or(|(b, _)| t < b) {
                    best = Some((t, v.frame));
                }
            }
        }
    }
    let (distance, frame) = best?;
    let world_point = ray.origin + distance * ray.dir;
    let pose = world.frame_poses.get(frame)?;
    let local = pose.rotation.transpose() * (world_point - pose.translation);
    Some(Hit {
        frame,
        link: robot.frame_names.get(frame)?.clone(),
        world: world_point,
        local: [local.x, local.y, local.z],
        distance,
    })
}

/// The spring's target: where the ray meets the plane through `point` with unit normal
/// `normal` (the camera's viewing direction at the grab). `None` for a ray along the plane
/// or one that meets it behind the eye.
pub fn drag_target(ray: &Ray, point: &Vector3<f64>, normal: &Vector3<f64>) -> Option<Vector3<f64>> {
    let denom = ray.dir.dot(normal);
    if denom.abs() < 1e-9 {
        return None;
    }
    let t = (point - ray.origin).dot(normal) / denom;
    (t > 0.0).then(|| ray.origin + t * ray.dir)
}

/// The camera's viewing direction (unit, world): the normal of the drag plane.
pub fn view_direction(camera: &OrbitCamera) -> Vector3<f64> {
    (camera.target - camera.eye())
        .cast::<f64>()
        .try_normalize(1e-12)
        .unwrap_or_else(Vector3::x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_meets_a_triangle_inside_and_misses_outside() {
        let tri = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
        ];
        let o = Vector3::new(0.2, 0.2, 2.0);
        let down = -Vector3::z();
        assert_eq!(ray_triangle(&o, &down, tri), Some(2.0));
        assert_eq!(ray_triangle(&o, &Vector3::z(), tri), None, "behind the eye");
        let outside = Vector3::new(0.8, 0.8, 2.0);
        assert_eq!(ray_triangle(&outside, &down, tri), None);
        assert_eq!(
            ray_triangle(&o, &Vector3::x(), tri),
            None,
            "along the plane"
        );
    }

    #[test]
    fn the_pointer_ray_passes_through_what_it_projects_to() {
        let camera = OrbitCamera::default();
        let size = [900.0, 560.0];
        let p = Vector3::new(0.5f32, -0.1, 0.3);
        let pixel = camera.project(p, size).unwrap();
        let r = ray(&camera, pixel, size).unwrap();
        let to = p.cast::<f64>() - r.origin;
        let off_axis = (to - to.dot(&r.dir) * r.dir).norm();
        assert!(off_axis < 1e-4, "{off_axis} m off the ray");
        // The drag plane facing the camera through p: the centre of the view pulls p
        // towards the camera's target, in that plane.
        let n = view_direction(&camera);
        let centre = ray(&camera, [450.0, 280.0], size).unwrap();
        let target = drag_target(&centre, &p.cast(), &n).unwrap();
        assert!(
            ((target - p.cast::<f64>()).dot(&n)).abs() < 1e-9,
            "in the plane"
        );
        let to_target = target - camera.target.cast::<f64>();
        assert!((to_target - to_target.dot(&n) * n).norm() < 1e-4);
    }

    #[test]
    fn a_pick_finds_the_nearest_link_point_in_its_frame() {
        // The seed's Sawyer (its head removed) at q0.
        let simulation = sim::Simulation::new(&sim::Scenario::seed()).unwrap();
        let model = simulation.model();
        let robot = RobotScene::from_simulation(&simulation);
        let mut data = dynamics::Data::new(model);
        dynamics::forward_kinematics(model, &mut data, simulation.q());
        let world = WorldView {
            frame_poses: data.frame_pose.clone(),
            ..WorldView::default()
        };
        // Aim at right_l4's origin from 2 m away along -x: the ray hits its surface first.
        let id = model.frame_id("right_l4").unwrap();
        let centre = world.frame_poses[id].translation;
        let r = Ray {
            origin: centre + Vector3::new(2.0, 0.0, 0.0),
            dir: -Vector3::x(),
        };
        let hit = pick(&robot, &world, false, &r).expect("the forearm is hit");
        assert!(hit.distance < 2.0 && hit.distance > 1.8, "{}", hit.distance);
        let back = world.frame_poses[hit.frame].transform_point(&Vector3::from(hit.local));
        assert!((back - hit.world).norm() < 1e-9, "local point in the frame");
        assert!(hit.link.starts_with("right_"), "{}", hit.link);
        let away = Ray {
            origin: centre + Vector3::new(0.0, 0.0, 5.0),
            dir: Vector3::z(),
        };
        assert_eq!(pick(&robot, &world, false, &away), None);
    }
}
