//! `safetrack sweep` end to end: rows equal the summaries of individual `safetrack run`s,
//! merged shards equal the unsharded sweep, a sweep killed with SIGKILL resumes with no
//! case lost or duplicated, and bad input is one located line with exit code 2.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn safetrack(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the binary runs")
}

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A short base (1 s instead of 5) so the sweeps stay quick in a debug build; the wall is
/// close enough to be hit within it.
const BASE: &str = "[simulation]\nduration = 1.0\n[trajectory]\nt_start = 0.0\nduration = 1.0\n";

fn write_sweep(dir: &Path, axes: &str) -> std::path::PathBuf {
    std::fs::write(dir.join("base.toml"), BASE).unwrap();
    let path = dir.join("sweep.toml");
    std::fs::write(&path, format!("scenario = \"base.toml\"\n[axes]\n{axes}")).unwrap();
    path
}

/// The table as CSV rows keyed by column, without the loops' wall times.
fn csv_rows(path: &Path, drop_wall: bool) -> Vec<BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let head: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            head.iter()
                .cloned()
                .zip(rec.unwrap().iter().map(String::from))
                .filter(|(k, _)| !(drop_wall && k == "wall_time_s"))
                .collect()
        })
        .collect()
}

/// The JSON summary flattened as the table flattens it (objects `a.b`, arrays `a[i]`).
fn flatten(prefix: &str, v: &serde_json::Value, out: &mut BTreeMap<String, serde_json::Value>) {
    match v {
        serde_json::Value::Object(o) => {
            for (k, v) in o {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        }
        serde_json::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), v, out);
            }
        }
        v => {
            out.insert(prefix.to_string(), v.clone());
        }
    }
}

const AXES: &str = "\"scaling.tau_stop\" = [4.0, 8.0]\n\"obstacle.point\" = [[0.75, 0.0, 0.0], [1.3, 0.0, 0.0]]\n\"sensors.velocity_noise\" = [0.02]\n";

#[test]
fn rows_equal_the_summaries_of_individual_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_sweep(tmp.path(), AXES);
    let out = tmp.path().join("out");
    let stdout = ok(&safetrack(
        tmp.path(),
        &[
            "--quiet",
            "sweep",
            "--spec",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "2",
        ],
    ));
    assert!(stdout.contains("4 cases: 4 ok"), "{stdout}");
    for f in [
        "results.parquet",
        "results.csv",
        "sweep.md",
        "journal.jsonl",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let rows = csv_rows(&out.join("results.csv"), false);
    assert_eq!(rows.len(), 4);
    let sets = [
        ["scaling.tau_stop=4.0", "obstacle.point=[0.75, 0.0, 0.0]"],
        ["scaling.tau_stop=4.0", "obstacle.point=[1.3, 0.0, 0.0]"],
        ["scaling.tau_stop=8.0", "obstacle.point=[0.75, 0.0, 0.0]"],
        ["scaling.tau_stop=8.0", "obstacle.point=[1.3, 0.0, 0.0]"],
    ];
    let mut touched = 0;
    for (id, (row, set)) in rows.iter().zip(sets).enumerate() {
        assert_eq!(row["case_id"], id.to_string());
        let run_dir = tmp.path().join(format!("run{id}"));
        let mut args = vec![
            "--quiet",
            "run",
            "--scenario",
            "base.toml",
            "--out",
            run_dir.to_str().unwrap(),
        ];
        for s in set.iter().chain(&["sensors.velocity_noise=0.02"]) {
            args.extend(["--set", s]);
        }
        ok(&safetrack(tmp.path(), &args));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(run_dir.join("summary.json")).unwrap())
                .unwrap();
        let mut flat = BTreeMap::new();
        flatten("", &summary, &mut flat);
        let mut compared = 0;
        for (k, v) in &flat {
            if k == "wall_time_s" || k.starts_with("units.") {
                continue;
            }
            // A summary key named like a scenario section (`obstacles`) is `summary.KEY`.
            let first = k.split(['.', '[']).next().unwrap();
            let column = k.replacen(first, &sweep::table::summary_column(first), 1);
            let cell = &row[&column];
            match v {
                serde_json::Value::Number(n) => {
                    // The table's text reads back exactly; serde_json's default reader of
                    // summary.json may round the last bit, so one unit of the last place.
                    let x: f64 = cell.parse().unwrap_or_else(|_| panic!("{k}: {cell:?}"));
                    let y = n.as_f64().unwrap();
                    assert!(
                        x == y || (x - y).abs() <= f64::EPSILON * y.abs(),
                        "case {id} {k}: {x} vs {y}"
                    );
                }
                serde_json::Value::Null => assert_eq!(cell, "", "case {id} {k}"),
                serde_json::Value::String(s) => assert_eq!(cell, s, "case {id} {k}"),
                serde_json::Value::Bool(b) => assert_eq!(cell, &b.to_string(), "case {id} {k}"),
                _ => unreachable!("flattened"),
            }
            compared += 1;
        }
        assert!(compared > 20, "only {compared} summary fields compared");
        let onsets: u64 = row["contact_onsets"].parse().unwrap();
        touched += usize::from(onsets > 0);
        // The trade-off's columns: fs never below its lowest, a false slowdown only when
        // nothing was touched.
        let min_fs: f64 = row["min_fs"].parse().unwrap();
        let final_fs: f64 = row["final_fs"].parse().unwrap();
        assert!(min_fs <= final_fs);
        let false_slowdown = row["false_slowdown"] == "true";
        assert_eq!(false_slowdown, onsets == 0 && min_fs < 0.95, "case {id}");
    }
    // The near wall is hit, the far one (1.3 m) is not.
    assert_eq!(touched, 2);
    let page = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    assert!(
        page.contains("Best cases by `mean_contact_force_last_0_5s`"),
        "{page}"
    );
    assert!(page.contains("Trade-off"), "{page}");
    assert!(out.join("plots/trade_off.svg").is_file());
    assert!(out
        .join("plots/mean_contact_force_last_0_5s_scaling_tau_stop_x_obstacle_point.svg")
        .is_file());
}

