//! Whole-arm contact against a second geometry library: coal (the collision library in
//! Pinocchio's PyPI package `pin`).
//!
//! What is checked: for every link primitive (sphere, box, capsule, cylinder) against every
//! obstacle shape (plane, sphere, box, capsule, cylinder), at 40 random poses each whose
//! penetration coal puts in [0.1 mm, 2 cm], safetrack's narrow phase
//! ([`sim::collision::pair_points`]) and contact law on the patch
//! ([`sim::collision::patch_normal_force`], zero relative velocity) give
//! - the penetration depth (m) and the unit normal pushing the link out (world frame) that
//!   coal gives on the geometry safetrack collides (`rounded` in the fixture: a box or
//!   cylinder is a core plus a sphere of radius its margin, ≤ 5 mm, except against a plane,
//!   where shapes are whole), and the patch normal force k·depth the law gives from it;
//! - against coal on the true shapes (`exact`): a depth and a force no greater, and short
//!   by no more than what rounding the edges can take away (below).
//!
//! Against what: `tests/fixtures/coal_contacts.json`, numbers coal computed. Regenerate
//! with `python3 tools/oracle/contact_fixtures.py` from the repository root (needs
//! `pip install pin numpy`; `--check` compares instead of writing). Meshes (convex hulls)
//! are not covered.
//!
//! `cargo test -p safetrack-sim --test coal_contact -- --nocapture` prints the largest
//! deviation of each pair.

use std::collections::BTreeMap;

use nalgebra::Vector3;
use parry3d_f64::math::{Pose, Rotation, Vector};
use serde::Deserialize;
use sim::collision::{pair_points, patch_normal_force, Geom, PairPoint, ShapeDesc};
use sim::ContactLaw;

/// Depth against coal on the same geometry (m), where safetrack has a closed form or GJK
/// meets only flat or spherical features (boxes, segments, balls): both libraries are exact
/// there but for iterative convergence (coal was run to 1e-10; parry's GJK stops at a
/// relative 5e-8 of the distance). Worst seen ~3e-11 m (printed table); 1e-7 m is far
/// above that and 1000 times below the smallest depth drawn (0.1 mm).
const DEPTH_TOL: f64 = 1e-7;

/// Angle between the normals there (rad): worst seen ~1e-9 rad; a wrong sign, frame or
/// feature is ≥ 1e-2 rad off.
const NORMAL_TOL: f64 = 1e-6;

/// The same where parry's GJK runs on a cylinder core against a box, segment or cylinder
/// core (the curved rim and side): there safetrack deviates from coal by up to 1.3e-5 m and
/// 5.3e-3 rad on these poses, and it is parry's side that is off: for the capsule–cylinder
/// poses coal agrees to 1e-10 m with a closed-form distance (point to cylinder) minimised
/// along the segment. 5e-5 m is under 1 % of a typical contact depth (k·δ: 0.25 N at
/// 5 kN/m); 1e-2 rad still tells a side from a cap.
const CURVED_DEPTH_TOL: f64 = 5e-5;
const CURVED_NORMAL_TOL: f64 = 1e-2;

/// Rounding a box's corner by a margin m moves its surface in by up to m(√3 − 1) (along the
/// diagonal; m(√2 − 1) at an edge, a cylinder's rim): the most that a link's and an
/// obstacle's rounding together take off the true depth, per metre of summed margin.
const ROUNDING: f64 = 0.732_050_807_568_877_3;

#[derive(Deserialize)]
struct Fixture {
    /// The law's k (N/m) the forces were computed with.
    stiffness: f64,
    pairs: Vec<PairCases>,
}

#[derive(Deserialize)]
struct PairCases {
    link: String,
    obstacle: String,
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    link: ShapeJson,
    obstacle: ShapeJson,
    link_pose: PoseJson,
    obstacle_pose: PoseJson,
    /// Link's and obstacle's rounding margins (m) as the oracle modelled them.
    margins: [f64; 2],
    exact: Measure,
    rounded: Measure,
}

#[derive(Deserialize)]
struct ShapeJson {
    kind: String,
    #[serde(default)]
    radius: f64,
    #[serde(default)]
    length: f64,
    #[serde(default)]
    size: [f64; 3],
}

#[derive(Deserialize)]
struct PoseJson {
    /// World position of the URDF-style shape frame (m).
    translation: [f64; 3],
    /// Its orientation, unit quaternion (x, y, z, w).
    quat_xyzw: [f64; 4],
}

#[derive(Deserialize)]
struct Measure {
    /// Penetration (m), negative when the shapes are apart.
    depth: f64,
    /// Unit normal pushing the link out of the obstacle (world).
    normal: [f64; 3],
    /// Patch normal force at zero relative velocity, k·max(depth, 0) (N).
    force: f64,
}

fn desc(s: &ShapeJson) -> ShapeDesc {
    match s.kind.as_str() {
        "plane" => ShapeDesc::Plane,
        "sphere" => ShapeDesc::Sphere(s.radius),
        "box" => ShapeDesc::Box(s.size),
        "capsule" => ShapeDesc::Capsule(s.radius, s.length),
        "cylinder" => ShapeDesc::Cylinder(s.radius, s.length),
        k => panic!("fixture shape kind {k:?} is not one safetrack has"),
    }
}

fn pose(p: &PoseJson) -> Pose {
    let [x, y, z, w] = p.quat_xyzw;
    let t = p.translation;
    Pose::from_parts(
        Vector::new(t[0], t[1], t[2]),
        Rotation::from_xyzw(x, y, z, w).normalize(),
    )
}

