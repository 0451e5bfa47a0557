//! Whole-arm contact: the shipped scenarios' behaviour (the ISO/TS 15066 verdict, isolation
//! of the contact link), the generalized force of a link contact against the Jacobian, the
//! load shared by a face's points, and energy conservation with the contact world present
//! but untouched.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use sim::collision::CollisionWorld;
use sim::{Scenario, Scene, Simulation, Summary};

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

fn run(name: &str, sets: &[&str]) -> Summary {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let sc = Scenario::load(Some(&scenario(name)), &sets).unwrap();
    Simulation::new(&sc).unwrap().run_to_end(|_, _| {}).unwrap()
}

fn verdict<'a>(s: &'a Summary, name: &str) -> &'a sim::iso::Verdict {
    s.obstacles.iter().find(|o| o.name == name).unwrap()
}

#[test]
fn a_forearm_in_the_elbows_way_fails_without_scaling_and_passes_with_it() {
    let off = run("forearm.toml", &["scaling.enabled=false"]);
    let on = run("forearm.toml", &[]);
    let (v_off, v_on) = (verdict(&off, "forearm"), verdict(&on, "forearm"));
    assert_eq!(v_off.region, "lower_arm");
    assert_eq!(v_off.verdict, "fail", "{v_off:?}");
    assert!(v_off.max_mean_contact_force_0_5s > 160.0, "{v_off:?}");
    assert_eq!(v_on.verdict, "pass", "{v_on:?}");
    assert!(v_on.peak_contact_force < 320.0 && v_on.max_mean_contact_force_0_5s < 160.0);
    assert!(
        v_on.peak_contact_force > 1.0,
        "the forearm is touched: {v_on:?}"
    );
    assert_eq!((off.iso_verdict, on.iso_verdict), ("fail", "pass"));
}

#[test]
fn isolation_names_the_contact_link_in_each_shipped_scenario() {
    for name in ["forearm.toml", "box_on_table.toml", "hand_into_wrist.toml"] {
        let s = run(name, &[]);
        let share = s.isolation_agreement.unwrap_or(0.0);
        assert!(s.isolation_contact_ticks > 200, "{name}: {s:?}");
        assert!(
            share >= 0.95,
            "{name}: isolation right in {share} of contact ticks"
        );
    }
}

#[test]
fn the_box_on_the_table_is_hit_and_objects_have_no_limit() {
    let s = run("box_on_table.toml", &["scaling.enabled=false"]);
    let b = verdict(&s, "box");
    assert!(b.peak_contact_force > 10.0, "{b:?}");
    assert_eq!((b.verdict, b.quasi_static_limit), ("no_limit", None));
    assert_eq!(s.iso_verdict, "no_limit");
}

#[test]
fn a_hand_moving_into_the_still_wrist_is_felt_only_once_it_arrives() {
    let s = run("hand_into_wrist.toml", &[]);
    let t = s.first_contact_time.unwrap();
    // The hand starts 0.2 m away and covers it between t = 1 s and 2 s.
    assert!(t > 1.0 && t < 2.0, "first contact at {t}");
    assert!(verdict(&s, "hand").peak_contact_force > 1.0);
}

/// A world of one obstacle on `model`, at the model's state `q`, and the scene that
/// places its obstacle.
fn world_with(model: &dynamics::Model, obstacle: &str, q: &[f64]) -> (CollisionWorld, Scene) {
    let text = format!("[obstacle]\nenabled = false\n{obstacle}");
    let sc = Scenario::from_toml_str(&text, "test.toml").unwrap();
    sc.validate().unwrap();
    (CollisionWorld::new(model, &sc, q).unwrap(), Scene::new(&sc))
}

fn seed_arm() -> dynamics::Model {
    let mut m = dynamics::Model::load("builtin:sawyer").unwrap();
    m.remove_body("head").unwrap();
    m
}

