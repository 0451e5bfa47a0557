//! `safetrack run --event`: a live setting changed at a time, the change visible in
//! log.csv's columns, carried into the written scenario.toml so that running it again
//! gives the same summary; a bad event refused with one line; a start inside the wall
//! warned about.

use std::path::Path;
use std::process::{Command, Output};

fn safetrack(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the binary runs")
}

fn summary_without_wall_time(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v.as_object_mut().unwrap().remove("wall_time_s");
    v
}

/// The values of one column of a log.csv.
fn column(dir: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("log.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|c| *c == name).unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn an_event_from_the_command_line_is_logged_written_and_replays() {
    let tmp = tempfile::tempdir().unwrap();
    let out = safetrack(
        tmp.path(),
        &[
            "run",
            "--quiet",
            "--set",
            "simulation.duration=2.5",
            "--event",
            "2.0:scaling.enabled=false",
            "--event",
            "1.0:controller.natural_frequency=12",
            "--out",
            "first",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let first = tmp.path().join("first");
    let t = column(&first, "t");
    let on = column(&first, "scaling_enabled");
    let wn = column(&first, "natural_frequency");
    let off_at = on.iter().position(|v| *v == 0.0).unwrap();
    assert!(
        (t[off_at] - 2.0).abs() < 1e-9,
        "switched off at {}",
        t[off_at]
    );
    let faster_at = wn.iter().position(|v| *v == 12.0).unwrap();
    assert!(
        (t[faster_at] - 1.0).abs() < 1e-9,
        "gains changed at {}",
        t[faster_at]
    );
    let scenario = std::fs::read_to_string(first.join("scenario.toml")).unwrap();
    assert!(scenario.contains("[[events]]"), "{scenario}");

    let out = safetrack(
        tmp.path(),
        &[
            "run",
            "--quiet",
            "--scenario",
            "first/scenario.toml",
            "--out",
            "again",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let a = summary_without_wall_time(&first);
    assert_eq!(a["scaling_enabled"], serde_json::Value::Bool(false));
    assert_eq!(a, summary_without_wall_time(&tmp.path().join("again")));
}

#[test]
fn a_bad_event_is_one_line_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    for (event, needle) in [
        ("2.0:scaling.enabled=maybe", "true or false"),
        ("9:scaling.enabled=false", "outside [0, 5]"),
        ("1:nosuch.key=1", "unknown key"),
        ("scaling.enabled=false", "T:KEY=VALUE"),
    ] {
        let out = safetrack(tmp.path(), &["run", "--event", event, "--out", "out"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{event}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{event}: {stderr}");
        assert!(stderr.contains(&format!("--event {event}")), "{stderr}");
        assert!(stderr.contains(needle), "{event}: {stderr}");
        assert!(!tmp.path().join("out").exists());
    }
}

#[test]
fn a_start_inside_the_wall_is_warned_about_and_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = safetrack(
        tmp.path(),
        &[
            "run",
            "--quiet",
            "--set",
            "simulation.duration=0.05",
            "--set",
            "obstacle.point=[0.45, 0, 0]",
            "--out",
            "out",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("warning:") && stderr.contains("inside the obstacle"),
        "{stderr}"
    );
}

/// The rows of a results.csv, each as (column, cell) pairs.
fn rows(path: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let head: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            head.iter()
                .cloned()
                .zip(rec.unwrap().iter().map(String::from))
                .collect()
        })
        .collect()
}

/// A sweep's base scenario carries its events into every case, and the whole `events`
/// list is a field an axis can sweep (its entries become columns).
#[test]
fn sweeps_run_the_base_scenarios_events_and_can_sweep_them() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("base.toml"),
        "[simulation]\nduration = 1.0\n[trajectory]\nt_start = 0.0\nduration = 1.0\n\
         [[events]]\nt = 0.5\nset = { \"scaling.enabled\" = false }\n",
    )
    .unwrap();
    std::fs::write(
        tmp.path().join("sweep.toml"),
        "scenario = \"base.toml\"\n[axes]\n\"scaling.tau_stop\" = [4.0, 8.0]\n",
    )
    .unwrap();
    std::fs::write(
        tmp.path().join("sweep_events.toml"),
        "scenario = \"base.toml\"\n[axes]\n\
         events = [[], [{ t = 0.2, set = { \"scaling.enabled\" = false } }]]\n",
    )
    .unwrap();
    for (spec, out) in [("sweep.toml", "out"), ("sweep_events.toml", "out_events")] {
        let o = safetrack(
            tmp.path(),
            &["--quiet", "sweep", "--spec", spec, "--out", out],
        );
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let swept = rows(&tmp.path().join("out/results.csv"));
    assert!(swept.iter().all(|r| r["scaling_enabled"] == "false"));
    // A case equals the single run of the base with its value.
    let o = safetrack(
        tmp.path(),
        &[
            "run",
            "--quiet",
            "--scenario",
            "base.toml",
            "--set",
            "scaling.tau_stop=8.0",
            "--out",
            "one",
        ],
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let one = summary_without_wall_time(&tmp.path().join("one"));
    let peak: f64 = swept[1]["peak_contact_force"].parse().unwrap();
    assert_eq!(peak, one["peak_contact_force"].as_f64().unwrap());

    let by_events = rows(&tmp.path().join("out_events/results.csv"));
    assert_eq!(by_events[0]["scaling_enabled"], "true");
    assert_eq!(by_events[1]["scaling_enabled"], "false");
    assert_eq!(by_events[1]["events[0].t"], "0.2");
}
