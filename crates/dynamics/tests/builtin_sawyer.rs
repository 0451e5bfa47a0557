//! `builtin:sawyer` (the project's own description, models/sawyer.urdf) against Rethink
//! Robotics' published Sawyer. That file is not in the repository (a fresh clone must pass
//! its tests), so the reference is what Pinocchio computed on it, committed as fixtures by
//! `tools/oracle/make_fixtures.py --reference PATH` and re-derived by
//! `tools/oracle/shared_checks.sh` where the file is at hand:
//! - `fixtures/reference/sawyer_structure.json`: joints, links, frames and bodies, with and
//!   without `head`;
//! - `fixtures/sawyer_no_head.json`: the dynamics at random states, `head` removed.
//!
//! Both must agree to 1e-12.

use dynamics::*;
use nalgebra::{DMatrix, Matrix3, Matrix6xX, Vector3};
use serde_json::Value;

const ARM: [&str; 7] = [
    "right_j0", "right_j1", "right_j2", "right_j3", "right_j4", "right_j5", "right_j6",
];

const HEAD_SUBTREE: [&str; 3] = ["head", "screen", "head_camera"];

const TOL: f64 = 1e-12;

/// Helper links whose products of inertia moved to the link they are fixed to, so that
/// their inertia is a rigid body's (models/sawyer.urdf says how): their and their parents'
/// tensors are 1e-8 kg·m² off the published ones, while the merged bodies, and so every
/// dynamics quantity, stay the reference's to TOL.
const MOVED_PRODUCTS: [(&str, &str); 4] = [
    ("right_hand", "right_l6"),
    ("right_l1_2", "right_l1"),
    ("right_l2_2", "right_l2"),
    ("right_l4_2", "right_l4"),
];

fn fixture(name: &str) -> Value {
    let path = format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn variant(remove_head: bool) -> Value {
    let name = if remove_head { "no_head" } else { "full" };
    fixture("reference/sawyer_structure.json")["variants"][name].clone()
}

fn load(remove_head: bool) -> Model {
    let mut model = Model::load("builtin:sawyer").unwrap();
    if remove_head {
        model.remove_body("head").unwrap();
    }
    model.set_gravity(Vector3::new(0.0, 0.0, -9.80665));
    model
}

fn numbers(v: &Value) -> Vec<f64> {
    let flat: Vec<&Value> = match v.as_array().expect("an array") {
        rows if rows.iter().all(Value::is_array) => {
            rows.iter().flat_map(|r| r.as_array().unwrap()).collect()
        }
        items => items.iter().collect(),
    };
    flat.iter().map(|x| x.as_f64().expect("a number")).collect()
}

fn strings(v: &Value) -> Vec<&str> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_str().expect("a string"))
        .collect()
}

fn row_major(m: &Matrix3<f64>) -> Vec<f64> {
    (0..3)
        .flat_map(|i| (0..3).map(move |j| m[(i, j)]))
        .collect()
}

/// Collects disagreements instead of stopping at the first, so that one run shows them all
/// and the mutation tests below can ask whether a difference was seen.
#[derive(Default)]
struct Check {
    failures: Vec<String>,
}

impl Check {
    fn that(&mut self, ok: bool, what: impl FnOnce() -> String) {
        if !ok {
            self.failures.push(what());
        }
    }

    /// Element by element, relative to the element's magnitude once it exceeds 1: for
    /// description figures, which are exact decimals or short products of them.
    fn each(&mut self, what: &str, ours: &[f64], theirs: &[f64]) {
        self.near(what, ours, theirs, |a, b| a.abs().max(b.abs()).max(1.0));
    }

    /// Relative to the quantity's largest magnitude (absolute below 1): for results of the
    /// algorithms, whose rounding follows the largest terms (Pinocchio and safetrack sum in
    /// different orders; forward dynamics divides by the mass matrix).
    fn scaled(&mut self, what: &str, ours: &[f64], theirs: &[f64]) {
        let scale = theirs.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        self.near(what, ours, theirs, |_, _| scale);
    }

    fn near(&mut self, what: &str, ours: &[f64], theirs: &[f64], scale: impl Fn(f64, f64) -> f64) {
        if ours.len() != theirs.len() {
            self.failures.push(format!(
                "{what}: {} vs {} numbers",
                ours.len(),
                theirs.len()
            ));
            return;
        }
        for (i, (&a, &b)) in ours.iter().zip(theirs).enumerate() {
            // A NaN on either side compares false, so it fails too.
            let within = (a - b).abs() <= TOL * scale(a, b);
            if !within {
                self.failures.push(format!(
                    "{what}[{i}]: builtin {a} vs reference {b} (diff {:e})",
                    a - b
                ));
            }
        }
    }

