//! The left panel with the forearm scenario at 1024x640 (issue 23, defects 4 and 5): it holds
//! more than fits, so a scroll bar is drawn without hovering, and no row is cut at the
//! right. One window per process, so one test.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn the_panel_shows_a_scroll_bar_and_cuts_no_row() {
    common::require_display();
    let scenario =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/forearm.toml");
    let capture = gui::capture(&Options {
        scenario: Some(scenario),
        after: 1.0,
        size: Some([1024.0, 640.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-panel-forearm_1024x640.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());
    common::assert_panel_fits(&capture, "forearm at 1024x640");
}
