//! Bad input: every case gets one clear error naming the source, the element and the
//! problem (never a panic); physically odd but harmless input loads with a warning.

use dynamics::{ErrorKind, Model};

const LINK: &str = r#"<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;

fn robot(body: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"t\">\n{body}\n</robot>")
}

fn two_links(joint: &str) -> String {
    robot(&format!(
        r#"<link name="a"/><link name="b">{LINK}</link>{joint}"#
    ))
}

fn revolute(axis: &str) -> String {
    format!(
        r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="{axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
    )
}

fn load_err(text: &str) -> dynamics::ModelError {
    match Model::from_urdf_str(text, "bad.urdf", None) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

fn check(text: &str, kind: ErrorKind, needles: &[&str]) {
    let e = load_err(text);
    let line = e.to_string();
    assert_eq!(e.kind, kind, "{line}");
    assert!(line.starts_with("bad.urdf: "), "{line}");
    assert!(!line.contains('\n'), "one line: {line}");
    for n in needles {
        assert!(line.contains(n), "{line:?} lacks {n:?}");
    }
}

#[test]
fn missing_file_names_the_path() {
    let e = Model::load("/no/such/robot.urdf").unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io);
    assert!(e.to_string().starts_with("/no/such/robot.urdf: "), "{e}");
    let e = Model::load("builtin:pr2").unwrap_err();
    assert!(e.to_string().contains("sawyer"), "{e}");
}

#[test]
fn text_that_is_not_xml() {
    check("this is not xml", ErrorKind::Xml, &["not XML"]);
    check(
        "<robot name=\"x\"><link name=\"a\"></robot",
        ErrorKind::Xml,
        &["not a valid URDF"],
    );
}

#[test]
fn xml_without_robot() {
    check(
        "<?xml version=\"1.0\"?><world/>",
        ErrorKind::NoRobot,
        &["<robot>"],
    );
    check(
        "<!-- <robot> --><robotics/>",
        ErrorKind::NoRobot,
        &["<robot>"],
    );
}

#[test]
fn joint_with_missing_parent_or_child() {
    let text = robot(&format!(
        r#"<link name="a"/><link name="b">{LINK}</link><joint name="j" type="fixed"><parent link="nope"/><child link="b"/></joint>"#
    ));
    check(
        &text,
        ErrorKind::MissingLink,
        &["joint \"j\"", "parent link \"nope\""],
    );
    let text = robot(&format!(
        r#"<link name="a"/><link name="b">{LINK}</link><joint name="j" type="fixed"><parent link="a"/><child link="c"/></joint>"#
    ));
    check(
        &text,
        ErrorKind::MissingLink,
        &["joint \"j\"", "child link \"c\""],
    );
}

