//! Limits drawn (issue 23, New): with the chest scenario the force scope draws the chest's
//! ISO/TS 15066 transient and quasi-static limits as labelled dashed lines (in the value
//! range, at the rows their values map to), and the ‖τ̂ext‖ scope its tau_low and tau_stop.
//! One window per process.

mod common;

use gui::Options;

/// Pixels of `colour` (within 40 per channel) on rows `y - 1 ..= y + 1` of `rect`.
fn on_row(capture: &gui::Capture, rect: [f32; 4], y: f32, colour: eframe::egui::Color32) -> usize {
    let [w, _] = capture.image.size;
    let c = [colour.r(), colour.g(), colour.b()];
    let mut n = 0;
    for row in (y.round() as usize - 1)..=(y.round() as usize + 1) {
        for x in rect[0] as usize + 1..rect[2] as usize - 1 {
            let p = capture.image.pixels[row * w + x].to_srgba_unmultiplied();
            if (0..3).all(|i| (p[i] as i32 - c[i] as i32).abs() < 40) {
                n += 1;
            }
        }
    }
    n
}

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn the_force_scope_draws_the_body_regions_limits() {
    common::require_display();
    let scenario =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/chest.toml");
    let capture = gui::capture(&Options {
        scenario: Some(scenario),
        after: 1.2,
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-force-limits.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());
    let k = 1; // the normal force scope
    let limits = &capture.scope_limits[k];
    eprintln!("limits {limits:?}, y range {:?}", capture.scope_y_ranges[k]);
    let labels: Vec<&str> = limits.iter().map(|l| l.0.as_str()).collect();
    assert!(
        labels.iter().any(|l| l.starts_with("chest transient"))
            && labels.iter().any(|l| l.starts_with("chest quasi-static")),
        "{labels:?}"
    );
    let rect = capture.scope_plot_rects[k];
    let [lo, hi] = capture.scope_y_ranges[k];
    for (label, v) in limits {
        assert!(
            lo < *v && *v < hi,
            "{label} ({v} N) outside the value range {lo} .. {hi}"
        );
        let y = rect[1] + ((hi - v) / (hi - lo)) as f32 * (rect[3] - rect[1]);
        let transient = label.contains("transient");
        let n = on_row(&capture, rect, y, gui::scopes::limit_color(transient));
        assert!(n >= 40, "{label}: {n} pixels of its line at row {y}");
    }
}
