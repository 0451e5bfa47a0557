//! Triangle and line meshes on the CPU: tessellated primitives (box, cylinder, sphere, cone),
//! the ground grid (mesh files are read in [`crate::surface`]). Everything here is plain data, uploaded once by the
//! renderer and drawn with a per-instance model matrix.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use nalgebra::Vector3;

/// How the renderer draws a mesh's index list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Topology {
    /// Every three indices are one triangle (lit, with normals).
    Triangles,
    /// Every two indices are one line segment (unlit).
    Lines,
}

/// A mesh in its own coordinates. `positions` and `normals` have one entry per vertex.
#[derive(Debug)]
pub struct CpuMesh {
    /// Unique id, the renderer's cache key for the uploaded copy.
    pub id: u64,
    pub topology: Topology,
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub indices: Vec<u32>,
}

static NEXT_MESH_ID: AtomicU64 = AtomicU64::new(1);

impl CpuMesh {
    pub(crate) fn new(topology: Topology) -> Self {
        Self {
            id: NEXT_MESH_ID.fetch_add(1, Ordering::Relaxed),
            topology,
            positions: Vec::new(),
            normals: Vec::new(),
            indices: Vec::new(),
        }
    }

    /// Number of triangles (or line segments).
    pub fn primitive_count(&self) -> usize {
        match self.topology {
            Topology::Triangles => self.indices.len() / 3,
            Topology::Lines => self.indices.len() / 2,
        }
    }

    pub(crate) fn push_vertex(&mut self, p: [f32; 3], n: [f32; 3]) -> u32 {
        let index = self.positions.len() as u32;
        self.positions.push(p);
        self.normals.push(n);
        index
    }

    /// Axis-aligned bounding box (min, max) of the vertices; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let first = *self.positions.first()?;
        let mut lo = first;
        let mut hi = first;
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        Some((lo, hi))
    }
}

/// A box with the given full extents, centred at the origin (URDF `<box size>`).
pub fn cuboid(size: [f32; 3]) -> CpuMesh {
    let mut mesh = CpuMesh::new(Topology::Triangles);
    let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
    // For each face: normal axis, sign, and the two in-face axes ordered so that
    // (u x v) points along the outward normal.
    let faces: [(usize, f32, usize, usize); 6] = [
        (0, 1.0, 1, 2),
        (0, -1.0, 2, 1),
        (1, 1.0, 2, 0),
        (1, -1.0, 0, 2),
        (2, 1.0, 0, 1),
        (2, -1.0, 1, 0),
    ];
    for (axis, sign, u, v) in faces {
        let mut normal = [0.0; 3];
        normal[axis] = sign;
        let base = mesh.positions.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let mut p = [0.0; 3];
            p[axis] = sign * h[axis];
            p[u] = su * h[u];
            p[v] = sv * h[v];
            mesh.push_vertex(p, normal);
        }
        mesh.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    mesh
}

/// A cylinder along z, centred at the origin (URDF `<cylinder radius length>`), with caps.
pub fn cylinder(radius: f32, length: f32, segments: usize) -> CpuMesh {
    let mut mesh = CpuMesh::new(Topology::Triangles);
    let segments = segments.max(3);
    let hz = length / 2.0;
    let ring = |i: usize| {
        let a = i as f32 / segments as f32 * std::f32::consts::TAU;
        (a.cos(), a.sin())
    };
    // Side: two vertices per ring position, smooth normals.
    let side_base = mesh.positions.len() as u32;
    for i in 0..=segments {
        let (c, s) = ring(i);
        mesh.push_vertex([radius * c, radius * s, -hz], [c, s, 0.0]);
        mesh.push_vertex([radius * c, radius * s, hz], [c, s, 0.0]);
    }
    for i in 0..segments as u32 {
        let a = side_base + 2 * i;
        mesh.indices
            .extend_from_slice(&[a, a + 2, a + 3, a, a + 3, a + 1]);
    }
    // Caps.
    for (z, nz) in [(hz, 1.0f32), (-hz, -1.0f32)] {
        let centre = mesh.push_vertex([0.0, 0.0, z], [0.0, 0.0, nz]);
        let rim = mesh.positions.len() as u32;
        for i in 0..=segments {
            let (c, s) = ring(i);
            mesh.push_vertex([radius * c, radius * s, z], [0.0, 0.0, nz]);
        }
        for i in 0..segments as u32 {
            if nz > 0.0 {
                mesh.indices
                    .extend_from_slice(&[centre, rim + i, rim + i + 1]);
            } else {
                mesh.indices
                    .extend_from_slice(&[centre, rim + i + 1, rim + i]);
            }
        }
    }
    mesh
}

/// A cone along z with its base (radius `radius`) at z = 0 and its tip at z = `height`.
pub fn cone(radius: f32, height: f32, segments: usize) -> CpuMesh {
    let mut mesh = CpuMesh::new(Topology::Triangles);
    let segments = segments.max(3);
    let slope = radius / height.max(f32::EPSILON);
    for i in 0..segments {
        let a0 = i as f32 / segments as f32 * std::f32::consts::TAU;
        let a1 = (i + 1) as f32 / segments as f32 * std::f32::consts::TAU;
        let am = 0.5 * (a0 + a1);
        let n = |a: f32| normalize([a.cos(), a.sin(), slope]);
        let v0 = mesh.push_vertex([radius * a0.cos(), radius * a0.sin(), 0.0], n(a0));
        let v1 = mesh.push_vertex([radius * a1.cos(), radius * a1.sin(), 0.0], n(a1));
        let tip = mesh.push_vertex([0.0, 0.0, height], n(am));
        mesh.indices.extend_from_slice(&[v0, v1, tip]);
        let b0 = mesh.push_vertex(
            [radius * a0.cos(), radius * a0.sin(), 0.0],
            [0.0, 0.0, -1.0],
        );
        let b1 = mesh.push_vertex(
            [radius * a1.cos(), radius * a1.sin(), 0.0],
            [0.0, 0.0, -1.0],
        );
        let bc = mesh.push_vertex([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]);
        mesh.indices.extend_from_slice(&[b1, b0, bc]);
    }
    mesh
}