#[test]
fn shards_merged_equal_the_unsharded_sweep() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_sweep(
        tmp.path(),
        "\"scaling.tau_low\" = [1.0, 2.0, 9.0]\n\"scaling.tau_stop\" = [4.0, 8.0]\n",
    );
    let spec = spec.to_str().unwrap();
    let whole = tmp.path().join("whole");
    let cluster = tmp.path().join("cluster");
    let out = safetrack(
        tmp.path(),
        &[
            "--quiet",
            "sweep",
            "--spec",
            spec,
            "--out",
            whole.to_str().unwrap(),
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    ok(&out);
    // tau_low 9 is above both tau_stop: two invalid cases, reported before the run.
    assert_eq!(
        stderr
            .lines()
            .filter(|l| l.starts_with("invalid: case "))
            .count(),
        2,
        "{stderr}"
    );
    let c = cluster.to_str().unwrap();
    for k in [2, 3] {
        ok(&safetrack(
            tmp.path(),
            &[
                "--quiet",
                "sweep",
                "--spec",
                spec,
                "--out",
                c,
                "--shard",
                &format!("{k}/3"),
            ],
        ));
    }
    // Shard 1 is missing: refused, naming it.
    let refused = safetrack(tmp.path(), &["sweep", "merge", c]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("missing shard(s) 1-of-3"));
    // Shard 1 through the Slurm variables, as sbatch sets them for task 10 of 10..12.
    let out = Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args([
            "--quiet", "sweep", "--spec", spec, "--out", c, "--shard", "auto",
        ])
        .env("SLURM_ARRAY_TASK_ID", "10")
        .env("SLURM_ARRAY_TASK_MIN", "10")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert!(ok(&out).contains("shard 1/3"));
    assert!(cluster.join("shards/1-of-3.parquet").is_file());
    ok(&safetrack(tmp.path(), &["sweep", "merge", c]));
    let merged = csv_rows(&cluster.join("results.csv"), true);
    let single = csv_rows(&whole.join("results.csv"), true);
    assert_eq!(merged.len(), 6);
    assert_eq!(merged, single);
    let statuses: Vec<&str> = single.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(statuses, ["ok", "ok", "ok", "ok", "invalid", "invalid"]);
}

#[test]
fn a_sweep_killed_with_sigkill_resumes_with_no_case_lost_or_duplicated() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_sweep(
        tmp.path(),
        "\"scaling.tau_stop\" = { from = 4.0, to = 8.0, steps = 10 }\n",
    );
    let spec = spec.to_str().unwrap();
    let out = tmp.path().join("out");
    let journal = out.join("journal.jsonl");
    let lines = || std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count());
    let mut child = Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args([
            "--quiet",
            "sweep",
            "--spec",
            spec,
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "1",
        ])
        .current_dir(tmp.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // The header and at least two finished cases, then SIGKILL mid-sweep.
    let start = Instant::now();
    while lines() < 3 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no case finished"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before it could be killed"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = lines() - 1;
    assert!(
        done < 10,
        "the sweep finished before the kill ({done} cases)"
    );
    assert!(!out.join("results.parquet").exists());
    let stdout = ok(&safetrack(
        tmp.path(),
        &[
            "--quiet",
            "sweep",
            "--spec",
            spec,
            "--out",
            out.to_str().unwrap(),
        ],
    ));
    assert!(
        stdout.contains(&format!("{} run now", 10 - done)),
        "{stdout}"
    );
    assert!(stdout.contains(&format!("{done} already done")), "{stdout}");
    // Every case once in the journal and in the table, equal to an uninterrupted sweep.
    let text = std::fs::read_to_string(&journal).unwrap();
    let mut ids: Vec<u64> = text
        .lines()
        .skip(1)
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["case_id"]
                .as_u64()
                .unwrap()
        })
        .collect();
    ids.sort();
    assert_eq!(ids, (0..10).collect::<Vec<_>>());
    let fresh = tmp.path().join("fresh");
    ok(&safetrack(
        tmp.path(),
        &[
            "--quiet",
            "sweep",
            "--spec",
            spec,
            "--out",
            fresh.to_str().unwrap(),
        ],
    ));
    assert_eq!(
        csv_rows(&out.join("results.csv"), true),
        csv_rows(&fresh.join("results.csv"), true)
    );
    // Run again: nothing to do, the same table.
    let stdout = ok(&safetrack(
        tmp.path(),
        &[
            "--quiet",
            "sweep",
            "--spec",
            spec,
            "--out",
            out.to_str().unwrap(),
        ],
    ));
    assert!(
        stdout.contains("0 run now") && stdout.contains("10 already done"),
        "{stdout}"
    );
}

