//! A loop that blows up shows a banner over the 3D view and the window stays up (Xvfb in CI:
//! `xvfb-run -a cargo test -p safetrack-gui -- --include-ignored`). Its own file: one window per process.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn a_diverging_run_shows_the_failure_banner() {
    common::require_display();
    // ωn = 1e4 rad/s cannot be held by a 1 ms controller: NaN within a few ticks.
    let capture = gui::capture(&Options {
        sets: vec!["controller.natural_frequency=10000".into()],
        after: 0.5,
        size: Some([1024.0, 700.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame although the loop failed");
    let failure = capture
        .failure
        .clone()
        .expect("the loop reports its failure");
    assert!(
        failure.contains("NaN") || failure.contains("diverged"),
        "{failure}"
    );
    assert!(
        capture.sim_time < 0.1,
        "stopped at once (t = {})",
        capture.sim_time
    );

    // The banner: a dark red strip across the top of the 3D view, over it (the layout does
    // not move when the loop fails), under the view's top line.
    let [w, _] = capture.image.size;
    let [x0, y0, x1, _] = capture.view_rect;
    let row = (y0 + 50.0) as usize;
    let red = (x0 as usize..x1 as usize)
        .filter(|&x| {
            let p = capture.image.pixels[row * w + x].to_srgba_unmultiplied();
            p[0] > 90 && p[1] < 50 && p[2] < 50
        })
        .count();
    assert!(
        red as f32 > 0.5 * (x1 - x0),
        "a red banner spans the view ({red} red pixels of {})",
        x1 - x0
    );
}
