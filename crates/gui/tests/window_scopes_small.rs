//! The scopes at the smallest supported size, 1024x640, before contact (t = 1.0 s): the
//! seed's torques, force and time stamp are smooth there, so no scope flags a cycle, and
//! the axes still carry several labels with the legends above the data, and nothing is
//! cut (the "rec" button, the readout with the scopes' key, the legends). One window per
//! process (winit), so one test.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn small_window_scopes_are_labelled_and_a_smooth_run_is_not_flagged() {
    common::require_display();
    let capture = gui::capture(&Options {
        after: 1.0,
        size: Some([1024.0, 640.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-scopes-small.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    assert_eq!(capture.scope_plot_rects.len(), 3);
    assert!(
        capture.scope_flags.is_empty(),
        "nothing alternates before contact: {:?}",
        capture.scope_flags
    );
    let [w, _] = capture.image.size;
    for (k, (plot, legend)) in capture
        .scope_plot_rects
        .iter()
        .zip(&capture.scope_legend_rects)
        .enumerate()
    {
        assert!(
            plot[2] <= w as f32 + 0.5,
            "scope {k} fits the window: {plot:?}"
        );
        assert!(
            legend[3] <= plot[1] + 0.5,
            "scope {k}: legend over the data"
        );
        assert!(
            capture.scope_x_ticks[k].len() >= 3,
            "scope {k}: time labels {:?}",
            capture.scope_x_ticks[k]
        );
        assert!(
            capture.scope_y_ticks[k].len() >= 2,
            "scope {k}: value labels {:?}",
            capture.scope_y_ticks[k]
        );
    }
    common::assert_nothing_cut(&capture, "1024x640 at 1.0 s");
}
