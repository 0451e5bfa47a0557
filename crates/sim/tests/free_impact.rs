//! A free impact against the two-body model of ISO/TS 15066 Annex A: a ram of known mass
//! m_R, motors off, runs at v into a body part that is `support = "free"` (a mass m_H on a
//! soft support), through an undamped contact of the region's K. The two-body model
//! predicts the peak force F = v √(μ K) with μ = (1/m_R + 1/m_H)⁻¹, the energy stored at
//! the peak E = F²/(2K) = ½ μ v², and (the contact being elastic) the body leaving at
//! 2 m_R v / (m_R + m_H). A clamped body part is the limit m_H → ∞: F = v √(m_R K).
//!
//! The robot is written here: one prismatic joint along x (no gravity along it), a link of
//! 4 kg whose collision sphere (3 cm) starts 2 cm from a hand (a sphere of 5 cm, region
//! `hands_fingers`: K = 75 N/mm, m_H = 0.6 kg by Annex A). The arm's own reflected mass
//! along x is then its link mass, exactly.

use nalgebra::Vector3;
use sim::collision::HandWall;
use sim::collision::{CollisionWorld, Other};
use sim::contact::{ContactLaw, Sphere};
use sim::{Integrator, JointFriction, Plant, Scenario};

const URDF: &str = r#"<robot name="ram">
  <link name="base"/>
  <link name="ram">
    <inertial><mass value="4.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <joint name="push" type="prismatic"><parent link="base"/><child link="ram"/>
    <axis xyz="1 0 0"/><limit effort="1000" lower="-1" upper="1" velocity="5"/></joint>
</robot>
"#;

const M_R: f64 = 4.0;
/// Speed of the ram at impact (m/s).
const V: f64 = 0.5;

fn scenario(dir: &std::path::Path, support: &str) -> Scenario {
    let urdf = dir.join("ram.urdf");
    std::fs::write(&urdf, URDF).unwrap();
    let text = format!(
        r#"
[robot]
urdf = "{}"
[trajectory]
q0 = [0.0]
q1 = [0.1]
[contact]
frame = "ram"
[obstacle]
enabled = false
[[obstacles]]
name = "hand"
shape = "sphere"
radius = 0.05
position = [0.1, 0.0, 0.0]
region = "hands_fingers"
support = "{support}"
"#,
        urdf.display()
    );
    let path = dir.join("ram.toml");
    std::fs::write(&path, text).unwrap();
    Scenario::load(Some(&path), &[]).unwrap()
}

/// What a run of the ram gives: the peak contact force (N), and at the end the hand's
/// velocity along x (m/s) and the ram's (m/s).
struct Impact {
    peak: f64,
    hand_speed: f64,
    ram_speed: f64,
}

fn impact(support: &str) -> Impact {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), support);
    let model = sim::load_model(&sc).unwrap();
    let world = CollisionWorld::new(&model, &sc, &[0.0]).unwrap();
    let frame = model.frame_id("ram").unwrap();
    let sphere = Sphere {
        frame,
        offset: Vector3::zeros(),
        radius: 0.03,
    };
    // No wall: the hand sphere touches nothing, the ram's own shape meets the obstacle.
    let hand = HandWall::new(&model, sphere, ContactLaw::from(&sc.contact), false);
    let mut plant = Plant::new(
        model,
        &[0.0],
        world.with_hand(hand),
        true,
        JointFriction::new(&sc.plant, 1),
        Integrator::Rk4,
        1,
    );
    plant.set_state(&[0.0], &[V], 0.0);
    // Motors off: u = 0 throughout. 10 µs steps resolve the impact (half-period
    // π √(μ/K) ≈ 8 ms) with some 800 steps.
    let h = 1e-5;
    let scene = sim::Scene::new(&sc);
    let mut peak: f64 = 0.0;
    // The speeds as the contact ends (the first step apart after the peak).
    let mut after = None;
    for k in 0..10_000 {
        plant.step(&[0.0], h, &scene);
        plant.sense(&scene, (k + 1) as f64 * h);
        let w = plant.world().unwrap();
        let f: f64 = w
            .contacts()
            .iter()
            .filter(|c| c.other == Other::Obstacle(0))
            .map(|c| c.normal_force)
            .sum();
        peak = peak.max(f);
        if peak > 0.0 && f == 0.0 {
            let hand = w.free_state(0).velocity.x;
            after = Some((hand, plant.v()[0]));
            break;
        }
    }
    let (hand_speed, ram_speed) = after.expect("the ram hit the hand and came off it");
    Impact {
        peak,
        hand_speed,
        ram_speed,
    }
}

fn close(what: &str, got: f64, expected: f64, tol: f64) {
    let rel = (got - expected).abs() / expected.abs();
    println!(
        "{what}: {got:.4} against {expected:.4} ({:.2} %)",
        100.0 * rel
    );
    assert!(
        rel <= tol,
        "{what}: {got:.4} against {expected:.4} ({:.2} %)",
        100.0 * rel
    );
}

#[test]
fn a_free_body_part_takes_the_two_body_models_peak() {
    let body = sim::iso::Region::HandsFingers.body_model().unwrap();
    let (k, m_h) = (body.stiffness, body.mass);
    let mu = 1.0 / (1.0 / M_R + 1.0 / m_h);
    let expected = V * (mu * k).sqrt();
    assert!((expected - body.impact_force(M_R, V)).abs() < 1e-9);
    let free = impact("free");
    close("peak force, free", free.peak, expected, 0.03);
    // The energy stored at the peak is the reduced mass's kinetic energy.
    close(
        "energy at the peak F²/(2K)",
        free.peak * free.peak / (2.0 * k),
        0.5 * mu * V * V,
        0.06,
    );
    // After the elastic contact the hand leaves at 2 m_R v / (m_R + m_H) and the ram goes on
    // at (m_R − m_H) v / (m_R + m_H): momentum and energy kept, but for the support's
    // damper (2 m_H ω ≈ 7.5 N·s/m at 1 Hz), which over the 8 ms of contact takes about 3 %
    // of the hand's momentum.
    close(
        "hand's speed after",
        free.hand_speed,
        2.0 * M_R * V / (M_R + m_h),
        0.05,
    );
    close(
        "ram's speed after",
        free.ram_speed,
        (M_R - m_h) * V / (M_R + m_h),
        0.03,
    );
}

#[test]
fn a_clamped_body_part_takes_the_whole_reflected_mass() {
    let k = sim::iso::Region::HandsFingers
        .body_model()
        .unwrap()
        .stiffness;
    let clamped = impact("clamped");
    close(
        "peak force, clamped",
        clamped.peak,
        V * (M_R * k).sqrt(),
        0.03,
    );
    assert_eq!(clamped.hand_speed, 0.0);
    // The ram bounces back at the speed it came (an undamped contact).
    close("ram's speed after", -clamped.ram_speed, V, 0.03);
}
