//! The reaction strategies of issue 9 on the closed loop, on the built-in Sawyer (the seed)
//! and on a second arm (the UR5 of the user guide): what each promises, measured from the
//! log and the summary.

use std::path::Path;

use sim::{Scenario, Simulation, Summary};

fn run(mut sc: Scenario, sets: &[&str]) -> (Simulation, Summary) {
    for s in sets {
        sc.apply_set(s).unwrap();
    }
    let mut sim = Simulation::new(&sc).unwrap();
    let summary = sim.run_to_end(|_, _| {}).unwrap();
    (sim, summary)
}

fn ur5() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/guide/ur5_wall.toml");
    Scenario::from_file(path).unwrap()
}

fn arms() -> [(&'static str, Scenario); 2] {
    [("sawyer", Scenario::seed()), ("ur5", ur5())]
}

/// Reaction within a few ticks of the first contact (the estimate needs one period).
fn detection_delay(s: &Summary) -> f64 {
    s.first_reaction_time.unwrap() - s.first_contact_time.unwrap()
}

#[test]
fn stop_brings_the_time_stamp_to_rest_at_the_rate_limit_and_holds() {
    for (arm, sc) in arms() {
        let (sim, s) = run(sc, &["reaction.strategy=stop"]);
        assert!(detection_delay(&s) < 0.02, "{arm}: {s:?}");
        let log = sim.log();
        let (t, fs, st) = (log.series("t"), log.series("fs"), log.series("s"));
        let t0 = s.first_reaction_time.unwrap();
        // fs falls from 1 to 0 at rate·Δt = 0.02 per tick: at rest 50 ms later, for good.
        let rest = t0 + 0.05 + 2e-3;
        for i in 0..t.len() {
            if t[i] >= rest {
                assert_eq!(fs[i], 0.0, "{arm}: fs {} at t {}", fs[i], t[i]);
                assert_eq!(st[i], s.final_time_stamp);
            }
        }
        assert!(
            s.final_joint_error > 0.1,
            "{arm}: the task is not completed"
        );
    }
}

#[test]
fn reflex_retreats_along_the_path_and_leaves_the_contact() {
    for (arm, sc) in arms() {
        let (sim, s) = run(sc, &["reaction.strategy=reflex"]);
        assert!(detection_delay(&s) < 0.02, "{arm}");
        let log = sim.log();
        let (t, st) = (log.series("t"), log.series("s"));
        let t0 = s.first_reaction_time.unwrap();
        let at = |time: f64| st[t.iter().position(|x| *x >= time).unwrap()];
        // Backwards for reflex_time (0.3 s) once fs has turned, then held.
        assert!(at(t0 + 0.3) < at(t0 + 0.1), "{arm}: s did not run back");
        assert_eq!(s.mean_contact_force_last_0_5s, 0.0, "{arm}: {s:?}");
        assert!(
            s.still_from.is_some(),
            "{arm}: the arm still moves at the end"
        );
        assert_eq!(s.contact_onsets, 1, "{arm}");
    }
}

#[test]
fn float_yields_to_the_contact_then_holds_with_either_estimator() {
    for (arm, sc) in arms() {
        for estimator in ["seed", "momentum"] {
            let set = format!("scaling.estimator={estimator}");
            let (_, s) = run(sc.clone(), &["reaction.strategy=float", &set]);
            assert_eq!(s.status, "ok");
            assert!(detection_delay(&s) < 0.02, "{arm} {estimator}");
            // The arm gives way: nothing presses at the end, and it has come to rest.
            assert!(
                s.mean_contact_force_last_0_5s < 1.0,
                "{arm} {estimator}: {s:?}"
            );
            assert!(s.still_from.is_some(), "{arm} {estimator}: still moving");
        }
    }
}

#[test]
fn per_joint_detection_reacts_and_scaling_never_latches() {
    let (_, s) = run(
        Scenario::seed(),
        &["reaction.strategy=stop", "reaction.detection=per_joint"],
    );
    assert!(detection_delay(&s) < 0.02);
    // With strategy = scaling the detection never latches: the default law alone reacts,
    // giving the pinned seed result (the task is neither stopped for good nor completed).
    let (_, scaling) = run(Scenario::seed(), &[]);
    assert!(scaling.mean_contact_force_last_0_5s > 10.0);
    assert!(scaling.final_time_stamp > 1.5);
}

#[test]
fn the_default_law_is_quiet_on_the_second_arm_too() {
    let (sim, s) = run(ur5(), &[]);
    let (_, linear) = run(ur5(), &["scaling.law=linear"]);
    assert!(s.first_contact_time.is_some());
    assert!(
        s.mean_contact_force_last_0_5s <= linear.mean_contact_force_last_0_5s + 1e-9,
        "{} vs linear {}",
        s.mean_contact_force_last_0_5s,
        linear.mean_contact_force_last_0_5s
    );
    // Steady contact: the largest tick-to-tick torque change over the last 2 s.
    let log = sim.log();
    let t = log.series("t");
    let mut du: f64 = 0.0;
    for j in log.joint_names() {
        let u = log.series(&format!("u_{j}"));
        for i in 1..t.len() {
            if t[i] >= t[t.len() - 1] - 2.0 {
                du = du.max((u[i] - u[i - 1]).abs());
            }
        }
    }
    assert!(du <= 0.5, "largest |Δu| {du} N·m");
}
