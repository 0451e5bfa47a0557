#![allow(clippy::needless_range_loop)]
//! The behaviours issue 3 asks for, on the seed scenario (scenario.md §9).

use sim::{EstimatorKind, Scenario, Simulation, Summary};

fn run(sets: &[&str]) -> (Simulation, Summary) {
    let mut sc = Scenario::seed();
    for s in sets {
        sc.apply_set(s).unwrap();
    }
    let mut sim = Simulation::new(&sc).unwrap();
    let summary = sim.run_to_end(|_, _| {}).unwrap();
    (sim, summary)
}

/// Largest x the hand's sphere reaches along the quintic (the wall is across x).
fn reach_x() -> f64 {
    let sc = Scenario::seed();
    let model = sim::load_model(&sc).unwrap();
    let mut data = dynamics::Data::new(&model);
    let hand = model.frame_id("right_hand").unwrap();
    let traj = control::Quintic::new(&sc.trajectory.q0, &sc.trajectory.q1, 0.5, 3.0).unwrap();
    let mut d = control::Desired::zeros(7);
    (0..=400)
        .map(|k| {
            traj.path(k as f64 * 0.01, &mut d);
            dynamics::frame_pose_at(&model, &mut data, &d.q, hand)
                .translation
                .x
                + 0.03
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn free_motion_tracks_with_tiny_error() {
    let (sim, s) = run(&["obstacle.point=[5.0, 0, 0]"]);
    assert_eq!(s.first_contact_time, None);
    let log = sim.log();
    let mut worst: f64 = 0.0;
    for j in log.joint_names() {
        let q = log.series(&format!("q_{j}"));
        let qd = log.series(&format!("q_des_{j}"));
        for (a, b) in q.iter().zip(&qd) {
            worst = worst.max((a - b).abs());
        }
    }
    assert!(worst < 1e-3, "largest tracking error {worst} rad");
    assert!(s.final_joint_error < 1e-4, "{}", s.final_joint_error);
    assert!((s.final_time_stamp - 4.999).abs() < 1e-9);
}

#[test]
fn scaling_off_presses_with_about_90_newtons() {
    let (_, s) = run(&["scaling.enabled=false"]);
    let first = s.first_contact_time.unwrap();
    assert!((1.3..1.5).contains(&first), "first contact {first}");
    assert!(
        (150.0..260.0).contains(&s.peak_contact_force),
        "peak {}",
        s.peak_contact_force
    );
    assert!(
        (80.0..100.0).contains(&s.final_contact_force),
        "final {}",
        s.final_contact_force
    );
    assert_eq!(s.final_fs, 1.0);
}

#[test]
fn scaling_on_settles_under_20_newtons_and_stops_the_time_stamp() {
    let (sim, s) = run(&[]);
    assert!(
        (150.0..260.0).contains(&s.peak_contact_force),
        "peak {}",
        s.peak_contact_force
    );
    assert!(
        s.final_contact_force < 20.0,
        "final {}",
        s.final_contact_force
    );
    assert!(s.final_time_stamp < 2.0, "final s {}", s.final_time_stamp);
    // Settled: over the last second the force stays under 20 N and s barely moves.
    let log = sim.log();
    let (t, f, st) = (log.series("t"), log.series("normal_force"), log.series("s"));
    let last: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= 4.0).collect();
    assert!(last.iter().all(|&i| f[i] < 20.0));
    let ds = st[*last.last().unwrap()] - st[last[0]];
    assert!(ds.abs() < 0.05, "s moved {ds} in the last second");
}

#[test]
fn wall_moved_away_lets_the_arm_finish_at_q1() {
    let x = reach_x() + 0.05;
    let (_, s) = run(&[&format!("obstacle.point=[{x}, 0, 0]")]);
    assert_eq!(s.first_contact_time, None, "wall at {x}");
    assert!(s.final_joint_error < 1e-4, "{}", s.final_joint_error);
    assert!((s.final_time_stamp - 4.999).abs() < 1e-9);
}

#[test]
fn wall_pushed_towards_the_arm_reverses_the_time_stamp() {
    let (sim, s) = run(&[
        "scaling.tau_low=1",
        "scaling.tau_stop=3",
        "obstacle.keyframes=[{t=2.0, point=[0.75,0,0]}, {t=3.0, point=[0.68,0,0]}]",
    ]);
    let log = sim.log();
    let (t, fs, st) = (log.series("t"), log.series("fs"), log.series("s"));
    let min_fs = fs.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(min_fs < -0.1, "fs never clearly negative: {min_fs}");
    // The time stamp runs backwards while the wall advances.
    let i2 = t.iter().position(|&x| x >= 2.0).unwrap();
    let peak = st[..=i2].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let low = st[i2..].iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(peak - low > 0.05, "s went back only {} s", peak - low);
    assert!(s.final_time_stamp < peak);
}

/// RMS of the difference of two per-joint column groups over ticks with t in [t0, t1].
fn rms_error(sim: &Simulation, a: &str, b: &str, t0: f64, t1: f64) -> (f64, f64) {
    let log = sim.log();
    let t = log.series("t");
    let (mut err, mut norm, mut n) = (0.0, 0.0, 0);
    for j in log.joint_names() {
        let (x, y) = (
            log.series(&format!("{a}_{j}")),
            log.series(&format!("{b}_{j}")),
        );
        for i in (0..t.len()).filter(|&i| t[i] >= t0 && t[i] <= t1) {
            err += (x[i] - y[i]).powi(2);
            norm += y[i].powi(2);
            n += 1;
        }
    }
    ((err / n as f64).sqrt(), (norm / n as f64).sqrt())
}

#[test]
fn momentum_observer_tracks_the_true_external_torque_the_seed_estimate_does_not() {
    // Scaling off: the arm presses steadily, the best case for any estimator.
    let (sim, _) = run(&["scaling.enabled=false", "scaling.estimator=momentum"]);
    assert_eq!(sim.live_settings().estimator, EstimatorKind::Momentum);
    let (obs_err, scale) = rms_error(&sim, "tau_ext", "tau_true", 2.5, 5.0);
    let (seed_err, _) = rms_error(&sim, "tau_seed", "tau_true", 2.5, 5.0);
    assert!(scale > 5.0, "true external torque is {scale} N·m RMS");
    assert!(
        obs_err < 0.05 * scale,
        "observer error {obs_err} vs {scale}"
    );
    assert!(
        seed_err > 0.5 * scale,
        "seed error only {seed_err} vs {scale}"
    );
    // Free motion: the observer reads (close to) zero.
    let (sim, _) = run(&["obstacle.point=[5.0, 0, 0]", "scaling.estimator=momentum"]);
    let m = sim
        .log()
        .series("tau_ext_norm")
        .into_iter()
        .fold(0.0, f64::max);
    assert!(m < 0.05, "observer in free motion {m} N·m");
}

#[test]
fn momentum_estimator_also_keeps_the_force_small() {
    let (_, s) = run(&["scaling.estimator=momentum"]);
    assert!(
        s.final_contact_force < 20.0,
        "final {}",
        s.final_contact_force
    );
    assert!(s.final_time_stamp < 2.0);
}

#[test]
fn plant_conserves_energy_without_contact_or_torque() {
    let mut sc = Scenario::seed();
    sc.apply_set("obstacle.point=[5.0, 0, 0]").unwrap();
    let model = sim::load_model(&sc).unwrap();
    let hand = model.frame_id("right_hand").unwrap();
    let sphere = sim::Sphere::new(hand, &sc.contact);
    // The wall on but 5 m away: the hand sphere is evaluated and touches nothing.
    let hand =
        sim::collision::HandWall::new(&model, sphere, sim::ContactLaw::from(&sc.contact), true);
    let scene = sim::Scene::new(&sc);
    let mut plant = sim::Plant::new(
        model,
        &sc.trajectory.q0,
        sim::collision::CollisionWorld::empty().with_hand(hand),
        false,
        sim::JointFriction::new(&sc.plant, 7),
        sim::Integrator::Rk4,
        10,
    );
    // Falling from q0 with a spin, u = 0: kinetic and potential energy trade places.
    plant.set_state(
        &sc.trajectory.q0,
        &[0.5, -0.3, 0.8, 0.2, -1.0, 0.6, 2.0],
        0.0,
    );
    let e0 = plant.energy();
    let (mut drift, mut ke_max): (f64, f64) = (0.0, 0.0);
    let u = [0.0; 7];
    for _ in 0..1000 {
        plant.advance(&u, 1e-3, &scene);
        let e = plant.energy();
        drift = drift.max((e - e0).abs());
        let pe = {
            let m = plant.model().clone();
            let mut d = dynamics::Data::new(&m);
            dynamics::potential_energy(&m, &mut d, plant.q())
        };
        ke_max = ke_max.max(e - pe);
    }
    assert!(ke_max > 1.0, "the arm should move: {ke_max} J");
    assert!(
        drift / ke_max < 1e-6,
        "energy drift {drift} J of {ke_max} J"
    );
}

#[test]
fn reset_replays_the_same_run_and_live_setters_take_effect() {
    let mut sc = Scenario::seed();
    sc.apply_set("simulation.duration=2.0").unwrap();
    let mut sim = Simulation::new(&sc).unwrap();
    let first = sim.run_to_end(|_, _| {}).unwrap();
    sim.reset();
    assert_eq!(sim.ticks_done(), 0);
    assert!(sim.log().is_empty());
    let again = sim.run_to_end(|_, _| {}).unwrap();
    assert_eq!(first.final_time_stamp, again.final_time_stamp);
    assert_eq!(first.peak_contact_force, again.peak_contact_force);

    // Live: wall moved 0.5 m away and scaling off at once; the arm then finishes freely.
    sim.reset();
    sim.set_plane_offset(-0.5);
    assert!((sim.plane().point.x - 1.25).abs() < 1e-12);
    sim.set_scaling_enabled(false);
    assert!(sim.set_gains(-1.0, 1.0).is_err());
    assert!(sim.set_scaling_thresholds(3.0, 1.0).is_err());
    sim.set_gains(12.0, 1.0).unwrap();
    let s = sim.run_to_end(|_, _| {}).unwrap();
    assert_eq!(s.first_contact_time, None);
    assert!((sim.record().s - 1.999).abs() < 1e-9);
}

#[test]
fn live_settings_apply_whole_or_not_at_all_and_survive_a_rebuild() {
    let mut sim = Simulation::new(&Scenario::seed()).unwrap();
    let before = sim.live_settings();
    assert!(before.scaling_enabled);
    assert_eq!(before.plane_offset, None);
    let mut wanted = before.clone();
    wanted.scaling_enabled = false;
    wanted.natural_frequency = 12.0;
    wanted.tau_low = 1.0;
    wanted.tau_stop = 3.0;
    wanted.estimator = EstimatorKind::Momentum;
    wanted.plane_offset = Some(-0.1);
    // One bad value refuses the whole set: nothing changes.
    let mut bad = wanted.clone();
    bad.tau_stop = 0.5;
    assert!(sim.apply_live(&bad).is_err());
    assert_eq!(sim.live_settings(), before);
    sim.apply_live(&wanted).unwrap();
    assert_eq!(sim.live_settings(), wanted);
    // A loop rebuilt from the scenario (the GUI after a failure) takes them back.
    let mut rebuilt = Simulation::new(&Scenario::seed()).unwrap();
    rebuilt.apply_live(&sim.live_settings()).unwrap();
    assert_eq!(rebuilt.live_settings(), wanted);
    assert!((rebuilt.plane().point.x - 0.85).abs() < 1e-12);
}

#[test]
fn a_diverging_run_stops_at_the_bad_tick_and_says_why() {
    let mut sc = Scenario::seed();
    sc.apply_set("controller.natural_frequency=1e4").unwrap();
    let mut sim = Simulation::new(&sc).unwrap();
    let d = sim.run_to_end(|_, _| {}).unwrap_err();
    assert!(sim.finished());
    assert!(sim.ticks_done() < sim.total_ticks());
    assert!(
        (d.t - (sim.ticks_done() - 1) as f64 * 1e-3).abs() < 1e-12,
        "{d:?}"
    );
    assert!(d.to_string().contains("diverged"), "{d}");
    let ticks = sim.ticks_done();
    sim.tick();
    assert_eq!(sim.ticks_done(), ticks, "a diverged run does not tick on");
}

#[test]
fn every_shipped_scenario_loads_and_builds() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let sc = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
            Simulation::new(&sc).unwrap_or_else(|e| panic!("{e}"));
            count += 1;
        }
    }
    assert!(count >= 4, "{count} scenarios");
}

