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
