//! The two time cursors at 1024x640 (issue 23, New, and defect 5): the seed run to 2.5 s,
//! a click on the torque scope at 1.0 s sets cursor A and a Shift+click at 1.45 s cursor
//! B. The readout gives each scope's signals at the ticks nearest the cursors, equal to an
//! independent headless run's log at those ticks, Δt = B − A, and each signal's peak in
//! the 5 s window (the 215.8 N impact for fn). At this size the 3D view's "rec" button,
//! the readout and the legends are whole. One window per process, so one test.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn cursor_readouts_are_the_logs_values_and_nothing_is_cut_at_1024x640() {
    common::require_display();
    let capture = gui::capture(&Options {
        after: 2.5,
        size: Some([1024.0, 640.0]),
        cursor_clicks: vec![1.0, 1.45],
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-cursors.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());
    eprintln!("readout: {:#?}", capture.readout_lines);

    // The cursors are where the clicks were, to a pixel's time.
    let [x0, x1] = capture.scope_x_ranges[0];
    let plot = capture.scope_plot_rects[0];
    let pixel = (x1 - x0) / (plot[2] - plot[0]) as f64;
    let [a, b] = capture.scope_cursors.map(|c| c.expect("both cursors set"));
    assert!((a - 1.0).abs() <= 2.0 * pixel, "A at {a}");
    assert!((b - 1.45).abs() <= 2.0 * pixel, "B at {b}");

    // An independent headless run of the seed: the log's rows.
    let mut simulation = sim::Simulation::new(&sim::Scenario::seed()).unwrap();
    for _ in 0..capture.scope_ticks {
        simulation.tick();
    }
    let log = simulation.log();
    let t = log.series("t");
    let nearest = |c: f64| {
        (0..t.len())
            .min_by(|&i, &j| (t[i] - c).abs().total_cmp(&(t[j] - c).abs()))
            .unwrap()
    };
    let (ia, ib) = (nearest(a), nearest(b));
    let names = simulation.model().joint_names();
    for r in &capture.scope_readouts {
        assert_eq!(r.times, [Some(t[ia]), Some(t[ib])], "{}", r.scope);
        assert_eq!(r.delta_t(), Some(t[ib] - t[ia]));
    }
    let value = |column: &str, i: usize| log.series(column)[i];
    // Torques: the scopes keep joint columns as f32.
    let torques = &capture.scope_readouts[0];
    assert_eq!(torques.series.len(), names.len());
    for (j, s) in torques.series.iter().enumerate() {
        let u = format!("u_{}", names[j]);
        let f32_of = |i| Some(value(&u, i) as f32 as f64);
        assert_eq!(s.at, [f32_of(ia), f32_of(ib)], "{u}");
    }
    let force = &capture.scope_readouts[1];
    assert_eq!(force.series[0].name, "fn");
    assert_eq!(
        force.series[0].at,
        [
            Some(value("normal_force", ia)),
            Some(value("normal_force", ib))
        ]
    );
    assert_eq!(
        force.series[1].at,
        [
            Some(value("normal_force_estimate", ia)),
            Some(value("normal_force_estimate", ib))
        ]
    );
    let stamp = &capture.scope_readouts[2];
    assert_eq!(
        stamp.series[0].at,
        [Some(value("s", ia)), Some(value("s", ib))]
    );
    assert_eq!(
        stamp.series[1].at,
        [Some(value("fs", ia)), Some(value("fs", ib))]
    );

    // The peak of fn in the window: the log's largest over the shown span, at its time.
    let fn_log = log.series("normal_force");
    let [f0, f1] = capture.scope_x_ranges[1];
    let (mut peak_t, mut peak) = (0.0, 0.0);
    for (i, &f) in fn_log.iter().enumerate() {
        if (f0..=f1).contains(&t[i]) && f.abs() > f64::abs(peak) {
            (peak_t, peak) = (t[i], f);
        }
    }
    assert!(peak > 150.0, "the impact ({peak} N)");
    assert_eq!(force.series[0].peak, Some((peak_t, peak)));
    assert!(
        capture
            .readout_lines
            .iter()
            .any(|l| l.contains("Δt = B − A")),
        "{:?}",
        capture.readout_lines
    );
    // The pointer rests on the torque scope after the clicks: the hover line is shown.
    assert!(
        capture.readout_lines[0].starts_with("t = "),
        "{:?}",
        capture.readout_lines[0]
    );
    common::assert_nothing_cut(&capture, "1024x640");
}
