//! Collision shapes on parry3d (f64), and the contact points of one pair of them.
//!
//! Every shape is kept twice: whole, for planes (whose contact is the support feature of
//! the other shape), bounding boxes and drawing; and as a *core* with a *margin*, so that
//! two convex shapes a few millimetres into each other are still apart at their cores and
//! GJK alone gives the depth (margin sum minus core distance), without EPA's allocations.
//! A sphere's core is itself (ball pairs have their own closed forms); a capsule's is its
//! segment with the radius as margin; a box or a cylinder is shrunk by a margin of at most
//! 5 mm, which rounds its edges by that much; a convex mesh has no margin.

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::math::{Mat3, Pose as PPose, Rotation, Vector as PVec};
use parry3d_f64::query;
use parry3d_f64::query::details::{
    contact_ball_ball, contact_ball_convex_polyhedron, contact_convex_polyhedron_ball,
    contact_support_map_support_map_with_params,
};
use parry3d_f64::query::gjk::{GJKResult, VoronoiSimplex};
use parry3d_f64::shape::{
    Ball, Capsule, ConvexPolyhedron, Cuboid, Cylinder, HalfSpace, PolygonalFeature, Segment,
    SharedShape,
};

/// Largest margin a box or a cylinder is shrunk by (m).
const MAX_MARGIN: f64 = 0.005;

/// What a shape is, in SI units, axes along local z as URDF's.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeDesc {
    /// The half-space z ≤ 0 of its frame: the normal is local +z.
    Plane,
    /// Full edge lengths (m).
    Box([f64; 3]),
    Sphere(f64),
    /// Radius, length of the axis between the cap centres (m).
    Capsule(f64, f64),
    /// Radius, length (m).
    Cylinder(f64, f64),
    /// Hull vertices (m, shape frame).
    Hull(Vec<Vector3<f64>>),
}

/// A shape ready for queries.
#[derive(Clone)]
pub struct Geom {
    pub desc: ShapeDesc,
    pub(crate) full: SharedShape,
    pub(crate) core: SharedShape,
    pub(crate) margin: f64,
    /// A URDF-style shape (axis z) mapped to parry's (axis y): this rotation, applied in
    /// the shape frame before parry's.
    pub(crate) axis_fix: Rotation,
    pub(crate) plane: bool,
    /// Radius of a sphere about the shape frame's origin that holds the shape (m): the
    /// broad phase (infinite for a plane).
    pub(crate) bound: f64,
}

impl std::fmt::Debug for Geom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Geom({:?}, margin {})", self.desc, self.margin)
    }
}

