//! The window's values are of the instant its time label says (issue 23, defect 2): run
//! the seed to 1.455 s, inside the impact, where fn changes by tens of newtons a tick, and
//! the label, the time stamp s, fn and the drawn arm are those of the 1.455 s row of an
//! independent headless run (they were the 1.454 s row's). One window per process.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn values_time_label_and_arm_are_of_one_tick() {
    common::require_display();
    let after = 1.455;
    let capture = gui::capture(&Options {
        after,
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");

    let mut simulation = sim::Simulation::new(&sim::Scenario::seed()).unwrap();
    let dt = simulation.period();
    let tick = (after / dt).round() as usize;
    let mut rows = Vec::new();
    for _ in 0..=tick {
        simulation.tick();
        let r = simulation.record();
        rows.push((r.t, r.s, r.normal_force, r.q.clone()));
    }
    let (t, s, fn_row, q) = rows[tick].clone();
    let previous = rows[tick - 1].2;
    assert!(
        (fn_row - previous).abs() > 1.0,
        "the instant tells neighbouring rows apart ({fn_row} vs {previous} N)"
    );
    assert!(
        (capture.sim_time - t).abs() < 1e-12,
        "label {} s",
        capture.sim_time
    );
    assert_eq!(capture.shown_s, s, "s of the {t} s row");
    assert_eq!(capture.shown_normal_force, fn_row, "fn of the {t} s row");

    let model = simulation.model();
    let mut data = dynamics::Data::new(model);
    dynamics::forward_kinematics(model, &mut data, &q);
    let gap = data
        .frame_pose
        .iter()
        .zip(&capture.shown_frame_origins)
        .map(|(p, o)| {
            let d: [f64; 3] = p.translation.into();
            (0..3).map(|k| (d[k] - o[k]).powi(2)).sum::<f64>().sqrt()
        })
        .fold(0.0, f64::max);
    assert!(gap < 1e-12, "the drawn arm is {gap} m from the row's");
}
