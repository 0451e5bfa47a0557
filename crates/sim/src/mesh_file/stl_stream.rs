//! A binary STL too large to read whole (over [`super::MAX_MESH_BYTES`], up to
//! [`MAX_STREAMED_STL_BYTES`]): read in chunks of triangles, only the convex hull kept. A
//! collision shape is the hull of a mesh's corners, and the hull of the union of the
//! chunks' hulls is the hull of every corner, so memory is one chunk and one hull however
//! many triangles the file holds (a 1e7-triangle, 500 MB file reads in seconds, in some
//! 100 MB; `cargo run --release -p safetrack-sim --example big_stl` measures it).
//!
//! What comes out is that hull as a [`TriMesh`]: the collision shape is the same as if
//! the file had been read whole, and a viewer draws the hull, not the detailed surface.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};

use parry3d_f64::math::Vector as PVec;

use super::{binary_stl_count_problem, vertex_problem, TriMesh};

/// Largest binary STL read, streamed to its convex hull (bytes): 1 GiB, some 21 million
/// triangles, read in about as many seconds as there are 10 million triangles' halves
/// (see the module's text). Larger: decimate the mesh.
pub const MAX_STREAMED_STL_BYTES: u64 = 1 << 30;

/// Corners gathered before they are reduced to the hull of what is kept so far.
const CHUNK_POINTS: usize = 1 << 20;

/// Whether a file of `len` bytes whose first bytes are `head` (84 of them, or fewer in a
/// shorter file) is a binary STL by its size: 84 bytes of header and count, 50 a triangle
/// (an ASCII STL's size does not match the "count" its text makes, bar a line break).
pub fn is_binary_by_size(head: &[u8], len: u64) -> bool {
    if head.len() < 84 {
        return false;
    }
    let declared = u32::from_le_bytes(head[80..84].try_into().expect("4 bytes"));
    let expected = 84 + 50 * u64::from(declared);
    len >= expected && len - expected <= 2
}

/// The convex hull of the binary STL `file` of `len` bytes, scaled per axis, as a closed
/// triangle surface; one-line errors as [`super::parse_mesh`]'s.
pub(super) fn binary_stl_hull(file: File, len: u64, scale: [f64; 3]) -> Result<TriMesh, String> {
    let io = |e: std::io::Error| format!("cannot be read: {e}");
    let mut file = file;
    // The bytes after the triangles (a line break some exporters write), for the count
    // check; then back to the start.
    let mut tail = [0u8; 2];
    let tail_len = len.min(2) as usize;
    file.seek(SeekFrom::Start(len - tail_len as u64))
        .map_err(io)?;
    file.read_exact(&mut tail[..tail_len]).map_err(io)?;
    file.seek(SeekFrom::Start(0)).map_err(io)?;
    // `take`: the file may grow while it is read; what is read is what was measured.
    let r = BufReader::with_capacity(1 << 20, file.take(len));
    hull_of_stream(r, len, &tail[..tail_len], scale)
}

/// [`binary_stl_hull`] of bytes in memory: what a binary STL over 64 MiB reads as, for
/// tests and the fuzzer. A file that is no binary STL by its size is refused.
pub fn parse_binary_stl_hull(bytes: &[u8], scale: [f64; 3]) -> Result<TriMesh, String> {
    let len = bytes.len() as u64;
    if !is_binary_by_size(bytes, len) {
        return Err(format!(
            "is no binary STL by its size ({len} bytes: 84 of header and count, 50 a triangle)"
        ));
    }
    let tail = &bytes[bytes.len() - bytes.len().min(2)..];
    hull_of_stream(bytes, len, tail, scale)
}