#[test]
fn a_link_contact_acts_through_the_jacobian_at_its_point() {
    let model = seed_arm();
    let q = [0.0, -1.18, 0.0, 2.18, 0.0, -1.0008, 3.3161];
    let v = [0.1, -0.2, 0.3, 0.1, -0.1, 0.2, 0.1];
    // A sphere pressed 5 mm into the forearm cylinder from above.
    let (mut w, scene) = world_with(
        &model,
        "[[obstacles]]\nname = \"s\"\nshape = \"sphere\"\nradius = 0.05\nposition = [0.377, 0.024, 0.55]\n",
        &q,
    );
    let mut data = dynamics::Data::new(&model);
    dynamics::frame_pose_at(&model, &mut data, &q, 0);
    let mut tau = [0.0; 7];
    w.evaluate(&model, &data, &v, &scene, 0.0, Some(&mut tau));
    let contacts = w.contacts().to_vec();
    assert!(!contacts.is_empty());
    let mut expect = nalgebra::DVector::<f64>::zeros(7);
    for c in &contacts {
        let link = &w.links[c.link];
        let frame_pose = dynamics::frame_pose_at(&model, &mut data, &q, link.frame);
        let local = frame_pose.inverse().transform_point(&c.point);
        let mut jac = nalgebra::Matrix6xX::zeros(7);
        dynamics::frame_jacobian(&model, &mut data, &q, link.frame, &local, &mut jac);
        let f6 = nalgebra::Vector6::new(c.force.x, c.force.y, c.force.z, 0.0, 0.0, 0.0);
        expect += jac.transpose() * f6;
        // The sphere is above the link: it pushes the link down.
        assert!(c.force.z < 0.0, "{c:?}");
    }
    for j in 0..7 {
        assert!(
            (tau[j] - expect[j]).abs() < 1e-9,
            "joint {j}: {} vs {}",
            tau[j],
            expect[j]
        );
    }
}

#[test]
fn a_box_face_on_a_plane_is_as_stiff_as_a_sphere_at_the_same_depth() {
    // Fixed shapes on a base link, 1 mm into a floor: the floor's force is k δ either way.
    let urdf = |geometry: &str, z: f64| {
        format!(
            "<robot name=\"r\"><link name=\"base\"><collision><origin xyz=\"0 0 {z}\"/>\
             <geometry>{geometry}</geometry></collision></link><link name=\"l1\">\
             <inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" \
             ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link><joint name=\"j\" type=\"revolute\">\
             <parent link=\"base\"/><child link=\"l1\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>"
        )
    };
    let floor = "[[obstacles]]\nname = \"floor\"\nshape = \"plane\"\nposition = [0, 0, 0]\n";
    let mut forces = Vec::new();
    for (geometry, z) in [
        ("<sphere radius=\"0.05\"/>", 0.049),
        ("<box size=\"0.3 0.2 0.1\"/>", 0.049),
    ] {
        let model = dynamics::Model::from_urdf_str(&urdf(geometry, z), "t.urdf", None).unwrap();
        let (mut w, scene) = world_with(&model, floor, &[0.0]);
        let mut data = dynamics::Data::new(&model);
        dynamics::frame_pose_at(&model, &mut data, &[0.0], 0);
        w.evaluate(&model, &data, &[0.0], &scene, 0.0, None);
        forces.push((w.contacts().len(), w.obstacle_forces()[0]));
    }
    // 1e5 N/m × 1 mm, at rest (no damping, no friction).
    assert_eq!(forces[0].0, 1);
    assert_eq!(forces[1].0, 4);
    for (_, f) in &forces {
        assert!((f - Vector3::new(0.0, 0.0, 100.0)).norm() < 1e-6, "{f:?}");
    }
}

#[test]
fn energy_is_conserved_with_the_contact_world_present_and_untouched() {
    let mut sc = Scenario::seed();
    sc.apply_set("obstacle.enabled=false").unwrap();
    sc.obstacles = Scenario::from_toml_str(
        "[[obstacles]]\nname = \"far\"\nshape = \"box\"\nsize = [0.2, 0.2, 0.2]\nposition = [5, 0, 0]\n",
        "t.toml",
    )
    .unwrap()
    .obstacles;
    let model = sim::load_model(&sc).unwrap();
    let hand = model.frame_id("right_hand").unwrap();
    let sphere = sim::Sphere::new(hand, &sc.contact);
    let hand =
        sim::collision::HandWall::new(&model, sphere, sim::ContactLaw::from(&sc.contact), false);
    let scene = sim::Scene::new(&sc);
    let world = CollisionWorld::new(&model, &sc, &sc.trajectory.q0).unwrap();
    let mut plant = sim::Plant::new(
        model,
        &sc.trajectory.q0,
        world.with_hand(hand),
        true,
        sim::JointFriction::new(&sc.plant, 7),
        sim::Integrator::Rk4,
        10,
    );
    plant.set_state(
        &sc.trajectory.q0,
        &[0.3, -0.2, 0.5, 0.1, -0.6, 0.4, 1.0],
        0.0,
    );
    let e0 = plant.energy();
    let mut drift: f64 = 0.0;
    for _ in 0..500 {
        plant.advance(&[0.0; 7], 1e-3, &scene);
        drift = drift.max((plant.energy() - e0).abs());
        assert!(plant.world().unwrap().contacts().is_empty());
    }
    assert!(drift < 1e-5, "energy drift {drift} J");
}