impl Geom {
    pub fn new(desc: ShapeDesc) -> Result<Geom, String> {
        let none = Rotation::IDENTITY;
        // Parry's cylinders lie along y; URDF's along z: a quarter turn about x takes y to z.
        let y_to_z = Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2);
        let (full, core, margin, axis_fix, plane) = match &desc {
            ShapeDesc::Plane => {
                let h = SharedShape::new(HalfSpace::new(PVec::Z));
                (h.clone(), h, 0.0, none, true)
            }
            ShapeDesc::Sphere(r) => {
                let b = SharedShape::new(Ball::new(*r));
                (b.clone(), b, 0.0, none, false)
            }
            ShapeDesc::Box(size) => {
                let h = PVec::new(size[0], size[1], size[2]) * 0.5;
                let m = (0.25 * h.min_element()).min(MAX_MARGIN);
                (
                    SharedShape::new(Cuboid::new(h)),
                    SharedShape::new(Cuboid::new(h - PVec::splat(m))),
                    m,
                    none,
                    false,
                )
            }
            ShapeDesc::Capsule(r, len) => {
                let a = PVec::new(0.0, 0.0, -0.5 * len);
                let b = PVec::new(0.0, 0.0, 0.5 * len);
                (
                    SharedShape::new(Capsule::new(a, b, *r)),
                    SharedShape::new(Segment::new(a, b)),
                    *r,
                    none,
                    false,
                )
            }
            ShapeDesc::Cylinder(r, len) => {
                let hh = 0.5 * len;
                let m = (0.25 * hh.min(*r)).min(MAX_MARGIN);
                (
                    SharedShape::new(Cylinder::new(hh, *r)),
                    SharedShape::new(Cylinder::new(hh - m, r - m)),
                    m,
                    y_to_z,
                    false,
                )
            }
            ShapeDesc::Hull(points) => {
                if !spans_volume(points) {
                    return Err(
                        "its points span no volume (flat or too few), so it has no convex hull"
                            .into(),
                    );
                }
                let pts: Vec<PVec> = points.iter().map(to_p).collect();
                let hull = ConvexPolyhedron::from_convex_hull(&pts).ok_or(
                    "its points span no volume (flat or too few), so it has no convex hull",
                )?;
                let s = SharedShape::new(hull);
                (s.clone(), s, 0.0, none, false)
            }
        };
        let bound = match &desc {
            ShapeDesc::Plane => f64::INFINITY,
            ShapeDesc::Sphere(r) => *r,
            ShapeDesc::Box(s) => 0.5 * Vector3::from(*s).norm(),
            ShapeDesc::Capsule(r, len) => r + 0.5 * len,
            ShapeDesc::Cylinder(r, len) => r.hypot(0.5 * len),
            ShapeDesc::Hull(p) => p.iter().map(|v| v.norm()).fold(0.0, f64::max),
        };
        Ok(Geom {
            bound,
            desc,
            full,
            core,
            margin,
            axis_fix,
            plane,
        })
    }

    /// Reads a mesh file (STL, OBJ or COLLADA: [`crate::mesh_file`]), scaled, for a hull
    /// of its corners. The error says what is wrong with the file.
    pub fn mesh_hull(path: &Path, scale: [f64; 3]) -> Result<ShapeDesc, String> {
        let mesh = crate::mesh_file::read_mesh(path, scale)?;
        Ok(ShapeDesc::Hull(
            mesh.positions.iter().map(|&p| Vector3::from(p)).collect(),
        ))
    }

    /// The surface of a convex hull as triangles (vertices in the shape frame, m), for
    /// viewers: what the collision actually uses, not the mesh it was read from. `None`
    /// when the points span no volume.
    pub fn hull_triangles(points: &[Vector3<f64>]) -> Option<HullSurface> {
        let pts: Vec<PVec> = points.iter().map(to_p).collect();
        let (v, i) = parry3d_f64::transformation::try_convex_hull(&pts).ok()?;
        (!i.is_empty()).then(|| (v.into_iter().map(from_p).collect(), i))
    }

    /// Parry's pose of the shape whose URDF-style frame is at `pose`.
    pub(crate) fn parry_pose(&self, pose: &PPose) -> PPose {
        PPose::from_parts(pose.translation, pose.rotation * self.axis_fix)
    }
}

/// A hull's vertices (m) and its triangles (indices into them, counter-clockwise seen
/// from outside).
pub type HullSurface = (Vec<Vector3<f64>>, Vec<[u32; 3]>);

/// One contact point of a pair, world frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairPoint {
    /// On the surface of the first shape (m).
    pub point: Vector3<f64>,
    /// Unit normal pushing the first shape out of the second.
    pub normal: Vector3<f64>,
    /// Penetration (m); negative is the gap.
    pub depth: f64,
}

/// The contact points between `a` at `pa` and `b` at `pb` (parry poses of the shapes'
/// URDF-style frames), down to a gap of `prediction` (m); at most four, written to `out`,
/// their number returned. `a` is never a plane. A plane `b` gives the points of `a`'s
/// support feature (a face of a box: its four corners; a cylinder's side: a segment); any
/// other pair its one deepest point. Allocation-free but where both shapes are convex
/// meshes deeper into each other than their margins (EPA then allocates).
pub fn pair_points(
    a: &Geom,
    pa: &PPose,
    b: &Geom,
    pb: &PPose,
    prediction: f64,
    out: &mut [PairPoint; 4],
) -> usize {
    pair_points_warm(a, pa, b, pb, prediction, out, &mut None)
}

