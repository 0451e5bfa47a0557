//! What the GUI's test files share: the display a window test needs, and waiting on the
//! loop's thread from the headless state. Each test file uses part of it.
#![allow(dead_code)]

use std::time::{Duration, Instant};

use gui::sim_thread::Status;
use gui::state::AppState;

/// Fails at once, saying how to run it, when there is no display to open a window on.
pub fn require_display() {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        panic!(
            "this test opens a window and needs a display: run it as \
             `xvfb-run -a cargo test -p safetrack-gui -- --include-ignored` (Debian packages: xvfb libgl1-mesa-dri \
             libegl1 libxkbcommon-x11-0)"
        );
    }
}

/// Syncs until `done` holds (or fails after a generous timeout).
pub fn wait_for(state: &mut AppState, what: &str, done: impl Fn(&AppState) -> bool) {
    let start = Instant::now();
    loop {
        state.sync_blocking();
        if done(state) {
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "timed out waiting for {what}; status {:?} at t = {}",
            state.snapshot.status,
            state.snapshot.t
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Runs as fast as the pace allows to `t` and waits until the loop stopped (there, or
/// earlier on a failure).
pub fn run_to(state: &mut AppState, t: f64) {
    state.run_until(t);
    wait_for(state, &format!("t = {t}"), |s| {
        s.failed().is_some() || (s.snapshot.status != Status::Running && s.snapshot.t + 1e-9 >= t)
    });
}
