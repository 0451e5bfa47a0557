//! A robot whose meshes are COLLADA and OBJ (written here, `sim::mesh_file::samples`):
//! its collision hulls have the files' extents, its links touch an obstacle with those
//! hulls, its `package://` names are found through `robot.package_dirs`, and a colliding
//! link whose mesh cannot be read stops the run with one located line.

use std::path::Path;

use sim::collision::ShapeDesc;
use sim::mesh_file::samples::{write_mesh_arm, MeshArm, ARM_LINK_BOX};
use sim::{Scenario, Simulation};

/// The arm swept from straight along +x to 0.8 rad, through a sphere of 5 cm at 0.75 m
/// from the shoulder, 0.4 rad round: only `fore` (0.5 to 1.0 m out) can meet it.
fn scenario_text(arm: &MeshArm, extra: &str) -> String {
    format!(
        r#"
[robot]
urdf = "{urdf}"
package_dirs = ["pkgs"]
[trajectory]
q0 = [0.0, 0.0]
q1 = [0.8, 0.0]
t_start = 0.1
duration = 1.0
[scaling]
enabled = false
[contact]
frame = "tip"
[obstacle]
enabled = false
[simulation]
duration = 1.2
{extra}
[[obstacles]]
name = "ball"
shape = "sphere"
radius = 0.05
position = [{x}, {y}, 0.0]
"#,
        urdf = arm.urdf.display(),
        x = 0.75 * 0.4f64.cos(),
        y = 0.75 * 0.4f64.sin(),
    )
}

fn load(dir: &Path, arm: &MeshArm, extra: &str) -> Scenario {
    let path = dir.join("arm.toml");
    std::fs::write(&path, scenario_text(arm, extra)).unwrap();
    Scenario::load(Some(&path), &[]).unwrap()
}

/// Extent (m) of a hull's points along each axis of its frame, and their centre.
fn extent(desc: &ShapeDesc) -> ([f64; 3], [f64; 3]) {
    let ShapeDesc::Hull(points) = desc else {
        panic!("not a hull: {desc:?}")
    };
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (
        [0, 1, 2].map(|k| hi[k] - lo[k]),
        [0, 1, 2].map(|k| 0.5 * (hi[k] + lo[k])),
    )
}

#[test]
fn collada_and_obj_hulls_have_the_files_extents() {
    let dir = tempfile::tempdir().unwrap();
    let arm = write_mesh_arm(dir.path()).unwrap();
    let sc = load(dir.path(), &arm, "");
    // A URDF of the user's without remove_bodies: nothing is removed.
    assert_eq!(sc.robot.removed_bodies(), Vec::<String>::new());
    let sim = Simulation::new(&sc).unwrap();
    assert_eq!(sim.model().dof(), 2);
    let world = sim.collision_world().expect("links collide with the ball");
    let names: Vec<&str> = world.links.iter().map(|l| l.link.as_str()).collect();
    assert_eq!(names, ["upper", "fore"]);
    for l in &world.links {
        let (size, centre) = extent(&l.geom.desc);
        for k in 0..3 {
            // upper.dae is written in millimetres: its <unit> brings it to metres.
            assert!(
                (size[k] - ARM_LINK_BOX[k]).abs() < 1e-6,
                "{}: extent {size:?}",
                l.link
            );
            assert!(centre[k].abs() < 1e-6, "{}: centre {centre:?}", l.link);
        }
    }
}

#[test]
fn a_mesh_link_touches_an_obstacle_with_its_hull() {
    let dir = tempfile::tempdir().unwrap();
    let arm = write_mesh_arm(dir.path()).unwrap();
    let sc = load(dir.path(), &arm, "");
    let mut sim = Simulation::new(&sc).unwrap();
    let (mut peak, mut first_gap) = (0.0f64, None);
    while !sim.finished() {
        sim.tick();
        let world = sim.collision_world().unwrap();
        for c in world.contacts() {
            assert_eq!(world.links[c.link].link, "fore", "{c:?}");
            peak = peak.max(c.normal_force);
            if first_gap.is_none() && c.depth > 0.0 {
                // The point is on the link's surface: at the box's half width from the
                // fore link's axis (planar arm: elbow at 0.5 m along q0, axis at q0 + q1).
                let q = sim.q();
                let elbow = [0.5 * q[0].cos(), 0.5 * q[0].sin()];
                let along = [(q[0] + q[1]).cos(), (q[0] + q[1]).sin()];
                let rel = [c.point.x - elbow[0], c.point.y - elbow[1]];
                let across = (rel[0] * along[1] - rel[1] * along[0]).abs();
                first_gap = Some((across, c.depth));
            }
        }
    }
    assert!(sim.diverged().is_none());
    let (across, depth) = first_gap.expect("the fore link touches the ball");
    assert!(
        (across - 0.5 * ARM_LINK_BOX[1]).abs() < 1e-3 && depth < 1e-3,
        "contact at {across} m from the axis, {depth} m deep"
    );
    assert!(peak > 1.0, "peak normal force {peak} N");
}

#[test]
fn an_unreadable_mesh_on_a_colliding_link_is_one_located_line() {
    let dir = tempfile::tempdir().unwrap();
    let arm = write_mesh_arm(dir.path()).unwrap();
    let fore = arm.packages.join("arm_description/meshes/fore.obj");
    std::fs::write(&fore, "not an obj\n").unwrap();
    let sc = load(dir.path(), &arm, "");
    let e = Simulation::new(&sc).map(|_| ()).unwrap_err().to_string();
    assert!(!e.contains('\n'), "{e}");
    for part in [
        "arm.toml",
        "collision.links",
        "link \"fore\"",
        &fore.display().to_string(),
        "STL, OBJ and COLLADA",
        "leave the link out of collision.links",
    ] {
        assert!(e.contains(part), "lacks {part:?}: {e}");
    }
    // The link left out of collision.links, the same robot runs: the dynamics need no mesh.
    let sc = load(dir.path(), &arm, "[collision]\nlinks = [\"upper\"]\n");
    let sim = Simulation::new(&sc).unwrap();
    assert_eq!(sim.collision_world().unwrap().links.len(), 1);
}

#[test]
fn package_names_are_not_found_without_the_package_folder() {
    let dir = tempfile::tempdir().unwrap();
    let arm = write_mesh_arm(dir.path()).unwrap();
    let path = dir.path().join("arm.toml");
    let text = scenario_text(&arm, "").replace("package_dirs = [\"pkgs\"]\n", "");
    std::fs::write(&path, text).unwrap();
    let sc = Scenario::load(Some(&path), &[]).unwrap();
    let e = Simulation::new(&sc).map(|_| ()).unwrap_err().to_string();
    assert!(
        e.contains("mesh \"package://arm_description/meshes/upper.dae\" not found"),
        "{e}"
    );
    assert!(e.contains("--package-dir DIR or robot.package_dirs"), "{e}");
}
