//! `builtin:sawyer` (the project's own description, models/sawyer.urdf) against Rethink
//! Robotics' published Sawyer (`../shared/models/sawyer/sawyer.urdf`): with `head` removed
//! from both, the same joints, limits and frames, and the same dynamics to 1e-12 over random
//! states.

use dynamics::*;
use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const REFERENCE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/models/sawyer/sawyer.urdf"
);

const ARM: [&str; 7] = [
    "right_j0", "right_j1", "right_j2", "right_j3", "right_j4", "right_j5", "right_j6",
];

const HEAD_SUBTREE: [&str; 3] = ["head", "screen", "head_camera"];

const TOL: f64 = 1e-12;

/// Helper links whose products of inertia moved to the link they are fixed to, so that
/// their inertia is a rigid body's (models/sawyer.urdf says how).
const MOVED_PRODUCTS: [(&str, &str); 4] = [
    ("right_hand", "right_l6"),
    ("right_l1_2", "right_l1"),
    ("right_l2_2", "right_l2"),
    ("right_l4_2", "right_l4"),
];

fn load(spec: &str, remove_head: bool) -> Model {
    let mut model = Model::load(spec).unwrap_or_else(|e| panic!("loading {spec}: {e}"));
    if remove_head {
        model.remove_body("head").unwrap();
    }
    model.set_gravity(Vector3::new(0.0, 0.0, -9.80665));
    model
}

fn pair() -> (Model, Model) {
    (load("builtin:sawyer", true), load(REFERENCE, true))
}

/// |a - b| within TOL, relative to the magnitude once it exceeds 1.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= TOL * a.abs().max(b.abs()).max(1.0)
}

fn assert_vec(what: &str, a: &DVector<f64>, b: &DVector<f64>) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for i in 0..a.len() {
        assert!(
            close(a[i], b[i]),
            "{what}[{i}]: builtin {} vs reference {} (diff {:e})",
            a[i],
            b[i],
            a[i] - b[i]
        );
    }
}

fn assert_mat<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    what: &str,
    a: &nalgebra::Matrix<f64, R, C, S>,
    b: &nalgebra::Matrix<f64, R, C, S>,
) {
    assert_eq!(a.shape(), b.shape(), "{what}: shapes");
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            assert!(
                close(a[(i, j)], b[(i, j)]),
                "{what}[{i},{j}]: builtin {} vs reference {} (diff {:e})",
                a[(i, j)],
                b[(i, j)],
                a[(i, j)] - b[(i, j)]
            );
        }
    }
}

fn random_state(model: &Model, rng: &mut StdRng) -> [Vec<f64>; 4] {
    let q = model
        .joints()
        .map(|j| rng.random_range(j.lower.max(-3.2)..j.upper.min(3.2)))
        .collect();
    let mut vector =
        |s: f64| -> Vec<f64> { (0..model.dof()).map(|_| rng.random_range(-s..s)).collect() };
    let v = vector(2.0);
    let a = vector(4.0);
    let tau = vector(20.0);
    [q, v, a, tau]
}

#[test]
fn removing_the_head_leaves_the_seven_arm_joints() {
    for spec in ["builtin:sawyer", REFERENCE] {
        let full = load(spec, false);
        assert_eq!(full.dof(), 8, "{spec}: right_j0..right_j6 and head_pan");
        for name in HEAD_SUBTREE {
            assert!(full.frame_id(name).is_some(), "{spec}: frame {name}");
        }
        let arm = load(spec, true);
        assert_eq!(arm.joint_names(), ARM, "{spec}");
        for name in HEAD_SUBTREE {
            assert!(arm.frame_id(name).is_none(), "{spec}: {name} removed");
        }
    }
}

