//! `safetrack gui --overlay RUN_DIR` (issue 23, runs overlaid): a folder without a
//! log.csv, or a CSV that is not a safetrack log, is refused before any window opens, with
//! one line on stderr naming the file and the problem, and a non-zero exit; `--help`
//! describes the option.

use std::process::Command;

#[test]
fn a_bad_overlay_folder_is_one_line_and_a_failed_exit() {
    let dir = std::env::temp_dir().join(format!("safetrack-cli-overlay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |dir: &std::path::Path| {
        // Without a display too: the folder is read first.
        Command::new(env!("CARGO_BIN_EXE_safetrack"))
            .arg("gui")
            .arg("--overlay")
            .arg(dir)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap()
    };
    let csv = dir.join("log.csv");
    let out = run(&dir);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(&format!("error: --overlay: cannot read {}", csv.display())),
        "{err}"
    );
    std::fs::write(&csv, "t,normal_force\n0,1\n0.001,abc\n").unwrap();
    let out = run(&dir);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_ne!(out.status.code(), Some(0));
    assert_eq!(
        err.trim_end(),
        format!(
            "error: --overlay: {}: line 3, column normal_force: \"abc\" is not a number",
            csv.display()
        )
    );
    std::fs::remove_dir_all(&dir).unwrap();

    let help = Command::new(env!("CARGO_BIN_EXE_safetrack"))
        .args(["gui", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8(help.stdout).unwrap();
    assert!(help.contains("--overlay <RUN_DIR>"), "{help}");
}
