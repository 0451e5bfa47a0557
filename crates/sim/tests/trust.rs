//! Issue 8, "a run that goes wrong says so": what cannot run is refused before it starts,
//! what blows up stops at that tick with the time, the quantity and the likely cause, and
//! the closing-window statistics describe signals that oscillate.

use sim::{RunState, Scenario, Simulation};

fn scenario(sets: &[&str]) -> Scenario {
    let mut sc = Scenario::seed();
    for s in sets {
        sc.apply_set(s).unwrap();
    }
    sc
}

fn refused(sets: &[&str]) -> String {
    match Simulation::new(&scenario(sets)) {
        Ok(_) => panic!("{sets:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_contact_the_integrator_cannot_hold_is_refused_with_the_substeps_that_would_do() {
    let e = refused(&["contact.stiffness=1e12"]);
    assert!(
        e.starts_with("--set contact.stiffness=1e12: contact.stiffness: "),
        "{e}"
    );
    assert!(
        e.contains("effective mass") && e.contains("substeps to at least"),
        "{e}"
    );
    let needed: f64 = e
        .rsplit("at least ")
        .next()
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    // The advice is right: with that many substeps the same contact is accepted.
    let ok = format!("simulation.substeps={needed}");
    Simulation::new(&scenario(&["contact.stiffness=1e12", &ok])).unwrap();
    let e = refused(&["contact.damping=1e12"]);
    assert!(e.contains("contact.damping"), "{e}");
    // Semi-implicit Euler has the smaller region: the seed's contact at one step per tick.
    let e = refused(&[
        "simulation.integrator=semi_implicit_euler",
        "simulation.substeps=1",
        "contact.stiffness=1e8",
    ]);
    assert!(e.contains("contact.stiffness"), "{e}");
}

/// Issue 22: `contact.stiffness = 1e300` asked for a 141-digit `simulation.substeps`,
/// which the work limit then refuses. Past that limit no substeps can hold the contact:
/// say so, and which stiffness the most substeps hold (and that one is accepted).
#[test]
fn a_contact_no_substeps_can_hold_says_so_and_what_can() {
    let e = refused(&["contact.stiffness=1e300"]);
    assert!(
        e.starts_with("--set contact.stiffness=1e300: contact.stiffness: "),
        "{e}"
    );
    assert!(
        e.contains("no simulation.substeps within simulation.max_steps"),
        "{e}"
    );
    assert!(
        !e.contains("at least") && e.len() < 500 && !e.contains('\n'),
        "{e}"
    );
    let most: String = e
        .split("the most is ")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap()
        .into();
    let held: f64 = e
        .split("of up to ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    // The advice holds: that stiffness (a little under, for the rounding of the message)
    // at that many substeps is accepted.
    Simulation::new(&scenario(&[
        &format!("contact.stiffness={}", held * 0.99),
        &format!("simulation.substeps={most}"),
    ]))
    .unwrap();
    let e = refused(&["contact.damping=1e300"]);
    assert!(
        e.contains("contact.damping") && e.contains("of up to"),
        "{e}"
    );
}

#[test]
fn a_run_that_would_compute_for_hours_is_refused_with_its_estimate_and_the_flag() {
    let e = refused(&["simulation.substeps=10000"]);
    assert!(e.contains("integrator steps"), "{e}");
    assert!(e.contains("--set simulation.max_steps="), "{e}");
    assert!(!e.contains('\n'));
    Simulation::new(&scenario(&[
        "simulation.substeps=10000",
        "simulation.max_steps=1e9",
    ]))
    .unwrap();
}

#[test]
fn a_diverging_run_stops_at_that_tick_with_a_diverged_summary() {
    // A 10⁹ kg payload on the hand: the arm falls through anything the controller can do.
    for set in ["plant.payload_mass=1e9", "robot.gravity=[0,0,-1e6]"] {
        let mut sim = Simulation::new(&scenario(&[set])).unwrap();
        let d = sim.run_to_end(|_, _| {}).unwrap_err();
        assert!(matches!(sim.state(), RunState::Diverged(_)));
        let text = d.to_string();
        assert!(
            text.contains("diverged at t = ") && text.contains("likely cause"),
            "{text}"
        );
        let s = sim.summary();
        assert_eq!(s.status, "diverged");
        assert_eq!(s.diverged_at, Some(d.t));
        assert!(s.peak_contact_force.is_finite());
        assert!(s.ticks < 5000, "{set}: {} ticks", s.ticks);
        // A diverged run's forces say nothing about the robot: never "pass".
        assert_eq!(s.iso_verdict, "invalid", "{set}");
        assert!(!s.obstacles.is_empty());
        assert!(s.obstacles.iter().all(|o| o.verdict == "invalid"), "{set}");
        let json = serde_json::to_value(&s).unwrap();
        assert_eq!(json["iso_verdict"], "invalid");
    }
    let mut sim = Simulation::new(&scenario(&["controller.natural_frequency=1e4"])).unwrap();
    let d = sim.run_to_end(|_, _| {}).unwrap_err();
    assert!(d.cause.contains("natural_frequency"), "{d}");
}

#[test]
fn bad_keyframe_times_are_refused() {
    for (kf, needle) in [
        ("[{t=-1.0, point=[0.7,0,0]}]", "negative"),
        (
            "[{t=1.0, point=[0.7,0,0]}, {t=1.0, point=[0.7,0,0]}]",
            "strictly",
        ),
    ] {
        let e = scenario(&[&format!("obstacle.keyframes={kf}")])
            .validate()
            .unwrap_err();
        assert!(e.field.starts_with("obstacle.keyframes["), "{e}");
        assert!(e.message.contains(needle), "{e}");
    }
}

#[test]
fn odd_but_runnable_values_are_warned_about() {
    let sim = Simulation::new(&Scenario::seed()).unwrap();
    assert!(sim.warnings().is_empty(), "{:?}", sim.warnings());
    let sim = Simulation::new(&scenario(&[
        "trajectory.q1=[0, 0, 0, 4.0, 0, 0, 0]",
        "obstacle.point=[0.2, 0, 0]",
    ]))
    .unwrap();
    let w = sim.warnings().join("\n");
    assert!(
        w.contains("trajectory.q1[3]") && w.contains("right_j3"),
        "{w}"
    );
    assert!(
        w.contains("starts") && w.contains("inside the obstacle"),
        "{w}"
    );
}

#[test]
fn closing_window_statistics_describe_the_sustained_contact() {
    let mut off = Simulation::new(&scenario(&["scaling.enabled=false"])).unwrap();
    let s = off.run_to_end(|_, _| {}).unwrap();
    assert_eq!(s.status, "ok");
    assert_eq!(s.diverged_at, None);
    // Pressing on the wall at the end: in contact throughout the last 0.5 s, about 90 N.
    assert_eq!(s.contact_fraction_last_0_5s, 1.0);
    assert!(
        (80.0..100.0).contains(&s.mean_contact_force_last_0_5s),
        "{s:?}"
    );
    assert!(s.max_contact_force_last_0_5s >= s.mean_contact_force_last_0_5s);
    assert!(s.contact_onsets >= 1);
    // By hand from the log: the closing window's mean and the largest torque jump.
    let log = off.log();
    let (t, f, inc) = (
        log.series("t"),
        log.series("normal_force"),
        log.series("in_contact"),
    );
    let window: Vec<usize> = (0..t.len())
        .filter(|&i| t[i] >= 4.999 - 0.5 - 1e-9)
        .collect();
    let mean = window.iter().map(|&i| f[i]).sum::<f64>() / window.len() as f64;
    assert!((mean - s.mean_contact_force_last_0_5s).abs() < 1e-9);
    let onsets = (0..inc.len())
        .filter(|&i| inc[i] == 1.0 && (i == 0 || inc[i - 1] == 0.0))
        .count();
    assert_eq!(onsets, s.contact_onsets);
    let first = inc.iter().position(|&c| c == 1.0).unwrap();
    let mut jump: f64 = 0.0;
    for j in log.joint_names() {
        let u = log.series(&format!("u_{j}"));
        for i in first.max(1)..u.len() {
            jump = jump.max((u[i] - u[i - 1]).abs());
        }
    }
    assert!(
        (jump - s.max_tick_torque_jump).abs() < 1e-12,
        "{jump} vs {}",
        s.max_tick_torque_jump
    );
}
