//! Continuing a run past its duration (the GUI's "+5 s"): a run extended after it
//! finished is the run that was that long from the start.

use sim::{Scenario, Simulation};

fn seed(sets: &[&str]) -> Scenario {
    let mut sc = Scenario::seed();
    for s in sets {
        sc.apply_set(s).unwrap();
    }
    sc
}

#[test]
fn an_extended_run_equals_the_longer_run() {
    for law in ["off", "on"] {
        let enabled = if law == "on" { "true" } else { "false" };
        let set = format!("scaling.enabled={enabled}");
        let mut short = Simulation::new(&seed(&[&set])).unwrap();
        short.run_to_end(|_, _| {}).unwrap();
        assert!(short.finished());
        short.extend(1.5).unwrap();
        assert!(!short.finished(), "an extended run goes on");
        let mut extended = short.run_to_end(|_, _| {}).unwrap();

        let mut long = Simulation::new(&seed(&[&set, "simulation.duration=6.5"])).unwrap();
        let mut reference = long.run_to_end(|_, _| {}).unwrap();
        assert_eq!(short.ticks_done(), long.ticks_done());
        assert_eq!(short.scenario().simulation.duration, 6.5);
        // Wall-clock time is the only field that may differ.
        extended.wall_time_s = 0.0;
        reference.wall_time_s = 0.0;
        assert_eq!(extended, reference, "scaling {law}");
        assert_eq!(short.log().rows(), long.log().rows());
    }
}

#[test]
fn an_extension_shorter_than_the_closing_window_or_after_divergence_is_refused() {
    let mut sim = Simulation::new(&seed(&[])).unwrap();
    for bad in [0.1, -1.0, f64::NAN] {
        let e = sim.extend(bad).unwrap_err();
        assert!(e.contains("at least 0.5 s"), "{e}");
    }
    // A 10⁹ kg payload on the hand: the arm falls through anything the controller can do.
    let mut diverging = Simulation::new(&seed(&["plant.payload_mass=1e9"])).unwrap();
    diverging.run_to_end(|_, _| {}).unwrap_err();
    let e = diverging.extend(1.0).unwrap_err();
    assert!(e.contains("diverged"), "{e}");
    assert!(diverging.finished());
}
