//! Clamping, the quasi-static case ISO/TS 15066 worries about most: a sphere standing for a
//! chest, squeezed between two fingers that close on it from opposite sides. Each finger is
//! one contact patch and the obstacle's force is the largest patch force, so the two
//! forces, equal and opposite, do not cancel: the verdict fails at the patch force, and the
//! sum of the patches is twice it.
//!
//! The robot is written here: two prismatic fingers along x (no gravity along x), boxes of
//! 2 cm whose inner faces start at ±0.09 m, closing 6 cm each onto a sphere of 5 cm at the
//! origin: 2 cm of commanded penetration per finger, held by a stiff controller (60 rad/s).

use sim::{Scenario, Simulation};

const URDF: &str = r#"<robot name="pincer">
  <link name="base"/>
  <link name="left">
    <inertial><mass value="5.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.1 0 0"/><geometry><box size="0.02 0.1 0.1"/></geometry></collision>
  </link>
  <link name="right">
    <inertial><mass value="5.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.1 0 0"/><geometry><box size="0.02 0.1 0.1"/></geometry></collision>
  </link>
  <joint name="close_left" type="prismatic"><parent link="base"/><child link="left"/>
    <axis xyz="1 0 0"/><limit effort="100000" lower="-0.2" upper="0.2" velocity="5"/></joint>
  <joint name="close_right" type="prismatic"><parent link="left"/><child link="right"/>
    <axis xyz="-1 0 0"/><limit effort="100000" lower="-0.4" upper="0.4" velocity="5"/></joint>
</robot>
"#;

/// `close_right` is a child of `left`, so closing both by 6 cm is q = [0.06, 0.12].
fn scenario(dir: &std::path::Path) -> Scenario {
    let urdf = dir.join("pincer.urdf");
    std::fs::write(&urdf, URDF).unwrap();
    let text = format!(
        r#"
[robot]
urdf = "{}"
[trajectory]
q0 = [0.0, 0.0]
q1 = [0.06, 0.12]
t_start = 0.1
duration = 0.5
[scaling]
enabled = false
[controller]
natural_frequency = 60.0
[contact]
frame = "right"
[obstacle]
enabled = false
[collision]
links = "all"
[simulation]
duration = 1.5
[[obstacles]]
name = "chest"
shape = "sphere"
radius = 0.05
position = [0.0, 0.0, 0.0]
region = "chest"
"#,
        urdf.display()
    );
    let path = dir.join("pincer.toml");
    std::fs::write(&path, text).unwrap();
    Scenario::load(Some(&path), &[]).unwrap()
}

#[test]
fn a_sphere_squeezed_between_two_fingers_fails_at_the_patch_force() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path());
    let mut sim = Simulation::new(&sc).unwrap();
    // Per tick: the obstacle's force, the sum of its patches, and the vector sum of the
    // contact forces on it (what the verdict read before: it cancels).
    let mut samples = Vec::new();
    while !sim.finished() {
        let r = sim.tick();
        let o = &r.obstacles[0];
        samples.push((o.force, o.force_sum, r.force.norm()));
    }
    let summary = sim.summary();
    assert_eq!(summary.status, "ok");
    let chest = &summary.obstacles[0];
    assert_eq!(chest.name, "chest");
    assert_eq!(chest.verdict, "fail", "{chest:?}");
    assert_eq!(summary.iso_verdict, "fail");
    // Held clamped at the end: both fingers press, each with the same force.
    let &(force, sum, vector) = samples.last().unwrap();
    assert!(
        force > 140.0,
        "the squeeze is over the chest's 140 N: {force}"
    );
    assert!(
        (sum - 2.0 * force).abs() < 1e-6 * sum,
        "two equal patches: sum {sum}, largest {force}"
    );
    assert!(
        vector < 1e-3 * force,
        "the vector sum of the two opposite forces cancels: {vector} N against {force} N"
    );
    // The figures judged are the patch force's.
    let peak = samples.iter().map(|s| s.0).fold(0.0, f64::max);
    assert_eq!(chest.peak_contact_force, peak);
    assert_eq!(summary.peak_contact_force, peak);
    assert!(chest.max_mean_contact_force_0_5s > 140.0, "{chest:?}");
    assert!(chest.quasi_static_margin.unwrap() < 0.0);
    assert!(matches!(chest.link.as_deref(), Some("left" | "right")));
}
