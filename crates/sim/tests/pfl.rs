//! Power and force limiting before the touch (`[pfl]`, ISO/TS 15066; the Safe Motion Unit
//! of Haddadin et al.): the chest scenario's impact comes before any reaction, so every
//! reaction strategy fails its transient limit; slowing the path on the way in, so that the
//! hand arrives no faster than the permissible speed of the body model, passes it. A path
//! with no person near runs at full speed.

use std::path::Path;

use sim::{Scenario, Simulation, Summary};

fn chest(sets: &[&str]) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/chest.toml");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::load(Some(&path), &sets).unwrap()
}

/// The run, its summary and the largest fs of every tick (and the smallest).
fn run(sc: &Scenario) -> (Summary, f64, f64) {
    let mut sim = Simulation::new(sc).unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    while !sim.finished() {
        let fs = sim.tick().fs;
        lo = lo.min(fs);
        hi = hi.max(fs);
    }
    (sim.summary(), lo, hi)
}

#[test]
fn every_reaction_fails_the_chest_and_the_speed_limit_passes_it() {
    for sets in [
        &["scaling.enabled=false"][..],
        &["scaling.enabled=true"][..],
        &["reaction.strategy=stop"][..],
        &["reaction.strategy=reflex"][..],
    ] {
        let (s, _, _) = run(&chest(sets));
        let v = &s.obstacles[0];
        assert_eq!(v.verdict, "fail", "{sets:?}: {v:?}");
        assert!(
            v.transient_margin.unwrap() < 0.0,
            "{sets:?}: the impact fails"
        );
        assert!(
            v.speed_ratio.unwrap() > 1.0,
            "{sets:?}: arrives too fast: {v:?}"
        );
    }
    let (free, _, _) = run(&chest(&["scaling.enabled=false"]));
    for sets in [
        &["pfl.enabled=true", "scaling.enabled=false"][..],
        &["pfl.enabled=true", "scaling.enabled=true"][..],
    ] {
        let (s, lo, _) = run(&chest(sets));
        let v = &s.obstacles[0];
        assert_eq!(v.verdict, "pass", "{sets:?}: {v:?}");
        let (arrival, permissible) = (v.first_contact_speed.unwrap(), v.permissible_speed.unwrap());
        assert!(
            arrival <= permissible,
            "{sets:?}: arrives at {arrival} m/s, {permissible} m/s permissible"
        );
        assert!(v.peak_contact_force < v.transient_limit.unwrap());
        assert!(lo < 1.0, "the path was slowed");
        // The cost: the hand gets there later than at full speed.
        assert!(s.first_contact_time.unwrap() > free.first_contact_time.unwrap());
    }
}

#[test]
fn with_no_person_near_the_path_runs_at_full_speed() {
    // The chest moved 3 m away (out of pfl.reach), and the seed itself with a far chest.
    let far = chest(&[
        "pfl.enabled=true",
        "scaling.enabled=false",
        "obstacles.chest.position=[0.9,3.0,0.35]",
    ]);
    let (s, lo, hi) = run(&far);
    assert_eq!((lo, hi), (1.0, 1.0), "fs stays 1 throughout");
    assert_eq!(s.obstacles[0].first_contact_speed, None);
    let (free, _, _) = run(&chest(&[
        "scaling.enabled=false",
        "obstacles.chest.position=[0.9,3.0,0.35]",
    ]));
    // The same path: s is integrated with pfl on (a sum of fs Δt) where it is t without,
    // so the two agree to rounding, not bit for bit.
    assert!((s.final_time_stamp - free.final_time_stamp).abs() < 1e-9);
    assert!((s.final_joint_error - free.final_joint_error).abs() < 1e-9);
}

#[test]
fn the_limit_needs_the_robots_shapes_and_a_body_region() {
    let mut sc = Scenario::seed();
    sc.apply_set("pfl.enabled=true").unwrap();
    let e = sc.validate().unwrap_err().to_string();
    assert!(
        e.contains("pfl.enabled") && e.contains("collision.links"),
        "{e}"
    );
    let mut sc = chest(&["pfl.enabled=true"]);
    sc.apply_set("collision.links=\"none\"").unwrap();
    assert!(sc
        .validate()
        .unwrap_err()
        .to_string()
        .contains("pfl.enabled"));
    for (field, value) in [
        ("pfl.deceleration", "0"),
        ("pfl.margin", "-1"),
        ("pfl.reach", "1e9"),
    ] {
        let mut sc = chest(&[]);
        let refused = sc
            .apply_set(&format!("{field}={value}"))
            .and_then(|()| sc.validate());
        let e = refused.unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
}
