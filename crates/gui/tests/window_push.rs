//! The mouse push in the window (issue 23, New): a scripted Ctrl+drag on the forearm
//! (right_l4) at 0.6 s while the seed runs with its scaling on grabs it, and 0.3 s of
//! pulling later the spring still holds it: the push is drawn (its arrow and label in the
//! push colour near the grabbed point) and the reaction responds (the time stamp's rate fs
//! shown is below 1: the scaling saw ‖τ̂ext‖ pass tau_low). One window per process.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn a_ctrl_drag_on_the_forearm_pushes_it_and_the_scaling_reacts() {
    common::require_display();
    let capture = gui::capture(&Options {
        after: 0.6,
        size: Some([1280.0, 800.0]),
        push: Some(gui::shot::ScriptedPush {
            link: "right_l4".into(),
            drag: [70.0, -50.0],
            hold: 0.3,
        }),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-push.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());
    eprintln!("notices: {:?}", capture.notices);
    let push = capture.push.expect("the push is held at the capture");
    let newtons = push.force.norm();
    eprintln!(
        "t = {:.3} s, push {newtons:.1} N at {:?}, fs = {:.3}",
        capture.sim_time, push.point, capture.shown_fs
    );
    assert!(
        (capture.sim_time - 0.9).abs() < 0.002,
        "t = {}",
        capture.sim_time
    );
    assert!(newtons > 5.0, "the spring pulls ({newtons} N)");
    assert!(
        capture.shown_fs < 1.0,
        "the scaling reacts to the push: fs = {}",
        capture.shown_fs
    );
    // The arrow and its label in the push colour within 200 px of the grabbed point.
    let [px, py] = capture.push_pixel.expect("the grabbed point is on screen");
    let [w, h] = capture.image.size;
    let c = gui::overlay::PUSH_COLOR;
    let mut near = 0;
    for y in (py as i64 - 200).max(0)..(py as i64 + 200).min(h as i64) {
        for x in (px as i64 - 200).max(0)..(px as i64 + 200).min(w as i64) {
            let p = capture.image.pixels[y as usize * w + x as usize].to_srgba_unmultiplied();
            if (0..3).all(|i| (p[i] as i32 - [c.r(), c.g(), c.b()][i] as i32).abs() < 40) {
                near += 1;
            }
        }
    }
    assert!(near > 60, "{near} pixels of the push colour near its point");
}
