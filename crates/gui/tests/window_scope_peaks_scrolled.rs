//! A scope never hides a maximum wherever its pixels fall (issue 23, defect 1): the same
//! check as `window_scope_peaks`, at another window size and with the 5 s window scrolled
//! to 1.3 .. 6.3 s, so the envelope's columns (a grid fixed in time) are out of phase with
//! the pixels and the plot has another width and position. The peak's pixels depended on
//! that phase when egui_plot drew the envelope as a band. One window per process.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn the_scrolled_force_scope_draws_every_columns_min_and_max() {
    common::require_display();
    let sets = vec!["simulation.duration=10".to_string()];
    let capture = gui::capture(&Options {
        sets: sets.clone(),
        after: 6.3,
        size: Some([1100.0, 720.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-scope-peaks-scrolled.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());
    let [x0, x1] = capture.scope_x_ranges[1];
    assert!(
        (x0 - 1.3).abs() < 0.01 && (x1 - 6.3).abs() < 0.01,
        "the window scrolled to {x0} .. {x1}"
    );
    let scenario = sim::Scenario::load(None, &sets).expect("the seed with a 10 s run");
    common::assert_force_scope_draws_the_log(&capture, &scenario, 1);
}
