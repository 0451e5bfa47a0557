//! What the 3D view shows of whole-arm contact: the `[[obstacles]]` with their shapes, the
//! links' collision shapes (on a toggle, in place of the visuals), and one force arrow per
//! contact point. Meshes are made once per loaded scenario; a frame only places them.

use std::sync::Arc;

use nalgebra::{Matrix3, Matrix4, Vector3};
use sim::collision::{CollisionWorld, Geom, ShapeDesc};
use sim::iso::Region;

use crate::mesh::{self, SharedMesh};

/// A rigid object (`region = "object"`, no ISO limit): opaque wood.
pub const OBJECT_COLOR: [f32; 4] = [0.70, 0.50, 0.30, 1.0];
/// A person's body region: translucent skin, so the link pressing into it shows.
pub const BODY_COLOR: [f32; 4] = [0.96, 0.72, 0.60, 0.55];
/// Face, skull, forehead: no contact is permissible there (ISO/TS 15066 A.3.2).
pub const FORBIDDEN_COLOR: [f32; 4] = [0.95, 0.30, 0.30, 0.55];
/// The links' collision shapes, when shown instead of the visuals.
pub const COLLISION_COLOR: [f32; 4] = [0.95, 0.62, 0.20, 1.0];
/// Arrows of whole-arm contact points (the hand sphere's arrow keeps its own colour).
pub const CONTACT_ARROW_COLOR: [f32; 4] = [1.0, 0.35, 0.85, 1.0];

/// One mesh of a shape, placed in the shape's frame.
#[derive(Clone)]
pub struct Part {
    pub mesh: SharedMesh,
    pub local: Matrix4<f32>,
}

/// The meshes that draw a shape in its URDF-style frame (axes along local z); none for a
/// plane, which is drawn as a patch of finite size around its origin.
pub fn shape_parts(desc: &ShapeDesc) -> Vec<Part> {
    let whole = |m: mesh::CpuMesh| Part {
        mesh: Arc::new(m),
        local: Matrix4::identity(),
    };
    match desc {
        ShapeDesc::Plane => Vec::new(),
        ShapeDesc::Box(size) => vec![whole(mesh::cuboid(size.map(|x| x as f32)))],
        ShapeDesc::Sphere(r) => vec![whole(mesh::sphere(*r as f32, 16, 24))],
        ShapeDesc::Cylinder(r, l) => vec![whole(mesh::cylinder(*r as f32, *l as f32, 32))],
        ShapeDesc::Capsule(r, l) => {
            let (r, l) = (*r as f32, *l as f32);
            let cap: SharedMesh = Arc::new(mesh::sphere(r, 12, 24));
            let mut parts = vec![whole(mesh::cylinder(r, l, 32))];
            for z in [-l / 2.0, l / 2.0] {
                parts.push(Part {
                    mesh: cap.clone(),
                    local: Matrix4::new_translation(&Vector3::new(0.0, 0.0, z)),
                });
            }
            parts
        }
        ShapeDesc::Hull(points) => match Geom::hull_triangles(points) {
            Some((vertices, triangles)) => {
                let v: Vec<[f32; 3]> = vertices.iter().map(mesh::to_array).collect();
                vec![whole(mesh::flat_triangles(&v, &triangles))]
            }
            None => Vec::new(),
        },
    }
}

/// One obstacle as drawn.
#[derive(Clone)]
pub struct ObstacleVisual {
    pub name: String,
    /// The ISO/TS 15066 body region's word (`"object"` for a rigid object).
    pub region: &'static str,
    pub plane: bool,
    pub parts: Vec<Part>,
    pub color: [f32; 4],
}

/// The colour that says what an obstacle stands for.
pub fn region_color(region: Region) -> [f32; 4] {
    match region {
        Region::Object => OBJECT_COLOR,
        Region::Face | Region::SkullForehead => FORBIDDEN_COLOR,
        _ => BODY_COLOR,
    }
}