#[test]
fn moving_wall_scenario_lets_the_arm_finish_after_the_wall_leaves() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/moving_wall.toml"
    );
    let sc = Scenario::from_file(path).unwrap();
    let mut sim = Simulation::new(&sc).unwrap();
    let s = sim.run_to_end(|_, _| {}).unwrap();
    assert!(s.first_contact_time.is_some());
    assert_eq!(s.final_contact_force, 0.0);
    assert!(s.final_joint_error < 1e-3, "{}", s.final_joint_error);
}

#[test]
fn seed_reference_mode_and_semi_implicit_euler_also_keep_the_force_small() {
    // The seed reference ignores ṡ, so its estimate has none of the damping the scaled
    // reference's has: the second_order law needs bandwidth >= 40 rad/s with it and the
    // default 10 rad/s leaves a slow oscillation of s (docs/reaction_law.md). The seed's
    // own law, linear, is its pair.
    for sets in [
        &["scaling.reference=seed", "scaling.law=linear"][..],
        &["scaling.reference=seed", "scaling.bandwidth=40"][..],
        &["simulation.integrator=semi_implicit_euler"][..],
    ] {
        let set = sets.join(" ");
        let (_, s) = run(sets);
        assert!(
            s.final_contact_force < 20.0,
            "{set}: final {}",
            s.final_contact_force
        );
        assert!(s.final_time_stamp < 2.0, "{set}: s {}", s.final_time_stamp);
    }
}

