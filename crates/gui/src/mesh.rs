//! Triangle and line meshes on the CPU: tessellated primitives (box, cylinder, sphere, cone),
//! the ground grid, and STL files. Everything here is plain data, uploaded once by the
//! renderer and drawn with a per-instance model matrix.

use std::collections::HashMap;
use std::io::{Read, Seek};
use std::path::Path;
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
    fn new(topology: Topology) -> Self {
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

    fn push_vertex(&mut self, p: [f32; 3], n: [f32; 3]) -> u32 {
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

/// Reads an STL file (binary or ASCII), scaled per axis. Normals are smoothed across
/// edges flatter than [`CREASE_ANGLE_DEG`] and kept sharp across steeper ones, so curved
/// CAD surfaces shade smoothly, boxes keep their edges, and corners are shared between
/// triangles (far fewer vertices to transform than one per triangle corner).
pub fn load_stl(path: &Path, scale: [f32; 3]) -> anyhow::Result<CpuMesh> {
    let mut file = std::io::BufReader::new(
        std::fs::File::open(path)
            .map_err(|e| anyhow::anyhow!("cannot open mesh {}: {e}", path.display()))?,
    );
    read_stl(&mut file, scale)
        .map_err(|e| anyhow::anyhow!("cannot read STL mesh {}: {e}", path.display()))
}

/// Edges between faces whose normals differ by more than this stay sharp (degrees).
pub const CREASE_ANGLE_DEG: f32 = 40.0;

/// Reads STL data from any seekable reader; see [`load_stl`].
pub fn read_stl<R: Read + Seek>(reader: &mut R, scale: [f32; 3]) -> anyhow::Result<CpuMesh> {
    let stl = stl_io::read_stl(reader)?;
    let positions: Vec<[f32; 3]> = stl
        .vertices
        .iter()
        .map(|v| [v.0[0] * scale[0], v.0[1] * scale[1], v.0[2] * scale[2]])
        .collect();
    // A negative scale mirrors the mesh: keep the triangles front-facing.
    let mirrored = scale[0] * scale[1] * scale[2] < 0.0;
    // Faces with their area-weighted normal (the cross product of two edges).
    let mut faces: Vec<([usize; 3], [f32; 3])> = Vec::with_capacity(stl.faces.len());
    for face in &stl.faces {
        let mut corners = face.vertices;
        if let Some(&bad) = corners.iter().find(|&&v| v >= positions.len()) {
            anyhow::bail!("a triangle refers to missing vertex {bad}");
        }
        if mirrored {
            corners.swap(1, 2);
        }
        let [a, b, c] = corners.map(|v| positions[v]);
        let cross = cross(sub(b, a), sub(c, a));
        if length(cross) > 0.0 {
            faces.push((corners, cross));
        }
    }
    let mut incident: Vec<Vec<u32>> = vec![Vec::new(); positions.len()];
    for (f, (corners, _)) in faces.iter().enumerate() {
        for &v in corners {
            incident[v].push(f as u32);
        }
    }
    let cos_crease = CREASE_ANGLE_DEG.to_radians().cos();
    let mut mesh = CpuMesh::new(Topology::Triangles);
    let mut shared: HashMap<(usize, [i16; 3]), u32> = HashMap::new();
    for (corners, own) in &faces {
        let own_unit = normalize(*own);
        for &v in corners {
            let mut sum = [0.0f32; 3];
            for &g in &incident[v] {
                let other = faces[g as usize].1;
                if dot(own_unit, normalize(other)) >= cos_crease {
                    sum = [sum[0] + other[0], sum[1] + other[1], sum[2] + other[2]];
                }
            }
            let normal = normalize(sum);
            let key = (v, normal.map(|c| (c * 4096.0).round() as i16));
            let index = *shared
                .entry(key)
                .or_insert_with(|| mesh.push_vertex(positions[v], normal));
            mesh.indices.push(index);
        }
    }
    Ok(mesh)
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

/// The one rule for where a URDF's mesh file is, shared with the collision shapes.
pub use dynamics::resolve_mesh_path;

/// A mesh shared between the scene description and the renderer.
pub type SharedMesh = Arc<CpuMesh>;

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn length(a: [f32; 3]) -> f32 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn normalize(a: [f32; 3]) -> [f32; 3] {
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
mod tests {
    use super::*;

    fn check_outward(name: &str, mesh: &CpuMesh) {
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

    #[test]
    fn ascii_stl_loads_scaled() {
        let text = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                    vertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let mesh = read_stl(&mut std::io::Cursor::new(text.as_bytes()), [2.0, 2.0, 2.0]).unwrap();
        assert_eq!(mesh.primitive_count(), 1);
        assert_eq!(mesh.positions[1], [2.0, 0.0, 0.0]);
        assert_eq!(mesh.normals[0], [0.0, 0.0, 1.0]);
    }

    /// ASCII STL text of triangles.
    fn stl_text(triangles: &[[[f32; 3]; 3]]) -> String {
        let mut text = String::from("solid t\n");
        for t in triangles {
            text.push_str("facet normal 0 0 0\nouter loop\n");
            for v in t {
                text.push_str(&format!("vertex {} {} {}\n", v[0], v[1], v[2]));
            }
            text.push_str("endloop\nendfacet\n");
        }
        text.push_str("endsolid t\n");
        text
    }

    #[test]
    fn stl_corners_are_shared_across_smooth_edges_only() {
        // Two triangles folded along the x axis by `angle`.
        let fold = |angle: f32| {
            let (s, c) = angle.to_radians().sin_cos();
            stl_text(&[
                [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0]],
                [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.5, -c, s]],
            ])
        };
        let gentle = read_stl(&mut std::io::Cursor::new(fold(10.0)), [1.0; 3]).unwrap();
        assert_eq!(
            gentle.positions.len(),
            4,
            "the shared edge's corners are shared"
        );
        let sharp = read_stl(&mut std::io::Cursor::new(fold(90.0)), [1.0; 3]).unwrap();
        assert_eq!(sharp.positions.len(), 6, "a 90° edge stays sharp");
        check_outward("fold", &sharp);
        // A box from STL: every corner has three sharp faces.
        let b = cuboid([1.0, 1.0, 1.0]);
        let tris: Vec<[[f32; 3]; 3]> = b
            .indices
            .chunks(3)
            .map(|t| [0, 1, 2].map(|k| b.positions[t[k] as usize]))
            .collect();
        let from_stl = read_stl(&mut std::io::Cursor::new(stl_text(&tris)), [1.0; 3]).unwrap();
        assert_eq!(from_stl.primitive_count(), 12);
        assert_eq!(from_stl.positions.len(), 24);
        check_outward("stl box", &from_stl);
        // Mirrored by a negative scale, the triangles still face outwards.
        let mirrored =
            read_stl(&mut std::io::Cursor::new(stl_text(&tris)), [-1.0, 1.0, 1.0]).unwrap();
        check_outward("mirrored box", &mirrored);
    }

    #[test]
    fn package_paths_resolve_upward() {
        let root = std::env::temp_dir().join(format!("safetrack-gui-pkg-{}", std::process::id()));
        let urdf_dir = root.join("my_pkg").join("urdf");
        std::fs::create_dir_all(urdf_dir.join("../meshes")).unwrap();
        let mesh = root.join("my_pkg/meshes/a.stl");
        std::fs::write(&mesh, b"solid x\nendsolid x\n").unwrap();
        let found = resolve_mesh_path("package://my_pkg/meshes/a.stl", Some(&urdf_dir)).unwrap();
        assert_eq!(found.canonicalize().unwrap(), mesh.canonicalize().unwrap());
        let rel = resolve_mesh_path("../meshes/a.stl", Some(&urdf_dir)).unwrap();
        assert_eq!(rel.canonicalize().unwrap(), mesh.canonicalize().unwrap());
        assert!(resolve_mesh_path("package://other/meshes/a.stl", Some(&urdf_dir)).is_none());
        std::fs::remove_dir_all(&root).unwrap();
    }
}
