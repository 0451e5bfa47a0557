//! A scope never hides a maximum (issue 23, defect 1): with the seed run to 2.5 s in the
//! 5 s window at 1280x800, the normal-force scope's drawn fn holds, in every envelope
//! column, exactly the min and max of the ticks an independent headless run of the seed
//! logs in that column; and the drawn line's top pixel reaches the 215.8 N impact peak
//! (the mean line drew it at ~130 N). One window per process, so one test.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn the_force_scope_draws_every_columns_min_and_max() {
    common::require_display();
    let capture = gui::capture(&Options {
        after: 2.5,
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-scope-peaks.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    // The seed's second scope is the normal force.
    let scenario = sim::Scenario::seed();
    common::assert_force_scope_draws_the_log(&capture, &scenario, 1);
}
