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
    assert!(
        m.warnings[0].contains("triangle inequality"),
        "{:?}",
        m.warnings
    );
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

// ---- Files that are not URDF files, and input sized to exhaust the loader ----

/// A fresh directory for one test's files.
fn scratch(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("safetrack-bad-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Loads `path` on another thread, failing the test (instead of hanging it) if that
/// takes more than 10 s.
fn load_within_10s(path: &std::path::Path) -> Result<Model, dynamics::ModelError> {
    let (tx, rx) = std::sync::mpsc::channel();
    let path = path.to_path_buf();
    std::thread::spawn(move || tx.send(Model::from_urdf_file(&path)).ok());
    rx.recv_timeout(std::time::Duration::from_secs(10))
        .expect("loading blocked")
}

#[test]
fn paths_that_are_not_regular_files_are_refused_without_opening_them() {
    let dir = scratch("special");
    let e = load_within_10s(&dir).unwrap_err();
    assert_eq!(e.kind, ErrorKind::NotAFile, "{e}");
    assert!(e.to_string().contains("is a directory"), "{e}");

    // Opening a FIFO for reading blocks until a writer comes: the type is checked first.
    let fifo = dir.join("robot.urdf");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo {}", fifo.display());
    let e = load_within_10s(&fifo).unwrap_err();
    assert_eq!(e.kind, ErrorKind::NotAFile, "{e}");
    let line = e.to_string();
    assert!(
        line.starts_with(&format!("{}: file: ", fifo.display())),
        "{line}"
    );
    assert!(line.contains("FIFO"), "{line}");

    // An endless device is never read.
    let e = load_within_10s(std::path::Path::new("/dev/zero")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::NotAFile, "{e}");
    assert!(e.to_string().contains("character device"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn files_over_64_mb_are_refused_before_reading() {
    let dir = scratch("size");
    let big = dir.join("big.urdf");
    // Sparse: the size is there, the disk blocks are not.
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(dynamics::MAX_URDF_BYTES + 1).unwrap();
    let e = load_within_10s(&big).unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge, "{e}");
    assert!(e.to_string().contains("up to 64 MB"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
    // The same cap for text handed over directly (the fuzz target's way in).
    let bytes = vec![b' '; dynamics::MAX_URDF_BYTES as usize + 1];
    let e = Model::from_urdf_bytes(bytes, "big.urdf", None).unwrap_err();
    assert_eq!(e.kind, ErrorKind::TooLarge, "{e}");
}

#[test]
fn deep_nesting_is_refused_before_the_parser_recurses() {
    // 12 000 nested unknown elements overflowed the stack inside urdf-rs.
    let deep = robot(&format!(
        r#"<link name="a"/>{}{}"#,
        "<x>".repeat(12_000),
        "</x>".repeat(12_000)
    ));
    check(
        &deep,
        ErrorKind::TooLarge,
        &["file", "nest more than 256 levels"],
    );
    // Just under the cap loads, even on a thread with a small (1 MiB) stack.
    let ok = robot(&format!(
        r#"<link name="a"/>{}{}"#,
        "<x>".repeat(250),
        "</x>".repeat(250)
    ));
    let loaded = std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(move || Model::from_urdf_str(&ok, "ok.urdf", None).map(|m| m.dof()))
        .unwrap()
        .join()
        .expect("no stack overflow");
    assert_eq!(loaded, Ok(0));
}

#[test]
fn element_count_is_capped_so_memory_stays_bounded() {
    // urdf-rs' XML tree costs ~1.2 KB per element: 50 MB of <visual> took 3.1 GB.
    let visual = r#"<visual><geometry><box size="1 1 1"/></geometry></visual>"#;
    let many = robot(&format!(
        r#"<link name="a">{}</link>"#,
        visual.repeat(40_000)
    ));
    check(&many, ErrorKind::TooLarge, &["more than 100000 elements"]);
    let fine = robot(&format!(
        r#"<link name="a">{}</link>"#,
        visual.repeat(10_000)
    ));
    let m = Model::from_urdf_str(&fine, "fine.urdf", None).unwrap();
    assert_eq!(m.visuals().len(), 10_000);
    let attrs: String = (0..410_000).map(|i| format!(" a{i}=\"\"")).collect();
    check(
        &robot(&format!("<link name=\"a\"{attrs}/>")),
        ErrorKind::TooLarge,
        &["more than 400000 attributes"],
    );
}

#[test]
fn more_moving_joints_than_the_cap_are_refused() {
    // A 260 KB chain of 1025 joints: fine as a file, but Data would hold two
    // 1025 × 1025 matrices; 25 000 joints would ask for 10 GB.
    let mut body = String::from(r#"<link name="l0"/>"#);
    for i in 1..=dynamics::MAX_DOF + 1 {
        body.push_str(&format!(
            r#"<link name="l{i}">{LINK}</link><joint name="j{i}" type="continuous"><parent link="l{}"/><child link="l{i}"/><axis xyz="0 0 1"/></joint>"#,
            i - 1
        ));
    }
    check(
        &robot(&body),
        ErrorKind::TooLarge,
        &["robot", "1025 moving joints", "up to 1024"],
    );
}

fn limited(limit: &str, dynamics: &str) -> String {
    two_links(&format!(
        r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit {limit}/>{dynamics}</joint>"#
    ))
}

#[test]
fn joint_limits_must_be_finite_ordered_and_not_negative() {
    let l = |rest: &str| limited(rest, "");
    check(
        &l(r#"lower="1" upper="-1" effort="1" velocity="1""#),
        ErrorKind::BadLimit,
        &["joint \"j\"", "lower 1 is above upper -1"],
    );
    // 0 and -1 used to read as "no limit" (the old files' absent 0 0).
    check(
        &l(r#"lower="0" upper="-1" effort="1" velocity="1""#),
        ErrorKind::BadLimit,
        &["joint \"j\"", "lower 0 is above upper -1"],
    );
    check(
        &l(r#"lower="-1" upper="1" effort="nan" velocity="1""#),
        ErrorKind::BadLimit,
        &[
            "joint \"j\"",
            "<limit> effort is \"nan\"; it must be a finite number",
        ],
    );
    check(
        &l(r#"lower="-1" upper="1" effort="1" velocity="Infinity""#),
        ErrorKind::BadLimit,
        &["joint \"j\"", "velocity is \"Infinity\""],
    );
    check(
        &l(r#"lower="-inf" upper="1" effort="1" velocity="1""#),
        ErrorKind::BadLimit,
        &["joint \"j\"", "lower is \"-inf\""],
    );
    check(
        &l(r#"lower="-1" upper="1" effort="1" velocity="-2""#),
        ErrorKind::BadLimit,
        &["joint \"j\"", "velocity is -2 rad/s; it cannot be negative"],
    );
    let d = |attrs: &str| {
        limited(
            r#"effort="1" velocity="1""#,
            &format!("<dynamics {attrs}/>"),
        )
    };
    check(
        &d(r#"damping="NaN""#),
        ErrorKind::BadLimit,
        &["joint \"j\"", "damping is \"NaN\""],
    );
    check(
        &d(r#"damping="0.1" friction="-0.5""#),
        ErrorKind::BadLimit,
        &["joint \"j\"", "friction is -0.5"],
    );
    // What stays valid: 0 0 (no position limit), and URDF 1.2's omitted limits (urdf-rs
    // fills in infinities, which mean "no limit").
    let m = Model::from_urdf_str(
        &l(r#"lower="0" upper="0" effort="0" velocity="1""#),
        "ok.urdf",
        None,
    )
    .unwrap();
    let j = m.joint(0);
    assert_eq!(
        (j.lower, j.upper, j.effort),
        (f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY)
    );
    let v12 = l(r#"lower="-1""#).replace("<robot name", "<robot version=\"1.2\" name");
    let m = Model::from_urdf_str(&v12, "ok.urdf", None).unwrap();
    let j = m.joint(0);
    assert_eq!(
        (j.lower, j.upper, j.velocity),
        (-1.0, f64::INFINITY, f64::INFINITY)
    );
}

#[test]
fn links_and_joints_need_names() {
    let joint = r#"<joint name="" type="fixed"><parent link="a"/><child link="b"/></joint>"#;
    check(
        &two_links(joint),
        ErrorKind::NoName,
        &["joint #1 (line 3)", "has an empty name"],
    );
    let joint = r#"<joint name="  " type="fixed"><parent link="a"/><child link="b"/></joint>"#;
    check(
        &two_links(joint),
        ErrorKind::NoName,
        &["joint #1", "empty name"],
    );
    check(
        &robot(&format!(r#"<link name="a"/><link>{LINK}</link>"#)),
        ErrorKind::NoName,
        &["link #2", "has no name"],
    );
}

#[test]
fn one_robot_per_file_and_nothing_else() {
    let one = two_links(&revolute("0 0 1"));
    check(
        &format!("{one}\n{one}"),
        ErrorKind::Xml,
        &["file", "second top-level element <robot> (line 6)"],
    );
    check(
        &format!("{one}\nrobot: done"),
        ErrorKind::Xml,
        &["text outside the <robot> element (line 5)"],
    );
    check(
        r#"<robot name="t"><link name="a">"#,
        ErrorKind::Xml,
        &["not a valid URDF"],
    );
}

#[test]
fn numbers_that_are_not_numbers() {
    // urdf-rs drops what it cannot parse from a vector: "0 ${a} 1" read as 0 1 (then an
    // error), "0 zz 0 1" as 0 0 1 (silently).
    check(
        &two_links(&revolute("0 zz 0 1")),
        ErrorKind::BadNumber,
        &[
            "joint \"j\"",
            "<axis> xyz \"0 zz 0 1\": \"zz\" is not a number",
        ],
    );
    let xacro = two_links(&revolute("0 0 1"))
        .replace("<axis", r#"<origin xyz="0 ${reach} 0" rpy="0 0 0"/><axis"#);
    check(
        &xacro,
        ErrorKind::BadNumber,
        &["<origin> xyz", "\"${reach}\" is not a number"],
    );
    let colour = robot(
        r#"<link name="a"><visual><geometry><sphere radius="1"/></geometry><material name="m"><color rgba="1 0 0"/></material></visual></link>"#,
    );
    check(
        &colour,
        ErrorKind::BadNumber,
        &[
            "link \"a\"",
            "<color> rgba \"1 0 0\" has 3 numbers; it needs 4",
        ],
    );
    let heavy = robot(
        r#"<link name="a"/><link name="b"><inertial><mass value="heavy"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
    );
    check(
        &heavy,
        ErrorKind::BadNumber,
        &["link \"b\"", "<mass> value is \"heavy\", not a number"],
    );
    let nan_shape = robot(
        r#"<link name="a"><collision><geometry><cylinder radius="nan" length="1"/></geometry></collision></link>"#,
    );
    check(
        &nan_shape,
        ErrorKind::BadNumber,
        &["link \"a\"", "<cylinder> radius is \"nan\""],
    );
    let inf_origin =
        two_links(&revolute("0 0 1")).replace("<axis", r#"<origin xyz="0 inf 0"/><axis"#);
    check(
        &inf_origin,
        ErrorKind::BadNumber,
        &[
            "joint \"j\"",
            "<origin> xyz \"0 inf 0\": \"inf\" is not finite; all 3 numbers must be",
        ],
    );
}

#[test]
fn long_bad_values_are_cut_in_messages() {
    let long = "x".repeat(100_000);
    let short = |text: &str, needle: &str| {
        let line = load_err(text).to_string();
        assert!(line.len() < 400, "{} chars: {}…", line.len(), &line[..200]);
        assert!(line.contains('…') && line.contains(needle), "{line}");
    };
    // Our own messages, and urdf-rs' (an unknown geometry, quoted by serde).
    short(&two_links(&revolute(&long)), "\", not a number");
    let numbers = vec!["1"; 50_000].join(" ");
    short(
        &robot(&format!(
            r#"<link name="a"><visual><geometry><box size="{numbers}"/></geometry></visual></link>"#
        )),
        "has 50000 numbers; it needs 3",
    );
    short(
        &robot(&format!(
            r#"<link name="a"><visual><geometry><{long}/></geometry></visual></link>"#
        )),
        "not a valid URDF",
    );
    short(
        &robot(&format!(r#"<link name="{long}"/><link name="{long}"/>"#)),
        "two links have this name",
    );
    short(
        &two_links(&format!(
            r#"<joint name="j" type="{long}"><parent link="a"/><child link="b"/></joint>"#
        )),
        "unknown joint type",
    );
}

#[test]
fn io_errors_keep_their_source_and_builtins_have_their_own_kind() {
    let e = Model::load("/no/such/robot.urdf").unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io);
    let source = std::error::Error::source(&e).expect("the io::Error is the source");
    let io = source.downcast_ref::<std::io::Error>().unwrap();
    assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
    let line = e.to_string();
    assert!(line.contains("cannot read it: No such file"), "{line}");
    assert!(!line.contains('\n'));

    let e = Model::load("builtin:pr2").unwrap_err();
    assert_eq!(e.kind, ErrorKind::NoBuiltin);
    assert!(std::error::Error::source(&e).is_none());
    assert_eq!(
        e.to_string(),
        "builtin:pr2: robot: no built-in robot \"pr2\"; the built-in robots are: sawyer"
    );
}

#[test]
fn text_that_is_not_utf8() {
    let mut bytes = two_links(&revolute("0 0 1")).into_bytes();
    bytes.insert(60, 0xff);
    let e = Model::from_urdf_bytes(bytes, "latin1.urdf", None).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Xml);
    assert!(
        e.to_string()
            .contains("is not UTF-8 text (invalid byte at offset 60, line 3)"),
        "{e}"
    );
}
