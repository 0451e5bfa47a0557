//! The timeline in a real window (Xvfb): run the seed to 2.5 s, put the replay cursor at
//! 1.0 s, and check that the 3D view draws the recorded arm of that instant: its frames
//! are where an independent headless run of the same scenario has them after as many
//! ticks, not where the live arm is; and every scope marks the cursor. One window per
//! process, so one test.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn the_cursor_replays_the_recorded_arm() {
    common::require_display();
    let (after, cursor) = (2.5, 1.0);
    let capture = gui::capture(&Options {
        after,
        replay_at: Some(cursor),
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-timeline-test.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    assert!(
        (capture.sim_time - after).abs() < 0.01,
        "the run went on to {after} s"
    );
    let (t0, t1) = capture.recorded.expect("the run was recorded");
    assert!(t0 == 0.0 && t1 > after - 0.02, "recorded {t0} .. {t1} s");
    let shown = capture.replay_shown.expect("the view replays");
    assert!(
        shown <= cursor && shown > cursor - gui::timeline::FRAME_SPACING - 1e-9,
        "the frame shown ({shown} s) is the last recorded at or before the cursor"
    );

    // The same scenario run headless to the shown instant and to the live one.
    let origins_after = |t: f64| -> Vec<[f64; 3]> {
        let sc = sim::Scenario::seed();
        let mut simulation = sim::Simulation::new(&sc).unwrap();
        let ticks = (t / simulation.period()).round() as usize;
        simulation.run_for(ticks);
        let model = simulation.model();
        let mut data = dynamics::Data::new(model);
        dynamics::forward_kinematics(model, &mut data, simulation.q());
        data.frame_pose
            .iter()
            .map(|p| p.translation.into())
            .collect()
    };
    let then = origins_after(shown);
    let now = origins_after(after);
    assert_eq!(capture.shown_frame_origins.len(), then.len());
    let gap = |a: &[[f64; 3]], b: &[[f64; 3]]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt())
            .fold(0.0, f64::max)
    };
    let replay_error = gap(&capture.shown_frame_origins, &then);
    let moved = gap(&now, &then);
    assert!(
        replay_error < 1e-9,
        "the replayed frames are off by {replay_error} m"
    );
    assert!(
        moved > 0.05,
        "the arm moved {moved} m between the two instants"
    );

    // Each scope draws the cursor's line where its time axis puts the cursor.
    let [w, _] = capture.image.size;
    let c = gui::scopes::CURSOR_COLOR;
    assert_eq!(capture.scope_plot_rects.len(), 3, "the seed's three scopes");
    for (rect, range) in capture.scope_plot_rects.iter().zip(&capture.scope_x_ranges) {
        let [x0, y0, x1, y1] = *rect;
        let at = x0 + ((cursor - range[0]) / (range[1] - range[0])) as f32 * (x1 - x0);
        let column_hits = |x: usize| {
            (y0 as usize + 2..y1 as usize - 2)
                .filter(|&y| {
                    let p = capture.image.pixels[y * w + x].to_srgba_unmultiplied();
                    (p[0] as i32 - c.r() as i32).abs() < 40
                        && (p[1] as i32 - c.g() as i32).abs() < 40
                        && (p[2] as i32 - c.b() as i32).abs() < 50
                })
                .count()
        };
        let best = (at as usize - 2..=at as usize + 2)
            .map(column_hits)
            .max()
            .unwrap();
        let height = (y1 - y0) as usize;
        assert!(
            best * 2 > height,
            "the cursor line at x = {at} spans the scope ({best} of {height} pixels)"
        );
    }
}
