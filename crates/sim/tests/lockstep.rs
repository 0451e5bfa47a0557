//! Runs advanced in lockstep (the batched loop a sweep uses, `sim::run_lockstep`) end as
//! each run alone ends, to the bit: every summary field but `wall_time_s` and every
//! log.csv column of every tick. The lanes differ in what a sweep varies (the reaction's
//! law, scaling on or off, the run's length, so that lanes leave the batch at different
//! ticks), and one lane of the last group does not fit the batch (another integrator step)
//! and runs alone.

use std::path::Path;

use serde_json::Value;
use sim::{run_lockstep, Scenario, Simulation};

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn variants(base: &Scenario, sets: &[&[String]]) -> Vec<Scenario> {
    sets.iter()
        .map(|s| {
            let mut sc = base.clone();
            for set in *s {
                sc.apply_set(set).unwrap();
            }
            sc
        })
        .collect()
}

fn summary(sim: &Simulation) -> Value {
    let mut v = serde_json::to_value(sim.summary()).unwrap();
    v.as_object_mut().unwrap().remove("wall_time_s");
    v
}

/// Lockstep against alone for each scenario of `group` (run from its start to its end).
/// Returns what the lockstep loop did.
fn check(name: &str, group: &[Scenario]) -> sim::Lockstep {
    let mut batched: Vec<Simulation> = group.iter().map(|s| Simulation::new(s).unwrap()).collect();
    let mut ticks = vec![0usize; group.len()];
    let done = run_lockstep(&mut batched, |k, sim| {
        ticks[k] += 1;
        assert_eq!(sim.ticks_done(), ticks[k]);
    });
    for (k, sc) in group.iter().enumerate() {
        let mut alone = Simulation::new(sc).unwrap();
        let _ = alone.run_to_end(|_, _| {});
        let b = &batched[k];
        assert!(
            b.finished() || b.diverged().is_some(),
            "{name} lane {k} ran to its end"
        );
        assert_eq!(
            summary(b),
            summary(&alone),
            "{name} lane {k}: the summaries differ"
        );
        let (lb, la) = (b.log(), alone.log());
        assert_eq!(lb.columns(), la.columns());
        assert_eq!(lb.rows(), la.rows(), "{name} lane {k}: rows");
        for r in 0..la.rows() {
            for (c, (x, y)) in lb.row(r).iter().zip(la.row(r)).enumerate() {
                assert!(
                    x.to_bits() == y.to_bits(),
                    "{name} lane {k}, row {r}, column {}: {x} batched, {y} alone",
                    la.columns()[c]
                );
            }
        }
    }
    assert_eq!(done.batched + done.alone, ticks.iter().sum::<usize>());
    done
}

fn sets(duration: f64) -> [Vec<String>; 4] {
    [
        vec![],
        vec!["scaling.law=linear".into()],
        vec![format!("simulation.duration={}", 0.6 * duration)],
        vec!["scaling.enabled=false".into()],
    ]
}

/// The fast tier's case: the seed's first two seconds (the approach and the impact), four
/// lanes in one batch, one of them leaving it at 1.2 s.
#[test]
fn four_seed_variants_in_lockstep_equal_their_runs_alone() {
    let mut base = Scenario::seed();
    base.apply_set("simulation.duration=2").unwrap();
    let mut s = sets(2.0);
    // One lane with joint friction (read per plant from the batch's stage velocities).
    s[1].push("plant.viscous_friction=[0.4, 0.4, 0.3, 0.3, 0.1, 0.1, 0.1]".into());
    s[1].push("plant.coulomb_friction=[0.8, 0.8, 0.5, 0.5, 0.2, 0.2, 0.2]".into());
    let refs: Vec<&[String]> = s.iter().map(|v| v.as_slice()).collect();
    let done = check("seed", &variants(&base, &refs));
    // 1.2 s with four lanes, 0.8 s more with three: 2000 ticks each, 4 × 1200 + 3 × 800.
    assert_eq!(
        done,
        sim::Lockstep {
            batched: 7200,
            alone: 0
        }
    );
}

/// Every shipped scenario, whole: three lanes in the batch and a fourth on another
/// integrator step, which runs alone.
#[test]
#[ignore = "full tier: 72 runs of the shipped scenarios (a minute in a debug build)"]
fn every_shipped_scenario_in_lockstep_equals_its_runs_alone() {
    let mut names: Vec<_> = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 9, "the shipped scenarios");
    for path in names {
        let base = Scenario::from_file(&path).unwrap();
        let mut s = sets(base.simulation.duration);
        s[3] = vec![format!(
            "simulation.substeps={}",
            base.simulation.substeps + 1
        )];
        let refs: Vec<&[String]> = s.iter().map(|v| v.as_slice()).collect();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let group = variants(&base, &refs);
        let done = check(&name, &group);
        // The fourth lane's ticks, alone.
        let ticks = Simulation::new(&group[3]).unwrap().total_ticks();
        assert_eq!(done.alone, ticks, "{name}");
    }
}
