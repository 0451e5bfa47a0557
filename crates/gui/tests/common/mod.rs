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

/// Runs as fast as the pace allows to `t` and waits until the loop stopped (there, at the
/// end of the run, whose last shown instant is one period before its duration, or earlier
/// on a failure).
pub fn run_to(state: &mut AppState, t: f64) {
    state.run_until(t);
    wait_for(state, &format!("t = {t}"), |s| {
        s.failed().is_some()
            || s.snapshot.status == Status::Finished
            || (s.snapshot.status != Status::Running && s.snapshot.t + 1e-9 >= t)
    });
}

/// The left panel shows all it holds or says it does not (issue 23, defects 4 and 5): no
/// row is wider than the panel, and when the rows are taller than the window a scroll bar
/// is drawn (without hovering) in the panel's strip right of the visible area: a handle at least
/// 4 pixels wide, brighter than the background over at least 20 pixels.
pub fn assert_panel_fits(capture: &gui::Capture, what: &str) {
    let [content_w, content_h, visible_w, visible_h, right, panel_right] = capture.panel_fit;
    eprintln!("{what}: panel content {content_w} x {content_h}, visible {visible_w} x {visible_h}");
    assert!(
        content_w <= visible_w + 0.5,
        "{what}: a row is {content_w} px wide in a {visible_w} px panel (cut)"
    );
    assert!(
        content_h > visible_h,
        "{what}: the panel overflows at this size"
    );
    // The rows fit the panel's default 300 points: a wider row pushed the panel wider
    // (323 px with the one-line verdict rows) or, at its limit, was cut ("no_limi").
    assert!(
        panel_right <= 300.5,
        "{what}: the panel grew to {panel_right} px for its widest row"
    );
    let [w, h] = capture.image.size;
    let lum = |x: usize, y: usize| {
        let p = capture.image.pixels[y * w + x].to_srgba_unmultiplied();
        (p[0] as i32 + p[1] as i32 + p[2] as i32) / 3
    };
    let x0 = right.ceil() as usize;
    let column_run = |x: usize| {
        let background = lum(x, h - 2).min(lum(x, 2));
        let (mut best, mut run) = (0, 0);
        for y in 0..(visible_h as usize).min(h) {
            if lum(x, y) > background + 15 {
                run += 1;
                best = best.max(run);
            } else {
                run = 0;
            }
        }
        best
    };
    // The handle is several pixels wide; the panel's edge line is one or two.
    let runs: Vec<usize> = (x0..(panel_right.floor() as usize).min(w))
        .map(column_run)
        .collect();
    eprintln!("{what}: strip x = {x0} .. {panel_right}: runs {runs:?}");
    let wide = runs.iter().filter(|&&r| r >= 20).count();
    assert!(
        wide >= 4,
        "{what}: no scroll bar drawn right of x = {x0} (runs per column {runs:?})"
    );
}
