//! Timed events (`[[events]]`), the live-setting columns of the log, the bounded speed of
//! live obstacle offsets and the warning about a start inside an obstacle.

use std::path::Path;

use nalgebra::Vector3;
use sim::{Scenario, Simulation};

fn seed(duration: f64) -> Scenario {
    let mut sc = Scenario::seed();
    sc.simulation.duration = duration;
    sc
}

fn column(sim: &Simulation, name: &str) -> Vec<f64> {
    let c = sim.log().series(name);
    assert!(!c.is_empty(), "no column {name}");
    c
}

/// An event in the file does what the same change made between ticks does (the GUI's
/// way): the two runs agree to the last bit, and the log shows the moment.
#[test]
fn an_event_equals_the_same_live_change_between_ticks() {
    let mut with_events = seed(3.0);
    with_events
        .apply_set(
            "events=[{ t = 2.0, set = { \"scaling.enabled\" = false, \
             \"controller.natural_frequency\" = 12, \"obstacle.offset\" = -0.01 } }]",
        )
        .unwrap();
    let mut a = Simulation::new(&with_events).unwrap();
    let sa = a.run_to_end(|_, _| {}).unwrap();

    let mut b = Simulation::new(&seed(3.0)).unwrap();
    while !b.finished() {
        if b.ticks_done() == 2000 {
            b.set_scaling_enabled(false);
            b.set_gains(12.0, 1.0).unwrap();
            b.set_plane_offset(-0.01);
        }
        b.tick();
    }
    let sb = b.summary();
    assert_eq!(sa.peak_contact_force, sb.peak_contact_force);
    assert_eq!(sa.final_joint_error, sb.final_joint_error);
    assert_eq!(sa.final_time_stamp, sb.final_time_stamp);
    assert!(!sa.scaling_enabled);

    // The switch shows in the log at tick 2000 (t = 2.0 s), not before.
    let t = column(&a, "t");
    let on = column(&a, "scaling_enabled");
    let wn = column(&a, "natural_frequency");
    let first_off = on.iter().position(|v| *v == 0.0).unwrap();
    assert_eq!(first_off, 2000);
    assert!((t[first_off] - 2.0).abs() < 1e-9);
    assert!(on[..2000].iter().all(|v| *v == 1.0));
    assert_eq!((wn[1999], wn[2000]), (10.0, 12.0));
    // The plane moves away at the bounded speed: 0.05 m/s · 1 ms per tick.
    let off = column(&a, "plane_offset");
    assert_eq!(off[1999], 0.0);
    assert!((off[2000] + 0.05e-3).abs() < 1e-12, "{}", off[2000]);
    assert!((off[2300] + 0.01).abs() < 1e-12, "{}", off[2300]);
    assert_eq!(column(&a, "tau_stop")[2500], 6.0);
    assert_eq!(column(&a, "estimator")[2500], 0.0);
}

/// A 5 cm push of the wall into the hand in contact: at the bounded speed the normal
/// force changes per tick by no more than the spring and the damper allow for that speed
/// (k v Δt + c v) above what the contact does anyway; as a jump it is a kN step.
#[test]
fn a_live_push_into_the_hand_moves_at_the_bounded_speed() {
    let max_step = |speed: f64, push: bool| -> (f64, f64) {
        let mut sc = seed(3.0);
        sc.live.max_offset_speed = speed;
        sc.scaling.enabled = false; // the hand stays pressed on the wall
        let mut sim = Simulation::new(&sc).unwrap();
        let mut last: Option<f64> = None;
        let (mut step, mut peak) = (0.0f64, 0.0f64);
        while !sim.finished() {
            if push && sim.ticks_done() == 2500 {
                sim.set_plane_offset(0.05);
            }
            let f = sim.tick().normal_force;
            if sim.ticks_done() > 2500 {
                if let Some(prev) = last {
                    step = step.max((f - prev).abs());
                }
                peak = peak.max(f);
            }
            last = Some(f);
        }
        (step, peak)
    };
    let (baseline, _) = max_step(0.05, false);
    let (bounded, bounded_peak) = max_step(0.05, true);
    let (jump, jump_peak) = max_step(1e3, true);
    let sc = Scenario::seed();
    let allowed = sc.contact.stiffness * 0.05 * sc.controller.period + sc.contact.damping * 0.05;
    eprintln!(
        "largest normal-force step per tick after the push: {bounded:.1} N at 0.05 m/s, \
         {jump:.1} N as a jump (no push: {baseline:.1} N); peaks {bounded_peak:.0} N, {jump_peak:.0} N"
    );
    assert!(
        bounded <= baseline + allowed,
        "bounded: {bounded} N per tick, baseline {baseline}, allowed {allowed}"
    );
    assert!(jump > 1000.0, "a 5 cm jump steps the force by {jump} N");
    assert!(bounded_peak < jump_peak, "{bounded_peak} vs {jump_peak}");
}

