//! The application's logic without a window: the controls drive the real scenario loop
//! (in its thread) and the state takes in what it publishes.

use std::time::{Duration, Instant};

use gui::sim_thread::{Speed, Status};
use gui::state::AppState;

mod common;
use common::{run_to, wait_for};

fn seed_state() -> AppState {
    AppState::new(sim::Scenario::seed(), None).expect("the seed scenario builds")
}

/// Mean normal force over the scope's ticks with t in [t0, t1].
fn mean_force(state: &AppState, t0: f64, t1: f64) -> f64 {
    let picked: Vec<f64> = state
        .scopes
        .t
        .iter()
        .zip(&state.scopes.normal_force)
        .filter(|(t, _)| **t >= t0 && **t <= t1)
        .map(|(_, f)| *f)
        .collect();
    picked.iter().sum::<f64>() / picked.len().max(1) as f64
}

#[test]
fn scopes_hold_the_ticks_run() {
    let mut state = seed_state();
    assert!(state.scopes.is_empty());
    run_to(&mut state, 0.3);
    assert_eq!(state.snapshot.status, Status::Paused);
    // One sample per control tick, in time order, with a torque per joint: the rows of
    // t = 0 to the shown 0.300 s.
    assert_eq!(state.scopes.len(), 301);
    assert_eq!(state.scopes.last_time(), Some(state.snapshot.t));
    assert!(state.scopes.t.windows(2).all(|w| w[1] > w[0]));
    assert_eq!(state.scopes.u.len(), state.snapshot.joint_names.len());
    assert!(
        state.scopes.u[1].iter().any(|&u| u.abs() > 1.0),
        "gravity needs torque"
    );
    // A single step adds one tick; reset clears the scopes.
    state.step();
    wait_for(&mut state, "one step", |s| s.scopes.len() == 301);
    state.reset();
    wait_for(&mut state, "the reset", |s| {
        s.snapshot.t == 0.0 && s.scopes.is_empty()
    });
}

#[test]
fn the_switch_changes_the_loops_scaling() {
    // Reference: scaling off for the whole run.
    let mut off = seed_state();
    assert!(off.snapshot.settings.scaling_enabled, "the seed scales");
    off.set_scaling(false);
    wait_for(&mut off, "scaling off", |s| {
        !s.snapshot.settings.scaling_enabled
    });
    run_to(&mut off, 3.0);
    assert!(off.scopes.fs.iter().all(|&f| f == 1.0), "off: fs stays 1");
    assert!(off
        .scopes
        .s
        .iter()
        .zip(&off.scopes.t)
        .all(|(s, t)| (s - t).abs() < 1e-9));

    // Off until the hand is on the wall, then flipped on mid-run: from the next tick the
    // time stamp slows, stops or backs off, and the arm presses less than without.
    let mut flipped = seed_state();
    flipped.set_scaling(false);
    run_to(&mut flipped, 1.6);
    assert!(flipped.scopes.fs.iter().all(|&f| f == 1.0));
    assert!(
        mean_force(&flipped, 1.5, 1.6) > 5.0,
        "the hand touches the wall by 1.6 s"
    );
    flipped.set_scaling(true);
    wait_for(&mut flipped, "scaling on", |s| {
        s.snapshot.settings.scaling_enabled
    });
    run_to(&mut flipped, 3.0);
    let last = flipped.scopes.len() - 1;
    let min_fs = flipped
        .scopes
        .fs
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    assert!(min_fs < 0.5, "fs drops once scaling is on (min {min_fs})");
    assert!(
        flipped.scopes.s[last] < flipped.scopes.t[last] - 0.2,
        "the time stamp lags"
    );
    let (f_off, f_on) = (mean_force(&off, 2.5, 3.0), mean_force(&flipped, 2.5, 3.0));
    assert!(
        f_on < 0.5 * f_off,
        "scaling eases the push: {f_on} N vs {f_off} N"
    );
}

