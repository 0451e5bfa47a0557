//! Runs overlaid (issue 23, New): the seed with scaling off is run headless to its end
//! and written as `safetrack run` writes a run (`report::write_run`, a folder
//! `scaling_off`); the window runs the seed with scaling on to 2.5 s with that folder as
//! `--overlay` at 1280x800. The force scope draws the overlay's fn as its own trace,
//! legend "fn (overlay: scaling_off)", whose every envelope column holds exactly the min
//! and max of the overlay log's normal_force in that column (so its 215.8 N peak and its
//! 90 N plateau past 2.5 s are drawn); the live fn still holds the live log's. Nothing is
//! cut at 1280x800 (defect 5). One window per process, so one test.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn the_overlay_draws_every_column_of_its_log() {
    common::require_display();
    let tmp = common::TempDir::new("overlay");
    let dir = tmp.0.join("scaling_off");
    let off = sim::Scenario::load(None, &["scaling.enabled=false".to_string()]).unwrap();
    let mut run = sim::Simulation::new(&off).unwrap();
    run.run_to_end(|_, _| {}).expect("the seed runs");
    report::write_run(&dir, &run).expect("the run is written");
    let t = run.log().series("t");
    let fn_off = run.log().series("normal_force");

    let capture = gui::capture(&Options {
        after: 2.5,
        size: Some([1280.0, 800.0]),
        overlay: Some(dir.clone()),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-overlay.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    // The live trace is still the live log's.
    common::assert_force_scope_draws_the_log(&capture, &sim::Scenario::seed(), 1);
    let traces = &capture.scope_overlay_traces[1];
    let names: Vec<&str> = traces.iter().map(|(n, _)| n.as_str()).collect();
    // The measured fn, not the dashed estimate (references are the live run's only).
    assert_eq!(names, ["fn (overlay: scaling_off)"]);
    let [x0, x1] = capture.scope_x_ranges[1];
    assert!(x1 >= 4.9, "the 5 s window reaches past the live run: {x1}");
    let log: Vec<(f64, f64)> = t.iter().copied().zip(fn_off.iter().copied()).collect();
    common::assert_trace_is_the_log(
        &traces[0].1,
        &log,
        [x0, x1],
        capture.scope_column_widths[1],
        "overlay fn",
        200,
    );
    // Its plateau past the live run's 2.5 s is drawn: scaling off keeps leaning on the wall.
    let late = traces[0].1.iter().filter(|p| p[0] > 4.0).map(|p| p[1]);
    assert!(late.fold(0.0, f64::max) > 50.0);
    // The time stamp scope overlays s and fs; the torque scope (per joint) draws them but
    // keeps no trace for the tests.
    let ts: Vec<&str> = capture.scope_overlay_traces[2]
        .iter()
        .map(|(n, _)| n.as_str())
        .collect();
    assert_eq!(
        ts,
        ["s (overlay: scaling_off)", "fs (overlay: scaling_off)"]
    );
    common::assert_nothing_cut(&capture, "1280x800");
}
