//! Mesh files for drawing: read (STL, OBJ or COLLADA, by [`sim::mesh_file`], the reader
//! the collision hulls use) into a surface with shared corners, simplified for drawing
//! within a bound on how far the surface may move, and shaded with normals that are smooth
//! across gentle edges and sharp across steep ones.
//!
//! Why simplify: the 3D view is drawn by the CPU on machines without a GPU (Mesa's
//! llvmpipe), where the cost follows the triangles. The reference Sawyer's meshes have
//! 101 432 triangles, far more than a link a few pixels wide shows.

use std::collections::HashMap;
use std::path::Path;

use sim::mesh_file::TriMesh;

use crate::mesh::{cross, dot, length, normalize, sub, CpuMesh, Topology};

/// Edges between faces whose normals differ by more than this stay sharp (degrees).
pub const CREASE_ANGLE_DEG: f32 = 40.0;

/// How far (m) a drawn surface may lie from the file's surface once simplified: 1 mm, a
/// quarter of a pixel at the default camera at 1280 x 800 (2.75 m away, 40° field of view:
/// about 4 mm per pixel). Closer up the facets show; the view's "full meshes" toggle draws
/// the files as they are.
pub const DRAW_MAX_DEVIATION_M: f32 = 1.0e-3;

/// The error bound handed to meshoptimizer (m, absolute). Its error is an estimate from
/// the collapsed edges' quadrics, not a distance between the surfaces: on a finely
/// tessellated sphere (the test below) a bound of 1 mm let the farthest corner of the file
/// lie 1.5 mm from the simplified surface, 0.6 mm let it lie 1.04 mm, and 0.5 mm 0.94 mm.
pub const DRAW_TOLERANCE_M: f32 = 0.5e-3;

/// A triangle surface: positions (m, the mesh's frame, scaled) and counter-clockwise
/// triangles seen from outside, corners shared where the file repeats a position exactly.
#[derive(Clone, Debug)]
pub struct Surface {
    pub positions: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

impl From<TriMesh> for Surface {
    fn from(m: TriMesh) -> Self {
        Surface {
            positions: m.positions.iter().map(|p| p.map(|x| x as f32)).collect(),
            triangles: m.triangles,
        }
    }
}

/// Reads a mesh file, scaled per axis; the error names the file. See [`parse`].
pub fn load(path: &Path, scale: [f32; 3]) -> anyhow::Result<Surface> {
    sim::mesh_file::read_mesh(path, scale.map(f64::from))
        .map(Surface::from)
        .map_err(|e| anyhow::anyhow!("mesh {}: {e}", path.display()))
}

/// Parses mesh bytes, of the format `name`'s extension tells, scaled per axis. A negative
/// scale mirrors the mesh; its triangles are turned so that they still face outwards.
/// Triangles of zero area are left out.
pub fn parse(bytes: &[u8], name: &str, scale: [f32; 3]) -> anyhow::Result<Surface> {
    sim::mesh_file::parse_mesh(bytes, Path::new(name), scale.map(f64::from))
        .map(Surface::from)
        .map_err(|e| anyhow::anyhow!("mesh {name}: {e}"))
}

impl Surface {
    /// A surface with fewer triangles that stays within `tolerance` (m) of this one
    /// (meshoptimizer's edge collapse under a quadric error bound, absolute). Corners keep
    /// their positions; the unused ones stay in the list (the mesh built from it leaves
    /// them out).
    pub fn simplified(&self, tolerance: f32) -> Surface {
        let indices: Vec<u32> = self.triangles.iter().flatten().copied().collect();
        let bytes = meshopt::typed_to_bytes(&self.positions);
        let Ok(vertices) = meshopt::VertexDataAdapter::new(bytes, 12, 0) else {
            return self.clone();
        };
        let kept = meshopt::simplify(
            &indices,
            &vertices,
            0,
            tolerance,
            meshopt::SimplifyOptions::ErrorAbsolute,
            None,
        );
        Surface {
            positions: self.positions.clone(),
            triangles: kept.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        }
    }

    /// The drawn mesh: each corner's normal is the area-weighted mean of the normals of the
    /// faces around it that lie within [`CREASE_ANGLE_DEG`] of the corner's own face, so
    /// curved CAD surfaces shade smoothly and boxes keep their edges. A corner is shared
    /// between the triangles that agree on its normal (far fewer vertices to transform than
    /// one per triangle corner).
    pub fn mesh(&self) -> CpuMesh {
        let faces: Vec<([usize; 3], [f32; 3])> = self
            .triangles
            .iter()
            .map(|t| {
                let corners = t.map(|v| v as usize);
                let [a, b, c] = corners.map(|v| self.positions[v]);
                (corners, cross(sub(b, a), sub(c, a)))
            })
            .filter(|(_, n)| length(*n) > 0.0)
            .collect();
        let mut incident: Vec<Vec<u32>> = vec![Vec::new(); self.positions.len()];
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
                    .or_insert_with(|| mesh.push_vertex(self.positions[v], normal));
                mesh.indices.push(index);
            }
        }
        mesh
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::cuboid;
    use crate::mesh::tests::check_outward;

    /// The drawn mesh of ASCII STL text, not simplified.
    fn read_mesh(text: impl AsRef<[u8]>, scale: [f32; 3]) -> anyhow::Result<CpuMesh> {
        Ok(parse(text.as_ref(), "t.stl", scale)?.mesh())
    }

