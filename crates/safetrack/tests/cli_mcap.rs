//! `safetrack run --mcap` and `compare --mcap` (or a scenario's `[output] mcap = true`),
//! and `sweep --keep-logs --mcap`, end to end: `log.mcap` beside `log.csv`, read back with
//! the `mcap` crate's reader, one message per tick on every per-tick topic.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

fn safetrack(cwd: &Path, args: &[&str]) {
    let out = output(cwd, args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn output(cwd: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the binary runs")
}

/// The topics written at one fixed time or at their own rate, not once per tick.
const NOT_PER_TICK: [&str; 4] = [
    "/robot_description",
    "/tf_static",
    "/contacts",
    "/safetrack/verdicts",
];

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
    assert_eq!(n["/tf_static"], 1);
    // t = 0, then every 10 ms.
    assert_eq!(n["/safetrack/verdicts"], 31);
    for (topic, count) in &n {
        if !NOT_PER_TICK.contains(&topic.as_str()) {
            assert_eq!(*count, 300, "{topic}");
        }
    }
    // Nothing touches in the first 0.3 s: no contact wrenches, and 5 per-tick topics.
    assert!(!n.contains_key("/contacts"));
    assert_eq!(n.len(), 8, "{n:?}");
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

/// `[output] mcap = true` in the scenario asks for `log.mcap` as `--mcap` does.
#[test]
fn the_scenario_output_section_asks_for_log_mcap() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = tmp.path().join("s.toml");
    std::fs::write(&sc, "[simulation]\nduration = 0.2\n[output]\nmcap = true\n").unwrap();
    safetrack(tmp.path(), &["run", "--scenario", "s.toml", "--out", "r"]);
    let n = counts(&tmp.path().join("r/log.mcap"));
    assert_eq!(n["/joint_states"], 200);
    // The effective scenario says so too, and a scenario without the section writes none.
    let written = std::fs::read_to_string(tmp.path().join("r/scenario.toml")).unwrap();
    assert!(written.contains("[output]\nmcap = true"), "{written}");
    safetrack(
        tmp.path(),
        &["run", "--set", "simulation.duration=0.2", "--out", "plain"],
    );
    let plain = std::fs::read_to_string(tmp.path().join("plain/scenario.toml")).unwrap();
    assert!(!plain.contains("[output]"), "{plain}");
    assert!(!tmp.path().join("plain/log.mcap").exists());
    // A key the section has not is refused, naming it.
    std::fs::write(&sc, "[output]\nmcaps = true\n").unwrap();
    let out = output(tmp.path(), &["run", "--scenario", "s.toml", "--out", "bad"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("mcaps"), "{err}");
}

/// `sweep --keep-logs --mcap` writes each case's `log.mcap` beside its log; `--mcap`
/// alone is refused (no case log is kept to put it beside).
#[test]
fn sweep_keep_logs_mcap_writes_each_cases_log_mcap() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("s.toml"),
        "[axes]\n\"simulation.duration\" = [0.1, 0.2]\n",
    )
    .unwrap();
    let args = [
        "sweep", "--quiet", "--spec", "s.toml", "--out", "o", "--jobs", "1",
    ];
    let out = output(tmp.path(), &[&args[..], &["--mcap"]].concat());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("add --keep-logs"),
        "{err}"
    );
    assert!(!tmp.path().join("o").exists());
    safetrack(
        tmp.path(),
        &[&args[..], &["--keep-logs", "--mcap"]].concat(),
    );
    for (case, ticks) in [(0, 100), (1, 200)] {
        let dir = tmp.path().join(format!("o/cases/{case}"));
        assert!(dir.join("log.csv").exists());
        assert!(!dir.join("log.mcap.partial").exists());
        let n = counts(&dir.join("log.mcap"));
        assert_eq!(n["/joint_states"], ticks, "case {case}");
        assert_eq!(n["/safetrack/signals"], ticks, "case {case}");
    }
    // Kept logs without --mcap: none.
    safetrack(
        tmp.path(),
        &[
            "sweep",
            "--quiet",
            "--spec",
            "s.toml",
            "--out",
            "p",
            "--keep-logs",
        ],
    );
    assert!(tmp.path().join("p/cases/0/log.csv").exists());
    assert!(!tmp.path().join("p/cases/0/log.mcap").exists());
}
