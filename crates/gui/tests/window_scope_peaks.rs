//! A scope never hides a maximum (issue 23, defect 1): with the seed run to 2.5 s in the
//! 5 s window at 1280x800, the normal-force scope's drawn fn holds, in every envelope
//! column, exactly the min and max of the ticks an independent headless run of the seed
//! logs in that column; and the drawn line's top pixel reaches the 215.8 N impact peak
//! (the mean line drew it at ~130 N). One window per process, so one test.

mod common;

use std::collections::BTreeMap;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn the_force_scope_draws_every_columns_min_and_max() {
    common::require_display();
    let capture = gui::capture(&Options {
        after: 2.5,
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-scope-peaks.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    // The seed's second scope is the normal force.
    let k = 1;
    let (name, drawn) = &capture.scope_traces[k][0];
    assert_eq!(name, "fn");
    let [x0, x1] = capture.scope_x_ranges[k];
    let width = capture.scope_column_widths[k];
    assert!(width > 0.0 && width < 0.02, "column width {width} s");

    // The log of an independent headless run: fn at each tick the window held.
    let mut simulation = sim::Simulation::new(&sim::Scenario::seed()).unwrap();
    let mut log = Vec::new();
    for _ in 0..capture.scope_ticks {
        simulation.tick();
        let r = simulation.record();
        log.push((r.t, r.normal_force));
    }
    let column = |t: f64| (t / width).floor() as i64;
    let mut expected = BTreeMap::<i64, (f64, f64)>::new();
    for &(t, f) in log.iter().filter(|(t, _)| (x0..=x1).contains(t)) {
        let m = expected
            .entry(column(t))
            .or_insert((f64::INFINITY, f64::NEG_INFINITY));
        *m = (m.0.min(f), m.1.max(f));
    }
    let mut shown = BTreeMap::<i64, (f64, f64)>::new();
    for p in drawn {
        let m = shown
            .entry(column(p[0]))
            .or_insert((f64::INFINITY, f64::NEG_INFINITY));
        *m = (m.0.min(p[1]), m.1.max(p[1]));
    }
    assert!(expected.len() > 100, "{} columns", expected.len());
    let mismatched: Vec<_> = expected
        .iter()
        .filter(|(c, m)| shown.get(c) != Some(m))
        .take(5)
        .map(|(c, m)| (c, m, shown.get(c)))
        .collect();
    assert!(
        mismatched.is_empty(),
        "columns whose drawn extent is not the log's min..max: {mismatched:?}"
    );
    let peak = log.iter().map(|p| p.1).fold(0.0, f64::max);
    assert!(peak > 150.0, "the seed's impact peak ({peak} N)");

    // On the screen: the highest pixel of fn's colour in the scope is at the peak.
    let [w, _] = capture.image.size;
    let [px0, py0, px1, py1] = capture.scope_plot_rects[k];
    let [y_lo, y_hi] = capture.scope_y_ranges[k];
    let c = gui::scopes::normal_force_color();
    let top = (py0 as usize..py1 as usize)
        .find(|&y| {
            (px0 as usize + 1..px1 as usize - 1).any(|x| {
                let p = capture.image.pixels[y * w + x].to_srgba_unmultiplied();
                (p[0] as i32 - c.r() as i32).abs() < 30
                    && (p[1] as i32 - c.g() as i32).abs() < 30
                    && (p[2] as i32 - c.b() as i32).abs() < 30
            })
        })
        .expect("fn is drawn");
    let per_pixel = (y_hi - y_lo) / (py1 - py0) as f64;
    let top_value = y_hi - (top as f64 + 0.5 - py0 as f64) * per_pixel;
    eprintln!("peak {peak:.1} N, drawn to {top_value:.1} N ({per_pixel:.2} N per pixel)");
    assert!(
        top_value >= peak - 3.0 * per_pixel,
        "the {peak:.1} N peak is drawn at {top_value:.1} N"
    );
}