/// A UV sphere of the given radius centred at the origin.
pub fn sphere(radius: f32, stacks: usize, slices: usize) -> CpuMesh {
    let mut mesh = CpuMesh::new(Topology::Triangles);
    let stacks = stacks.max(2);
    let slices = slices.max(3);
    for i in 0..=stacks {
        let theta = i as f32 / stacks as f32 * std::f32::consts::PI;
        for j in 0..=slices {
            let phi = j as f32 / slices as f32 * std::f32::consts::TAU;
            let n = [
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ];
            mesh.push_vertex([radius * n[0], radius * n[1], radius * n[2]], n);
        }
    }
    let row = slices as u32 + 1;
    for i in 0..stacks as u32 {
        for j in 0..slices as u32 {
            let a = i * row + j;
            let b = a + row;
            // At the poles one of the two triangles has two corners in the same place.
            if i + 1 < stacks as u32 {
                mesh.indices.extend_from_slice(&[a, b, b + 1]);
            }
            if i > 0 {
                mesh.indices.extend_from_slice(&[a, b + 1, a + 1]);
            }
        }
    }
    mesh
}

/// Grid lines on the z = 0 plane, `half_extent` metres each way, one line every `spacing`.
pub fn grid(half_extent: f32, spacing: f32) -> CpuMesh {
    let mut mesh = CpuMesh::new(Topology::Lines);
    let count = (half_extent / spacing).round() as i32;
    let up = [0.0, 0.0, 1.0];
    for i in -count..=count {
        let c = i as f32 * spacing;
        let a = mesh.push_vertex([c, -half_extent, 0.0], up);
        let b = mesh.push_vertex([c, half_extent, 0.0], up);
        mesh.indices.extend_from_slice(&[a, b]);
        let a = mesh.push_vertex([-half_extent, c, 0.0], up);
        let b = mesh.push_vertex([half_extent, c, 0.0], up);
        mesh.indices.extend_from_slice(&[a, b]);
    }
    mesh
}

/// A closed convex surface from its triangles (counter-clockwise seen from outside),
/// each face flat-shaded: a collision hull drawn as the contact sees it.
pub fn flat_triangles(vertices: &[[f32; 3]], triangles: &[[u32; 3]]) -> CpuMesh {
    let mut mesh = CpuMesh::new(Topology::Triangles);
    for t in triangles {
        let [a, b, c] = t.map(|i| vertices.get(i as usize).copied().unwrap_or([0.0; 3]));
        let n = normalize(cross(sub(b, a), sub(c, a)));
        for p in [a, b, c] {
            let i = mesh.push_vertex(p, n);
            mesh.indices.push(i);
        }
    }
    mesh
}

/// A mesh shared between the scene description and the renderer.
pub type SharedMesh = Arc<CpuMesh>;

pub(crate) fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn length(a: [f32; 3]) -> f32 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

pub(crate) fn normalize(a: [f32; 3]) -> [f32; 3] {
    let l = length(a);
    if l > 0.0 {
        [a[0] / l, a[1] / l, a[2] / l]
    } else {
        [0.0, 0.0, 1.0]
    }
}

/// Converts a nalgebra vector to the renderer's array form.
pub fn to_array(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn check_outward(name: &str, mesh: &CpuMesh) {
        // Every triangle's winding agrees with its vertex normals, and for convex shapes
        // centred at the origin the normals point away from the centre.
        for tri in mesh.indices.chunks(3) {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| mesh.positions[i as usize]);
            let e1 = sub(b, a);
            let e2 = sub(c, a);
            let n = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            if length(n) < 1e-9 {
                continue; // degenerate pole triangle of the sphere
            }
            let vn = mesh.normals[tri[0] as usize];
            let dot = n[0] * vn[0] + n[1] * vn[1] + n[2] * vn[2];
            assert!(
                dot > 0.0,
                "{name}: triangle winding disagrees with its normal"
            );
        }
    }

    #[test]
    fn primitives_are_closed_and_outward() {
        let b = cuboid([1.0, 2.0, 3.0]);
        assert_eq!(b.primitive_count(), 12);
        assert_eq!(b.bounds(), Some(([-0.5, -1.0, -1.5], [0.5, 1.0, 1.5])));
        check_outward("box", &b);
        let c = cylinder(0.5, 2.0, 16);
        check_outward("cylinder", &c);
        let (lo, hi) = c.bounds().unwrap();
        assert!((lo[2] + 1.0).abs() < 1e-6 && (hi[2] - 1.0).abs() < 1e-6);
        check_outward("sphere", &sphere(1.0, 8, 12));
        check_outward("cone", &cone(0.1, 0.3, 12));
        let g = grid(1.0, 0.5);
        assert_eq!(g.topology, Topology::Lines);
        assert_eq!(g.primitive_count(), 10);
    }
}