    fn pose(&mut self, what: &str, ours: &Pose, theirs: &Value) {
        let rotation = numbers(&theirs["rotation"]);
        self.each(
            &format!("{what} rotation"),
            &row_major(&ours.rotation),
            &rotation,
        );
        let translation = numbers(&theirs["translation"]);
        self.each(
            &format!("{what} translation"),
            ours.translation.as_slice(),
            &translation,
        );
    }

    fn inertia(
        &mut self,
        what: &str,
        mass: f64,
        com: &Vector3<f64>,
        i_com: &Matrix3<f64>,
        theirs: &Value,
    ) {
        let m = theirs["mass"].as_f64().unwrap();
        self.each(&format!("{what} mass"), &[mass], &[m]);
        self.each(
            &format!("{what} com"),
            com.as_slice(),
            &numbers(&theirs["com"]),
        );
        self.each(
            &format!("{what} inertia"),
            &row_major(i_com),
            &numbers(&theirs["inertia"]),
        );
    }

    fn assert_none(self, what: &str) {
        assert!(
            self.failures.is_empty(),
            "{what}: {} disagreements with the reference (tolerance {TOL:e}):\n{}",
            self.failures.len(),
            self.failures.join("\n")
        );
    }
}

fn body_joint_name(model: &Model, body: Option<usize>) -> Option<&str> {
    body.map(|b| model.joint(b).name.as_str())
}

/// The description and its compiled bodies against one variant of the structure fixture.
fn structure_disagreements(ours: &Model, theirs: &Value) -> Vec<String> {
    let mut c = Check::default();
    let mut ours_names = ours.joint_names();
    let mut their_names = strings(&theirs["joint_names"]);
    ours_names.sort();
    their_names.sort();
    c.that(ours_names == their_names, || {
        format!("moving joints {ours_names:?} vs {their_names:?}")
    });

    // Joints and links in file order: builtin:sawyer lists them as the reference does.
    let joints = theirs["joints"].as_array().unwrap();
    c.that(ours.all_joints().len() == joints.len(), || {
        format!("{} vs {} joints", ours.all_joints().len(), joints.len())
    });
    for (a, b) in ours.all_joints().iter().zip(joints) {
        let name = b["name"].as_str().unwrap();
        c.that(a.name == name, || {
            format!("joint {} where the reference has {name}", a.name)
        });
        c.that(a.kind.name() == b["type"], || {
            format!("joint {name}: {} vs {}", a.kind.name(), b["type"])
        });
        c.that(
            a.parent_link == b["parent"] && a.child_link == b["child"],
            || {
                format!(
                    "joint {name}: {} -> {} vs {} -> {}",
                    a.parent_link, a.child_link, b["parent"], b["child"]
                )
            },
        );
        c.pose(&format!("joint {name} origin"), &a.origin, &b["origin"]);
        if a.kind.is_moving() {
            c.each(
                &format!("joint {name} axis"),
                a.axis.as_slice(),
                &numbers(&b["axis"]),
            );
            let limits = [
                a.lower, a.upper, a.velocity, a.effort, a.damping, a.friction,
            ];
            let expected = [
                "lower", "upper", "velocity", "effort", "damping", "friction",
            ]
            .map(|k| b[k].as_f64().unwrap());
            // Decimal figures parsed twice: the same doubles, exactly.
            c.that(limits == expected, || {
                format!("joint {name} limits {limits:?} vs {expected:?}")
            });
        }
    }
    let links = theirs["links"].as_array().unwrap();
    c.that(ours.links().len() == links.len(), || {
        format!("{} vs {} links", ours.links().len(), links.len())
    });
    for (a, b) in ours.links().iter().zip(links) {
        let name = b["name"].as_str().unwrap();
        c.that(a.name == name, || {
            format!("link {} where the reference has {name}", a.name)
        });
        match (&a.inertial, b["inertial"].is_null()) {
            (None, true) => {}
            (Some(i), false) => {
                let r = i.origin.rotation;
                let tensor = r * i.inertia * r.transpose();
                let moved = MOVED_PRODUCTS.iter().any(|(h, p)| name == *h || name == *p);
                if moved {
                    let theirs = &b["inertial"];
                    c.each(
                        &format!("link {name} mass"),
                        &[i.mass],
                        &[theirs["mass"].as_f64().unwrap()],
                    );
                    c.each(
                        &format!("link {name} com"),
                        i.origin.translation.as_slice(),
                        &numbers(&theirs["com"]),
                    );
                    let off = row_major(&tensor)
                        .iter()
                        .zip(numbers(&theirs["inertia"]))
                        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                    c.that(off <= 1.0001e-8, || {
                        format!("link {name}: inertia {off:e} kg·m² off, more than the 1e-8 moved")
                    });
                } else {
                    c.inertia(
                        &format!("link {name}"),
                        i.mass,
                        &i.origin.translation,
                        &tensor,
                        &b["inertial"],
                    );
                }
            }
            (mine, _) => c.failures.push(format!(
                "link {name}: inertial {} here, {} in the reference",
                mine.is_some(),
                !b["inertial"].is_null()
            )),
        }
    }

    // Frames and bodies: what the algorithms read.
    let frames = theirs["frames"].as_array().unwrap();
    c.that(ours.frames().len() == frames.len(), || {
        format!("{} vs {} frames", ours.frames().len(), frames.len())
    });
    for b in frames {
        let name = b["name"].as_str().unwrap();
        let Some(f) = ours.frame_id(name) else {
            c.failures.push(format!("no frame {name}"));
            continue;
        };
        let frame = &ours.frames()[f];
        let body = body_joint_name(ours, frame.body);
        c.that(body == b["joint"].as_str(), || {
            format!(
                "frame {name} rides on {body:?}, in the reference on {}",
                b["joint"]
            )
        });
        c.pose(
            &format!("frame {name} placement"),
            &frame.placement,
            &b["placement"],
        );
    }
    let names = ours.joint_names();
    for b in theirs["bodies"].as_array().unwrap() {
        let name = b["joint"].as_str().unwrap();
        let Some(i) = names.iter().position(|n| *n == name) else {
            c.failures.push(format!("no body for joint {name}"));
            continue;
        };
        let parent = body_joint_name(ours, ours.parent(i));
        c.that(parent == b["parent"].as_str(), || {
            format!("body {name}: parent {parent:?} vs {}", b["parent"])
        });
        let joint = ours.joint(i);
        let parent_link = &ours.frames()[ours.frame_id(&joint.parent_link).unwrap()];
        let placement = parent_link.placement.compose(&joint.origin);
        c.pose(
            &format!("body {name} placement"),
            &placement,
            &b["placement"],
        );
        let inertia = ours.body_inertia(i);
        c.inertia(
            &format!("body {name}"),
            inertia.mass,
            &inertia.com(),
            &inertia.i_com(),
            &b["inertia"],
        );
    }
    c.failures
}