/// [`pair_points`], with GJK started along `warm` (the pair's separating axis at the last
/// call, in `a`'s shape frame) and `warm` updated: a pair that moved little since converges
/// in a step or two instead of searching from the centre line.
pub(crate) fn pair_points_warm(
    a: &Geom,
    pa: &PPose,
    b: &Geom,
    pb: &PPose,
    prediction: f64,
    out: &mut [PairPoint; 4],
    warm: &mut Option<PVec>,
) -> usize {
    let pa = a.parry_pose(pa);
    let pb = b.parry_pose(pb);
    if b.plane {
        let n = pb.rotation * PVec::Z;
        let p0 = pb.translation;
        if let ShapeDesc::Sphere(r) = a.desc {
            let c = pa.translation;
            let depth = r - n.dot(c - p0);
            if -depth > prediction {
                return 0;
            }
            out[0] = PairPoint {
                point: from_p(c - n * r),
                normal: from_p(n),
                depth,
            };
            return 1;
        }
        let Some((pfm, border)) = a.full.as_polygonal_feature_map() else {
            return 0;
        };
        let mut feature = PolygonalFeature::default();
        pfm.local_support_feature(pa.rotation.inverse() * -n, &mut feature);
        let mut k = 0;
        for v in &feature.vertices[..feature.num_vertices.min(4)] {
            let w = pa * *v;
            let depth = border - n.dot(w - p0);
            if -depth <= prediction {
                out[k] = PairPoint {
                    point: from_p(w - n * border),
                    normal: from_p(n),
                    depth,
                };
                k += 1;
            }
        }
        return k;
    }
    let margins = a.margin + b.margin;
    // A ball on either side (a sphere link, or a sphere obstacle: a body region): what
    // parry's dispatcher runs for the pair, called directly, without its other shape tests
    // and without posing the second shape's point and normal, which are not used.
    let reach = prediction + margins;
    let ball = match (a.core.as_ball(), b.core.as_ball()) {
        (Some(b1), Some(b2)) => Some(contact_ball_ball(&pa.inv_mul(&pb), b1, b2, reach)),
        (Some(b1), None) if b.core.is_convex() => Some(contact_ball_convex_polyhedron(
            &pa.inv_mul(&pb),
            b1,
            &*b.core,
            reach,
        )),
        (None, Some(b2)) if a.core.is_convex() => Some(contact_convex_polyhedron_ball(
            &pa.inv_mul(&pb),
            &*a.core,
            b2,
            reach,
        )),
        _ => None,
    };
    if let Some(c) = ball {
        let Some(c) = c else {
            return 0;
        };
        let (point1, normal1) = (pa * c.point1, pa.rotation * c.normal1);
        out[0] = PairPoint {
            point: from_p(point1 + normal1 * a.margin),
            normal: from_p(-normal1),
            depth: margins - c.dist,
        };
        return 1;
    }
    // A capsule against a cylinder (a person's limb against a link) nearest along the
    // cylinder's side: closed form, exact.
    if let Some((p1, p2)) = segment_cylinder_side(a, &pa, b, &pb) {
        let d = p2 - p1;
        let dist = d.length();
        if dist > prediction + margins {
            return 0;
        }
        let normal1 = d / dist;
        out[0] = PairPoint {
            point: from_p(p1 + normal1 * a.margin),
            normal: from_p(-normal1),
            depth: margins - dist,
        };
        return 1;
    }
    // Two support maps, neither a ball (balls have their closed forms below): GJK on the
    // cores, as parry's dispatcher would run it, but from the remembered axis.
    if let (Some(ga), Some(gb), None, None) = (
        a.core.as_support_map(),
        b.core.as_support_map(),
        a.core.as_ball(),
        b.core.as_ball(),
    ) {
        let pos12 = pa.inv_mul(&pb);
        let mut simplex = VoronoiSimplex::new();
        return match contact_support_map_support_map_with_params(
            &pos12,
            ga,
            gb,
            reach,
            &mut simplex,
            *warm,
        ) {
            GJKResult::ClosestPoints(p1, p2, n1) => {
                *warm = Some(n1);
                let dist = (p2 - p1).dot(n1);
                if dist > reach {
                    return 0;
                }
                let (point1, normal1) = (pa * p1, pa.rotation * n1);
                out[0] = PairPoint {
                    point: from_p(point1 + normal1 * a.margin),
                    normal: from_p(-normal1),
                    depth: margins - dist,
                };
                1
            }
            GJKResult::NoIntersection(axis) => {
                *warm = Some(axis);
                0
            }
            _ => {
                *warm = None;
                0
            }
        };
    }
    match query::contact(&pa, &*a.core, &pb, &*b.core, reach) {
        Ok(Some(c)) => {
            out[0] = PairPoint {
                point: from_p(c.point1 + c.normal1 * a.margin),
                normal: from_p(-c.normal1),
                depth: margins - c.dist,
            };
            1
        }
        _ => 0,
    }
}

