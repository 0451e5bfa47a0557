//! The GUI as a tool, headless (no window: the loop thread through `gui::state::AppState`):
//! a run changed live exports a `scenario.toml` whose replay by `safetrack run`'s path
//! (`sim` + `report::stream_run`) gives the exported `summary.json` again, and the live
//! real-time factor measures what the loop does at 10× and at max.

use std::path::Path;
use std::time::{Duration, Instant};

use gui::sim_thread::{Notice, Speed, Status};
use gui::state::AppState;

mod common;
use common::wait_for;
use common::TempDir;

/// Runs to `t`; the run must not fail on the way.
fn run_to(state: &mut AppState, t: f64) {
    common::run_to(state, t);
    assert!(state.failed().is_none(), "{:?}", state.failed());
}

/// summary.json without its wall-clock line (every key is on its own line).
fn summary_lines(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("summary.json"))
        .unwrap()
        .lines()
        .filter(|l| !l.contains("\"wall_time_s\""))
        .map(str::to_owned)
        .collect()
}

fn wall_time(dir: &Path) -> f64 {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let line = text
        .lines()
        .find(|l| l.contains("\"wall_time_s\""))
        .unwrap();
    line.split(':')
        .nth(1)
        .unwrap()
        .trim()
        .trim_end_matches(',')
        .parse()
        .unwrap()
}

fn export_to(state: &mut AppState, dir: &Path) {
    state.export_path = dir.display().to_string();
    state.export();
    wait_for(state, "the export", |s| {
        s.notices.iter().any(|n| match n {
            Notice::Info(m) => m.contains("run written"),
            Notice::Error(m) => panic!("{m}"),
        })
    });
    state.notices.clear();
}

/// What `safetrack run --scenario FILE --out OUT` does: load, build, stream, write.
fn replay(scenario: &Path, out: &Path) {
    let sc = sim::Scenario::load(Some(scenario), &[]).unwrap();
    let mut simulation = sim::Simulation::new(&sc).unwrap();
    std::fs::create_dir_all(out).unwrap();
    report::stream_run(out, &mut simulation, |_, _| {}).unwrap();
}