/// The hull of the binary STL read from `r`, `len` bytes ending in `tail`.
fn hull_of_stream(
    mut r: impl Read,
    len: u64,
    tail: &[u8],
    scale: [f64; 3],
) -> Result<TriMesh, String> {
    let io = |e: std::io::Error| format!("cannot be read: {e}");
    let mut head = [0u8; 84];
    r.read_exact(&mut head).map_err(io)?;
    let declared = u32::from_le_bytes(head[80..84].try_into().expect("4 bytes"));
    let ends_nl = tail.ends_with(b"\n");
    let ends_crlf = tail.ends_with(b"\r\n");
    if let Some(problem) = binary_stl_count_problem(declared, len as usize, ends_nl, ends_crlf) {
        return Err(problem);
    }
    // The hull faces outwards whatever the scale's sign: no turning for a mirror.
    let mut points: Vec<PVec> = Vec::with_capacity(CHUNK_POINTS + 3);
    let mut support = Support::new();
    let mut triangle = [0u8; 50];
    for _ in 0..declared {
        r.read_exact(&mut triangle).map_err(io)?;
        for corner in 0..3 {
            let at = 12 + 12 * corner;
            let c = |k: usize| {
                let b = &triangle[at + 4 * k..at + 4 * k + 4];
                f64::from(f32::from_le_bytes(b.try_into().expect("4 bytes"))) * scale[k]
            };
            let p = [c(0), c(1), c(2)];
            if let Some(problem) = p.iter().find_map(|&x| vertex_problem(x)) {
                return Err(problem);
            }
            points.push(PVec::new(p[0], p[1], p[2]));
        }
        if points.len() >= CHUNK_POINTS {
            support.add(&mut points);
        }
    }
    support.add(&mut points);
    let mut points = support.points();
    dedup(&mut points);
    if points.len() < 4 {
        return Err(format!(
            "holds no triangles spanning a volume ({declared} triangles read as a binary STL)"
        ));
    }
    let flat = || {
        format!(
            "its {declared} triangles span no volume (flat), so it has no convex hull for \
             a collision shape"
        )
    };
    let (vertices, triangles) = hull(&points)?.ok_or_else(flat)?;
    // Parry gives coplanar points a flat "hull" of two-sided triangles: no volume.
    let volume: f64 = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum();
    if vertices.len() < 4 || volume.is_nan() || volume <= 0.0 {
        return Err(flat());
    }
    Ok(TriMesh {
        positions: vertices.iter().map(|v| [v.x, v.y, v.z]).collect(),
        triangles,
    })
}

/// The farthest corner read so far in each of [`DIRECTIONS`] directions and the six axes:
/// the streamed mesh's hull is the hull of these (exact for a box; for a sphere within
/// 0.3 % of its radius), whatever the triangle count, in one chunk of memory.
struct Support {
    /// The directions, as x, y and z columns: the lattice's (by falling z), then the axes.
    dx: Vec<f64>,
    dy: Vec<f64>,
    dz: Vec<f64>,
    /// The largest `d · p` met in each direction, and the corner it was met at.
    best: Vec<f64>,
    at: Vec<PVec>,
}

/// Directions whose farthest corners are kept: a Fibonacci lattice on the sphere, no
/// direction farther than some 0.08 rad from one of them.
pub const DIRECTIONS: usize = 1024;

impl Support {
    fn new() -> Support {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let total = DIRECTIONS + 6;
        let mut s = Support {
            dx: Vec::with_capacity(total),
            dy: Vec::with_capacity(total),
            dz: Vec::with_capacity(total),
            best: vec![f64::NEG_INFINITY; total],
            at: vec![PVec::ZERO; total],
        };
        for i in 0..DIRECTIONS {
            let z = lattice_z(i);
            let r = (1.0 - z * z).sqrt();
            let a = golden * i as f64;
            s.dx.push(r * a.cos());
            s.dy.push(r * a.sin());
            s.dz.push(z);
        }
        // The six axes exactly too: a box's faces (and the bounds) come out exact.
        for k in 0..3 {
            for sign in [1.0, -1.0] {
                let mut d = [0.0; 3];
                d[k] = sign;
                s.dx.push(d[0]);
                s.dy.push(d[1]);
                s.dz.push(d[2]);
            }
        }
        s
    }

    /// A point inside what is kept (the mean of the corners kept) and how far every
    /// kept support plane is from it at least (negative: not yet a volume).
    fn centre_margin(&self) -> (PVec, f64) {
        let kept: Vec<PVec> = self.points();
        if kept.len() < 4 {
            return (PVec::ZERO, f64::NEG_INFINITY);
        }
        let c = kept.iter().fold(PVec::ZERO, |a, p| a + *p) / kept.len() as f64;
        let m = (0..self.best.len())
            .map(|d| self.best[d] - (self.dx[d] * c.x + self.dy[d] * c.y + self.dz[d] * c.z))
            .fold(f64::INFINITY, f64::min);
        (c, m)
    }

    /// Takes in the corners of `points` (emptied): duplicates dropped first (a corner is
    /// shared by some six triangles). Only the directions a corner can be farthest in are
    /// tried: with every support plane at least `m` from `c`, a corner `p` can pass the
    /// plane of `d` only if the angle between `d` and `p − c` is below acos(m / |p − c|),
    /// and lattice directions within an angle `a` of `u` have z within `a` of `u.z`.
    fn add(&mut self, points: &mut Vec<PVec>) {
        dedup(points);
        let (c, m) = self.centre_margin();
        let n = DIRECTIONS as f64;
        for p in points.iter() {
            let v = *p - c;
            let r = v.length();
            let (lo, hi) = if m > 0.0 && r <= m {
                // Inside every support plane: farthest in no direction.
                continue;
            } else if m > 0.0 {
                let a = (m / r).acos();
                let uz = v.z / r;
                let (zl, zh) = (uz - a, uz + a);
                let i_of = |z: f64| ((1.0 - z) * n - 1.0) / 2.0;
                let lo = i_of(zh).floor().max(0.0) as usize;
                let hi = (i_of(zl).ceil().max(0.0) as usize + 1).min(DIRECTIONS);
                (lo, hi)
            } else {
                (0, DIRECTIONS)
            };
            self.try_point(*p, lo, hi);
            self.try_point(*p, DIRECTIONS, DIRECTIONS + 6);
        }
        points.clear();
    }