    #[test]
    fn ascii_stl_loads_scaled() {
        let text = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                    vertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let mesh = read_mesh(text.as_bytes(), [2.0, 2.0, 2.0]).unwrap();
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

    fn triangles_of(m: &CpuMesh) -> Vec<[[f32; 3]; 3]> {
        m.indices
            .chunks(3)
            .map(|t| [0, 1, 2].map(|k| m.positions[t[k] as usize]))
            .collect()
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
        let gentle = read_mesh(fold(10.0), [1.0; 3]).unwrap();
        assert_eq!(
            gentle.positions.len(),
            4,
            "the shared edge's corners are shared"
        );
        let sharp = read_mesh(fold(90.0), [1.0; 3]).unwrap();
        assert_eq!(sharp.positions.len(), 6, "a 90° edge stays sharp");
        check_outward("fold", &sharp);
        // A box from STL: every corner has three sharp faces.
        let tris = triangles_of(&cuboid([1.0, 1.0, 1.0]));
        let from_stl = read_mesh(stl_text(&tris), [1.0; 3]).unwrap();
        assert_eq!(from_stl.primitive_count(), 12);
        assert_eq!(from_stl.positions.len(), 24);
        check_outward("stl box", &from_stl);
        // Mirrored by a negative scale, the triangles still face outwards.
        let mirrored = read_mesh(stl_text(&tris), [-1.0, 1.0, 1.0]).unwrap();
        check_outward("mirrored box", &mirrored);
    }

    /// A closed sphere of radius `r` as STL triangles, `n` stacks and 2n slices (UV).
    fn sphere_surface(r: f32, n: usize) -> Surface {
        let tris = triangles_of(&crate::mesh::sphere(r, n, 2 * n));
        parse(stl_text(&tris).as_bytes(), "t.stl", [1.0; 3]).unwrap()
    }

    /// Distance from `p` to triangle `t` (for points near it; exact for the projection
    /// inside, else the nearest corner or edge).
    fn point_triangle_distance(p: [f32; 3], t: [[f32; 3]; 3]) -> f32 {
        let closest_on_segment = |a: [f32; 3], b: [f32; 3]| {
            let ab = sub(b, a);
            let s = (dot(sub(p, a), ab) / dot(ab, ab).max(1e-20)).clamp(0.0, 1.0);
            length(sub(
                p,
                [a[0] + s * ab[0], a[1] + s * ab[1], a[2] + s * ab[2]],
            ))
        };
        let [a, b, c] = t;
        let n = normalize(cross(sub(b, a), sub(c, a)));
        let d = dot(sub(p, a), n);
        let q = [p[0] - d * n[0], p[1] - d * n[1], p[2] - d * n[2]];
        let inside = [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(u, v)| dot(cross(sub(v, u), sub(q, u)), n) >= 0.0);
        if inside {
            d.abs()
        } else {
            closest_on_segment(a, b)
                .min(closest_on_segment(b, c))
                .min(closest_on_segment(c, a))
        }
    }

    #[test]
    fn a_simplified_surface_stays_within_its_tolerance() {
        // A 10 cm sphere in 7 200 triangles: a chord of 2.5° sags 24 µm, so the file is
        // far finer than a 1 mm tolerance needs.
        let fine = sphere_surface(0.1, 60);
        let coarse = fine.simplified(DRAW_TOLERANCE_M);
        let (n_fine, n_coarse) = (fine.triangles.len(), coarse.triangles.len());
        assert!(
            n_coarse * 5 < n_fine,
            "{n_fine} triangles became {n_coarse}: not simplified"
        );
        // Every corner still in use lies on the sphere, and the middle of every triangle
        // lies within the tolerance of it (the sag of the new chords).
        let r_of = |p: [f32; 3]| length(p);
        for t in &coarse.triangles {
            let [a, b, c] = t.map(|v| coarse.positions[v as usize]);
            for p in [a, b, c] {
                assert!((r_of(p) - 0.1).abs() < 1e-5);
            }
            let mid = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
            let sag = 0.1 - r_of(mid);
            assert!(
                sag <= DRAW_MAX_DEVIATION_M,
                "a triangle's middle lies {sag} m inside the sphere"
            );
        }
        // And the other way: every point of the file's surface (its corners) lies within
        // the tolerance of the simplified surface, so no part of the shape was cut away.
        let coarse_tris: Vec<[[f32; 3]; 3]> = coarse
            .triangles
            .iter()
            .map(|t| t.map(|v| coarse.positions[v as usize]))
            .collect();
        let worst = fine
            .positions
            .iter()
            .map(|&p| {
                coarse_tris
                    .iter()
                    .map(|&t| point_triangle_distance(p, t))
                    .fold(f32::INFINITY, f32::min)
            })
            .fold(0.0f32, f32::max);
        println!("{n_fine} -> {n_coarse} triangles, farthest corner of the file {worst} m");
        assert!(
            worst <= DRAW_MAX_DEVIATION_M,
            "a corner of the file lies {worst} m off"
        );
        // Still closed and facing outwards once shaded.
        check_outward("simplified sphere", &coarse.mesh());
    }

    #[test]
    fn a_surface_coarser_than_the_tolerance_is_kept() {
        // A box cannot lose a triangle without moving its surface by far more than 1 mm.
        let tris = triangles_of(&cuboid([0.2, 0.1, 0.05]));
        let b = parse(stl_text(&tris).as_bytes(), "t.stl", [1.0; 3]).unwrap();
        assert_eq!(b.simplified(DRAW_TOLERANCE_M).triangles.len(), 12);
    }
}