/// The obstacles of a loop's collision world, in its order (the index the slider and the
/// world view use).
pub fn obstacle_visuals(world: Option<&CollisionWorld>) -> Vec<ObstacleVisual> {
    world.map_or_else(Vec::new, |w| {
        w.obstacles
            .iter()
            .map(|o| ObstacleVisual {
                name: o.name.clone(),
                region: o.region.word(),
                plane: matches!(o.geom.desc, ShapeDesc::Plane),
                parts: shape_parts(&o.geom.desc),
                color: region_color(o.region),
            })
            .collect()
    })
}

/// An obstacle's world placement (rotation, position in m) now.
#[derive(Clone, Copy, Debug)]
pub struct ObstaclePose {
    pub rotation: Matrix3<f64>,
    pub position: Vector3<f64>,
}

impl ObstaclePose {
    pub fn matrix(&self) -> Matrix4<f32> {
        let mut m: Matrix4<f32> = self.rotation.cast::<f32>().to_homogeneous();
        m.fixed_view_mut::<3, 1>(0, 3)
            .copy_from(&self.position.cast::<f32>());
        m
    }
}

/// One contact point and the force on the link there (world frame: m, N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactArrow {
    pub point: Vector3<f64>,
    pub force: Vector3<f64>,
}

/// The mouse push held now: the grabbed point and the spring's force on it at the shown
/// tick, and the point the pointer pulls it towards (m, N, world).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PushArrow {
    pub point: Vector3<f64>,
    pub force: Vector3<f64>,
    pub target: Vector3<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_solid_shape_has_a_mesh_that_holds_its_size() {
        let cube: Vec<Vector3<f64>> = (0..8)
            .map(|c| {
                Vector3::new(
                    if c & 1 == 0 { -0.1 } else { 0.1 },
                    if c & 2 == 0 { -0.2 } else { 0.2 },
                    if c & 4 == 0 { -0.3 } else { 0.3 },
                )
            })
            .collect();
        let cases = [
            (ShapeDesc::Box([0.2, 0.4, 0.6]), [0.1, 0.2, 0.3]),
            (ShapeDesc::Sphere(0.05), [0.05, 0.05, 0.05]),
            (ShapeDesc::Cylinder(0.04, 0.3), [0.04, 0.04, 0.15]),
            (ShapeDesc::Capsule(0.04, 0.3), [0.04, 0.04, 0.19]),
            (ShapeDesc::Hull(cube), [0.1, 0.2, 0.3]),
        ];
        for (desc, half) in cases {
            let parts = shape_parts(&desc);
            assert!(!parts.is_empty(), "{desc:?} has a mesh");
            let mut hi = [f32::MIN; 3];
            for p in &parts {
                let (_, top) = p.mesh.bounds().expect("not empty");
                for k in 0..3 {
                    hi[k] = hi[k].max(top[k] + p.local[(k, 3)]);
                }
            }
            for k in 0..3 {
                assert!(
                    (hi[k] - half[k] as f32).abs() < 2e-3,
                    "{desc:?}: half extent {k} is {} not {}",
                    hi[k],
                    half[k]
                );
            }
        }
        assert!(shape_parts(&ShapeDesc::Plane).is_empty());
    }

    #[test]
    fn a_hull_is_drawn_as_its_outward_faces() {
        let tetra = vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.1, 0.0, 0.0),
            Vector3::new(0.0, 0.1, 0.0),
            Vector3::new(0.0, 0.0, 0.1),
            // Inside: not a vertex of the hull.
            Vector3::new(0.01, 0.01, 0.01),
        ];
        let parts = shape_parts(&ShapeDesc::Hull(tetra));
        let m = &parts[0].mesh;
        assert_eq!(m.primitive_count(), 4);
        let centroid = [0.025f32, 0.025, 0.025];
        for t in m.indices.chunks(3) {
            let p = m.positions[t[0] as usize];
            let n = m.normals[t[0] as usize];
            let out = (0..3).map(|k| (p[k] - centroid[k]) * n[k]).sum::<f32>();
            assert!(out > 0.0, "face normal {n:?} points out");
        }
    }
}