/// Any URDF arm works: a planar two-link arm from a file next to the scenario (relative
/// path), its own frame, q0 and q1.
#[test]
fn a_scenario_can_name_another_robot() {
    let dir = tempfile::tempdir().unwrap();
    let link = |name: &str| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="0.25 0 0"/><mass value="1.0"/>
               <inertia ixx="0.01" iyy="0.03" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial></link>"#
        )
    };
    let urdf = format!(
        r#"<robot name="two_link">
  <link name="base"/>{}{}<link name="tip"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit effort="50" lower="-3" upper="3" velocity="5"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit effort="50" lower="-3" upper="3" velocity="5"/></joint>
  <joint name="tip_fixed" type="fixed"><parent link="fore"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
</robot>"#,
        link("upper"),
        link("fore")
    );
    std::fs::write(dir.path().join("two_link.urdf"), urdf).unwrap();
    let scenario = r#"
[robot]
urdf = "two_link.urdf"
remove_bodies = []
[trajectory]
q0 = [0.0, 1.5]
q1 = [0.8, 0.2]
t_start = 0.2
duration = 1.0
[contact]
frame = "tip"
[obstacle]
point = [5.0, 0.0, 0.0]
[simulation]
duration = 1.5
"#;
    let path = dir.path().join("arm.toml");
    std::fs::write(&path, scenario).unwrap();
    let sc = Scenario::from_file(&path).unwrap();
    let mut sim = Simulation::new(&sc).unwrap();
    let s = sim.run_to_end(|_, _| {}).unwrap();
    assert_eq!(sim.model().dof(), 2);
    assert_eq!(s.joint_names, vec!["shoulder", "elbow"]);
    assert!(s.final_joint_error < 1e-4, "{}", s.final_joint_error);
}