#[test]
fn joints_links_and_frames_match_the_reference() {
    for remove_head in [false, true] {
        let ours = load("builtin:sawyer", remove_head);
        let theirs = load(REFERENCE, remove_head);
        assert_eq!(ours.joint_names(), theirs.joint_names());
        assert_eq!(ours.all_joints().len(), theirs.all_joints().len());
        for (a, b) in ours.all_joints().iter().zip(theirs.all_joints()) {
            assert_eq!(a.name, b.name, "joint order");
            assert_eq!(a.kind, b.kind, "joint {}", a.name);
            assert_eq!(a.parent_link, b.parent_link, "joint {}", a.name);
            assert_eq!(a.child_link, b.child_link, "joint {}", a.name);
            assert_eq!(a.origin, b.origin, "joint {} origin", a.name);
            if a.kind.is_moving() {
                assert_eq!(a.axis, b.axis, "joint {} axis", a.name);
                assert_eq!(
                    (a.lower, a.upper, a.velocity, a.effort),
                    (b.lower, b.upper, b.velocity, b.effort),
                    "joint {} limits",
                    a.name
                );
                assert_eq!((a.damping, a.friction), (b.damping, b.friction));
            }
        }
        assert_eq!(ours.links().len(), theirs.links().len());
        for (a, b) in ours.links().iter().zip(theirs.links()) {
            assert_eq!(a.name, b.name, "link order");
            if MOVED_PRODUCTS
                .iter()
                .any(|(h, p)| a.name == *h || a.name == *p)
            {
                // Products of inertia moved from a helper link to its parent (see
                // models/sawyer.urdf): same mass and centre of mass, tensor 1e-8 off.
                let (x, y) = (a.inertial.unwrap(), b.inertial.unwrap());
                assert_eq!((x.mass, x.origin), (y.mass, y.origin), "link {}", a.name);
                assert!(
                    (x.inertia - y.inertia).amax() <= 1.0001e-8,
                    "link {}",
                    a.name
                );
            } else {
                assert_eq!(a.inertial, b.inertial, "link {} inertial", a.name);
            }
        }
        let names =
            |m: &Model| -> Vec<String> { m.frames().iter().map(|f| f.name.clone()).collect() };
        assert_eq!(names(&ours), names(&theirs));
        for (a, b) in ours.frames().iter().zip(theirs.frames()) {
            assert_eq!(a.body, b.body, "frame {} body", a.name);
            assert_eq!(a.placement, b.placement, "frame {} placement", a.name);
        }
        for i in 0..ours.dof() {
            let (a, b) = (ours.body_inertia(i), theirs.body_inertia(i));
            assert!(close(a.mass, b.mass), "mass of body {i}");
            assert_mat(&format!("body {i} first moment"), &a.h, &b.h);
            assert_mat(&format!("body {i} rotational inertia"), &a.i_o, &b.i_o);
        }
    }
}

#[test]
fn helper_links_have_tiny_valid_inertias() {
    let ours = load("builtin:sawyer", false);
    assert!(ours.warnings.is_empty(), "{:?}", ours.warnings);
    for (name, _) in MOVED_PRODUCTS {
        let link = ours.links().iter().find(|l| l.name == name).unwrap();
        let inertial = link.inertial.expect("helper links have an inertial");
        assert_eq!(inertial.mass, 1e-8, "{name}");
        assert_eq!(
            inertial.inertia,
            nalgebra::Matrix3::from_diagonal_element(1e-8),
            "{name}: principal moments 1e-8 kg·m²"
        );
    }
}

#[test]
fn builtin_geometry_is_primitive_and_coloured() {
    let ours = load("builtin:sawyer", false);
    assert!(!ours.visuals().is_empty());
    for g in ours.visuals() {
        let frame = &ours.frames()[g.frame].name;
        assert!(
            !matches!(g.shape, Shape::Mesh { .. }),
            "visual of {frame} is a mesh; builtin:sawyer uses primitive shapes"
        );
        assert!(g.rgba.is_some(), "visual of {frame} has a colour");
    }
    for g in ours.collisions() {
        assert!(!matches!(g.shape, Shape::Mesh { .. }));
    }
    // Every arm link is drawn, and each has red on it.
    for name in [
        "right_l0", "right_l1", "right_l2", "right_l3", "right_l4", "right_l5",
    ] {
        let f = ours.frame_id(name).unwrap();
        let colours: Vec<[f64; 4]> = ours
            .visuals()
            .iter()
            .filter(|g| g.frame == f)
            .filter_map(|g| g.rgba)
            .collect();
        assert!(
            colours
                .iter()
                .any(|c| c[0] > 0.5 && c[1] < 0.2 && c[2] < 0.2),
            "{name} has a red part: {colours:?}"
        );
    }
    // The reference is drawn with meshes: the two descriptions are not the same file.
    let theirs = load(REFERENCE, false);
    assert!(theirs
        .visuals()
        .iter()
        .any(|g| matches!(g.shape, Shape::Mesh { .. })));
}