#[test]
fn two_roots() {
    let text = robot(&format!(r#"<link name="a"/><link name="b">{LINK}</link>"#));
    check(&text, ErrorKind::TwoRoots, &["a, b"]);
}

#[test]
fn cycles() {
    // Every link has a parent: no root.
    let text = robot(&format!(
        r#"<link name="a">{LINK}</link><link name="b">{LINK}</link>
        <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint>"#
    ));
    check(&text, ErrorKind::Cycle, &["cycle"]);
    // A root, plus a loop hanging off nothing.
    let text = robot(&format!(
        r#"<link name="r"/><link name="a">{LINK}</link><link name="b">{LINK}</link><link name="c">{LINK}</link>
        <joint name="j0" type="fixed"><parent link="r"/><child link="c"/></joint>
        <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint>"#
    ));
    check(&text, ErrorKind::Cycle, &["a, b"]);
    // A link with two parents closes a loop.
    let text = robot(&format!(
        r#"<link name="r"/><link name="a">{LINK}</link><link name="b">{LINK}</link>
        <joint name="j1" type="fixed"><parent link="r"/><child link="a"/></joint>
        <joint name="j2" type="fixed"><parent link="r"/><child link="b"/></joint>
        <joint name="j3" type="fixed"><parent link="a"/><child link="b"/></joint>"#
    ));
    check(
        &text,
        ErrorKind::Cycle,
        &["joint \"j3\"", "already the child of joint \"j2\""],
    );
}

#[test]
fn duplicate_names() {
    let text = robot(&format!(r#"<link name="a"/><link name="a">{LINK}</link>"#));
    check(&text, ErrorKind::Duplicate, &["link \"a\""]);
    let text = robot(&format!(
        r#"<link name="a"/><link name="b">{LINK}</link><link name="c">{LINK}</link>
        <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="j" type="fixed"><parent link="a"/><child link="c"/></joint>"#
    ));
    check(&text, ErrorKind::Duplicate, &["joint \"j\""]);
}

#[test]
fn unknown_and_unsupported_joint_types() {
    let joint = r#"<joint name="j" type="ball"><parent link="a"/><child link="b"/></joint>"#;
    check(&two_links(joint), ErrorKind::UnsupportedJoint, &["ball"]);
    for kind in ["floating", "planar"] {
        let joint =
            format!(r#"<joint name="j" type="{kind}"><parent link="a"/><child link="b"/></joint>"#);
        check(
            &two_links(&joint),
            ErrorKind::UnsupportedJoint,
            &["joint \"j\"", kind, "unsupported"],
        );
    }
}

#[test]
fn zero_axis() {
    check(
        &two_links(&revolute("0 0 0")),
        ErrorKind::ZeroAxis,
        &["joint \"j\"", "zero"],
    );
    // A fixed joint's axis does not matter.
    let fixed = r#"<joint name="j" type="fixed"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/></joint>"#;
    assert!(Model::from_urdf_str(&two_links(fixed), "ok.urdf", None).is_ok());
}

#[test]
fn axes_are_normalised() {
    let m = Model::from_urdf_str(&two_links(&revolute("0 0 5")), "ok.urdf", None).unwrap();
    assert!((m.joint(0).axis.norm() - 1.0).abs() < 1e-15);
}

#[test]
fn negative_or_nan_mass_and_inertia() {
    let inertial = |mass: &str, ixx: &str| {
        robot(&format!(
            r#"<link name="a"/><link name="b"><inertial><mass value="{mass}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>{}"#,
            revolute("0 0 1")
        ))
    };
    check(
        &inertial("-1", "0.1"),
        ErrorKind::BadInertial,
        &["link \"b\"", "mass is -1"],
    );
    check(
        &inertial("NaN", "0.1"),
        ErrorKind::BadInertial,
        &["link \"b\"", "mass is NaN"],
    );
    check(
        &inertial("1", "-0.1"),
        ErrorKind::BadInertial,
        &["link \"b\"", "ixx is -0.1"],
    );
    check(
        &inertial("1", "nan"),
        ErrorKind::BadInertial,
        &["link \"b\"", "ixx is NaN"],
    );
    check(
        &inertial("inf", "0.1"),
        ErrorKind::BadInertial,
        &["mass is inf"],
    );
}

#[test]
fn helper_link_inertia_loads_with_a_warning() {
    let text = robot(&format!(
        r#"<link name="a"/><link name="b"><inertial><mass value="1e-8"/><inertia ixx="1e-8" ixy="1e-8" ixz="1e-8" iyy="1e-8" iyz="1e-8" izz="1e-8"/></inertial></link>{}"#,
        revolute("0 0 1")
    ));
    let m = Model::from_urdf_str(&text, "helper.urdf", None).unwrap();
    assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
    assert!(m.warnings[0].contains("link \"b\""), "{:?}", m.warnings);
    assert!(m.warnings[0].contains("triangle inequality"), "{:?}", m.warnings);
    // The built-in Sawyer's helper links have valid tiny inertias: it loads silently.
    let sawyer = Model::load("builtin:sawyer").unwrap();
    assert!(sawyer.warnings.is_empty(), "{:?}", sawyer.warnings);
}

#[test]
fn mimic_is_ignored_with_a_warning() {
    let text = robot(&format!(
        r#"<link name="a"/><link name="b">{LINK}</link><link name="c">{LINK}</link>{}
        <joint name="k" type="revolute"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/><mimic joint="j" multiplier="2"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
        revolute("0 0 1")
    ));
    let m = Model::from_urdf_str(&text, "mimic.urdf", None).unwrap();
    assert_eq!(m.dof(), 2, "the mimic joint stays independent");
    assert!(m
        .warnings
        .iter()
        .any(|w| w.contains("joint \"k\"") && w.contains("mimic")));
}

#[test]
fn remove_unknown_body_suggests_names() {
    let mut m = Model::load("builtin:sawyer").unwrap();
    let e = m.remove_body("right_l7").unwrap_err();
    assert_eq!(e.kind, ErrorKind::UnknownBody);
    let line = e.to_string();
    assert!(
        line.contains("did you mean") && line.contains("\"right_l"),
        "{line}"
    );
    // The model is untouched by a failed edit.
    assert_eq!(m.dof(), 8);
}

#[test]
fn remove_body_drops_the_subtree_and_its_joints() {
    let mut m = Model::load("builtin:sawyer").unwrap();
    assert_eq!(m.dof(), 8, "{:?}", m.joint_names());
    m.remove_body("head").unwrap();
    assert_eq!(
        m.joint_names(),
        ["right_j0", "right_j1", "right_j2", "right_j3", "right_j4", "right_j5", "right_j6"]
    );
    for gone in ["head", "screen", "head_camera"] {
        assert!(m.frame_id(gone).is_none(), "{gone} still there");
    }
    assert!(m.frame_id("right_hand").is_some());
    // Removing a fixed link takes its (tiny) mass away from the body it was merged into.
    let before = m.moving_mass();
    m.remove_body("right_hand").unwrap();
    assert!((before - m.moving_mass() - 1e-8).abs() < 1e-15);
    assert!(m.remove_body("base").is_err(), "the root cannot go");
}

#[test]
fn user_vectors_of_wrong_length_or_nan() {
    let mut m = Model::load("builtin:sawyer").unwrap();
    m.remove_body("head").unwrap();
    let e = m.check_vector("q", &[0.0; 6]).unwrap_err();
    assert!(
        e.to_string()
            .contains("has 6 entries, the robot has 7 joints"),
        "{e}"
    );
    let e = m
        .check_vector("q", &[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0])
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("entry 2 (joint \"right_j2\") is NaN"),
        "{e}"
    );
    assert!(m.check_vector("q", &[0.0; 7]).is_ok());
}

#[test]
fn payloads_add_mass_where_asked_and_refuse_bad_input() {
    let mut m = Model::load("builtin:sawyer").unwrap();
    m.remove_body("head").unwrap();
    let before = m.moving_mass();
    let mut data = dynamics::Data::new(&m);
    let q = [0.0, -1.18, 0.0, 2.18, 0.0, -1.0008, 3.3161];
    let g0 = dynamics::gravity_torque(&m, &mut data, &q).clone();
    let hand = m.frame_id("right_hand").unwrap();
    dynamics::forward_kinematics(&m, &mut data, &q);
    let hand_pos = dynamics::frame_transform(&m, &data, hand).translation;
    let mut jac = nalgebra::Matrix6xX::zeros(7);
    dynamics::frame_jacobian(
        &m,
        &mut data,
        &q,
        hand,
        &nalgebra::Vector3::zeros(),
        &mut jac,
    );

    let f = m
        .add_payload(
            "right_hand",
            "payload",
            2.0,
            nalgebra::Vector3::zeros(),
            nalgebra::Matrix3::zeros(),
        )
        .unwrap();
    assert!((m.moving_mass() - before - 2.0).abs() < 1e-12);
    let mut data = dynamics::Data::new(&m);
    dynamics::forward_kinematics(&m, &mut data, &q);
    assert!((dynamics::frame_transform(&m, &data, f).translation - hand_pos).norm() < 1e-15);
    // A point mass on the hand adds Jᵀ (−m g) to the gravity torque.
    let g1 = dynamics::gravity_torque(&m, &mut data, &q).clone();
    let weight = nalgebra::Vector3::new(0.0, 0.0, 2.0 * 9.80665);
    let expected = jac.fixed_rows::<3>(0).transpose() * weight;
    assert!(((&g1 - &g0) - expected).amax() < 1e-9, "{}", (&g1 - &g0));

    assert!(m
        .add_payload(
            "right_hnd",
            "p2",
            1.0,
            nalgebra::Vector3::zeros(),
            nalgebra::Matrix3::zeros()
        )
        .unwrap_err()
        .to_string()
        .contains("right_hand"));
    assert!(m
        .add_payload(
            "right_hand",
            "p3",
            -1.0,
            nalgebra::Vector3::zeros(),
            nalgebra::Matrix3::zeros()
        )
        .is_err());
    assert!(m
        .add_payload(
            "right_hand",
            "payload",
            1.0,
            nalgebra::Vector3::zeros(),
            nalgebra::Matrix3::zeros()
        )
        .is_err());
}