/// An unknown payload on the hand: the controller's model lacks it, so the arm sags off q1
/// and the seed's estimator reads the model error as an external torque. At rest the plant
/// receives u = G_plant(q) and the estimate is u − ID(q1, 0, 0) = G_plant(q) − G_ctrl(q1).
#[test]
fn unknown_payload_is_seen_as_external_torque() {
    // Scaling on, the seed's estimate of this model error stops the motion as if the arm
    // had hit something, though nothing is touched.
    let away = "obstacle.point=[5.0, 0, 0]";
    let payload = [
        "plant.payload_mass=2.0",
        "plant.payload_offset=[0, 0, 0.05]",
    ];
    let (_, fooled) = run(&[away, payload[0], payload[1]]);
    assert_eq!(fooled.first_contact_time, None);
    assert!(
        fooled.final_time_stamp < 3.0,
        "time stamp {}",
        fooled.final_time_stamp
    );

    // Scaling off, the arm completes the motion and rests near q1.
    let off = "scaling.enabled=false";
    let (clean, s0) = run(&[away, off]);
    let (loaded, s1) = run(&[away, off, payload[0], payload[1]]);
    assert!(
        s1.final_joint_error > 10.0 * s0.final_joint_error.max(1e-6),
        "{} vs {}",
        s1.final_joint_error,
        s0.final_joint_error
    );
    let last = |sim: &Simulation, g: &str| -> Vec<f64> {
        sim.log()
            .joint_names()
            .iter()
            .map(|j| *sim.log().series(&format!("{g}_{j}")).last().unwrap())
            .collect()
    };
    let est0 = last(&clean, "tau_ext");
    assert!(
        est0.iter().map(|x| x * x).sum::<f64>().sqrt() < 0.05,
        "{est0:?}"
    );

    let sc = Scenario::seed();
    let model = sim::load_model(&sc).unwrap();
    let mut heavy = model.clone();
    heavy
        .add_payload(
            "right_hand",
            "p",
            2.0,
            nalgebra::Vector3::new(0.0, 0.0, 0.05),
            nalgebra::Matrix3::zeros(),
        )
        .unwrap();
    let q = loaded.q().to_vec();
    let q1 = sc.trajectory.q1.clone();
    let g_ctrl = dynamics::gravity_torque(&model, &mut dynamics::Data::new(&model), &q1).clone();
    let g_plant = dynamics::gravity_torque(&heavy, &mut dynamics::Data::new(&heavy), &q).clone();
    let expected = g_plant - g_ctrl;
    let est1 = nalgebra::DVector::from_vec(last(&loaded, "tau_ext"));
    assert!(
        expected.norm() > 1.0,
        "the payload weighs on the joints: {expected}"
    );
    assert!(
        (&est1 - &expected).norm() < 0.05 * expected.norm(),
        "estimate {est1} vs {expected}"
    );
}
