//! Scope zoom in the window (Xvfb in CI): at t = 2.5 s of the seed run a plain wheel turn
//! over the torque scope (sent through the app's raw-input hook) zooms time: the linked
//! time axes of all three scopes narrow from the 5 s window around the pointer, the scopes
//! hold that zoom instead of following, and no value axis was zoomed. One window per
//! process (winit), so one test.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn plain_wheel_zooms_the_time_axis_of_every_scope() {
    common::require_display();
    let capture = gui::capture(&Options {
        after: 2.5,
        size: Some([1280.0, 800.0]),
        scope_wheel: Some((120.0, false)),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-scopes-zoom.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    assert_eq!(capture.scope_x_ranges.len(), 3);
    assert!(capture.scope_held, "a time zoom holds the view");
    assert!(
        capture.scope_y_zoomed.iter().all(|&z| !z),
        "a plain wheel leaves the value axes fitted: {:?}",
        capture.scope_y_zoomed
    );
    let [a, b] = capture.scope_x_ranges[0];
    // Unzoomed, the 5 s window spans [0, 5] at t = 2.5 s.
    assert!(b - a < 4.5, "time zoomed in: [{a}, {b}]");
    assert!(b - a > 0.1, "but not to nothing: [{a}, {b}]");
    // Around the pointer, the plot's centre (t = 2.5 s): it stays inside the range.
    assert!(a < 2.5 && 2.5 < b, "[{a}, {b}] holds the pointer's time");
    for r in &capture.scope_x_ranges[1..] {
        assert!(
            (r[0] - a).abs() < 1e-6 && (r[1] - b).abs() < 1e-6,
            "the time axes are linked: {r:?} vs [{a}, {b}]"
        );
    }
}
