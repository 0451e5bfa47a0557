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

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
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
fn a_diverging_run_is_written_then_reported_with_one_line_and_exit_1() {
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
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("diverged at t = "), "{err}");
    assert!(err.contains("res"), "{err}");
    let dir = tmp.path().join("res");
    assert_eq!(entries(tmp.path()), vec!["res"], "staging left behind");
    for f in [
        "summary.json",
        "log.csv",
        "scenario.toml",
        "joint_torques.png",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing: {:?}", entries(&dir));
    }
    let summary = read_json(&dir.join("summary.json"));
    assert_eq!(summary["status"], "diverged");
    assert_eq!(
        summary["iso_verdict"], "invalid",
        "a diverged run is never judged pass"
    );
    let at = summary["diverged_at"].as_f64().unwrap();
    assert!(at > 0.0 && at < 0.1, "{at}");
    // Every tick up to the bad one is in the log, the bad one last.
    let ticks = summary["ticks"].as_u64().unwrap() as usize;
    let csv = std::fs::read_to_string(dir.join("log.csv")).unwrap();
    assert_eq!(csv.lines().count(), ticks + 1);
    let last_t: f64 = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((last_t - at).abs() < 1e-9, "{last_t} vs {at}");
}

#[test]
fn a_diverging_comparison_writes_both_runs_and_names_them() {
    let tmp = tempfile::tempdir().unwrap();
    let out = safetrack(
        tmp.path(),
        &[
            "compare",
            "--set",
            "controller.natural_frequency=1e4",
            "--out",
            "cmp",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("scaling off: the run diverged at t = ")
            && err.contains("scaling on: the run diverged at t = "),
        "{err}"
    );
    let dir = tmp.path().join("cmp");
    for run in ["scaling_off", "scaling_on"] {
        assert_eq!(
            read_json(&dir.join(run).join("summary.json"))["status"],
            "diverged"
        );
    }
    let md = std::fs::read_to_string(dir.join("comparison.md")).unwrap();
    assert!(
        md.contains("| status ") && md.contains("diverged at"),
        "{md}"
    );
    assert!(dir.join("compare_contact_force.png").is_file());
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
    let stdout = String::from_utf8_lossy(&out.stdout);
    for part in [
        "final ",
        "N over the last 0.5 s",
        " contact onsets",
        "max tick torque jump ",
    ] {
        assert!(stdout.contains(part), "{part:?} missing from {stdout}");
    }
    let dir = tmp.path().join("res");
    let mut want = vec!["log.csv", "log.units.json", "summary.json", "scenario.toml"];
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
        "mean_contact_force_last_0_5s",
        "contact_onsets",
        "max_tick_torque_jump",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(summary["status"], "ok");
    assert!(summary["diverged_at"].is_null());
    assert_eq!(summary["ticks"], 1600);
    assert!(summary["first_contact_time"].as_f64().unwrap() > 1.3);
    assert_eq!(summary["peak_abs_torque"].as_array().unwrap().len(), 7);
    let csv = std::fs::read_to_string(dir.join("log.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    // Every column and every summary key has its unit.
    let units: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("log.units.json")).unwrap())
            .unwrap();
    for col in header.split(',') {
        assert!(units[col].is_string(), "log.units.json lacks {col}");
    }
    assert_eq!(units.as_object().unwrap().len(), header.split(',').count());
    assert_eq!(units["normal_force"], "N");
    assert_eq!(units["u_right_j3"], "N·m");
    for key in summary.as_object().unwrap().keys() {
        if key != "units" {
            assert!(
                summary["units"][key].is_string(),
                "summary units lack {key}"
            );
        }
    }
    assert_eq!(summary["units"]["mean_contact_force_last_0_5s"], "N");
    for col in [
        "t",
        "s",
        "fs",
        "normal_force",
        "force_x",
        "contact_point_x",
        "plane_point_x",
        "q_right_j0",
        "q_des_right_j6",
        "qdot_des_right_j6",
        "qddot_des_right_j6",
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
    for row in [
        "| peak contact force (N)",
        "| mean contact force, last 0.5 s (N)",
        "| contact onsets",
        "| max tick torque jump (N·m)",
    ] {
        assert!(stdout.contains(row), "{row} missing from {stdout}");
    }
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

/// A short run's flags: 0.3 s of the seed, no progress bar.
const SHORT: [&str; 3] = ["--set", "simulation.duration=0.3", "--quiet"];

fn short(cwd: &Path, args: &[&str]) -> Output {
    let all: Vec<&str> = args.iter().chain(&SHORT).copied().collect();
    let out = safetrack(cwd, &all);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn compare_replaces_only_the_files_it_writes() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("D");
    std::fs::create_dir_all(d.join("scaling_off/mine")).unwrap();
    std::fs::write(d.join("scaling_off/notes.txt"), "my notes").unwrap();
    std::fs::write(d.join("scaling_off/mine/data.txt"), "kept").unwrap();
    std::fs::write(d.join("scaling_off/log.csv"), "an old log").unwrap();
    std::fs::write(d.join("notes.txt"), "top notes").unwrap();
    short(tmp.path(), &["compare", "--out", "D"]);
    let read = |p: &str| std::fs::read_to_string(d.join(p)).unwrap();
    assert_eq!(read("scaling_off/notes.txt"), "my notes");
    assert_eq!(read("scaling_off/mine/data.txt"), "kept");
    assert_eq!(read("notes.txt"), "top notes");
    assert!(read("scaling_off/log.csv").starts_with("t,s,fs,"));
    assert_eq!(read("scaling_off/log.csv").lines().count(), 301);
    assert!(d.join("scaling_on/summary.json").is_file());
    assert!(d.join("comparison.md").is_file());
    assert!(
        !entries(&d).iter().any(|n| n.starts_with('.')),
        "{:?}",
        entries(&d)
    );
    assert_eq!(entries(tmp.path()), vec!["D"]);
}

#[test]
fn the_input_scenario_is_never_overwritten() {
    let tmp = tempfile::tempdir().unwrap();
    short(tmp.path(), &["run", "--out", "D"]);
    short(tmp.path(), &["compare", "--out", "C"]);
    let cases: [(&str, &[&str], &str); 4] = [
        ("D/scenario.toml", &["run", "--out", "D"], "D"),
        ("./D/../D/scenario.toml", &["run", "--out", "D/"], "D"),
        (
            "C/scaling_on/scenario.toml",
            &["compare", "--out", "C"],
            "C",
        ),
        (
            "C/scaling_off/scenario.toml",
            &["compare", "--out", "C"],
            "C",
        ),
    ];
    for (input, args, dir) in cases {
        // Marked, so a rewrite (even to equal text) shows.
        let path = tmp.path().join(input);
        let text = std::fs::read_to_string(&path).unwrap() + "# marked\n";
        std::fs::write(&path, &text).unwrap();
        let before = entries(&tmp.path().join(dir));
        let mut all = vec![args[0], "--scenario", input];
        all.extend_from_slice(&args[1..]);
        let out = safetrack(tmp.path(), &all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{input}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(
            err.contains(input) && err.contains("never overwritten"),
            "{err}"
        );
        assert_eq!(std::fs::read_to_string(&path).unwrap(), text, "{input}");
        assert_eq!(entries(&tmp.path().join(dir)), before);
        assert_eq!(entries(tmp.path()), vec!["C", "D"], "staging left behind");
    }
    // A scenario kept in the output folder under another name is read, and kept.
    std::fs::copy(
        tmp.path().join("D/scenario.toml"),
        tmp.path().join("D/mine.toml"),
    )
    .unwrap();
    let text = std::fs::read_to_string(tmp.path().join("D/mine.toml")).unwrap();
    short(
        tmp.path(),
        &["run", "--scenario", "D/mine.toml", "--out", "D"],
    );
    let mine = std::fs::read_to_string(tmp.path().join("D/mine.toml")).unwrap();
    assert_eq!(mine, text);
}

/// Staging folders of output `name` in `dir`.
fn stagings(dir: &Path, name: &str) -> Vec<String> {
    let prefix = format!(".{name}.partial-");
    entries(dir)
        .into_iter()
        .filter(|n| n.starts_with(&prefix))
        .collect()
}

#[test]
fn a_killed_run_leaves_staging_that_the_next_run_removes() {
    let tmp = tempfile::tempdir().unwrap();
    let res = tmp.path().join("res");
    std::fs::create_dir(&res).unwrap();
    std::fs::write(res.join("notes.txt"), "mine").unwrap();
    // Long enough to be caught running.
    let mut child = Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args([
            "run",
            "--set",
            "simulation.duration=600",
            "--out",
            "res",
            "--quiet",
        ])
        .current_dir(tmp.path())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
    // The output folder exists, so its staging is inside it (same filesystem). Killed
    // between making the folder and writing its lock file, the run would leave a folder
    // that is not provably its own, which the next run rightly keeps: wait for the lock.
    let locked = |res: &Path| {
        let found = stagings(res, "res");
        !found.is_empty()
            && res
                .join(&found[0])
                .join(".safetrack-staging.lock")
                .is_file()
    };
    while !locked(&res) {
        assert!(
            std::time::Instant::now() < deadline,
            "no staging folder seen"
        );
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let left = stagings(&res, "res");
    assert!(left[0].contains(&format!("-{}-", child.id())), "{left:?}");
    assert!(stagings(tmp.path(), "res").is_empty());
    child.kill().unwrap(); // SIGKILL: no clean-up runs
    child.wait().unwrap();
    assert_eq!(stagings(&res, "res"), left);
    // One beside the folder too, from a run that had to create it (its lock file free);
    // one of a live run (its lock held, here by this test: the PID in the name says
    // nothing, it may be another namespace's or host's); and a user's own folder of a
    // matching name (issue 22: it was removed), which both must stay.
    let lock = ".safetrack-staging.lock";
    let beside = tmp.path().join(".res.partial-4999999-2");
    std::fs::create_dir(&beside).unwrap();
    std::fs::write(beside.join(lock), "").unwrap();
    std::fs::write(beside.join("log.csv"), "x").unwrap();
    let live = ".res.partial-4999999-3".to_string();
    std::fs::create_dir(tmp.path().join(&live)).unwrap();
    std::fs::write(tmp.path().join(&live).join(lock), "").unwrap();
    let held = std::fs::File::open(tmp.path().join(&live).join(lock)).unwrap();
    held.lock().unwrap();
    let user = ".res.partial-4999999-1".to_string();
    std::fs::create_dir(tmp.path().join(&user)).unwrap();
    std::fs::write(tmp.path().join(&user).join("mine.txt"), "x").unwrap();

    short(tmp.path(), &["run", "--out", "res"]);
    assert_eq!(stagings(&res, "res"), Vec::<String>::new());
    let mut left = stagings(tmp.path(), "res");
    left.sort();
    assert_eq!(left, vec![user.clone(), live]);
    assert!(tmp.path().join(&user).join("mine.txt").is_file());
    drop(held);
    assert_eq!(
        std::fs::read_to_string(res.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(res.join("summary.json").is_file());
}

/// A tmpfs mounted at `path`, unmounted when dropped. Mounting needs root: the test that
/// uses it is #[ignore]d (plain `cargo test` does not run it) and the full tier
/// (scripts/test.sh) runs it as root, or lists it as not run; here a refused mount fails.
struct Tmpfs(std::path::PathBuf);

impl Tmpfs {
    fn mount(path: &Path) -> Tmpfs {
        std::fs::create_dir_all(path).unwrap();
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=64m", "tmpfs"])
            .arg(path)
            .output()
            .unwrap_or_else(|e| panic!("cannot run mount (this test needs root): {e}"));
        assert!(
            out.status.success(),
            "cannot mount a tmpfs at {} (this test needs root): {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        );
        Tmpfs(path.to_path_buf())
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
#[ignore = "needs root (mounts a tmpfs): the full tier, scripts/test.sh, runs it as root"]
fn an_output_folder_that_is_a_mount_point_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let _mnt = Tmpfs::mount(&tmp.path().join("mnt"));
    std::fs::write(tmp.path().join("mnt/notes.txt"), "mine").unwrap();
    short(tmp.path(), &["run", "--out", "mnt"]);
    assert!(tmp.path().join("mnt/summary.json").is_file());
    assert_eq!(
        std::fs::read_to_string(tmp.path().join("mnt/notes.txt")).unwrap(),
        "mine"
    );
    assert_eq!(
        stagings(&tmp.path().join("mnt"), "mnt"),
        Vec::<String>::new()
    );

    // A run folder of a comparison that is a mount point: reached by copying.
    let _sub = Tmpfs::mount(&tmp.path().join("cmp/scaling_on"));
    std::fs::write(tmp.path().join("cmp/scaling_on/notes.txt"), "mine").unwrap();
    short(tmp.path(), &["compare", "--out", "cmp"]);
    let on = tmp.path().join("cmp/scaling_on");
    assert_eq!(read_json(&on.join("summary.json"))["scaling_enabled"], true);
    assert_eq!(
        std::fs::read_to_string(on.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(
        !entries(&on).iter().any(|n| n.starts_with('.')),
        "{:?}",
        entries(&on)
    );
}

#[test]
fn run_and_compare_have_their_own_default_folders() {
    let tmp = tempfile::tempdir().unwrap();
    let out = short(tmp.path(), &["run"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("wrote safetrack-run"));
    assert_eq!(entries(tmp.path()), vec!["safetrack-run"]);
    short(tmp.path(), &["compare"]);
    assert_eq!(entries(tmp.path()), vec!["safetrack-out", "safetrack-run"]);
    assert!(tmp.path().join("safetrack-run/summary.json").is_file());
    assert!(tmp
        .path()
        .join("safetrack-out/scaling_on/summary.json")
        .is_file());
}

/// Peak resident memory so far of process `pid` (kB), from /proc; `None` once it exited.
#[cfg(target_os = "linux")]
fn vm_hwm_kb(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[cfg(target_os = "linux")]
#[test]
fn a_long_run_streams_its_log_in_bounded_memory() {
    let tmp = tempfile::tempdir().unwrap();
    // 300 s logged at every tick: 300 000 rows, 160 MB if the log were held in memory.
    let mut child = Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args([
            "run",
            "--set",
            "simulation.duration=300",
            "--set",
            "simulation.substeps=1",
            "--set",
            "simulation.log_every=1",
            "--out",
            "res",
            "--quiet",
        ])
        .current_dir(tmp.path())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut peak_kb = 0;
    let status = loop {
        if let Some(kb) = vm_hwm_kb(child.id()) {
            peak_kb = peak_kb.max(kb);
        }
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    };
    assert!(status.success());
    println!("peak RSS of a 300 s run: {} MB", peak_kb / 1024);
    assert!(peak_kb > 1024, "VmHWM never read");
    assert!(peak_kb < 100 * 1024, "peak RSS {} MB", peak_kb / 1024);
    let dir = tmp.path().join("res");
    assert_eq!(read_json(&dir.join("summary.json"))["ticks"], 300_000);
    // Every row is on disk: count lines without holding the 350 MB file.
    let mut file = std::io::BufReader::new(std::fs::File::open(dir.join("log.csv")).unwrap());
    let (mut lines, mut last) = (0usize, String::new());
    let mut line = String::new();
    while std::io::BufRead::read_line(&mut file, &mut line).unwrap() > 0 {
        lines += 1;
        std::mem::swap(&mut last, &mut line);
        line.clear();
    }
    assert_eq!(lines, 300_001);
    let t: f64 = last.split(',').next().unwrap().parse().unwrap();
    assert!((t - 299.999).abs() < 1e-6, "last row at t = {t}");
    assert!(dir.join("contact_force.png").is_file());
}

#[test]
fn compare_strategies_puts_each_reaction_in_a_column_and_a_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let out = safetrack(
        tmp.path(),
        &[
            "compare",
            "--strategies",
            "stop,reflex,float",
            "--set",
            "simulation.duration=2.5",
            "--out",
            "cmp",
            "--quiet",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let header = stdout.lines().find(|l| l.contains("| stop")).unwrap();
    let columns: Vec<&str> = header
        .split('|')
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .collect();
    assert_eq!(columns, ["stop", "reflex", "float"]);
    for row in [
        "detection delay (ms)",
        "still from (s)",
        "task completed",
        "contact onsets",
    ] {
        assert!(stdout.contains(row), "no row {row}:\n{stdout}");
    }
    let dir = tmp.path().join("cmp");
    for f in ["stop", "reflex", "float"] {
        assert!(
            dir.join(f).join("summary.json").is_file(),
            "{f}/summary.json"
        );
    }
    assert!(!dir.join("scaling_off").exists());
    let md = std::fs::read_to_string(dir.join("comparison.md")).unwrap();
    assert!(
        md.starts_with("# Reactions compared: stop · reflex · float"),
        "{md}"
    );
    // Each folder ran its own strategy: the reflex ran the path back, the stop did not.
    let summary = |f: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join(f).join("summary.json")).unwrap())
            .unwrap()
    };
    let stamp = |f: &str| summary(f)["final_time_stamp"].as_f64().unwrap();
    assert!(stamp("reflex") < stamp("stop") - 0.1);

    let bad = safetrack(
        tmp.path(),
        &["compare", "--strategies", "stop,halt", "--out", "x"],
    );
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("unknown reaction \"halt\"") && err.contains("reflex"),
        "{err}"
    );
    assert!(!tmp.path().join("x").exists());
}

#[test]
fn odd_values_are_warned_about_on_stderr_and_the_run_goes_on() {
    let tmp = tempfile::tempdir().unwrap();
    let out = safetrack(
        tmp.path(),
        &[
            "run",
            "--set",
            "trajectory.q1=[0, 0, 0, 4.0, 0, 0, 0]",
            "--set",
            "simulation.duration=0.2",
            "--out",
            "res",
            "--quiet",
        ],
    );
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.lines()
            .any(|l| l.starts_with("warning: ") && l.contains("right_j3")),
        "{err}"
    );
}

#[test]
fn quiet_is_a_global_flag() {
    let tmp = tempfile::tempdir().unwrap();
    for args in [
        &[
            "--quiet",
            "run",
            "--set",
            "simulation.duration=0.05",
            "--out",
            "a",
        ][..],
        &[
            "run",
            "--set",
            "simulation.duration=0.05",
            "--out",
            "b",
            "--quiet",
        ][..],
    ] {
        let out = safetrack(tmp.path(), args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
