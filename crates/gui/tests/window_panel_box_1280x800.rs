//! The left panel with the box_on_table scenario at 1280x800 (issue 23, defects 4 and 5): it holds
//! more than fits, so a scroll bar is drawn without hovering, and no row is cut at the
//! right. One window per process, so one test.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn the_panel_shows_a_scroll_bar_and_cuts_no_row() {
    common::require_display();
    let scenario =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/box_on_table.toml");
    let capture = gui::capture(&Options {
        scenario: Some(scenario),
        after: 1.0,
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-panel-box_1280x800.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());
    common::assert_panel_fits(&capture, "box_on_table at 1280x800");
}
