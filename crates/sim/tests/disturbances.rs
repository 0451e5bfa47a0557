//! `[[disturbances]]` (issue 23): a force on a link at a point in the link's frame acts on
//! the plant as `J(p)ᵀ F`, checked against the frame Jacobian (a separate implementation
//! from the plant's walk over the joint twists), and the momentum observer's estimate
//! converges to it; bad entries are refused with the field named.

use nalgebra::{Matrix6xX, Vector3, Vector6};

const PUSH: &str = r#"disturbances = [{ link = "right_l4", point = [0.05, 0.02, 0.0], keyframes = [{ t = 0.0, force = [0.0, 15.0, -20.0] }, { t = 10.0, force = [0.0, 15.0, -20.0] }] }]"#;

fn still_arm(extra: &[&str]) -> sim::Scenario {
    // The arm holds q0 (q1 = q0), away from the wall (plane off).
    let mut sets: Vec<String> = vec![
        "trajectory.q1=[0.0, -1.18, 0.0, 2.18, 0.0, -1.0008, 3.3161]".into(),
        "obstacle.enabled=false".into(),
        "scaling.enabled=false".into(),
        PUSH.into(),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    sim::Scenario::load(None, &sets).unwrap()
}

/// `J(p)ᵀ F` at `q` by the frame Jacobian of right_l4's point.
fn jt_f(model: &dynamics::Model, q: &[f64], f: Vector3<f64>) -> (Vec<f64>, Vector3<f64>) {
    let mut data = dynamics::Data::new(model);
    let frame = model.frame_id("right_l4").unwrap();
    let local = Vector3::new(0.05, 0.02, 0.0);
    let mut jac = Matrix6xX::zeros(model.dof());
    dynamics::frame_jacobian(model, &mut data, q, frame, &local, &mut jac);
    let tau = jac.transpose() * Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0);
    let at = dynamics::frame_pose_at(model, &mut data, q, frame).transform_point(&local);
    (tau.iter().copied().collect(), at)
}

#[test]
fn a_push_acts_as_the_jacobian_transpose_of_its_force() {
    let sc = still_arm(&[]);
    let mut simulation = sim::Simulation::new(&sc).unwrap();
    let f = Vector3::new(0.0, 15.0, -20.0);
    for i in 0..=800 {
        let r = simulation.tick().clone();
        if i % 200 != 0 || i == 0 {
            continue;
        }
        let (expect, at) = jt_f(simulation.model(), &r.q, f);
        let scale = expect.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(scale > 1.0, "the push loads the joints ({scale} N·m)");
        // tau_ext_true is J(p)ᵀ F averaged over the period after t_i, while q moves a
        // little: equal to the Jacobian's at q_i within 1e-3 of the largest entry.
        for (j, (got, want)) in r.tau_ext_true.iter().zip(&expect).enumerate() {
            assert!(
                (got - want).abs() < 1e-3 * scale,
                "tick {i} joint {j}: {got} vs J^T F {want}"
            );
        }
        assert_eq!(r.pushes[0].0, f);
        assert!((r.pushes[0].1 - at).norm() < 1e-12, "the logged point");
    }
    let log = simulation.log();
    for c in [
        "push0_fx", "push0_fy", "push0_fz", "push0_px", "push0_py", "push0_pz",
    ] {
        assert!(log.column_index(c).is_some(), "{c} in log.csv");
    }
    assert_eq!(log.series("push0_fz")[100], -20.0);
}

#[test]
fn the_momentum_observer_converges_to_the_push() {
    let sc = still_arm(&["scaling.estimator=\"momentum\""]);
    let mut simulation = sim::Simulation::new(&sc).unwrap();
    let f = Vector3::new(0.0, 15.0, -20.0);
    let mut r = simulation.tick().clone();
    for _ in 0..1500 {
        r = simulation.tick().clone();
    }
    let (expect, _) = jt_f(simulation.model(), &r.q, f);
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let error: Vec<f64> = r.tau_ext.iter().zip(&expect).map(|(a, b)| a - b).collect();
    assert!(
        norm(&error) < 0.05 * norm(&expect),
        "estimate {:?} vs J^T F {expect:?}",
        r.tau_ext
    );
}