#[test]
fn isolation_is_judged_only_where_the_momentum_observer_runs() {
    // The seed's estimator alone: no residual to isolate from, so no share is given
    // (the hand touches the wall for most of the run).
    let seed = run("seed.toml", &[]);
    assert!(seed.peak_contact_force > 10.0);
    assert_eq!(seed.isolation_contact_ticks, 0);
    assert_eq!(seed.isolation_agreement, None);
    // The same run with the momentum observer: every contact tick is judged (by the
    // threshold rule alone, as there are no link shapes to refine it with).
    let observed = run("seed.toml", &["scaling.estimator=momentum"]);
    assert!(observed.isolation_contact_ticks > 1000);
    let share = observed.isolation_agreement.expect("judged");
    assert_eq!(Some(share), observed.isolation_agreement_threshold_rule);
    eprintln!(
        "seed with the momentum observer: isolated right in {share:.3} of {} ticks",
        observed.isolation_contact_ticks
    );
}

/// Every column of `a`'s log, by name, as `b` has it: bit for bit (NaN equal to NaN).
fn same_columns(a: &sim::Log, b: &sim::Log) {
    assert_eq!(a.rows(), b.rows());
    for name in a.columns() {
        let (x, y) = (a.series(name), b.series(name));
        let same = x
            .iter()
            .zip(&y)
            .all(|(p, q)| p.to_bits() == q.to_bits() || (p.is_nan() && q.is_nan()));
        assert!(same, "log column {name} differs");
    }
}

fn run_log(sc: &Scenario) -> sim::Log {
    let mut sim = Simulation::new(sc).unwrap();
    sim.run_to_end(|_, _| {}).unwrap();
    sim.log().clone()
}

#[test]
fn an_untouched_obstacle_anywhere_leaves_every_column_of_the_seed_as_it_was() {
    let seed = Scenario::seed();
    let alone = run_log(&seed);
    for (shape, at) in [
        ("shape = \"sphere\"\nradius = 0.1", "[3.0, 0.0, 0.5]"),
        (
            "shape = \"box\"\nsize = [0.2, 0.2, 0.2]",
            "[0.0, -2.0, 0.2]",
        ),
    ] {
        let mut sc = seed.clone();
        sc.obstacles = Scenario::from_toml_str(
            &format!("[[obstacles]]\nname = \"far\"\n{shape}\nposition = {at}\n"),
            "t.toml",
        )
        .unwrap()
        .obstacles;
        let with = run_log(&sc);
        // The log with the obstacle has its columns too (force_far, ...); every column of
        // the seed's, the estimates and the contact link included, is the seed's.
        same_columns(&alone, &with);
        assert!(with.columns().iter().any(|c| c == "force_far"));
        assert!(with.series("force_far").iter().all(|f| *f == 0.0));
    }
}

#[test]
fn a_reset_runs_the_forearm_again_from_row_0() {
    let sc = Scenario::load(Some(&scenario("forearm.toml")), &[]).unwrap();
    let first = run_log(&sc);
    let mut sim = Simulation::new(&sc).unwrap();
    sim.run_to_end(|_, _| {}).unwrap();
    sim.reset();
    sim.run_to_end(|_, _| {}).unwrap();
    same_columns(&first, sim.log());
}

/// Without the `[obstacle]` plane there is no wall to measure the hand's gap to: apart,
/// the penetration and the contact point are NaN (empty in log.csv), not −inf and the
/// origin; touching, they are the deepest contact's. The sphere's centre is the hand's.
#[test]
fn without_the_plane_the_gap_is_empty_until_a_link_touches() {
    let sc = Scenario::load(Some(&scenario("forearm.toml")), &[]).unwrap();
    assert!(!sc.obstacle.enabled);
    let mut sim = Simulation::new(&sc).unwrap();
    let (mut apart, mut touching) = (0, 0);
    while !sim.finished() {
        let r = sim.tick();
        assert!(
            r.sphere_centre.norm() > 0.1,
            "the hand sphere's centre is placed"
        );
        if r.contacts.is_empty() {
            assert!(r.penetration.is_nan() && r.contact_point.iter().all(|x| x.is_nan()));
            apart += 1;
        } else {
            let deepest = r.contacts.iter().map(|c| c.depth).fold(f64::MIN, f64::max);
            assert_eq!(r.penetration, deepest);
            assert!(r.contact_point.iter().all(|x| x.is_finite()));
            touching += 1;
        }
    }
    assert!(
        apart > 100 && touching > 100,
        "{apart} apart, {touching} touching"
    );
}