#[test]
fn the_slider_moves_the_plane_in_the_loop() {
    let mut state = seed_state();
    let p0 = state.snapshot.world.plane_point;
    let n = state.snapshot.world.plane_normal;
    // Away from the robot, beyond the hand's reach along the path.
    state.set_plane_offset(-0.25);
    wait_for(&mut state, "the plane to move", |s| {
        (s.snapshot.world.plane_point - (p0 + n * -0.25)).norm() < 1e-9
    });
    run_to(&mut state, 2.0);
    assert!(
        state.scopes.normal_force.iter().all(|&f| f == 0.0),
        "with the wall moved away the hand touches nothing"
    );
    // Back into the path while the arm runs: contact follows.
    state.set_plane_offset(0.0);
    run_to(&mut state, 3.0);
    assert!(
        state.scopes.normal_force.iter().any(|&f| f > 1.0),
        "with the wall back the hand touches it"
    );
    // A value typed past the slider's range is clamped, and the user is told so.
    state.set_plane_offset(5.0);
    assert_eq!(state.plane_offset, *gui::state::PLANE_OFFSET_RANGE.end());
    match state.notices.last() {
        Some(gui::sim_thread::Notice::Error(m)) => {
            assert!(
                m.contains("5.000 m is outside") && m.contains("moved to 0.300 m"),
                "{m}"
            )
        }
        other => panic!("no message for the clamped value: {other:?}"),
    }
}

#[test]
fn invalid_values_are_refused_and_valid_ones_applied() {
    let mut state = seed_state();
    let before = state.snapshot.settings.clone();
    state.fields.wn = "fast".into();
    let err = state.submit_gains().unwrap_err();
    assert!(err.contains("not a number"), "{err}");
    assert_eq!(state.fields.gains_error.as_deref(), Some(err.as_str()));
    state.fields.tau_low = "8".into();
    state.fields.tau_stop = "6".into();
    assert!(state.submit_thresholds().is_err());
    state.sync_blocking();
    assert_eq!(
        state.snapshot.settings, before,
        "nothing refused reached the loop"
    );

    state.fields.wn = "12".into();
    state.fields.zeta = "0.8".into();
    state.submit_gains().unwrap();
    state.fields.tau_low = "1".into();
    state.fields.tau_stop = "5".into();
    state.submit_thresholds().unwrap();
    wait_for(&mut state, "the new gains", |s| {
        s.snapshot.settings.natural_frequency == 12.0
            && s.snapshot.settings.damping_ratio == 0.8
            && s.snapshot.settings.tau_low == 1.0
            && s.snapshot.settings.tau_stop == 5.0
    });
    assert!(state.fields.gains_error.is_none());
}

#[test]
fn real_time_pace_is_kept() {
    let mut state = seed_state();
    state.set_speed(Speed::RealTime(1.0));
    let start = Instant::now();
    state.play();
    std::thread::sleep(Duration::from_millis(1500));
    state.pause();
    wait_for(&mut state, "the pause", |s| {
        s.snapshot.status == Status::Paused
    });
    let wall = start.elapsed().as_secs_f64();
    let t = state.snapshot.t;
    // Never ahead of the wall clock; behind only if the machine is too slow.
    assert!(t <= wall + 0.02, "sim {t} s in {wall} s of wall time");
    assert!(t > 0.2, "the loop ran ({t} s)");
}

#[test]
fn a_diverging_loop_stops_with_a_message_and_resets() {
    let mut state = seed_state();
    // ωn = 1e4 rad/s is accepted by the fields but far beyond what a 1 ms zero-order-hold
    // controller can hold: the arm blows up within a few ticks.
    state.fields.wn = "1e4".into();
    state.submit_gains().unwrap();
    run_to(&mut state, 1.0);
    let message = state.failed().map(str::to_owned);
    let message =
        message.unwrap_or_else(|| panic!("no failure, status {:?}", state.snapshot.status));
    assert!(
        message.contains("diverged") || message.contains("NaN"),
        "{message}"
    );
    assert!(
        state.snapshot.t < 1.0,
        "the loop stopped at once (t = {})",
        state.snapshot.t
    );
    // Play does nothing while failed; reset brings the loop back with the gains kept.
    state.play();
    state.reset();
    wait_for(&mut state, "the reset", |s| {
        s.snapshot.status == Status::Paused
    });
    assert_eq!(state.snapshot.t, 0.0);
    assert_eq!(state.snapshot.settings.natural_frequency, 1e4);
}

#[test]
fn a_panic_in_the_loop_shows_and_resets() {
    let mut state = seed_state();
    run_to(&mut state, 0.1);
    state.sim.send(gui::sim_thread::Command::InjectPanic);
    state.step();
    wait_for(&mut state, "the failure", |s| s.failed().is_some());
    assert!(state.failed().unwrap().contains("panicked"));
    // The window side keeps working: exports are refused with a message, reset rebuilds.
    state.export();
    state.reset();
    wait_for(&mut state, "the rebuilt loop", |s| {
        s.snapshot.status == Status::Paused
    });
    assert!(state.notices.iter().any(
        |n| matches!(n, gui::sim_thread::Notice::Error(m) if m.contains("nothing to export"))
    ));
    run_to(&mut state, 0.2);
    assert_eq!(state.scopes.len(), 201, "the rows of 0 to 0.200 s");
}

