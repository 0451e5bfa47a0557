//! Runs overlaid without a window: "keep as overlay" keeps the live run's log as it is (every
//! column the scopes draw, at full precision, matched by name with the live scopes'
//! series), a Reset leaves it, and a bad folder typed in the panel is one message naming
//! the file, the overlay kept as it was. The chest scenario's pfl samples reach the scopes.

use gui::state::AppState;

mod common;
use common::{run_to, wait_for};

#[test]
fn keep_as_overlay_holds_the_live_log_and_a_bad_folder_says_why() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let sc = sim::Scenario::load(
        Some(&root.join("scenarios/chest.toml")),
        &["pfl.enabled=true".to_string()],
    )
    .unwrap();
    let mut state = AppState::new(sc.clone(), None).unwrap();
    run_to(&mut state, 0.3);
    assert_eq!(state.snapshot.approach_names, ["chest"]);
    let n = state.scopes.len();
    assert_eq!(state.scopes.pfl_speed.len(), 1);
    assert_eq!(state.scopes.pfl_speed[0].len(), n);

    state.keep_overlay();
    wait_for(&mut state, "the kept overlay", |s| s.overlay.is_some());
    let run = state.overlay.clone().unwrap();
    assert_eq!(run.name, "kept at 0.30 s");
    assert_eq!(run.len(), n);
    // The independent headless run's log, column by column.
    let mut simulation = sim::Simulation::new(&sc).unwrap();
    for _ in 0..n {
        simulation.tick();
    }
    let log = simulation.log();
    for column in [
        "t",
        "normal_force",
        "pfl_speed_chest",
        "pfl_permissible_chest",
        "fs",
    ] {
        let kept = if column == "t" {
            run.t.clone()
        } else {
            run.column(column).unwrap().to_vec()
        };
        let expected = log.series(column);
        assert_eq!(kept.len(), expected.len(), "{column}");
        assert!(
            kept.iter()
                .zip(&expected)
                .all(|(a, b)| a == b || (a.is_nan() && b.is_nan())),
            "{column} differs"
        );
    }
    // The live pfl samples are the log's too.
    let speed = log.series("pfl_speed_chest");
    assert!(state.scopes.pfl_speed[0]
        .iter()
        .zip(&speed)
        .all(|(a, b)| a == b || (a.is_nan() && b.is_nan())));

    state.reset();
    run_to(&mut state, 0.1);
    assert!(state.overlay.is_some(), "a reset keeps the overlay");

    let tmp = common::TempDir::new("overlay-state");
    std::fs::write(tmp.0.join("log.csv"), "time,fn\n0,1\n").unwrap();
    state.overlay_path = tmp.0.display().to_string();
    state.load_overlay();
    let last = format!("{:?}", state.notices.last().unwrap());
    assert!(
        last.contains(&format!("overlay: {}", tmp.0.join("log.csv").display()))
            && last.contains("no t column"),
        "{last}"
    );
    assert_eq!(
        state.overlay.as_ref().map(|r| r.name.as_str()),
        Some("kept at 0.30 s"),
        "the overlay before stays"
    );
}