/// Closest points (on `a`'s core, on `b`'s core; world, m) of a segment core (a capsule)
/// and a cylinder core, in either order, when the cylinder's side is nearest: then the
/// distance from any point of the segment to the cylinder is its distance to the axis less
/// the radius, so the pair nearest to the axis segment is the answer. `None` for any other
/// pair of shapes, when the axis point is at an end (a cap or its rim may be nearer), and
/// when the segment reaches into the core (GJK and EPA decide those).
pub(crate) fn segment_cylinder_side(
    a: &Geom,
    pa: &PPose,
    b: &Geom,
    pb: &PPose,
) -> Option<(PVec, PVec)> {
    let (seg, ps, cyl, pc, seg_first) = match (a.core.as_segment(), b.core.as_cylinder()) {
        (Some(s), Some(c)) => (s, pa, c, pb, true),
        _ => match (a.core.as_cylinder(), b.core.as_segment()) {
            (Some(c), Some(s)) => (s, pb, c, pa, false),
            _ => return None,
        },
    };
    let (s0, s1) = (*ps * seg.a, *ps * seg.b);
    // Parry's cylinders lie along their local y.
    let axis = pc.rotation * PVec::Y;
    let (c0, c1) = (
        pc.translation - axis * cyl.half_height,
        pc.translation + axis * cyl.half_height,
    );
    let (on_seg, on_axis, t) = closest_on_segments(s0, s1, c0, c1);
    // Strictly between the caps (by 1 nm) and outside the core.
    let edge = 1e-9 / (2.0 * cyl.half_height).max(1e-9);
    if t <= edge || t >= 1.0 - edge {
        return None;
    }
    let radial = on_seg - on_axis;
    let rho = radial.length();
    if rho <= cyl.radius + 1e-9 {
        return None;
    }
    let on_cyl = on_axis + radial * (cyl.radius / rho);
    Some(if seg_first {
        (on_seg, on_cyl)
    } else {
        (on_cyl, on_seg)
    })
}

/// Closest points of segments p0 p1 and q0 q1 (the second's parameter t in [0, 1] too).
fn closest_on_segments(p0: PVec, p1: PVec, q0: PVec, q1: PVec) -> (PVec, PVec, f64) {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.dot(d1), d2.dot(d2), d2.dot(r));
    let (s, t) = if a <= 1e-18 {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        let b = d1.dot(d2);
        let denom = a * e - b * b;
        let mut s = if denom > 1e-18 * a * e {
            ((b * f - c * e) / denom).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut t = (b * s + f) / e;
        if t < 0.0 {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else if t > 1.0 {
            t = 1.0;
            s = ((b - c) / a).clamp(0.0, 1.0);
        }
        (s, t)
    };
    (p0 + d1 * s, q0 + d2 * t, t)
}

/// Whether the points are not all on one plane (to 1 µm): a hull needs a volume.
fn spans_volume(points: &[Vector3<f64>]) -> bool {
    let Some(a) = points.first() else {
        return false;
    };
    let far = |from: &dyn Fn(&Vector3<f64>) -> f64| {
        points
            .iter()
            .max_by(|p, q| from(p).total_cmp(&from(q)))
            .copied()
            .unwrap_or(*a)
    };
    let b = far(&|p| (p - a).norm());
    let ab = (b - a).normalize();
    let c = far(&|p| (p - a).cross(&ab).norm());
    let n = (b - a).cross(&(c - a));
    if n.norm() < 1e-12 {
        return false;
    }
    let n = n.normalize();
    points.iter().any(|p| n.dot(&(p - a)).abs() > 1e-6)
}

pub(crate) fn to_p(v: &Vector3<f64>) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

pub(crate) fn from_p(v: PVec) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// A parry pose from a rotation matrix and a translation (m).
pub(crate) fn parry_pose(rotation: &Matrix3<f64>, translation: &Vector3<f64>) -> PPose {
    let m = Mat3::from_cols(
        to_p(&rotation.column(0).into_owned()),
        to_p(&rotation.column(1).into_owned()),
        to_p(&rotation.column(2).into_owned()),
    );
    PPose::from_parts(to_p(translation), Rotation::from_mat3(&m).normalize())
}