/// Largest deviations of one pair, for the printed table.
#[derive(Default)]
struct Worst {
    depth: f64,
    normal: f64,
    force: f64,
    /// Largest true depth safetrack's rounding took off (m).
    rounding: f64,
    /// Poses where the true shapes overlap but the rounded ones are apart (by coal): no
    /// contact in safetrack, by design.
    missed: usize,
}

/// How far apart (m) safetrack is asked to report points: enough for every pose here, so
/// its signed depth is compared even where its rounded shapes are apart.
const REACH: f64 = 0.02;

/// Safetrack's deepest point of the pair (depth m, signed; normal), reported down to a gap
/// of [`REACH`], and the patch force (N) of the points the simulation uses (those of
/// `pair_points` at prediction 0, as `CollisionWorld::evaluate` asks).
fn safetrack(c: &Case, law: &ContactLaw) -> (Option<PairPoint>, f64) {
    let a = Geom::new(desc(&c.link)).unwrap();
    let b = Geom::new(desc(&c.obstacle)).unwrap();
    let (pa, pb) = (pose(&c.link_pose), pose(&c.obstacle_pose));
    let mut pts = [PairPoint::default(); 4];
    let n = pair_points(&a, &pa, &b, &pb, 0.0, &mut pts);
    let force = patch_normal_force(law, &pts[..n]);
    let n = pair_points(&a, &pa, &b, &pb, REACH, &mut pts);
    let pts = &pts[..n];
    let deepest = pts
        .iter()
        .max_by(|p, q| p.depth.total_cmp(&q.depth))
        .copied();
    // A face's points all carry the plane's normal: one normal for the patch.
    if let Some(d) = deepest {
        for p in pts {
            assert!(
                (p.normal - d.normal).norm() < 1e-12,
                "one patch, two normals"
            );
        }
    }
    (deepest, force)
}

fn angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

#[test]
fn contacts_match_coal() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/coal_contacts.json"
    );
    let text = std::fs::read_to_string(path).expect("fixture readable");
    let fx: Fixture = serde_json::from_str(&text).expect("fixture parses");
    let k = fx.stiffness;
    // Damping and friction on: at zero relative velocity neither may add to the normal force.
    let law = ContactLaw {
        stiffness: k,
        damping: 50.0,
        ramp: 1e-3,
        friction: 0.5,
        slip_velocity: 0.01,
    };
    let mut failures = Vec::new();
    let mut table = BTreeMap::new();
    let mut cases = 0;
    for pair in &fx.pairs {
        let w: &mut Worst = table
            .entry(format!("{} vs {}", pair.link, pair.obstacle))
            .or_default();
        assert!(
            pair.cases.len() >= 40,
            "{} vs {}: too few poses",
            pair.link,
            pair.obstacle
        );
        let kinds = [pair.link.as_str(), pair.obstacle.as_str()];
        let curved =
            kinds.contains(&"cylinder") && !kinds.contains(&"sphere") && !kinds.contains(&"plane");
        let (depth_tol, normal_tol) = if curved {
            (CURVED_DEPTH_TOL, CURVED_NORMAL_TOL)
        } else {
            (DEPTH_TOL, NORMAL_TOL)
        };
        for (i, c) in pair.cases.iter().enumerate() {
            cases += 1;
            let at = format!("{} vs {} #{i}", pair.link, pair.obstacle);
            let (deep, force) = safetrack(c, &law);
            let r = &c.rounded;
            let Some(p) = deep else {
                failures.push(format!(
                    "{at}: no point within {REACH} m, coal: {:.3e} m",
                    r.depth
                ));
                continue;
            };
            // Same geometry: signed depth and normal as coal's, in contact or not.
            let dd = (p.depth - r.depth).abs();
            let da = angle(&p.normal, &Vector3::from(r.normal));
            let df = (force - r.force).abs();
            w.depth = w.depth.max(dd);
            w.normal = w.normal.max(da);
            w.force = w.force.max(df);
            w.missed += usize::from(r.depth < 0.0);
            if dd > depth_tol {
                failures.push(format!("{at}: depth {} m, coal {} m", p.depth, r.depth));
            }
            if da > normal_tol {
                failures.push(format!("{at}: normal {da:.2e} rad off coal's"));
            }
            // The law on the patch: k·δ of coal's depth, none when apart.
            if df > k * depth_tol {
                failures.push(format!("{at}: force {force} N, coal's k·δ {} N", r.force));
            }
            // True shapes: rounding only takes depth off, and at most ROUNDING per margin.
            let e = &c.exact;
            let lost = e.depth - p.depth;
            let most = ROUNDING * (c.margins[0] + c.margins[1]) + depth_tol;
            w.rounding = w.rounding.max(lost);
            if !(-depth_tol..=most).contains(&lost) {
                failures.push(format!("{at}: depth {} m, exact {} m", p.depth, e.depth));
            }
            let lost_f = e.force - force;
            if !(-k * depth_tol..=k * most).contains(&lost_f) {
                failures.push(format!("{at}: force {force} N, exact k·δ {} N", e.force));
            }
        }
    }
    println!(
        "pair                    max |Δdepth| m  max angle rad  max |Δforce| N  rounding m  apart"
    );
    for (name, w) in &table {
        println!(
            "{name:<22}  {:>14.2e}  {:>13.2e}  {:>14.2e}  {:>10.2e}  {:>5}",
            w.depth, w.normal, w.force, w.rounding, w.missed
        );
    }
    assert_eq!(
        table.len(),
        20,
        "every link primitive against every obstacle shape"
    );
    assert!(
        failures.is_empty(),
        "{} of {cases} poses disagree with coal:\n{}",
        failures.len(),
        failures[..failures.len().min(20)].join("\n")
    );
}