#[test]
fn the_sliders_move_a_chosen_obstacle_and_the_panel_follows_the_contact() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/forearm.toml");
    let scenario = sim::Scenario::load(Some(&path), &["scaling.enabled=false".into()])
        .expect("forearm.toml loads");
    let mut state = AppState::new(scenario, None).expect("the forearm scenario builds");
    state.refresh_fields();
    // No seed plane in this scenario: the sliders move its one obstacle.
    assert_eq!(state.snapshot.obstacle_names, ["forearm"]);
    assert!(!state.snapshot.world.wall);
    assert_eq!(state.moving, Some(0));
    let start = state.snapshot.world.obstacles[0].position;

    // Moved 20 cm up (out of the elbow's path, clamped components past the range): held
    // there, and the elbow never touches it.
    state.set_obstacle_offset(nalgebra::Vector3::new(0.0, 0.0, 0.9));
    assert_eq!(state.obstacle_offset.z, 0.30);
    run_to(&mut state, 1.3);
    let moved = state.snapshot.world.obstacles[0].position;
    assert!((moved - start - nalgebra::Vector3::new(0.0, 0.0, 0.30)).norm() < 1e-9);
    assert_eq!(
        state.snapshot.obstacle_offsets[0],
        Some(nalgebra::Vector3::new(0.0, 0.0, 0.30))
    );
    assert!(state.snapshot.world.contacts.is_empty());
    assert_eq!(state.snapshot.verdicts[0].peak_contact_force, 0.0);

    // Back to the scenario from the start: the elbow presses into it by t = 1.3 s, the
    // panel names the link in contact and the estimate, and the verdict counts the force.
    state.clear_obstacle_offset();
    state.reset();
    wait_for(&mut state, "the reset", |s| s.snapshot.t == 0.0);
    run_to(&mut state, 1.3);
    assert_eq!(state.snapshot.obstacle_offsets[0], None);
    assert!((state.snapshot.world.obstacles[0].position - start).norm() < 1e-12);
    assert!(
        !state.snapshot.world.contacts.is_empty(),
        "in contact at 1.3 s"
    );
    let link = state
        .snapshot
        .contact_link
        .clone()
        .expect("a link in contact");
    assert_eq!(
        state.snapshot.contact_link_estimate.as_deref(),
        Some(link.as_str())
    );
    assert!(state.snapshot.verdicts[0].peak_contact_force > 1.0);
}

#[test]
fn a_finished_run_continues_past_its_duration_and_its_record_follows() {
    let mut state = seed_state();
    state.set_speed(Speed::Max);
    run_to(&mut state, 1.0);
    state.play();
    wait_for(&mut state, "the end of the run", |s| {
        s.snapshot.status == Status::Finished
    });
    // The last tick's instant, 4.999 s: the last row of log.csv.
    assert!((state.snapshot.t - (5.0 - state.snapshot.period)).abs() < 1e-9);
    let (_, recorded) = state.history.span().unwrap();
    assert!(recorded > 4.98, "the record reaches the end ({recorded} s)");

    state.extend(gui::timeline::EXTEND_BY);
    wait_for(&mut state, "the extension", |s| s.snapshot.duration > 5.0);
    assert_eq!(state.snapshot.status, Status::Paused);
    assert!((state.snapshot.duration - 10.0).abs() < 1e-9);
    run_to(&mut state, 6.0);
    assert!((state.snapshot.t - 6.0).abs() < 1e-9);
    assert_eq!(
        state.scopes.len(),
        6001,
        "one sample per tick (rows 0 to 6.000 s), none lost at the seam"
    );
    let (_, recorded) = state.history.span().unwrap();
    assert!(
        recorded > 5.98,
        "the record goes on past the old end ({recorded} s)"
    );

    // Replaying pauses nothing that is paused, and the seek is clamped to the record.
    state.seek(2.0);
    let (shown, _) = state.history.at(state.replay.cursor.unwrap()).unwrap();
    assert!((shown - 2.0).abs() < 1e-9);
    state.seek(100.0);
    assert_eq!(state.replay.cursor, Some(recorded));
    // A reset starts the record over and returns to live.
    state.reset();
    wait_for(&mut state, "the reset", |s| s.snapshot.t == 0.0);
    assert!(state.replay.live());
    assert!(state
        .history
        .span()
        .is_some_and(|(a, b)| a == 0.0 && b == 0.0));
}
