//! `safetrack run` / `compare` / no arguments, end to end: outputs written, and every bad
//! scenario refused with one clear line, a non-zero exit and nothing written.

use std::path::Path;
use std::process::{Command, Output};

fn safetrack(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the binary runs")
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn bad_scenarios_fail_with_one_line_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "unknown_key",
            "[scaling]\nenabled = true\ntau_lo = 1.0\n",
            &["bad.toml:3", "scaling.tau_lo", "unknown field"],
        ),
        (
            "wrong_type",
            "[controller]\nperiod = \"fast\"\n",
            &["bad.toml:2", "controller.period", "invalid type"],
        ),
        (
            "wrong_length",
            "[trajectory]\nq0 = [0.0, 0.0, 0.0]\nq1 = [0.0, 0.0, 0.0]\n",
            &["bad.toml:2", "trajectory.q0", "7 joints"],
        ),
        (
            "short_vector",
            "[obstacle]\npoint = [0.7, 0.0]\n",
            &["bad.toml:2", "obstacle.point", "length"],
        ),
        (
            "non_finite",
            "[contact]\nstiffness = nan\n",
            &["bad.toml:2", "contact.stiffness", "finite"],
        ),
        (
            "negative_duration",
            "[simulation]\nduration = -1.0\n",
            &["bad.toml:2", "simulation.duration", "positive"],
        ),
        (
            "negative_period",
            "[controller]\nperiod = -0.001\n",
            &["bad.toml:2", "controller.period", "positive"],
        ),
        (
            "tau_order",
            "[scaling]\ntau_low = 3.0\ntau_stop = 3.0\n",
            &["bad.toml:3", "scaling.tau_stop", "greater than"],
        ),
        (
            "zero_normal",
            "[obstacle]\nnormal = [0.0, 0.0, 0.0]\n",
            &["bad.toml:2", "obstacle.normal", "zero"],
        ),
        (
            "unknown_frame",
            "[contact]\nframe = \"nose\"\n",
            &["bad.toml:2", "contact.frame", "nose"],
        ),
        ("syntax", "[scaling\nenabled = true\n", &["bad.toml:1"]),
    ];
    for (name, text, needles) in cases {
        let dir = tmp.path().join(name);
        std::fs::create_dir(&dir).unwrap();
        std::fs::write(dir.join("bad.toml"), text).unwrap();
        let out = safetrack(&dir, &["run", "--scenario", "bad.toml", "--out", "out"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_ne!(out.status.code(), Some(0), "{name}: {stderr}");
        assert_eq!(
            stderr.trim_end().lines().count(),
            1,
            "{name}: not one line:\n{stderr}"
        );
        for n in *needles {
            assert!(stderr.contains(n), "{name}: {n:?} missing from {stderr:?}");
        }
        assert_eq!(
            entries(&dir),
            vec!["bad.toml"],
            "{name}: something was written"
        );
    }
}

#[test]
fn bad_set_and_missing_file_fail_cleanly_and_keep_existing_outputs() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    std::fs::write(out_dir.join("keep.txt"), "earlier results").unwrap();
    for args in [
        &["run", "--set", "scaling.enabled=maybe", "--out", "out"][..],
        &["run", "--set", "scaling.tau_stop=1", "--out", "out"][..],
        &["compare", "--set", "nosuch.field=1", "--out", "out"][..],
        &["run", "--scenario", "missing.toml", "--out", "out"][..],
    ] {
        let out = safetrack(tmp.path(), args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_ne!(out.status.code(), Some(0), "{args:?}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
        assert!(
            stderr.contains("--set") || stderr.contains("missing.toml"),
            "{stderr}"
        );
        assert_eq!(entries(&out_dir), vec!["keep.txt"]);
        assert_eq!(entries(tmp.path()), vec!["out"], "staging left behind");
    }
}

#[test]
fn a_diverging_run_stops_with_one_line_and_a_non_zero_exit() {
    let tmp = tempfile::tempdir().unwrap();
    // ωn = 1e4 rad/s cannot be held by a 1 ms zero-order hold: the state blows up within
    // a few ticks.
    let out = safetrack(
        tmp.path(),
        &[
            "run",
            "--set",
            "controller.natural_frequency=1e4",
            "--out",
            "res",
            "--quiet",
        ],
    );
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("diverged at t = "), "{err}");
    assert!(!tmp.path().join("res").exists());
}

#[test]
fn run_writes_log_summary_and_plots() {
    let tmp = tempfile::tempdir().unwrap();
    let seed = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/seed.toml");
    let out = safetrack(
        tmp.path(),
        &[
            "run",
            "--scenario",
            seed,
            "--set",
            "simulation.duration=1.6",
            "--set",
            "scaling.enabled=false",
            "--out",
            "res",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = tmp.path().join("res");
    let mut want = vec!["log.csv", "summary.json", "scenario.toml"];
    for p in ["joint_torques", "contact_force", "time_stamp", "joints"] {
        want.push(Box::leak(format!("{p}.png").into_boxed_str()));
        want.push(Box::leak(format!("{p}.svg").into_boxed_str()));
    }
    want.sort();
    assert_eq!(entries(&dir), want);
    assert_eq!(entries(tmp.path()), vec!["res"]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for key in [
        "peak_contact_force",
        "final_contact_force",
        "first_contact_time",
        "final_time_stamp",
        "final_fs",
        "peak_abs_torque",
        "final_joint_error",
        "sim_duration",
        "ticks",
        "wall_time_s",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(summary["ticks"], 1600);
    assert!(summary["first_contact_time"].as_f64().unwrap() > 1.3);
    assert_eq!(summary["peak_abs_torque"].as_array().unwrap().len(), 7);
    let csv = std::fs::read_to_string(dir.join("log.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "t",
        "s",
        "fs",
        "normal_force",
        "force_x",
        "contact_point_x",
        "plane_point_x",
        "q_right_j0",
        "qd_right_j6",
        "u_right_j3",
        "tau_ext_right_j1",
        "tau_true_right_j1",
    ] {
        assert!(header.split(',').any(|c| c == col), "log.csv lacks {col}");
    }
    assert_eq!(csv.lines().count(), 1601);
    // The effective scenario round-trips: it runs again as is.
    let again = safetrack(
        tmp.path(),
        &[
            "run",
            "--scenario",
            "res/scenario.toml",
            "--out",
            "res2",
            "--quiet",
        ],
    );
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let png = std::fs::read(dir.join("contact_force.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn no_arguments_compares_the_seed_into_safetrack_out() {
    let tmp = tempfile::tempdir().unwrap();
    let out = safetrack(tmp.path(), &[]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("| peak contact force (N)"), "{stdout}");
    let dir = tmp.path().join("safetrack-out");
    let names = entries(&dir);
    for want in [
        "comparison.md",
        "compare_contact_force.png",
        "compare_time_stamp.svg",
        "compare_joint_torques.png",
        "scaling_off",
        "scaling_on",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} missing: {names:?}");
    }
    let md = std::fs::read_to_string(dir.join("comparison.md")).unwrap();
    assert!(md.contains("final contact force"));
    let on: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("scaling_on/summary.json")).unwrap(),
    )
    .unwrap();
    let off: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("scaling_off/summary.json")).unwrap(),
    )
    .unwrap();
    assert!(on["final_contact_force"].as_f64().unwrap() < 20.0);
    assert!(off["final_contact_force"].as_f64().unwrap() > 80.0);
}