/// Issue 22: `self_collision = true` on a robot whose every pair of links is adjacent or
/// overlaps at q0 left out every pair without a word. It is a warning of the run now,
/// naming the overlapping pairs.
#[test]
fn self_collision_with_every_pair_excluded_is_a_warning_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    // Four links on one spot, each a 0.3 m ball: every pair overlaps at q0.
    let ball = r#"<collision><geometry><sphere radius="0.3"/></geometry></collision>"#;
    let link = |name: &str| {
        format!(
            r#"<link name="{name}"><inertial><mass value="1.0"/>
  <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>{ball}</link>"#
        )
    };
    let joint = |name: &str, parent: &str, child: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
  <origin xyz="0.05 0 0"/><axis xyz="0 0 1"/><limit effort="50" lower="-3" upper="3" velocity="5"/></joint>"#
        )
    };
    let urdf = format!(
        "<robot name=\"blob\"><link name=\"base\">{ball}</link>{}{}{}{}{}{}</robot>",
        link("a"),
        link("b"),
        link("c"),
        joint("j1", "base", "a"),
        joint("j2", "a", "b"),
        joint("j3", "b", "c"),
    );
    std::fs::write(dir.path().join("blob.urdf"), urdf).unwrap();
    let text = "[robot]\nurdf = \"blob.urdf\"\n[trajectory]\nq0 = [0.0, 0.0, 0.0]\n\
                q1 = [0.1, 0.0, 0.0]\nt_start = 0.0\nduration = 0.2\n[scaling]\nenabled = false\n\
                [contact]\nframe = \"c\"\n[obstacle]\nenabled = false\n[simulation]\n\
                duration = 0.05\n[collision]\nself_collision = true\n";
    let path = dir.path().join("blob.toml");
    std::fs::write(&path, text).unwrap();
    let sc = Scenario::load(Some(&path), &[]).unwrap();
    let sim = Simulation::new(&sc).unwrap();
    let note: Vec<&String> = sim
        .warnings()
        .iter()
        .filter(|w| w.contains("self_collision"))
        .collect();
    assert_eq!(note.len(), 1, "{:?}", sim.warnings());
    let w = note[0];
    assert!(
        w.contains("blob.toml: collision.self_collision: no pair of links is checked"),
        "{w}"
    );
    assert!(
        w.contains("3 pairs overlap at q0 (base–b, base–c, a–c) and 3 are adjacent"),
        "{w}"
    );
    // Off, nothing is said.
    let mut off = sc.clone();
    off.collision.self_collision = false;
    let sim = Simulation::new(&off).unwrap();
    assert!(sim.warnings().iter().all(|w| !w.contains("self_collision")));
}

#[test]
fn copies_of_a_world_share_its_model_and_keep_their_own_data() {
    let sc = Scenario::load(Some(&scenario("forearm.toml")), &[]).unwrap();
    let model = sim::load_model(&sc).unwrap();
    let plant_side = CollisionWorld::new(&model, &sc, &sc.trajectory.q0).unwrap();
    let mut estimator_side = plant_side.clone();
    // One model: the shapes and laws exist once, however many holders.
    assert!(std::sync::Arc::ptr_eq(
        plant_side.model(),
        estimator_side.model()
    ));
    // Data apart: placing the copy's obstacle 0.3 m up leaves the original where it was.
    let mut scene = Scene::new(&sc);
    scene.set_offset(0, Some(Vector3::new(0.0, 0.0, 0.3)), true);
    estimator_side.place_obstacles(&scene, 0.0);
    let (_, moved) = estimator_side.obstacle_pose(0);
    let (_, still) = plant_side.obstacle_pose(0);
    let start = Vector3::from(sc.obstacles[0].position);
    assert!((moved - start - Vector3::new(0.0, 0.0, 0.3)).norm() < 1e-12);
    assert!(still.norm() < 1e-12, "never placed: {still}");
}
