//! Parry's contacts against hand computations, for each pair of shapes the simulator uses.

use nalgebra::Vector3;

use super::shape::{pair_points, parry_pose, Geom, PairPoint, ShapeDesc};

fn pose(rpy: [f64; 3], p: [f64; 3]) -> parry3d_f64::math::Pose {
    parry_pose(&dynamics::spatial::rpy_to_matrix(rpy), &Vector3::from(p))
}

fn points(a: ShapeDesc, pa: [f64; 6], b: ShapeDesc, pb: [f64; 6]) -> Vec<PairPoint> {
    let (ga, gb) = (Geom::new(a).unwrap(), Geom::new(b).unwrap());
    let mut out = [PairPoint::default(); 4];
    let n = pair_points(
        &ga,
        &pose([pa[3], pa[4], pa[5]], [pa[0], pa[1], pa[2]]),
        &gb,
        &pose([pb[3], pb[4], pb[5]], [pb[0], pb[1], pb[2]]),
        0.0,
        &mut out,
    );
    out[..n].to_vec()
}

const FLOOR: [f64; 6] = [0.0; 6];
const HALF_PI: f64 = std::f64::consts::FRAC_PI_2;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() < tol
}

#[test]
fn sphere_on_a_plane_is_radius_minus_height() {
    let p = points(
        ShapeDesc::Sphere(0.05),
        [0.1, 0.2, 0.048, 0.0, 0.0, 0.0],
        ShapeDesc::Plane,
        FLOOR,
    );
    assert_eq!(p.len(), 1);
    assert!(close(p[0].depth, 0.002, 1e-12));
    assert!((p[0].point - Vector3::new(0.1, 0.2, -0.002)).norm() < 1e-12);
    assert!((p[0].normal - Vector3::z()).norm() < 1e-12);
    // Apart: no point at zero prediction.
    let p = points(
        ShapeDesc::Sphere(0.05),
        [0.0, 0.0, 0.06, 0.0, 0.0, 0.0],
        ShapeDesc::Plane,
        FLOOR,
    );
    assert!(p.is_empty());
}

#[test]
fn a_box_face_on_a_plane_gives_its_four_corners() {
    // A 0.2 × 0.1 × 0.04 box, its centre 0.019 m up: 1 mm into the floor at every corner.
    let p = points(
        ShapeDesc::Box([0.2, 0.1, 0.04]),
        [0.0, 0.0, 0.019, 0.0, 0.0, 0.0],
        ShapeDesc::Plane,
        FLOOR,
    );
    assert_eq!(p.len(), 4);
    for c in &p {
        assert!(close(c.depth, 0.001, 1e-12), "{c:?}");
        assert!(close(c.point.x.abs(), 0.1, 1e-12) && close(c.point.y.abs(), 0.05, 1e-12));
    }
    // Tilted about y by a small angle: the corners at +x rise by 0.2 sin θ.
    let th = 0.004_f64;
    let p = points(
        ShapeDesc::Box([0.2, 0.1, 0.04]),
        [0.0, 0.0, 0.019, 0.0, th, 0.0],
        ShapeDesc::Plane,
        FLOOR,
    );
    let r = dynamics::spatial::rpy_to_matrix([0.0, th, 0.0]);
    for c in &p {
        // Hand computation: a corner's height is the rotated corner's z plus 0.019.
        let corner = r.transpose() * (c.point - Vector3::new(0.0, 0.0, 0.019));
        let z = (r * corner).z + 0.019;
        assert!(close(c.depth, -z, 1e-9), "{c:?} vs {z}");
    }
    assert!(p.iter().any(|c| c.depth > 0.0));
}

#[test]
fn a_cylinder_lying_on_a_plane_touches_along_a_segment() {
    // URDF cylinder (axis z) turned to lie along x, radius 0.05, centre 0.049 up.
    let p = points(
        ShapeDesc::Cylinder(0.05, 0.3),
        [0.0, 0.0, 0.049, 0.0, HALF_PI, 0.0],
        ShapeDesc::Plane,
        FLOOR,
    );
    assert_eq!(p.len(), 2, "{p:?}");
    for c in &p {
        assert!(close(c.depth, 0.001, 1e-9), "{c:?}");
        assert!(close(c.point.x.abs(), 0.15, 1e-9));
    }
    // Standing on its cap: the cap's four-point approximation, all 1 mm deep.
    let p = points(
        ShapeDesc::Cylinder(0.05, 0.3),
        [0.0, 0.0, 0.149, 0.0, 0.0, 0.0],
        ShapeDesc::Plane,
        FLOOR,
    );
    assert_eq!(p.len(), 4);
    assert!(p.iter().all(|c| close(c.depth, 0.001, 1e-9)));
}