fn column(dir: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("log.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|c| *c == name).unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_run_changed_live_exports_a_scenario_that_reproduces_its_summary() {
    let mut state = AppState::new(sim::Scenario::seed(), None).unwrap();
    state.set_speed(Speed::Max);
    // The window shows the 1.999 s row; a change applies at the next tick, t = 2.0 s.
    run_to(&mut state, 1.999);
    state.set_scaling(false);
    state.fields.wn = "12".into();
    state.fields.zeta = "0.9".into();
    state.submit_gains().unwrap();
    state.set_plane_offset(0.02);
    run_to(&mut state, 2.499);
    state.fields.tau_low = "1.5".into();
    state.fields.tau_stop = "5".into();
    state.submit_thresholds().unwrap();
    state.set_estimator(sim::EstimatorKind::Momentum);
    run_to(&mut state, 5.0);
    wait_for(&mut state, "the end", |s| {
        s.snapshot.status == Status::Finished
    });

    let tmp = TempDir::new("replay");
    let exported = tmp.0.join("exported");
    export_to(&mut state, &exported);
    let scenario = std::fs::read_to_string(exported.join("scenario.toml")).unwrap();
    assert!(scenario.contains("[[events]]"), "{scenario}");
    // The switch is an event at 2 s, not a body that says the scaling was off throughout.
    let body = sim::Scenario::from_file(exported.join("scenario.toml")).unwrap();
    assert!(body.scaling.enabled);
    assert_eq!(body.events[0].t, 2.0);
    assert!(
        wall_time(&exported) > 0.0,
        "the GUI's wall_time_s is the ticking time"
    );
    let off = column(&exported, "scaling_enabled");
    assert_eq!(off.iter().position(|v| *v == 0.0), Some(2000));

    let again = tmp.0.join("again");
    replay(&exported.join("scenario.toml"), &again);
    assert_eq!(summary_lines(&again), summary_lines(&exported));
    assert!(summary_lines(&exported)
        .iter()
        .any(|l| l.contains("\"scaling_enabled\": false")));

    // After a reset with the settings kept, the export starts from them: its body holds
    // the settings, the plane's offset is an event at t = 0, and one more change replays.
    state.reset();
    wait_for(&mut state, "the reset", |s| s.snapshot.ticks == 0);
    state.set_speed(Speed::Max);
    run_to(&mut state, 0.999);
    state.set_scaling(true);
    run_to(&mut state, 5.0);
    let second = tmp.0.join("second");
    export_to(&mut state, &second);
    let body = sim::Scenario::from_file(second.join("scenario.toml")).unwrap();
    assert!(!body.scaling.enabled);
    assert_eq!(body.controller.natural_frequency, 12.0);
    assert_eq!(body.scaling.estimator, sim::EstimatorKind::Momentum);
    assert_eq!(body.events.len(), 2, "{:?}", body.events);
    assert_eq!((body.events[0].t, body.events[1].t), (0.0, 1.0));
    let again = tmp.0.join("second-again");
    replay(&second.join("scenario.toml"), &again);
    assert_eq!(summary_lines(&again), summary_lines(&second));
}

/// A scenario event half a period before a tick applies at that tick, after a live change
/// made just before it: the export keeps that order (the event last, so its gain wins).
#[test]
fn a_live_change_and_a_scenario_event_of_one_tick_export_in_the_order_they_applied() {
    // Tick 2000 (t = 2.0 s at 1 ms) is the first whose time is at least 1.9996 - 0.0005.
    let sets = [
        "simulation.duration=3".to_string(),
        r#"events=[{ t = 1.9996, set = { "controller.natural_frequency" = 14.0 } }]"#.into(),
    ];
    let sc = sim::Scenario::load(None, &sets).unwrap();
    let mut state = AppState::new(sc, None).unwrap();
    state.set_speed(Speed::Max);
    // Shown: the 1.999 s row; the live change applies at the next tick, 2.0 s.
    run_to(&mut state, 1.999);
    state.fields.wn = "6".into();
    state.submit_gains().unwrap();
    run_to(&mut state, 3.0);
    wait_for(&mut state, "the end", |s| {
        s.snapshot.status == Status::Finished
    });
    let tmp = TempDir::new("same-tick");
    let exported = tmp.0.join("exported");
    export_to(&mut state, &exported);
    let wn = column(&exported, "natural_frequency");
    assert_eq!(
        (wn[1999], wn[2000], wn[2999]),
        (10.0, 14.0, 14.0),
        "the live run"
    );
    let body = sim::Scenario::from_file(exported.join("scenario.toml")).unwrap();
    let times: Vec<f64> = body.events.iter().map(|e| e.t).collect();
    assert_eq!(times, [2.0, 2.0], "{:?}", body.events);
    let again = tmp.0.join("again");
    replay(&exported.join("scenario.toml"), &again);
    assert_eq!(column(&again, "natural_frequency"), wn);
    assert_eq!(summary_lines(&again), summary_lines(&exported));
}

/// At 10× for about a second the factor reads what the loop did: 10 within 20 % if the
/// machine keeps up, else the simulated time over the wall time measured here.
#[test]
fn the_live_real_time_factor_reads_the_pace_at_10x_and_at_max() {
    let mut sc = sim::Scenario::seed();
    sc.simulation.duration = 30.0;
    let mut state = AppState::new(sc.clone(), None).unwrap();
    state.set_speed(Speed::RealTime(10.0));
    state.play();
    wait_for(&mut state, "running", |s| {
        s.snapshot.status == Status::Running
    });
    // The factor is over the last half second of wall time: measure the same stretch here.
    std::thread::sleep(Duration::from_millis(700));
    state.sync_blocking();
    let (t0, w0) = (state.snapshot.t, Instant::now());
    std::thread::sleep(Duration::from_millis(500));
    state.sync_blocking();
    let (t1, w1) = (state.snapshot.t, Instant::now());
    let live = state.snapshot.real_time_factor;
    let measured = (t1 - t0) / (w1 - w0).as_secs_f64();
    state.pause();
    eprintln!("at 10x: live factor {live}, measured {measured}");
    if measured > 9.0 {
        assert!(
            (live - 10.0).abs() < 2.0,
            "live factor {live} at 10× (measured {measured})"
        );
    } else {
        // The machine cannot keep 10× (a loaded CI box): the factor says what it did.
        assert!(
            (live - measured).abs() < 0.2 * measured,
            "live factor {live}, measured {measured}"
        );
    }

    // A short run at max: the factor while running and the run's factor after are real.
    sc.simulation.duration = 5.0;
    let mut state = AppState::new(sc, None).unwrap();
    state.set_speed(Speed::Max);
    state.play();
    let started = Instant::now();
    wait_for(&mut state, "running", |s| {
        s.snapshot.status != Status::Paused
    });
    let mut readings = Vec::new();
    loop {
        state.sync_blocking();
        if state.snapshot.status != Status::Running {
            break;
        }
        readings.push((started.elapsed(), state.snapshot.real_time_factor));
        std::thread::sleep(Duration::from_millis(5));
    }
    wait_for(&mut state, "the end", |s| {
        s.snapshot.status == Status::Finished
    });
    let last = state.snapshot.last_run_factor.expect("the run's factor");
    let took = started.elapsed();
    eprintln!(
        "at max: run factor {last}, {} live readings in {took:?}",
        readings.len()
    );
    // The run's factor is its 5 s over the wall time it ticked, which is at most the time
    // this test waited (so the factor is at least 5 s / took), whatever the machine's
    // load: a measurement, not a pace; a loaded debug build may well run slower than
    // real time.
    let floor = 5.0 / took.as_secs_f64();
    assert!(last >= 0.95 * floor, "run factor {last}, 5 s in {took:?}");
    // Every reading taken once a window has passed is a measurement, not 0.
    for (at, f) in readings
        .iter()
        .filter(|(at, _)| *at > Duration::from_millis(250))
    {
        assert!(*f > 0.0, "{f} at {at:?}");
    }
}

/// The slider puts the wall into the arm before the first tick: the snapshot's warnings
/// and a notice say so, and they go away when the wall is moved back.
#[test]
fn a_wall_moved_into_the_arm_before_the_start_is_warned_about() {
    let mut state = AppState::new(sim::Scenario::seed(), None).unwrap();
    assert!(state.snapshot.model_warnings.is_empty());
    state.set_plane_offset(0.3);
    wait_for(&mut state, "the warning", |s| {
        s.snapshot
            .model_warnings
            .iter()
            .any(|w| w.contains("inside the obstacle"))
    });
    assert!(state.notices.iter().any(
        |n| matches!(n, Notice::Error(m) if m.starts_with("warning:") && m.contains("inside"))
    ));
    state.set_plane_offset(0.0);
    wait_for(&mut state, "no warning", |s| {
        s.snapshot.model_warnings.is_empty()
    });
}