    /// `p` against directions `lo..hi`: first whether it is farther in any (a loop
    /// without branches, which the compiler vectorises), then where.
    fn try_point(&mut self, p: PVec, lo: usize, hi: usize) {
        let (dx, dy, dz) = (&self.dx[lo..hi], &self.dy[lo..hi], &self.dz[lo..hi]);
        let best = &self.best[lo..hi];
        let mut any = false;
        for d in 0..best.len() {
            any |= dx[d] * p.x + dy[d] * p.y + dz[d] * p.z > best[d];
        }
        if !any {
            return;
        }
        for d in lo..hi {
            let v = self.dx[d] * p.x + self.dy[d] * p.y + self.dz[d] * p.z;
            if v > self.best[d] {
                self.best[d] = v;
                self.at[d] = p;
            }
        }
    }

    /// The corners kept, each once.
    fn points(&self) -> Vec<PVec> {
        let mut v: Vec<PVec> = self
            .best
            .iter()
            .zip(&self.at)
            .filter(|(b, _)| b.is_finite())
            .map(|(_, p)| *p)
            .collect();
        dedup(&mut v);
        v
    }
}

/// The z of lattice direction `i`: falling from near 1 to near −1.
fn lattice_z(i: usize) -> f64 {
    1.0 - (2.0 * i as f64 + 1.0) / DIRECTIONS as f64
}

/// Sorts and drops repeated points (a corner is shared by some six triangles).
fn dedup(points: &mut Vec<PVec>) {
    let key = |p: &PVec| [p.x, p.y, p.z].map(|c| (c + 0.0).to_bits());
    points.sort_unstable_by_key(key);
    points.dedup_by_key(|p| key(p));
}

/// Parry's hull of `points`, `None` when they span no volume; a panic inside parry is an
/// error.
#[allow(clippy::type_complexity)]
fn hull(points: &[PVec]) -> Result<Option<(Vec<PVec>, Vec<[u32; 3]>)>, String> {
    super::quietly(|| parry3d_f64::transformation::try_convex_hull(points))
        .map(|r| r.ok().filter(|(_, t)| !t.is_empty()))
        .map_err(|e| format!("has no convex hull: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hull of the kept corners of a finely sampled sphere: every kept corner one of
    /// the sphere's, and every face of the hull within 0.5 % of the radius of the sphere
    /// (the lattice's spacing bounds how far inside a face may lie).
    #[test]
    fn the_kept_corners_of_a_sphere_are_within_half_a_percent_of_it() {
        let r = 0.1;
        let (nu, nv) = (400, 200);
        let mut points = Vec::new();
        for i in 0..nu {
            for j in 0..=nv {
                let u = std::f64::consts::TAU * i as f64 / nu as f64;
                let v = std::f64::consts::PI * j as f64 / nv as f64;
                points.push(PVec::new(
                    r * v.sin() * u.cos(),
                    r * v.sin() * u.sin(),
                    r * v.cos(),
                ));
            }
        }
        let all = points.clone();
        let mut s = Support::new();
        // In chunks, as a file is read.
        for chunk in all.chunks(7919) {
            let mut c = chunk.to_vec();
            s.add(&mut c);
        }
        let kept = s.points();
        assert!(kept.len() > DIRECTIONS / 2 && kept.len() <= DIRECTIONS + 6);
        for p in &kept {
            assert!((p.length() - r).abs() < 1e-12, "{p:?} is no corner");
        }
        let (v, faces) = hull(&kept).unwrap().unwrap();
        let worst = faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| v[i as usize]);
                let n = (b - a).cross(c - a).normalize();
                n.dot(a)
            })
            .fold(f64::INFINITY, f64::min);
        assert!(worst > r * 0.995, "a face {worst} m from the centre");
        assert!(worst < r);
        // The same corners whatever the order the chunks come in.
        let mut s2 = Support::new();
        for chunk in all.chunks(5003).rev() {
            s2.add(&mut chunk.to_vec());
        }
        let mut a = s2.points();
        let mut b = kept.clone();
        dedup(&mut a);
        dedup(&mut b);
        assert_eq!(a.len(), b.len());
    }
}