/// Every algorithm at every state of `fixtures/sawyer_no_head.json`.
fn dynamics_disagreements(ours: &Model, theirs: &Value) -> Vec<String> {
    let mut c = Check::default();
    let n = ours.dof();
    // A chain: Pinocchio's joint order is the file's, so no mapping is needed.
    assert_eq!(ours.joint_names(), strings(&theirs["joint_names"]));
    let hand = ours
        .frame_id(theirs["jacobian_frame"].as_str().unwrap())
        .unwrap();
    let frames: Vec<(&str, FrameId)> = strings(&theirs["frame_names"])
        .into_iter()
        .map(|f| {
            (
                f,
                ours.frame_id(f).unwrap_or_else(|| panic!("no frame {f}")),
            )
        })
        .collect();
    let mut data = Data::new(ours);
    let mut jac = Matrix6xX::zeros(n);
    let mat = |m: &DMatrix<f64>| -> Vec<f64> {
        (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|ij| m[ij])
            .collect()
    };
    for (s, state) in theirs["states"].as_array().unwrap().iter().enumerate() {
        let [q, v, a, tau] = ["q", "v", "a", "tau"].map(|k| numbers(&state[k]));
        let mut scaled = |what: &str, ours: &[f64]| {
            c.scaled(&format!("state {s} {what}"), ours, &numbers(&state[what]));
        };
        let id = inverse_dynamics(ours, &mut data, &q, &v, &a, None);
        scaled("inverse_dynamics", id.as_slice());
        let m = mass_matrix(ours, &mut data, &q).clone();
        scaled("mass_matrix", &mat(&m));
        let g = gravity_torque(ours, &mut data, &q);
        scaled("gravity_torque", g.as_slice());
        let vp = velocity_product(ours, &mut data, &q, &v);
        scaled("velocity_product", vp.as_slice());
        let cm = coriolis_matrix(ours, &mut data, &q, &v).clone();
        scaled("coriolis_matrix", &mat(&cm));
        let fd = forward_dynamics(ours, &mut data, &q, &v, &tau, None);
        scaled("forward_dynamics", fd.as_slice());
        let ke = kinetic_energy(ours, &mut data, &q, &v);
        let pe = potential_energy(ours, &mut data, &q);
        for (what, value) in [("kinetic_energy", ke), ("potential_energy", pe)] {
            let expected = state[what].as_f64().unwrap();
            c.scaled(&format!("state {s} {what}"), &[value], &[expected]);
        }
        forward_kinematics(ours, &mut data, &q);
        for &(name, f) in &frames {
            let pose = frame_transform(ours, &data, f);
            let expected = &state["frames"][name];
            let what = format!("state {s} frame {name}");
            c.scaled(
                &format!("{what} rotation"),
                &row_major(&pose.rotation),
                &numbers(&expected["rotation"]),
            );
            c.scaled(
                &format!("{what} translation"),
                pose.translation.as_slice(),
                &numbers(&expected["translation"]),
            );
        }
        frame_jacobian(ours, &mut data, &q, hand, &Vector3::zeros(), &mut jac);
        let rows: Vec<f64> = (0..6)
            .flat_map(|r| (0..n).map(move |k| (r, k)))
            .map(|rk| jac[rk])
            .collect();
        c.scaled(
            &format!("state {s} jacobian"),
            &rows,
            &numbers(&state["jacobian"]),
        );
    }
    c.failures
}