#[test]
fn a_capsule_on_a_plane_touches_at_both_cap_centres() {
    let p = points(
        ShapeDesc::Capsule(0.04, 0.3),
        [0.0, 0.0, 0.038, HALF_PI, 0.0, 0.0],
        ShapeDesc::Plane,
        FLOOR,
    );
    assert_eq!(p.len(), 2);
    for c in &p {
        assert!(close(c.depth, 0.002, 1e-12));
        assert!(close(c.point.y.abs(), 0.15, 1e-9) && close(c.point.z, -0.002, 1e-12));
    }
}

#[test]
fn a_plane_given_a_normal_faces_that_way() {
    // A wall at x = 0.75 facing −x, as the seed's: z of the plane frame along −x.
    let wall = pose([0.0, -HALF_PI, 0.0], [0.75, 0.0, 0.0]);
    let g = Geom::new(ShapeDesc::Sphere(0.03)).unwrap();
    let plane = Geom::new(ShapeDesc::Plane).unwrap();
    let mut out = [PairPoint::default(); 4];
    let n = pair_points(
        &g,
        &pose([0.0; 3], [0.73, 0.1, 0.3]),
        &plane,
        &wall,
        0.0,
        &mut out,
    );
    assert_eq!(n, 1);
    assert!(close(out[0].depth, 0.01, 1e-12));
    assert!((out[0].normal - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);
}

#[test]
fn crossing_capsules_and_cylinders_are_radius_sums_minus_axis_distance() {
    // A capsule along y at z = 0 against a link cylinder along x at z = 0.07: axes 0.07
    // apart, radii 0.04 + 0.05 = 0.09, so 0.02 deep, the normal along +z on the cylinder.
    let p = points(
        ShapeDesc::Cylinder(0.05, 0.4),
        [0.0, 0.0, 0.07, 0.0, HALF_PI, 0.0],
        ShapeDesc::Capsule(0.04, 0.3),
        [0.0, 0.0, 0.0, HALF_PI, 0.0, 0.0],
    );
    assert_eq!(p.len(), 1);
    assert!(close(p[0].depth, 0.02, 1e-6), "{:?}", p[0]);
    assert!((p[0].normal - Vector3::z()).norm() < 1e-6);
    // Its point is on the cylinder's surface, under the axis crossing.
    assert!(
        (p[0].point - Vector3::new(0.0, 0.0, 0.02)).norm() < 1e-6,
        "{:?}",
        p[0]
    );
    // Capsule against capsule, parallel, 0.07 apart.
    let p = points(
        ShapeDesc::Capsule(0.05, 0.2),
        [0.0, 0.07, 0.0, 0.0, 0.0, 0.0],
        ShapeDesc::Capsule(0.04, 0.2),
        [0.0; 6],
    );
    assert!(close(p[0].depth, 0.02, 1e-9));
    assert!((p[0].normal - Vector3::y()).norm() < 1e-9);
}

#[test]
fn spheres_against_boxes_capsules_and_spheres() {
    // A sphere of radius 0.06 centred at x = 0.095, the box's face at x = 0.05: 0.015 deep.
    let p = points(
        ShapeDesc::Sphere(0.06),
        [0.095, 0.0, 0.0, 0.0, 0.0, 0.0],
        ShapeDesc::Box([0.1, 0.1, 0.1]),
        [0.0; 6],
    );
    assert!(close(p[0].depth, 0.015, 1e-9), "{:?}", p[0]);
    assert!((p[0].normal - Vector3::x()).norm() < 1e-9);
    let p = points(
        ShapeDesc::Sphere(0.05),
        [0.0, 0.0, 0.08, 0.0, 0.0, 0.0],
        ShapeDesc::Sphere(0.04),
        [0.0; 6],
    );
    assert!(close(p[0].depth, 0.01, 1e-12));
    // A sphere against the side of a capsule along z: the distance to its axis counts.
    let p = points(
        ShapeDesc::Sphere(0.05),
        [0.08, 0.0, 0.1, 0.0, 0.0, 0.0],
        ShapeDesc::Capsule(0.04, 0.3),
        [0.0; 6],
    );
    assert!(close(p[0].depth, 0.01, 1e-9));
    // A link box face against a capsule obstacle along y whose surface is at x = 0.045.
    let p = points(
        ShapeDesc::Box([0.1, 0.1, 0.1]),
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ShapeDesc::Capsule(0.02, 0.5),
        [0.065, 0.0, 0.0, HALF_PI, 0.0, 0.0],
    );
    assert!(close(p[0].depth, 0.005, 1e-6), "{:?}", p[0]);
    assert!((p[0].normal + Vector3::x()).norm() < 1e-6);
}

#[test]
fn a_convex_hull_of_a_cube_acts_as_the_box() {
    let mut corners = Vec::new();
    for &x in &[-0.05, 0.05] {
        for &y in &[-0.05, 0.05] {
            for &z in &[-0.05, 0.05] {
                corners.push(Vector3::new(x, y, z));
            }
        }
    }
    let p = points(
        ShapeDesc::Hull(corners.clone()),
        [0.0, 0.0, 0.048, 0.0, 0.0, 0.0],
        ShapeDesc::Plane,
        FLOOR,
    );
    assert!(!p.is_empty());
    assert!(p.iter().all(|c| close(c.depth, 0.002, 1e-9)));
    let flat = vec![Vector3::zeros(), Vector3::x(), Vector3::y()];
    assert!(Geom::new(ShapeDesc::Hull(flat)).is_err());
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config::with_cases(3000))]
    /// The capsule-cylinder closed form agrees with parry's GJK/EPA on the whole shapes
    /// wherever it answers, in both orders (it answers about a third of these random poses:
    /// the rest overlap the core or are nearest a cap, and go to GJK).
    #[test]
    fn capsule_cylinder_side_closed_form_is_parrys_contact(
        rc in 0.03..0.08f64, lc in 0.1..0.4f64, rk in 0.02..0.06f64, lk in 0.1..0.4f64,
        x in -0.15..0.15f64, y in -0.15..0.15f64, z in -0.25..0.25f64,
        r in -3.2..3.2f64, p in -1.6..1.6f64, w in -3.2..3.2f64,
    ) {
        use parry3d_f64::shape::{Capsule, Cylinder};
        let cyl = Geom::new(ShapeDesc::Cylinder(rc, lc)).unwrap();
        let cap = Geom::new(ShapeDesc::Capsule(rk, lk)).unwrap();
        let pc = pose([0.3, -0.2, 0.1], [0.1, 0.2, 0.3]);
        let pk = pose([r, p, w], [0.1 + x, 0.2 + y, 0.3 + z]);
        let (wc, wk) = (cyl.parry_pose(&pc), cap.parry_pose(&pk));
        let Some(_) = super::shape::segment_cylinder_side(&cyl, &wc, &cap, &wk) else {
            return Ok(());
        };
        // Parry on the full shapes (URDF axes fixed up as the Geom does).
        let full_cyl = Cylinder::new(0.5 * lc, rc);
        let half = parry3d_f64::math::Vector::new(0.0, 0.0, 0.5 * lk);
        let full_cap = Capsule::new(-half, half, rk);
        let reference = parry3d_f64::query::contact(&wc, &full_cyl, &wk, &full_cap, 1.0)
            .unwrap()
            .expect("within a metre");
        for (first, (ga, pa, gb, pb)) in [(&cyl, &pc, &cap, &pk), (&cap, &pk, &cyl, &pc)]
            .into_iter()
            .enumerate()
        {
            let mut out = [PairPoint::default(); 4];
            let n = pair_points(ga, pa, gb, pb, 1.0, &mut out);
            proptest::prop_assert_eq!(n, 1);
            let c = out[0];
            proptest::prop_assert!((c.depth + reference.dist).abs() < 1e-6,
                "depth {} against parry's {}", c.depth, -reference.dist);
            // GJK's normal on a curved side is good to about the square root of its
            // distance tolerance; the closed form is exact: check it against parry loosely
            // and against the optimality conditions tightly.
            let n_ref = super::shape::from_p(if first == 0 {
                -reference.normal1
            } else {
                -reference.normal2
            });
            proptest::prop_assert!((c.normal - n_ref).norm() < 1e-3,
                "normal {:?} against parry's {:?} at distance {}", c.normal, n_ref, reference.dist);
            let axis = super::shape::from_p(wc.rotation * parry3d_f64::math::Vector::Y);
            let centre = super::shape::from_p(wc.translation);
            proptest::prop_assert!(c.normal.dot(&axis).abs() < 1e-9, "radial to the cylinder");
            // The cylinder's own point (first order) or the capsule's, on its surface.
            let on_cyl = if first == 0 { c.point } else { c.point + c.normal * c.depth };
            let rel = on_cyl - centre;
            let radial = (rel - axis * rel.dot(&axis)).norm();
            proptest::prop_assert!((radial - rc).abs() < 1e-9, "on the side: {radial} vs {rc}");
        }
    }
}
