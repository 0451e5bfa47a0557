//! The scopes in the window (Xvfb in CI) with the seed's linear scaling law, which settles
//! into a two-tick limit cycle once the hand touches the wall (about t = 1.5 s): at 2.5 s
//! the torque scope flags the cycle, the legends sit above the data (nothing covers the
//! newest ticks at the right), and both axes carry several readable tick labels at
//! 1280x800. One window per process (winit), so one test.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn scopes_flag_the_two_tick_cycle_keep_legends_off_the_data_and_label_their_axes() {
    common::require_display();
    let capture = gui::capture(&Options {
        sets: vec!["scaling.law=linear".into()],
        after: 2.5,
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-scopes-test.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    // The seed's three scopes.
    assert_eq!(capture.scope_plot_rects.len(), 3, "three scopes by default");
    assert_eq!(capture.scope_legend_rects.len(), 3);
    for (k, (plot, legend)) in capture
        .scope_plot_rects
        .iter()
        .zip(&capture.scope_legend_rects)
        .enumerate()
    {
        assert!(
            plot[2] > plot[0] + 100.0 && plot[3] > plot[1] + 40.0,
            "scope {k}: {plot:?}"
        );
        // The legend ends above the data rectangle: it covers no tick, new or old.
        assert!(
            legend[3] <= plot[1] + 0.5,
            "scope {k}: legend {legend:?} reaches into the plot {plot:?}"
        );
        // Readable ticks: the 5 s window has a label every second or two, the value axis
        // at least two.
        let x = &capture.scope_x_ticks[k];
        let y = &capture.scope_y_ticks[k];
        assert!(x.len() >= 3, "scope {k}: time labels {x:?}");
        assert!(x.iter().any(|l| l == "2" || l == "2.0"), "scope {k}: {x:?}");
        assert!(y.len() >= 2, "scope {k}: value labels {y:?}");
    }
    // The labels are drawn at full strength: under each scope's time axis the brightest
    // grey is that of the panel's text (egui's dark theme draws text at grey ~140; a
    // faded-in label, as the seed's were, stays far below).
    let [w, _h] = capture.image.size;
    for plot in &capture.scope_plot_rects {
        let (x0, x1) = (plot[0] as usize, plot[2] as usize);
        let band = (plot[3] as usize + 2)..(plot[3] as usize + 18);
        let brightest = band
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .map(|(x, y)| capture.image.pixels[y * w + x].to_srgba_unmultiplied())
            .map(|p| p[0].min(p[1]).min(p[2]))
            .max()
            .unwrap_or(0);
        eprintln!("brightest tick-label grey under {plot:?}: {brightest}");
        assert!(
            brightest >= 130,
            "tick labels under {plot:?} are dim (grey {brightest})"
        );
    }
    // The two-tick cycle is named on the torque scope.
    assert!(
        capture
            .scope_flags
            .iter()
            .any(|f| f.contains("every tick (2-tick cycle)") && f.contains("j")),
        "flags: {:?}",
        capture.scope_flags
    );
}
