//! s and fs on separate value axes (issue 23, defect 8): s grows with the run while fs
//! stays in 0..1, so on one axis fs was squashed to a sliver once s was large. With the
//! scaling off (fs = 1, s = t) run to 8 s of 10, fs = 1 is drawn at least half-way up the
//! time-stamp scope and its own axis at the right labels 1. One window per process.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn fs_keeps_its_own_axis_when_s_is_large() {
    common::require_display();
    let capture = gui::capture(&Options {
        sets: vec![
            "scaling.enabled=false".into(),
            "simulation.duration=10".into(),
        ],
        after: 8.0,
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-fs-axis.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    let k = 2; // the seed's third scope: s and fs
    let [y_lo, y_hi] = capture.scope_y_ranges[k];
    let fs = &capture.scope_traces[k]
        .iter()
        .find(|(n, _)| n == "fs")
        .expect("fs drawn")
        .1;
    let s = &capture.scope_traces[k]
        .iter()
        .find(|(n, _)| n == "s")
        .expect("s drawn")
        .1;
    let top_s = s.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
    assert!(top_s > 7.9, "s reached {top_s} s");
    let height = |v: f64| (v - y_lo) / (y_hi - y_lo);
    let fs_height = fs.iter().map(|p| height(p[1])).fold(0.0, f64::max);
    assert!(
        fs_height > 0.5,
        "fs = 1 is drawn at {:.0} % of the plot's height",
        100.0 * fs_height
    );
    let right = &capture.scope_fs_ticks[k];
    assert!(
        right.iter().any(|l| l == "1" || l == "1.0"),
        "fs axis labels {right:?}"
    );
}
