//! The approach scope (issue 23, "Limits drawn"): the chest scenario with `[pfl]` on at
//! 1280x800 to 1.0 s, the first scope showing each body region's approach speed against
//! its permissible speed. Its two series are the log's `pfl_speed_chest` and
//! `pfl_permissible_chest` of an independent headless run: every envelope column holds
//! their min and max there. One window per process, so one test.

mod common;

use gui::scopes::ScopeKind;
use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn the_approach_scope_draws_the_logs_pfl_columns() {
    common::require_display();
    let scenario =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/chest.toml");
    let sets = vec!["pfl.enabled=true".to_string()];
    let capture = gui::capture(&Options {
        scenario: Some(scenario.clone()),
        sets: sets.clone(),
        after: 1.0,
        size: Some([1280.0, 800.0]),
        scope_kinds: Some(vec![ScopeKind::Approach, ScopeKind::NormalForce]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-approach.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    let sc = sim::Scenario::load(Some(&scenario), &sets).unwrap();
    let mut simulation = sim::Simulation::new(&sc).unwrap();
    for _ in 0..capture.scope_ticks {
        simulation.tick();
    }
    assert_eq!(simulation.approach_names(), ["chest"]);
    let log = simulation.log();
    let t = log.series("t");
    let traces = &capture.scope_traces[0];
    let names: Vec<&str> = traces.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["chest approach", "chest permissible"]);
    for ((name, drawn), column) in traces
        .iter()
        .zip(["pfl_speed_chest", "pfl_permissible_chest"])
    {
        let values = log.series(column);
        assert!(values.iter().any(|v| v.is_finite()), "{column} logged");
        let pairs: Vec<(f64, f64)> = t.iter().copied().zip(values).collect();
        common::assert_trace_is_the_log(
            drawn,
            &pairs,
            capture.scope_x_ranges[0],
            capture.scope_column_widths[0],
            name,
            // 1 s of the 5 s window on ~470 pixels.
            60,
        );
    }
    // The permissible speed is in m/s, a fraction of a metre per second for the chest.
    let permissible = traces[1].1.iter().map(|p| p[1]).fold(0.0, f64::max);
    assert!(permissible > 0.05 && permissible < 2.0, "{permissible} m/s");
}
