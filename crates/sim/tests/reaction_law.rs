//! Issue 9 on the closed loop: the default `second_order` law in steady contact against the
//! seed's wall, in free motion with sensor noise and against the pushing wall, with
//! `linear` (scenario.md §4) as the reference. docs/reaction_law.md has the numbers.

use sim::{Scenario, Simulation};

fn run(sc: &mut Scenario, sets: &[&str]) -> Simulation {
    for s in sets {
        sc.apply_set(s).unwrap();
    }
    let mut sim = Simulation::new(sc).unwrap();
    sim.run_to_end(|_, _| {}).unwrap();
    sim
}

fn seed(sets: &[&str]) -> Simulation {
    run(&mut Scenario::seed(), sets)
}

/// Largest tick-to-tick |u_i − u_{i−1}| over joints for t >= t0 (N·m).
fn max_du_after(sim: &Simulation, t0: f64) -> f64 {
    let log = sim.log();
    let t = log.series("t");
    let mut worst: f64 = 0.0;
    for j in log.joint_names() {
        let u = log.series(&format!("u_{j}"));
        for i in 1..t.len() {
            if t[i] >= t0 {
                worst = worst.max((u[i] - u[i - 1]).abs());
            }
        }
    }
    worst
}

/// Mean normal force over t >= t0 (N).
fn mean_force_after(sim: &Simulation, t0: f64) -> f64 {
    let log = sim.log();
    let (t, f) = (log.series("t"), log.series("normal_force"));
    let rows: Vec<f64> = (0..t.len()).filter(|&i| t[i] >= t0).map(|i| f[i]).collect();
    rows.iter().sum::<f64>() / rows.len() as f64
}

#[test]
fn steady_contact_is_quiet_and_presses_less_than_linear() {
    for (low, stop) in [(2.0, 6.0), (1.0, 3.0), (0.5, 2.0)] {
        let th = [
            format!("scaling.tau_low={low}"),
            format!("scaling.tau_stop={stop}"),
        ];
        let th: Vec<&str> = th.iter().map(String::as_str).collect();
        let new = seed(&th);
        let mut linear_sets = th.clone();
        linear_sets.push("scaling.law=linear");
        let linear = seed(&linear_sets);
        // The reference chatters (issue 9): a two-tick cycle of tens of N·m.
        let du_linear = max_du_after(&linear, 3.0);
        assert!(du_linear > 5.0, "({low}, {stop}) linear |Δu| {du_linear}");
        let du = max_du_after(&new, 3.0);
        assert!(du <= 0.5, "({low}, {stop}) |Δu| {du} N·m");
        let (f, f_linear) = (mean_force_after(&new, 4.5), mean_force_after(&linear, 4.5));
        assert!(
            f <= f_linear,
            "({low}, {stop}) force {f} vs linear {f_linear}"
        );
        assert!(
            f > 1.0,
            "({low}, {stop}) the hand should still lean on the wall: {f}"
        );
        assert!(new.record().s < 2.0, "({low}, {stop}) s {}", new.record().s);
        if low == 0.5 {
            assert!(f <= 9.0, "(0.5, 2) force {f}");
        }
    }
}

#[test]
fn sensor_noise_in_free_motion_never_slows_the_motion() {
    let sim = seed(&[
        "sensors.position_noise=1e-4",
        "sensors.velocity_noise=1e-3",
        "obstacle.point=[2,0,0]",
        "scaling.tau_low=0.5",
        "scaling.tau_stop=2",
    ]);
    let fs_min = sim
        .log()
        .series("fs")
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    assert!(fs_min >= 0.95, "min fs {fs_min}");
    assert!((sim.record().s - 4.999).abs() < 1e-9);
}

#[test]
fn pushing_wall_is_followed_back_without_contact_retreat_cycles() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/pushing_wall.toml"
    );
    let sim = run(&mut Scenario::from_file(path).unwrap(), &[]);
    let log = sim.log();
    let (t, c) = (log.series("t"), log.series("in_contact"));
    // Touches after the first: contact onsets after at least 20 ms apart from the wall.
    let (mut touches, mut apart_since, mut seen) = (0, None::<f64>, false);
    for i in 0..t.len() {
        if c[i] > 0.5 {
            if seen && apart_since.is_some_and(|a| t[i] - a >= 0.02) {
                touches += 1;
            }
            seen = true;
            apart_since = None;
        } else if seen && apart_since.is_none() {
            apart_since = Some(t[i]);
        }
    }
    assert!(touches <= 2, "{touches} touches after the first");
    assert!(c[t.len() - 1] > 0.5, "the hand should end on the wall");
    let fs_min = log.series("fs").into_iter().fold(f64::INFINITY, f64::min);
    assert!(fs_min < -0.1, "the arm never backed off: min fs {fs_min}");
    assert!(max_du_after(&sim, 3.5) <= 0.5);
}