#[test]
fn a_bad_disturbance_is_refused_with_its_field() {
    let bad = |set: &str| {
        let sc = sim::Scenario::load(None, &[set.to_string()]);
        let e = match sc {
            Err(e) => e.to_string(),
            Ok(sc) => match sim::Simulation::new(&sc) {
                Err(e) => e.to_string(),
                Ok(_) => panic!("accepted: {set}"),
            },
        };
        assert!(!e.contains('\n'), "one line: {e}");
        e
    };
    let e = bad(
        r#"disturbances = [{ link = "right_l9", keyframes = [{ t = 0.0, force = [1.0, 0.0, 0.0] }] }]"#,
    );
    assert!(
        e.contains("disturbances[0].link") && e.contains("right_l9"),
        "{e}"
    );
    let e = bad(
        r#"disturbances = [{ link = "base", keyframes = [{ t = 0.0, force = [1.0, 0.0, 0.0] }] }]"#,
    );
    assert!(
        e.contains("disturbances[0].link") && e.contains("fixed"),
        "{e}"
    );
    let e = bad(
        r#"disturbances = [{ link = "right_l4", keyframes = [{ t = 1.0, force = [1.0, 0.0, 0.0] }, { t = 1.0, force = [1.0, 0.0, 0.0] }] }]"#,
    );
    assert!(e.contains("disturbances[0].keyframes[1].t"), "{e}");
    let e = bad(r#"disturbances = [{ link = "right_l4", forse = 1, keyframes = [] }]"#);
    assert!(e.contains("disturbances"), "{e}");
}

/// The log of `simulation` as (column, bits of every row), for exact comparison.
fn log_bits(simulation: &sim::Simulation) -> Vec<(String, Vec<u64>)> {
    let log = simulation.log();
    (log.columns().iter().enumerate())
        .map(|(i, c)| (c.clone(), log.column(i).map(f64::to_bits).collect()))
        .collect()
}

#[test]
fn a_live_grab_is_logged_and_replayed_bit_for_bit_from_per_tick_keyframes() {
    // The seed (scaling on, the hand towards the wall); at 0.3 s a viewer adds an entry on
    // right_l4 and pulls it with a 400 N/m spring towards a point 8 cm off for 0.4 s.
    let sc = sim::Scenario::seed();
    let mut live = sim::Simulation::new(&sc).unwrap();
    let point = [0.05, 0.0, 0.02];
    for _ in 0..300 {
        live.tick();
    }
    let k = live.add_disturbance("right_l4", point).unwrap();
    assert_eq!(k, 0);
    let start = live.record().pushes[k].1;
    let target = start + Vector3::new(0.0, 0.08, -0.03);
    let grab = sim::Grab {
        entry: k,
        target,
        stiffness: 400.0,
    };
    live.set_grab(Some(grab)).unwrap();
    let mut keyframes = Vec::new();
    for _ in 0..400 {
        let r = live.tick();
        let (f, p) = r.pushes[k];
        // The spring at the tick's state.
        assert_eq!(f, 400.0 * (target - p));
        keyframes.push(sim::scenario::ForceKeyframe {
            t: r.t,
            force: [f.x, f.y, f.z],
        });
    }
    live.set_grab(None).unwrap();
    for _ in 0..500 {
        live.tick();
    }
    assert!(keyframes[0].force[1] > 25.0, "{:?}", keyframes[0]);
    let log = live.log();
    assert_eq!(log.rows(), 1200);
    let fy = log.series("push0_fy");
    assert!(fy[..300].iter().chain(&fy[700..]).all(|&f| f == 0.0));
    assert!(fy[300..700].iter().all(|&f| f > 0.0));
    // The observer sees the pull: ‖τ̂ext‖ well above its value before the grab.
    let tau = log.series("tau_ext_norm");
    assert!(
        tau[650] > 2.0 * tau[299].max(0.5),
        "τ̂ext {} before, {} while pulled",
        tau[299],
        tau[650]
    );

    // A run of the scenario with the entry and those keyframes from the start.
    let mut replayed = sc.clone();
    replayed.disturbances = vec![sim::scenario::DisturbanceSpec {
        link: "right_l4".into(),
        point,
        keyframes,
    }];
    let text = toml::to_string(&replayed).unwrap();
    let replayed: sim::Scenario = toml::from_str(&text).unwrap();
    let mut again = sim::Simulation::new(&replayed).unwrap();
    for _ in 0..1200 {
        again.tick();
    }
    let (a, b) = (log_bits(&live), log_bits(&again));
    assert_eq!(
        a.iter().map(|c| &c.0).collect::<Vec<_>>(),
        b.iter().map(|c| &c.0).collect::<Vec<_>>()
    );
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        let first = x.iter().zip(y).position(|(p, q)| p != q);
        assert!(first.is_none(), "{name} differs from row {first:?} on");
    }
}

#[test]
fn a_bad_grab_is_refused_in_one_line() {
    let mut simulation = sim::Simulation::new(&sim::Scenario::seed()).unwrap();
    let e = simulation
        .add_disturbance("right_l9", [0.0; 3])
        .unwrap_err();
    assert!(e.to_string().contains("right_l9"), "{e}");
    let e = simulation.add_disturbance("base", [0.0; 3]).unwrap_err();
    assert!(e.to_string().contains("fixed"), "{e}");
    let grab = |entry, stiffness| sim::Grab {
        entry,
        target: Vector3::zeros(),
        stiffness,
    };
    let e = simulation.set_grab(Some(grab(0, 100.0))).unwrap_err();
    assert!(e.contains("no disturbance 0"), "{e}");
    let k = simulation.add_disturbance("right_l4", [0.0; 3]).unwrap();
    let e = simulation.set_grab(Some(grab(k, f64::NAN))).unwrap_err();
    assert!(e.contains("stiffness") && !e.contains('\n'), "{e}");
    simulation.set_grab(Some(grab(k, 100.0))).unwrap();
}
