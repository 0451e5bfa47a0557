//! No verdict before contact (issue 23, defect 6): the forearm scenario at t = 0, no tick
//! run, said "ISO/TS 15066 pass"; the window says "no contact yet" while no obstacle has
//! been touched. One window per process.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn the_forearm_before_contact_has_no_verdict() {
    common::require_display();
    let scenario =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/forearm.toml");
    let capture = gui::capture(&Options {
        scenario: Some(scenario),
        after: 0.0,
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-no-contact-yet.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    assert_eq!(capture.sim_time, 0.0);
    assert_eq!(capture.iso_shown, gui::panel::NO_CONTACT_YET);
    assert!(capture.contact_link.is_none());
}