#[test]
fn a_start_inside_an_obstacle_is_warned_about() {
    // The plane moved 0.3 m towards the robot before the first tick (the GUI's slider).
    let mut sim = Simulation::new(&Scenario::seed()).unwrap();
    assert!(sim.warnings().is_empty(), "{:?}", sim.warnings());
    sim.set_plane_offset(0.3);
    let w = sim.warnings().join("\n");
    assert!(
        w.contains("inside the obstacle (the [obstacle] plane)"),
        "{w}"
    );
    sim.set_plane_offset(0.0);
    assert!(sim.warnings().is_empty(), "{:?}", sim.warnings());

    // An [[obstacles]] entry placed through the forearm, by an event at t = 0.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut sc = Scenario::from_file(root.join("scenarios/forearm.toml")).unwrap();
    let clean = Simulation::new(&sc).unwrap();
    assert!(
        !clean.warnings().iter().any(|w| w.contains("inside")),
        "{:?}",
        clean.warnings()
    );
    let name = sc.obstacles[0].name.clone();
    // An offset that puts the obstacle into a link at q0: moved down until one touches.
    let p0 = Vector3::from(sc.obstacles[0].position);
    let mut hit = None;
    for k in 1..=40 {
        let d = Vector3::new(0.0, 0.0, -0.01 * k as f64);
        let mut probe = Simulation::new(&sc).unwrap();
        probe.set_obstacle_offset(0, Some(d));
        if probe.warnings().iter().any(|w| w.contains(&name)) {
            hit = Some(d);
            break;
        }
    }
    let d = hit.unwrap_or_else(|| panic!("no offset below {p0} puts {name} into the arm"));
    sc.add_event_arg(&format!(
        "0:obstacles.{name}.offset=[{}, {}, {}]",
        d.x, d.y, d.z
    ))
    .unwrap();
    let sim = Simulation::new(&sc).unwrap();
    let w = sim.warnings().join("\n");
    assert!(
        w.contains(&format!("obstacles[0] ({name})")) && w.contains("mm inside it"),
        "{w}"
    );
}

#[test]
fn an_event_made_invalid_by_a_live_change_is_refused_and_reported() {
    // Valid when loaded (tau_low 3 < tau_stop 6); a live change to tau_stop = 2.5 before it
    // comes due makes its pair (3, 2.5) invalid.
    let mut sc = seed(2.0);
    sc.add_event_arg("1.0:scaling.tau_low=3").unwrap();
    let mut sim = Simulation::new(&sc).unwrap();
    sim.run_for(500);
    sim.set_scaling_thresholds(1.0, 2.5).unwrap();
    sim.run_for(1000);
    let refused = sim.refused_events();
    assert_eq!(refused.len(), 1, "{refused:?}");
    assert_eq!(refused[0].0, 1.0);
    assert!(
        matches!(refused[0].1, control::ParamError::ThresholdOrder { .. }),
        "{:?}",
        refused[0].1
    );
    let live = sim.live_settings();
    assert_eq!(
        (live.tau_low, live.tau_stop),
        (1.0, 2.5),
        "the loop keeps its values"
    );
    sim.reset();
    assert!(sim.refused_events().is_empty());
}