#[test]
fn dynamics_and_frames_match_the_reference_over_random_states() {
    let (ours, theirs) = pair();
    let n = ours.dof();
    let mut d_ours = Data::new(&ours);
    let mut d_theirs = Data::new(&theirs);
    let hand = ours.frame_id("right_hand").unwrap();
    assert_eq!(theirs.frame_id("right_hand"), Some(hand));
    let mut j_ours = Matrix6xX::zeros(n);
    let mut j_theirs = Matrix6xX::zeros(n);
    let mut rng = StdRng::seed_from_u64(0x5a3f_2e11);
    let mut largest_torque = 0.0f64;
    for _ in 0..200 {
        let [q, v, a, tau] = random_state(&ours, &mut rng);

        let id_a = inverse_dynamics(&ours, &mut d_ours, &q, &v, &a, None).clone();
        let id_b = inverse_dynamics(&theirs, &mut d_theirs, &q, &v, &a, None).clone();
        assert_vec("inverse_dynamics", &id_a, &id_b);
        largest_torque = largest_torque.max(id_a.amax());

        let m_a: DMatrix<f64> = mass_matrix(&ours, &mut d_ours, &q).clone();
        let m_b: DMatrix<f64> = mass_matrix(&theirs, &mut d_theirs, &q).clone();
        assert_mat("mass_matrix", &m_a, &m_b);

        let g_a = gravity_torque(&ours, &mut d_ours, &q).clone();
        let g_b = gravity_torque(&theirs, &mut d_theirs, &q).clone();
        assert_vec("gravity_torque", &g_a, &g_b);

        let c_a = velocity_product(&ours, &mut d_ours, &q, &v).clone();
        let c_b = velocity_product(&theirs, &mut d_theirs, &q, &v).clone();
        assert_vec("velocity_product", &c_a, &c_b);

        let cm_a = coriolis_matrix(&ours, &mut d_ours, &q, &v).clone();
        let cm_b = coriolis_matrix(&theirs, &mut d_theirs, &q, &v).clone();
        assert_mat("coriolis_matrix", &cm_a, &cm_b);

        let fd_a = forward_dynamics(&ours, &mut d_ours, &q, &v, &tau, None).clone();
        let fd_b = forward_dynamics(&theirs, &mut d_theirs, &q, &v, &tau, None).clone();
        assert_vec("forward_dynamics", &fd_a, &fd_b);

        let ke = (
            kinetic_energy(&ours, &mut d_ours, &q, &v),
            kinetic_energy(&theirs, &mut d_theirs, &q, &v),
        );
        assert!(close(ke.0, ke.1), "kinetic energy {ke:?}");
        let pe = (
            potential_energy(&ours, &mut d_ours, &q),
            potential_energy(&theirs, &mut d_theirs, &q),
        );
        assert!(close(pe.0, pe.1), "potential energy {pe:?}");

        forward_kinematics(&ours, &mut d_ours, &q);
        forward_kinematics(&theirs, &mut d_theirs, &q);
        for (f, frame) in ours.frames().iter().enumerate() {
            let g = theirs.frame_id(&frame.name).unwrap();
            let (pa, pb) = (
                frame_transform(&ours, &d_ours, f),
                frame_transform(&theirs, &d_theirs, g),
            );
            assert_mat(
                &format!("{} translation", frame.name),
                &pa.translation,
                &pb.translation,
            );
            assert_mat(
                &format!("{} rotation", frame.name),
                &pa.rotation,
                &pb.rotation,
            );
        }

        let point = Vector3::new(0.01, -0.02, 0.03);
        frame_jacobian(&ours, &mut d_ours, &q, hand, &point, &mut j_ours);
        frame_jacobian(&theirs, &mut d_theirs, &q, hand, &point, &mut j_theirs);
        assert_mat("right_hand jacobian", &j_ours, &j_theirs);
    }
    // The states exercised the dynamics (not a trivially zero comparison).
    assert!(largest_torque > 10.0, "largest |tau| {largest_torque}");
}