#[test]
fn removing_the_head_leaves_the_seven_arm_joints() {
    let full = load(false);
    assert_eq!(full.dof(), 8, "right_j0..right_j6 and head_pan");
    let arm = load(true);
    assert_eq!(arm.joint_names(), ARM);
    let frame_names = |v: &Value| -> Vec<String> {
        v["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["name"].as_str().unwrap().to_string())
            .collect()
    };
    let (theirs_full, theirs_arm) = (variant(false), variant(true));
    assert_eq!(strings(&theirs_full["joint_names"]).len(), 8);
    let mut theirs_arm_names = strings(&theirs_arm["joint_names"]);
    theirs_arm_names.sort();
    assert_eq!(theirs_arm_names, ARM);
    for name in HEAD_SUBTREE {
        assert!(full.frame_id(name).is_some(), "builtin: frame {name}");
        assert!(arm.frame_id(name).is_none(), "builtin: {name} removed");
        assert!(
            frame_names(&theirs_full).iter().any(|f| f == name),
            "reference: frame {name}"
        );
        assert!(
            !frame_names(&theirs_arm).iter().any(|f| f == name),
            "reference: {name} removed"
        );
    }
}

#[test]
fn joints_links_frames_and_bodies_match_the_reference() {
    for remove_head in [false, true] {
        Check {
            failures: structure_disagreements(&load(remove_head), &variant(remove_head)),
        }
        .assert_none(if remove_head {
            "without head"
        } else {
            "with head"
        });
    }
}

#[test]
fn dynamics_and_frames_match_the_reference_at_the_fixture_states() {
    let theirs = fixture("sawyer_no_head.json");
    let states = theirs["states"].as_array().unwrap();
    assert!(states.len() >= 20, "{} states", states.len());
    // The states exercise the dynamics: not a comparison of near-zero torques.
    let largest_torque = states
        .iter()
        .flat_map(|s| numbers(&s["inverse_dynamics"]))
        .fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(largest_torque > 10.0, "largest |tau| {largest_torque}");
    Check {
        failures: dynamics_disagreements(&load(true), &theirs),
    }
    .assert_none("dynamics without head");
}

#[test]
fn the_comparisons_would_catch_a_milligram() {
    // A 1 mg point mass 5 cm off the wrist flange: far below anything a user would notice,
    // far above the tolerance.
    let mut heavier = load(true);
    let com = Vector3::new(0.05, 0.0, 0.0);
    heavier
        .add_payload("right_hand", "probe", 1e-6, com, Matrix3::zeros())
        .unwrap();
    let dynamics = dynamics_disagreements(&heavier, &fixture("sawyer_no_head.json"));
    for what in [
        "inverse_dynamics",
        "mass_matrix",
        "gravity_torque",
        "forward_dynamics",
    ] {
        assert!(
            dynamics.iter().any(|f| f.contains(what)),
            "{what}: the milligram went unnoticed"
        );
    }
    let structure = structure_disagreements(&heavier, &variant(true));
    assert!(
        structure
            .iter()
            .any(|f| f.starts_with("body right_j6 mass")),
        "body right_j6's mass: the milligram went unnoticed in {structure:?}"
    );
}

#[test]
fn helper_links_have_tiny_valid_inertias() {
    let ours = load(false);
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
    let ours = load(false);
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
}
