//! The shipped scenarios' results, pinned: `summary.json` of each file in `scenarios/`,
//! every field but `wall_time_s`, must equal the committed one to the last bit (the
//! fixtures are `summary.json` as written, and `float_roundtrip` reads them back exactly).
//! A change of behaviour shows here first; refresh a fixture only for a change that is
//! meant, and say so in the commit.
//!
//! `fixtures/summaries/linear/` holds each scenario run with `scaling.law = "linear"`, the
//! seed's law: when the `second_order` law became the default (issue 9) these were still
//! the results from before it to the last bit, and the law must keep giving them. (Both
//! sets were refreshed once since, when the built-in Sawyer's helper links got valid
//! inertias: the merged bodies moved in the last bits.) Fields added to the summary after a fixture was
//! written are not compared.
//!
//! `SAFETRACK_WRITE_PINS=forearm,box_on_table cargo test -p safetrack-sim --test
//! pinned_summaries` rewrites the named fixtures (both folders) from the current code.

use std::path::Path;

use serde_json::Value;
use sim::{Scenario, Simulation};

const SCENARIOS: [&str; 9] = [
    "seed",
    "wall_away",
    "moving_wall",
    "pushing_wall",
    "momentum_observer",
    // Whole-arm contact (issue 10), pinned from their first run.
    "forearm",
    "box_on_table",
    "hand_into_wrist",
    // Power and force limiting (issue 21), pinned from its first run.
    "chest",
];

#[test]
fn every_shipped_scenario_reproduces_its_pinned_summary() {
    compare_with_pins("", &[]);
}

#[test]
fn the_linear_law_reproduces_the_results_from_before_the_second_order_law() {
    compare_with_pins("linear/", &["scaling.law=linear"]);
}

fn compare_with_pins(folder: &str, sets: &[&str]) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let listed: Vec<String> = std::fs::read_dir(root.join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    for name in &listed {
        assert!(
            SCENARIOS.contains(&name.as_str()),
            "scenarios/{name}.toml has no pinned summary"
        );
    }
    let mut differences = Vec::new();
    for name in SCENARIOS {
        let mut sc = Scenario::from_file(root.join(format!("scenarios/{name}.toml"))).unwrap();
        for set in sets {
            sc.apply_set(set).unwrap();
        }
        let mut sim = Simulation::new(&sc).unwrap();
        sim.set_logging(false);
        let got = serde_json::to_value(sim.run_to_end(|_, _| {}).unwrap()).unwrap();
        let path = root.join(format!(
            "crates/sim/tests/fixtures/summaries/{folder}{name}.json"
        ));
        let rewrite = std::env::var("SAFETRACK_WRITE_PINS")
            .is_ok_and(|names| names.split(',').any(|n| n.trim() == name));
        if rewrite {
            std::fs::write(&path, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
        }
        let pinned: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        for (key, want) in pinned.as_object().unwrap() {
            if key == "wall_time_s" {
                continue;
            }
            let have = got.get(key).unwrap_or(&Value::Null);
            if have != want {
                differences.push(format!("{name}: {key} = {have}, pinned {want}"));
            }
        }
    }
    assert!(differences.is_empty(), "{}", differences.join("\n"));
}
