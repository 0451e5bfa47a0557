//! The mouse push (issue 23, New), headless: a grab of right_l4 pulled by the panel's
//! spring while the seed runs with its scaling on is an external force on the plant: the
//! estimate ‖τ̂ext‖ passes tau_low and the scaling slows the time stamp (fs < 1), the log
//! has its push0_* columns, and the exported scenario (the push as a `[[disturbances]]`
//! entry with a keyframe per tick) replayed by `safetrack run`'s path gives the same
//! log.csv, every column and row to the bit.

use gui::sim_thread::{Notice, Speed, Status};
use gui::state::AppState;
use nalgebra::Vector3;

mod common;
use common::{wait_for, world_point, TempDir};

fn run_to(state: &mut AppState, t: f64) {
    common::run_to(state, t);
    assert!(state.failed().is_none(), "{:?}", state.failed());
}

fn column(text: &str, name: &str) -> Vec<f64> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|c| *c == name).expect(name);
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_mouse_push_is_felt_logged_and_replayed_bit_for_bit() {
    let mut state = AppState::new(sim::Scenario::seed(), None).unwrap();
    state.set_speed(Speed::Max);
    run_to(&mut state, 0.6);
    let local = [0.05, 0.0, 0.02];
    let p = world_point(&state, "right_l4", local);
    // Drag 12 cm sideways, then 6 cm further, then let go.
    state.grab("right_l4", local, p + Vector3::new(0.0, 0.12, 0.0));
    run_to(&mut state, 0.9);
    let arrow = state.snapshot.world.push.expect("the held push is drawn");
    assert!(arrow.force.y > 10.0, "the spring pulls: {:?}", arrow.force);
    state.move_grab(p + Vector3::new(0.0, 0.18, 0.0));
    run_to(&mut state, 1.2);
    state.release();
    run_to(&mut state, 5.0);
    wait_for(&mut state, "the end", |s| {
        s.snapshot.status == Status::Finished
    });
    assert!(state.snapshot.world.push.is_none(), "let go");

    let tmp = TempDir::new("push");
    let exported = tmp.0.join("exported");
    state.export_path = exported.display().to_string();
    state.export();
    wait_for(&mut state, "the export", |s| {
        s.notices.iter().any(|n| match n {
            Notice::Info(m) => m.contains("run written"),
            Notice::Error(m) => panic!("{m}"),
        })
    });
    let log = std::fs::read_to_string(exported.join("log.csv")).unwrap();
    let fy = column(&log, "push0_fy");
    let t = column(&log, "t");
    let during: Vec<usize> = (0..t.len()).filter(|&i| fy[i] != 0.0).collect();
    // The grab's first tick is the 0.601 s one (the window showed 0.600), its last 1.200.
    assert_eq!((t[during[0]], t[*during.last().unwrap()]), (0.601, 1.2));
    assert_eq!(during.len(), 600, "every tick of the grab, none after");
    let tau = column(&log, "tau_ext_norm");
    let fs = column(&log, "fs");
    let tau_max = during.iter().map(|&i| tau[i]).fold(0.0, f64::max);
    let fs_min = during.iter().map(|&i| fs[i]).fold(1.0, f64::min);
    eprintln!("during the push: max ‖τ̂ext‖ {tau_max:.2} N·m, min fs {fs_min:.3}");
    assert!(tau_max > 2.0, "the observer sees the push ({tau_max} N·m)");
    assert!(fs_min < 0.9, "the scaling slows down (fs {fs_min})");

    let scenario = sim::Scenario::from_file(exported.join("scenario.toml")).unwrap();
    assert_eq!(scenario.disturbances.len(), 1);
    assert_eq!(scenario.disturbances[0].link, "right_l4");
    let again = tmp.0.join("again");
    let mut simulation = sim::Simulation::new(&scenario).unwrap();
    std::fs::create_dir_all(&again).unwrap();
    report::stream_run(&again, &mut simulation, |_, _| {}).unwrap();
    let replayed = std::fs::read_to_string(again.join("log.csv")).unwrap();
    let first = log.lines().zip(replayed.lines()).position(|(a, b)| a != b);
    assert!(first.is_none(), "log.csv differs from line {first:?}");
    assert_eq!(log.len(), replayed.len());
}
