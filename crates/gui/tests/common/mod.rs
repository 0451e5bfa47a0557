//! What the GUI's test files share: the display a window test needs, and waiting on the
//! loop's thread from the headless state. Each test file uses part of it.
#![allow(dead_code)]

use std::time::{Duration, Instant};

use gui::sim_thread::Status;
use gui::state::AppState;
use nalgebra::Vector3;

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

/// The world position of `local` on frame `name` as the window shows it now.
pub fn world_point(state: &AppState, name: &str, local: [f64; 3]) -> Vector3<f64> {
    let robot = state.robot.as_ref().expect("the robot is loaded");
    let id = robot.frame_names.iter().position(|n| n == name).unwrap();
    state.snapshot.world.frame_poses[id].transform_point(&Vector3::from(local))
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

/// The force scope `k` of `capture` never hides a maximum (issue 23, defect 1): in every
/// envelope column the drawn fn holds exactly the min and max of the ticks an independent
/// headless run of `scenario` logs in that column, and on the screen the highest pixel of
/// fn's colour is within 3 pixels of the run's peak.
pub fn assert_force_scope_draws_the_log(
    capture: &gui::Capture,
    scenario: &sim::Scenario,
    k: usize,
) {
    let (name, drawn) = &capture.scope_traces[k][0];
    assert_eq!(name, "fn");
    let [x0, x1] = capture.scope_x_ranges[k];
    let width = capture.scope_column_widths[k];
    // One column per pixel of the data rectangle: none wider than a pixel's time.
    let plot_px = capture.scope_plot_rects[k][2] - capture.scope_plot_rects[k][0];
    let pixel = (x1 - x0) / plot_px.floor() as f64;
    assert!(
        width > 0.0 && width <= pixel * (1.0 + 1e-9),
        "column width {width} s, a pixel {pixel} s"
    );

    // The log of an independent headless run: fn at each tick the window held.
    let mut simulation = sim::Simulation::new(scenario).unwrap();
    let mut log = Vec::new();
    for _ in 0..capture.scope_ticks {
        simulation.tick();
        let r = simulation.record();
        log.push((r.t, r.normal_force));
    }
    assert_trace_is_the_log(drawn, &log, [x0, x1], width, "fn", 100);
    let peak = log.iter().map(|p| p.1).fold(0.0, f64::max);
    assert!(peak > 150.0, "the seed's impact peak ({peak} N)");

    // On the screen: the highest pixel of fn's colour in the scope is at the peak.
    let [w, _] = capture.image.size;
    let [px0, py0, px1, py1] = capture.scope_plot_rects[k];
    let [y_lo, y_hi] = capture.scope_y_ranges[k];
    let c = gui::scopes::normal_force_color();
    let top = (py0 as usize..py1 as usize)
        .find(|&y| {
            (px0 as usize + 1..px1 as usize - 1).any(|x| {
                let p = capture.image.pixels[y * w + x].to_srgba_unmultiplied();
                (p[0] as i32 - c.r() as i32).abs() < 30
                    && (p[1] as i32 - c.g() as i32).abs() < 30
                    && (p[2] as i32 - c.b() as i32).abs() < 30
            })
        })
        .expect("fn is drawn");
    let per_pixel = (y_hi - y_lo) / (py1 - py0) as f64;
    let top_value = y_hi - (top as f64 + 0.5 - py0 as f64) * per_pixel;
    eprintln!("peak {peak:.1} N, drawn to {top_value:.1} N ({per_pixel:.2} N per pixel)");
    assert!(
        top_value >= peak - 3.0 * per_pixel,
        "the {peak:.1} N peak is drawn at {top_value:.1} N"
    );
}

/// A drawn trace (s, value) holds, in every envelope column `[k width, (k + 1) width)`
/// of the time span `[x0, x1]` (s), exactly the min and max of the `log`'s (t, value)
/// there (NaN values left out, as the scopes leave them out), over at least
/// `min_columns` columns.
pub fn assert_trace_is_the_log(
    drawn: &[[f64; 2]],
    log: &[(f64, f64)],
    [x0, x1]: [f64; 2],
    width: f64,
    what: &str,
    min_columns: usize,
) {
    use std::collections::BTreeMap;
    let column = |t: f64| (t / width).floor() as i64;
    let mut expected = BTreeMap::<i64, (f64, f64)>::new();
    for &(t, f) in log
        .iter()
        .filter(|(t, v)| (x0..=x1).contains(t) && v.is_finite())
    {
        let m = expected
            .entry(column(t))
            .or_insert((f64::INFINITY, f64::NEG_INFINITY));
        *m = (m.0.min(f), m.1.max(f));
    }
    let mut shown = BTreeMap::<i64, (f64, f64)>::new();
    for p in drawn {
        let m = shown
            .entry(column(p[0]))
            .or_insert((f64::INFINITY, f64::NEG_INFINITY));
        *m = (m.0.min(p[1]), m.1.max(p[1]));
    }
    assert!(
        expected.len() >= min_columns,
        "{what}: {} columns",
        expected.len()
    );
    let mismatched: Vec<_> = expected
        .iter()
        .filter(|(c, m)| shown.get(c) != Some(m))
        .take(5)
        .map(|(c, m)| (c, m, shown.get(c)))
        .collect();
    assert!(
        mismatched.is_empty(),
        "{what}: columns whose drawn extent is not the log's min..max: {mismatched:?}"
    );
    assert_eq!(
        shown.len(),
        expected.len(),
        "{what}: drawn columns the log has no value in"
    );
}

/// The 3D view's "rec" button and the readout under the scopes are whole in the window
/// (issue 23, defect 5: at 1024×640 both were cut): the button inside the window and the
/// 3D view, the readout inside the scopes' panel with no line cut short, and each scope's
/// legend left of the next scope's data (the torques legend ran into the force one's).
pub fn assert_nothing_cut(capture: &gui::Capture, what: &str) {
    let inside = |a: &[f32; 4], b: &[f32; 4]| {
        a[0] >= b[0] - 0.5 && a[1] >= b[1] - 0.5 && a[2] <= b[2] + 0.5 && a[3] <= b[3] + 0.5
    };
    let rec = capture.rec_rect.expect("the rec button is drawn");
    eprintln!(
        "{what}: rec {rec:?}, view {:?}, window {:?}",
        capture.view_rect, capture.window_rect
    );
    assert!(
        inside(&rec, &capture.window_rect),
        "{what}: rec {rec:?} is cut"
    );
    assert!(
        inside(&rec, &capture.view_rect),
        "{what}: rec {rec:?} leaves the view"
    );
    let readout = capture.readout_rect;
    eprintln!(
        "{what}: readout {readout:?} in the scopes' panel {:?}: {:?}",
        capture.scopes_panel_rect, capture.readout_lines
    );
    assert!(
        inside(&readout, &capture.scopes_panel_rect) && inside(&readout, &capture.window_rect),
        "{what}: the readout {readout:?} leaves its panel {:?}",
        capture.scopes_panel_rect
    );
    assert!(readout[2] - readout[0] > 100.0 && readout[3] - readout[1] > 20.0);
    assert!(!capture.readout_elided, "{what}: a readout line is cut");
    let plots = &capture.scope_plot_rects;
    for (k, legend) in capture.scope_legend_rects.iter().enumerate() {
        if let Some(next) = plots.get(k + 1) {
            assert!(
                legend[2] <= next[0] + 0.5,
                "{what}: scope {k}'s legend {legend:?} runs into scope {}'s {next:?}",
                k + 1
            );
        }
        assert!(
            legend[2] <= capture.window_rect[2] + 0.5,
            "{what}: legend {k} cut"
        );
    }
}

/// A folder of its own under the system's temporary folder, removed when dropped.
pub struct TempDir(pub std::path::PathBuf);
impl TempDir {
    pub fn new(tag: &str) -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos();
        let p = std::env::temp_dir().join(format!(
            "safetrack-gui-{tag}-{}-{nanos}",
            std::process::id()
        ));
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }
}
impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