#[test]
fn bad_input_is_one_located_line_and_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_sweep(tmp.path(), "\"scaling.tau_stop\" = [4.0]\n");
    let spec_s = spec.to_str().unwrap();
    std::fs::write(
        tmp.path().join("typo.toml"),
        "scenario = \"base.toml\"\n[axes]\n\"scaling.tau_stp\" = [4.0]\n",
    )
    .unwrap();
    std::fs::write(
        tmp.path().join("all_bad.toml"),
        "scenario = \"base.toml\"\n[axes]\n\"scaling.tau_low\" = [9.0]\n",
    )
    .unwrap();
    let runs: &[(&[&str], &[&str])] = &[
        (
            &["sweep", "--spec", "typo.toml", "--out", "o1"],
            &[
                "typo.toml:3",
                "axes.\"scaling.tau_stp\"[0]",
                "unknown field",
            ],
        ),
        (
            &["sweep", "--spec", "missing.toml", "--out", "o2"],
            &["missing.toml", "cannot read"],
        ),
        (
            &["sweep", "--spec", "all_bad.toml", "--out", "o3"],
            &["all_bad.toml", "every case", "tau_low"],
        ),
        (
            &["sweep", "--spec", spec_s, "--out", "o4", "--shard", "4/3"],
            &["--shard 4/3", "K must be from 1 to N"],
        ),
        (
            &["sweep", "--spec", spec_s, "--out", "o5", "--shard", "auto"],
            &["--shard auto", "SLURM_ARRAY_TASK_ID"],
        ),
        (
            &["sweep", "--spec", spec_s, "--out", "o6", "--metric", "nope"],
            &["--metric nope", "not a numeric column", "nothing was run"],
        ),
        (&["sweep", "merge", "o7"], &["o7/shards", "cannot read"]),
    ];
    for (args, expected) in runs {
        let out = Command::new(env!("CARGO_BIN_EXE_safetrack"))
            .args(*args)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX")
            .current_dir(tmp.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
        for e in *expected {
            assert!(stderr.contains(e), "{args:?}: {stderr:?} lacks {e:?}");
        }
    }
    // Nothing was written for the refused sweeps (the metric too is checked before the
    // first case runs).
    for d in ["o1", "o2", "o3", "o4", "o5", "o6"] {
        assert!(!tmp.path().join(d).exists(), "{d} was created");
    }
    // Another sweep into a folder of results is refused and the folder kept.
    ok(&safetrack(
        tmp.path(),
        &["--quiet", "sweep", "--spec", spec_s, "--out", "o6"],
    ));
    let other = write_sweep(tmp.path(), "\"scaling.tau_stop\" = [5.0]\n");
    let out = safetrack(
        tmp.path(),
        &["sweep", "--spec", other.to_str().unwrap(), "--out", "o6"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("another sweep"));
}
