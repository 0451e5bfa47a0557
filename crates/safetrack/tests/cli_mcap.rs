//! `safetrack run --mcap` and `compare --mcap`, end to end: `log.mcap` beside `log.csv`,
//! read back with the `mcap` crate's reader, one message per tick on every per-tick topic.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

fn safetrack(cwd: &Path, args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Messages per topic.
fn counts(path: &Path) -> BTreeMap<String, usize> {
    let bytes = std::fs::read(path).unwrap();
    let mut n = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        *n.entry(m.unwrap().channel.topic.clone()).or_insert(0) += 1;
    }
    n
}

#[test]
fn run_mcap_writes_a_message_per_tick_on_every_topic() {
    let tmp = tempfile::tempdir().unwrap();
    let set = ["--set", "simulation.duration=0.3"];
    safetrack(
        tmp.path(),
        &[&["run", "--mcap", "--out", "r"], &set[..]].concat(),
    );
    let n = counts(&tmp.path().join("r/log.mcap"));
    assert!(!tmp.path().join("r/log.mcap.partial").exists());
    assert_eq!(n["/robot_description"], 1);
    for (topic, count) in &n {
        if topic != "/robot_description" && topic != "/contacts" {
            assert_eq!(*count, 300, "{topic}");
        }
    }
    // Nothing touches in the first 0.3 s: no contact wrenches, and 10 per-tick topics.
    assert!(!n.contains_key("/contacts"));
    assert_eq!(n.len(), 11, "{n:?}");
    // Without the flag, no log.mcap.
    safetrack(tmp.path(), &[&["run", "--out", "plain"], &set[..]].concat());
    assert!(!tmp.path().join("plain/log.mcap").exists());
    assert!(tmp.path().join("plain/log.csv").exists());
}

#[test]
fn compare_mcap_writes_one_per_run() {
    let tmp = tempfile::tempdir().unwrap();
    let args = [
        "compare",
        "--mcap",
        "--strategies",
        "off,scaling",
        "--set",
        "simulation.duration=0.3",
        "--out",
        "c",
    ];
    safetrack(tmp.path(), &args);
    for run in ["scaling_off", "scaling_on"] {
        let n = counts(&tmp.path().join("c").join(run).join("log.mcap"));
        assert_eq!(n["/joint_states"], 300, "{run}");
    }
}
